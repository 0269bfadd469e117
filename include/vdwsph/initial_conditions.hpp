// The paper's initial state (Sec. IV): a square of nx x ny particles of equal mass on a square
// lattice of spacing Δx, centred in the box, at rest, at a uniform temperature T0. An optional
// uniform jitter of the lattice (fraction of Δx) tests sensitivity to particle disorder.
#pragma once

#include "vdwsph/case.hpp"
#include "vdwsph/state.hpp"

#include <vector>

namespace vdw {

struct InitialState {
  std::vector<double> mass;
  std::vector<double> y; // the ODE state, layout StateLayout{n, model.energy}; u is filled later
};

// Positions and masses; velocities zero. The energy block, if any, is left zero: call
// SphRhs::set_uniform_temperature(y, T0) to fill it from the densities.
InitialState square_lattice(const Case &c);

} // namespace vdw
