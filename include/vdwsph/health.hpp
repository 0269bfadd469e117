// Run health: a measurable stability criterion checked at every diagnostics output.
//
// A state is healthy when all of these hold (docs/stability.md justifies each limit):
//   1. x, y, vx, vy, U of every particle are finite
//   2. 0 < rho_i < 1/beta and 0 < rho^H_i < 1/beta       (Eq. 7 diverges at close packing)
//   3. T_i > 0 and finite                                  (Eq. 8 inverted: T = (U + alpha rho)/kB)
//   4. min_{i<j} |x_i - x_j| >= pair_floor * lattice spacing (periodic minimum image)
//   5. |E - E0| / E_scale <= energy_drift                  (E = sum m (v^2/2 + U), Eqs. 3-4, 12),
//      only for a model that conserves E (check_energy; see below)
//      With the Korteweg stress on, E also holds its gradient energy E_K = sum m K |grad rho^H|^2
//      / (2 rho^H): Eq. 12 leaves the Korteweg work out of U (docs/deviations.md §4), and that
//      work is what E_K loses, so sum m (v^2/2 + U) + E_K is the conserved balance (to the
//      discretization error; docs/stability.md measures it).
//      E_scale = sum m (v^2/2 + kB T + alpha rho^H) of the first checked state: the gross energy
//      content. Not |E0|: U = kB T - alpha rho nearly cancels near the critical point (T0 = 1.1,
//      rho0 = 0.66 gives |E0| ~ 0.03 E_scale), where a drift relative to |E0| would flag
//      round-off-sized changes.
//   6. |P - P0| / P_scale <= momentum_drift                (P = sum m v)
// Items 5 and 6 are conservation laws, each checked only where the model has it. Mass needs no
// check: particle masses are constant and no particle is created or removed. Momentum: every pair
// force is antisymmetric (F_ij = -F_ji), with or without viscosity, conduction, Korteweg stress or
// cohesion, and every integrator's update is a linear combination of RHS evaluations, so P holds
// to round-off (measured: 7e-17 of P_scale over 10,000 steps of the default drop); P_scale = M
// sqrt(kB T_mean) of the first checked state, the thermal momentum (the initial state is at rest),
// or sum m |v| when that is larger. Energy: the adiabatic equations (terms.energy = true) conserve
// E whether viscosity and conduction are on or off (viscous heating moves kinetic energy into U,
// conduction moves U between particles). The isothermal model (terms.energy = false) holds T at
// T0: the heat viscosity makes and the work of expansion leave through that implicit reservoir,
// so E is not conserved and check 5 does not apply (its drift is still recorded).
// Item 4 catches the pairing instability: the kernel gradient vanishes as r -> 0, so two particles
// pushed together feel almost no repulsion; a state can be finite and inside close packing and
// still be numerically broken. With pair_dwell > 0 only a pair that stays below the floor that
// long fails: the close pairs measured so far part again within 2 time units (docs/pairing.md).
// Lucy's kernel (not positive definite in 2D) pairs in 24 of the paper's 35 drops, Wendland's C2
// kernel in none (docs/pairing.md). The first failing item is reported (in the order above); within
// an item, the worst particle.
#pragma once

#include "vdwsph/eos.hpp"
#include "vdwsph/health_limits.hpp"
#include "vdwsph/io/diagnostics_csv.hpp"
#include "vdwsph/snapshot.hpp"

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vdw {

struct HealthReport {
  bool ok = true;
  double time = 0.0;
  std::int64_t particle = -1; // -1: a global quantity (energy or momentum drift)
  std::int64_t partner = -1;  // the other particle of a pair (pair distance only)
  std::string quantity; // "vx", "density", "temperature", "energy drift", "pair distance", ...
  double value = 0.0;
  std::string limit; // what is allowed, e.g. "must stay below close packing 1/beta = 2"

  // "t = 12.5: particle 17: density = 2.00013 (must stay below close packing 1/beta = 2)";
  // "t = 12.5: particles 3 and 4: pair distance = 0.01 (...)"; "t = 12.5: energy drift ...".
  std::string describe() const;
};

// The smallest periodic pair distance below `radius` in s (box s.box_length), with the pair;
// nullopt when no pair is closer than radius. Plane sweep in x: O(N log N + pairs in the strip).
struct ClosestPair {
  double distance;
  std::int64_t i, j;
};
std::optional<ClosestPair> closest_pair_within(const Snapshot &s, double radius);
// Every periodic pair closer than `radius` (i < j), in no particular order.
std::vector<ClosestPair> pairs_within(const Snapshot &s, double radius);

class HealthCheck {
public:
  // lattice_spacing: the initial lattice spacing Δx of the case (the pair floor's unit).
  HealthCheck(HealthLimits limits, VanDerWaals eos, double lattice_spacing);

  // The first call fixes the reference energy E0 (from row.E_total + E_gradient, or from s when
  // the row is not given). E_gradient: the Korteweg gradient energy E_K of s (0 without it).
  // Throws std::invalid_argument when the snapshot's arrays differ in length.
  HealthReport check(const Snapshot &s, const io::DiagnosticsRow &row, double E_gradient = 0.0);
  HealthReport check(const Snapshot &s, double E_gradient = 0.0);

  const HealthLimits &limits() const { return limits_; }
  bool has_reference() const { return has_E0_; }
  double reference_energy() const { return E0_; }
  double energy_scale() const { return E_scale_; }
  // Largest |P - P0|/P_scale seen so far (check 6).
  double max_momentum_drift() const { return max_momentum_drift_; }
  // Largest |E - E0|/E_scale seen so far (check 5's balance, recorded also where it is not
  // checked), and the same without the Korteweg gradient energy.
  double max_energy_drift() const { return max_drift_; }
  double max_energy_drift_without_gradient_energy() const { return max_drift_plain_; }
  // pair_floor x spacing, lowered at the first check to half the initial closest distance when
  // the initial state is already closer (a lattice jitter >= 0.9 can place pairs that close).
  double pair_floor_distance() const { return floor_; }
  // Check 4 over the checks so far: how many times a pair went below the floor (each pair once
  // per stay below it), the longest stay, and the smallest distance below the floor (NaN: none).
  long pair_episodes() const { return pair_episodes_; }
  double longest_pair_episode() const { return longest_pair_episode_; }
  double closest_pair_distance() const { return closest_pair_distance_; }

private:
  HealthLimits limits_;
  VanDerWaals eos_;
  double spacing_;
  double floor_;
  double E0_ = 0.0, E_scale_ = 0.0, E0_plain_ = 0.0;
  double max_drift_ = 0.0, max_drift_plain_ = 0.0;
  double P0x_ = 0.0, P0y_ = 0.0, P_scale_ = 0.0, max_momentum_drift_ = 0.0;
  bool has_E0_ = false, has_P0_ = false;
  // The pairs below the floor at the last check, with the time each went below (a restart
  // starts this afresh, so a bound pair can outlive pair_dwell by up to pair_dwell once).
  std::map<std::pair<std::int64_t, std::int64_t>, double> close_since_;
  long pair_episodes_ = 0;
  double longest_pair_episode_ = 0.0;
  double closest_pair_distance_ = std::numeric_limits<double>::quiet_NaN();
};

} // namespace vdw
