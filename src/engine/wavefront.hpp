// The RHS's three sweeps (density, gradients, forces) as a wavefront over chunks of rows, so that
// a chunk's slots of the candidate list are still in cache when the next sweep reads them.
//
// Why: the sweeps read the list's slots (partner indices and stored kernel weights) three times per
// evaluation. Run one after another over the whole list, each re-reads it from memory once it no
// longer fits in cache (about 10 MB at N = 14,400 with 50 neighbours, 200 MB at N = 57,600 in the
// paper's configuration). Run chunk by chunk, a chunk's gradients follow its density as soon as its
// partners' densities are known, and its forces as soon as its partners' gradients are: the slots
// are read again a few chunks later, from cache.
//
// Chunk c holds the rows [c C_r, (c + 1) C_r) of the internal order, C_r = rows_per_chunk, one or
// more of the lane list's sort windows (lane_pairs.hpp), so the groups of a chunk are whole and
// hold exactly its rows. Stage s of chunk c (s > first) runs once stage s - 1 has run on every
// chunk that holds a partner of c's rows: the cyclic range c + lo_c ... c + hi_c (periodic images
// make the first rows' partners the last ones). Every row's sums read only finished partner
// fields, and each row is summed by one thread in list order, so the result is bitwise that of
// three whole sweeps, for any thread count and any order of the chunks (tests/test_wavefront.cpp).
//
// One OpenMP region runs all the stages: each thread owns a contiguous range of chunks, runs stage
// `first` on them in order, and after each one runs whatever later stage of its own chunks has
// become ready; at the end it waits (spinning) for the partners other threads still owe it. A
// thread never waits while it has runnable work, and stage `first` waits for nothing, so no thread
// waits for ever.
#pragma once

#include "engine/candidate_lists.hpp"
#include "engine/lane_pairs.hpp"
#include "engine/simd.hpp"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>
#if defined(__SSE2__)
#include <immintrin.h>
#endif
#ifdef _OPENMP
#include <omp.h>
#endif

namespace vdw {

struct RowRange {
  std::size_t begin = 0, end = 0;
};

class ChunkPlan {
public:
  static constexpr std::size_t max_stages = 3;

  // The chunks of `list` (rows in internal order), rows_per_chunk rows each (the last may be
  // shorter; a multiple of LaneList::sort_window, else std::invalid_argument), and their partner
  // ranges; bytes_per_entry: what a sweep reads per list entry.
  void assign(const CandidateList &list, std::size_t rows_per_chunk, std::size_t bytes_per_entry);
  std::size_t chunks() const { return lo_.size(); }
  std::size_t rows_per_chunk() const { return rows_per_chunk_; }
  RowRange rows_of(std::size_t c) const {
    return {c * rows_per_chunk_, std::min((c + 1) * rows_per_chunk_, rows_)};
  }
  // The bytes a chunk's sweeps read between its density and its forces: the list entries of the
  // chunks its partner range spans, on average. Up to cache_bytes the stages interleave; beyond,
  // stage `first` runs on every chunk of a thread before the next stage starts: the slots would
  // come from memory anyway, and three sweeps streaming at once ran 1-5 % slower than one after
  // another (the paper's scene at N = 57,600, then a 15 MB window; 12.3 MB with one list per
  // range, rhs.hpp). Interleaving gained 2 % at 5.8 MB and cost nothing at 7.3 MB
  // (docs/performance.md, "Wavefront"; at 12.3 MB it still gains nothing, "One list per range").
  std::size_t window_bytes() const { return window_bytes_; }
  bool interleaves() const { return window_bytes_ <= cache_bytes; }
  static constexpr std::size_t cache_bytes = std::size_t{8} << 20;
  // The cyclic offsets of the chunks that hold c's partners.
  std::int32_t lo(std::size_t c) const { return lo_[c]; }
  std::int32_t hi(std::size_t c) const { return hi_[c]; }

  // stage(s, c) for s = first ... last and every chunk c, in the order described above (called
  // inside one OpenMP region: stage must not throw).
  template <class Stage> void run(std::size_t first, std::size_t last, Stage &&stage);

private:
  std::size_t rows_ = 0, rows_per_chunk_ = 1, window_bytes_ = 0;
  std::vector<std::int32_t> lo_, hi_;
  // done_[s C + c] == epoch_: stage s of chunk c has run in the current run (no reset per run).
  std::unique_ptr<std::atomic<std::uint64_t>[]> done_;
  std::size_t done_size_ = 0;
  std::uint64_t epoch_ = 0;
  std::vector<std::int32_t> pending_; // per stage, per thread: chunks waiting (own slice of C)

  void begin_run();
  bool done(std::size_t s, std::size_t c) const {
    return done_[s * chunks() + c].load(std::memory_order_acquire) == epoch_;
  }
  void mark(std::size_t s, std::size_t c) {
    done_[s * chunks() + c].store(epoch_, std::memory_order_release);
  }
  // Stage s - 1 has run on every partner chunk of c. The two ends of the range are the chunks most
  // likely to be missing (the newest, and the far side of the box), so they are tested first.
  bool ready(std::size_t s, std::size_t c) const {
    const auto n = static_cast<std::int64_t>(chunks());
    auto at = [&](std::int32_t k) {
      return static_cast<std::size_t>(((static_cast<std::int64_t>(c) + k) % n + n) % n);
    };
    if (!done(s - 1, at(hi_[c])) || !done(s - 1, at(lo_[c])))
      return false;
    for (std::int32_t k = lo_[c] + 1; k < hi_[c]; ++k)
      if (!done(s - 1, at(k)))
        return false;
    return true;
  }
};

template <class Stage> void ChunkPlan::run(std::size_t first, std::size_t last, Stage &&stage) {
  begin_run();
  const std::size_t n = chunks();
#pragma omp parallel
  {
    std::size_t threads = 1, t = 0;
#ifdef _OPENMP
    threads = static_cast<std::size_t>(omp_get_num_threads());
    t = static_cast<std::size_t>(omp_get_thread_num());
#endif
    const std::size_t c0 = t * n / threads, c1 = (t + 1) * n / threads;
    std::int32_t *waiting[max_stages];
    std::size_t count[max_stages] = {};
    for (std::size_t s = 0; s < max_stages; ++s)
      waiting[s] = pending_.data() + s * n + c0;
    auto finish = [&](std::size_t s, std::size_t c) VDWSPH_INLINE {
      mark(s, c);
      if (s < last)
        waiting[s + 1][count[s + 1]++] = static_cast<std::int32_t>(c);
    };
    // Every waiting chunk whose partners are ready, stage by stage (a chunk made ready at stage s
    // runs stage s + 1 in the same pass if it can).
    auto run_ready = [&]() VDWSPH_INLINE {
      bool ran = false;
      for (std::size_t s = first + 1; s <= last; ++s) {
        std::size_t kept = 0;
        for (std::size_t k = 0; k < count[s]; ++k) {
          const auto c = static_cast<std::size_t>(waiting[s][k]);
          if (ready(s, c)) {
            stage(s, c);
            finish(s, c);
            ran = true;
          } else {
            waiting[s][kept++] = static_cast<std::int32_t>(c);
          }
        }
        count[s] = kept;
      }
      return ran;
    };
    const bool interleave = interleaves();
    for (std::size_t c = c0; c < c1; ++c) {
      stage(first, c);
      finish(first, c);
      if (interleave)
        run_ready();
    }
    // What other threads still owe this one's chunks: spin briefly, then yield the core (more
    // threads than cores would otherwise spin against the thread they wait for).
    for (std::size_t idle = 0;
         std::any_of(count, count + max_stages, [](std::size_t k) { return k > 0; });) {
      if (run_ready()) {
        idle = 0;
      } else if (++idle < 256) {
#if defined(__SSE2__)
        _mm_pause();
#endif
      } else {
        std::this_thread::yield();
      }
    }
  }
}

} // namespace vdw
