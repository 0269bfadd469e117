// Tests of include/vdwsph/analysis/transmitted_pressure.hpp on periodic square lattices at uniform
// pressure. S_i (m n / rho_i) p must be the force per unit length that the pair force
// m_i m_j (2 p / rho^2) grad W_ij carries across a line, counted pair by pair (an independent sum:
// for a lattice the two agree to round-off); S -> 1 as h/dx grows, as the kernel's normalization
// requires; a uniform state has no Young-Laplace jump; and an h that does not rebuild rho, an
// adaptive cohesive range, an under-resolved one or a value that is not a number are refused.
#define BOOST_TEST_MODULE transmitted_pressure
#include <boost/test/unit_test.hpp>

#include "vdwsph/analysis/transmitted_pressure.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace {

using namespace vdw;
constexpr double alpha = 2.0, beta = 0.5, T = 0.7;

// n x n particles of mass m at spacing dx, every h = ratio dx, rho the kernel sum (uniform),
// p the vdW pressure there, rho^H = rho (a uniform state).
Snapshot lattice(int n, double dx, double ratio, KernelType kernel) {
  Snapshot s;
  s.box_length = n * dx;
  const double m = 1.5 * dx * dx;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      s.x.push_back((a + 0.5) * dx);
      s.y.push_back((b + 0.5) * dx);
      s.h.push_back(ratio * dx);
      s.H.push_back(8.0 * dx);
      s.mass.push_back(m);
    }
  double rho = 0.0;
  const int reach = static_cast<int>(std::ceil(ratio)) + 1;
  for (int a = -reach; a <= reach; ++a)
    for (int b = -reach; b <= reach; ++b)
      rho += m * kernel_w(kernel, dx * std::hypot(a, b), ratio * dx);
  const double p = rho * T / (1.0 - beta * rho) - alpha * rho * rho;
  s.rho.assign(s.x.size(), rho);
  s.rho_long.assign(s.x.size(), rho);
  s.p.assign(s.x.size(), p);
  s.T.assign(s.x.size(), T);
  return s;
}

// The x force per unit length that the particles left of the line x = L/2 receive from those
// right of it, for a uniform p_rep: -sum F_x / L over the pairs that cross the line once.
double force_across_line(const Snapshot &s, KernelType kernel, double p_rep) {
  const double L = s.box_length;
  double fx = 0.0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (s.x[i] >= 0.5 * L)
      continue;
    for (std::size_t j = 0; j < s.x.size(); ++j) {
      if (s.x[j] < 0.5 * L)
        continue;
      const double dx = s.x[i] - s.x[j];
      const double dy = s.y[i] - s.y[j] - L * std::round((s.y[i] - s.y[j]) / L);
      const double r = std::hypot(dx, dy);
      const double h = 0.5 * (s.h[i] + s.h[j]);
      if (r >= h || r == 0.0)
        continue;
      // dv_i/dt = -sum_j m_j (p/rho^2 + p/rho^2) grad_i W_ij; grad_i W = W'(r) (x_i - x_j)/r
      const double coef = s.mass[i] * s.mass[j] * 2.0 * p_rep / (s.rho[i] * s.rho[j]);
      fx += -coef * kernel_dw_dr(kernel, r, h) * dx / r;
    }
  }
  return -fx / L;
}

// S_i (m n / rho) p_rep against the force counted across the line, for lattice(.., 0.5, ..):
// an exact identity on a lattice (number density n = 1/dx^2), to the round-off of the sums.
void check_force_identity(const Snapshot &s, KernelType kernel, const TransmittedPressure &t) {
  const double p_rep = s.p[0] + alpha * s.rho[0] * s.rho[0];
  const double mn_over_rho = s.mass[0] / (0.5 * 0.5) / s.rho[0];
  BOOST_TEST(std::fabs(t.S_liquid * mn_over_rho * p_rep - force_across_line(s, kernel, p_rep)) <
             1e-10 * p_rep);
}

} // namespace

BOOST_AUTO_TEST_CASE(pressure_factor_is_the_force_carried_across_a_line) {
  for (KernelType kernel : {KernelType::wendland_c2, KernelType::lucy})
    for (double ratio : {2.5, 3.39, 4.0}) {
      const Snapshot s = lattice(24, 0.5, ratio, kernel);
      const TransmittedPressure t =
          transmitted_pressure(s, kernel, alpha, 6.0, 6.0, 2.0, 4.0, 5.0, 3.0);
      check_force_identity(s, kernel, t);
      BOOST_TEST(std::fabs(t.S_liquid - t.S_vapor) < 1e-12);
      BOOST_TEST(t.max_rel_density_mismatch < 1e-12);
    }
}

BOOST_AUTO_TEST_CASE(pressure_factor_tends_to_one_with_h_over_dx) {
  // The kernel gradient's lattice error falls with h/dx, though not monotonically (|S - 1| =
  // 0.0020 at 4.0, 0.0025 at 4.5 for Wendland): over 2.5, 3.39 and 6 it falls from 0.047 to 0.009
  // to 2.5e-4. Asserted: the fall, and |S - 1| < 1e-3 by h/dx = 6 (the long kernel's H/dx is 6 or
  // more at every level of the drops, transmitted_pressure.hpp).
  double previous = 1.0;
  for (double ratio : {2.5, 3.39, 6.0}) {
    const Snapshot s = lattice(30, 0.5, ratio, KernelType::wendland_c2);
    const double S =
        transmitted_pressure(s, KernelType::wendland_c2, alpha, 7.5, 7.5, 2.0, 4.0, 5.0, 3.0)
            .S_liquid;
    BOOST_TEST(std::fabs(S - 1.0) < previous);
    previous = std::fabs(S - 1.0);
  }
  BOOST_TEST(previous < 1e-3);
}

BOOST_AUTO_TEST_CASE(uniform_state_has_no_laplace_jump) {
  const Snapshot s = lattice(24, 0.5, 3.39, KernelType::wendland_c2);
  const TransmittedPressure t =
      transmitted_pressure(s, KernelType::wendland_c2, alpha, 6.0, 6.0, 2.0, 4.0, 5.0, 3.0);
  const double p_rep = s.p[0] + alpha * s.rho[0] * s.rho[0];
  BOOST_TEST(std::fabs(t.p_liquid - (t.S_liquid * p_rep - alpha * s.rho[0] * s.rho[0])) <
             1e-12 * p_rep);
  BOOST_TEST(std::fabs(t.sigma) < 1e-11 * p_rep);
}

// With the renormalized stress (kernel.renormalize_pressure) the pairs carry S_i p_rep / S_i:
// the transmitted pressure is the EOS pressure p_rep - alpha rho rho^H, to rounding.
BOOST_AUTO_TEST_CASE(a_renormalized_stress_transmits_the_eos_pressure) {
  const Snapshot s = lattice(24, 0.5, 2.5, KernelType::wendland_c2);
  const TransmittedPressure t =
      transmitted_pressure(s, KernelType::wendland_c2, alpha, 6.0, 6.0, 2.0, 4.0, 5.0, 3.0, true);
  const double p_rep = s.p[0] + alpha * s.rho[0] * s.rho[0];
  BOOST_TEST_REQUIRE(std::fabs(t.S_liquid - 1.0) > 0.04); // h/dx = 2.5: S = 0.953
  BOOST_TEST(std::fabs(t.p_liquid - (p_rep - alpha * s.rho[0] * s.rho[0])) < 1e-12 * p_rep);
}

BOOST_AUTO_TEST_CASE(an_h_that_does_not_rebuild_rho_is_refused) {
  Snapshot s = lattice(16, 0.5, 3.0, KernelType::wendland_c2);
  BOOST_CHECK_THROW(transmitted_pressure(s, KernelType::lucy, alpha, 4.0, 4.0, 1.5, 2.5, 3.5, 2.0),
                    std::runtime_error);
  s.h[3] *= 1.01;
  BOOST_CHECK_THROW(
      transmitted_pressure(s, KernelType::wendland_c2, alpha, 4.0, 4.0, 1.5, 2.5, 3.5, 2.0),
      std::runtime_error);
  s.h[3] /= 1.01;
  s.H[5] *= 1.1; // an adaptive cohesive range
  BOOST_CHECK_THROW(
      transmitted_pressure(s, KernelType::wendland_c2, alpha, 4.0, 4.0, 1.5, 2.5, 3.5, 2.0),
      std::domain_error);
  s.H.assign(s.H.size(), 5.9 * 0.5 * std::sqrt(1.5 / s.rho[0])); // H / dx = 5.9 < 6
  BOOST_CHECK_THROW(
      transmitted_pressure(s, KernelType::wendland_c2, alpha, 4.0, 4.0, 1.5, 2.5, 3.5, 2.0),
      std::domain_error);
  s.h.clear();
  BOOST_CHECK_THROW(
      transmitted_pressure(s, KernelType::wendland_c2, alpha, 4.0, 4.0, 1.5, 2.5, 3.5, 2.0),
      std::invalid_argument);
}

// A NaN in any particle's h poisons every row's sums, and one in a row's rho would pass the rho
// check (NaN fails every comparison): each is refused with the particle named, not returned as NaN.
BOOST_AUTO_TEST_CASE(a_value_that_is_not_a_number_is_refused) {
  const Snapshot good = lattice(16, 0.5, 3.0, KernelType::wendland_c2);
  auto refused = [&](auto edit) {
    Snapshot s = good;
    edit(s);
    try {
      transmitted_pressure(s, KernelType::wendland_c2, alpha, 4.0, 4.0, 1.5, 2.5, 3.5, 2.0);
    } catch (const std::invalid_argument &e) {
      return std::string(e.what()).find("particle") != std::string::npos;
    }
    return false;
  };
  const double nan = std::nan("");
  // Particle 0 sits at (0.25, 0.25), 5.3 from the centre (4, 4): in neither region, so only its
  // h, H, mass and position enter the rows.
  BOOST_TEST(refused([&](Snapshot &s) { s.h[0] = nan; }));
  BOOST_TEST(refused([&](Snapshot &s) { s.H[0] = nan; }));
  BOOST_TEST(refused([&](Snapshot &s) { s.mass[0] = nan; }));
  BOOST_TEST(refused([&](Snapshot &s) { s.x[0] = nan; }));
  BOOST_TEST(refused([&](Snapshot &s) { s.h[0] = 0.0; }));
  // Particle 7 * 16 + 7 sits at (3.75, 3.75), in the liquid circle.
  const std::size_t centre = 7 * 16 + 7;
  BOOST_TEST(refused([&](Snapshot &s) { s.rho[centre] = nan; }));
  BOOST_TEST(refused([&](Snapshot &s) { s.p[centre] = nan; }));
  BOOST_TEST(refused([&](Snapshot &s) { s.rho_long[centre] = nan; }));
  // The same NaN outside both regions is not read: the result stands.
  Snapshot s = good;
  s.rho[0] = s.p[0] = s.rho_long[0] = nan;
  BOOST_TEST(std::isfinite(
      transmitted_pressure(s, KernelType::wendland_c2, alpha, 4.0, 4.0, 1.5, 2.5, 3.5, 2.0).sigma));
}

// The partners come from a cell grid (cells of side >= the largest h). On a jittered scatter with h
// varying by a factor 2 the grid must find every partner: the snapshot's rho, summed here over all
// pairs, is rebuilt to 1e-9 (else transmitted_pressure throws), and the mean S over the liquid
// circle equals the all-pairs sum to round-off. In a box of fewer than 3 cells a side (L = 4,
// h = 1.5) every pair is visited once, and the lattice identity holds.
BOOST_AUTO_TEST_CASE(the_cell_grid_finds_every_partner) {
  const KernelType kernel = KernelType::wendland_c2;
  Snapshot s = lattice(24, 0.5, 3.0, kernel);
  const double L = s.box_length;
  unsigned state = 12345u;
  auto uniform = [&] { // a small LCG: the test needs no quality, only a fixed sequence
    state = 1664525u * state + 1013904223u;
    return static_cast<double>(state >> 8) / 16777216.0;
  };
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    s.x[i] = std::fmod(s.x[i] + 0.2 * (uniform() - 0.5) + L, L);
    s.y[i] = std::fmod(s.y[i] + 0.2 * (uniform() - 0.5) + L, L);
    s.h[i] = 0.5 * (2.0 + 2.0 * uniform()); // 1 ... 2: h_max / L = 1/6, six cells a side
  }
  auto image = [&](double d) { return d - L * std::round(d / L); };
  double S_all = 0.0;
  std::size_t rows = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    double rho = 0.0, virial = 0.0;
    for (std::size_t j = 0; j < s.x.size(); ++j) {
      const double r = std::hypot(image(s.x[j] - s.x[i]), image(s.y[j] - s.y[i]));
      const double h = 0.5 * (s.h[i] + s.h[j]);
      rho += s.mass[j] * kernel_w(kernel, r, h);
      virial += s.mass[j] * r * kernel_dw_dr(kernel, r, h);
    }
    s.rho[i] = rho;
    if (std::hypot(image(s.x[i] - 6.0), image(s.y[i] - 6.0)) <= 2.0) {
      S_all += -virial / (2.0 * rho);
      ++rows;
    }
  }
  const TransmittedPressure t =
      transmitted_pressure(s, kernel, alpha, 6.0, 6.0, 2.0, 4.0, 5.0, 3.0);
  BOOST_TEST(t.max_rel_density_mismatch < 1e-12); // round-off of the sums in another order
  BOOST_TEST(std::fabs(t.S_liquid - S_all / static_cast<double>(rows)) < 1e-12);

  const Snapshot small = lattice(8, 0.5, 3.0, kernel); // L = 4, h = 1.5: two cells a side
  check_force_identity(small, kernel,
                       transmitted_pressure(small, kernel, alpha, 2.0, 2.0, 1.0, 1.2, 1.8, 1.0));
}

// vapor_density_transmitting inverts p_t = S p_rep - alpha rho^2 on the vapor branch. A density
// chosen first must come back (the bisection runs to the last bit; the left side's slope there is
// O(1), so 1e-12 relative leaves round-off in p_rep a thousandfold margin), the vapor root and not
// the liquid one of the same pressure; a smaller S needs a denser vapor for the same pressure.
BOOST_AUTO_TEST_CASE(the_vapor_density_at_a_transmitted_pressure_is_the_vapor_root) {
  const VanDerWaals eos{1.0, alpha, beta};
  for (const double S : {1.0, 0.955, 0.6})
    for (const double rho0 : {0.005, 0.035, 0.06}) {
      const double p = S * eos.p_repulsive(rho0, T) + eos.p_cohesive(rho0);
      const double rho = vapor_density_transmitting(eos, S, T, p);
      BOOST_TEST(std::fabs(rho / rho0 - 1.0) < 1e-12, "S " << S << " rho0 " << rho0 << ": " << rho);
    }
  const double p = eos.pressure(0.035, T);
  BOOST_TEST(vapor_density_transmitting(eos, 0.955, T, p) > 0.035);
  // Above the critical temperature there is one branch, up to 1/beta.
  const double rho_hot = vapor_density_transmitting(eos, 1.0, 1.3, eos.pressure(1.2, 1.3));
  BOOST_TEST(std::fabs(rho_hot / 1.2 - 1.0) < 1e-12);
}

// No vapor transmits a pressure above its branch's maximum (0.0762 at T = 0.7, S = 1: the vdW
// loop's first maximum), none p <= 0, and S outside (0, 1.5] is not a pressure factor.
BOOST_AUTO_TEST_CASE(a_pressure_off_the_vapor_branch_has_no_vapor_density) {
  const VanDerWaals eos{1.0, alpha, beta};
  BOOST_TEST(std::isnan(vapor_density_transmitting(eos, 1.0, T, 0.0765)));
  BOOST_TEST(!std::isnan(vapor_density_transmitting(eos, 1.0, T, 0.0762)));
  BOOST_TEST(std::isnan(vapor_density_transmitting(eos, 1.0, T, 0.0)));
  BOOST_TEST(std::isnan(vapor_density_transmitting(eos, 0.0, T, 0.01)));
  BOOST_TEST(std::isnan(vapor_density_transmitting(eos, 2.0, T, 0.01)));
}

// The edges the header promises. A vanishing pressure is the ideal gas, rho = p / (S kB T): the
// next term is relative (2 alpha / (S kB T) - beta) rho ~ 1e-300, so a few ulps (1e-14) bound it.
// Where S T >= T_c (S = 0.9, T = 1.5: 1.35 > T_c = 32/27) the one branch reaches a liquid's
// density; just below T_c at S = 1 the vapor branch still holds rho = 0.3 (its maximum is near
// rho_c = 2/3). Not-a-number or infinite inputs and a pressure no vapor reaches give NaN.
BOOST_AUTO_TEST_CASE(the_vapor_density_at_its_edges) {
  const VanDerWaals eos{1.0, alpha, beta};
  for (const double S : {1.0, 0.5})
    BOOST_TEST(std::fabs(vapor_density_transmitting(eos, S, T, 1e-300) * S * T / 1e-300 - 1.0) <
               1e-14);
  auto back = [&](double S, double t, double rho0) {
    const double p = S * eos.p_repulsive(rho0, t) + eos.p_cohesive(rho0);
    return vapor_density_transmitting(eos, S, t, p) / rho0 - 1.0;
  };
  BOOST_TEST(std::fabs(back(0.9, 1.5, 1.5)) < 1e-12);
  BOOST_TEST(std::fabs(back(1.0, 0.999 * eos.T_critical(), 0.3)) < 1e-12);
  const double inf = std::numeric_limits<double>::infinity(),
               nan = std::numeric_limits<double>::quiet_NaN();
  for (const double bad : {nan, inf, -inf}) {
    BOOST_TEST(std::isnan(vapor_density_transmitting(eos, bad, T, 0.01)));
    BOOST_TEST(std::isnan(vapor_density_transmitting(eos, 1.0, bad, 0.01)));
    BOOST_TEST(std::isnan(vapor_density_transmitting(eos, 1.0, T, bad)));
  }
  BOOST_TEST(std::isnan(vapor_density_transmitting(eos, 1.0, T, 1e300)));
  BOOST_TEST(std::isnan(vapor_density_transmitting(eos, 1.0, -T, 0.01)));
}
