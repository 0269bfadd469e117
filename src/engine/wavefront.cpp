#include "engine/wavefront.hpp"

#include "vdwsph/parallel.hpp"

#include <stdexcept>
#include <string>

namespace vdw {

void ChunkPlan::assign(const CandidateList &list, std::size_t rows_per_chunk,
                       std::size_t bytes_per_entry) {
  // The lane list reorders rows within its sort windows: a chunk that cut a window would share
  // groups with its neighbour, and two threads would sweep them.
  if (rows_per_chunk == 0 || rows_per_chunk % LaneList::sort_window != 0)
    throw std::invalid_argument("ChunkPlan: rows_per_chunk = " + std::to_string(rows_per_chunk) +
                                " must be a positive multiple of the lane list's sort window (" +
                                std::to_string(LaneList::sort_window) + ")");
  rows_ = list.rows();
  rows_per_chunk_ = rows_per_chunk;
  const std::size_t n = (rows_ + rows_per_chunk_ - 1) / rows_per_chunk_;
  lo_.resize(n);
  hi_.resize(n);
  const auto half = static_cast<std::int64_t>(n / 2);
  parallel_for(static_cast<std::ptrdiff_t>(n), [&](std::ptrdiff_t sc) {
    const auto c = static_cast<std::int64_t>(sc);
    std::int64_t lo = 0, hi = 0; // a chunk holds its own rows' partners
    const RowRange rows = rows_of(static_cast<std::size_t>(c));
    for (auto e = list.offsets[rows.begin]; e < list.offsets[rows.end]; ++e) {
      const auto k = static_cast<std::int64_t>(list.j[static_cast<std::size_t>(e)]) /
                         static_cast<std::int64_t>(rows_per_chunk_) -
                     c;
      // The shorter way round the cycle, so that the last chunks are c's neighbours across the
      // periodic boundary rather than the whole box; any offset gives a superset of the partners.
      const std::int64_t d = k > half    ? k - static_cast<std::int64_t>(n)
                             : k < -half ? k + static_cast<std::int64_t>(n)
                                         : k;
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    if (hi - lo + 1 >= static_cast<std::int64_t>(n))
      lo = -c, hi = static_cast<std::int64_t>(n) - 1 - c; // every chunk, each once
    lo_[static_cast<std::size_t>(c)] = static_cast<std::int32_t>(lo);
    hi_[static_cast<std::size_t>(c)] = static_cast<std::int32_t>(hi);
  });
  // The window: a chunk's span of chunks times the entries of a chunk, both averaged.
  double spanned = 0.0;
  for (std::size_t c = 0; c < n; ++c)
    spanned += static_cast<double>(hi_[c] - lo_[c] + 1);
  const double chunks = static_cast<double>(std::max<std::size_t>(n, 1));
  const double per_chunk = static_cast<double>(list.j.size()) / chunks;
  window_bytes_ =
      static_cast<std::size_t>(spanned / chunks * per_chunk * static_cast<double>(bytes_per_entry));
  if (max_stages * n > done_size_) {
    done_size_ = max_stages * n;
    done_ = std::make_unique<std::atomic<std::uint64_t>[]>(done_size_);
    for (std::size_t k = 0; k < done_size_; ++k)
      done_[k].store(epoch_, std::memory_order_relaxed); // marks of no run (begin_run moves on)
  }
  pending_.resize(max_stages * n);
}

void ChunkPlan::begin_run() { ++epoch_; }

} // namespace vdw
