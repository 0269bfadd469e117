// The mechanical route to the line tension of a 2D drop: the anisotropy of the pressure tensor,
// independent of the bulk pressures that Young-Laplace (drop_analysis.hpp) differences.
//
// With the pressure tensor P = p_N e_r e_r + p_T e_t e_t of a circular drop in equilibrium,
// div P = 0 reads d(r p_N)/dr = p_T, so p_N - p_T = -r dp_N/dr and
//
//   D = ∫∫ (P_rr - P_tt) dA = 2 pi ∫ (p_N - p_T) r dr = -2 pi ∫ r^2 (dp_N/dr) dr.
//
// A sharp interface of tension sigma at R (p_N = p_l inside, p_v outside, Laplace p_l - p_v =
// sigma / R) gives D = 2 pi R sigma; the mechanical surface of tension is the R for which the
// step carries both the force and the moment of the real tensor: R_s = sqrt(D / (2 pi dp)),
// sigma_s = dp R_s = sqrt(dp D / (2 pi)) (docs/analysis.md, "The virial route").
//
// For particles, D is the Irving-Kirkwood virial of the momentum equation's pair forces, each
// projected on the radial and tangential directions at the pair's midpoint, plus the momentum
// flux:
//
//   D = 1/2 sum_{i != j} [(x_ij . n)(F_ij . n) - (x_ij . t)(F_ij . t)] + sum_i m_i [(v_i . n_i)^2
//       - (v_i . t_i)^2],
//   F_ij / (m_i m_j) = (S_i/rho_i^2 + S_j/rho_j^2) . grad_i W_ij(h_ij)              (Eq. 11)
//                    + (K_i/(rho^H_i)^2 + K_j/(rho^H_j)^2) . grad_i W^H_ij(H_ij)      (Korteweg)
//                    + 2 alpha grad_i W^H_ij(H_ij)                                   (cohesion)
//
// S the stress T' (repulsive pressure and viscous stress), K the Korteweg tensor: the forces of
// stress_force.hpp and cohesion.hpp, summed as the RHS sums them. In a uniform isotropic phase
// each term averages to zero, so D comes from the interface.
//
// For the mean-field theory (finite_drop_theory.hpp) the same D is a quadrature over its radial
// profile: K ∫ |rho'|^2 dA for the gradient term and the cohesion's pair potential -2 alpha W_H
// for the non-local one (the repulsive pressure is local and isotropic). At a stationary profile
// D = 2 W (W the excess grand potential, W = pi dp R_s^2): the mechanical and the thermodynamic
// surfaces of tension coincide; tests/test_virial_tension.cpp measures how closely.
#pragma once

#include "vdwsph/analysis/finite_drop_theory.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/snapshot.hpp"

namespace vdw {

struct VirialTension {
  double anisotropy = 0.0;               // D, all terms
  double anisotropy_kinetic = 0.0;       // its momentum-flux part
  double anisotropy_stress = 0.0;        // its pair parts: the stress T' (short kernel),
  double anisotropy_korteweg = 0.0;      // the Korteweg tensor and the cohesion (long kernel);
  double anisotropy_cohesion = 0.0;      // the four parts sum to D
  double sigma_equimolar = 0.0;          // D / (2 pi R_e) with the given equimolar radius
  double R_tension = 0.0;                // sqrt(D / (2 pi dp)); NaN unless D > 0 and dp > 0
  double sigma_tension = 0.0;            // dp R_tension
  double max_rel_density_mismatch = 0.0; // recomputed rho against the snapshot's (consistency)
};

// D of a snapshot, with the centre (cx, cy) and the equimolar radius R_e of its analysis and the
// pressure difference dp the surface-of-tension values use. The fields are recomputed from the
// positions, velocities and energies with `model` (the snapshot's case); throws
// std::runtime_error when the recomputed densities differ from the snapshot's by more than
// 1e-9 relative (the case does not belong to the snapshot) and std::invalid_argument for
// inconsistent arrays.
VirialTension virial_tension(const Model &model, const Snapshot &snap, double cx, double cy,
                             double R_equimolar, double delta_p);

// D of a finite-drop solution (a converged one with its profile), by midpoint quadrature in r on
// the solution's grid and Gauss-Legendre (radius) x trapezoid (angle) quadrature of the pair
// separation over the kernel's support; the density beyond the disc is the edge value.
struct TheoryAnisotropy {
  double total = 0.0, korteweg = 0.0, cohesion = 0.0;
};
TheoryAnisotropy theory_anisotropy(const FiniteDrop &drop, double alpha, int radial_nodes = 24,
                                   int angular_nodes = 96);

// The same on both grids of a Richardson pair, extrapolated part by part: (4 fine - coarse) / 3,
// the O(dr^2) extrapolation of finite_drop_richardson's scalars.
TheoryAnisotropy theory_anisotropy(const FiniteDropRichardson &pair, double alpha);

} // namespace vdw
