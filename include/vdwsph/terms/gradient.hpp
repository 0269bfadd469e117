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

#include "vdwsph/derived_fields.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/pair_loop.hpp"
#include "vdwsph/terms/term.hpp"

#include <array>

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

// The gradient stage's terms (terms/term.hpp). The short-range ones use V_ij = m_j / rho_ij (Eq.
// 14); both compute it alike, so that the compiler computes it once where both are on.
struct VelocityGradientTerm {
  static constexpr Range range = Range::h;
  static constexpr bool optional = false;
  static constexpr std::array reads{GradientField::vx, GradientField::vy, GradientField::rho};
  struct Params {};
  static bool on(const Model &m) { return m.viscosity; }
  static Params params(const Model &) { return {}; }
  template <class V> using Acc = VectorGradientOf<V>;
  template <class A, class P> static void add(A &acc, const P &p, const Params &) {
    using F = GradientField;
    const auto vol = p.m_j / (0.5 * (p.template own<F::rho>() + p.template partner<F::rho>()));
    acc.add(p.g, vol, p.template partner<F::vx>() - p.template own<F::vx>(),
            p.template partner<F::vy>() - p.template own<F::vy>());
  }
  template <class O, class A> static void store(const O &out, const A &acc) {
    out.put(&DerivedFields::dvx_dx, acc.xx);
    out.put(&DerivedFields::dvx_dy, acc.xy);
    out.put(&DerivedFields::dvy_dx, acc.yx);
    out.put(&DerivedFields::dvy_dy, acc.yy);
  }
};

struct TemperatureGradientTerm {
  static constexpr Range range = Range::h;
  static constexpr bool optional = false;
  static constexpr std::array reads{GradientField::rho, GradientField::T};
  struct Params {};
  static bool on(const Model &m) { return m.conduction && m.energy; }
  static Params params(const Model &) { return {}; }
  template <class V> using Acc = ScalarGradientOf<V>;
  template <class A, class P> static void add(A &acc, const P &p, const Params &) {
    using F = GradientField;
    const auto vol = p.m_j / (0.5 * (p.template own<F::rho>() + p.template partner<F::rho>()));
    acc.add(p.g, vol, p.template partner<F::T>() - p.template own<F::T>());
  }
  template <class O, class A> static void store(const O &out, const A &acc) {
    out.put(&DerivedFields::dT_dx, acc.x);
    out.put(&DerivedFields::dT_dy, acc.y);
  }
};

// grad rho^H over the long range, with the volume V_j = m_j / rho^H_j of the field it
// differentiates.
struct DensityGradientTerm {
  static constexpr Range range = Range::H;
  static constexpr bool optional = false;
  static constexpr std::array reads{GradientField::vol_long, GradientField::rho_long};
  struct Params {};
  static bool on(const Model &m) { return m.korteweg; }
  static Params params(const Model &) { return {}; }
  template <class V> using Acc = ScalarGradientOf<V>;
  template <class A, class P> static void add(A &acc, const P &p, const Params &) {
    using F = GradientField;
    acc.add(p.g, p.template partner<F::vol_long>(),
            p.template partner<F::rho_long>() - p.template own<F::rho_long>());
  }
  template <class O, class A> static void store(const O &out, const A &acc) {
    out.put(&DerivedFields::drho_dx, acc.x);
    out.put(&DerivedFields::drho_dy, acc.y);
  }
};

} // namespace vdw
