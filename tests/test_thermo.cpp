// Tests of the exact 2D van der Waals thermodynamics (include/vdwsph/thermo.hpp): critical point
// (Eq. 7 with dp/drho = d2p/drho2 = 0), spinodal (Eq. 25), binodal (Maxwell: equal p and mu),
// latent heat against Clausius-Clapeyron (Eqs. 28-30) and its low-T limit alpha/beta.
// Every check runs for the paper's constants and for a second eos, so nothing can be hard-coded.
#define BOOST_TEST_MODULE thermo
#include <boost/test/unit_test.hpp>

#include "vdwsph/thermo.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using vdw::Thermodynamics;
using vdw::VanDerWaals;

constexpr double eps = std::numeric_limits<double>::epsilon();

const VanDerWaals paper{1.0, 2.0, 0.5};
const VanDerWaals other{1.3, 0.7, 0.9}; // T_c = 0.17727..., rho_c = 0.37037..., alpha/beta = 7/9
const std::vector<VanDerWaals> eoses{paper, other};

// T/T_c for the paper's T = 0.3, 0.5, 0.7, 0.9, 1.0, 1.1, 1.15, 1.18 (T_c = 32/27).
std::vector<double> temperatures(const VanDerWaals &e) {
  std::vector<double> out;
  for (double T : {0.3, 0.5, 0.7, 0.9, 1.0, 1.1, 1.15, 1.18})
    out.push_back(T / (32.0 / 27.0) * e.T_critical());
  return out;
}

double rel(double a, double b) { return std::fabs(a - b) / std::fabs(b); }

// Round-off scale of p(rho, T): p is the difference of its two terms.
double p_scale(const VanDerWaals &e, double rho, double T) {
  return std::fabs(e.p_repulsive(rho, T)) + std::fabs(e.p_cohesive(rho));
}
// Round-off scale of mu(rho, T) = -kB T ln[T (1/rho - beta)] + kB T/(1 - beta rho) - 2 alpha rho.
double mu_scale(const VanDerWaals &e, double rho, double T) {
  return e.kB * T * (std::fabs(std::log(T * (1.0 / rho - e.beta))) + 1.0 / (1.0 - e.beta * rho)) +
         2.0 * e.alpha * rho;
}

// Central difference of g at x with steps h and h/2. The truncation error of D(h/2) is
// (D(h) - D(h/2))/3 by Richardson (error ∝ h^2); the returned tolerance is three times that plus
// the round-off bound 8 eps |g| / (h/2) of a difference quotient.
struct Derivative {
  double value, tol;
};
template <class G> Derivative central_difference(G &&g, double x, double h) {
  auto D = [&](double s) { return (g(x + s) - g(x - s)) / (2.0 * s); };
  const double d1 = D(h), d2 = D(0.5 * h);
  return {d2, std::fabs(d1 - d2) + 8.0 * eps * std::fabs(g(x)) / (0.5 * h)};
}

} // namespace

BOOST_AUTO_TEST_CASE(critical_point_is_exact_for_paper_constants) {
  const Thermodynamics th(paper);
  // rho_c = 1/(3 beta), T_c = 8 alpha/(27 beta kB), p_c = alpha/(27 beta^2) are one correctly
  // rounded division of exact binary numbers each, so they equal the rounded 2/3, 32/27, 8/27.
  const vdw::CoexistencePoint c = th.critical_point();
  BOOST_TEST(c.rho_vapor == 2.0 / 3.0);
  BOOST_TEST(c.rho_liquid == 2.0 / 3.0);
  BOOST_TEST(c.T == 32.0 / 27.0);
  BOOST_TEST(c.p_coex == 8.0 / 27.0);
}

BOOST_AUTO_TEST_CASE(critical_point_is_inflection_of_critical_isotherm) {
  for (const VanDerWaals &e : eoses) {
    const Thermodynamics th(e);
    const vdw::CoexistencePoint c = th.critical_point();
    // Each derivative is the difference of two terms of the size below, each a few roundings
    // away from exact: 8 eps of that size bounds the round-off.
    const double dp_terms = 2.0 * e.alpha * c.rho_vapor;
    BOOST_TEST(std::fabs(th.dp_drho(c.rho_vapor, c.T)) <= 8.0 * eps * dp_terms);
    BOOST_TEST(std::fabs(th.d2p_drho2(c.rho_vapor, c.T)) <= 8.0 * eps * 2.0 * e.alpha);
    BOOST_TEST(std::fabs(e.pressure(c.rho_vapor, c.T) - c.p_coex) <=
               8.0 * eps * p_scale(e, c.rho_vapor, c.T));
  }
}

BOOST_AUTO_TEST_CASE(state_functions_are_thermodynamically_consistent) {
  for (const VanDerWaals &e : eoses) {
    const Thermodynamics th(e);
    const double Tc = e.T_critical(), rc = e.rho_critical();
    for (double rho : {0.05 * rc, 0.7 * rc, 1.6 * rc, 2.7 * rc}) {
      for (double T : {0.3 * Tc, 0.9 * Tc, 2.0 * Tc}) {
        // u = f + T s must be Eq. 8 exactly up to round-off of the few terms involved.
        const double u = th.free_energy(rho, T) + T * th.entropy(rho, T);
        const double u_scale =
            std::fabs(th.free_energy(rho, T)) + std::fabs(T * th.entropy(rho, T));
        BOOST_TEST(std::fabs(u - e.internal_energy(rho, T)) <= 8.0 * eps * u_scale);
        // p = rho^2 (df/drho)_T, mu = (d(rho f)/drho)_T, s = -(df/dT)_rho.
        const double h = 1e-3 * rho;
        const auto df = central_difference([&](double r) { return th.free_energy(r, T); }, rho, h);
        BOOST_TEST(std::fabs(rho * rho * df.value - e.pressure(rho, T)) <= rho * rho * df.tol);
        const auto dF =
            central_difference([&](double r) { return r * th.free_energy(r, T); }, rho, h);
        BOOST_TEST(std::fabs(dF.value - th.chemical_potential(rho, T)) <= dF.tol);
        const auto dT =
            central_difference([&](double t) { return th.free_energy(rho, t); }, T, 1e-3 * T);
        BOOST_TEST(std::fabs(-dT.value - th.entropy(rho, T)) <= dT.tol);
        // (dp/drho)_T and d2p/drho2 against differences of Eq. 7.
        const auto dp = central_difference([&](double r) { return e.pressure(r, T); }, rho, h);
        BOOST_TEST(std::fabs(dp.value - th.dp_drho(rho, T)) <= dp.tol);
        const auto d2p = central_difference([&](double r) { return th.dp_drho(r, T); }, rho, h);
        BOOST_TEST(std::fabs(d2p.value - th.d2p_drho2(rho, T)) <= d2p.tol);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(spinodal_has_zero_isothermal_slope) {
  for (const VanDerWaals &e : eoses) {
    const Thermodynamics th(e);
    const double Tc = e.T_critical(), rc = e.rho_critical();
    for (double t : {0.01, 0.1, 0.3, 0.6, 0.9, 0.99, 0.999999}) {
      const vdw::SpinodalPoint s = th.spinodal(t * Tc);
      BOOST_TEST(s.T == t * Tc);
      BOOST_TEST(0.0 < s.rho_low);
      BOOST_TEST(s.rho_low < rc);
      BOOST_TEST(rc < s.rho_high);
      BOOST_TEST(s.rho_high < e.rho_max());
      BOOST_TEST(s.p_high < s.p_low);
      // The brief's 1e-12, relative to the size 2 alpha rho of either term of c_T^2.
      for (double rho : {s.rho_low, s.rho_high})
        BOOST_TEST(std::fabs(th.dp_drho(rho, s.T)) <= 1e-12 * 2.0 * e.alpha * rho);
      BOOST_TEST(std::fabs(s.p_low - e.pressure(s.rho_low, s.T)) <=
                 8.0 * eps * p_scale(e, s.rho_low, s.T));
      BOOST_TEST(std::fabs(s.p_high - e.pressure(s.rho_high, s.T)) <=
                 8.0 * eps * p_scale(e, s.rho_high, s.T));
    }
  }
}

BOOST_AUTO_TEST_CASE(spinodal_width_follows_critical_scaling) {
  // With d = beta rho - 1/3 the spinodal is 2 d^2 (1 - d) = (8/27) epsilon, epsilon = 1 - T/T_c;
  // its series solution gives (rho_high - rho_low)/(2 rho_c) =
  // (2/sqrt 3) sqrt(epsilon) [1 + (5/54) epsilon + (77/1944) epsilon^2 + O(epsilon^3)].
  for (const VanDerWaals &e : eoses) {
    const Thermodynamics th(e);
    for (double epsilon : {1e-2, 1e-3, 1e-4}) {
      const double T = (1.0 - epsilon) * e.T_critical();
      const double ep = 1.0 - T / e.T_critical(); // the epsilon T actually carries
      const vdw::SpinodalPoint s = th.spinodal(T);
      const double width = (s.rho_high - s.rho_low) / (2.0 * e.rho_critical());
      const double series =
          2.0 / std::sqrt(3.0) * std::sqrt(ep) * (1.0 + 5.0 / 54.0 * ep + 77.0 / 1944.0 * ep * ep);
      // Next term ~ epsilon^3 (coefficient < 1: the series' coefficients fall), plus round-off:
      // rho is conditioned as eps/sqrt(epsilon), i.e. eps/epsilon relative to the width.
      BOOST_TEST(rel(width, series) <= ep * ep * ep + 64.0 * eps / ep);
    }
  }
}

BOOST_AUTO_TEST_CASE(binodal_has_equal_pressure_and_chemical_potential) {
  for (const VanDerWaals &e : eoses) {
    const Thermodynamics th(e);
    for (double T : temperatures(e)) {
      const vdw::CoexistencePoint b = th.binodal(T);
      const vdw::SpinodalPoint s = th.spinodal(T);
      BOOST_TEST_CONTEXT("kB=" << e.kB << " alpha=" << e.alpha << " beta=" << e.beta
                               << " T=" << T) {
        BOOST_TEST(b.T == T);
        BOOST_TEST(0.0 < b.rho_vapor);
        BOOST_TEST(b.rho_vapor < s.rho_low);
        BOOST_TEST(s.rho_low < s.rho_high);
        BOOST_TEST(s.rho_high < b.rho_liquid);
        BOOST_TEST(b.rho_liquid < e.rho_max());
        BOOST_TEST(s.p_high < b.p_coex);
        BOOST_TEST(b.p_coex < s.p_low);
        // Equal p and mu, relative to the size of the terms that cancel in each (the relevant
        // round-off scale: at low T, p_coex << alpha rho_l^2). The parametrisation is exact, so
        // only round-off (~1e-15 here) remains; 1e-12 is tighter than the brief's 1e-10.
        const double pv = e.pressure(b.rho_vapor, T), pl = e.pressure(b.rho_liquid, T);
        BOOST_TEST(std::fabs(pv - pl) <= 1e-12 * p_scale(e, b.rho_liquid, T));
        BOOST_TEST(std::fabs(pv - b.p_coex) <= 1e-12 * p_scale(e, b.rho_vapor, T));
        const double mv = th.chemical_potential(b.rho_vapor, T);
        const double ml = th.chemical_potential(b.rho_liquid, T);
        BOOST_TEST(std::fabs(mv - ml) <=
                   1e-12 * std::fmax(mu_scale(e, b.rho_vapor, T), mu_scale(e, b.rho_liquid, T)));
        // On the vapor side p has no cancellation: p_coex itself is accurate to 1e-12 relative.
        BOOST_TEST(rel(pv, b.p_coex) <= 1e-12);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(binodal_newton_agrees_with_parametric_binodal) {
  for (const VanDerWaals &e : eoses) {
    const Thermodynamics th(e);
    for (double T : temperatures(e)) {
      const vdw::CoexistencePoint a = th.binodal(T), b = th.binodal_newton(T);
      const double epsilon = 1.0 - T / e.T_critical();
      const double tau = e.kB * T * e.beta / e.alpha;
      // Newton's round-off floor: residual noise ~eps over a Jacobian ~epsilon^(3/2) near T_c;
      // at low T rho_v ∝ exp(-1/tau), so eps in mu is eps/tau in ln rho_v. 16 eps of each.
      const double tol = 16.0 * eps * (std::pow(epsilon, -1.5) + 1.0 / tau);
      BOOST_TEST(rel(b.rho_vapor, a.rho_vapor) <= tol);
      BOOST_TEST(rel(b.rho_liquid, a.rho_liquid) <= tol);
      BOOST_TEST(rel(b.p_coex, a.p_coex) <= tol);
    }
    // Near T_c binodal_newton returns the critical expansion, error O(e^(7/2)); binodal() is
    // conditioned as eps/sqrt(e) in rho there.
    for (double epsilon : {5e-5, 1e-6}) {
      const double T = (1.0 - epsilon) * e.T_critical();
      const double ep = 1.0 - T / e.T_critical();
      const vdw::CoexistencePoint a = th.binodal(T), b = th.binodal_newton(T);
      const double tol = std::pow(ep, 3.5) + 16.0 * eps / std::sqrt(ep);
      BOOST_TEST(rel(b.rho_vapor, a.rho_vapor) <= tol);
      BOOST_TEST(rel(b.rho_liquid, a.rho_liquid) <= tol);
    }
  }
}

BOOST_AUTO_TEST_CASE(binodal_follows_critical_scaling) {
  // Series of the parametric solution in epsilon = 1 - T/T_c (see docs/thermodynamics.md):
  //   (rho_l - rho_v)/(2 rho_c) = 2 sqrt(eps) [1 - (13/50) eps - (1359/35000) eps^2 + ...]
  //   (rho_l + rho_v)/(2 rho_c) = 1 + (2/5) eps + (128/875) eps^2 + ...   (rectilinear diameter)
  for (const VanDerWaals &e : eoses) {
    const Thermodynamics th(e);
    for (double epsilon : {1e-2, 1e-3, 1e-4, 1e-6}) {
      const double T = (1.0 - epsilon) * e.T_critical();
      const double ep = 1.0 - T / e.T_critical();
      const vdw::CoexistencePoint b = th.binodal(T);
      const double rc = e.rho_critical();
      const double half_gap = (b.rho_liquid - b.rho_vapor) / (2.0 * rc);
      const double diameter = (b.rho_liquid + b.rho_vapor) / (2.0 * rc);
      // Remainders are O(eps^3) with coefficients below 1 (next ones: -50389/12250000 and
      // 136/3125); round-off is eps/sqrt(eps) in rho, eps/eps relative to the gap.
      BOOST_TEST(rel(half_gap,
                     2.0 * std::sqrt(ep) * (1.0 - 13.0 / 50.0 * ep - 1359.0 / 35000.0 * ep * ep)) <=
                 ep * ep * ep + 64.0 * eps / ep);
      BOOST_TEST(std::fabs(diameter - (1.0 + 0.4 * ep + 128.0 / 875.0 * ep * ep)) <=
                 ep * ep * ep + 64.0 * eps / std::sqrt(ep));
      // Equal p and mu still hold this close to T_c.
      BOOST_TEST(std::fabs(e.pressure(b.rho_vapor, T) - e.pressure(b.rho_liquid, T)) <=
                 1e-12 * p_scale(e, b.rho_liquid, T));
      BOOST_TEST(std::fabs(th.chemical_potential(b.rho_vapor, T) -
                           th.chemical_potential(b.rho_liquid, T)) <=
                 1e-12 * mu_scale(e, b.rho_liquid, T));
    }
  }
}

BOOST_AUTO_TEST_CASE(density_roots_invert_the_isotherm) {
  for (const VanDerWaals &e : eoses) {
    const Thermodynamics th(e);
    // Recomputing p at a root: round-off 8 eps of p's terms plus the solver's 2 eps relative
    // stop in rho times the slope.
    auto check_root = [&](double rho, double p, double T) {
      const double bound = 8.0 * eps * (p_scale(e, rho, T) + rho * std::fabs(th.dp_drho(rho, T)));
      BOOST_TEST(std::fabs(e.pressure(rho, T) - p) <= bound);
      BOOST_TEST(0.0 < rho);
      BOOST_TEST(rho < e.rho_max());
    };
    for (double T : temperatures(e)) {
      const vdw::CoexistencePoint b = th.binodal(T);
      const vdw::SpinodalPoint s = th.spinodal(T);
      // At p_coex the outer roots are the coexisting densities (conditioned as 1/c_T^2).
      BOOST_TEST(rel(th.rho_vapor_at(b.p_coex, T), b.rho_vapor) <= 1e-10);
      BOOST_TEST(rel(th.rho_liquid_at(b.p_coex, T), b.rho_liquid) <= 1e-10);
      // Metastable vapor (p_coex < p < p_low) and liquid (p_high < p < p_coex).
      const double p_sv = 0.5 * (b.p_coex + s.p_low), p_sl = 0.5 * (b.p_coex + s.p_high);
      const double rv = th.rho_vapor_at(p_sv, T), rl = th.rho_liquid_at(p_sl, T);
      check_root(rv, p_sv, T);
      check_root(rl, p_sl, T);
      BOOST_TEST(b.rho_vapor < rv);
      BOOST_TEST(rv < s.rho_low);
      BOOST_TEST(s.rho_high < rl);
      BOOST_TEST(rl < b.rho_liquid);
      // Above the loop only the liquid branch exists; below p_high (if > 0) only the vapor one.
      BOOST_TEST(rel(th.rho_vapor_at(2.0 * s.p_low, T), th.rho_liquid_at(2.0 * s.p_low, T)) <=
                 4.0 * eps);
      BOOST_TEST(th.rho_vapor_at(2.0 * s.p_low, T) > s.rho_high);
      if (s.p_high > 0.0) {
        const double p = 0.5 * s.p_high;
        BOOST_TEST(th.rho_liquid_at(p, T) == th.rho_vapor_at(p, T));
        BOOST_TEST(th.rho_liquid_at(p, T) < s.rho_low);
      } else if (s.p_high < 0.0) {
        // p_high < p <= 0: the least dense root is the unstable middle one.
        const double p = 0.5 * s.p_high;
        const double r = th.rho_vapor_at(p, T);
        check_root(r, p, T);
        BOOST_TEST(s.rho_low < r);
        BOOST_TEST(r < s.rho_high);
        BOOST_CHECK_THROW(th.rho_vapor_at(2.0 * s.p_high - 1.0, T), std::domain_error);
        BOOST_CHECK_THROW(th.rho_liquid_at(2.0 * s.p_high - 1.0, T), std::domain_error);
      } else {
        // p_high = 0 exactly (paper's T = 1 gives rho_high = 1/(2 beta)): p = 0 has the double
        // root rho_high and no other in (0, 1/beta).
        BOOST_TEST(th.rho_vapor_at(0.0, T) == s.rho_high);
        BOOST_TEST(th.rho_liquid_at(0.0, T) == s.rho_high);
      }
    }
    // Supercritical: one root, both functions agree.
    const double T = 1.5 * e.T_critical();
    for (double p : {1e-6 * e.p_critical(), e.p_critical(), 30.0 * e.p_critical()}) {
      const double r = th.rho_liquid_at(p, T);
      BOOST_TEST(r == th.rho_vapor_at(p, T));
      check_root(r, p, T);
    }
    BOOST_CHECK_THROW(th.rho_liquid_at(0.0, T), std::domain_error);
    BOOST_CHECK_THROW(th.rho_vapor_at(-1.0, T), std::domain_error);
    BOOST_CHECK_THROW(th.rho_vapor_at(std::nan(""), T), std::invalid_argument);
    BOOST_CHECK_THROW(th.rho_liquid_at(1.0, -T), std::invalid_argument);
  }
}

BOOST_AUTO_TEST_CASE(isothermal_compressibility_matches_definition) {
  for (const VanDerWaals &e : eoses) {
    const Thermodynamics th(e);
    const double T = 0.7 * e.T_critical();
    const vdw::SpinodalPoint s = th.spinodal(T);
    const vdw::CoexistencePoint b = th.binodal(T);
    // (1/rho)(drho/dp)_T by differencing the inverse function rho_liquid_at(p).
    const double p0 = b.p_coex, h = 1e-3 * (s.p_low - s.p_high);
    const auto d = central_difference([&](double p) { return th.rho_liquid_at(p, T); }, p0, h);
    BOOST_TEST(std::fabs(d.value / b.rho_liquid - th.isothermal_compressibility(b.rho_liquid, T)) <=
               d.tol / b.rho_liquid);
    // Negative inside the spinodal (mechanically unstable).
    BOOST_TEST(th.isothermal_compressibility(0.5 * (s.rho_low + s.rho_high), T) < 0.0);
    // Ideal-gas limit kappa_T p -> 1, deviation O(rho) (here rho (2 alpha/(kB T) - beta) ~ 1e-6).
    const double rho = 1e-8 * e.rho_critical();
    BOOST_TEST(std::fabs(th.isothermal_compressibility(rho, T) * e.pressure(rho, T) - 1.0) <=
               4.0 * rho * (2.0 * e.alpha / (e.kB * T) + e.beta));
  }
}

BOOST_AUTO_TEST_CASE(latent_heat_is_entropy_jump_and_obeys_clapeyron) {
  for (const VanDerWaals &e : eoses) {
    const Thermodynamics th(e);
    const double Tc = e.T_critical();
    for (double T : temperatures(e)) {
      BOOST_TEST_CONTEXT("kB=" << e.kB << " alpha=" << e.alpha << " beta=" << e.beta
                               << " T=" << T) {
        const vdw::CoexistencePoint b = th.binodal(T);
        const double L = th.latent_heat(T);
        BOOST_TEST(L > 0.0);
        // L = T (s_v - s_l) = kB T ln[(1/rho_v - beta)/(1/rho_l - beta)]: round-off of the two
        // entropies (eps each, times their size) and of rho_v, rho_l (1e-13 relative each).
        const double s_v = th.entropy(b.rho_vapor, T), s_l = th.entropy(b.rho_liquid, T);
        const double tol_s = 16.0 * eps * T * (std::fabs(s_v) + std::fabs(s_l)) + 1e-13 * e.kB * T;
        BOOST_TEST(std::fabs(L - T * (s_v - s_l)) <= tol_s);
        BOOST_TEST(std::fabs(L - e.kB * T *
                                     std::log((1.0 / b.rho_vapor - e.beta) /
                                              (1.0 / b.rho_liquid - e.beta))) <= tol_s);
        // Clapeyron dp_coex/dT = L / (T (1/rho_v - 1/rho_l)) against central differences of
        // p_coex(T) at steps h, h/2, h/4, Richardson-extrapolated once (error O(h^4)). The
        // tolerance is |R(h/2) - R(h/4)| (15x the estimated O(h^4) error of R(h/4)) plus
        // round-off: p_coex ∝ e^(-2y) with y ~ 1/(2 tau) carries ~eps/tau^2 relative noise,
        // divided by the step and amplified ~2x by the extrapolation.
        const double tau = e.kB * T * e.beta / e.alpha;
        const double h = std::fmin(1e-3 * T, 0.25 * (Tc - T));
        auto D = [&](double s) {
          return (th.binodal(T + s).p_coex - th.binodal(T - s).p_coex) / (2 * s);
        };
        const double d1 = D(h), d2 = D(0.5 * h), d4 = D(0.25 * h);
        const double r2 = (4.0 * d2 - d1) / 3.0, r4 = (4.0 * d4 - d2) / 3.0;
        const double noise = 16.0 * eps * (1.0 + 1.0 / (tau * tau)) * b.p_coex / (0.25 * h);
        const double tol = std::fabs(r2 - r4) + 2.0 * noise;
        const double clapeyron = L / (T * (1.0 / b.rho_vapor - 1.0 / b.rho_liquid));
        BOOST_TEST(std::fabs(r4 - clapeyron) <= tol);
        BOOST_TEST(tol <= 1e-8 * clapeyron); // the check is sharp, not vacuous
      }
    }
    // L decreases to 0 at T_c like (1 - T/T_c)^(1/2) (paper Eq. 30): L/(kB T) = 2y, y ~ 3
    // sqrt(eps).
    const double ep = 1e-6, T = (1.0 - ep) * Tc;
    BOOST_TEST(rel(th.latent_heat(T) / (e.kB * T), 6.0 * std::sqrt(1.0 - T / Tc)) <= 2.0 * ep);
  }
}

BOOST_AUTO_TEST_CASE(latent_heat_tends_to_alpha_over_beta_at_low_T) {
  for (const VanDerWaals &e : eoses) {
    const Thermodynamics th(e);
    double previous = 0.0;
    for (double tau : {0.05, 0.0125, 0.005, 0.0025}) { // tau = kB T beta / alpha
      const double T = tau * e.alpha / (e.kB * e.beta);
      const double Lhat = th.latent_heat(T) / (e.alpha / e.beta);
      // As T -> 0: the vapor is ideal (p/rho_v = kB T), rho_v -> 0 and the liquid sits at the
      // p = 0 root x0 = beta rho_l = (1 + sqrt(1 - 4 tau))/2, so L = Delta u + p Delta v gives
      // L beta/alpha = 1 - (1 - x0)^2 = 1 - tau^2 (1 + 2 tau + 5 tau^2 + ...), the remainder
      // being O(e^(-1/tau)/tau) (< 1e-6 at tau = 0.05, < 1e-30 from tau = 0.0125 down).
      const double one_minus_x0 = 0.5 * (1.0 - std::sqrt(1.0 - 4.0 * tau));
      const double expo = tau >= 0.05 ? 1e-6 : 0.0;
      BOOST_TEST(std::fabs(Lhat - (1.0 - one_minus_x0 * one_minus_x0)) <= expo + 64.0 * eps);
      BOOST_TEST(std::fabs(Lhat - 1.0) <= tau * tau * (1.0 + 3.0 * tau));
      BOOST_TEST(Lhat > previous); // monotone approach from below
      previous = Lhat;
    }
  }
}

BOOST_AUTO_TEST_CASE(subcritical_only_functions_throw_domain_error) {
  for (const VanDerWaals &e : eoses) {
    const Thermodynamics th(e);
    const double Tc = e.T_critical();
    for (double T :
         {Tc, 1.01 * Tc, 0.0, -0.5 * Tc, std::nan(""), std::numeric_limits<double>::infinity()}) {
      BOOST_CHECK_THROW(th.spinodal(T), std::domain_error);
      BOOST_CHECK_THROW(th.binodal(T), std::domain_error);
      BOOST_CHECK_THROW(th.binodal_newton(T), std::domain_error);
      BOOST_CHECK_THROW(th.latent_heat(T), std::domain_error);
    }
    // Within a few ulps of T_c the solvers must still return (no spinning on a zero bracket).
    double T = Tc;
    for (int k = 0; k < 4; ++k) {
      T = std::nextafter(T, 0.0);
      const vdw::CoexistencePoint b = th.binodal(T);
      BOOST_TEST(std::fabs(b.rho_liquid - b.rho_vapor) <= 1e-6 * e.rho_critical());
      BOOST_CHECK_NO_THROW(th.binodal_newton(T));
      BOOST_CHECK_NO_THROW(th.spinodal(T));
    }
  }
}

BOOST_AUTO_TEST_CASE(bad_arguments_throw_invalid_argument) {
  BOOST_CHECK_THROW(Thermodynamics(VanDerWaals{1.0, 0.0, 0.5}), std::invalid_argument);
  BOOST_CHECK_THROW(Thermodynamics(VanDerWaals{-1.0, 2.0, 0.5}), std::invalid_argument);
  BOOST_CHECK_THROW(Thermodynamics(VanDerWaals{1.0, 2.0, std::nan("")}), std::invalid_argument);
  const Thermodynamics th(paper);
  BOOST_CHECK_THROW(th.free_energy(0.0, 1.0), std::invalid_argument);
  BOOST_CHECK_THROW(th.chemical_potential(paper.rho_max(), 1.0), std::invalid_argument);
  BOOST_CHECK_THROW(th.entropy(1.0, 0.0), std::invalid_argument);
  BOOST_CHECK_THROW(th.isothermal_compressibility(-1.0, 1.0), std::invalid_argument);
  BOOST_CHECK_THROW(th.binodal_curve(0.3, 1.0, 1), std::invalid_argument);
  BOOST_CHECK_THROW(th.binodal_curve(0.3, 1.2, 5), std::invalid_argument);
  BOOST_CHECK_THROW(th.spinodal_curve(0.0, 1.0, 5), std::invalid_argument);
  std::ostringstream out;
  BOOST_CHECK_THROW(vdw::write_phase_diagram_csv(out, th, 2.0, 5), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(curves_are_equally_spaced_and_end_at_critical_point) {
  for (const VanDerWaals &e : eoses) {
    const Thermodynamics th(e);
    const double Tc = e.T_critical(), T0 = 0.25 * Tc;
    const int n = 7;
    const auto bin = th.binodal_curve(T0, Tc, n);
    const auto spi = th.spinodal_curve(T0, Tc, n);
    BOOST_TEST(bin.size() == static_cast<std::size_t>(n));
    BOOST_TEST(spi.size() == static_cast<std::size_t>(n));
    for (int i = 0; i + 1 < n; ++i) {
      const double T = T0 + (Tc - T0) * i / (n - 1);
      BOOST_TEST(bin[i].T == T);
      BOOST_TEST(bin[i].rho_vapor == th.binodal(T).rho_vapor);
      BOOST_TEST(spi[i].rho_high == th.spinodal(T).rho_high);
      if (i > 0) { // the coexistence gap closes monotonically towards T_c
        BOOST_TEST(bin[i].rho_vapor > bin[i - 1].rho_vapor);
        BOOST_TEST(bin[i].rho_liquid < bin[i - 1].rho_liquid);
        BOOST_TEST(bin[i].p_coex > bin[i - 1].p_coex);
      }
    }
    BOOST_TEST(bin.back().T == Tc);
    BOOST_TEST(bin.back().rho_vapor == e.rho_critical());
    BOOST_TEST(bin.back().rho_liquid == e.rho_critical());
    BOOST_TEST(spi.back().p_low == e.p_critical());
    BOOST_TEST(spi.back().p_high == e.p_critical());
  }
}

BOOST_AUTO_TEST_CASE(phase_diagram_csv_layout_and_round_trip) {
  const Thermodynamics th(paper);
  std::ostringstream out;
  out.precision(3);
  const int n = 4;
  vdw::write_phase_diagram_csv(out, th, 0.3, n);
  BOOST_TEST(out.precision() == 3); // stream state restored
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  BOOST_TEST(line == "T,rho_vapor,rho_liquid,p_coex");
  const auto bin = th.binodal_curve(0.3, paper.T_critical(), n);
  for (int i = 0; i < n; ++i) {
    std::getline(in, line);
    std::istringstream row(line);
    double v[4];
    char comma;
    row >> v[0] >> comma >> v[1] >> comma >> v[2] >> comma >> v[3];
    BOOST_TEST(!row.fail());
    // 17 significant digits round-trip doubles exactly.
    BOOST_TEST(v[0] == bin[i].T);
    BOOST_TEST(v[1] == bin[i].rho_vapor);
    BOOST_TEST(v[2] == bin[i].rho_liquid);
    BOOST_TEST(v[3] == bin[i].p_coex);
  }
  std::getline(in, line);
  BOOST_TEST(line.empty());
  std::getline(in, line);
  BOOST_TEST(line == "T,rho_low,rho_high,p_low,p_high");
  const auto spi = th.spinodal_curve(0.3, paper.T_critical(), n);
  int rows = 0;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    double v[5];
    char comma;
    row >> v[0] >> comma >> v[1] >> comma >> v[2] >> comma >> v[3] >> comma >> v[4];
    BOOST_TEST(!row.fail());
    BOOST_TEST(v[1] == spi[rows].rho_low);
    BOOST_TEST(v[4] == spi[rows].p_high);
    ++rows;
  }
  BOOST_TEST(rows == n);
}
