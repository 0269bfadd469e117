// The one generic loop over particle pairs. It owns neighbor ranges and the minimum-image
// geometry (already in the list); the terms own only their algebra.
//
// Gather form: each particle i sums its own row into a private accumulator, then `store(i, acc)`
// writes particle i's results. Rows are independent, so the OpenMP loop has no write conflicts and
// its result does not depend on the number of threads (each row is summed in list order).
#pragma once

#include "vdwsph/kernel.hpp"
#include "vdwsph/neighbors.hpp"

#include <cstddef>

namespace vdw {

struct Pair {
  std::size_t i, j;
  double dx, dy, r; // x_i - x_j (minimum image), |x_i - x_j|

  // grad_i W(r, s) = W'(r) x_ij / r, for the symmetrized smoothing length s = (s_i + s_j)/2.
  struct Gradient {
    double x, y, dw_dr;
  };
  Gradient grad_w(double s) const {
    const double d = LucyKernel::dw_dr(r, s);
    return r > 0.0 ? Gradient{d * dx / r, d * dy / r, d} : Gradient{0.0, 0.0, 0.0};
  }
};

template <class Acc, class PairFn, class StoreFn>
void gather_pairs(const NeighborList& list, PairFn&& pair, StoreFn&& store) {
  const auto n = static_cast<std::ptrdiff_t>(list.rows());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t si = 0; si < n; ++si) {
    const auto i = static_cast<std::size_t>(si);
    Acc acc{};
    for (auto k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      pair(acc, Pair{i, static_cast<std::size_t>(list.j[uk]), list.dx[uk], list.dy[uk], list.r[uk]});
    }
    store(i, acc);
  }
}

} // namespace vdw
