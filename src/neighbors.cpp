#include "vdwsph/neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace vdw {

int CellGrid::cell_of(double w) const {
  return std::min(nc_ - 1, static_cast<int>(w / cell_));
}

void CellGrid::build(const PeriodicBox& box, std::span<const double> x, std::span<const double> y,
                     double min_cell) {
  if (!(min_cell > 0.0))
    throw std::invalid_argument("CellGrid: cell size must be positive, got " +
                                std::to_string(min_cell));
  box_ = box;
  nc_ = std::max(1, static_cast<int>(std::floor(box.L / min_cell)));
  cell_ = box.L / nc_;
  const std::size_t n = x.size();
  const std::size_t ncell = static_cast<std::size_t>(nc_) * static_cast<std::size_t>(nc_);
  start_.assign(ncell + 1, 0);
  cell_index_.resize(n);
  auto& cell_index = cell_index_;
  for (std::size_t i = 0; i < n; ++i) {
    const int c = cell_of(box.wrap(y[i])) * nc_ + cell_of(box.wrap(x[i]));
    cell_index[i] = c;
    ++start_[static_cast<std::size_t>(c) + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c)
    start_[c + 1] += start_[c];
  members_.resize(n);
  std::vector<std::int32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    members_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_index[i])]++)] =
        static_cast<std::int32_t>(i);
}

void CellGrid::set_radii(std::span<const double> radius) {
  cell_radius_.assign(start_.size() - 1, 0.0);
  max_radius_ = 0.0;
  for (std::size_t i = 0; i < radius.size(); ++i) {
    auto& r = cell_radius_[static_cast<std::size_t>(cell_index_[i])];
    r = std::max(r, radius[i]);
    max_radius_ = std::max(max_radius_, radius[i]);
  }
}

namespace {

void check_radius(const PeriodicBox& box, std::span<const double> radius) {
  for (std::size_t i = 0; i < radius.size(); ++i)
    if (!(radius[i] > 0.0) || radius[i] > box.max_cutoff())
      throw std::runtime_error("neighbor search: support radius " + std::to_string(radius[i]) +
                               " of particle " + std::to_string(i) + " is outside (0, L/2]");
}

// Rows are built in parallel, each thread into its own buffer for a contiguous block of rows,
// then concatenated in row order: the list is identical for any number of threads.
template <class Candidates>
void build_rows(const PeriodicBox& box, std::span<const double> x, std::span<const double> y,
                std::span<const double> radius, NeighborList& out, Candidates&& candidates) {
  check_radius(box, radius);
  const std::size_t n = x.size();
  out.offsets.assign(n + 1, 0);
  auto& buffers = out.per_thread;
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  buffers.resize(static_cast<std::size_t>(threads));
  std::vector<std::size_t> first_row(static_cast<std::size_t>(threads) + 1);
#pragma omp parallel num_threads(threads)
  {
    int t = 0;
#ifdef _OPENMP
    t = omp_get_thread_num();
#endif
    const auto ut = static_cast<std::size_t>(t);
    const std::size_t lo = n * ut / static_cast<std::size_t>(threads);
    const std::size_t hi = n * (ut + 1) / static_cast<std::size_t>(threads);
    auto& b = buffers[ut];
    b.j.clear();
    b.dx.clear();
    b.dy.clear();
    b.r.clear();
    for (std::size_t i = lo; i < hi; ++i) {
      candidates(i, [&](std::int32_t j) {
        const auto uj = static_cast<std::size_t>(j);
        const double dx = box.min_image_near(x[i] - x[uj]);
        const double dy = box.min_image_near(y[i] - y[uj]);
        const double r2 = dx * dx + dy * dy;
        const double cut = 0.5 * (radius[i] + radius[uj]);
        if (r2 < cut * cut) {
          b.j.push_back(j);
          b.dx.push_back(dx);
          b.dy.push_back(dy);
          b.r.push_back(std::sqrt(r2));
        }
      });
      out.offsets[i + 1] = static_cast<std::int64_t>(b.j.size()); // local count, fixed below
    }
    first_row[ut] = lo;
    if (t == threads - 1)
      first_row[ut + 1] = n;
  }
  std::size_t total = 0;
  for (std::size_t t = 0; t < buffers.size() && t < static_cast<std::size_t>(threads); ++t) {
    for (std::size_t i = first_row[t]; i < first_row[t + 1]; ++i)
      out.offsets[i + 1] += static_cast<std::int64_t>(total);
    total += buffers[t].j.size();
  }
  out.j.resize(total);
  out.dx.resize(total);
  out.dy.resize(total);
  out.r.resize(total);
  std::size_t at = 0;
  for (std::size_t t = 0; t < static_cast<std::size_t>(threads); ++t) {
    const auto& b = buffers[t];
    std::copy(b.j.begin(), b.j.end(), out.j.begin() + static_cast<std::ptrdiff_t>(at));
    std::copy(b.dx.begin(), b.dx.end(), out.dx.begin() + static_cast<std::ptrdiff_t>(at));
    std::copy(b.dy.begin(), b.dy.end(), out.dy.begin() + static_cast<std::ptrdiff_t>(at));
    std::copy(b.r.begin(), b.r.end(), out.r.begin() + static_cast<std::ptrdiff_t>(at));
    at += b.j.size();
  }
}

} // namespace

void build_neighbor_list(const PeriodicBox& box, const CellGrid& grid, std::span<const double> x,
                         std::span<const double> y, std::span<const double> radius,
                         NeighborList& out) {
  build_rows(box, x, y, radius, out, [&](std::size_t i, auto&& visit) {
    grid.for_each_candidate(x[i], y[i], radius[i], visit);
  });
}

void build_neighbor_list_brute_force(const PeriodicBox& box, std::span<const double> x,
                                     std::span<const double> y, std::span<const double> radius,
                                     NeighborList& out) {
  const auto n = static_cast<std::int32_t>(x.size());
  build_rows(box, x, y, radius, out, [&](std::size_t, auto&& visit) {
    for (std::int32_t j = 0; j < n; ++j)
      visit(j);
  });
}

} // namespace vdw
