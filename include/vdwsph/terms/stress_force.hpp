// Symmetrized divergence of a symmetric stress and its work (paper Eq. 11 first and third terms,
// Eq. 12 first term):
//
//   dv_i/dt  += sum_j m_j (S_i/rho_i^2 + S_j/rho_j^2) . grad_i W_ij
//   dU_i/dt  += 1/2 sum_j m_j (S_i/rho_i^2 + S_j/rho_j^2) : (v_j - v_i) grad_i W_ij
//
// Pairwise antisymmetric, so the total momentum is conserved, and the work term returns to U
// exactly what the force takes from the kinetic energy. Used with S = T' and the short kernel,
// and with S = K (Korteweg) and the long kernel (whose work Eq. 12 omits: see docs).
#pragma once

#include "vdwsph/pair_loop.hpp"
#include "vdwsph/terms/viscous_stress.hpp"

namespace vdw {

// T is double or Lanes (src/engine/simd.hpp), the same algebra per lane.
template <class T> struct StressDivergenceOf {
  T ax{}, ay{}, du{};

  // `si`, `sj` are S/rho^2 of the two particles; dv = v_j - v_i.
  void add(const PairGradient<T> &g, T m_j, const SymmetricTensorOf<T> &si,
           const SymmetricTensorOf<T> &sj, T dvx, T dvy, bool with_work) {
    const T sxx = si.xx + sj.xx, sxy = si.xy + sj.xy, syy = si.yy + sj.yy;
    const T fx = sxx * g.x + sxy * g.y;
    const T fy = sxy * g.x + syy * g.y;
    ax += m_j * fx;
    ay += m_j * fy;
    if (with_work)
      du += 0.5 * m_j * (dvx * fx + dvy * fy);
  }
};

using StressDivergence = StressDivergenceOf<double>;

} // namespace vdw
