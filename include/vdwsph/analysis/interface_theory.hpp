// Exact theory to set beside the measurements of Sec. IV: the planar liquid-vapor interface of
// square-gradient (van der Waals / Cahn-Hilliard) theory for the 2D vdW fluid (Eqs. 6, 7, 9), the
// gradient coefficient that vdwsph's long-range cohesion adds, and the Clausius-Clapeyron fits of
// Figs. 7 and 8 (Eqs. 28, 29) with the exact slope of the binodal. Derivations and accuracy are in
// docs/interface_theory.md.
//
//   F[rho]     = ∫ [rho f(rho, T) + (K/2)|grad rho|^2] dA      (its stress is Eq. 6 with this K)
//   omega(rho) = rho f - mu_c rho + p_c >= 0, double zeros at rho_v, rho_l
//   sigma      = ∫ sqrt(2 K omega) drho = K ∫ (drho/dz)^2 dz   (line tension; Eq. 9)
//   z(rho)     = ∫ sqrt(K / (2 omega)) drho                    (planar profile)
//   near T_c   : sigma = (16/27) sqrt(K alpha)/beta^2 e^(3/2) [1 - (41/250) e + O(e^2)], e = 1 -
//   T/T_c cohesion   : -alpha ∫∫ rho rho' W_H = -alpha ∫ rho^2 + (alpha mu2/4) ∫ |grad rho|^2 +
//   O(H^4),
//                mu2 = ∫ r^2 W_H d^2r = 5 H^2/28 (Lucy), so K_coh = alpha mu2/2 = 5 alpha H^2/56
//                (Wendland C2: mu2 = 5 H^2/36, K_coh = 5 alpha H^2/72)
//   Clapeyron  : -d ln p_coex / d(1/T) = T L / [p_coex (1/rho_v - 1/rho_l)] = L / (kB (Z_v - Z_l)),
//                Z = p/(rho kB T); -> alpha/(beta kB) as T -> 0
#pragma once

#include "vdwsph/kernel.hpp"
#include "vdwsph/thermo.hpp"

#include <span>
#include <vector>

namespace vdw {

// Planar square-gradient interface at T (0 < T < T_c) with gradient coefficient K (K + K_coh for
// vdwsph's model). theta = (rho - rho_v)/(rho_l - rho_v). z = 0 is the equimolar (Gibbs) surface.
struct PlanarInterface {
  double T = 0.0, K = 0.0;
  double rho_v = 0.0, rho_l = 0.0, p_coex = 0.0;
  double sigma = 0.0; // line tension (energy per length): 2D Young-Laplace dp = sigma/R
  double sigma_quadrature_error = 0.0; // |sigma(refine 2) - sigma(refine 1)|
  double width_10_90 = 0.0;            // z(theta = 0.9) - z(theta = 0.1)
  double xi_v = 0.0, xi_l = 0.0;       // tail lengths sqrt(K / (dmu/drho)) at rho_v and rho_l
  double z_half = 0.0;                 // z where theta = 1/2
  double tail = 0.0;                   // theta(z.front()) = 1 - theta(z.back()) = tail
  std::vector<double> z, rho; // n_profile equally spaced points, z increasing to the liquid
};

// sigma to a relative accuracy of ~1e-14 (doc: convergence table); z(rho) inverted to ~1e-13.
// Throws std::domain_error unless 0 < T < T_c, std::invalid_argument unless K is finite and > 0,
// n_profile >= 2 and 0 < tail <= 0.01.
PlanarInterface planar_interface(const Thermodynamics &th, double T, double K, int n_profile = 200,
                                 double tail = 1e-6);
// sigma alone, with `refine` times the default number of 16-point Gauss-Legendre panels (>= 4 per
// half of the interface and 2 per unit of logit(beta rho)); refine >= 1.
double square_gradient_sigma(const Thermodynamics &th, double T, double K, int refine = 1);
// omega(rho) at the coexistence of T, without the cancellation of its four O(1) terms (expanded
// about the nearer coexisting density). rho in (0, 1/beta); same throws as planar_interface.
double interface_omega(const Thermodynamics &th, double T, double rho);
// The near-critical expansion of sigma to order 0 (leading term) or 1 (with the O(e) correction).
double sigma_near_critical(const VanDerWaals &eos, double T, double K, int order = 1);

// mu2 = ∫ r^2 W(r, H) d^2r = 5 H^2 / 28 for the 2D Lucy kernel of support H.
double lucy_second_moment(double H);
// K_coh = alpha mu2 / 2: the square-gradient coefficient of the cohesion -alpha sum_i m_i rho^H_i,
// mu2 the second moment of the run's kernel (kernel.hpp). vdwsph's H = lambda H0 is adaptive: pass
// the H of the interface region. Both throw std::invalid_argument for H (alpha) not finite and > 0.
double cohesive_gradient_coefficient(double alpha, double H, KernelType kernel = KernelType::lucy);

// Bonus: the planar interface of the non-local functional (no gradient expansion of the cohesion)
//   F = ∫ omega(rho) dz + (alpha/2) ∫∫ [rho(z) - rho(z')]^2 W1(z - z') dz dz' + (K/2) ∫ rho'^2 dz,
// W1 the run's kernel (Lucy's by default) of support H projected on a line, on a uniform grid of
// spacing dz (error O(dz^2); dz = 0 picks H/32) by Newton, pinned at theta = 1/2 in the middle.
// sigma = F.
struct NonlocalInterface {
  double T = 0.0, K = 0.0, H = 0.0, dz = 0.0;
  double rho_v = 0.0, rho_l = 0.0;
  double sigma = 0.0, width_10_90 = 0.0;
  double max_residual = 0.0; // max |dF/drho_k|/dz off the pinned node, in units of mu
  double pin_residual = 0.0; // the same at the pinned node (translation mode; ~0 when converged)
  int newton_iterations = 0;
  std::vector<double> z, rho; // z = 0 at the equimolar surface
};
// Throws as planar_interface, std::invalid_argument for H or dz out of range (dz <= H/4), and
// std::runtime_error when Newton fails.
NonlocalInterface planar_interface_nonlocal(const Thermodynamics &th, double T, double K, double H,
                                            double dz = 0.0, KernelType kernel = KernelType::lucy);
// W1(zeta) = ∫ W(sqrt(zeta^2 + y^2), H) dy (closed form), ∫ W1 = 1, ∫ zeta^2 W1 = mu2/2.
double lucy_projected(double zeta, double H);
// The same for either kernel (Wendland C2 by Gauss quadrature, ~1e-12).
double kernel_projected(KernelType kernel, double zeta, double H);

// Ordinary least squares y = intercept + slope x; standard errors s/sqrt(Sxx) and
// s sqrt(1/n + xbar^2/Sxx), s^2 = RSS/(n - 2) (NaN for n = 2). Throws std::invalid_argument for
// sizes that differ, n < 2, non-finite values or all x equal.
struct LineFit {
  double slope = 0.0, intercept = 0.0, slope_stderr = 0.0, intercept_stderr = 0.0, r2 = 0.0;
  int n = 0;
};
LineFit line_fit(std::span<const double> x, std::span<const double> y);
// Eq. 29: ln p_v = intercept + slope / T, so Delta H_vap / kB = -slope (the paper's 2.08, 3.4) and
// A = exp(intercept) of Eq. 28. T and p_v must be > 0.
LineFit clapeyron_fit(std::span<const double> T, std::span<const double> p_v);

// Fig. 8: p_v = A exp(-B/T) fitted to p_v itself (least squares in p, Gauss-Newton/Levenberg-
// Marquardt from the clapeyron_fit start); the paper's 0.19 exp(-2.10/T), 1.69 exp(-3.42/T).
// Standard errors from s^2 (J^T J)^-1, s^2 = RSS/(n - 2); A_stderr = A lnA_stderr.
struct ExponentialFit {
  double A = 0.0, B = 0.0, lnA_stderr = 0.0, A_stderr = 0.0, B_stderr = 0.0, rms = 0.0;
  int n = 0, iterations = 0;
};
ExponentialFit exponential_fit(std::span<const double> T, std::span<const double> p_v);

// Exact slopes of the binodal in the paper's convention, Delta H_eff / kB = -d ln p_coex/d(1/T):
// local at T, the secant over [T_min, T_max] (the mean of the local slope over 1/T; the local one
// for T_min == T_max), and the clapeyron_fit of the exact p_coex at the data's temperatures.
double clapeyron_local_slope(const Thermodynamics &th, double T);
double exact_clapeyron_slope(const Thermodynamics &th, double T_min, double T_max);
LineFit exact_clapeyron_fit(const Thermodynamics &th, std::span<const double> T);

} // namespace vdw
