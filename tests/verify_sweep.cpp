#define BOOST_TEST_MODULE verify_sweep
#include <boost/test/unit_test.hpp>

#include "vdwsph/analysis/interface_theory.hpp"
#include "vdwsph/sweep/sweep.hpp"
#include "vdwsph/thermo.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <vector>

using namespace vdw;
namespace fs = std::filesystem;

// The reduced sweep (cases/sweeps/reduced.toml: drops of one mass at several initial temperatures,
// run to equilibrium with the sweep's integrator) through the real command-line program, then
// the paper's claims on its results table. Writes the runs, results.csv, report.md and the figures
// to $VDWSPH_VERIFICATION_DIR/sweep_reduced and prints PASS/FAIL per criterion.
BOOST_AUTO_TEST_CASE(reduced_sweep_reproduces_the_papers_trends) {
  const char *env = std::getenv("VDWSPH_VERIFICATION_DIR");
  const fs::path out = fs::path(env ? env : "verification") / "sweep_reduced";
  fs::remove_all(out);
  const Sweep sw = load_sweep(fs::path(VDWSPH_SOURCE_DIR) / "cases" / "sweeps" / "reduced.toml");
  SweepOptions opt;
  opt.out_dir = out;
  opt.executable = VDWSPH_EXECUTABLE;
  opt.log = &std::cerr;
  run_sweep(sw, opt);
  const auto results = collect_sweep_results(sw, out);
  write_sweep_report(sw, out, results, &std::cerr);
  auto verdict = [](bool ok, const std::string &what) {
    std::cout << (ok ? "PASS  " : "FAIL  ") << what << "\n";
    return ok;
  };

  struct P {
    double T, rho_dev, sigma, R, p_v;
  };
  std::vector<P> pts;
  for (const auto &r : results["rows"]) {
    const bool ok = r["status"] == "ok" && r["equilibrium"] == "reached";
    BOOST_TEST(verdict(ok, r["name"].get<std::string>() + " ran and reached equilibrium"));
    if (ok)
      pts.push_back({r["T_liquid"], r["dev_rho_liquid"], r["sigma"], r["R"], r["p_vapor"]});
  }
  BOOST_REQUIRE(pts.size() >= 3);
  std::sort(pts.begin(), pts.end(), [](const P &a, const P &b) { return a.T < b.T; });

  // Liquid on the binodal: the drop's liquid is compressed above the binodal by its Laplace
  // pressure, rho_l,b kappa_T (p_l - p_coex) = +0.7 % for the default drop (docs/results.md);
  // 2 % allows for smaller, hotter drops with larger compressibility.
  for (const auto &p : pts)
    BOOST_TEST(verdict(std::abs(p.rho_dev) < 0.02, "rho_l within 2 % of the binodal at T_l = " +
                                                       std::to_string(p.T)));
  // sigma positive and falling with T, R falling with T (one mass: the paper's sequences): the
  // least-squares slope against T is negative. One run's sigma has a chaos floor of ~12 % in the
  // 900-particle drop (docs/integrator_studies.md), so only the trend over the whole range is
  // asserted; square-gradient theory with K + K_coh falls by ~48 % over it (2.80 to 1.46), and
  // the 3,600-particle drops measured 1.74, 1.60, 1.42. This holds for the m = 0.7-0.8 sequences;
  // at m = 0.4-0.5 the hot drops are over-compressed and sigma rises with T
  // (verification/sweep_report.md, item 3): the test checks the trend where the model shows it.
  std::vector<double> T, s, R, pv;
  for (const auto &p : pts) {
    T.push_back(p.T);
    s.push_back(p.sigma);
    R.push_back(p.R);
    pv.push_back(p.p_v);
  }
  BOOST_TEST(verdict(std::all_of(s.begin(), s.end(), [](double x) { return x > 0; }),
                     "sigma > 0 for every drop"));
  const LineFit fs_ = line_fit(T, s), fr = line_fit(T, R);
  BOOST_TEST(verdict(fs_.slope < 0, "sigma falls with T (slope " + std::to_string(fs_.slope) + ")"));
  BOOST_TEST(verdict(fr.slope < 0, "R falls with T (slope " + std::to_string(fr.slope) + ")"));
  // Clausius-Clapeyron: ln p_v linear in 1/T. The exact binodal gives Delta H / kB = 4.0-4.2 over
  // the temperatures of these drops (interface_theory.hpp, exact_clapeyron_fit); the SPH vapor is
  // resolved by a few particles per kernel and its density is off by a T-dependent bias (+44 % at
  // T = 0.60 to -14 % at 0.77 in these drops; the full sweep's fit gives 2.05), so the slope is
  // asserted within [2, 6] (the paper's fits, 2.08 and 3.4, lie inside; a wrong sign or a
  // non-activated law do not) and r^2 >= 0.9.
  const LineFit cc = clapeyron_fit(T, pv);
  const double dH = -cc.slope;
  BOOST_TEST(verdict(dH > 2.0 && dH < 6.0, "Delta H_vap / kB = " + std::to_string(dH) +
                                               " in [2, 6]"));
  BOOST_TEST(verdict(cc.r2 >= 0.9, "ln p_v linear in 1/T (r^2 = " + std::to_string(cc.r2) + ")"));
}
