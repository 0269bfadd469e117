#include "mpi/partition.hpp"

#include "vdwsph/neighbors.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

namespace vdw::mpi {

namespace {

struct Cell {
  double x0, x1, y0, y1;
};

struct Bisector {
  std::vector<double> xw, yw;
  std::span<const double> weight;
  Partition &part;

  void split(std::vector<std::int64_t> ids, Cell cell, int first, int ranks) {
    if (ranks == 1) {
      std::sort(ids.begin(), ids.end());
      for (auto i : ids)
        part.owner[static_cast<std::size_t>(i)] = first;
      part.owned[static_cast<std::size_t>(first)] = std::move(ids);
      part.center[static_cast<std::size_t>(first)] = {0.5 * (cell.x0 + cell.x1),
                                                      0.5 * (cell.y0 + cell.y1)};
      return;
    }
    const bool along_x = cell.x1 - cell.x0 >= cell.y1 - cell.y0;
    const auto &c = along_x ? xw : yw;
    std::sort(ids.begin(), ids.end(), [&](std::int64_t a, std::int64_t b) {
      const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
      return c[ua] != c[ub] ? c[ua] < c[ub] : a < b;
    });
    const int left = ranks / 2;
    double total = 0.0;
    for (auto i : ids)
      total += weight[static_cast<std::size_t>(i)];
    const double target = total * static_cast<double>(left) / static_cast<double>(ranks);
    std::size_t k = 0;
    for (double sum = 0.0; k < ids.size() && sum < target; ++k)
      sum += weight[static_cast<std::size_t>(ids[k])];
    const double lo = along_x ? cell.x0 : cell.y0, hi = along_x ? cell.x1 : cell.y1;
    double cut = 0.5 * (lo + hi);
    if (k > 0 && k < ids.size())
      cut = 0.5 * (c[static_cast<std::size_t>(ids[k - 1])] + c[static_cast<std::size_t>(ids[k])]);
    else if (k == ids.size() && k > 0)
      cut = 0.5 * (c[static_cast<std::size_t>(ids[k - 1])] + hi);
    std::vector<std::int64_t> right(ids.begin() + static_cast<std::ptrdiff_t>(k), ids.end());
    ids.resize(k);
    Cell a = cell, b = cell;
    (along_x ? a.x1 : a.y1) = cut;
    (along_x ? b.x0 : b.y0) = cut;
    split(std::move(ids), a, first, left);
    split(std::move(right), b, first + left, ranks - left);
  }
};

} // namespace

Partition bisect(const PeriodicBox &box, std::span<const double> x, std::span<const double> y,
                 std::span<const double> weight, int ranks) {
  if (ranks < 1)
    throw std::invalid_argument("bisect: " + std::to_string(ranks) + " ranks");
  const std::size_t n = x.size();
  Partition p;
  p.ranks = ranks;
  p.owner.assign(n, 0);
  p.owned.assign(static_cast<std::size_t>(ranks), {});
  p.center.assign(static_cast<std::size_t>(ranks), {0.0, 0.0});
  Bisector b{std::vector<double>(n), std::vector<double>(n), weight, p};
  for (std::size_t i = 0; i < n; ++i)
    b.xw[i] = box.wrap(x[i]), b.yw[i] = box.wrap(y[i]);
  std::vector<std::int64_t> ids(n);
  std::iota(ids.begin(), ids.end(), std::int64_t{0});
  b.split(std::move(ids), Cell{0.0, box.L, 0.0, box.L}, 0, ranks);
  return p;
}

// The bisection's weight of each particle: 1 + its partners within H0, the range of the
// cohesion and the Korteweg sums that dominate an RHS, so that a rank owning vapor (a few
// partners each) gets more particles than one owning liquid. Deterministic: every rank computes
// the same weights from the same positions.
std::vector<double> pair_weights(const PeriodicBox &box, std::span<const double> x,
                                 std::span<const double> y, double H0) {
  const std::size_t n = x.size();
  std::vector<double> xw(n), yw(n), w(n, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    xw[i] = box.wrap(x[i]);
    yw[i] = box.wrap(y[i]);
  }
  const double R = std::min(H0, box.max_cutoff());
  CellGrid grid;
  grid.build(box, xw, yw, R);
  grid.set_radii(std::vector<double>(n, R));
  for (std::size_t i = 0; i < n; ++i)
    grid.for_each_candidate(xw[i], yw[i], R, [&](std::int32_t j) {
      const double dx = box.min_image(xw[i] - xw[static_cast<std::size_t>(j)]);
      const double dy = box.min_image(yw[i] - yw[static_cast<std::size_t>(j)]);
      if (static_cast<std::size_t>(j) != i && dx * dx + dy * dy < R * R)
        w[i] += 1.0;
    });
  return w;
}

} // namespace vdw::mpi
