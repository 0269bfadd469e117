// Long-range cohesive force and its heating (paper Eq. 11 second term, Eq. 12 second term):
//
//   dv_i/dt  += 2 alpha sum_j m_j grad_i W^H_ij
//   dU_i/dt  +=   alpha sum_j m_j (v_j - v_i) . grad_i W^H_ij
//
// This is -grad(p_coh)/rho with p_coh = -alpha rho^2, written as the force of the pair potential
// Phi = -alpha sum_i m_i rho^H_i: the cohesive energy per unit mass is -alpha rho^H, which is why
// the temperature is T = (U + alpha rho^H)/kB (see docs/deviations.md).
#pragma once

#include "vdwsph/model.hpp"
#include "vdwsph/pair_loop.hpp"
#include "vdwsph/terms/term.hpp"

#include <array>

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

// The force stage's cohesion term (terms/term.hpp), over the long range; it reads no field.
struct CohesionTerm {
  static constexpr Range range = Range::H;
  static constexpr Rates adds{.ax = true, .ay = true, .du = true};
  static constexpr bool optional = false;
  enum : std::size_t { fields };
  struct Params {
    double alpha;
  };
  static bool on(const Model &m) { return m.cohesion; }
  static Params params(const Model &m) { return {m.eos.alpha}; }
  template <class V> using Acc = CohesiveForceOf<V>;
  template <class P> static auto record(const P &) { return std::array<typename P::V, fields>{}; }
  template <class A, class P> static void add(A &acc, const P &p, const Params &k) {
    acc.add(p.g, k.alpha, p.m_j, p.dvx, p.dvy, p.energy);
  }
};

} // namespace vdw
