// Which MPI rank owns which particle: recursive coordinate bisection (RCB) of the periodic box.
// Built the same on every rank from the same positions (it is deterministic: ties go by particle
// id), so that no rank has to be told the others' particles.
#pragma once

#include "vdwsph/box.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace vdw::mpi {

struct Partition {
  int ranks = 1;
  std::vector<int> owner;                       // rank of each particle, by global id
  std::vector<std::vector<std::int64_t>> owned; // each rank's particles, ascending global id
  std::vector<std::array<double, 2>> center;    // the centre of each rank's bisection cell
};

// Bisects [0, L)^2 into `ranks` cells: each cut goes across the longer side of its cell, where the
// weights (one per particle, > 0; pairs per particle, or 1) left of it make the share of the ranks
// on that side. Positions may be unwrapped (the state's continuous trajectories): they are wrapped.
Partition bisect(const PeriodicBox &box, std::span<const double> x, std::span<const double> y,
                 std::span<const double> weight, int ranks);

// The bisection's weights of a scene: 1 + each particle's partners within H0 (the range of the
// cohesion and Korteweg sums that dominate an RHS), so that a rank owning vapor, with few partners
// a particle, gets more particles than one owning liquid. The same on every rank.
std::vector<double> pair_weights(const PeriodicBox &box, std::span<const double> x,
                                 std::span<const double> y, double H0);

} // namespace vdw::mpi
