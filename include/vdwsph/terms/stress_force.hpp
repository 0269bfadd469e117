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

#include "vdwsph/derived_fields.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/pair_loop.hpp"
#include "vdwsph/terms/term.hpp"
#include "vdwsph/terms/viscous_stress.hpp"

#include <array>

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

// The force stage's stress term (terms/term.hpp): S = T', the reduced stress, over the short range,
// with its work.
struct StressTerm {
  static constexpr Range range = Range::h;
  static constexpr Rates adds{.ax = true, .ay = true, .du = true};
  static constexpr bool optional = false;
  enum : std::size_t { sxx, sxy, syy, fields }; // S/rho^2
  struct Params {};
  static bool on(const Model &) { return true; }
  static Params params(const Model &) { return {}; }
  template <class V> using Acc = StressDivergenceOf<V>;
  template <class P> static auto record(const P &p) {
    const auto rho = p.field(&DerivedFields::rho), rho2 = rho * rho;
    return std::array{p.field(&DerivedFields::sxx) / rho2, p.field(&DerivedFields::sxy) / rho2,
                      p.field(&DerivedFields::syy) / rho2};
  }
  template <class A, class P> static void add(A &acc, const P &p, const Params &) {
    acc.add(p.g, p.m_j, {p.template own<sxx>(), p.template own<sxy>(), p.template own<syy>()},
            {p.template partner<sxx>(), p.template partner<sxy>(), p.template partner<syy>()},
            p.dvx, p.dvy, p.energy);
  }
};

} // namespace vdw
