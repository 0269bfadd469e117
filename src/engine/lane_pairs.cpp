#include "engine/lane_pairs.hpp"

#include "vdwsph/parallel.hpp"

#include <algorithm>
#include <array>

namespace vdw {

namespace {

// The slot count changes with the grouping of the rows even when the list does not grow: a
// quarter of headroom lets later builds reuse the buffers (no allocation inside the RHS).
template <class Vector> void fit(Vector &v, std::size_t n) {
  if (n > v.capacity())
    v.reserve(n + n / 4);
  v.resize(n);
}

} // namespace

void LaneList::assign(const CandidateList &list, bool with_geometry) {
  rows = list.rows();
  const std::size_t groups = (rows + lane_count - 1) / lane_count;
  first.resize(groups);
  steps.resize(groups);
  length.resize(rows);
  fit(order, rows);
  auto row_length = [&](std::int32_t i) {
    return list.offsets[static_cast<std::size_t>(i) + 1] -
           list.offsets[static_cast<std::size_t>(i)];
  };
  for (std::size_t i = 0; i < rows; ++i)
    order[i] = static_cast<std::int32_t>(i);
  // Longest first, ties by index: a total order, so the layout is the same for any sort (and
  // std::sort, unlike std::stable_sort, allocates nothing).
  for (std::size_t w = 0; w < rows; w += sort_window)
    std::sort(order.begin() + static_cast<std::ptrdiff_t>(w),
              order.begin() + static_cast<std::ptrdiff_t>(std::min(rows, w + sort_window)),
              [&](std::int32_t a, std::int32_t b) {
                const auto la = row_length(a), lb = row_length(b);
                return la != lb ? la > lb : a < b;
              });
  std::int64_t total = 0;
  for (std::size_t g = 0; g < groups; ++g) {
    first[g] = total;
    std::int64_t longest = 0;
    for (std::size_t k = g * lane_count; k < std::min(rows, (g + 1) * lane_count); ++k)
      longest = std::max(longest, row_length(order[k]));
    steps[g] = static_cast<std::int32_t>(longest);
    total += longest * static_cast<std::int64_t>(lane_count);
  }
  const auto slots = static_cast<std::size_t>(total);
  fit(j, slots);
  parallel_for(static_cast<std::ptrdiff_t>(groups), [&](std::ptrdiff_t sg) {
    const auto g = static_cast<std::size_t>(sg);
    const LaneIndex r = group_rows(g);
    std::array<std::int64_t, lane_count> begin{}, n{};
    for (std::size_t l = 0; l < lane_count; ++l) {
      const auto i = static_cast<std::size_t>(r[l]);
      const bool real = g * lane_count + l < rows;
      begin[l] = list.offsets[i];
      n[l] = real ? list.offsets[i + 1] - begin[l] : 0;
      if (real)
        length[i] = static_cast<double>(n[l]);
    }
    // Step by step, so that each step's lane_count slots are written together.
    std::int32_t *out = &j[static_cast<std::size_t>(first[g])];
    for (std::int64_t t = 0; t < steps[g]; ++t, out += lane_count)
      for (std::size_t l = 0; l < lane_count; ++l)
        out[l] = t < n[l] ? list.j[static_cast<std::size_t>(begin[l] + t)] : r[l];
  });
  fit(geometry, with_geometry ? slots : 0);
  streams = slots * (sizeof(std::int32_t) + (with_geometry ? sizeof(double) : 0)) > cache_bytes;
}

} // namespace vdw
