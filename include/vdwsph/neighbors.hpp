// Neighbor search in the periodic box: a cell grid (O(N) build) and a compressed neighbor list.
//
// A pair (i, j) is listed for i when r_ij < (R_i + R_j)/2, R being each particle's support radius;
// with constant R this is the usual fixed cutoff. i itself is listed (r = 0), because SPH density
// sums include the self term. The list is "full" (j in i's row and i in j's row), so each particle's
// sums are gathered independently: no write conflicts under OpenMP and bitwise results independent
// of the thread count.
#pragma once

#include "vdwsph/box.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace vdw {

// One row per particle: rows [offsets[i], offsets[i+1]) of j, dx = x_i - x_j (minimum image), dy, r.
struct NeighborList {
  std::vector<std::int64_t> offsets;
  std::vector<std::int32_t> j;
  std::vector<double> dx, dy, r;

  std::size_t rows() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  std::size_t pairs() const { return j.size(); }
};

class CellGrid {
public:
  // Bins positions (wrapped into the box) into square cells of side at least `min_cell`.
  void build(const PeriodicBox& box, std::span<const double> x, std::span<const double> y,
             double min_cell);

  // Calls f(j) once for every particle j in the cells that can hold a particle within `radius`
  // of (xi, yi). Never visits a cell twice, even when the radius spans the whole box.
  template <class F> void for_each_candidate(double xi, double yi, double radius, F&& f) const;

  int cells_per_side() const { return nc_; }

private:
  PeriodicBox box_{};
  int nc_ = 1;
  double cell_ = 0.0;
  std::vector<std::int32_t> start_; // nc^2 + 1 offsets into members_
  std::vector<std::int32_t> members_;
  int cell_of(double w) const;
};

// Fills `out` with all pairs with r_ij < (R_i + R_j)/2 using the grid. R_i must not exceed
// box.max_cutoff(). `radius` has one entry per particle.
void build_neighbor_list(const PeriodicBox& box, const CellGrid& grid, std::span<const double> x,
                         std::span<const double> y, std::span<const double> radius,
                         NeighborList& out);

// O(N^2) reference with the same criterion, for tests.
void build_neighbor_list_brute_force(const PeriodicBox& box, std::span<const double> x,
                                     std::span<const double> y, std::span<const double> radius,
                                     NeighborList& out);

template <class F>
void CellGrid::for_each_candidate(double xi, double yi, double radius, F&& f) const {
  const int reach = static_cast<int>(std::ceil(radius / cell_));
  const int cx = cell_of(box_.wrap(xi));
  const int cy = cell_of(box_.wrap(yi));
  const bool all = 2 * reach + 1 >= nc_;
  const int lo = all ? 0 : -reach;
  const int hi = all ? nc_ - 1 : reach;
  for (int oy = lo; oy <= hi; ++oy) {
    const int gy = all ? oy : (cy + oy + nc_) % nc_;
    for (int ox = lo; ox <= hi; ++ox) {
      const int gx = all ? ox : (cx + ox + nc_) % nc_;
      const int c = gy * nc_ + gx;
      for (std::int32_t k = start_[c]; k < start_[c + 1]; ++k)
        f(members_[k]);
    }
  }
}

} // namespace vdw
