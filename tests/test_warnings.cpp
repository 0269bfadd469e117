#define BOOST_TEST_MODULE questionable_inputs
#include <boost/test/unit_test.hpp>

#include "vdwsph/case.hpp"
#include "vdwsph/simulation.hpp"
#include "vdwsph/step_estimate.hpp"

#include <filesystem>
#include <sstream>
#include <string>
#include <unistd.h>

using namespace vdw;
namespace fs = std::filesystem;

namespace {

// A small drop (100 particles) run for a few steps; returns the summary and what was logged.
RunSummary run_small(const std::vector<std::string> &sets, std::string *log_text) {
  std::vector<std::string> all = {"lattice.nx=10", "lattice.ny=10", "box.L=24.0",
                                  "output.analyze=false", "output.splash=false"};
  all.insert(all.end(), sets.begin(), sets.end());
  const Case c = load_case(std::string(VDWSPH_SOURCE_DIR) + "/cases/default_drop.toml", all);
  const fs::path dir =
      fs::temp_directory_path() / ("vdwsph_test_warnings_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::ostringstream log;
  RunOptions opt;
  opt.out_dir = dir;
  opt.log = &log;
  const RunSummary s = run_case(c, opt);
  *log_text = log.str();
  return s;
}

bool has(const std::string &s, const std::string &part) {
  return s.find(part) != std::string::npos;
}

} // namespace

BOOST_AUTO_TEST_CASE(the_default_step_gives_no_warning) {
  std::string log;
  const auto s = run_small({"time.t_end=0.05"}, &log);
  BOOST_TEST(s.warnings.empty());
  BOOST_TEST(!has(log, "warning"));
}

BOOST_AUTO_TEST_CASE(T0_above_the_critical_temperature_is_warned_and_the_run_goes_on) {
  std::string log;
  // T_c = 8 alpha / (27 beta kB) = 32/27 = 1.185 for the default fluid.
  const auto s = run_small({"fluid.T0=1.3", "time.t_end=0.05"}, &log);
  BOOST_REQUIRE(s.warnings.size() == 1u);
  BOOST_TEST(has(s.warnings[0], "fluid.T0 = 1.3"));
  BOOST_TEST(has(s.warnings[0], "critical temperature T_c = 1.185"));
  BOOST_TEST(has(log, "warning: fluid.T0"));
  BOOST_TEST(s.t_end == 0.05, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(a_step_above_the_explicit_estimate_is_warned_with_the_estimate) {
  std::string log;
  // The default drop's initial estimate is 0.234 (conduction-bound, docs/stability.md); the small
  // drop has the same lattice and smoothing lengths, so 0.3 exceeds it and 0.005 does not.
  const auto s = run_small({"time.dt=0.3", "time.t_end=0.3"}, &log);
  BOOST_REQUIRE(s.warnings.size() == 1u);
  BOOST_TEST(has(s.warnings[0], "time.dt = 0.3 exceeds the explicit stability estimate"));
  BOOST_TEST(has(s.warnings[0], "binding: conduction"));
  // Adaptive integrators choose their own step: no warning for their initial dt.
  const auto a = run_small({"time.dt=0.3", "time.t_end=0.3", "time.integrator=cvode-adams"}, &log);
  BOOST_TEST(a.warnings.empty());
}
