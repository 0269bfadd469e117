#define BOOST_TEST_MODULE neighbors
#include <boost/test/unit_test.hpp>

#include "neighbor_rows.hpp"
#include "vdwsph/neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>
#include <vector>

using namespace vdw;

namespace {

using test::sorted_rows;

// Random particles in the box with radii spread over [r_lo, r_hi]: the criterion
// r < (R_i + R_j)/2 with unequal radii, pairs across the periodic boundary, and (for r_hi near L/2)
// searches that span the whole box.
void compare_with_brute_force(double L, std::size_t n, double r_lo, double r_hi, unsigned seed) {
  const PeriodicBox box{L};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(0.0, L), rad(r_lo, r_hi);
  std::vector<double> x(n), y(n), r(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = pos(rng);
    y[i] = pos(rng);
    r[i] = rad(rng);
  }
  CellGrid grid;
  grid.build(box, x, y, r_lo);
  grid.set_radii(r);
  NeighborList fast, brute;
  build_neighbor_list(box, grid, x, y, r, fast);
  build_neighbor_list_brute_force(box, x, y, r, brute);
  BOOST_TEST(fast.pairs() == brute.pairs());
  BOOST_TEST((sorted_rows(fast) == sorted_rows(brute)));
  // The list is symmetric: j in row i <=> i in row j, with opposite displacement (exactly).
  const auto rw = sorted_rows(fast);
  for (std::size_t i = 0; i < n; ++i)
    for (auto &[j, dx, dy] : rw[i]) {
      const auto &other = rw[static_cast<std::size_t>(j)];
      const bool found = std::any_of(other.begin(), other.end(), [&](auto &t) {
        return std::get<0>(t) == static_cast<int>(i) && std::get<1>(t) == -dx &&
               std::get<2>(t) == -dy;
      });
      BOOST_TEST_REQUIRE(found);
    }
}

} // namespace

BOOST_AUTO_TEST_CASE(cell_list_equals_brute_force_uniform_radius) {
  compare_with_brute_force(60.0, 900, 3.12, 3.12 + 1e-12, 1);
}

BOOST_AUTO_TEST_CASE(cell_list_equals_brute_force_adaptive_radii) {
  compare_with_brute_force(60.0, 900, 2.0, 14.0, 2);
}

BOOST_AUTO_TEST_CASE(cell_list_equals_brute_force_radii_up_to_half_box) {
  compare_with_brute_force(20.0, 300, 1.0, 10.0, 3);
}

// A drop in a box of side 1e5 with cells of side >= 3: (L / 3)^2 = 1.1e9 cells (13 GB) if the grid
// followed the box; it holds at most 4 per particle, and the list is still the exact one.
BOOST_AUTO_TEST_CASE(cell_count_is_bounded_by_the_particles_not_the_box) {
  const PeriodicBox box{1e5};
  const std::size_t n = 200;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(0.0, 20.0), rad(3.0, 6.0);
  std::vector<double> x(n), y(n), r(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = pos(rng);
    y[i] = i % 10 == 0 ? box.wrap(-pos(rng)) : pos(rng); // some across the periodic edge
    r[i] = rad(rng);
  }
  CellGrid grid;
  grid.build(box, x, y, 3.0);
  BOOST_TEST(grid.cells_per_side() * grid.cells_per_side() <= 4 * static_cast<int>(n));
  grid.set_radii(r);
  NeighborList fast, brute;
  build_neighbor_list(box, grid, x, y, r, fast);
  build_neighbor_list_brute_force(box, x, y, r, brute);
  BOOST_TEST(fast.pairs() > n); // not only the self pairs: the drop is dense
  BOOST_TEST((sorted_rows(fast) == sorted_rows(brute)));
}

BOOST_AUTO_TEST_CASE(self_pair_listed_and_radius_checked) {
  const PeriodicBox box{10.0};
  std::vector<double> x{1.0}, y{1.0}, r{2.0};
  NeighborList nl;
  build_neighbor_list_brute_force(box, x, y, r, nl);
  BOOST_TEST(nl.pairs() == 1u);
  BOOST_TEST(nl.j[0] == 0);
  BOOST_TEST(nl.r[0] == 0.0);
  std::vector<double> too_big{5.1};
  BOOST_CHECK_THROW(build_neighbor_list_brute_force(box, x, y, too_big, nl), std::runtime_error);
}

// PeriodicBox::wrap returns coordinates inside the box unchanged without calling fmod; the result
// must be bitwise fmod's, as the unwrapped definition gives it: inside, on both walls, outside on
// either side by less and more than a box, at -0, and at a tiny negative that fmod rounds up to L.
BOOST_AUTO_TEST_CASE(wrap_equals_the_fmod_definition) {
  const PeriodicBox box{60.0};
  auto reference = [&](double x) {
    double w = std::fmod(x, box.L);
    if (w < 0.0)
      w += box.L;
    return w >= box.L ? 0.0 : w;
  };
  const double L = box.L;
  for (const double x : {0.0, -0.0, 1e-300, 12.345, std::nextafter(L, 0.0), L,
                         std::nextafter(L, 2 * L), 61.5, 3.5 * L, -1e-17, -0.25, -L, -2.75 * L}) {
    const double got = box.wrap(x), want = reference(x);
    BOOST_TEST_CONTEXT("x = " << x) {
      BOOST_TEST(std::signbit(got) == std::signbit(want));
      BOOST_TEST(got == want);
      BOOST_TEST(got >= 0.0);
      BOOST_TEST(got < L);
    }
  }
}
