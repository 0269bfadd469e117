#define BOOST_TEST_MODULE equilibrium
#include <boost/test/unit_test.hpp>

#include "vdwsph/analysis/drop_analysis.hpp"
#include "vdwsph/analysis/equilibrium.hpp"
#include "vdwsph/case.hpp"

#include <cmath>
#include <string>

using namespace vdw;

namespace {

// A settled drop: every criterion holds by a wide margin unless a test changes a field.
EquilibriumSample settled(double t) {
  EquilibriumSample s;
  s.t = t;
  s.kinetic_ratio = 1e-6;
  s.T_liquid = s.T_vapor = 0.64;
  s.rho_liquid = 1.61;
  s.R = 11.6;
  s.rho_vapor = 0.019;
  s.p_liquid = 0.126;
  s.p_vapor = 0.0115;
  s.sigma = 1.33;
  s.drop = true;
  return s;
}

EquilibriumSpec spec() {
  EquilibriumSpec e;
  e.enabled = true;
  return e; // defaults: check every 5, window 50, kinetic 1e-4, thermal 1 %, drifts 0.5/0.5/1 %
}

} // namespace

BOOST_AUTO_TEST_CASE(needs_a_full_window_of_history) {
  EquilibriumMonitor m(spec());
  // Samples at 0, 5, ..., 45 cover less than the 50-unit window: never in equilibrium yet.
  for (int k = 0; k < 10; ++k) {
    BOOST_TEST(!m.add(settled(5.0 * k)));
    BOOST_TEST(m.status().unmet == "window");
  }
  BOOST_TEST(m.add(settled(50.0))); // [0, 50] is covered
  BOOST_TEST(m.status().reached);
  BOOST_TEST(m.status().t_reached == 50.0);
}

BOOST_AUTO_TEST_CASE(decaying_flow_meets_the_kinetic_bound_when_the_window_is_below_it) {
  // ke(t) = a exp(-t / tau): the window [t_k - W, t_k] has its maximum at its start, so the first
  // sample time that passes is the first multiple of 5 with a exp(-(t_k - W)/tau) <= tol.
  const double a = 1e-2, tau = 20.0;
  const auto e = spec();
  const double t_exact = e.window + tau * std::log(a / e.kinetic_tol); // 50 + 92.1 = 142.1
  const double t_expected = 5.0 * std::ceil(t_exact / 5.0);
  EquilibriumMonitor m(e);
  double t_met = -1.0;
  for (int k = 0; k <= 60 && t_met < 0; ++k) {
    auto s = settled(5.0 * k);
    s.kinetic_ratio = a * std::exp(-s.t / tau);
    if (m.add(s))
      t_met = s.t;
    else if (s.t >= e.window)
      BOOST_TEST(m.status().unmet == "flow");
  }
  BOOST_TEST(t_met == t_expected);
  BOOST_TEST(m.status().t_reached == t_expected);
}

BOOST_AUTO_TEST_CASE(each_criterion_is_named_when_it_fails) {
  struct Case {
    const char *unmet;
    void (*spoil)(EquilibriumSample &, int k);
  };
  const Case cases[] = {
      {"drop", [](EquilibriumSample &s, int k) { s.drop = (k != 8); }},
      {"thermal", [](EquilibriumSample &s, int) { s.T_vapor = s.T_liquid * (1.0 + 0.011); }},
      // Linear trends whose (max - min)/mean over the window exceeds the bound by ~20 %.
      {"drift_T",
       [](EquilibriumSample &s, int k) { s.T_liquid = s.T_vapor = 0.64 * (1 + 6e-4 * k); }},
      {"drift_rho", [](EquilibriumSample &s, int k) { s.rho_liquid = 1.61 * (1 + 6e-4 * k); }},
      {"drift_R", [](EquilibriumSample &s, int k) { s.R = 11.6 * (1 - 1.2e-3 * k); }},
  };
  for (const auto &c : cases) {
    EquilibriumMonitor m(spec());
    bool any = false;
    for (int k = 0; k <= 10; ++k) {
      auto s = settled(5.0 * k);
      c.spoil(s, k);
      any = m.add(s) || any;
    }
    BOOST_TEST_INFO("criterion " << c.unmet);
    BOOST_TEST(!any);
    BOOST_TEST(m.status().unmet == c.unmet);
  }
}

BOOST_AUTO_TEST_CASE(drift_just_inside_the_bound_passes) {
  // R falls by 0.09 % per sample: (max - min)/mean over 11 samples = 0.9 % / (1 - 0.45 %) < 1 %.
  EquilibriumMonitor m(spec());
  bool met = false;
  for (int k = 0; k <= 10; ++k) {
    auto s = settled(5.0 * k);
    s.R = 11.6 * (1 - 9e-4 * k);
    met = m.add(s);
  }
  BOOST_TEST(met);
  BOOST_TEST(m.status().drift_R == 0.009 / (1 - 0.0045), boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(first_time_is_kept_and_window_statistics_are_exact) {
  EquilibriumMonitor m(spec());
  for (int k = 0; k <= 12; ++k) {
    auto s = settled(5.0 * k);
    s.sigma = 1.0 + 0.01 * (k % 2); // alternates 1.00 / 1.01
    if (k == 12)
      s.T_vapor = 0.7; // the criterion fails again at the last sample
    m.add(s);
  }
  BOOST_TEST(m.status().reached);
  BOOST_TEST(m.status().t_reached == 50.0);
  BOOST_TEST(m.status().unmet == "thermal");
  // The equilibrium window is the first one that passed: samples 0..10, sigma six times 1.00
  // and five times 1.01.
  const auto [first, end] = m.equilibrium_window();
  const auto w = window_statistics(m.samples(), first, end);
  BOOST_TEST(w.n == 11u);
  BOOST_TEST(w.t_first == 0.0);
  BOOST_TEST(w.t_last == 50.0);
  const double mean = (6 * 1.00 + 5 * 1.01) / 11.0;
  const double var = (6 * std::pow(1.00 - mean, 2) + 5 * std::pow(1.01 - mean, 2)) / 10.0;
  BOOST_TEST(w.mean[7] == mean, boost::test_tools::tolerance(1e-14));
  BOOST_TEST(w.stddev[7] == std::sqrt(var), boost::test_tools::tolerance(1e-12));
  BOOST_TEST(std::string(WindowStatistics::name(7)) == "sigma");
}

BOOST_AUTO_TEST_CASE(times_must_increase) {
  EquilibriumMonitor m(spec());
  m.add(settled(5.0));
  BOOST_CHECK_THROW(m.add(settled(5.0)), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(case_keys_are_checked) {
  const std::string base = "[case]\nname = \"x\"\n";
  auto error_of = [&](const std::vector<std::string> &sets) -> std::string {
    try {
      parse_case(base, "eq.toml", sets);
    } catch (const CaseError &e) {
      return e.what();
    }
    return "";
  };
  BOOST_TEST(error_of({"equilibrium.enabled=true"}).empty());
  const auto not_multiple = error_of({"equilibrium.enabled=true", "equilibrium.check_every=0.75"});
  BOOST_TEST(not_multiple.find("multiple of output.diagnostics_every = 0.5 (default)") !=
             std::string::npos);
  const auto short_window = error_of({"equilibrium.enabled=true", "equilibrium.window=2.5"});
  BOOST_TEST(short_window.find("must be >= equilibrium.check_every = 5.0 (default)") !=
             std::string::npos);
  // With equilibrium off its keys are unused, and they do not constrain the output cadence.
  BOOST_TEST(error_of({"equilibrium.check_every=0.75"}).empty());
  BOOST_TEST(error_of({"output.diagnostics_every=0.3"}).empty());
  BOOST_TEST(error_of({"equilibrium.kinetic_tol=0"}).find("(0, 1)") != std::string::npos);
  BOOST_TEST(error_of({"equilibrium.colour=1"}).find("colour") != std::string::npos);
}

// equilibrium_sample's "drop": a liquid denser than the critical density (rho_c = 1/(3 beta) =
// 2/3 here) inside the box (R < L/2), in a vapor less dense than rho_c. An evaporated box, whose
// "liquid" core is at vapor density and whose equimolar R exceeds L/2 (R = 121 in a box of 60,
// measured: docs/paper_sweep.md), is not a drop.
BOOST_AUTO_TEST_CASE(a_drop_is_a_liquid_inside_the_box_in_its_vapor) {
  const VanDerWaals eos{1.0, 2.0, 0.5};
  DropAnalysis a;
  a.box_length = 60.0;
  a.vapor_present = true;
  a.liquid.rho = 1.61;
  a.liquid.T = a.vapor.T = 0.64;
  a.vapor.rho = 0.02;
  a.R_equimolar = 11.7;
  BOOST_TEST(equilibrium_sample(a, 0.1, 720.0, 0.64, eos).drop);
  auto evaporated = a;
  evaporated.liquid.rho = 0.071;
  evaporated.vapor.rho = 0.063;
  evaporated.R_equimolar = 121.0;
  BOOST_TEST(!equilibrium_sample(evaporated, 0.1, 720.0, 0.82, eos).drop);
  auto outside = a;
  outside.R_equimolar = 30.0; // L/2: the drop touches its periodic images
  BOOST_TEST(!equilibrium_sample(outside, 0.1, 720.0, 0.64, eos).drop);
  auto dense_vapor = a;
  dense_vapor.vapor.rho = 0.7; // above rho_c: no vapor phase
  BOOST_TEST(!equilibrium_sample(dense_vapor, 0.1, 720.0, 0.64, eos).drop);
  auto no_vapor = a;
  no_vapor.vapor_present = false;
  BOOST_TEST(!equilibrium_sample(no_vapor, 0.1, 720.0, 0.64, eos).drop);
}

// A vapor that still condenses is not in equilibrium, even with the liquid settled: rho_v falling
// 2 % over the window ((max - min)/mean = 0.02 > drift_rho_vapor = 0.01) is unmet; once it is flat
// the criterion holds after one more window.
BOOST_AUTO_TEST_CASE(a_drifting_vapor_is_not_in_equilibrium) {
  EquilibriumMonitor m(spec());
  for (int k = 0; k <= 10; ++k) {
    EquilibriumSample s = settled(5.0 * k);
    s.rho_vapor = 0.019 * (1.0 - 0.002 * k);
    BOOST_TEST(!m.add(s));
  }
  BOOST_TEST(m.status().unmet == "drift_rho_vapor");
  BOOST_TEST(m.status().drift_rho_vapor == 0.02 / 0.99, boost::test_tools::tolerance(1e-9));
  const double flat = 0.019 * 0.98;
  int k = 11;
  for (; k <= 40; ++k) {
    EquilibriumSample s = settled(5.0 * k);
    s.rho_vapor = flat;
    if (m.add(s))
      break;
  }
  // The drifting sample at t = 5 j is 0.2 (10 - j) % above the flat value: relative to the
  // window's mean, j = 5 spreads it by 1.02 % (> 1 %), j = 6 by 0.82 %. So the first window that
  // holds starts at t = 30 and ends at t = 80.
  BOOST_TEST(m.status().reached);
  BOOST_TEST(5.0 * k == 80.0);
}
