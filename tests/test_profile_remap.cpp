// Tests of include/vdwsph/analysis/profile_remap.hpp: particles moved onto a radial profile. The
// inverse of the cumulative mass, the map's invariants (each particle inside the blend holds its
// own cumulative mass at its new radius, order is kept, the corners keep their particles, the
// fields are those of the moved state at the profile's T), and what the moved particles measure:
// the theory's densities and the theory's cohesion part of D.
#define BOOST_TEST_MODULE profile_remap
#include <boost/test/unit_test.hpp>

#include "scene_fixture.hpp"
#include "vdwsph/analysis/profile_remap.hpp"
#include "vdwsph/analysis/virial_tension.hpp"
#include "vdwsph/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

namespace {

using namespace vdw;
constexpr double pi = std::numbers::pi;

// G(r) of a piecewise constant profile, summed cell by cell (independent of the inverse).
double cumulative_mass(const std::vector<double> &rho, double dr, double r) {
  double G = 0.0;
  for (std::size_t k = 0; k < rho.size(); ++k) {
    const double e0 = static_cast<double>(k) * dr, e1 = k + 1 == rho.size() ? r : e0 + dr;
    const double top = std::min(r, e1);
    if (top <= e0)
      break;
    G += pi * rho[k] * (top * top - e0 * e0);
  }
  return G;
}

// A scene already near a drop's profile: a disc of radius R_s on a lattice of spacing a_l, the
// rest of the box on one of spacing a_v = L / 36, both jittered by 0.2 of their spacing, equal
// masses m = rho_v a_v^2, a_l = (m / rho_l)^(1/2) for the flat binodal at T. h = h0 = 6 (3.6 a_v)
// and H = H0 = 6.24 everywhere (ADKE off), the Wendland kernel, at rest at T.
struct BoxScene {
  Case c;
  Snapshot snap;
};
BoxScene box_scene(double R_s, double T = 0.7) {
  Case c = test::default_case({"fluid.T0=" + std::to_string(T), "kernel.type=wendland-c2",
                               "kernel.h0=6.0", "adke.enabled=false"});
  const double L = c.model.box.L, a_v = L / 36.0;
  const CoexistencePoint flat = Thermodynamics(c.model.eos).binodal(T);
  const double m = flat.rho_vapor * a_v * a_v, a_l = std::sqrt(m / flat.rho_liquid);
  const double centre = 0.5 * L;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  std::vector<double> x, y;
  auto lattice = [&](double a, bool inside) {
    const int n = static_cast<int>(std::floor(L / a));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double px = (i + 0.5) * a, py = (j + 0.5) * a;
        if ((std::hypot(px - centre, py - centre) < R_s) == inside) {
          x.push_back(px + a * jitter(rng));
          y.push_back(py + a * jitter(rng));
        }
      }
  };
  lattice(a_l, true);
  lattice(a_v, false);
  const std::vector<double> mass(x.size(), m);
  SphRhs rhs(c.model, mass);
  std::vector<double> state(static_cast<std::size_t>(rhs.layout().size()), 0.0);
  StateView v(state.data(), rhs.layout());
  for (std::size_t i = 0; i < x.size(); ++i)
    v.x[static_cast<Eigen::Index>(i)] = x[i], v.y[static_cast<Eigen::Index>(i)] = y[i];
  rhs.set_uniform_temperature(state.data(), T);
  return {c, make_snapshot(rhs, state, 0.0, 0, c)};
}

FiniteDrop theory_of(const BoxScene &s, double T) {
  double M = 0.0;
  for (double m : s.snap.mass)
    M += m;
  FiniteDropOptions o;
  o.kernel = KernelType::wendland_c2;
  const Thermodynamics th(s.c.model.eos);
  FiniteDrop d =
      finite_drop(th, T, s.c.model.K, s.c.model.H0, M, s.snap.box_length * s.snap.box_length, o);
  BOOST_TEST_REQUIRE(d.drop_exists);
  return d;
}

} // namespace

BOOST_AUTO_TEST_CASE(radius_of_mass_inverts_the_piecewise_constant_profile) {
  const std::vector<double> uniform(10, 0.5);
  for (double r : {0.0, 0.3, 1.0, 4.99, 7.5}) // 7.5: beyond the last cell, which continues
    BOOST_TEST(profile_radius_of_mass(uniform, 0.5, 0.5 * pi * r * r) == r,
               boost::test_tools::tolerance(1e-13));
  const std::vector<double> step = {2.0, 2.0, 0.1, 0.1};
  for (double r : {0.2, 0.999, 1.0, 1.001, 1.7, 3.0})
    BOOST_TEST(profile_radius_of_mass(step, 0.5, cumulative_mass(step, 0.5, r)) == r,
               boost::test_tools::tolerance(1e-12));
  BOOST_CHECK_THROW(profile_radius_of_mass(step, 0.5, -1.0), std::invalid_argument);
  BOOST_CHECK_THROW(profile_radius_of_mass({}, 0.5, 1.0), std::invalid_argument);
  BOOST_CHECK_THROW(profile_radius_of_mass(std::vector<double>{1.0, 0.0}, 0.5, 10.0),
                    std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(moved_particles_hold_the_profile_and_keep_the_corners) {
  const BoxScene s = box_scene(8.0);
  const FiniteDrop d = theory_of(s, 0.7);
  const double L = s.snap.box_length, c = 0.5 * L + 0.37; // a centre off the lattice's
  const ProfileRemap m = remap_to_profile(s.c, s.snap, c, c, d);
  BOOST_TEST(m.r_blend_outer == 0.5 * L);
  BOOST_TEST(m.r_blend_inner == 0.5 * L - d.H);
  const PeriodicBox box{L};
  const std::size_t n = s.snap.size();
  std::vector<double> r(n), r_new(n);
  for (std::size_t i = 0; i < n; ++i) {
    r[i] = std::hypot(box.min_image(s.snap.x[i] - c), box.min_image(s.snap.y[i] - c));
    r_new[i] = std::hypot(box.min_image(m.snapshot.x[i] - c), box.min_image(m.snapshot.y[i] - c));
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return r[a] < r[b]; });
  // Inside the blend each particle sits where the profile holds its cumulative mass (rounding of
  // a sum of n cells: 1e-9 of M); the map is monotone; beyond L/2 nothing moves.
  double F = 0.0, last = 0.0, M = 0.0;
  for (double mi : s.snap.mass)
    M += mi;
  for (const std::size_t i : order) {
    const double Fi = F + 0.5 * s.snap.mass[i];
    F += s.snap.mass[i];
    if (r[i] < m.r_blend_inner) {
      BOOST_TEST(std::abs(cumulative_mass(d.rho, d.dr, r_new[i]) - Fi) < 1e-9 * M);
      BOOST_TEST(r_new[i] >= last);
      last = r_new[i];
    }
    if (r[i] >= m.r_blend_outer) {
      BOOST_TEST(m.snapshot.x[i] == s.snap.x[i]);
      BOOST_TEST(m.snapshot.y[i] == s.snap.y[i]);
    }
  }
  // At rest and at the profile's temperature (U from rho^H and T inverted again: rounding).
  for (std::size_t i = 0; i < n; ++i) {
    BOOST_TEST(m.snapshot.vx[i] == 0.0);
    BOOST_TEST(m.snapshot.T[i] == d.T, boost::test_tools::tolerance(1e-10));
  }
}

BOOST_AUTO_TEST_CASE(moved_particles_measure_the_theory) {
  // The SPH density of the moved particles in the liquid core and in the vapor against the
  // profile, and the cohesion part of their pair virial against the theory's quadrature of the
  // same pair potential. The SPH density underestimates by its pressure factor's deficit 1 - S,
  // 0.4-0.9 % for the drops of docs/resolution_study.md: 2 %. The cohesion part is a particle
  // quadrature of a smooth pair integral over H: (dx_l/H)^2 = (0.38/6.24)^2 = 0.4 % is its
  // scale; 0.3 jitter adds noise of the same order: 2 %.
  const BoxScene s = box_scene(8.0);
  const FiniteDrop d = theory_of(s, 0.7);
  const double c = 0.5 * s.snap.box_length;
  const ProfileRemap m = remap_to_profile(s.c, s.snap, c, c, d);
  const double R = d.v.R_equimolar, H = d.H;
  double core = 0.0, vapor = 0.0;
  int n_core = 0, n_vapor = 0;
  for (std::size_t i = 0; i < m.snapshot.size(); ++i) {
    const double r = std::hypot(m.snapshot.x[i] - c, m.snapshot.y[i] - c);
    if (r < R - H)
      core += m.snapshot.rho[i], ++n_core;
    else if (r > R + 1.5 * H && r < m.r_blend_inner)
      vapor += m.snapshot.rho[i], ++n_vapor;
  }
  BOOST_TEST_REQUIRE(n_core > 20);
  BOOST_TEST_REQUIRE(n_vapor > 100);
  BOOST_TEST(std::abs(core / n_core / d.rho.front() - 1.0) < 0.02);
  BOOST_TEST(std::abs(vapor / n_vapor / d.rho.back() - 1.0) < 0.02);
  const VirialTension v = virial_tension(s.c.model, m.snapshot, c, c, R, 1.0);
  const TheoryAnisotropy t = theory_anisotropy(d, s.c.model.eos.alpha);
  BOOST_TEST_MESSAGE("cohesion part: particles " << v.anisotropy_cohesion << ", theory "
                                                 << t.cohesion << "; stress part "
                                                 << v.anisotropy_stress);
  BOOST_TEST(std::abs(v.anisotropy_cohesion / t.cohesion - 1.0) < 0.02);
}

BOOST_AUTO_TEST_CASE(a_profile_the_box_cannot_hold_is_refused) {
  // A drop of radius 16 in a box of 60: its interface reaches into the blend.
  const BoxScene s = box_scene(16.0);
  const FiniteDrop d = theory_of(s, 0.7);
  const double c = 0.5 * s.snap.box_length;
  BOOST_CHECK_THROW(remap_to_profile(s.c, s.snap, c, c, d), std::invalid_argument);
  FiniteDrop no_profile = d;
  no_profile.rho.clear();
  BOOST_CHECK_THROW(remap_to_profile(s.c, s.snap, c, c, no_profile), std::invalid_argument);
}
