// A drop's particles moved radially so that they hold a given radial density profile: the
// particle estimators of the analysis applied to a theory's profile with the resolution, kernel
// and particle arrangement of the drop that ran (like with like).
//
// The virial route (virial_tension.hpp) reads the pair forces of the particles. On a theory's
// profile ρ(r) those forces differ from the theory's own stress by what the SPH operators do at
// this h and H: the repulsive pressure's pair form carries a normal stress over h that the local
// pressure has none of, and the Korteweg tensor built on ρ^H and summed over H again is not the
// local K|∇ρ|². Evaluating the same estimator on particles that hold the theory's ρ(r) measures
// those parts of the estimator at this resolution; what is left between a drop and that
// reference is the density distribution the dynamics holds.
//
// The map keeps each particle's direction from the centre and moves its radius from r to r' with
//   G(r') = F(r),
// F the particles' cumulative mass (the particles sorted by r, each at the centre of its own mass)
// and G(r) = ∫_0^r 2 pi s ρ(s) ds the profile's (piecewise constant in the profile's cells). The
// map is blended into the identity, with a smoothstep weight, between r_blend_inner and
// r_blend_outer = L/2, so that the box's corners, which no full circle reaches, keep their
// particles; the profile must be flat vapor there.
#pragma once

#include "vdwsph/analysis/finite_drop_theory.hpp"
#include "vdwsph/case.hpp"
#include "vdwsph/snapshot.hpp"

#include <span>

namespace vdw {

struct ProfileRemap {
  Snapshot snapshot;          // the moved particles at rest at the profile's T, fields recomputed
  double r_blend_inner = 0.0; // the map is G^-1(F) inside, the identity beyond r_blend_outer
  double r_blend_outer = 0.0;
  double max_shift = 0.0;     // max |r' - r| over the particles
  double edge_mismatch = 0.0; // |G^-1(F) - r| / r at the particle nearest r_blend_inner
};

// The radius at which the profile (cell centres r_k = (k + 1/2) dr, densities rho_k) holds the
// cumulative mass F: G^-1(F), exact for the piecewise constant profile; beyond its last cell the
// last density continues. Throws std::invalid_argument for F < 0, an empty profile or a density
// that is not positive.
double profile_radius_of_mass(std::span<const double> rho, double dr, double F);

// `snap` moved onto the theory's profile (drop.rho on drop.dr, at drop.T) about (cx, cy), with the
// model of `c` (the snapshot's case), velocities zero and U_i = U(rho^H_i, T). The blend starts
// one H (drop.H) inside L/2. Throws std::invalid_argument when the profile is not flat vapor over
// the blend (|rho(r) / rho_edge - 1| > 1e-2 somewhere beyond r_blend_inner - H: the box is too
// small for the drop to be moved this way), for a drop without a profile or for arrays of
// different lengths.
ProfileRemap remap_to_profile(const Case &c, const Snapshot &snap, double cx, double cy,
                              const FiniteDrop &drop);

} // namespace vdw
