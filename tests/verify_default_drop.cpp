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
  const char *env = std::getenv("VDWSPH_VERIFICATION_DIR");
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
  auto verdict = [](bool ok, const std::string &what) {
    std::cout << (ok ? "PASS  " : "FAIL  ") << what << "\n";
    return ok;
  };
  // Issue criterion: liquid density on the binodal at the measured liquid temperature within 2 %.
  BOOST_TEST(verdict(std::abs(rho_l / rho_b - 1) < 0.02, "rho_l within 2 % of the binodal at T_l"));
  // Thermal equilibrium between the phases: the conduction time over the box (L^2 rho c_v / kappa
  // ~ 1e3 for the vapor) is well inside t = 300; 1 % allows the shell noise (±0.002 in T).
  BOOST_TEST(verdict(std::abs(T_l / T_v - 1) < 0.01, "T_liquid = T_vapor within 1 %"));
  // The remaining deviation is the Laplace pressure, predicted independently by the finite-drop
  // theory of the same N, mass, box, K and kernel at T_l with the cohesive range H0: it has a drop
  // there, compressed by its own Laplace pressure to rho_l,th > rho_b (+1.25 % measured). The
  // paper's model adapts H_i = lambda_i H0 with lambda_l < 1 in the liquid, and the line tension
  // grows with the range (K_coh = alpha mu2/2 ~ H^2, docs/interface_theory.md), so its compression
  // sigma kappa_T rho / R lies between 0 and the theory's: a sign and a bound (measured +0.68 %).
  ReportOptions with_theory;
  with_theory.plots = false;
  with_theory.theory = true;
  const auto th = analyze_path(out, with_theory, nullptr)["finite_drop_theory"];
  BOOST_TEST_REQUIRE(
      verdict(th.value("drop_exists", false), "the finite-drop theory has a drop at T_l"));
  const double compression = rho_l / rho_b - 1, bound = double(th["rho_liquid"]) / rho_b - 1;
  BOOST_TEST(verdict(bound > 0.0 && compression > 0.0 && compression < bound,
                     "rho_l compressed above the binodal, at most as much as the finite-drop "
                     "theory with H0"));
  BOOST_TEST(verdict(double(j["sigma"]) > 0.0, "surface tension positive"));
  BOOST_TEST(verdict(T_l > c.T0 && T_l < c.model.eos.T_critical(),
                     "drop heated from T0 = 0.5 and stays subcritical"));
}
