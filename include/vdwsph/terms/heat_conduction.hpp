// Heat conduction (paper Eq. 5 and Eq. 12 third term):
//
//   q_i      = -kappa (grad T)_i,  (grad T)_i = sum_j m_j/rho_ij (T_j - T_i) grad_i W_ij   (Eq. 14 form)
//   dU_i/dt += -sum_j m_j (q_i/rho_i^2 + q_j/rho_j^2) . grad_i W_ij
//
// Pairwise antisymmetric: the heat leaving i arrives at j, so the internal energy is conserved.
#pragma once

#include "vdwsph/pair_loop.hpp"

namespace vdw {

// T is double or Lanes (src/engine/simd.hpp), the same algebra per lane.
template <class T> struct HeatConductionOf {
  T du{};

  // qi, qj are q/rho^2 of the two particles.
  void add(const PairGradient<T> &g, T m_j, T qix, T qiy, T qjx, T qjy) {
    du -= m_j * ((qix + qjx) * g.x + (qiy + qjy) * g.y);
  }
};

using HeatConduction = HeatConductionOf<double>;

} // namespace vdw
