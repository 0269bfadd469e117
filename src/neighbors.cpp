#include "vdwsph/neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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
  std::vector<std::int32_t> cell_index(n);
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

namespace {

void check_radius(const PeriodicBox& box, std::span<const double> radius) {
  for (std::size_t i = 0; i < radius.size(); ++i)
    if (!(radius[i] > 0.0) || radius[i] > box.max_cutoff())
      throw std::runtime_error("neighbor search: support radius " + std::to_string(radius[i]) +
                               " of particle " + std::to_string(i) + " is outside (0, L/2]");
}

template <class Candidates>
void build_rows(const PeriodicBox& box, std::span<const double> x, std::span<const double> y,
                std::span<const double> radius, NeighborList& out, Candidates&& candidates) {
  check_radius(box, radius);
  const std::size_t n = x.size();
  const double r_max = n ? *std::max_element(radius.begin(), radius.end()) : 0.0;
  out.offsets.assign(n + 1, 0);
  out.j.clear();
  out.dx.clear();
  out.dy.clear();
  out.r.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const double search = 0.5 * (radius[i] + r_max);
    candidates(i, search, [&](std::int32_t j) {
      const auto uj = static_cast<std::size_t>(j);
      const double dx = box.min_image(x[i] - x[uj]);
      const double dy = box.min_image(y[i] - y[uj]);
      const double r = std::sqrt(dx * dx + dy * dy);
      if (r < 0.5 * (radius[i] + radius[uj])) {
        out.j.push_back(j);
        out.dx.push_back(dx);
        out.dy.push_back(dy);
        out.r.push_back(r);
      }
    });
    out.offsets[i + 1] = static_cast<std::int64_t>(out.j.size());
  }
}

} // namespace

void build_neighbor_list(const PeriodicBox& box, const CellGrid& grid, std::span<const double> x,
                         std::span<const double> y, std::span<const double> radius,
                         NeighborList& out) {
  build_rows(box, x, y, radius, out, [&](std::size_t i, double search, auto&& visit) {
    grid.for_each_candidate(x[i], y[i], search, visit);
  });
}

void build_neighbor_list_brute_force(const PeriodicBox& box, std::span<const double> x,
                                     std::span<const double> y, std::span<const double> radius,
                                     NeighborList& out) {
  const auto n = static_cast<std::int32_t>(x.size());
  build_rows(box, x, y, radius, out, [&](std::size_t, double, auto&& visit) {
    for (std::int32_t j = 0; j < n; ++j)
      visit(j);
  });
}

} // namespace vdw
