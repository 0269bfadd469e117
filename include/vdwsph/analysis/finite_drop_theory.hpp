// Non-local mean-field theory of the finite drop that vdwsph simulates: N particles of mass m in
// a periodic square of side L at uniform T, replaced by a radially symmetric drop in the disc of
// equal area (R_box = L/sqrt(pi)), same total mass M = N m, kernel, support H and K. Derivations,
// accuracy and the table for Fig. 1a's states are in docs/finite_drop_theory.md.
//
//   F[rho] = ∫ rho f_rep(rho, T) dA - alpha ∫∫ rho rho' W_H(|x - x'|) dA dA' + (K/2) ∫ |grad rho|^2
//   stationary at fixed M:  mu_rep(rho) - 2 alpha rho^H - K lap rho = mu_c,   rho^H = W_H * rho
//   (mu_rep = f_rep + p_rep/rho; the planar limit is planar_interface_nonlocal's functional)
//   p = p_rep(rho) - alpha rho rho^H     (the mechanical pressure; the vdW p in a bulk phase)
//   W = Omega_drop - Omega_vapor(mu_c) = -(p_l - p_v) pi R^2 + 2 pi R sigma(R)   (2D)
//   surface of tension: sigma_s = sqrt(W dp / pi), R_s = sqrt(W / (pi dp)), sigma_s = R_s dp
//   Kelvin (2D, linear): rho_v(R) - rho_v,flat = sigma rho_v / (R (rho_l - rho_v) (dp/drho)_v)
#pragma once

#include "vdwsph/kernel.hpp"
#include "vdwsph/thermo.hpp"

#include <string>
#include <vector>

namespace vdw {

// What the disc does to the kernel near r = R_box. reflect: the kernel's part outside the disc
// sees the density mirrored by the area-preserving map r -> sqrt(2 R_box^2 - r^2), so a uniform
// vapor stays (nearly) uniform up to the wall, like the periodic box's; truncate: the kernel is cut
// at the wall (a wall without cohesion). Both are symmetric, so the discrete equations are the
// gradient of a discrete F.
enum class DiscBoundary { reflect, truncate };

struct FiniteDropOptions {
  double dr = 0.0; // target radial spacing; 0 picks H/32. The grid uses R_box/round(R_box/dr).
  KernelType kernel = KernelType::lucy;
  DiscBoundary boundary = DiscBoundary::reflect;
  // true: the Korteweg term on rho^H, K lap rho^H, as the SPH dynamics evaluates it (not a
  // gradient of F). The drop of F is solved first (existence, stability) and then corrected; W,
  // R_gibbs, R_tension and the sigmas from W are NaN, sigma_laplace and the densities are filled.
  bool korteweg_on_long_range = false;
};

// The scalars of one solution (NaN where they do not apply).
struct FiniteDropValues {
  double rho_l = 0.0, rho_v = 0.0;   // density at the centre and at the box edge
  double rhoH_l = 0.0, rhoH_v = 0.0; // rho^H there
  double mu_c = 0.0;                 // chemical potential (Lagrange multiplier of M)
  double p_l = 0.0, p_v = 0.0;       // p_rep(rho) - alpha rho rho^H at the centre and the edge
  double rho_l_bulk = 0.0, rho_v_bulk = 0.0; // bulk phases at mu_c (mu(rho) = mu_c, vdW mu)
  double p_l_bulk = 0.0, p_v_bulk = 0.0;     // their vdW pressures
  double R_equimolar = 0.0;     // pi R^2 (rho_l - rho_v) = M - rho_v A_box (centre/edge values)
  double sigma_laplace = 0.0;   // R_equimolar (p_l - p_v)
  double W = 0.0;               // excess grand potential Omega_drop - Omega_vapor(mu_c)
  double R_gibbs = 0.0;         // equimolar radius against the bulk phases at mu_c
  double sigma_equimolar = 0.0; // (W + dp_bulk pi R_gibbs^2) / (2 pi R_gibbs)
  double R_tension = 0.0, sigma_tension = 0.0; // surface of tension (sigma minimal; Laplace exact)
};

struct FiniteDrop {
  double T = 0.0, K = 0.0, H = 0.0, mass = 0.0, box_area = 0.0, R_box = 0.0, dr = 0.0;
  KernelType kernel = KernelType::lucy;
  DiscBoundary boundary = DiscBoundary::reflect;
  double rho_mean = 0.0;                     // M / A_box
  double rho_v_flat = 0.0, rho_l_flat = 0.0; // flat binodal at T (NaN above T_c)
  double R_lever = 0.0; // lever-rule radius of the flat binodal (0 when outside it)
  bool drop_exists = false;
  std::string no_drop_reason; // empty when drop_exists
  bool converged = false;     // Newton reached its tolerance
  bool stable = false;        // the constrained Hessian is positive definite (a local minimum of F)
  double fold_mass = 0.0;     // > 0: the continued drop branch ends there (no drop at this mass)
  int continuation_steps = 0; // Newton solves of the mass continuation (0: the tanh start sufficed)
  double F_drop = 0.0, F_uniform = 0.0; // Helmholtz energy of the solution and of rho = rho_mean
  FiniteDropValues v;
  double residual = 0.0;   // max |mu_rep - 2 alpha rho^H - K lap rho - mu_c| / (alpha/beta)
  double mass_error = 0.0; // (sum of A_i rho_i - M) / M
  int newton_iterations = 0;
  std::vector<double> r, rho, rhoH; // cell centres (i + 1/2) dr and the solution there
};

// Newton from a tanh at the lever-rule radius; when that does not give a stable drop, continuation
// in M from a large drop down to M. Throws std::invalid_argument for T, K (>= 0), H, mass or
// box_area not finite and positive, a mean density >= 1/beta, a disc smaller than 2 H, dr out of
// [H/512, H/4], or more than 1e6 cells (R_box/dr). Never throws for a state without a drop (T >= T_c, a mean density outside the
// flat binodal, a branch that ends at a fold above M, a solution that is a saddle or has F above
// the uniform state's): drop_exists = false and no_drop_reason say so. v's profile values, bulk
// phases at mu_c, R_equimolar and sigma_laplace belong to the last iterate (see converged); W and
// the sigmas from it are filled for a converged solution that did not collapse.
FiniteDrop finite_drop(const Thermodynamics &th, double T, double K, double H, double mass,
                       double box_area, const FiniteDropOptions &opt = {});

// The same on dr and dr/2 (dr = 0: H/32): value = (4 fine - coarse)/3 for each scalar (the error
// is O(dr^2)), error = |value - fine|. drop_exists only when both grids have the drop. dr must
// be at least H/256, so that dr/2 on the rounded grid is at least H/512.
struct FiniteDropRichardson {
  FiniteDrop coarse, fine;
  bool drop_exists = false;
  FiniteDropValues value, error;
};
FiniteDropRichardson finite_drop_richardson(const Thermodynamics &th, double T, double K, double H,
                                            double mass, double box_area,
                                            const FiniteDropOptions &opt = {});

// The SPH liquid estimator (drop_analysis.hpp: the mean density of the particles within r_liquid
// of the centre) applied to the profile: particles sample the density, so their mean weights the
// area by rho, sum rho^2 A / sum rho A over the cells' areas A within r_liquid (the last cell
// cut at r_liquid). At R of a few H the profile has no plateau, and this mean lies below the
// centre value rho_l (docs/finite_drop_theory.md). NaN for an empty profile or r_liquid <= 0.
double liquid_disc_mean(const FiniteDrop &drop, double r_liquid);

// The particle mean of a cell field f over the annulus r_lo <= r < r_hi: sum rho f A / sum rho A
// (cells cut at both radii). liquid_disc_mean is particle_mean(drop, drop.rho, 0, r_liquid).
double particle_mean(const FiniteDrop &drop, const std::vector<double> &f, double r_lo,
                     double r_hi);

// The SPH analysis' estimators (drop_analysis.hpp) applied to the profile: the liquid's particle
// mean over r < r_liquid, the vapor's over the ring [ring_inner, ring_outer), the equimolar radius
// from those two (pi R^2 (rho_l - rho_v) = M - rho_v A_box), and Young-Laplace with the particle
// means of the dynamics' pressure p_rep(rho) - alpha rho rho^H. At R of a few H the profile has no
// plateau and p_rep - alpha rho rho^H is not uniform inside the drop, so these differ from the
// centre and edge values of FiniteDropValues (docs/finite_drop_theory.md). NaN where a region
// holds no cell.
struct ParticleEstimates {
  double rho_l = 0.0, rho_v = 0.0, p_l = 0.0, p_v = 0.0, R_equimolar = 0.0, sigma_laplace = 0.0;
};
ParticleEstimates particle_estimates(const Thermodynamics &th, const FiniteDrop &drop,
                                     double r_liquid, double ring_inner, double ring_outer);

// Bulk density with mu(rho, T) = mu on the vapor (liquid) branch: below the low (above the high)
// spinodal density below T_c, anywhere above it. NaN when that branch does not reach mu.
double vapor_density_at_mu(const Thermodynamics &th, double T, double mu);
double liquid_density_at_mu(const Thermodynamics &th, double T, double mu);

// The 2D Kelvin shifts of a drop of radius R with line tension sigma at T, to first order in
// sigma/R: mu - mu_coex = sigma / (R (rho_l - rho_v)), rho_a - rho_a,flat = (mu - mu_coex) rho_a /
// (dp/drho)_a, p_v - p_coex = rho_v (mu - mu_coex).
struct KelvinShift {
  double dmu = 0.0, drho_v = 0.0, drho_l = 0.0, dp_v = 0.0;
};
KelvinShift kelvin_shift(const Thermodynamics &th, double T, double sigma, double R);

} // namespace vdw
