// The lane loops (src/engine/lane_pairs.hpp) against plain scalar loops over the same rows:
// the layout keeps every row's entries in order, and a sweep in lanes gives bitwise the sums of a
// scalar loop, with rows of unequal length, a last group shorter than the lane count, masked
// terms, and the weights that the density sweep stores for the later sweeps.
#define BOOST_TEST_MODULE lane_pairs
#include <boost/test/unit_test.hpp>

#include <algorithm>

#include "engine/lane_pairs.hpp"
#include "vdwsph/kernel.hpp"

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

using namespace vdw;

namespace {

struct Scene {
  PeriodicBox box{20.0};
  std::vector<double> x, y, radius, m;
  CandidateList list, inner;
};

// Random particles with unequal radii (rows of unequal length, pairs across the boundary); the
// count is not a multiple of the lane count, so the last group is short.
Scene make_scene(std::size_t n, unsigned seed) {
  Scene s;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(0.0, s.box.L), rad(1.0, 3.0), mass(0.5, 1.5);
  for (std::size_t i = 0; i < n; ++i) {
    s.x.push_back(pos(rng));
    s.y.push_back(pos(rng));
    s.radius.push_back(rad(rng));
    s.m.push_back(mass(rng));
  }
  CellGrid grid;
  grid.build(s.box, s.x, s.y, 1.0);
  grid.set_radii(s.radius);
  std::vector<std::int32_t> visit(n);
  for (std::size_t i = 0; i < n; ++i)
    visit[i] = static_cast<std::int32_t>(i);
  CandidateScratch scratch;
  build_candidate_lists(s.box, grid, s.x, s.y, s.radius, s.radius, visit, s.list, s.inner, scratch);
  return s;
}

// Each pair's smoothing length: h_ij = (R_i + R_j)/2 scaled by 0.8, so that some listed pairs
// are out of range and their terms are masked.
double inv_h(const Scene &s, std::size_t i, std::size_t j) {
  return 2.0 / (0.8 * (s.radius[i] + s.radius[j]));
}

} // namespace

BOOST_AUTO_TEST_CASE(layout_keeps_each_row_in_order) {
  const auto s = make_scene(203, 1);
  LaneList lanes;
  lanes.assign(s.list, false);
  BOOST_TEST(lanes.rows == s.list.rows());
  // Each row in exactly one lane of one group.
  std::vector<int> seen(lanes.rows, 0);
  for (const auto i : lanes.order)
    ++seen[static_cast<std::size_t>(i)];
  BOOST_TEST(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
  // Rows grouped longest first within each window need no more slots than consecutive rows: for
  // a fixed group size, sorted values minimise the sum of the groups' maxima.
  std::int64_t consecutive = 0;
  for (std::size_t g = 0; g < lanes.groups(); ++g) {
    std::int64_t longest = 0;
    for (std::size_t i = g * lane_count; i < std::min(lanes.rows, (g + 1) * lane_count); ++i)
      longest = std::max(longest, s.list.offsets[i + 1] - s.list.offsets[i]);
    consecutive += longest * static_cast<std::int64_t>(lane_count);
  }
  BOOST_TEST(static_cast<std::int64_t>(lanes.j.size()) <= consecutive);
  for (std::size_t g = 0; g < lanes.groups(); ++g)
    for (std::size_t l = 0; l < lane_count && g * lane_count + l < lanes.rows; ++l) {
      const auto i = static_cast<std::size_t>(lanes.order[g * lane_count + l]);
      const auto begin = s.list.offsets[i], n = s.list.offsets[i + 1] - begin;
      BOOST_TEST(lanes.length[i] == static_cast<double>(n));
      for (std::int64_t t = 0; t < lanes.steps[g]; ++t) {
        const auto slot =
            static_cast<std::size_t>(lanes.first[g]) + static_cast<std::size_t>(t) * lane_count + l;
        const std::int32_t want = t < n ? s.list.j[static_cast<std::size_t>(begin + t)]
                                        : static_cast<std::int32_t>(i); // padding: the row
        BOOST_TEST(lanes.j[slot] == want);
      }
    }
}

BOOST_AUTO_TEST_CASE(sweeps_equal_scalar_loops_bitwise) {
  const auto s = make_scene(203, 2);
  const std::size_t n = s.x.size();
  // Scalar reference: a density sum with a kernel cutoff, and a gradient sum over the same pairs.
  std::vector<double> rho_ref(n, 0.0), gx_ref(n, 0.0), gy_ref(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    double rho = 0.0, gx = 0.0, gy = 0.0;
    for (auto k = s.list.offsets[i]; k < s.list.offsets[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(s.list.j[static_cast<std::size_t>(k)]);
      const double dx = s.box.min_image_near(s.x[i] - s.x[j]);
      const double dy = s.box.min_image_near(s.y[i] - s.y[j]);
      const double r = std::sqrt(dx * dx + dy * dy), ih = inv_h(s, i, j);
      if (r * ih >= 1.0)
        continue;
      rho += s.m[j] * LucyKernel::w_inv(r, ih);
      if (r > 0.0) {
        const double w_r = LucyKernel::dw_dr_over_r_inv(r, ih);
        gx += s.m[j] * (w_r * dx);
        gy += s.m[j] * (w_r * dy);
      }
    }
    rho_ref[i] = rho;
    gx_ref[i] = gx;
    gy_ref[i] = gy;
  }

  const double *m = s.m.data();
  // The sweep's particle records: x, y, radius, - (gather_quad reads four fields).
  constexpr std::size_t stride = 4;
  std::vector<double> record(n * stride, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    record[i * stride] = s.x[i];
    record[i * stride + 1] = s.y[i];
    record[i * stride + 2] = s.radius[i];
  }
  LaneList lanes;
  lanes.assign(s.list, true);
  std::vector<double> rho(n, -1.0), gx(n, -1.0), gy(n, -1.0);
  sweep_candidates<Lanes>(
      lanes, s.box, record.data(), RecordStride<stride>{}, GroupRange{0, lanes.groups()},
      [&](const LaneIndex &i) { return gather_quad(record.data(), stride, i).c; },
      [&](Lanes &acc, const Lanes &R_i, const LaneIndex &j, const QuadLanes &p, const Lanes &,
          const Lanes &, const Lanes &r2, const LaneMask &valid) {
        const Lanes r = lane_sqrt(r2), ih = 2.0 / (0.8 * (R_i + p.c));
        const LaneMask in = valid && r * ih < 1.0;
        acc += zero_where(!in, gather(m, j) * LucyKernel::w_inv(r, ih));
        return zero_where(!(in && r2 != 0.0), LucyKernel::dw_dr_over_r_inv(r, ih));
      },
      [&](const GroupRows &rows, const Lanes &acc) { rows.put(rho.data(), acc); });
  struct Grad {
    Lanes x, y;
  };
  sweep_stored<Grad>(
      lanes, s.box, record.data(), RecordStride<stride>{}, GroupRange{0, lanes.groups()},
      [](const LaneIndex &) { return 0; },
      [&](Grad &acc, int, const LaneIndex &j, const QuadLanes &, const Lanes &dx, const Lanes &dy,
          const Lanes &w) {
        acc.x += gather(m, j) * (w * dx);
        acc.y += gather(m, j) * (w * dy);
      },
      [&](const GroupRows &rows, const Grad &acc) {
        rows.put(gx.data(), acc.x);
        rows.put(gy.data(), acc.y);
      });
  // Bitwise: memcmp, so that -0 against +0 would fail too.
  BOOST_TEST(std::memcmp(rho.data(), rho_ref.data(), n * sizeof(double)) == 0);
  BOOST_TEST(std::memcmp(gx.data(), gx_ref.data(), n * sizeof(double)) == 0);
  BOOST_TEST(std::memcmp(gy.data(), gy_ref.data(), n * sizeof(double)) == 0);
  double rho_sum = 0.0, g_sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    rho_sum += rho[i];
    g_sum += std::abs(gx[i]);
  }
  BOOST_TEST(rho_sum > 0.0); // the sums did real work
  BOOST_TEST(g_sum > 0.0);
}

BOOST_AUTO_TEST_CASE(masked_terms_leave_sums_unchanged) {
  // zero_where gives +0; an accumulator that starts at +0 is never -0, so adding the masked
  // +0 or a product that rounds to -0 leaves it bitwise as it was.
  const Lanes v(-3.0);
  const Lanes z = zero_where(v < 0.0, v);
  for (std::size_t l = 0; l < lane_count; ++l)
    BOOST_TEST(!std::signbit(z[l]));
  Lanes acc(0.0);
  acc += Lanes(-0.0);
  for (std::size_t l = 0; l < lane_count; ++l)
    BOOST_TEST(!std::signbit(acc[l]));
}

// gather_quad moves four consecutive fields of each lane's record into lane order, with any
// indices (repeated ones included, as a short group's padding repeats its last row) and any
// stride and offset into the record (the sweeps read fields 0-3, 4-7 and 8-11 of records of 4, 8
// and 12 fields). Every value is distinct, so a lane or field out of place cannot match.
BOOST_AUTO_TEST_CASE(gather_quad_puts_each_field_in_lane_order) {
  constexpr std::size_t n = 37;
  std::mt19937 rng(11);
  std::uniform_int_distribution<std::int32_t> pick(0, n - 1);
  for (const std::size_t stride : {4U, 8U, 12U}) {
    std::vector<double> record(n * stride);
    for (std::size_t k = 0; k < record.size(); ++k)
      record[k] = 1000.0 * static_cast<double>(k / stride) + static_cast<double>(k % stride);
    for (std::size_t offset = 0; offset + 4 <= stride; offset += 4) {
      for (int trial = 0; trial < 20; ++trial) {
        LaneIndex index{};
        for (auto &i : index)
          i = trial == 0 ? 3 : pick(rng); // trial 0: every lane the same row
        const QuadLanes q = gather_quad(record.data() + offset, stride, index);
        for (std::size_t l = 0; l < lane_count; ++l) {
          const double *r = &record[static_cast<std::size_t>(index[l]) * stride + offset];
          BOOST_TEST_CONTEXT("stride " << stride << " offset " << offset << " lane " << l) {
            BOOST_TEST(q.a[l] == r[0]);
            BOOST_TEST(q.b[l] == r[1]);
            BOOST_TEST(q.c[l] == r[2]);
            BOOST_TEST(q.d[l] == r[3]);
          }
        }
      }
    }
  }
}
