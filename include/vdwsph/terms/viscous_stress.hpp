// Reduced stress T' = T - alpha rho^2 I = -p_rep I + viscous (paper Eq. 4 with the cohesive
// pressure moved to the long range, Eq. 11):
//
//   T'  = -p_rep I + eta (grad v + grad v^t) + (zeta - (2/d) eta)(div v) I,   d = 2
//   p_rep = rho kB T / (1 - beta rho)                                          (Eq. 7)
#pragma once

namespace vdw {

template <class T> struct SymmetricTensorOf { T xx{}, xy{}, yy{}; };
using SymmetricTensor = SymmetricTensorOf<double>;

struct ViscousStress {
  double eta, zeta;

  // T: double, or Lanes for lane_count particles at once (the same operations in each lane).
  template <class T> SymmetricTensorOf<T> operator()(T p_rep, T gxx, T gxy, T gyx, T gyy) const {
    const T div = gxx + gyy;
    const T bulk = (zeta - eta) * div; // zeta - (2/d) eta with d = 2
    return {-p_rep + 2.0 * eta * gxx + bulk, eta * (gxy + gyx), -p_rep + 2.0 * eta * gyy + bulk};
  }
};

} // namespace vdw
