// The RHS runs its density, gradient and force sweeps as a wavefront over chunks of rows
// (wavefront.hpp): stage s of a chunk may run only once stage s - 1 has run on every chunk that
// holds a partner of its rows. These tests hold the plan's partner ranges to the list, the
// scheduler to that order on 1 to 3 threads, and the RHS to bitwise the f of whole sweeps run one
// after another.
#define BOOST_TEST_MODULE wavefront
#include <boost/test/unit_test.hpp>

#include "scene_fixture.hpp"

#include "engine/rhs_engine.hpp"
#include "engine/wavefront.hpp"

#include <atomic>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace vdw;

namespace {

// n rows on a ring: row k's partners are k + d (mod n) for random d in [-reach, reach], so the
// first rows' partners include the last ones, as across a periodic boundary.
CandidateList ring_list(std::size_t n, int reach, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> offset(-reach, reach);
  CandidateList list;
  list.offsets.push_back(0);
  for (std::size_t k = 0; k < n; ++k) {
    std::set<std::int32_t> row{static_cast<std::int32_t>(k)};
    for (int e = 0; e < 20; ++e) {
      const auto j =
          (static_cast<long>(k) + offset(rng) + static_cast<long>(n)) % static_cast<long>(n);
      row.insert(static_cast<std::int32_t>(j));
    }
    list.j.insert(list.j.end(), row.begin(), row.end());
    list.offsets.push_back(static_cast<std::int64_t>(list.j.size()));
  }
  return list;
}

// Chunk c + k (mod chunks) for a cyclic offset k.
std::size_t chunk_at(const ChunkPlan &plan, std::size_t c, long k) {
  const auto n = static_cast<long>(plan.chunks());
  return static_cast<std::size_t>(((static_cast<long>(c) + k) % n + n) % n);
}

// The chunks that hold a partner of chunk c's rows, from the list itself.
std::set<std::size_t> partner_chunks(const CandidateList &list, const ChunkPlan &plan,
                                     std::size_t c) {
  std::set<std::size_t> out;
  const RowRange rows = plan.rows_of(c);
  for (auto e = list.offsets[rows.begin]; e < list.offsets[rows.end]; ++e)
    out.insert(static_cast<std::size_t>(list.j[static_cast<std::size_t>(e)]) /
               plan.rows_per_chunk());
  return out;
}

// y with every particle moved by up to 0.02 (well inside the skin, so the list is kept) and every
// velocity and energy changed, so that every field a sweep reads differs.
std::vector<double> moved_state(const std::vector<double> &y, const StateLayout &layout) {
  auto out = y;
  StateView v(out.data(), layout);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.02, 0.02);
  for (Eigen::Index i = 0; i < v.x.size(); ++i) {
    v.x[i] += u(rng);
    v.y[i] += u(rng);
    v.vx[i] += 5.0 * u(rng);
    v.vy[i] += 5.0 * u(rng);
    if (v.u.size())
      v.u[i] *= 1.0 + u(rng);
  }
  return out;
}

} // namespace

// Every partner of every row lies in its chunk's cyclic range, and the ranges stay local (a
// range of all chunks would be correct but would make the wavefront a sequence of whole sweeps).
BOOST_AUTO_TEST_CASE(partner_ranges_hold_every_partner) {
  const std::size_t n = 2000, rows = 128;
  const CandidateList list = ring_list(n, 150, 3);
  ChunkPlan plan;
  // A chunk must hold whole sort windows of the lane list (its groups mix the rows of a window).
  BOOST_CHECK_THROW(plan.assign(list, LaneList::sort_window / 2, 1), std::invalid_argument);
  plan.assign(list, rows, 1);
  BOOST_TEST(plan.chunks() == 16U); // 2000 / 128, rounded up
  for (std::size_t c = 0; c < plan.chunks(); ++c) {
    BOOST_TEST_CONTEXT("chunk " << c) {
      std::set<std::size_t> in_range;
      for (long k = plan.lo(c); k <= plan.hi(c); ++k)
        in_range.insert(chunk_at(plan, c, k));
      for (const std::size_t p : partner_chunks(list, plan, c))
        BOOST_TEST(in_range.count(p) == 1U);
      // reach 150 rows < 2 chunks each way (plus the chunk's own 128 rows)
      BOOST_TEST(plan.hi(c) - plan.lo(c) + 1 <= 5);
    }
  }
  // The first chunk's partners include the last chunk, across the ring's seam, and its range
  // reaches it the short way round.
  BOOST_TEST(partner_chunks(list, plan, 0).count(plan.chunks() - 1) == 1U);
  BOOST_TEST(plan.lo(0) < 0);
}

// Each (stage, chunk) runs exactly once, and never before stage s - 1 of one of its partner chunks,
// on 1, 2 and 3 threads, for every range of stages, interleaved or stage by stage.
BOOST_AUTO_TEST_CASE(stages_run_once_after_their_partners) {
  const CandidateList list = ring_list(3000, 200, 5);
  ChunkPlan plan;
#ifdef _OPENMP
  const int saved = omp_get_max_threads();
#endif
  // Entries of 1 byte: a window far below the cache, so the stages interleave; of 1 MiB: far
  // above, so each thread runs a stage on all its chunks before the next.
  for (const std::size_t bytes : {std::size_t{1}, std::size_t{1} << 20}) {
    plan.assign(list, 128, bytes);
    BOOST_TEST(plan.interleaves() == (bytes == 1));
    const std::size_t chunks = plan.chunks();
    std::vector<std::set<std::size_t>> partners(chunks);
    for (std::size_t c = 0; c < chunks; ++c)
      partners[c] = partner_chunks(list, plan, c);
    for (const int threads : {1, 2, 3}) {
#ifdef _OPENMP
      omp_set_num_threads(threads);
#endif
      for (const auto &[first, last] : {std::pair{0UL, 2UL}, {1UL, 2UL}, {0UL, 1UL}, {2UL, 2UL}}) {
        BOOST_TEST_CONTEXT("bytes " << bytes << ", threads " << threads << ", stages " << first
                                    << "-" << last) {
          auto runs = std::make_unique<std::atomic<int>[]>(3 * chunks);
          std::atomic<int> early{0};
          plan.run(first, last, [&](std::size_t s, std::size_t c) {
            if (s > first)
              for (const std::size_t p : partners[c])
                if (runs[(s - 1) * chunks + p].load() == 0)
                  ++early;
            ++runs[s * chunks + c];
          });
          BOOST_TEST(early.load() == 0);
          for (std::size_t s = 0; s < 3; ++s)
            for (std::size_t c = 0; c < chunks; ++c)
              BOOST_TEST(runs[s * chunks + c].load() == (s >= first && s <= last ? 1 : 0));
        }
      }
    }
  }
#ifdef _OPENMP
  omp_set_num_threads(saved);
#endif
}

// The wavefront's f is bitwise the f of the three whole sweeps run one after another
// (RhsEngine::run_phase), on 1 and 3 threads. The call before moves every particle and changes
// every velocity, so a chunk that read a partner's field before the wavefront had written it would
// read the previous call's value and change f. 3,600 particles in 29 chunks: each chunk's partners
// span a few of them, so most chunks run ahead of the others' sweeps. The paper's setting at 57,600
// particles has a window beyond ChunkPlan::cache_bytes (15 MB), and runs stage by stage.
BOOST_AUTO_TEST_CASE(wavefront_gives_the_f_of_whole_sweeps) {
  for (const int side : {60, 240}) {
    for (const bool paper : {true, false}) {
      if (side == 240 && !paper)
        continue;
      const std::string n = std::to_string(side), L = std::to_string(2 * side);
      std::vector<std::string> o{"lattice.nx=" + n, "lattice.ny=" + n, "box.L=" + L};
      if (!paper) // one range, constant smoothing lengths (the benchmark's LAMMPS scene)
        o.insert(o.end(), {"kernel.h0=3.12", "kernel.H0=3.12", "adke.enabled=false"});
      auto s = test::perturbed_scene(o);
      s.rhs.evaluate(0.0, s.init.y.data(), std::vector<double>(s.init.y.size()).data());
      BOOST_TEST(engine_of(s.rhs).chunk_plan().interleaves() == (side == 60));
      // The call before: every field a sweep reads differs (moved_state).
      const auto before = moved_state(s.init.y, s.rhs.layout());
#ifdef _OPENMP
      const int saved = omp_get_max_threads();
#endif
      for (const int threads : {1, 3}) {
#ifdef _OPENMP
        omp_set_num_threads(threads);
#endif
        BOOST_TEST_CONTEXT((paper ? "paper" : "one range")
                           << ", N = " << side * side << ", threads " << threads) {
          std::vector<double> wave(s.init.y.size()), whole(s.init.y.size());
          s.rhs.evaluate(0.0, before.data(), whole.data());
          s.rhs.evaluate(0.0, s.init.y.data(), wave.data());
          const auto builds = s.rhs.neighbor_builds();
          s.rhs.evaluate(0.0, before.data(), whole.data());
          for (const auto phase :
               {RhsEngine::Phase::density, RhsEngine::Phase::gradients, RhsEngine::Phase::forces})
            engine_of(s.rhs).run_phase(phase, s.init.y.data(), whole.data());
          BOOST_TEST(s.rhs.neighbor_builds() == builds); // both on one list, the fields were stale
          BOOST_TEST(std::memcmp(wave.data(), whole.data(), wave.size() * sizeof(double)) == 0);
        }
      }
#ifdef _OPENMP
      omp_set_num_threads(saved);
#endif
    }
  }
}

// The profiling entry point behind bench/cache_penalty.cpp runs run_phase's sweep on chunks
// alone, and its pieces give bitwise the ydot of whole sweeps (run_phase), the pieces of each
// sweep taken in reverse order:
//   - forces: every row's accelerations and heating, set to NaN before, are written;
//   - gradients: run after a density phase of a new state, whose gradients are still those of
//     the state before (every particle moved, every velocity changed), so a chunk it skipped
//     would give its partners stale gradients and change the forces;
//   - density: run on the density run_phase left, so only a piece that wrote a wrong field is
//     seen here (its sums from a stale state cannot be set up through the public calls).
// Calls out of order or past the last chunk are refused.
BOOST_AUTO_TEST_CASE(sweeps_on_chunks_give_the_f_of_whole_sweeps) {
  const std::vector<std::string> o{"lattice.nx=60", "lattice.ny=60", "box.L=120"};
  auto s = test::perturbed_scene(o);
  const double *y = s.init.y.data();
  const auto before = moved_state(s.init.y, s.rhs.layout());
  std::vector<double> whole(s.init.y.size());
  s.rhs.evaluate(0.0, y, whole.data());
  for (const auto phase :
       {RhsEngine::Phase::density, RhsEngine::Phase::gradients, RhsEngine::Phase::forces})
    engine_of(s.rhs).run_phase(phase, y, whole.data());
  const std::size_t n = engine_of(s.rhs).chunk_plan().chunks(), half = n / 2;
  BOOST_TEST_REQUIRE(n > 2);
  auto pieces = whole;
  StateView d(pieces.data(), s.rhs.layout());
  d.vx.setConstant(std::numeric_limits<double>::quiet_NaN());
  d.vy.setConstant(std::numeric_limits<double>::quiet_NaN());
  d.u.setConstant(std::numeric_limits<double>::quiet_NaN());
  const auto builds = s.rhs.neighbor_builds();
  s.rhs.evaluate(0.0, before.data(), std::vector<double>(s.init.y.size()).data());
  engine_of(s.rhs).run_phase(RhsEngine::Phase::density, y, pieces.data());
  for (const auto phase :
       {RhsEngine::Phase::density, RhsEngine::Phase::gradients, RhsEngine::Phase::forces}) {
    engine_of(s.rhs).run_phase_on_chunks(phase, half, n, pieces.data());
    engine_of(s.rhs).run_phase_on_chunks(phase, 0, half, pieces.data());
  }
  BOOST_TEST(s.rhs.neighbor_builds() == builds); // one list throughout
  BOOST_TEST(std::memcmp(pieces.data(), whole.data(), whole.size() * sizeof(double)) == 0);
  BOOST_CHECK_THROW(
      engine_of(s.rhs).run_phase_on_chunks(RhsEngine::Phase::neighbors, 0, 1, pieces.data()),
      std::logic_error);
  BOOST_CHECK_THROW(
      engine_of(s.rhs).run_phase_on_chunks(RhsEngine::Phase::forces, 0, n + 1, pieces.data()),
      std::logic_error);
  auto fresh = test::perturbed_scene(o);
  BOOST_CHECK_THROW(
      engine_of(fresh.rhs).run_phase_on_chunks(RhsEngine::Phase::density, 0, 1, pieces.data()),
      std::logic_error);
}
