// The limits of the run health check (health.hpp lists the checks; docs/stability.md justifies
// each limit). A case carries them (Case::health); pair_floor and pair_dwell are case-file keys.
#pragma once

namespace vdw {

struct HealthLimits {
  bool enabled = true;
  double energy_drift = 0.01; // largest |E - E0| / E_scale (health.hpp, check 5)
  // Largest |P - P0| / P_scale: 1e7 times the round-off measured on the default drop (1e-16),
  // far below what a force that is not antisymmetric gives (a relative error of the force sum).
  double momentum_drift = 1e-9;
  bool check_energy = true; // false: the model does not conserve E (terms.energy = false)
  // Smallest pair distance (check 4), as a fraction of the lattice spacing; 0: not checked.
  double pair_floor = 0.1;
  // Simulated time a pair must stay below the floor before check 4 fails; 0: at once. Close
  // pairs that part again (a head-on meeting, a vapor particle passing through another) are
  // transient; a bound pair stays (docs/pairing.md, "Pairs that part again").
  double pair_dwell = 0.0;
};

} // namespace vdw
