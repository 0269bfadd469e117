#define BOOST_TEST_MODULE sweep
#include <boost/test/unit_test.hpp>

#include "vdwsph/case.hpp"
#include "vdwsph/sweep/sweep.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

using namespace vdw;
namespace fs = std::filesystem;

namespace {

const fs::path kCases = fs::path(VDWSPH_SOURCE_DIR) / "cases";

// A sweep file in a fresh scratch folder whose template is the default drop.
fs::path write_sweep(const std::string &name, const std::string &body) {
  const fs::path dir = fs::temp_directory_path() / ("vdwsph_test_sweep_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "s.toml") << "[sweep]\nname = \"" << name << "\"\ntemplate = \""
                                << (kCases / "default_drop.toml").string() << "\"\n"
                                << body;
  return dir / "s.toml";
}

std::string error_of(const std::string &name, const std::string &body) {
  try {
    load_sweep(write_sweep(name, body));
  } catch (const CaseError &e) {
    return e.what();
  }
  return "";
}

bool has(const std::string &s, const std::string &part) { return s.find(part) != std::string::npos; }

} // namespace

BOOST_AUTO_TEST_CASE(grid_is_the_cartesian_product_plus_extra_runs) {
  const auto sw = load_sweep(write_sweep("grid", R"(
[set]
"time.t_end" = 20.0
[grid]
"fluid.mass" = [0.5, 0.8]
"fluid.T0" = [0.3, 0.5, 0.7]
[[runs]]
"korteweg.K" = 1.0
"fluid.mass" = 0.8
"fluid.T0" = 0.5
)"));
  BOOST_TEST(sw.points.size() == 2u * 3u + 1u);
  BOOST_TEST(sw.name == "grid");
  // Keys of a table come in sorted order ("fluid.T0" < "fluid.mass"); the last axis runs fastest.
  BOOST_TEST(sw.points[0].name == "T0_0.3-mass_0.5");
  BOOST_TEST(sw.points[1].name == "T0_0.3-mass_0.8");
  BOOST_TEST(sw.points[5].name == "T0_0.7-mass_0.8");
  BOOST_TEST(sw.points[6].name == "T0_0.5-mass_0.8-K_1");
  BOOST_TEST((sw.parameter_keys ==
              std::vector<std::string>{"fluid.T0", "fluid.mass", "korteweg.K"}));
  // Overrides: [set] first, then the point's keys, then the case name; the generated case has them.
  const auto &p = sw.points[4]; // T0 0.7, mass 0.5
  BOOST_TEST(p.overrides.front() == "time.t_end=20.0");
  BOOST_TEST(p.parameters.at("fluid.mass") == "0.5");
  const Case c = load_case(sw.template_file, p.overrides);
  BOOST_TEST(c.mass == 0.5);
  BOOST_TEST(c.T0 == 0.7);
  BOOST_TEST(c.time.t_end == 20.0);
  BOOST_TEST(c.name == "grid_T0_0.7-mass_0.5");
  const Case k1 = load_case(sw.template_file, sw.points[6].overrides);
  BOOST_TEST(k1.model.K == 1.0);
}

BOOST_AUTO_TEST_CASE(bad_sweeps_name_file_key_and_value) {
  BOOST_TEST(has(error_of("sec", "[grids]\n\"fluid.mass\" = [1.0]\n"), "unknown section 'grids'"));
  BOOST_TEST(has(error_of("empty", "[grid]\n\"fluid.mass\" = []\n"), "non-empty array"));
  BOOST_TEST(has(error_of("nokey", "[grid]\nmass = [0.5]\n"), "expected a case key"));
  BOOST_TEST(has(error_of("casekey", "[set]\n\"case.name\" = \"x\"\n[grid]\n\"fluid.T0\" = [0.5]\n"),
                 "set by the sweep"));
  BOOST_TEST(has(error_of("nopoint", ""), "has no point"));
  BOOST_TEST(has(error_of("jobs", "jobs = -1\n[grid]\n\"fluid.T0\" = [0.5]\n"), "sweep.jobs"));
  // A value the case validation refuses: the message names the point and the case key.
  const auto e = error_of("dense", "[grid]\n\"fluid.mass\" = [0.8, 1.5]\n");
  BOOST_TEST(has(e, "point 'mass_1.5'"));
  BOOST_TEST(has(e, "fluid.mass"));
  BOOST_TEST(has(e, "close packing"));
  BOOST_TEST(has(e, "s.toml"));
  BOOST_TEST(has(error_of("dup", "[grid]\n\"fluid.T0\" = [0.5, 0.5]\n"), "same parameters"));
  BOOST_TEST(has(error_of("unknown", "[grid]\n\"fluid.colour\" = [1]\n"), "colour"));
}

BOOST_AUTO_TEST_CASE(the_papers_sweep_file_parses) {
  const auto sw = load_sweep(kCases / "sweeps" / "fig1a.toml");
  BOOST_TEST(sw.points.size() == 25u + 10u);
  for (const auto &p : sw.points) {
    const Case c = load_case(sw.template_file, p.overrides);
    BOOST_TEST(c.equilibrium.enabled);
  }
}
