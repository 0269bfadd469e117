// Neighbor search in the periodic box: a cell grid (O(N) build) and a compressed neighbor list.
// The RHS engine builds its own lists on the grid (src/engine/candidate_lists.hpp).
//
// A pair (i, j) is listed for i when r_ij < (R_i + R_j)/2, R being each particle's support radius;
// with constant R this is the usual fixed cutoff. i itself is listed (r = 0), because SPH density
// sums include the self term. The list is "full" (j in i's row and i in j's row), so each
// particle's sums are gathered independently: no write conflicts under OpenMP and bitwise results
// independent of the thread count.
#pragma once

#include "vdwsph/box.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

namespace vdw {

// One row per particle: rows [offsets[i], offsets[i+1]) of j, dx = x_i - x_j (minimum image), dy,
// r.
struct NeighborList {
  std::vector<std::int64_t> offsets;
  std::vector<std::int32_t> j;
  std::vector<double> dx, dy, r;
  // Scratch of the parallel build: one block of rows per thread, kept to avoid reallocation.
  std::vector<NeighborList> per_thread;

  std::size_t rows() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  std::size_t pairs() const { return j.size(); }
};

class CellGrid {
public:
  // Bins positions (wrapped into the box) into square cells of side at least `min_cell`, at most
  // 4 cells per particle (larger cells where L / min_cell is larger than that).
  void build(const PeriodicBox &box, std::span<const double> x, std::span<const double> y,
             double min_cell);

  // Records each cell's largest support radius, for pruning in for_each_candidate.
  void set_radii(std::span<const double> radius);

  // Calls f(j) once for every particle j in the cells that can hold a partner of a particle at
  // (xi, yi) (wrapped) with support r_i: a cell is visited when its nearest point is closer than
  // (r_i + r_cell)/2, r_cell being the largest radius in it (set_radii). Never visits a cell twice,
  // even when the radius spans the whole box.
  template <class F> void for_each_candidate(double xi, double yi, double r_i, F &&f) const;
  // The same cells as ranges: f(begin, end) for each, positions into members().
  template <class F> void for_each_candidate_cell(double xi, double yi, double r_i, F &&f) const;

  int cells_per_side() const { return nc_; }
  // Particles in cell order (cell by cell, each cell in increasing index): the permutation that
  // makes each cell's members contiguous.
  std::span<const std::int32_t> members() const { return members_; }

private:
  PeriodicBox box_{};
  int nc_ = 1;
  double cell_ = 0.0;
  std::vector<std::int32_t> start_; // nc^2 + 1 offsets into members_
  std::vector<std::int32_t> members_;
  std::vector<double> cell_radius_; // largest support radius in each cell
  double max_radius_ = 0.0;
  std::vector<std::int32_t> cell_index_, fill_; // scratch, kept to avoid allocation per build
  int cell_of(double w) const;
};

// Fills `out` with all pairs with r_ij < (R_i + R_j)/2 using the grid. R_i must not exceed
// box.max_cutoff(). `radius` has one entry per particle.
// x, y must be wrapped into [0, L) (PeriodicBox::wrap); the grid must have been built from them
// and given the radii.
void build_neighbor_list(const PeriodicBox &box, const CellGrid &grid, std::span<const double> x,
                         std::span<const double> y, std::span<const double> radius,
                         NeighborList &out);

// O(N^2) reference with the same criterion, for tests.
void build_neighbor_list_brute_force(const PeriodicBox &box, std::span<const double> x,
                                     std::span<const double> y, std::span<const double> radius,
                                     NeighborList &out);

template <class F>
void CellGrid::for_each_candidate(double xi, double yi, double r_i, F &&f) const {
  for_each_candidate_cell(xi, yi, r_i, [&](std::int32_t begin, std::int32_t end) {
    for (std::int32_t k = begin; k < end; ++k)
      f(members_[k]);
  });
}

template <class F>
void CellGrid::for_each_candidate_cell(double xi, double yi, double r_i, F &&f) const {
  const int reach = static_cast<int>(std::ceil(0.5 * (r_i + max_radius_) / cell_));
  const int cx = cell_of(xi), cy = cell_of(yi);
  const double fx = xi - cx * cell_, fy = yi - cy * cell_; // position inside its cell
  const bool all = 2 * reach + 1 >= nc_;
  const int lo = all ? -(nc_ / 2) : -reach;
  const int hi = all ? lo + nc_ - 1 : reach;
  auto gap1 = [this](int o, double frac) { // distance from the point to a cell o cells away
    return o > 0 ? o * cell_ - frac : (o < 0 ? frac - (o + 1) * cell_ : 0.0);
  };
  // When the search wraps the whole box, a cell is also reached the other way round.
  auto gap = [&](int o, double frac) {
    return all ? std::min({gap1(o, frac), gap1(o + nc_, frac), gap1(o - nc_, frac)})
               : gap1(o, frac);
  };
  // Offsets stay within (-nc, nc), so one wrap replaces a modulo (an integer division per cell).
  auto wrap = [this](int g) { return g < 0 ? g + nc_ : (g >= nc_ ? g - nc_ : g); };
  for (int oy = lo; oy <= hi; ++oy) {
    const int gy = wrap(cy + oy);
    const double gap_y = gap(oy, fy);
    for (int ox = lo; ox <= hi; ++ox) {
      const int gx = wrap(cx + ox);
      const int c = gy * nc_ + gx;
      const double gap_x = gap(ox, fx);
      const double reach_c = 0.5 * (r_i + cell_radius_[static_cast<std::size_t>(c)]);
      if (gap_x * gap_x + gap_y * gap_y >= reach_c * reach_c)
        continue;
      if (start_[c] < start_[c + 1])
        f(start_[c], start_[c + 1]);
    }
  }
}

} // namespace vdw
