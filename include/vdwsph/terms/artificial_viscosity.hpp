// Monaghan's artificial viscosity (J. J. Monaghan, Annu. Rev. Astron. Astrophys. 30, 543 (1992),
// Eqs. 4.1-4.2; not in the paper, off by default: terms.artificial_viscosity), over the short
// range, with x_ij = x_i - x_j, v_ij = v_i - v_j and the pair means h_ij, c_ij, rho_ij:
//
//   mu_ij    = h_ij v_ij . x_ij / (r_ij^2 + 0.01 h_ij^2)
//   Pi_ij    = (-alpha c_ij mu_ij + beta mu_ij^2) / rho_ij   where v_ij . x_ij < 0, else 0
//   dv_i/dt += -sum_j m_j Pi_ij grad_i W_ij
//   dU_i/dt +=  1/2 sum_j m_j Pi_ij v_ij . grad_i W_ij
//
// Pi_ij is symmetric in i, j, so the force is pairwise antisymmetric (momentum is conserved), and
// the heating returns to U what the force takes from the kinetic energy (E is conserved). Only
// approaching pairs (v_ij . x_ij < 0) feel it, and for them v_ij . grad_i W_ij > 0 (W' < 0): it
// only turns kinetic energy into heat. c_i = sqrt(2 kB T_i) / (1 - beta rho_i) is the adiabatic
// sound speed of the repulsive pressure alone (eos.hpp: c_s^2 without the cohesive -2 alpha rho,
// which the long range carries and which is negative inside the spinodal).
#pragma once

#include "vdwsph/derived_fields.hpp"
#include "vdwsph/lanewise.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/pair_loop.hpp"
#include "vdwsph/terms/term.hpp"

#include <array>

namespace vdw {

// T is double or Lanes (src/engine/simd.hpp), the same algebra per lane.
template <class T> struct ArtificialViscosityOf {
  T ax{}, ay{}, du{};

  // dv = v_j - v_i, (dx, dy) = x_i - x_j; h, c, rho the pair means.
  void add(const PairGradient<T> &g, T m_j, double alpha, double beta, T h, T c, T rho, T dx, T dy,
           T dvx, T dvy, bool with_heating) {
    const T vx = -(dvx * dx + dvy * dy); // v_ij . x_ij
    const T mu = h * vx / (dx * dx + dy * dy + 0.01 * h * h);
    const T pi = zero_where(!(vx < 0.0), (-alpha * c * mu + beta * mu * mu) / rho);
    ax -= m_j * pi * g.x;
    ay -= m_j * pi * g.y;
    if (with_heating)
      du -= 0.5 * m_j * pi * (dvx * g.x + dvy * g.y); // v_ij = -dv
  }
};

// The force stage's artificial viscosity term (terms/term.hpp).
struct ArtificialViscosityTerm {
  static constexpr Range range = Range::h;
  static constexpr Rates adds{.ax = true, .ay = true, .du = true};
  static constexpr bool optional = true;
  enum : std::size_t { rho, c, h, fields };
  struct Params {
    double alpha, beta;
  };
  static bool on(const Model &m) { return m.artificial_viscosity.enabled; }
  static Params params(const Model &m) {
    return {m.artificial_viscosity.alpha, m.artificial_viscosity.beta};
  }
  template <class V> using Acc = ArtificialViscosityOf<V>;
  template <class P> static auto record(const P &p) {
    const VanDerWaals &eos = p.model.eos;
    const auto rho_i = p.field(&DerivedFields::rho), T = p.field(&DerivedFields::T);
    const auto c_i = p.sqrt(2.0 * eos.kB * zero_where(T < 0.0, T)) / (1.0 - eos.beta * rho_i);
    return std::array{rho_i, c_i, p.field(&DerivedFields::h)};
  }
  template <class A, class P> static void add(A &acc, const P &p, const Params &k) {
    auto mean = [&](auto field) {
      return 0.5 * (p.template own<decltype(field)::value>() +
                    p.template partner<decltype(field)::value>());
    };
    acc.add(p.g, p.m_j, k.alpha, k.beta, mean(std::integral_constant<std::size_t, h>{}),
            mean(std::integral_constant<std::size_t, c>{}),
            mean(std::integral_constant<std::size_t, rho>{}), p.dx, p.dy, p.dvx, p.dvy, p.energy);
  }
};

} // namespace vdw
