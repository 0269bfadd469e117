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

struct StressDivergence {
  double ax = 0.0, ay = 0.0, du = 0.0;

  // `si`, `sj` are S/rho^2 of the two particles; dv = v_j - v_i.
  void add(const Pair::Gradient& g, double m_j, const SymmetricTensor& si,
           const SymmetricTensor& sj, double dvx, double dvy, bool with_work) {
    const double sxx = si.xx + sj.xx, sxy = si.xy + sj.xy, syy = si.yy + sj.yy;
    const double fx = sxx * g.x + sxy * g.y;
    const double fy = sxy * g.x + syy * g.y;
    ax += m_j * fx;
    ay += m_j * fy;
    if (with_work)
      du += 0.5 * m_j * (dvx * fx + dvy * fy);
  }
};

} // namespace vdw
