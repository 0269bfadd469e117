// Drop analysis and plots on synthetic snapshots with a known answer.
//
// The drop: one particle placed uniformly at random in each cell of a square lattice (spacing a;
// jitter 0.5 a, i.e. stratified random sampling) in a periodic box, density
//   rho(r) = rho_v + (rho_l - rho_v)/2 (1 - tanh((r - R0)/w))
// about a center near a box corner, so the drop wraps through both periodic boundaries. Each
// particle carries m_j = rho(x_j) a^2, so that particle masses and SPH densities describe the same
// field (Σ m_j is a lattice quadrature of ∫ rho dA). p and T are the known bulk values (plus small
// uniform noise on p), switched at r = R0.
#define BOOST_TEST_MODULE analysis
#include <boost/test/unit_test.hpp>

#include "vdwsph/analysis/drop_analysis.hpp"
#include "vdwsph/analysis/plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <unistd.h>

namespace {

using namespace vdw;

struct DropSpec {
  double L = 60.0, a = 0.5, jitter = 0.5; // jitter: half-width of the uniform offset, in units of a
  double cx = 2.0, cy = 57.5;             // 2 and 2.5 from the walls: the drop wraps
  double R0 = 12.0, w = 1.5;
  double rho_l = 1.60, rho_v = 0.023;
  double p_l = 0.030, p_v = 0.0136, p_noise = 1e-3; // p_noise: half-width of uniform noise
  double T_l = 0.64, T_v = 0.64;
  double h = 1.5;       // smoothing length of every particle (3 a)
  double r_cut = 1e300; // particles beyond this distance from the center are left out
  unsigned seed = 12345;
};

double profile(const DropSpec &d, double r) {
  return d.rho_v + 0.5 * (d.rho_l - d.rho_v) * (1.0 - std::tanh((r - d.R0) / d.w));
}

double min_image(double x, double L) { return x - L * std::nearbyint(x / L); }

Snapshot make_drop(const DropSpec &d) {
  Snapshot s;
  s.time = 12.5;
  s.box_length = d.L;
  std::mt19937 gen(d.seed);
  std::uniform_real_distribution<double> jit(-d.jitter * d.a, d.jitter * d.a);
  std::uniform_real_distribution<double> noise(-d.p_noise, d.p_noise);
  const int n = static_cast<int>(std::lround(d.L / d.a));
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) {
      double x = (i + 0.5) * d.a + jit(gen), y = (k + 0.5) * d.a + jit(gen);
      x -= d.L * std::floor(x / d.L);
      y -= d.L * std::floor(y / d.L);
      const double r = std::hypot(min_image(x - d.cx, d.L), min_image(y - d.cy, d.L));
      const double pn = noise(gen);
      if (r > d.r_cut)
        continue;
      const double rho = profile(d, r);
      s.x.push_back(x);
      s.y.push_back(y);
      s.vx.push_back(0.0);
      s.vy.push_back(0.0);
      s.rho.push_back(rho);
      s.p.push_back((r < d.R0 ? d.p_l : d.p_v) + pn);
      s.T.push_back(r < d.R0 ? d.T_l : d.T_v);
      s.u.push_back(0.0);
      s.h.push_back(d.h);
      s.mass.push_back(rho * d.a * d.a);
    }
  return s;
}

// Eq. 27 on the continuous profile: R^2 = -1/(rho_l - rho_v) ∫_0^∞ r^2 rho'(r) dr with
// rho' = -(rho_l - rho_v)/(2w) sech^2((r - R0)/w). Composite Simpson on [0, R0 + 40 w] with 40000
// intervals: the integrand is analytic and varies on the scale w = 1.5 >> h_quad = 0.014, so the
// O(h^4) error is ~1e-12; the truncated tail is ~e^-80.
double equimolar_exact(const DropSpec &d) {
  auto f = [&](double r) {
    const double c = std::cosh((r - d.R0) / d.w);
    return r * r / (2.0 * d.w * c * c);
  };
  const int m = 40000;
  const double b = d.R0 + 40.0 * d.w, hq = b / m;
  double s = f(0.0) + f(b);
  for (int i = 1; i < m; ++i)
    s += f(i * hq) * (i % 2 ? 4.0 : 2.0);
  return std::sqrt(s * hq / 3.0);
}

Thermodynamics thermo() { return Thermodynamics(VanDerWaals{}); }

// Particles with rho above the midpoint are exactly those inside r = R0 (the midpoint of the
// tanh). Whether a cell's particle falls inside is random only for the N_b ≈ 2 pi R0 (2 j a) / a^2
// ≈ 150 cells within j a of the circle; each is in with probability ~1/2 and moves the centroid by
// R0 cos(phi) m_b / M, m_b ≈ (rho_l/2) a^2, M ≈ rho_l pi R0^2, so per axis
// sigma_c ≈ sqrt(N_b / 8) a^2 / (2 pi R0) ≈ 0.014 (40 seeds: largest error 0.038). 5 sigma_c:
constexpr double kCenterTol = 0.07;

// R from the shell profile: the shells' particle means are exact area means (Eq. 27 by parts is
// summed exactly per shell) up to sampling noise. A shell holds N_i ≈ 2 pi R0 dr / a^2 ≈ 150
// particles of a field that varies by |rho'| dr ≈ (rho_l - rho_v) dr / (2w) across it, so its mean
// scatters by |rho'| dr / sqrt(12 N_i) ≈ 0.006; weighted by (r_{i+1}^2 - r_i^2) / (rho_l - rho_v)
// ≈ 2 R0 dr / 1.58 and summed over the ~3 effective interface shells that is delta(R^2) ≈ 0.08,
// sigma_R ≈ 0.0035. The mass count, a stratified quadrature of ∫ rho dA, has the same order
// (40 seeds: rms 0.0038 profile, 0.0044 mass, largest 0.012). 0.02 ≈ 5 sigma_R for each estimate,
// 0.025 ≈ 4 sigma for their difference; both well below the curvature shift
// R - R0 ≈ pi^2 w^2 / (24 R0) ≈ 0.077 that the comparison with Eq. 27 is meant to resolve.
constexpr double kRadiusTol = 0.02;
constexpr double kRadiusDiffTol = 0.025;

} // namespace

BOOST_AUTO_TEST_CASE(exact_equimolar_radius_matches_closed_form) {
  // ∫_{-∞}^{∞} (R0 + w u)^2 sech^2(u) du / 2 = R0^2 + w^2 pi^2 / 12 (∫ u^2 sech^2 u du = pi^2/6);
  // the lower limit r = 0 (u = -R0/w = -8) cuts off ∫ 2 e^{2u} (R0 + w u)^2 du, where the square
  // vanishes at the cut: ~ w^2 e^{-16} / R0^2 ~ 1e-9 relative.
  const DropSpec d;
  const double closed =
      std::sqrt(d.R0 * d.R0 + std::numbers::pi * std::numbers::pi * d.w * d.w / 12.0);
  BOOST_TEST(equimolar_exact(d) == closed, boost::test_tools::tolerance(1e-6));
  BOOST_TEST(equimolar_exact(d) - d.R0 > 3.0 * kRadiusTol); // the shift is resolvable
}

BOOST_AUTO_TEST_CASE(center_wraps_and_lands_on_the_placed_center) {
  const DropSpec d;
  const DropAnalysis a = analyze_drop(make_drop(d), thermo());
  BOOST_TEST_MESSAGE("center = (" << a.center_x << ", " << a.center_y << ")");
  BOOST_TEST(std::abs(min_image(a.center_x - d.cx, d.L)) < kCenterTol);
  BOOST_TEST(std::abs(min_image(a.center_y - d.cy, d.L)) < kCenterTol);
  BOOST_TEST(a.center_x >= 0.0);
  BOOST_TEST(a.center_x < d.L);
  BOOST_TEST(a.center_y >= 0.0);
  BOOST_TEST(a.center_y < d.L);
}

BOOST_AUTO_TEST_CASE(equimolar_radius_recovers_eq27_of_the_continuous_profile) {
  const DropSpec d;
  const Snapshot s = make_drop(d);
  const DropAnalysis a = analyze_drop(s, thermo());
  const double R_exact = equimolar_exact(d);
  BOOST_TEST_MESSAGE("R0 = " << d.R0 << "  R_exact = " << R_exact << "  R_profile = "
                             << a.R_equimolar << "  R_mass = " << a.R_equimolar_mass);
  BOOST_TEST(std::abs(a.R_equimolar - R_exact) < kRadiusTol);
  BOOST_TEST(std::abs(a.R_equimolar_mass - R_exact) < kRadiusTol);
  BOOST_TEST(std::abs(a.R_equimolar - a.R_equimolar_mass) < kRadiusDiffTol);
  // By-parts boundary term r_max^2 (rho(r_max) - rho_v)/(rho_l - rho_v): the outermost shell holds
  // rho_v + (rho_l - rho_v) e^{-2 (29.75 - 12)/1.5} ≈ rho_v + 1e-10 and the ring mean the same to
  // 1e-8 (the ring's own tail), so the term is below 900 * 1e-8 / 1.58 ≈ 6e-6.
  BOOST_TEST(std::abs(a.R2_boundary_term) < 1e-5);
}

BOOST_AUTO_TEST_CASE(profile_shells_cover_the_box_and_hold_the_bulk_values) {
  const DropSpec d;
  const Snapshot s = make_drop(d);
  const DropAnalysis a = analyze_drop(s, thermo());
  BOOST_TEST(a.profile.size() == 60u); // r_max = L/2 = 30, dr = 0.5
  std::size_t total = 0;
  for (const ProfileRow &r : a.profile)
    total += r.count;
  // Every particle within r_max = 30 of the center is in a shell: the disk of radius L/2 holds
  // about pi/4 of the 14400 lattice sites (lattice counting error ~ perimeter / a = 380).
  BOOST_TEST(std::abs(static_cast<double>(total) - std::numbers::pi / 4.0 * 14400.0) < 400.0);
  BOOST_TEST(a.profile[10].r_mid == 5.25);
  // Shell at r = 5.25: tanh tail (rho_l - rho_v) e^{-2 (R0 - r)/w} ≈ 2e-4, plus the spread over the
  // shell (same order). Shell at r = 20.25: tail (rho_l - rho_v) e^{-2 (20 - 12)/1.5} ≈ 4e-5.
  BOOST_TEST(std::abs(a.profile[10].rho - d.rho_l) < 1e-3);
  BOOST_TEST(std::abs(a.profile[40].rho - d.rho_v) < 1e-4);
  // p noise is uniform ±1e-3; a shell mean is within that bound.
  BOOST_TEST(std::abs(a.profile[10].p - d.p_l) < d.p_noise);
  // Mean of ~100 equal values: summation round-off below n eps ~ 1e-14.
  BOOST_TEST(a.profile[10].T == d.T_l, boost::test_tools::tolerance(1e-13));
}

BOOST_AUTO_TEST_CASE(liquid_and_vapor_averages_and_young_laplace) {
  const DropSpec d;
  const DropAnalysis a = analyze_drop(make_drop(d), thermo());
  BOOST_TEST_MESSAGE(format_report(a));
  // Default circle: 0.35 R ≈ 4.2, about pi 4.2^2 / a^2 ≈ 220 particles.
  BOOST_TEST(a.r_liquid == 0.35 * a.R_equimolar, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(a.liquid.count > 150u);
  BOOST_TEST(a.liquid.count < 300u);
  // Ring [27, 29]: area 2 pi 28 * 2 ≈ 352, ≈ 1400 particles.
  BOOST_TEST(a.vapor_present);
  BOOST_TEST(a.vapor_r_inner == 27.0);
  BOOST_TEST(a.vapor_r_outer == 29.0);
  BOOST_TEST(a.vapor.count > 1200u);
  BOOST_TEST(a.vapor.count < 1600u);
  // Bulk densities: tanh tail at r = 4.2 is (rho_l - rho_v) e^{-2 (12 - 4.2)/1.5} ≈ 5e-5.
  BOOST_TEST(std::abs(a.liquid.rho - d.rho_l) < 1e-4);
  // Ring: tail (rho_l - rho_v) e^{-2 (27 - 12)/1.5} ≈ 3e-9.
  BOOST_TEST(std::abs(a.vapor.rho - d.rho_v) < 1e-8);
  // Mean of n uniform(±e) draws: standard error e / sqrt(3 n); 5 of them bound it.
  const double se_l = d.p_noise / std::sqrt(3.0 * a.liquid.count);
  const double se_v = d.p_noise / std::sqrt(3.0 * a.vapor.count);
  BOOST_TEST(std::abs(a.liquid.p - d.p_l) < 5.0 * se_l);
  BOOST_TEST(std::abs(a.vapor.p - d.p_v) < 5.0 * se_v);
  // The reported standard error estimates se; its relative scatter is 1/sqrt(2(n-1)) < 6 %.
  BOOST_TEST(a.liquid.p_err == se_l, boost::test_tools::tolerance(0.25));
  BOOST_TEST(a.vapor.p_err == se_v, boost::test_tools::tolerance(0.25));
  // Means of n equal values: summation round-off below n eps (n ≈ 1400 -> 3e-13).
  BOOST_TEST(a.liquid.T == d.T_l, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(a.vapor.T == d.T_v, boost::test_tools::tolerance(1e-12));
  // Young-Laplace against the planted values: Δp within 5 (se_l + se_v) of p_l - p_v; sigma =
  // R Δp (2D) and the printed Eq. 26's R Δp / 2 with R within kRadiusTol of R_exact; the standard
  // error of sigma is R_exact sqrt(se_l^2 + se_v^2), within the 25 % scatter of the p_err above.
  const double sigma_true = equimolar_exact(d) * (d.p_l - d.p_v);
  const double tol = kRadiusTol * (d.p_l - d.p_v) + equimolar_exact(d) * 5.0 * (se_l + se_v);
  BOOST_TEST(std::abs(a.delta_p - (d.p_l - d.p_v)) < 5.0 * (se_l + se_v));
  BOOST_TEST(std::abs(a.sigma - sigma_true) < tol);
  BOOST_TEST(std::abs(a.sigma_paper_eq26 - 0.5 * sigma_true) < 0.5 * tol);
  BOOST_TEST(a.sigma_err == equimolar_exact(d) * std::hypot(se_l, se_v),
             boost::test_tools::tolerance(0.25));
}

BOOST_AUTO_TEST_CASE(explicit_liquid_radius_and_small_min_count) {
  DropSpec d;
  AnalysisOptions o;
  o.r_liquid = 2.0;
  const DropAnalysis a = analyze_drop(make_drop(d), thermo(), o);
  BOOST_TEST(a.r_liquid == 2.0);
  // pi 2^2 / a^2 ≈ 50 particles (lattice counting error ~ perimeter / a ≈ 25).
  BOOST_TEST(a.liquid.count > 25u);
  BOOST_TEST(a.liquid.count < 75u);

  // A tiny drop: the circle 0.35 R ≈ 0.7 holds ~6 particles, so it grows to the 10th nearest
  // (positions are random, so there are no ties at that radius).
  d.R0 = 2.0;
  d.w = 0.5;
  const DropAnalysis b = analyze_drop(make_drop(d), thermo());
  BOOST_TEST(b.liquid.count == 10u);
  BOOST_TEST(b.r_liquid > 0.35 * b.R_equimolar);
}

// The references are the thermodynamics at the liquid's temperature (the vapor is planted 0.02
// warmer, so that the wrong phase's T fails), and each derived number is checked against the raw
// equation of state or the planted drop, not against the formula that produced it.
BOOST_AUTO_TEST_CASE(binodal_reference_comes_from_thermodynamics) {
  DropSpec d;
  d.T_v = d.T_l + 0.02;
  const Thermodynamics th = thermo();
  const DropAnalysis a = analyze_drop(make_drop(d), th);
  BOOST_TEST(a.subcritical);
  const CoexistencePoint b = th.binodal(a.liquid.T);
  const SpinodalPoint sp = th.spinodal(a.liquid.T);
  BOOST_TEST(a.liquid.T == d.T_l, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(a.binodal_rho_liquid == b.rho_liquid);
  BOOST_TEST(a.binodal_rho_vapor == b.rho_vapor);
  BOOST_TEST(a.binodal_p == b.p_coex);
  BOOST_TEST(a.spinodal_rho_low == sp.rho_low);
  BOOST_TEST(a.spinodal_rho_high == sp.rho_high);
  // Against the planted liquid density (liquid.rho is within 1e-4 of it, first test above).
  BOOST_TEST(std::abs(a.rel_dev_rho_liquid - (d.rho_l - b.rho_liquid) / b.rho_liquid) <=
             1e-4 / b.rho_liquid);
  BOOST_TEST(std::abs(a.rel_dev_rho_vapor - (d.rho_v - b.rho_vapor) / b.rho_vapor) <=
             1e-8 / b.rho_vapor);
  // The Laplace-expected density lies on the liquid branch of the isotherm at the liquid's
  // pressure: the raw EOS gives that pressure back (relative 1e-12: a root solved to round-off,
  // conditioned by p / (rho dp/drho) ~ 10 at these densities).
  const VanDerWaals eos{};
  BOOST_TEST(a.rho_liquid_laplace_expected > a.spinodal_rho_high);
  BOOST_TEST(eos.pressure(a.rho_liquid_laplace_expected, a.liquid.T) == a.liquid.p,
             boost::test_tools::tolerance(1e-12));
  // The linearisation rho_b (1 + kappa_T (p_l - p_coex)) with kappa_T = 1/(rho dp/drho)_T from
  // the raw EOS (Eq. 25's c_T^2).
  const double kappa = 1.0 / (b.rho_liquid * eos.c_isothermal_sq(b.rho_liquid, a.liquid.T));
  BOOST_TEST(a.rho_liquid_compressibility_expected ==
                 b.rho_liquid * (1.0 + kappa * (a.liquid.p - b.p_coex)),
             boost::test_tools::tolerance(1e-12));
  // The linearisation and the exact isotherm agree to second order in (p_l - p_coex): here
  // kappa Δp ~ 0.05 * 0.016 ~ 1e-3, so they differ by ~1e-6 relative; 1e-4 is generous.
  BOOST_TEST(a.rho_liquid_compressibility_expected == a.rho_liquid_laplace_expected,
             boost::test_tools::tolerance(1e-4));
  BOOST_TEST(a.reference_note.empty());
}

BOOST_AUTO_TEST_CASE(supercritical_liquid_is_flagged_not_thrown) {
  DropSpec d;
  d.T_l = d.T_v = 1.3; // > T_c = 32/27
  DropAnalysis a;
  BOOST_REQUIRE_NO_THROW(a = analyze_drop(make_drop(d), thermo()));
  BOOST_TEST(!a.subcritical);
  BOOST_TEST(std::isnan(a.binodal_rho_liquid));
  BOOST_TEST(std::isnan(a.rho_liquid_laplace_expected));
  BOOST_TEST(!a.reference_note.empty());
  BOOST_TEST(to_json(a)["binodal_p"].is_null());
}

BOOST_AUTO_TEST_CASE(no_vapor_is_reported_absent) {
  DropSpec d;
  d.rho_v = 0.0;
  d.r_cut = d.R0 + 6.0 * d.w; // nothing in the ring [27, 29]
  const DropAnalysis a = analyze_drop(make_drop(d), thermo());
  BOOST_TEST(!a.vapor_present);
  BOOST_TEST(a.vapor.count == 0u);
  BOOST_TEST(std::isnan(a.vapor.rho));
  BOOST_TEST(std::isnan(a.vapor.p));
  BOOST_TEST(std::isnan(a.sigma));
  BOOST_TEST(std::isnan(a.rel_dev_rho_vapor));
  // With rho_v = 0 the equimolar radius still follows Eq. 27 (the cut at R0 + 6w drops a
  // (rho_l/2) e^{-12} tail, ~1e-5 of the mass).
  BOOST_TEST(std::abs(a.R_equimolar - equimolar_exact(d)) < kRadiusTol);
  const nlohmann::json j = to_json(a);
  BOOST_TEST(j["vapor_present"] == false);
  BOOST_TEST(j["rho_vapor"].is_null());
  BOOST_TEST(j["sigma"].is_null());
  BOOST_TEST(j["n_vapor"] == 0);

  // Four particles in the ring are still "absent" (min_vapor_particles = 5).
  Snapshot s = make_drop(d);
  for (int i = 0; i < 4; ++i) {
    const double phi = 0.3 + i;
    s.x.push_back(std::fmod(d.cx + 28.0 * std::cos(phi) + d.L, d.L));
    s.y.push_back(std::fmod(d.cy + 28.0 * std::sin(phi) + d.L, d.L));
    for (auto *v : {&s.vx, &s.vy, &s.u})
      v->push_back(0.0);
    s.rho.push_back(0.01);
    s.p.push_back(0.006);
    s.T.push_back(0.64);
    s.h.push_back(1.5);
    s.mass.push_back(0.0025);
  }
  const DropAnalysis b = analyze_drop(s, thermo());
  BOOST_TEST(b.vapor.count == 4u);
  BOOST_TEST(!b.vapor_present);
}

BOOST_AUTO_TEST_CASE(json_csv_and_report) {
  const DropSpec d;
  const DropAnalysis a = analyze_drop(make_drop(d), thermo());
  const nlohmann::json j = to_json(a);
  for (const char *key : {"time",
                          "T_liquid",
                          "T_vapor",
                          "rho_liquid",
                          "rho_vapor",
                          "p_liquid",
                          "p_vapor",
                          "R_equimolar",
                          "sigma",
                          "sigma_paper_eq26",
                          "binodal_rho_liquid",
                          "binodal_rho_vapor",
                          "binodal_p",
                          "rel_dev_rho_liquid",
                          "rel_dev_rho_vapor",
                          "rho_liquid_laplace_expected",
                          "center_x",
                          "center_y",
                          "n_liquid",
                          "n_vapor",
                          "vapor_present",
                          "rho_liquid_err",
                          "p_liquid_err",
                          "T_liquid_err",
                          "rho_vapor_err",
                          "p_vapor_err",
                          "T_vapor_err"})
    BOOST_TEST(j.contains(key), key);
  BOOST_TEST(j["time"].get<double>() == 12.5);
  BOOST_TEST(j["sigma"].get<double>() == a.sigma);
  BOOST_TEST(j["n_liquid"].get<std::size_t>() == a.liquid.count);
  BOOST_TEST(j["profile"].size() == a.profile.size());

  const auto dir = std::filesystem::temp_directory_path() /
                   ("vdwsph_test_analysis_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto csv = dir / "profiles.csv";
  write_profiles_csv(csv, a);
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  BOOST_TEST(line == "r_mid,count,rho,p,T");
  std::size_t rows = 0;
  while (std::getline(in, line))
    ++rows;
  BOOST_TEST(rows == a.profile.size());
  BOOST_CHECK_THROW(write_profiles_csv(dir / "no_such_dir" / "x.csv", a), std::runtime_error);

  const std::string rep = format_report(a);
  BOOST_TEST(rep.find("sigma") != std::string::npos);
  BOOST_TEST(rep.find("vapor absent") == std::string::npos);
}

BOOST_AUTO_TEST_CASE(bad_input_is_rejected) {
  const DropSpec d;
  Snapshot s = make_drop(d);
  AnalysisOptions o;
  o.shell_width = 0.0;
  BOOST_CHECK_THROW(analyze_drop(s, thermo(), o), std::invalid_argument);
  o = {};
  o.r_max = 31.0; // > L/2: shells would wrap
  BOOST_CHECK_THROW(analyze_drop(s, thermo(), o), std::invalid_argument);
  o = {};
  o.vapor_r_inner = 29.0;
  o.vapor_r_outer = 28.0;
  BOOST_CHECK_THROW(analyze_drop(s, thermo(), o), std::invalid_argument);
  s.p.pop_back();
  BOOST_CHECK_THROW(analyze_drop(s, thermo()), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(density_field_conserves_mass_and_recovers_bulk_density) {
  // On the regular lattice (no jitter) the SPH sum Σ_j a^2 W(x - x_j, 3a) lies in [0.998, 1.003]
  // for every offset (scanned separately); random positions would add ~10 % noise at h = 3a.
  DropSpec d;
  d.jitter = 0.0;
  const Snapshot s = make_drop(d);
  const DensityGrid g = render_density_field(s, 200);
  double m_grid = 0.0, m_part = 0.0;
  for (double v : g.values)
    m_grid += v * g.cell() * g.cell();
  for (double m : s.mass)
    m_part += m;
  // Σ_cells Δ^2 W(|c - x_j|, h) is the midpoint rule for ∫ W = 1; at h / Δ = 1.5 / 0.3 = 5 it lies
  // in [0.99984, 1.00028] for every offset of the particle in its cell (scanned separately).
  BOOST_TEST(m_grid == m_part, boost::test_tools::tolerance(3e-4));
  // Grid cell nearest the drop center (the drop wraps there): lattice-sum error 3e-3, tanh tail
  // 1e-16. Opposite point of the box: vapor, same lattice-sum error.
  const int ic = static_cast<int>(d.cx / g.cell()), kc = static_cast<int>(d.cy / g.cell());
  BOOST_TEST(g(ic, kc) == d.rho_l, boost::test_tools::tolerance(3.5e-3));
  BOOST_TEST(g((ic + 100) % 200, (kc + 100) % 200) == d.rho_v,
             boost::test_tools::tolerance(3.5e-3));
  Snapshot bad = s;
  bad.h.clear();
  BOOST_CHECK_THROW(render_density_field(bad, 200), std::invalid_argument);
}

namespace {
bool is_png(const std::filesystem::path &p) {
  std::ifstream in(p, std::ios::binary);
  unsigned char sig[8] = {};
  in.read(reinterpret_cast<char *>(sig), 8);
  const unsigned char want[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  return in.gcount() == 8 && std::equal(sig, sig + 8, want);
}
} // namespace

BOOST_AUTO_TEST_CASE(plots_write_png_files) {
  if (!gnuplot_available()) {
    BOOST_TEST_MESSAGE("gnuplot not on PATH: skipping the PNG checks");
    return;
  }
  const DropSpec d;
  const Snapshot s = make_drop(d);
  const Thermodynamics th = thermo();
  const DropAnalysis a = analyze_drop(s, th);
  const auto dir =
      std::filesystem::temp_directory_path() / ("vdwsph_test_plots_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::filesystem::path pngs[] = {plot_particles(s, dir), plot_density_field(s, dir),
                                        plot_profiles(a, dir), plot_phase_diagram(a, th, dir)};
  for (const auto &p : pngs) {
    BOOST_TEST(is_png(p), p.string());
    auto stem = p;
    BOOST_TEST(std::filesystem::exists(stem.replace_extension(".gp")), stem.string());
    BOOST_TEST(std::filesystem::exists(stem.replace_extension(".dat")), stem.string());
  }
  BOOST_CHECK_THROW(plot_particles(s, dir, "bad name;rm"), std::invalid_argument);

  // Absent vapor and a supercritical liquid leave NaNs in the analysis; the scripts must still run.
  DropSpec dry;
  dry.rho_v = 0.0;
  dry.r_cut = dry.R0 + 6.0 * dry.w;
  const DropAnalysis b = analyze_drop(make_drop(dry), th);
  DropSpec hot;
  hot.T_l = hot.T_v = 1.3;
  const DropAnalysis c = analyze_drop(make_drop(hot), th);
  BOOST_TEST(is_png(plot_profiles(b, dir, "profiles_dry")));
  BOOST_TEST(is_png(plot_phase_diagram(b, th, dir, "phase_dry")));
  BOOST_TEST(is_png(plot_profiles(c, dir, "profiles_hot")));
  BOOST_TEST(is_png(plot_phase_diagram(c, th, dir, "phase_hot")));
}

BOOST_AUTO_TEST_CASE(missing_gnuplot_is_a_clear_error_and_keeps_the_script) {
  const char *old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  ::setenv("PATH", "/nonexistent-vdwsph-test", 1);
  const DropSpec d;
  const DropAnalysis a = analyze_drop(make_drop(d), thermo());
  const auto dir =
      std::filesystem::temp_directory_path() / ("vdwsph_test_noplot_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  bool named = false;
  try {
    plot_profiles(a, dir);
  } catch (const std::runtime_error &e) {
    named = std::string(e.what()).find("gnuplot") != std::string::npos;
  }
  ::setenv("PATH", saved.c_str(), 1);
  BOOST_TEST(named);
  BOOST_TEST(std::filesystem::exists(dir / "profiles.gp"));
  BOOST_TEST(std::filesystem::exists(dir / "profiles.dat"));
  BOOST_TEST(!std::filesystem::exists(dir / "profiles.png"));
}

// The vapor by mass count: the mass beyond r_c over the box area outside that circle. In the
// synthetic drop the masses are a stratified quadrature of rho_v over that region; the ~2 pi r_c /
// a = 260 cells cut by the circle are each in or out at random, so the counted mass scatters by
// about rho_v a^2 sqrt(260 / 12) = 1.2 rho_v over rho_v (L^2 - pi r_c^2) = 2200 rho_v: 5e-4
// relative. 3e-3 is 6 of those. The tanh tail at r_c = R0 + 6 w is e^-12 of rho_l: below 1e-5 of
// rho_v. Without an explicit r_c the default is R + the mean H of the vapor ring's particles.
BOOST_AUTO_TEST_CASE(vapor_by_mass_count_recovers_the_vapor_density) {
  DropSpec d;
  Snapshot s = make_drop(d);
  AnalysisOptions o;
  o.vapor_count_r_inner = d.R0 + 6.0 * d.w;
  const DropAnalysis a = analyze_drop(s, thermo(), o);
  BOOST_TEST(a.vapor_count_r_inner == d.R0 + 6.0 * d.w);
  BOOST_TEST(a.rho_vapor_count == d.rho_v, boost::test_tools::tolerance(3e-3));
  // No H in the snapshot: no default radius, and the count is NaN rather than a guess.
  BOOST_TEST(std::isnan(analyze_drop(s, thermo()).rho_vapor_count));
  s.H.assign(s.size(), 9.0);
  const DropAnalysis b = analyze_drop(s, thermo());
  BOOST_TEST(b.vapor_count_r_inner == b.R_equimolar + 9.0, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(b.rho_vapor_count == d.rho_v, boost::test_tools::tolerance(3e-3));
}

// Young-Laplace with the momentum equation's pressure p_rep - alpha rho rho^H. With rho^H = rho
// it is the vdW pressure, so sigma_dynamic = sigma to round-off; lowering rho^H by a fraction
// delta in the liquid circle raises p_l by alpha <rho^2> delta there, and sigma by R times that
// (the circle holds only bulk liquid: the tanh tail at r < 0.35 R0 is below 1e-9).
BOOST_AUTO_TEST_CASE(dynamic_pressure_uses_the_long_range_density) {
  DropSpec d;
  Snapshot s = make_drop(d);
  s.rho_long = s.rho;
  const DropAnalysis a = analyze_drop(s, thermo());
  BOOST_TEST(a.sigma_dynamic == a.sigma, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(a.p_liquid_dynamic == a.liquid.p, boost::test_tools::tolerance(1e-12));
  const double delta = 0.01, alpha = thermo().eos().alpha;
  double sum_rho2 = 0.0;
  std::size_t count = 0;
  for (std::size_t j = 0; j < s.size(); ++j) {
    const double r =
        std::hypot(min_image(s.x[j] - a.center_x, d.L), min_image(s.y[j] - a.center_y, d.L));
    if (r <= a.r_liquid) {
      s.rho_long[j] *= 1.0 - delta;
      sum_rho2 += s.rho[j] * s.rho[j];
      ++count;
    }
  }
  BOOST_TEST_REQUIRE(count == a.liquid.count);
  const DropAnalysis b = analyze_drop(s, thermo());
  const double shift = alpha * delta * sum_rho2 / static_cast<double>(count);
  BOOST_TEST(b.p_liquid_dynamic - b.liquid.p == shift, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(b.sigma_dynamic - b.sigma == b.R_equimolar * shift,
             boost::test_tools::tolerance(1e-9));
}
