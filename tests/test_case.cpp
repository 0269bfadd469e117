#define BOOST_TEST_MODULE case_file
#include <boost/test/unit_test.hpp>

#include "vdwsph/case.hpp"

#include <string>

using namespace vdw;

namespace {

const std::string kDefault = std::string(VDWSPH_SOURCE_DIR) + "/cases/default_drop.toml";

// Parses `text` and returns the CaseError message ("" when it parsed).
std::string error_of(const std::string &text, const std::vector<std::string> &sets = {}) {
  try {
    parse_case(text, "bad.toml", sets);
  } catch (const CaseError &e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string &s, const std::string &part) {
  return s.find(part) != std::string::npos;
}

} // namespace

BOOST_AUTO_TEST_CASE(default_case_has_the_papers_parameters) {
  const Case c = load_case(kDefault);
  const auto &m = c.model;
  BOOST_TEST(c.lattice.nx * c.lattice.ny == 900);
  BOOST_TEST(c.lattice.spacing == 0.78);
  BOOST_TEST(m.box.L == 60.0);
  BOOST_TEST(m.h0 == 4 * 0.78, boost::test_tools::tolerance(1e-15));
  BOOST_TEST(m.H0 == 2 * m.h0, boost::test_tools::tolerance(1e-15));
  BOOST_TEST(m.eos.kB == 1.0);
  BOOST_TEST(m.eos.alpha == 2.0);
  BOOST_TEST(m.eos.beta == 0.5);
  BOOST_TEST(m.eta == 1.0);
  BOOST_TEST(m.zeta == 0.1);
  BOOST_TEST(m.kappa == 5.0);
  BOOST_TEST(m.K == 0.1);
  BOOST_TEST(m.adke.k == 0.9);
  BOOST_TEST(m.adke.epsilon == 0.6);
  BOOST_TEST(c.time.dt == 0.005);
  BOOST_TEST(c.mass == 0.8);
  BOOST_TEST(c.T0 == 0.5);
}

BOOST_AUTO_TEST_CASE(empty_case_gives_the_documented_defaults) {
  const Case c = parse_case("", "empty.toml");
  const Case d = load_case(kDefault);
  BOOST_TEST(c.echo.size() == d.echo.size());
  for (auto &[k, v] : d.echo)
    if (k.rfind("case.", 0) != 0)
      BOOST_TEST(c.echo.at(k) == v, "default of " << k);
}

BOOST_AUTO_TEST_CASE(overrides_apply_and_are_checked) {
  const Case c =
      load_case(kDefault, {"fluid.mass=0.5", "terms.korteweg=false", "time.integrator=verlet-pc"});
  BOOST_TEST(c.mass == 0.5);
  BOOST_TEST(!c.model.korteweg);
  BOOST_TEST((c.model.kernel == vdw::KernelType::lucy)); // the paper's, by default
  BOOST_TEST((load_case(kDefault, {"kernel.type=wendland-c2"}).model.kernel ==
              vdw::KernelType::wendland_c2));
  BOOST_TEST((c.model.conduction_form == vdw::ConductionForm::flux)); // Eq. 12 as printed
  BOOST_TEST((load_case(kDefault, {"transport.conduction_form=pairwise"}).model.conduction_form ==
              vdw::ConductionForm::pairwise));
  const std::string form = error_of("", {"transport.conduction_form=upwind"});
  BOOST_TEST(contains(form, "transport.conduction_form"));
  BOOST_TEST(contains(form, "upwind"));
  BOOST_TEST(contains(form, "pairwise"));
  const std::string e = error_of("", {"fluid.mass=-1"});
  BOOST_TEST(contains(e, "--set"));
  BOOST_TEST(contains(e, "fluid.mass"));
  BOOST_TEST(contains(e, "-1"));
  BOOST_TEST(contains(error_of("", {"nodot=1"}), "section.key=value"));
}

// A CLI fuzz finding: the value is parsed as the TOML document "v = VALUE", so a value with a
// second line ("0.7\nfluid.mass=0.5") would parse and its second assignment be dropped without a
// word (exit 0, fluid.mass unchanged); it is refused.
BOOST_AUTO_TEST_CASE(an_override_value_is_one_toml_value) {
  for (const std::string v : {"0.7\nfluid.mass=0.5", "0.7\n[x]\ny = 1", "0.7\nw = 2"}) {
    const std::string e = error_of("", {"fluid.T0=" + v});
    BOOST_TEST_INFO("value: " << v << " message: " << e);
    BOOST_TEST(contains(e, "fluid.T0"));
    BOOST_TEST(contains(e, "single TOML value"));
  }
  // A trailing comment and a bare word with a newline stay what they were: a number, a string.
  BOOST_TEST(load_case(kDefault, {"fluid.T0=0.7 # warmer"}).T0 == 0.7);
  BOOST_TEST(contains(error_of("", {"fluid.T0=warm\nx"}), "must be a number"));
}

// The thermal-energy check (kB T0 against alpha rho0) names the key the user set on the command
// line; default_drop.toml lists fluid.kB too, which is not the key to name for
// --set fluid.T0=1e-300.
BOOST_AUTO_TEST_CASE(thermal_energy_check_names_the_overridden_key) {
  for (const std::string k : {"fluid.T0=1e-300", "fluid.alpha=1e300", "fluid.kB=1e-300"}) {
    std::string e;
    try {
      load_case(kDefault, {k});
    } catch (const CaseError &err) {
      e = err.what();
    }
    BOOST_TEST_INFO("override: " << k << " message: " << e);
    BOOST_TEST(contains(e, "--set: key '" + k.substr(0, k.find('=')) + "'"));
    BOOST_TEST(contains(e, "thermal energy"));
  }
}

// The same for the box and close-packing checks: --set box.L=1, --set lattice.spacing=100 or
// --set fluid.beta=10 named the file's kernel.H0, lattice.nx or fluid.mass, keys the user had not
// touched.
BOOST_AUTO_TEST_CASE(box_checks_name_the_overridden_key) {
  struct Set {
    std::vector<std::string> sets;
    std::string key, what;
  };
  for (const Set &t :
       std::vector<Set>{{{"box.L=1"}, "box.L", "half the box"},
                        {{"box.L=1", "kernel.H0=6.5"}, "kernel.H0", "half the box"},
                        {{"lattice.spacing=100"}, "lattice.spacing", "must fit in the box"},
                        {{"box.L=20"}, "box.L", "must fit in the box"},
                        {{"lattice.ny=100"}, "lattice.ny", "must fit in the box"},
                        {{"fluid.beta=10"}, "fluid.beta", "close packing"},
                        {{"lattice.spacing=0.5"}, "lattice.spacing", "close packing"}}) {
    std::string e;
    try {
      load_case(kDefault, t.sets);
    } catch (const CaseError &err) {
      e = err.what();
    }
    BOOST_TEST_INFO("overrides: " << t.sets.front() << " message: " << e);
    BOOST_TEST(contains(e, "--set: key '" + t.key + "'"));
    BOOST_TEST(contains(e, t.what));
  }
}

BOOST_AUTO_TEST_CASE(bad_inputs_name_file_line_key_value_and_what_is_allowed) {
  struct Bad {
    std::string text, key, value, allowed;
  };
  const std::vector<Bad> bad = {
      {"[fluid]\nmass = 0.0\n", "fluid.mass", "0.0", "> 0"},
      {"[fluid]\nmass = \"heavy\"\n", "fluid.mass", "heavy", "a number"},
      {"[fluid]\nT0 = -0.5\n", "fluid.T0", "-0.5", "> 0"},
      {"[fluid]\nmass = 1.3\n", "fluid.mass", "1.3", "close packing"},
      {"[kernel]\nh0 = -1\n", "kernel.h0", "-1", "> 0"},
      {"[kernel]\ntype = \"cubic\"\n", "kernel.type", "cubic", "wendland-c2"},
      {"[kernel]\nh0 = 3.0\nH0 = 2.0\n", "kernel.H0", "2", ">= kernel.h0"},
      {"[time]\ndt = 0\n", "time.dt", "0", "> 0"},
      {"[time]\nintegrator = \"euler\"\n", "time.integrator", "euler", "verlet-pc"},
      {"[time]\nintegrator = \"cvode-adams\"\nanderson_depth = -1\n", "time.anderson_depth", "-1",
       "[0, 16]"},
      {"[time]\nintegrator = \"cvode-bdf\"\nanderson_depth = 1\n", "time.anderson_depth", "1",
       "unless time.integrator = 'cvode-adams' (the only fixed-point iteration; time.integrator is "
       "'cvode-bdf')"},
      {"[adke]\nepsilon = 1.5\n", "adke.epsilon", "1.5", "[0, 1]"},
      {"[lattice]\nnx = 100\n", "lattice.nx", "100", "fit in the box"},
      {"[terms]\nviscosity = 1\n", "terms.viscosity", "1", "boolean"},
      {"[fluid]\nmas = 0.8\n", "fluid.mas", "", "allowed keys in [fluid]"},
      {"[fluids]\nmass = 0.8\n", "fluids.mass", "", "allowed sections"},
      {"[health]\npair_floor = 1.0\n", "health.pair_floor", "1.0", "[0, 1)"},
      {"[health]\npair_floor = -0.1\n", "health.pair_floor", "-0.1", "[0, 1)"},
      {"[health]\npair_dwell = -1\n", "health.pair_dwell", "-1", ">= 0"},
  };
  for (const auto &b : bad) {
    const std::string e = error_of(b.text);
    BOOST_TEST_INFO("input: " << b.text << " message: " << e);
    BOOST_TEST(contains(e, "bad.toml:"));
    BOOST_TEST(contains(e, b.key));
    BOOST_TEST(contains(e, b.value));
    BOOST_TEST(contains(e, b.allowed));
  }
  BOOST_TEST(contains(error_of("[fluid\n"), "bad.toml:1"));
  BOOST_TEST(contains(error_of("[fluid]\n\nmass = 0.0\n"), "bad.toml:3"));
}

// A case.toml written before time.anderson_depth existed (the key's line absent) is the same case,
// so a sweep does not refuse its older point folders; a changed value is not.
BOOST_AUTO_TEST_CASE(same_effective_case_fills_keys_added_since) {
  const std::string now = to_toml(load_case(kDefault));
  const std::string line = "anderson_depth = 0\n";
  const auto at = now.find(line);
  BOOST_TEST_REQUIRE(at != std::string::npos);
  std::string older = now;
  older.erase(at, line.size());
  BOOST_TEST(older != now);
  BOOST_TEST(same_effective_case(older, now));
  BOOST_TEST(same_effective_case(now, now));
  BOOST_TEST(!same_effective_case(to_toml(load_case(kDefault, {"fluid.mass=0.5"})), now));
  BOOST_TEST(!same_effective_case("[fluid\n", now));
}

BOOST_AUTO_TEST_CASE(echo_round_trips_through_toml) {
  const Case c = load_case(kDefault, {"fluid.mass=0.7"});
  const Case back = parse_case(to_toml(c), "echo.toml");
  BOOST_TEST((back.echo == c.echo));
}
