#define BOOST_TEST_MODULE verify_default_drop
#include <boost/test/unit_test.hpp>

#include "vdwsph/analysis/report.hpp"
#include "vdwsph/case.hpp"
#include "vdwsph/simulation.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

using namespace vdw;
namespace fs = std::filesystem;

// The README's main job, verified: the paper's default drop run to t = 300 lands with its liquid
// on the vdW binodal. Writes the run, analysis.json and the plots to
// $VDWSPH_VERIFICATION_DIR/default_drop (build/verification/default_drop under ctest) and prints
// PASS/FAIL per criterion.
BOOST_AUTO_TEST_CASE(default_drop_reaches_the_binodal) {
  const char* env = std::getenv("VDWSPH_VERIFICATION_DIR");
  const fs::path out = fs::path(env ? env : "verification") / "default_drop";
  fs::remove_all(out);
  const Case c = load_case(std::string(VDWSPH_SOURCE_DIR) + "/cases/default_drop.toml",
                           {"output.snapshot_every=50"});
  RunOptions opt;
  opt.out_dir = out;
  opt.log = &std::cerr;
  opt.progress_interval_seconds = 60;
  run_case(c, opt);
  const auto j = analyze_path(out, ReportOptions{}, &std::cout);
  const double T_l = j["T_liquid"], T_v = j["T_vapor"];
  const double rho_l = j["rho_liquid"], rho_b = j["binodal_rho_liquid"];
  const double rho_laplace = j["rho_liquid_laplace_expected"];
  auto verdict = [](bool ok, const std::string& what) {
    std::cout << (ok ? "PASS  " : "FAIL  ") << what << "\n";
    return ok;
  };
  // Issue criterion: liquid density on the binodal at the measured liquid temperature within 2 %.
  BOOST_TEST(verdict(std::abs(rho_l / rho_b - 1) < 0.02, "rho_l within 2 % of the binodal at T_l"));
  // Thermal equilibrium between the phases: the conduction time over the box (L^2 rho c_v / kappa
  // ~ 1e3 for the vapor) is well inside t = 300; 1 % allows the shell noise (±0.002 in T).
  BOOST_TEST(verdict(std::abs(T_l / T_v - 1) < 0.01, "T_liquid = T_vapor within 1 %"));
  // The remaining deviation is the Laplace pressure: rho(p_l, T_l) matches the measured rho_l to
  // the statistical error of the liquid average (~1e-4) with a margin of 10.
  BOOST_TEST(verdict(std::abs(rho_l / rho_laplace - 1) < 1e-3,
                     "rho_l equals rho(p_l, T_l) (Laplace-shifted binodal) within 0.1 %"));
  BOOST_TEST(verdict(double(j["sigma"]) > 0.0, "surface tension positive"));
  BOOST_TEST(verdict(T_l > c.T0 && T_l < c.model.eos.T_critical(),
                     "drop heated from T0 = 0.5 and stays subcritical"));
}
