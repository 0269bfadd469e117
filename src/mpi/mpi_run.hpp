// `vdwsph run` over MPI ranks (-DVDWSPH_MPI=ON; docs/mpi.md). Rank 0 runs run_case / resume_case
// as the serial program does, outputs included, through a TimeIntegrator whose every call it
// broadcasts to the other ranks; those serve the calls: each steps its own share of the state
// (DistributedRhs, vectors N_VMake_MPIPlusX over it) in the same SUNDIALS or Verlet-PC integrator.
// The state comes to rank 0, in global id order, whenever the run asks for it (snapshots,
// diagnostics, checkpoints), so those files are the serial program's whatever the rank count; a
// checkpoint carries the whole state and restarts on any rank count (repartitioned from it).
#pragma once

#include "vdwsph/case.hpp"

#include <functional>

namespace vdw::mpi {

// MPI_Init and MPI_Finalize around main. On ranks other than 0 it silences std::cout and std::cerr,
// so that a message (a case error every rank finds) is printed once.
class Environment {
public:
  Environment(int *argc, char ***argv);
  ~Environment();
  Environment(const Environment &) = delete;
  Environment &operator=(const Environment &) = delete;
};

int world_rank();
int world_size();

// Runs `body` (which runs c through run_case or resume_case) on rank 0 with every rank stepping
// the scene; on the other ranks serves until rank 0 is done. Returns body's result on rank 0, 0
// elsewhere.
int run_distributed(const Case &c, const std::function<int()> &body);

} // namespace vdw::mpi
