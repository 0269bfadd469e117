// Second derivatives from first derivatives of the kernel (Brookshaw 1985; Español & Revenga 2003;
// paper Eqs. 17-19, corrected). With x_ij = x_i - x_j and
// w_ij = W'(r_ij)/r_ij = x_ij.grad_i W_ij / r^2:
//
//   (lap f)_i          = -2 sum_j V_j (f_j - f_i) w_ij
//   (d2f/dx^k dx^l)_i  =    sum_j V_j (f_j - f_i) w_ij (delta^kl - 4 x^k x^l / r^2)
//
// Derivation (continuum moments of a normalized radial W in 2D): with s = x_j - x_i,
//   ∫ s^a s^b w d^2s = -delta^ab,
//   ∫ s^a s^b n^k n^l w d^2s = -(delta^ab delta^kl + 2 delta^a(k delta^l)b)/4,
// so the first sum is -lap f / 2 and the n^k n^l sum is -(lap f delta^kl + 2 f_,kl)/8. The odd
// Taylor term vanishes by symmetry. The paper prints both with the opposite overall sign
// (Eqs. 17-19): see docs/deviations.md and tests/test_operators.cpp.
#pragma once

#include "vdwsph/derived_fields.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/pair_loop.hpp"
#include "vdwsph/terms/term.hpp"

#include <array>

namespace vdw {

struct HessianSum {
  double lap = 0.0; // -2 sum V df w
  double xx = 0.0, xy = 0.0, yy = 0.0;

  template <class Kernel = LucyKernel> void add(const Pair &p, double s, double volume, double df) {
    if (p.r <= 0.0)
      return;
    const double c = volume * df * Kernel::dw_dr_over_r(p.r, s);
    const double nx = p.dx / p.r, ny = p.dy / p.r;
    lap += -2.0 * c;
    xx += c * (1.0 - 4.0 * nx * nx);
    xy += c * (-4.0 * nx * ny);
    yy += c * (1.0 - 4.0 * ny * ny);
  }
};

// The Laplacian alone (the RHS needs no other second derivative): the `lap` of HessianSum, from
// the pair's w_ij = W'(r)/r already computed for the gradient.
template <class T> struct LaplacianSumOf {
  T lap{};
  void add(T w_r, T volume, T df) { lap += -2.0 * (volume * df * w_r); }
};
using LaplacianSum = LaplacianSumOf<double>;

// The gradient stage's lap rho^H (terms/term.hpp), over the long range with the fields and volume
// of grad rho^H (DensityGradientTerm): the two share their record slots and loads.
struct LaplacianTerm {
  static constexpr Range range = Range::H;
  static constexpr bool optional = false;
  static constexpr std::array reads{GradientField::vol_long, GradientField::rho_long};
  struct Params {};
  static bool on(const Model &m) { return m.korteweg; }
  static Params params(const Model &) { return {}; }
  template <class V> using Acc = LaplacianSumOf<V>;
  template <class A, class P> static void add(A &acc, const P &p, const Params &) {
    using F = GradientField;
    acc.add(p.w, p.template partner<F::vol_long>(),
            p.template partner<F::rho_long>() - p.template own<F::rho_long>());
  }
  template <class O, class A> static void store(const O &out, const A &acc) {
    out.put(&DerivedFields::lap_rho, acc.lap);
  }
};

} // namespace vdw
