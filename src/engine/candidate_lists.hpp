// The RHS engine's neighbor lists: partners only, no geometry, built with a skin and reused while
// they still hold every pair (rhs_engine.hpp); each row is sorted by a key (the state index), so
// that a row filtered by the current cutoffs is summed in an order fixed by the current state
// alone. Built on the cell grid of vdwsph/neighbors.hpp, with the same criterion.
#pragma once

#include "vdwsph/box.hpp"
#include "vdwsph/neighbors.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace vdw {

// Rows of partners j with r_ij < (R_i + R_j)/2 (i itself included), without geometry.
struct CandidateList {
  std::vector<std::int64_t> offsets;
  std::vector<std::int32_t> j;

  std::size_t rows() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  std::size_t pairs() const { return j.size(); }
};

// Scratch of build_candidate_lists, kept between builds so that a rebuild of the same size does
// not allocate.
struct CandidateScratch {
  // The particles' positions and radii in cell order (CellGrid::members), padded by a lane group,
  // so that the candidates of a cell are read as whole vectors.
  std::vector<double> x, y, radius, inner_radius;
  std::vector<std::int32_t> members;
  std::vector<std::vector<std::uint64_t>> found;       // per thread: (row, partner)
  std::vector<std::vector<std::uint64_t>> found_inner; // per thread: those of the inner list
  std::vector<std::vector<std::int64_t>>
      position; // per thread: count, then write position, per row
  std::vector<std::vector<std::int64_t>> position_inner;
};

// Builds `out` for the radii `radius` and, in the same sweep, `inner`: the pairs of `out` with
// r_ij < (r_i + r_j)/2 for inner_radius <= radius (elementwise). Each row lists its partners in the
// order in which they appear in `visit` (a permutation of the particles), so that rows come out
// sorted by any key without sorting: the criterion is symmetric, so the sweep visits particles a in
// that order and appends a to the row of each partner b. Threads take blocks of `visit`; the
// blocks' entries go to positions fixed by per-row counts, so the list does not depend on the
// number of threads. Same preconditions as build_neighbor_list.
void build_candidate_lists(const PeriodicBox &box, const CellGrid &grid, std::span<const double> x,
                           std::span<const double> y, std::span<const double> radius,
                           std::span<const double> inner_radius,
                           std::span<const std::int32_t> visit, CandidateList &out,
                           CandidateList &inner, CandidateScratch &scratch);

} // namespace vdw
