// Long-range cohesive force and its heating (paper Eq. 11 second term, Eq. 12 second term):
//
//   dv_i/dt  += 2 alpha sum_j m_j grad_i W^H_ij
//   dU_i/dt  +=   alpha sum_j m_j (v_j - v_i) . grad_i W^H_ij
//
// This is -grad(p_coh)/rho with p_coh = -alpha rho^2, written as the force of the pair potential
// Phi = -alpha sum_i m_i rho^H_i: the cohesive energy per unit mass is -alpha rho^H, which is why
// the temperature is T = (U + alpha rho^H)/kB (see docs/deviations.md).
#pragma once

#include "vdwsph/pair_loop.hpp"

namespace vdw {

// T is double or Lanes (src/engine/simd.hpp), the same algebra per lane.
template <class T> struct CohesiveForceOf {
  T ax{}, ay{}, du{};

  void add(const PairGradient<T> &g, double alpha, T m_j, T dvx, T dvy, bool with_heating) {
    ax += 2.0 * alpha * m_j * g.x;
    ay += 2.0 * alpha * m_j * g.y;
    if (with_heating)
      du += alpha * m_j * (dvx * g.x + dvy * g.y);
  }
};

using CohesiveForce = CohesiveForceOf<double>;

} // namespace vdw
