// Reduced stress T' = T - alpha rho^2 I = -p_rep I + viscous (paper Eq. 4 with the cohesive
// pressure moved to the long range, Eq. 11):
//
//   T'  = -p_rep I + eta (grad v + grad v^t) + (zeta - (2/d) eta)(div v) I,   d = 2
//   p_rep = rho kB T / (1 - beta rho)                                          (Eq. 7)
#pragma once

#include "vdwsph/derived_fields.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/terms/pressure_factor.hpp"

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

// The tensor stage's term (terms/term.hpp): T' of each particle from p_rep and grad v. Always on
// (the stress force reads it); without viscosity it is -p_rep I (eta = zeta = 0, grad v = 0).
struct ReducedStressTerm {
  struct Params {
    ViscousStress stress;
    bool renormalize; // p_rep / max(S_i, floor) (terms/pressure_factor.hpp)
  };
  static bool on(const Model &) { return true; }
  static Params params(const Model &m) {
    return {{m.viscosity ? m.eta : 0.0, m.viscosity ? m.zeta : 0.0}, m.renormalize_pressure};
  }
  template <class P> static void evaluate(const P &p, const Params &q) {
    auto p_rep = p.field(&DerivedFields::p_rep);
    if (q.renormalize) {
      const auto S = PressureFactor::from_sum(p.field(&DerivedFields::pressure_factor_sum),
                                              p.field(&DerivedFields::rho));
      p_rep = p_rep / PressureFactor::divisor(S);
    }
    const auto s = q.stress(p_rep, p.field(&DerivedFields::dvx_dx), p.field(&DerivedFields::dvx_dy),
                            p.field(&DerivedFields::dvy_dx), p.field(&DerivedFields::dvy_dy));
    p.put(&DerivedFields::sxx, s.xx);
    p.put(&DerivedFields::sxy, s.xy);
    p.put(&DerivedFields::syy, s.yy);
  }
};

} // namespace vdw
