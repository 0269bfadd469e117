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
  template <class Kernel = LucyKernel> Gradient grad_w(double s) const {
    const double d = Kernel::dw_dr(r, s);
    return r > 0.0 ? Gradient{d * dx / r, d * dy / r, d} : Gradient{0.0, 0.0, 0.0};
  }
  // The same from w_r = (dW/dr)/r (Kernel::dw_dr_over_r_inv): no division.
  Gradient grad_from(double w_r) const { return {w_r * dx, w_r * dy, w_r * r}; }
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

// The same over a CandidateList, the geometry computed from the positions x, y (wrapped into the
// box): pair(acc, i, j, dx, dy, r2) sees every listed partner, itself included, and applies its
// own cutoff (the list is a superset). Rows are gathered in list order, so the result does not
// depend on the number of threads.
template <class Acc, class PairFn, class StoreFn>
void gather_candidates(const CandidateList& list, const PeriodicBox& box, const double* x,
                       const double* y, PairFn&& pair, StoreFn&& store) {
  const auto n = static_cast<std::ptrdiff_t>(list.rows());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t si = 0; si < n; ++si) {
    const auto i = static_cast<std::size_t>(si);
    const double xi = x[i], yi = y[i];
    Acc acc{};
    const auto end = static_cast<std::size_t>(list.offsets[i + 1]);
    for (auto k = static_cast<std::size_t>(list.offsets[i]); k < end; ++k) {
      const auto j = static_cast<std::size_t>(list.j[k]);
      const double dx = box.min_image_near(xi - x[j]);
      const double dy = box.min_image_near(yi - y[j]);
      pair(acc, i, j, dx, dy, dx * dx + dy * dy);
    }
    store(i, acc);
  }
}

} // namespace vdw
