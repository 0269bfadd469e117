// The RHS reuses its candidate list (a Verlet list with skin s, rhs.hpp) across calls. f must stay
// a pure function of y: with the list reused, rebuilt at every call, or built with another skin,
// another thread count or another internal (cell) order, f is bitwise the same, because each row
// is sorted by state index and filtered with the exact cutoffs of the current state. These tests
// hold that on trajectories that trigger both kinds of rebuild (a particle moved more than s/2; the
// adaptive supports grew past the list radius).
#define BOOST_TEST_MODULE rhs_neighbor_reuse
#include <boost/test/unit_test.hpp>

#include "neighbor_rows.hpp"
#include "scene_fixture.hpp"

#include "vdwsph/neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace vdw;
using vdw::test::perturbed_scene;
using vdw::test::rhs_of;

namespace {

// Positions-only drift x += dt v + shift: the fixture's random velocities (|v| <= 0.3) change the
// local densities, hence the adaptive supports; the uniform shift changes no density but adds up
// displacements (and carries particles across the periodic boundary).
void drift(const SphRhs &rhs, std::vector<double> &y, double dt, double shift = 0.0) {
  StateView v(y.data(), rhs.layout());
  v.x += dt * v.vx;
  v.y += dt * v.vy;
  v.x.array() += shift;
}

using test::sorted_rows;

} // namespace

// 60 calls, each drifting by 0.01 v and shifting by 0.04: the default skin s = 0.312 (0.1 h0) is
// used up by the shift after s / (2 * 0.04) ~ 4 calls, so the reused list is rebuilt for
// displacement, and for grown supports in between; each call is compared with a fresh list.
BOOST_AUTO_TEST_CASE(reused_list_gives_bitwise_the_f_of_a_fresh_list) {
  auto s = perturbed_scene();
  SphRhs fresh(s.c.model, s.init.mass);
  fresh.set_rebuild_every_call(true);
  auto y = s.init.y;
  const int calls = 60;
  const auto before = s.rhs.neighbor_list_builds();
  for (int c = 0; c < calls; ++c) {
    const auto a = rhs_of(s.rhs, y);
    const auto b = rhs_of(fresh, y);
    BOOST_TEST_REQUIRE((a == b), "call " << c);
    drift(s.rhs, y, 0.01, 0.04);
  }
  const auto after = s.rhs.neighbor_list_builds();
  BOOST_TEST_MESSAGE("reused list: " << after.total - before.total << " builds in " << calls
                                     << " calls (" << after.moved - before.moved << " moved, "
                                     << after.grown - before.grown
                                     << " grown); fresh: " << fresh.neighbor_builds());
  BOOST_TEST(after.moved - before.moved >= 5);         // the displacement check fires
  BOOST_TEST(after.total - before.total <= calls / 2); // and the list is really reused
  BOOST_TEST(fresh.neighbor_builds() >= calls);
}

// Where H_ij != h_ij the short-range sums sweep a short list of their own, and otherwise one sweep
// per stage does both ranges (rhs.hpp): in every setting of the ranges and the terms the reused
// lists give bitwise the f of fresh ones, and a sum that is off leaves its fields at 0.
BOOST_AUTO_TEST_CASE(reused_lists_give_the_f_of_fresh_ones_in_every_range_setting) {
  const std::vector<std::vector<std::string>> settings = {
      {"adke.enabled=false"},                              // H = 2 h fixed: split
      {"kernel.H0=5.0"},                                   // 1/H_ij not a multiple of 1/h_ij
      {"kernel.type=wendland-c2"},                         // split, the other kernel
      {"terms.korteweg=false"},                            // split, no long-range gradients
      {"terms.viscosity=false", "terms.conduction=false"}, // split, no short-range gradients
      {"terms.energy=false"},                              // split, isothermal
      {"kernel.H0=3.12"},                                  // H0 = h0: one sweep per stage
      {"terms.cohesion=false", "terms.korteweg=false"}};   // no long range: one sweep
  const int calls = 20;
  for (const auto &set : settings) {
    BOOST_TEST_CONTEXT(set.front() << (set.size() > 1 ? " ..." : "")) {
      auto s = perturbed_scene(set);
      SphRhs fresh(s.c.model, s.init.mass);
      fresh.set_rebuild_every_call(true);
      auto y = s.init.y;
      for (int c = 0; c < calls; ++c) {
        BOOST_TEST_REQUIRE((rhs_of(s.rhs, y) == rhs_of(fresh, y)), "call " << c);
        drift(s.rhs, y, 0.01, 0.04);
      }
      BOOST_TEST(s.rhs.neighbor_list_builds().total <= calls / 2); // the lists were reused
      const auto &f = s.rhs.fields();
      auto all_zero = [](const std::vector<double> &v) {
        return std::all_of(v.begin(), v.end(), [](double x) { return x == 0.0; });
      };
      BOOST_TEST(all_zero(f.drho_dx) == !s.c.model.korteweg);
      BOOST_TEST(all_zero(f.lap_rho) == !s.c.model.korteweg);
      BOOST_TEST(all_zero(f.dvx_dy) == !s.c.model.viscosity);
    }
  }
}

// A dilation of the drop's core, x -> c + (1 + a)(x - c) within l0 = 4 of the centre c, moves no
// particle more than a l0 = 0.4 s (< s/2: no displacement rebuild) but lowers the core's pilot
// densities by ~2a; with epsilon = 1, lambda (Eq. 23) and the supports R = lambda H0 there grow
// by ~2a R = 0.2 s R/l0 ... = 1.6 s for H0 = 3 h0 (R ~ 8): past the list radius R + s.
BOOST_AUTO_TEST_CASE(grown_supports_trigger_a_rebuild_and_f_stays_identical) {
  auto s = perturbed_scene({"adke.epsilon=1.0", "kernel.H0=9.36"});
  SphRhs fresh(s.c.model, s.init.mass);
  fresh.set_rebuild_every_call(true);
  auto y = s.init.y;
  BOOST_TEST((rhs_of(s.rhs, y) == rhs_of(fresh, y)));
  const auto before = s.rhs.neighbor_list_builds();
  const double c = 0.5 * s.c.model.box.L, l0 = 4.0, a = 0.4 * s.rhs.neighbor_skin() / l0;
  StateView v(y.data(), s.rhs.layout());
  for (Eigen::Index i = 0; i < v.x.size(); ++i)
    if (std::hypot(v.x[i] - c, v.y[i] - c) < l0) {
      v.x[i] = c + (1.0 + a) * (v.x[i] - c);
      v.y[i] = c + (1.0 + a) * (v.y[i] - c);
    }
  BOOST_TEST((rhs_of(s.rhs, y) == rhs_of(fresh, y)));
  const auto after = s.rhs.neighbor_list_builds();
  BOOST_TEST_MESSAGE("builds: " << after.moved - before.moved << " moved, "
                                << after.grown - before.grown << " grown");
  BOOST_TEST(after.moved - before.moved == 0);
  BOOST_TEST(after.grown - before.grown == 1);
}

// Any skin, zero included, gives the same f: the skin decides only how often the list is rebuilt.
BOOST_AUTO_TEST_CASE(f_does_not_depend_on_the_skin) {
  auto s = perturbed_scene();
  std::vector<std::vector<double>> reference;
  auto y = s.init.y;
  for (int c = 0; c < 12; ++c) {
    reference.push_back(rhs_of(s.rhs, y));
    drift(s.rhs, y, 0.1);
  }
  for (double skin : {0.0, 0.05, 1.5}) {
    SphRhs other(s.c.model, s.init.mass);
    other.set_neighbor_skin(skin * s.c.model.h0);
    y = s.init.y;
    for (int c = 0; c < 12; ++c) {
      BOOST_TEST_REQUIRE((rhs_of(other, y) == reference[static_cast<std::size_t>(c)]),
                         "skin " << skin << " h0, call " << c);
      drift(s.rhs, y, 0.1);
    }
  }
}

#ifdef _OPENMP
// The list is built by blocks of rows per thread; with the rows in state order the list, and f,
// are the same for 1 and 3 threads, also across rebuilds.
BOOST_AUTO_TEST_CASE(reused_list_independent_of_thread_count) {
  auto s = perturbed_scene();
  const int saved = omp_get_max_threads();
  SphRhs one(s.c.model, s.init.mass), three(s.c.model, s.init.mass);
  auto y = s.init.y;
  for (int c = 0; c < 30; ++c) {
    omp_set_num_threads(1);
    const auto a = rhs_of(one, y);
    omp_set_num_threads(3);
    const auto b = rhs_of(three, y);
    BOOST_TEST_REQUIRE((a == b), "call " << c);
    drift(s.rhs, y, 0.01, 0.04);
  }
  omp_set_num_threads(saved);
  BOOST_TEST(one.neighbor_list_builds().moved >= 2);
}
#endif

// neighbors() (assembled from the candidate list) is exactly the list that build_neighbor_list
// gives for r < (R_i + R_j)/2, R = max(h, H): the same pairs with the same displacements.
BOOST_AUTO_TEST_CASE(neighbors_are_the_pairs_within_the_supports) {
  auto s = perturbed_scene();
  auto y = s.init.y;
  drift(s.rhs, y, 0.3); // away from the state of the last build
  rhs_of(s.rhs, y);
  const auto &f = s.rhs.fields();
  const ConstStateView v(y.data(), s.rhs.layout());
  const auto n = static_cast<std::size_t>(v.x.size());
  std::vector<double> x(n), yy(n), R(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = s.c.model.box.wrap(v.x[static_cast<Eigen::Index>(i)]);
    yy[i] = s.c.model.box.wrap(v.y[static_cast<Eigen::Index>(i)]);
    R[i] = std::max(f.h[i], f.H[i]);
  }
  NeighborList brute;
  build_neighbor_list_brute_force(s.c.model.box, x, yy, R, brute);
  BOOST_TEST(s.rhs.neighbors().pairs() == brute.pairs());
  BOOST_TEST((sorted_rows(s.rhs.neighbors()) == sorted_rows(brute)));
  BOOST_TEST(s.rhs.interacting_pairs() == static_cast<std::int64_t>(brute.pairs() - n));
}

// The same state in another internal order: a second RHS first evaluated on a shifted state (so
// its cells, and the order of its particles, differ) gives bitwise the same f on y.
BOOST_AUTO_TEST_CASE(f_does_not_depend_on_the_internal_order) {
  auto s = perturbed_scene();
  SphRhs other(s.c.model, s.init.mass);
  other.set_neighbor_skin(10.0); // room for the shift below: the order of `shifted` is kept
  auto shifted = s.init.y;
  StateView v(shifted.data(), other.layout());
  v.x.array() += 1.5; // about half the particles change cell (cells are ~3.2 wide)
  v.y.array() -= 0.9;
  rhs_of(other, shifted);
  const auto builds = other.neighbor_builds();
  const auto a = rhs_of(s.rhs, s.init.y);
  const auto b = rhs_of(other, s.init.y);
  BOOST_TEST(other.neighbor_builds() == builds); // evaluated in the order of `shifted`
  BOOST_TEST((a == b));
}

// The drop moved by half the box, so that its quarters sit at the four corners and most of its
// pairs reach across the periodic boundary, then drifted across it with the list reused: f is
// that of the drop in the middle of the box, where no pair wraps (translation invariance; the
// other tests here keep the drop away from the boundary). The shift rounds the positions (ulp
// 7e-15 at x ~ 40), and the kernel sums amplify that by the ratio of their terms to their sum (up
// to ~1e3 at the drop's edge): f agrees to 9e-13 of its largest entry here. A pair lost or imaged
// wrongly changes its particles' entries by O(1) of that scale (4.0 with the sweeps' minimum
// image skipped for the rows far enough inside the box, with too small a margin). The tolerance,
// 1e-9, is three orders above the rounding and nine below such an error.
BOOST_AUTO_TEST_CASE(f_is_invariant_under_a_shift_across_the_periodic_boundary) {
  auto s = perturbed_scene();
  const double half = 0.5 * s.c.model.box.L;
  SphRhs shifted_rhs(s.c.model, s.init.mass);
  auto y = s.init.y, y_shifted = s.init.y;
  {
    StateView v(y_shifted.data(), shifted_rhs.layout());
    v.x.array() += half;
    v.y.array() += half;
  }
  double worst = 0.0;
  for (int c = 0; c < 40; ++c) {
    const auto a = rhs_of(s.rhs, y);
    const auto b = rhs_of(shifted_rhs, y_shifted);
    double scale = 0.0, diff = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      scale = std::max(scale, std::abs(a[k]));
      diff = std::max(diff, std::abs(a[k] - b[k]));
    }
    worst = std::max(worst, diff / scale);
    BOOST_TEST_REQUIRE(diff <= 1e-9 * scale, "call " << c << ": |f - f_shifted| = " << diff);
    drift(s.rhs, y, 0.01, 0.04);
    drift(shifted_rhs, y_shifted, 0.01, 0.04);
  }
  BOOST_TEST_MESSAGE("largest relative difference " << worst);
  BOOST_TEST(shifted_rhs.neighbor_list_builds().moved >= 5); // the list was reused and rebuilt
}
