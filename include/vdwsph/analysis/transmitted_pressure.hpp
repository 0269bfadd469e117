// Young-Laplace with the pressure the SPH pair force transmits, beside drop_analysis.hpp's, which
// evaluates the vdW pressure at each particle's density.
//
// For a uniform pressure p the symmetric pair force m_i m_j (p/rho_i^2 + p/rho_j^2) grad W_ij
// carries across a line the force per unit length S_i (m n / rho_i) p, n the number density, with
// (2D, h_ij = (h_i + h_j)/2)
//
//   S_i = -(1 / (2 rho_i)) sum_j m_j r_ij W'(r_ij, h_ij).
//
// S = 1 in the continuum (∫ r W'(r) d^2r = -2) and differs from 1 by the kernel gradient's
// discretization error at the particles' h/dx: 0.991 in the drops' liquid at h/dx = 3.39, a value
// ADKE keeps at every resolution. The cohesion's pair force 2 alpha m_i m_j grad W^H carries
// -alpha (m n) rho^H (its long kernel's own factor is 1 to 1e-3 at H/dx >= 6 and to ~1e-4 from 10
// on, Lucy's the larger), so the dynamics' pressure across a line is (m n / rho_i) p_t,i with
//
//   p_t,i = S_i p_rep(rho_i, T_i) - alpha rho_i rho^H_i.
//
// The common factor m n / rho_i = 1/Z (Z = 1.0025-1.003 in the drops' liquid, the density sum's own
// lattice error) multiplies p_t as a whole, 0.04-0.25 in the liquid against p_rep ~ 4.8, and is
// left out. The vdW pressure at the particle's density, p_rep - alpha rho rho^H, leaves S out
// instead. The EOS reads the density sum, Z times the mass density, and the pair force carries S of
// it: (S/Z) p_rep(Z rho) is p_rep(rho) to 0.1 % in the liquid, so the liquid is not compressed,
// and p_rep(rho_i) is (1 - S) p_rep ~ 0.044 above the pressure that holds the drop, 20-30 % of
// sigma/R for the drops of the default box (docs/resolution_study.md, "Two Young-Laplace
// pressures").
#pragma once

#include "vdwsph/eos.hpp"
#include "vdwsph/kernel.hpp"
#include "vdwsph/snapshot.hpp"

namespace vdw {

struct TransmittedPressure {
  double S_liquid = 0.0, S_vapor = 0.0;  // mean S_i over the liquid circle and the vapor ring
  double p_liquid = 0.0, p_vapor = 0.0;  // mean p_t,i there
  double sigma = 0.0;                    // R_equimolar (p_liquid - p_vapor)
  double max_rel_density_mismatch = 0.0; // sum_j m_j W(r_ij, h_ij) against the snapshot's rho
};

// Over the particles within r_liquid of (cx, cy) and in the ring [ring_inner, ring_outer): the
// analysis' liquid circle and vapor ring. Needs the snapshot's h, H, rho_long and mass; throws
// std::invalid_argument when they are missing or a value it reads is not finite (x, y, h, H and
// mass of every particle, rho, p and rho_long of those in the two regions; h, H and mass must also
// be > 0), std::runtime_error when the kernel sum with h_ij
// does not rebuild the snapshot's rho to 1e-9 relative (not the snapshot's kernel or h), and
// std::domain_error where the cohesion's factor is not 1: an H that varies between particles,
// or H / dx < 6 in the liquid (dx = (m / rho)^{1/2}). With `renormalized_pressure` (the case's
// kernel.renormalize_pressure) the stress carries p_rep / max(S_i, 1/2) (terms/pressure_factor.hpp)
// and p_t,i = S_i p_rep / max(S_i, 1/2) - alpha rho_i rho^H_i.
TransmittedPressure transmitted_pressure(const Snapshot &snap, KernelType kernel, double alpha,
                                         double cx, double cy, double r_liquid, double ring_inner,
                                         double ring_outer, double R_equimolar,
                                         bool renormalized_pressure = false);

// The density of a uniform vapor whose pairs transmit p at pressure factor S and temperature T:
// the root of S p_rep(rho, T) - alpha rho^2 = p on the vapor branch (below the first maximum of
// the left side, or below 1/beta where S T >= T_c and there is none), by bisection to the last
// bit. NaN where p is not on that branch (p <= 0, or above its maximum) or S is not in (0, 1.5].
// With p the theory's vapor pressure it is the density a drop's vapor tends to while refinement
// leaves S_v as it is: ADKE holds h_v/dx_v, and so S_v, fixed (docs/resolution_study.md, "Two
// vapor pressures").
double vapor_density_transmitting(const VanDerWaals &eos, double S, double T, double p);

} // namespace vdw
