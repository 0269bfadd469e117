// The pressure factor of the short kernel, and the pressure force renormalized by it (not in the
// paper; kernel.renormalize_pressure, docs/deviations.md section 14):
//
//   S_i = -(1/(2 rho_i)) sum_j m_j r_ij W'(r_ij, h_ij)
//
// A uniform pressure p acting through the symmetric stress force (stress_force.hpp) is carried
// across a line as S_i p, not p: S_i is the discrete second moment of grad W, 1 in the continuum
// and 0.991 in the liquid of the converging drops (h/dx = 3.39), 0.95-0.99 in their vapor
// (vdwsph/analysis/transmitted_pressure.hpp measures the same S_i on snapshots). With the
// renormalization the stress uses p_rep,i / max(S_i, S_floor), so that the pairs carry p_rep
// itself. The force stays pairwise antisymmetric (momentum) and its work stays the one the stress
// term returns to U (energy). S_floor bounds the factor where a particle has almost no partners
// within h (a sparse vapor), where p_rep / S_i would grow without bound.
#pragma once

#include "vdwsph/derived_fields.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/terms/term.hpp"

#include <algorithm>
#include <array>

namespace vdw {

struct PressureFactor {
  static constexpr double floor = 0.5;
  // S_i from its sum sum_j m_j r_ij W'(r_ij, h_ij) (the gradient stage's) and rho_i; T is double
  // or Lanes.
  template <class T> static T from_sum(const T &sum, const T &rho) { return -sum / (2.0 * rho); }
  // The divisor of p_rep: max(S_i, floor), lane by lane for Lanes.
  template <class T> static T divisor(const T &S) {
    using std::max;
    return max(S, T(floor));
  }
};

// The gradient stage's term (terms/term.hpp): sum_j m_j x_ij . grad_i W_ij = sum_j m_j r_ij W'.
// Optional: the paper's model compiles it out.
struct PressureFactorTerm {
  static constexpr Range range = Range::h;
  static constexpr bool optional = true;
  static constexpr std::array<GradientField, 0> reads{};
  struct Params {};
  static bool on(const Model &m) { return m.renormalize_pressure; }
  static Params params(const Model &) { return {}; }
  template <class V> struct Acc { V sum{}; };
  template <class A, class P> static void add(A &acc, const P &p, const Params &) {
    acc.sum += p.m_j * (p.dx * p.g.x + p.dy * p.g.y);
  }
  template <class O, class A> static void store(const O &out, const A &acc) {
    out.put(&DerivedFields::pressure_factor_sum, acc.sum);
  }
};

} // namespace vdw
