// SPH gradient in difference form (paper Eq. 14, and its scalar analogue for grad T and grad rho):
//
//   (grad f)_i = sum_j V_ij (f_j - f_i) grad_i W_ij,      V_ij = m_j / rho_ij
//   (grad v)_i^{ab} = sum_j V_ij (v_j - v_i)^a (grad_i W_ij)^b  ~  d v^a / d x^b
//   (div v)_i  = trace(grad v)_i                                                  (Eq. 15)
//
// With x_ij = x_i - x_j, grad_i W_ij = W'(r) x_ij / r and sum_j V_j x_ij (x) grad_i W_ij -> -I,
// so the difference f_j - f_i (not f_i - f_j) gives +grad f. The form is exact for constant f on
// any particle set; its error for linear f is the lattice's deviation of that moment from -I.
// Eq. 14 uses rho_ij = (rho_i + rho_j)/2 for the short range; the long-range (Korteweg) gradients
// use V_j = m_j / rho^H_j, the volume of the field being differentiated.
#pragma once

#include "vdwsph/pair_loop.hpp"

namespace vdw {

// T is double or Lanes (src/engine/simd.hpp), the same algebra per lane.
template <class T> struct ScalarGradientOf {
  T x{}, y{};
  void add(const PairGradient<T> &g, T volume, T df) {
    x += volume * df * g.x;
    y += volume * df * g.y;
  }
};

template <class T> struct VectorGradientOf {
  T xx{}, xy{}, yx{}, yy{}; // (grad v)^{ab} = d v^a / d x^b
  void add(const PairGradient<T> &g, T volume, T dvx, T dvy) {
    xx += volume * dvx * g.x;
    xy += volume * dvx * g.y;
    yx += volume * dvy * g.x;
    yy += volume * dvy * g.y;
  }
};

using ScalarGradient = ScalarGradientOf<double>;
using VectorGradient = VectorGradientOf<double>;

} // namespace vdw
