// Heat conduction (paper Eq. 5 and Eq. 12 third term):
//
//   q_i      = -kappa (grad T)_i,  (grad T)_i = sum_j m_j/rho_ij (T_j - T_i) grad_i W_ij   (Eq. 14 form)
//   dU_i/dt += -sum_j m_j (q_i/rho_i^2 + q_j/rho_j^2) . grad_i W_ij
//
// Pairwise antisymmetric: the heat leaving i arrives at j, so the internal energy is conserved.
#pragma once

#include "vdwsph/pair_loop.hpp"

namespace vdw {

struct HeatConduction {
  double du = 0.0;

  // qi, qj are q/rho^2 of the two particles.
  void add(const Pair::Gradient& g, double m_j, double qix, double qiy, double qjx, double qjy) {
    du -= m_j * ((qix + qjx) * g.x + (qiy + qjy) * g.y);
  }
};

} // namespace vdw
