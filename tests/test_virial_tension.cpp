// Tests of include/vdwsph/analysis/virial_tension.hpp: the mechanical route to the line tension.
// The theory's D against its excess grand potential (D = 2 W in the planar limit, with an O(H/R)
// departure for a curved interface of range H), the quadrature's convergence, and for particles
// the frame invariance of the pair virial, the exact momentum-flux part, the cohesion part against
// an all-pairs sum and the refusal of a case that does not describe the snapshot.
#define BOOST_TEST_MODULE virial_tension
#include <boost/test/unit_test.hpp>

#include "scene_fixture.hpp"
#include "vdwsph/analysis/virial_tension.hpp"
#include "vdwsph/simulation.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace {

using namespace vdw;
constexpr double pi = std::numbers::pi;
const Thermodynamics th{VanDerWaals{1.0, 2.0, 0.5}};
constexpr double T = 0.7, K = 0.1, H = 6.24;

// A Wendland drop of about radius R in a disc of radius 3 R.
FiniteDrop drop_of_radius(double R) {
  const CoexistencePoint c = th.binodal(T);
  const double A = pi * 9.0 * R * R;
  const double M = c.rho_liquid * pi * R * R + c.rho_vapor * (A - pi * R * R);
  FiniteDropOptions o;
  o.kernel = KernelType::wendland_c2;
  FiniteDrop d = finite_drop(th, T, K, H, M, A, o);
  BOOST_TEST_REQUIRE(d.drop_exists);
  return d;
}

Snapshot snapshot_of(test::PerturbedScene &s) {
  return make_snapshot(s.rhs, s.init.y, 0.0, 0, s.c);
}

} // namespace

BOOST_AUTO_TEST_CASE(theory_virial_tends_to_twice_the_excess_grand_potential) {
  // D / 2W = 1 - a/R + b/R^2: the line through R = 20 and 50 in 1/R extrapolates to 1 up to
  // b / (R1 R2). The natural scale of b is a^2 (a ~ 0.6 H measured, about 3.6): 13 / 1000 < 0.02.
  const FiniteDrop d20 = drop_of_radius(20.0), d50 = drop_of_radius(50.0);
  const double alpha = th.eos().alpha;
  const double q20 = theory_anisotropy(d20, alpha).total / (2.0 * d20.v.W);
  const double q50 = theory_anisotropy(d50, alpha).total / (2.0 * d50.v.W);
  const double R20 = d20.v.R_tension, R50 = d50.v.R_tension;
  const double extrapolated = q50 + (q50 - q20) * (1.0 / R50) / (1.0 / R20 - 1.0 / R50);
  BOOST_TEST_MESSAGE("D/2W = " << q20 << " (R = " << R20 << "), " << q50 << " (R = " << R50
                               << "), extrapolated " << extrapolated);
  BOOST_TEST(q20 < q50);
  BOOST_TEST(q50 < 1.0);
  BOOST_TEST(std::abs(extrapolated - 1.0) < 0.02);
  // Both parts are needed: the gradient term alone is a few percent of D.
  const TheoryAnisotropy a = theory_anisotropy(d50, alpha);
  BOOST_TEST(a.korteweg > 0.0);
  BOOST_TEST(a.cohesion > 10.0 * a.korteweg);
}

BOOST_AUTO_TEST_CASE(theory_quadrature_converges) {
  // Doubling the nodes of the separation quadrature changes D by less than the 1e-2 that the
  // comparisons with SPH drops resolve (measured 0.2 %: W_H' has a kink at s = H for Gauss
  // nodes to cross).
  const FiniteDrop d = drop_of_radius(20.0);
  const double alpha = th.eos().alpha;
  const double coarse = theory_anisotropy(d, alpha, 24, 96).total;
  const double fine = theory_anisotropy(d, alpha, 48, 192).total;
  BOOST_TEST(std::abs(coarse / fine - 1.0) < 1e-2);
}

BOOST_AUTO_TEST_CASE(pair_virial_is_frame_invariant) {
  // A quarter turn about the box centre, (x, y) -> (L - y, x), maps the periodic box onto itself
  // (L - y rounded once): D is a scalar of the drop and must not change. The summation order and
  // that rounding differ; D sums about 10^5 pair terms of either sign whose magnitudes are
  // within 10^3 of |D| on this scene, so n eps 10^3 |D| ~ 1e-8 |D| bounds the rounding.
  test::PerturbedScene s = test::perturbed_scene({}, 0.3, 11);
  const Snapshot a = snapshot_of(s);
  Snapshot b = a;
  const double L = a.box_length;
  for (std::size_t i = 0; i < a.size(); ++i) {
    b.x[i] = L - a.y[i] == L ? 0.0 : L - a.y[i];
    b.y[i] = a.x[i];
    b.vx[i] = -a.vy[i];
    b.vy[i] = a.vx[i];
  }
  const VirialTension va = virial_tension(s.c.model, a, 0.5 * L, 0.5 * L, 10.0, 0.1);
  const VirialTension vb = virial_tension(s.c.model, b, 0.5 * L, 0.5 * L, 10.0, 0.1);
  BOOST_TEST(va.anisotropy != 0.0);
  BOOST_TEST(std::abs(vb.anisotropy / va.anisotropy - 1.0) < 1e-8);
  BOOST_TEST(std::abs(vb.anisotropy_kinetic / va.anisotropy_kinetic - 1.0) < 1e-12);
  BOOST_TEST(va.sigma_equimolar == va.anisotropy / (2.0 * pi * 10.0));
}

BOOST_AUTO_TEST_CASE(momentum_flux_of_a_rigid_rotation) {
  // v = Omega x r is tangential: sum m [(v.n)^2 - (v.t)^2] = -Omega^2 sum m r^2, to round-off.
  test::PerturbedScene s = test::perturbed_scene({}, 0.0, 3);
  Snapshot snap = snapshot_of(s);
  const double L = snap.box_length, c = 0.5 * L, omega = 1e-3;
  double expected = 0.0;
  for (std::size_t i = 0; i < snap.size(); ++i) {
    const double dx = snap.x[i] - c, dy = snap.y[i] - c;
    snap.vx[i] = -omega * dy;
    snap.vy[i] = omega * dx;
    expected -= snap.mass[i] * omega * omega * (dx * dx + dy * dy);
  }
  const VirialTension v = virial_tension(s.c.model, snap, c, c, 10.0, 0.1);
  BOOST_TEST(std::abs(v.anisotropy_kinetic / expected - 1.0) < 1e-12);
}

BOOST_AUTO_TEST_CASE(a_case_that_does_not_describe_the_snapshot_is_refused) {
  test::PerturbedScene s = test::perturbed_scene({}, 0.3, 5);
  const Snapshot snap = snapshot_of(s);
  Model other = s.c.model;
  other.h0 *= 1.1;
  BOOST_CHECK_THROW(virial_tension(other, snap, 30.0, 30.0, 10.0, 0.1), std::runtime_error);
  // Its own case rebuilds the densities to rounding.
  const VirialTension v = virial_tension(s.c.model, snap, 30.0, 30.0, 10.0, 0.1);
  BOOST_TEST(v.max_rel_density_mismatch < 1e-12);
}

BOOST_AUTO_TEST_CASE(cohesion_part_is_the_all_pairs_virial_of_the_pair_potential) {
  // With H = H0 for every pair the cohesion's part of D depends on the positions alone:
  // alpha sum_{i != j} m_i m_j W_H'(r) r [(s^.n)^2 - (s^.t)^2], n the midpoint's direction. An
  // all-pairs loop with its own minimum image checks the neighbour list's part; the rounding
  // bound is that of the frame-invariance test (sums of ~10^5 terms within 10^3 of |D|).
  test::PerturbedScene s = test::perturbed_scene({"adke.scale_long_range=false"}, 0.3, 13);
  const Snapshot snap = snapshot_of(s);
  const double L = snap.box_length, c = 0.5 * L, H0 = s.c.model.H0;
  const double alpha = s.c.model.eos.alpha;
  auto wrap = [L](double d) { return d - L * std::round(d / L); };
  double expected = 0.0;
  for (std::size_t i = 0; i < snap.size(); ++i)
    for (std::size_t j = 0; j < snap.size(); ++j) {
      const double dx = wrap(snap.x[i] - snap.x[j]), dy = wrap(snap.y[i] - snap.y[j]);
      const double r = std::hypot(dx, dy);
      if (i == j || !(r < H0))
        continue;
      const double mx = wrap(snap.x[i] - c) - 0.5 * dx, my = wrap(snap.y[i] - c) - 0.5 * dy;
      const double rm = std::hypot(mx, my), cs = (dx * mx + dy * my) / (r * rm);
      expected += alpha * snap.mass[i] * snap.mass[j] * kernel_dw_dr(s.c.model.kernel, r, H0) * r *
                  (2.0 * cs * cs - 1.0);
    }
  const VirialTension v = virial_tension(s.c.model, snap, c, c, 10.0, 0.1);
  BOOST_TEST(expected != 0.0);
  BOOST_TEST(std::abs(v.anisotropy_cohesion / expected - 1.0) < 1e-8);
  // The parts are the whole: stress, Korteweg, cohesion and momentum flux.
  const double parts =
      v.anisotropy_stress + v.anisotropy_korteweg + v.anisotropy_cohesion + v.anisotropy_kinetic;
  BOOST_TEST(v.anisotropy_stress != 0.0);
  BOOST_TEST(v.anisotropy_korteweg != 0.0);
  BOOST_TEST(std::abs(parts / v.anisotropy - 1.0) < 1e-12);
}
