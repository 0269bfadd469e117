// Tests of include/vdwsph/analysis/finite_drop_theory.hpp: the radially symmetric drop of the
// non-local functional in a disc (docs/finite_drop_theory.md). The large-drop limit against the
// flat binodal, the 2D Kelvin shift and the planar non-local sigma; second-order grid convergence;
// mass conservation; the two routes to sigma; the wall treatment; which states have a drop.
#define BOOST_TEST_MODULE finite_drop_theory
#include <boost/test/unit_test.hpp>

#include "vdwsph/analysis/finite_drop_theory.hpp"
#include "vdwsph/analysis/interface_theory.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace {

using namespace vdw;
constexpr double pi = std::numbers::pi;

const Thermodynamics th{VanDerWaals{1.0, 2.0, 0.5}};
constexpr double K = 0.1, H = 6.24;
// cases/default_drop.toml: 900 particles of m = 0.8 in a periodic square of side 60.
constexpr double kN = 900.0, kL = 60.0;

double rel(double a, double b) { return std::fabs(a - b) / std::fabs(b); }

// A drop of the flat lever-rule radius R in a disc of radius 1.3 R (vapor region 0.3 R wide).
FiniteDropRichardson big_drop(double T, double R, KernelType kernel) {
  const CoexistencePoint c = th.binodal(T);
  const double A = pi * 1.69 * R * R;
  const double M = pi * R * R * c.rho_liquid + (A - pi * R * R) * c.rho_vapor;
  FiniteDropOptions o;
  o.kernel = kernel;
  o.dr = H / 8.0;
  return finite_drop_richardson(th, T, K, H, M, A, o);
}

// The large-drop limit at T: sigma -> planar sigma like 1/R, the centre on the flat liquid plus the
// Kelvin shift, the vapor's chemical potential and density on the 2D Kelvin law.
void check_large_drop_limit(double T, KernelType kernel) {
  const double sigma_planar = planar_interface_nonlocal(th, T, K, H, 0.0, kernel).sigma;
  const CoexistencePoint c = th.binodal(T);
  const double mu_coex = th.chemical_potential(c.rho_vapor, T);
  double dsigma[2] = {0.0, 0.0}, dlaplace[2] = {0.0, 0.0};
  const double radii[2] = {100.0, 200.0};
  for (int k = 0; k < 2; ++k) {
    const FiniteDropRichardson d = big_drop(T, radii[k], kernel);
    BOOST_TEST_REQUIRE(d.drop_exists);
    const FiniteDropValues &v = d.value;
    dsigma[k] = v.sigma_tension - sigma_planar;
    dlaplace[k] = v.sigma_laplace - sigma_planar;
    // The equimolar and the tension surface differ by the Tolman length, a fraction of the
    // interface width: their sigmas differ at second order in it, (dR)^2 dp / (2 R).
    BOOST_TEST(rel(v.sigma_equimolar, v.sigma_tension) < 1e-5);

    // 2D Laplace + Gibbs-Duhem: (rho_l - rho_v) dmu = sigma / R to first order in dmu. The
    // neglected terms: sigma_s R_e/(sigma_planar R_s) - 1 (curvature of sigma, Tolman) and the
    // second order of p(mu), (1/2)(rho_l' - rho_v') dmu / (rho_l - rho_v) with rho' =
    // rho/(dp/drho).
    const KelvinShift ks = kelvin_shift(th, T, sigma_planar, v.R_equimolar);
    const double dmu = v.mu_c - mu_coex;
    const double rl1 = c.rho_liquid / th.dp_drho(c.rho_liquid, T),
                 rv1 = c.rho_vapor / th.dp_drho(c.rho_vapor, T);
    const double eps_mu =
        std::fabs(v.sigma_tension * v.R_equimolar / (sigma_planar * v.R_tension) - 1.0) +
        0.5 * std::fabs(rl1 - rv1) * dmu / (c.rho_liquid - c.rho_vapor);
    BOOST_TEST(dmu > 0.0); // a drop raises the chemical potential: the vapor is supersaturated
    BOOST_TEST(std::fabs(dmu / ks.dmu - 1.0) <= 1.5 * eps_mu + 1e-4);
    // Each phase: the linear Kelvin shift times its second-order factor 1 + (rho''/rho') dmu / 2,
    // rho''/rho' = 1/c^2 - rho p''/c^4 (rho' = drho/dmu, c^2 = dp/drho); left over: eps_mu and the
    // third order (dmu/c^2)^2.
    auto second = [&](double rho) {
      const double c2 = th.dp_drho(rho, T);
      return 1.0 + 0.5 * dmu * (1.0 / c2 - rho * th.d2p_drho2(rho, T) / (c2 * c2));
    };
    auto third = [&](double rho) { return std::pow(dmu / th.dp_drho(rho, T), 2); };
    BOOST_TEST(v.rho_v_bulk > c.rho_vapor);
    BOOST_TEST(std::fabs((v.rho_v_bulk - c.rho_vapor) / ks.drho_v - second(c.rho_vapor)) <=
               1.5 * eps_mu + third(c.rho_vapor));
    // The centre is bulk liquid at mu_c (R >> width) and lies above the flat liquid by Kelvin.
    BOOST_TEST(rel(v.rho_l, v.rho_l_bulk) < 1e-6);
    BOOST_TEST(v.rho_l > c.rho_liquid);
    BOOST_TEST(std::fabs((v.rho_l - c.rho_liquid) / ks.drho_l - second(c.rho_liquid)) <=
               1.5 * eps_mu + third(c.rho_liquid));
  }
  // sigma(R) - sigma_planar ~ delta sigma / R (curvature): it halves when R doubles (0.6 allows the
  // 1/R^2 term), and at R = 200 it is below 2e-3 relative (|delta| < 0.4, a fraction of the width).
  BOOST_TEST(std::fabs(dsigma[1]) < 0.6 * std::fabs(dsigma[0]));
  BOOST_TEST(std::fabs(dsigma[1]) < 2e-3 * sigma_planar);
  // The Young-Laplace route from the centre and edge values converges to the same sigma.
  BOOST_TEST(std::fabs(dlaplace[1]) < 2e-3 * sigma_planar);
}

} // namespace

BOOST_AUTO_TEST_CASE(large_drop_limit_lucy) { check_large_drop_limit(0.7, KernelType::lucy); }
BOOST_AUTO_TEST_CASE(large_drop_limit_lucy_cold) { check_large_drop_limit(0.5, KernelType::lucy); }
BOOST_AUTO_TEST_CASE(large_drop_limit_wendland) {
  check_large_drop_limit(0.7, KernelType::wendland_c2);
}

// The discrete F is O(dr^2) accurate: the observed order log2(|X_h - X_h/2| / |X_h/2 - X_h/4|) of
// every reported scalar is 2 up to the next term's O(dr^2) relative share (ratios 3.98-4.06 at
// dr = H/8), on the paper's default drop.
void check_order(double T, KernelType kernel) {
  FiniteDrop d[3];
  for (int k = 0; k < 3; ++k) {
    FiniteDropOptions o;
    o.kernel = kernel;
    o.dr = H / (8.0 * (1 << k));
    d[k] = finite_drop(th, T, K, H, kN * 0.8, kL * kL, o);
    BOOST_TEST_REQUIRE(d[k].drop_exists);
    BOOST_TEST(d[k].residual < 1e-12);
  }
  auto order = [&](double FiniteDropValues::*f) {
    return std::log2(std::fabs(d[0].v.*f - d[1].v.*f) / std::fabs(d[1].v.*f - d[2].v.*f));
  };
  for (auto f : {&FiniteDropValues::rho_l, &FiniteDropValues::rho_v, &FiniteDropValues::mu_c,
                 &FiniteDropValues::sigma_tension, &FiniteDropValues::sigma_laplace,
                 &FiniteDropValues::R_equimolar}) {
    BOOST_TEST_CONTEXT("T = " << T << ", kernel " << kernel_name(kernel)) {
      BOOST_TEST(order(f) > 1.8);
      BOOST_TEST(order(f) < 2.2);
    }
  }
}
BOOST_AUTO_TEST_CASE(second_order_grid_convergence) {
  check_order(0.5, KernelType::lucy);
  check_order(0.7, KernelType::wendland_c2);
}

// Richardson of (dr, dr/2) agrees with that of (dr/2, dr/4) within its error estimate
// |value - fine| (the estimate is O(dr^2), the extrapolation's error O(dr^4)).
BOOST_AUTO_TEST_CASE(richardson_error_estimate_bounds_the_error) {
  FiniteDropOptions o;
  o.dr = H / 8.0;
  const FiniteDropRichardson a = finite_drop_richardson(th, 0.5, K, H, kN * 0.8, kL * kL, o);
  o.dr = H / 16.0;
  const FiniteDropRichardson b = finite_drop_richardson(th, 0.5, K, H, kN * 0.8, kL * kL, o);
  BOOST_TEST_REQUIRE((a.drop_exists && b.drop_exists));
  BOOST_TEST(std::fabs(a.value.rho_l - b.value.rho_l) < a.error.rho_l);
  BOOST_TEST(std::fabs(a.value.rho_v - b.value.rho_v) < a.error.rho_v);
  BOOST_TEST(std::fabs(a.value.sigma_tension - b.value.sigma_tension) < a.error.sigma_tension);
  BOOST_TEST(std::fabs(a.value.p_v - b.value.p_v) < a.error.p_v);
}

// The mass of the returned profile, summed here over the exact annulus areas, is M to round-off
// (n terms of relative error eps: 1e-13 for n ~ 100-300), for cold, hot and both kernels.
BOOST_AUTO_TEST_CASE(mass_is_conserved_to_round_off) {
  for (KernelType kernel : {KernelType::lucy, KernelType::wendland_c2})
    for (double T : {0.3, 0.7, 0.9}) {
      FiniteDropOptions o;
      o.kernel = kernel;
      o.dr = H / 16.0;
      const double M = kN * 1.0;
      const FiniteDrop d = finite_drop(th, T, K, H, M, kL * kL, o);
      BOOST_TEST_REQUIRE(d.converged);
      double m = 0.0;
      for (std::size_t i = 0; i < d.r.size(); ++i)
        m += 2.0 * pi * d.r[i] * d.dr * d.rho[i];
      BOOST_TEST(std::fabs(m - M) / M < 1e-13);
      BOOST_TEST(std::fabs(d.mass_error) < 1e-13);
    }
}

// The stationarity residual recomputed here from the returned profile: rho^H_i = (mu_rep(rho_i) -
// K lap_i rho - mu_c) / (2 alpha) must equal the returned rho^H, i.e. the profile solves
// mu_rep - 2 alpha rho^H - K lap rho = mu_c (1e-10: the Newton tolerance in units of alpha/beta).
BOOST_AUTO_TEST_CASE(profile_solves_the_euler_lagrange_equation) {
  const double T = 0.5;
  const FiniteDrop d = finite_drop(th, T, K, H, kN * 0.8, kL * kL);
  BOOST_TEST_REQUIRE(d.drop_exists);
  const double alpha = th.eos().alpha, dr = d.dr;
  double worst = 0.0;
  for (std::size_t i = 0; i < d.r.size(); ++i) {
    const double rp = d.r[i] + 0.5 * dr, rm = d.r[i] - 0.5 * dr;
    double flux = 0.0;
    if (i + 1 < d.r.size())
      flux += rp * (d.rho[i + 1] - d.rho[i]);
    if (i > 0)
      flux -= rm * (d.rho[i] - d.rho[i - 1]);
    const double lap = flux / (d.r[i] * dr * dr);
    const double mu_rep = th.chemical_potential(d.rho[i], T) + 2.0 * alpha * d.rho[i];
    worst = std::fmax(worst, std::fabs(mu_rep - 2.0 * alpha * d.rhoH[i] - K * lap - d.v.mu_c));
  }
  BOOST_TEST(worst < 1e-10 * alpha / th.eos().beta);
  // The bulk of the drop is the vdW bulk: rho^H = rho at the centre of a drop of radius > H.
  BOOST_TEST(rel(d.v.rhoH_l, d.v.rho_l) < 1e-3);
}

// The wall: with a vapor region ~3.5 H wide (the default box) mirroring or cutting the kernel at
// r = R_box changes mu_c, the liquid and sigma by < 1e-5 relative (the wall's influence decays
// over the vapor's tail length, e^-(width/xi) ~ 1e-6), while the density at the edge itself is
// depleted where the kernel is cut (rho^H ~ rho/2 there): the bulk vapor at mu_c is the reference.
BOOST_AUTO_TEST_CASE(wall_treatment_does_not_reach_the_drop) {
  FiniteDropOptions o;
  o.dr = H / 16.0;
  const FiniteDrop a = finite_drop(th, 0.5, K, H, kN * 0.8, kL * kL, o);
  o.boundary = DiscBoundary::truncate;
  const FiniteDrop b = finite_drop(th, 0.5, K, H, kN * 0.8, kL * kL, o);
  BOOST_TEST_REQUIRE((a.drop_exists && b.drop_exists));
  BOOST_TEST(rel(b.v.mu_c, a.v.mu_c) < 1e-5);
  BOOST_TEST(rel(b.v.rho_l, a.v.rho_l) < 1e-5);
  BOOST_TEST(rel(b.v.sigma_tension, a.v.sigma_tension) < 1e-5);
  BOOST_TEST(rel(b.v.rho_v_bulk, a.v.rho_v_bulk) < 1e-4);
  BOOST_TEST(rel(b.v.rho_v, a.v.rho_v) > 1e-2);
  // With the mirror the edge is the bulk vapor up to the O(H/R_box) curvature of the image.
  BOOST_TEST(rel(a.v.rho_v, a.v.rho_v_bulk) < H / a.R_box * 1e-2);
}

// The Korteweg term on rho^H, as the dynamics evaluates it: the profile solves
// mu_rep - 2 alpha rho^H - K lap rho^H = mu_c (recomputed here), and its change against the
// variational drop is smaller than that of dropping the Korteweg term (K = 0): lap rho^H is lap rho
// smoothed over H, between the full term and none.
BOOST_AUTO_TEST_CASE(korteweg_on_the_long_range_density) {
  FiniteDropOptions o;
  o.dr = H / 16.0;
  for (double T : {0.3, 0.5, 0.7}) {
    const FiniteDrop a = finite_drop(th, T, K, H, kN * 0.8, kL * kL, o);
    const FiniteDrop none = finite_drop(th, T, 0.0, H, kN * 0.8, kL * kL, o);
    o.korteweg_on_long_range = true;
    const FiniteDrop b = finite_drop(th, T, K, H, kN * 0.8, kL * kL, o);
    o.korteweg_on_long_range = false;
    BOOST_TEST_REQUIRE((a.drop_exists && b.drop_exists && none.drop_exists));
    BOOST_TEST(std::isnan(b.v.sigma_tension));
    const double alpha = th.eos().alpha, dr = b.dr;
    double worst = 0.0;
    for (std::size_t i = 0; i < b.r.size(); ++i) {
      double flux = 0.0;
      if (i + 1 < b.r.size())
        flux += (b.r[i] + 0.5 * dr) * (b.rhoH[i + 1] - b.rhoH[i]);
      if (i > 0)
        flux -= (b.r[i] - 0.5 * dr) * (b.rhoH[i] - b.rhoH[i - 1]);
      const double lap = flux / (b.r[i] * dr * dr);
      const double mu_rep = th.chemical_potential(b.rho[i], T) + 2.0 * alpha * b.rho[i];
      worst = std::fmax(worst, std::fabs(mu_rep - 2.0 * alpha * b.rhoH[i] - K * lap - b.v.mu_c));
    }
    BOOST_TEST(worst < 1e-10 * alpha / th.eos().beta);
    BOOST_TEST_CONTEXT("T = " << T) {
      BOOST_TEST(rel(b.v.rho_v_bulk, a.v.rho_v_bulk) > 1e-5); // the option changes something
      BOOST_TEST(rel(b.v.rho_v_bulk, a.v.rho_v_bulk) < rel(none.v.rho_v_bulk, a.v.rho_v_bulk));
      BOOST_TEST(rel(b.v.rho_l, a.v.rho_l) < rel(none.v.rho_l, a.v.rho_l));
      BOOST_TEST(rel(b.v.sigma_laplace, a.v.sigma_laplace) <
                 rel(none.v.sigma_laplace, a.v.sigma_laplace));
    }
  }
}

BOOST_AUTO_TEST_CASE(states_without_a_drop) {
  FiniteDropOptions o;
  o.dr = H / 8.0;
  // Above T_c, and below the flat binodal's vapor density, nothing separates.
  BOOST_TEST(!finite_drop(th, 1.2, K, H, kN * 0.8, kL * kL, o).drop_exists);
  const FiniteDrop thin = finite_drop(th, 1.1, K, H, kN * 0.8, kL * kL, o);
  BOOST_TEST(!thin.drop_exists);
  BOOST_TEST(thin.rho_mean < thin.rho_v_flat);
  // T = 0.9 in the default box: the flat lever rule has a drop (rho_mean inside the binodal) but
  // the finite system's drop branch ends at a fold above this mass.
  const FiniteDrop hot = finite_drop(th, 0.9, K, H, kN * 0.8, kL * kL, o);
  BOOST_TEST(hot.rho_mean > hot.rho_v_flat);
  BOOST_TEST(hot.R_lever > 0.0);
  BOOST_TEST(!hot.drop_exists);
  BOOST_TEST_REQUIRE(hot.fold_mass > kN * 0.8);
  // Just above the fold the drop is a local minimum of F again (metastable or not).
  const FiniteDrop above = finite_drop(th, 0.9, K, H, 1.01 * hot.fold_mass, kL * kL, o);
  BOOST_TEST(above.converged);
  BOOST_TEST(above.stable);
  BOOST_TEST(above.fold_mass == 0.0);
}

BOOST_AUTO_TEST_CASE(a_metastable_drop_is_not_counted) {
  // A small warm drop (m = 0.4, T = 0.7, R_lever ~ 6 < H): a local minimum of F, but the uniform
  // state has lower F, so there is no equilibrium drop.
  FiniteDropOptions o;
  o.dr = H / 16.0;
  const FiniteDrop d = finite_drop(th, 0.7, K, H, kN * 0.4, kL * kL, o);
  BOOST_TEST(d.converged);
  BOOST_TEST(d.stable);
  BOOST_TEST(d.F_drop > d.F_uniform);
  BOOST_TEST(!d.drop_exists);
}

BOOST_AUTO_TEST_CASE(bulk_density_at_mu_inverts_mu) {
  for (double T : {0.3, 0.7, 1.1}) {
    const CoexistencePoint c = th.binodal(T);
    const double mu = th.chemical_potential(c.rho_vapor, T) + 0.01;
    const double rv = vapor_density_at_mu(th, T, mu), rl = liquid_density_at_mu(th, T, mu);
    BOOST_TEST(std::fabs(th.chemical_potential(rv, T) - mu) < 1e-12);
    BOOST_TEST(std::fabs(th.chemical_potential(rl, T) - mu) < 1e-12);
    BOOST_TEST(rv > c.rho_vapor);
    BOOST_TEST(rl > c.rho_liquid);
  }
  // Beyond the spinodal the branch does not reach mu.
  const SpinodalPoint sp = th.spinodal(0.5);
  BOOST_TEST(std::isnan(vapor_density_at_mu(th, 0.5, th.chemical_potential(sp.rho_low, 0.5) + 1)));
}

BOOST_AUTO_TEST_CASE(bad_input_throws) {
  BOOST_CHECK_THROW(finite_drop(th, -1.0, K, H, 720.0, 3600.0), std::invalid_argument);
  BOOST_CHECK_THROW(finite_drop(th, 0.5, -1.0, H, 720.0, 3600.0), std::invalid_argument);
  BOOST_CHECK_THROW(finite_drop(th, 0.5, K, 0.0, 720.0, 3600.0), std::invalid_argument);
  BOOST_CHECK_THROW(finite_drop(th, 0.5, K, H, 0.0, 3600.0), std::invalid_argument);
  BOOST_CHECK_THROW(finite_drop(th, 0.5, K, H, 720.0, 10.0), std::invalid_argument);
  BOOST_CHECK_THROW(finite_drop(th, 0.5, K, H, 1e5, 3600.0), std::invalid_argument);
  FiniteDropOptions o;
  o.dr = H;
  BOOST_CHECK_THROW(finite_drop(th, 0.5, K, H, 720.0, 3600.0, o), std::invalid_argument);
  // Below H/512 (and for the Richardson pair below H/256, whose fine grid halves it) the grid is
  // refused, not rounded to an overflowed cell count.
  for (double dr : {1e-300, 1e-8, H / 600.0}) {
    o.dr = dr;
    BOOST_CHECK_THROW(finite_drop(th, 0.5, K, H, 720.0, 3600.0, o), std::invalid_argument);
  }
  o.dr = H / 300.0;
  BOOST_CHECK_THROW(finite_drop_richardson(th, 0.5, K, H, 720.0, 3600.0, o), std::invalid_argument);
  // More than 1e6 cells of the default H/32 in a box of side 1e7.
  BOOST_CHECK_THROW(finite_drop(th, 0.5, K, H, 720.0, 1e14), std::invalid_argument);
}

// The liquid estimator on a profile (liquid_disc_mean): on rho = a - b r it must give
// int rho^2 r dr / int rho r dr over [0, R], to the midpoint rule's O(dr^2) where R is a cell
// boundary, and within one cell's value error where the last cell is cut; a constant profile its
// constant to round-off.
BOOST_AUTO_TEST_CASE(liquid_disc_mean_is_the_particle_mean_of_the_profile) {
  const double a = 1.6, b = 0.02;
  auto profile = [&](double dr) {
    FiniteDrop d;
    d.dr = dr;
    for (int i = 0; i < 200; ++i) {
      d.r.push_back((i + 0.5) * dr);
      d.rho.push_back(a - b * d.r.back());
    }
    return d;
  };
  // int_0^R (a - b r)^k r dr for k = 1, 2, and their ratio.
  auto exact = [&](double R) {
    const double m1 = a * R * R / 2 - b * R * R * R / 3;
    const double m2 = a * a * R * R / 2 - 2 * a * b * R * R * R / 3 + b * b * R * R * R * R / 4;
    return m2 / m1;
  };
  // R = 2.4 on a boundary of both grids: second order, halving dr divides the error by 4.
  const double e1 = std::fabs(liquid_disc_mean(profile(0.1), 2.4) - exact(2.4));
  const double e2 = std::fabs(liquid_disc_mean(profile(0.05), 2.4) - exact(2.4));
  BOOST_TEST(e1 / e2 > 3.5);
  BOOST_TEST(e1 / e2 < 4.5);
  // R = 2.37 cuts a cell, whose value is off by up to b dr / a of the mean over the cut part, a
  // part that holds about 2 dr / R of the disc's mass: 1.25e-3 x 0.084 = 1e-4 for dr = 0.1.
  BOOST_TEST(std::fabs(liquid_disc_mean(profile(0.1), 2.37) - exact(2.37)) < 1e-4 * exact(2.37));
  // The mean of a falling profile lies below its centre value.
  BOOST_TEST(liquid_disc_mean(profile(0.05), 2.37) < a);
  FiniteDrop flat = profile(0.1);
  for (double &v : flat.rho)
    v = 1.5;
  BOOST_TEST(std::fabs(liquid_disc_mean(flat, 2.37) - 1.5) < 1e-15);
  BOOST_TEST(std::isnan(liquid_disc_mean(flat, 0.0)));
  BOOST_TEST(std::isnan(liquid_disc_mean(FiniteDrop{}, 2.37)));
}

// The analysis' estimators on a profile (particle_estimates): on a step, liquid rho_l inside
// R0 and vapor rho_v outside, with R0 and the ring's radii on cell boundaries, they must return
// the two plateaus, R_equimolar = R0 and sigma = R0 (p_l - p_v) with p = p_rep - alpha rho rho^H,
// to round-off; particle_mean of r over an annulus of a linear profile converges at second order.
BOOST_AUTO_TEST_CASE(particle_estimates_recover_a_step_drop) {
  const Thermodynamics vdw_th{VanDerWaals{1.0, 2.0, 0.5}};
  const double rho_l = 1.5, rho_v = 0.05, rhoH_l = 1.4, rhoH_v = 0.08, R0 = 5.0, Tt = 0.7;
  FiniteDrop d;
  d.T = Tt;
  d.dr = 0.05;
  d.R_box = 30.0;
  d.box_area = std::numbers::pi * d.R_box * d.R_box;
  for (int i = 0; i < 600; ++i) {
    d.r.push_back((i + 0.5) * d.dr);
    const bool inside = d.r.back() < R0;
    d.rho.push_back(inside ? rho_l : rho_v);
    d.rhoH.push_back(inside ? rhoH_l : rhoH_v);
  }
  d.mass = rho_l * std::numbers::pi * R0 * R0 + rho_v * (d.box_area - std::numbers::pi * R0 * R0);
  const ParticleEstimates e = particle_estimates(vdw_th, d, 2.0, 20.0, 22.0);
  const VanDerWaals &eos = vdw_th.eos();
  const double p_l = eos.p_repulsive(rho_l, Tt) - eos.alpha * rho_l * rhoH_l;
  const double p_v = eos.p_repulsive(rho_v, Tt) - eos.alpha * rho_v * rhoH_v;
  BOOST_TEST(std::fabs(e.rho_l - rho_l) < 1e-14);
  BOOST_TEST(std::fabs(e.rho_v - rho_v) < 1e-14);
  BOOST_TEST(std::fabs(e.p_l - p_l) < 1e-13);
  BOOST_TEST(std::fabs(e.p_v - p_v) < 1e-13);
  BOOST_TEST(std::fabs(e.R_equimolar - R0) < 1e-11);
  BOOST_TEST(std::fabs(e.sigma_laplace - R0 * (p_l - p_v)) < 1e-11);
  // A ring that holds no cell gives NaN, not a number.
  BOOST_TEST(std::isnan(particle_estimates(vdw_th, d, 2.0, 40.0, 42.0).rho_v));

  // int rho r r dr / int rho r dr over [1.2, 3.4], rho = a - b r: second order in dr.
  const double a = 1.6, b = 0.02, r1 = 1.2, r2 = 3.4;
  auto moment = [&](double k, double r) {
    return a * std::pow(r, k + 2) / (k + 2) - b * std::pow(r, k + 3) / (k + 3);
  };
  const double exact = (moment(1, r2) - moment(1, r1)) / (moment(0, r2) - moment(0, r1));
  auto error = [&](double dr) {
    FiniteDrop p;
    p.dr = dr;
    for (int i = 0; i < static_cast<int>(5.0 / dr); ++i) {
      p.r.push_back((i + 0.5) * dr);
      p.rho.push_back(a - b * p.r.back());
    }
    return std::fabs(particle_mean(p, p.r, r1, r2) - exact);
  };
  BOOST_TEST(error(0.1) / error(0.05) > 3.5);
  BOOST_TEST(error(0.1) / error(0.05) < 4.5);
}
