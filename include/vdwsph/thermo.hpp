// Exact mean-field thermodynamics of the 2D van der Waals fluid (paper Sec. II, Eqs. 7, 8, 25;
// Clausius-Clapeyron Eqs. 28-30). Derivations are in docs/thermodynamics.md.
//
//   f(rho, T)  = -kB T ln[T (1/rho - beta)] - alpha rho        Helmholtz per unit mass
//   p          = rho^2 (df/drho)_T = rho kB T/(1 - beta rho) - alpha rho^2          (Eq. 7)
//   mu         = f + p/rho                                      chemical potential per unit mass
//   s          = -(df/dT)_rho = kB {ln[T (1/rho - beta)] + 1}
//   u          = f + T s = kB T - alpha rho                     (Eq. 8, xi = 2)
//   spinodal   : (dp/drho)_T = 0  <=>  kB T = 2 alpha rho (1 - beta rho)^2             (Eq. 25)
//   binodal    : p(rho_v) = p(rho_l), mu(rho_v) = mu(rho_l)     (Maxwell construction)
//   latent heat: L = T (s_v - s_l) = kB T ln[(1/rho_v - beta)/(1/rho_l - beta)]
//
// The gauge f -> f + a(T) (any function of T alone) leaves p, the spinodal, the binodal and L
// unchanged; the one chosen here makes u equal VanDerWaals::internal_energy exactly.
//
// The binodal is computed from Lekner's exact parametrisation (Am. J. Phys. 50, 161 (1982)),
// re-derived in the doc: one monotone 1D root in the parameter y = L/(2 kB T), which stays
// well conditioned as T -> T_c and as T -> 0. binodal_newton() is the direct Maxwell solve
// (2-unknown Newton on equal p and mu); it is an independent cross-check of binodal().
#pragma once

#include "vdwsph/eos.hpp"

#include <iosfwd>
#include <vector>

namespace vdw {

struct CoexistencePoint {
  double T, rho_vapor, rho_liquid, p_coex;
};

// The two densities where (dp/drho)_T = 0 and the pressures there: p_low is the local maximum
// of the isotherm (vapor stability limit), p_high its local minimum (liquid stability limit).
struct SpinodalPoint {
  double T, rho_low, rho_high, p_low, p_high;
};

class Thermodynamics {
public:
  // Throws std::invalid_argument unless kB, alpha and beta are finite and > 0.
  explicit Thermodynamics(VanDerWaals eos);
  const VanDerWaals &eos() const { return eos_; }

  // State functions. rho must lie in (0, 1/beta) and T be finite and > 0, else
  // std::invalid_argument.
  double free_energy(double rho, double T) const;
  double chemical_potential(double rho, double T) const;
  double entropy(double rho, double T) const;
  double dp_drho(double rho, double T) const;   // (dp/drho)_T = c_T^2, Eq. 25
  double d2p_drho2(double rho, double T) const; // (d2p/drho2)_T
  // (1/rho)(drho/dp)_T = 1/(rho c_T^2): negative inside the spinodal, +inf on it.
  double isothermal_compressibility(double rho, double T) const;

  // (T_c, rho_c, rho_c, p_c): the common end point of binodal and spinodal.
  CoexistencePoint critical_point() const;

  // Both throw std::domain_error unless 0 < T < T_c.
  SpinodalPoint spinodal(double T) const;
  CoexistencePoint binodal(double T) const;
  // Direct Maxwell solve: 1D bracketed solve in ln p for a start, then Newton on
  // (p_v - p_l, mu_v - mu_l) in (rho_v, rho_l) to a relative step of 1e-13 or its round-off
  // floor ~eps (1 - T/T_c)^(-3/2) (the Jacobian vanishes at T_c). For 1 - T/T_c < 1e-4, where that
  // floor is worse, it returns the critical expansion of the binodal (error O((1-T/T_c)^(7/2))).
  CoexistencePoint binodal_newton(double T) const;
  // L = T (s_v - s_l) = h_v - h_l at coexistence; -> alpha/beta as T -> 0, -> 0 at T_c.
  double latent_heat(double T) const;

  // Densest / least dense root of p(rho, T) = p in (0, 1/beta), for any T > 0. Below T_c the
  // answer may be metastable or (least dense root for p <= 0) mechanically unstable.
  // Throw std::domain_error when there is no root (p <= 0 above T_c, or p below both p_high
  // and 0 below T_c), std::invalid_argument for non-finite p or T <= 0.
  double rho_liquid_at(double p, double T) const;
  double rho_vapor_at(double p, double T) const;

  // n >= 2 points at equally spaced T in [T_min, T_max], 0 < T_min < T_max <= T_c; a T_max equal
  // to T_c gives the critical point as the last entry. Throw std::invalid_argument otherwise.
  std::vector<CoexistencePoint> binodal_curve(double T_min, double T_max, int n) const;
  std::vector<SpinodalPoint> spinodal_curve(double T_min, double T_max, int n) const;

private:
  VanDerWaals eos_;
  void check_state(const char *who, double rho, double T) const;
  void check_subcritical(const char *who, double T) const;
};

// CSV for `vdwsph phase-diagram --csv`: the binodal (header `T,rho_vapor,rho_liquid,p_coex`),
// a blank line, then the spinodal (header `T,rho_low,rho_high,p_low,p_high`); each has n rows
// at equally spaced T in [T_min, T_c], the last one the critical point. 17 significant digits.
void write_phase_diagram_csv(std::ostream &out, const Thermodynamics &th, double T_min, int n);

} // namespace vdw
