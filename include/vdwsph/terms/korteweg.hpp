// Korteweg capillary tensor (paper Eqs. 6 and 16):
//
//   K = K_g ( rho lap rho + |grad rho|^2 / 2 ) I  -  K_g grad rho (x) grad rho
//
// evaluated with the long-range density rho^H and its derivatives with W^H: grad rho^H from the
// difference gradient (Eq. 14 form), lap rho^H from the first-derivative-of-kernel Laplacian
// (corrected Eq. 18). The paper's Eqs. (20)-(22) instead rewrite grad rho grad rho through second
// derivatives; as printed they do not converge to -K_g d_k rho d_l rho (docs/deviations.md), so
// the product of the SPH gradients is used. div K = K_g rho grad(lap rho), the capillary force.
#pragma once

#include "vdwsph/derived_fields.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/terms/stress_force.hpp"
#include "vdwsph/terms/term.hpp"
#include "vdwsph/terms/viscous_stress.hpp"

#include <array>

namespace vdw {

struct KortewegTensor {
  double K;

  // T: double, or Lanes for lane_count particles at once.
  template <class T> SymmetricTensorOf<T> operator()(T rho, T gx, T gy, T lap) const {
    const T iso = K * (rho * lap + 0.5 * (gx * gx + gy * gy));
    return {iso - K * gx * gx, -K * gx * gy, iso - K * gy * gy};
  }
};

// The tensor stage's term (terms/term.hpp): K of each particle from rho^H, grad rho^H, lap rho^H.
struct KortewegTensorTerm {
  struct Params {
    KortewegTensor tensor;
  };
  static bool on(const Model &m) { return m.korteweg; }
  static Params params(const Model &m) { return {{m.K}}; }
  template <class P> static void evaluate(const P &p, const Params &q) {
    const auto k = q.tensor(p.field(&DerivedFields::rho_long), p.field(&DerivedFields::drho_dx),
                            p.field(&DerivedFields::drho_dy), p.field(&DerivedFields::lap_rho));
    p.put(&DerivedFields::kxx, k.xx);
    p.put(&DerivedFields::kxy, k.xy);
    p.put(&DerivedFields::kyy, k.yy);
  }
};

// The force stage's Korteweg stress term (terms/term.hpp): the divergence of K over the long range,
// without work (Eq. 12 has none: docs/deviations.md).
struct KortewegStressTerm {
  static constexpr Range range = Range::H;
  static constexpr Rates adds{.ax = true, .ay = true, .du = false};
  static constexpr bool optional = false;
  enum : std::size_t { kxx, kxy, kyy, fields }; // K/(rho^H)^2
  struct Params {};
  static bool on(const Model &m) { return m.korteweg; }
  static Params params(const Model &) { return {}; }
  template <class V> using Acc = StressDivergenceOf<V>;
  template <class P> static auto record(const P &p) {
    const auto rho = p.field(&DerivedFields::rho_long), rho2 = rho * rho;
    return std::array{p.field(&DerivedFields::kxx) / rho2, p.field(&DerivedFields::kxy) / rho2,
                      p.field(&DerivedFields::kyy) / rho2};
  }
  template <class A, class P> static void add(A &acc, const P &p, const Params &) {
    acc.add(p.g, p.m_j, {p.template own<kxx>(), p.template own<kxy>(), p.template own<kyy>()},
            {p.template partner<kxx>(), p.template partner<kxy>(), p.template partner<kyy>()},
            p.dvx, p.dvy, false);
  }
};

} // namespace vdw
