// Test helper: a neighbor list as comparable rows, each sorted by (j, dx, dy), so that two lists
// built in different orders compare equal exactly when they hold the same pairs.
#pragma once

#include "vdwsph/neighbors.hpp"

#include <algorithm>
#include <cstdint>
#include <tuple>
#include <vector>

namespace vdw::test {

using NeighborRows = std::vector<std::vector<std::tuple<int, double, double>>>;

inline NeighborRows sorted_rows(const NeighborList &nl) {
  NeighborRows out(nl.rows());
  for (std::size_t i = 0; i < nl.rows(); ++i) {
    for (auto k = nl.offsets[i]; k < nl.offsets[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      out[i].emplace_back(nl.j[uk], nl.dx[uk], nl.dy[uk]);
    }
    std::sort(out[i].begin(), out[i].end());
  }
  return out;
}

// Largest pair count in one row: a row sum of that many terms carries at most that many roundings
// of relative size eps (the bound of the conservation tests' tolerances).
inline double max_row(const NeighborList &nl) {
  std::int64_t m = 0;
  for (std::size_t i = 0; i < nl.rows(); ++i)
    m = std::max(m, nl.offsets[i + 1] - nl.offsets[i]);
  return static_cast<double>(m);
}

} // namespace vdw::test
