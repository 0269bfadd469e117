// Heat conduction (paper Eq. 5 and Eq. 12 third term), constant kappa, in two forms.
//
// Flux form, Eq. 12 as printed:
//   q_i      = -kappa (grad T)_i,  (grad T)_i = sum_j m_j/rho_ij (T_j - T_i) grad_i W_ij  (Eq. 14)
//   dU_i/dt += -sum_j m_j (q_i/rho_i^2 + q_j/rho_j^2) . grad_i W_ij
//
// Pairwise form (Brookshaw 1985; Cleary & Monaghan 1999), with w_ij = W'(r_ij)/r_ij < 0:
//   dU_i/dt += sum_j 2 kappa m_j (T_i - T_j) w_ij / (rho_i rho_j)
// i.e. (kappa/rho_i) times the Laplacian of laplacian.hpp with V_j = m_j/rho_j. Both tend to
// -div(q)/rho and both are pairwise antisymmetric in m_i dU_i, so the internal energy is conserved.
// They differ in the sign of what each pair exchanges. In the pairwise form each pair moves heat
// from the hotter particle to the colder one, whatever the densities: no particle colder than all
// its neighbours is cooled, and sum_i m_i (dU_i/dt)/T_i >= 0 (the second law). The flux form gives
// no such guarantee: q_i/rho_i^2 is divided by the square of a sparse vapor's density, and at a
// vapor particle next to a liquid its own term -(q_i/rho_i^2) . sum_j m_j grad_i W_ij, which
// couples the vapor's temperature gradient to the liquid's density gradient, can cool the coldest
// particle (docs/deviations.md; tests/test_conduction.cpp).
#pragma once

#include "vdwsph/derived_fields.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/pair_loop.hpp"
#include "vdwsph/terms/term.hpp"

#include <array>

namespace vdw {

// T is double or Lanes (src/engine/simd.hpp), the same algebra per lane.
template <class T> struct HeatConductionOf {
  T du{};

  // Flux form: qi, qj are q/rho^2 of the two particles.
  void add(const PairGradient<T> &g, T m_j, T qix, T qiy, T qjx, T qjy) {
    du -= m_j * ((qix + qjx) * g.x + (qiy + qjy) * g.y);
  }

  // Pairwise form: w_r = W'(r)/r of the pair, inv_rho = 1/rho of each particle.
  void add_pairwise(T w_r, T m_j, T T_i, T T_j, T inv_rho_i, T inv_rho_j, double two_kappa) {
    du += two_kappa * (m_j * inv_rho_i * inv_rho_j * (T_i - T_j) * w_r);
  }
};

using HeatConduction = HeatConductionOf<double>;

// The force stage's conduction term (terms/term.hpp), over the short range. Its two fields are
// q/rho^2 in the flux form, T and 1/rho in the pairwise form.
struct ConductionTerm {
  static constexpr Range range = Range::h;
  static constexpr Rates adds{.ax = false, .ay = false, .du = true};
  static constexpr bool optional = false;
  enum : std::size_t { qx, qy, fields }; // q/rho^2 = -kappa grad T / rho^2, or T, 1/rho
  struct Params {
    bool pairwise;
    double two_kappa;
  };
  static bool on(const Model &m) { return m.conduction && m.energy; }
  static Params params(const Model &m) {
    return {m.conduction_form == ConductionForm::pairwise, 2.0 * m.kappa};
  }
  template <class V> using Acc = HeatConductionOf<V>;
  template <class P> static auto record(const P &p) {
    using V = typename P::V;
    const V rho = p.field(&DerivedFields::rho), rho2 = rho * rho;
    const double kappa = p.model.kappa;
    if (p.model.conduction_form == ConductionForm::pairwise)
      return std::array{p.field(&DerivedFields::T), V(1.0) / rho};
    return std::array{-kappa * p.field(&DerivedFields::dT_dx) / rho2,
                      -kappa * p.field(&DerivedFields::dT_dy) / rho2};
  }
  template <class A, class P> static void add(A &acc, const P &p, const Params &k) {
    if (k.pairwise)
      acc.add_pairwise(p.w, p.m_j, p.template own<qx>(), p.template partner<qx>(),
                       p.template own<qy>(), p.template partner<qy>(), k.two_kappa);
    else
      acc.add(p.g, p.m_j, p.template own<qx>(), p.template own<qy>(), p.template partner<qx>(),
              p.template partner<qy>());
  }
};

} // namespace vdw
