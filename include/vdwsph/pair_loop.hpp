// The scalar pair loop over a NeighborList (geometry included), for tests and analysis, and the
// pair gradient the terms share. The RHS's own loops are the lane loops of its engine
// (src/engine/lane_pairs.hpp), which sum each row in the same way.
//
// Gather form: each particle i sums its own row into a private accumulator, then `store(i, acc)`
// writes particle i's results. Rows are independent, so the OpenMP loop has no write conflicts and
// its result does not depend on the number of threads (each row is summed in list order).
#pragma once

#include "vdwsph/kernel.hpp"
#include "vdwsph/neighbors.hpp"
#include "vdwsph/parallel.hpp"

#include <cstddef>

namespace vdw {

// grad_i W_ij of one pair; T is double or the RHS engine's lane vector.
template <class T> struct PairGradient { T x, y; };
// The same from w_r = (dW/dr)/r (Kernel::dw_dr_over_r_inv) and x_ij = (dx, dy): no division.
template <class T> PairGradient<T> gradient_from(const T &w_r, const T &dx, const T &dy) {
  return {w_r * dx, w_r * dy};
}

struct Pair {
  std::size_t i, j;
  double dx, dy, r; // x_i - x_j (minimum image), |x_i - x_j|

  // grad_i W(r, s) = W'(r) x_ij / r, for the symmetrized smoothing length s = (s_i + s_j)/2.
  using Gradient = PairGradient<double>;
  template <class Kernel = LucyKernel> Gradient grad_w(double s) const {
    const double d = Kernel::dw_dr(r, s);
    return r > 0.0 ? Gradient{d * dx / r, d * dy / r} : Gradient{0.0, 0.0};
  }
};

template <class Acc, class PairFn, class StoreFn>
void gather_pairs(const NeighborList &list, PairFn &&pair, StoreFn &&store) {
  const auto n = static_cast<std::ptrdiff_t>(list.rows());
  parallel_for(n, [&](std::ptrdiff_t si) {
    const auto i = static_cast<std::size_t>(si);
    Acc acc{};
    for (auto k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      pair(acc,
           Pair{i, static_cast<std::size_t>(list.j[uk]), list.dx[uk], list.dy[uk], list.r[uk]});
    }
    store(i, acc);
  });
}

} // namespace vdw
