// Van der Waals equation of state in reduced units (paper Sec. II, Eqs. 7, 8 and 25).
//
//   p(rho, T)   = rho kB T / (1 - beta rho)  -  alpha rho^2          (Eq. 7)
//                 `-- repulsive, short range    `-- cohesive, long range
//   U(rho, T)   = (xi/2) kB T - alpha rho,  xi = 2 in 2D             (Eq. 8)
//   c_T^2       = (dp/drho)_T = kB T / (1 - beta rho)^2 - 2 alpha rho (Eq. 25, isothermal)
//   c_s^2       = (dp/drho)_s = 2 kB T / (1 - beta rho)^2 - 2 alpha rho
//
// The adiabatic speed follows from the 2D entropy s = kB ln[T (1/rho - beta)] + const: along an
// isentrope T ∝ rho / (1 - beta rho), so (dp/drho)_s = c_T^2 + kB T / (1 - beta rho)^2. It is the
// speed that limits an explicit time step; Eq. 25 is the one that defines the spinodal.
// kB, alpha and beta are the per-unit-mass constants k̄_B, ᾱ, β̄ of the paper.
#pragma once

namespace vdw {

struct VanDerWaals {
  double kB = 1.0;
  double alpha = 2.0;
  double beta = 0.5;

  // V: double, or the engine's Lanes (src/engine/simd.hpp), the same operations in each lane.
  template <class V> V p_repulsive(V rho, V T) const { return rho * kB * T / (1.0 - beta * rho); }
  double p_cohesive(double rho) const { return -alpha * rho * rho; }
  double pressure(double rho, double T) const { return p_repulsive(rho, T) + p_cohesive(rho); }

  double internal_energy(double rho, double T) const { return kB * T - alpha * rho; }
  template <class V> V temperature(V rho, V U) const { return (U + alpha * rho) / kB; }

  double c_isothermal_sq(double rho, double T) const {
    const double s = 1.0 - beta * rho;
    return kB * T / (s * s) - 2.0 * alpha * rho;
  }
  double c_adiabatic_sq(double rho, double T) const {
    const double s = 1.0 - beta * rho;
    return 2.0 * kB * T / (s * s) - 2.0 * alpha * rho;
  }

  // Critical point: dp/drho = d2p/drho2 = 0  =>  rho_c = 1/(3 beta), T_c = 8 alpha/(27 beta kB),
  // p_c = alpha/(27 beta^2).
  // For kB = 1, alpha = 2, beta = 1/2: rho_c = 2/3, T_c = 32/27, p_c = 8/27.
  double rho_critical() const { return 1.0 / (3.0 * beta); }
  double T_critical() const { return 8.0 * alpha / (27.0 * beta * kB); }
  double p_critical() const { return alpha / (27.0 * beta * beta); }

  // Largest density the repulsive term allows (close packing).
  double rho_max() const { return 1.0 / beta; }
};

} // namespace vdw
