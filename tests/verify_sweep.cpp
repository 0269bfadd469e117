#define BOOST_TEST_MODULE verify_sweep
#include <boost/test/unit_test.hpp>

#include "vdwsph/analysis/interface_theory.hpp"
#include "vdwsph/analysis/report.hpp"
#include "vdwsph/sweep/sweep.hpp"
#include "vdwsph/thermo.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

using namespace vdw;
namespace fs = std::filesystem;

namespace {

// The reduced sweep (cases/sweeps/reduced.toml: drops of one mass at several initial temperatures,
// run to equilibrium with the sweep's integrator) through the real command-line program, run once
// for both test cases. Writes the runs, results.csv, report.md and the figures to
// $VDWSPH_VERIFICATION_DIR/sweep_reduced and prints PASS/FAIL per criterion.
struct ReducedSweep {
  nlohmann::json results;
  std::vector<nlohmann::json> analyses; // analyze --theory of each point that reached equilibrium
};
const ReducedSweep &reduced_sweep() {
  static const ReducedSweep r = [] {
    const char *env = std::getenv("VDWSPH_VERIFICATION_DIR");
    const fs::path out = fs::path(env ? env : "verification") / "sweep_reduced";
    fs::remove_all(out);
    const Sweep sw = load_sweep(fs::path(VDWSPH_SOURCE_DIR) / "cases" / "sweeps" / "reduced.toml");
    SweepOptions opt;
    opt.out_dir = out;
    opt.executable = VDWSPH_EXECUTABLE;
    opt.log = &std::cerr;
    run_sweep(sw, opt);
    ReducedSweep s;
    s.results = collect_sweep_results(sw, out);
    write_sweep_report(sw, out, s.results, &std::cerr);
    ReportOptions ro;
    ro.plots = false;
    ro.theory = true;
    for (const auto &row : s.results["rows"])
      if (row["status"] == "ok" && row["equilibrium"] == "reached")
        s.analyses.push_back(analyze_path(row["folder"].get<std::string>(), ro, nullptr));
    std::sort(s.analyses.begin(), s.analyses.end(), [](const auto &a, const auto &b) {
      return a["T_liquid"].template get<double>() < b["T_liquid"].template get<double>();
    });
    return s;
  }();
  return r;
}

bool verdict(bool ok, const std::string &what) {
  std::cout << (ok ? "PASS  " : "FAIL  ") << what << "\n";
  return ok;
}

} // namespace

BOOST_AUTO_TEST_CASE(reduced_sweep_reproduces_the_papers_trends) {
  const auto &results = reduced_sweep().results;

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

  // Liquid above the binodal by its Laplace pressure, at most as much as the finite-drop theory
  // of the same drop with the range H0 predicts: the paper's model adapts H_i = lambda_i H0 with
  // lambda_l < 1 in the liquid, and the line tension grows with the range (K_coh ~ H^2), so
  // 0 < rho_l / rho_b - 1 < rho_l,th / rho_b - 1 (measured +0.44/+0.56/+0.63 % against
  // +0.55/+0.68/+0.83 %). Not a band around the program's output: a sign and an independent bound.
  for (const auto &a : reduced_sweep().analyses) {
    const auto &th = a["finite_drop_theory"];
    const double rho_b = a["binodal_rho_liquid"];
    const double compression = double(a["rho_liquid"]) / rho_b - 1;
    const double bound =
        th.value("drop_exists", false) ? double(th["rho_liquid"]) / rho_b - 1 : 0.0;
    BOOST_TEST(verdict(compression > 0.0 && compression < bound,
                       "rho_l compressed above the binodal within the finite-drop bound at T_l = " +
                           std::to_string(double(a["T_liquid"]))));
  }
  // sigma positive and falling with T, R falling with T (one mass: the paper's sequences): the
  // least-squares slope against T is negative. One run's sigma has a chaos floor of ~12 % in the
  // 900-particle drop (docs/integrator_studies.md), so only the trend over the whole range is
  // asserted; square-gradient theory with K + K_coh falls by ~48 % over it (2.80 to 1.46), and
  // the 3,600-particle drops measured 1.74, 1.60, 1.42. This holds for the m = 0.7-0.8 sequences;
  // at m = 0.4-0.5 the hot drops are over-compressed and sigma rises with T
  // (docs/paper_sweep.md, item 3): the test checks the trend where the model shows it.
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
  BOOST_TEST(
      verdict(fs_.slope < 0, "sigma falls with T (slope " + std::to_string(fs_.slope) + ")"));
  BOOST_TEST(verdict(fr.slope < 0, "R falls with T (slope " + std::to_string(fr.slope) + ")"));
  // Clausius-Clapeyron: ln p_v linear in 1/T (an activated law; r^2 >= 0.9). Its slope is
  // checked against the finite-drop theory's in reduced_sweep_meets_the_coexistence_targets.
  const LineFit cc = clapeyron_fit(T, pv);
  BOOST_TEST(verdict(cc.r2 >= 0.9, "ln p_v linear in 1/T (r^2 = " + std::to_string(cc.r2) + ")"));
}

// The coexistence targets, against the finite-drop theory of each drop at its own T_l
// (docs/resolution_study.md): rho_l within 0.3 %, rho_v within 5 %, the dynamic-pressure
// Young-Laplace sigma within 10 % of the theory's same estimator, sigma falling with T, and the
// Clausius-Clapeyron slope within 5 % of the same fit to the theory's vapor pressures. The
// paper's settings, which this sweep runs, do not meet them: measured at 3,600 particles,
// rho_l -0.11/-0.12/-0.20 % (met), rho_v +31/-10/-19 % and sigma -11/+12/+36 % (6 unmet),
// Delta H 2.74 against 3.98 (unmet). Those 7 are expected failures: a change that breaks one more
// target fails this test, and one that meets a target passes it with a message.
BOOST_AUTO_TEST_CASE(reduced_sweep_meets_the_coexistence_targets,
                     *boost::unit_test::expected_failures(7)) {
  const auto &an = reduced_sweep().analyses;
  BOOST_TEST_REQUIRE(an.size() >= 3u);
  std::vector<double> T, s, pv, pv_theory;
  for (const auto &a : an) {
    const auto &th = a["finite_drop_theory"];
    const std::string at = " at T_l = " + std::to_string(double(a["T_liquid"]));
    BOOST_TEST_REQUIRE(verdict(th.value("drop_exists", false), "the theory has a drop" + at));
    auto dev = [&](const char *k) { return th[k].is_number() ? std::abs(double(th[k])) : 1e300; };
    BOOST_TEST(verdict(dev("rel_dev_rho_liquid") < 0.003, "rho_l within 0.3 % of the theory" + at));
    BOOST_TEST(verdict(dev("rel_dev_rho_vapor") < 0.05, "rho_v within 5 % of the theory" + at));
    BOOST_TEST(
        verdict(dev("rel_dev_sigma_dynamic") < 0.10, "sigma within 10 % of the theory" + at));
    T.push_back(a["T_liquid"]);
    s.push_back(a["sigma_dynamic"]);
    pv.push_back(a["p_vapor"]);
    pv_theory.push_back(th["p_vapor"]);
  }
  BOOST_TEST(verdict(line_fit(T, s).slope < 0, "sigma_dynamic falls with T"));
  const double dH = -clapeyron_fit(T, pv).slope, dH_theory = -clapeyron_fit(T, pv_theory).slope;
  BOOST_TEST(verdict(std::abs(dH / dH_theory - 1) < 0.05,
                     "Delta H_vap / kB = " + std::to_string(dH) + " within 5 % of the theory's " +
                         std::to_string(dH_theory)));
}
