// The ranks' side of a run over MPI (mpi_run.hpp): the scene partitioned, each rank's integrator,
// and the collective calls rank 0 makes of it. Every member except serve() is called on rank 0,
// which broadcasts the call; serve() makes the same calls on the other ranks until stop().
#pragma once

#include "mpi/distributed_rhs.hpp"
#include "vdwsph/case.hpp"
#include "vdwsph/integrators/integrator.hpp"

#include <mpi.h>

#include <memory>
#include <span>
#include <vector>

namespace vdw::mpi {

class Session {
public:
  Session(MPI_Comm comm, const Case &c);

  // The scene from the whole initial state (rank 0's arguments), partitioned by bisection.
  void create(std::span<const double> mass, std::span<const double> y0);
  void advance(double t_out);
  // The whole state in global id order (rank 0; valid until the next call).
  std::span<const double> state();
  IntegratorCheckpoint checkpoint();
  // Repartitions from the checkpoint's positions, then restores each rank's share.
  void restore(const IntegratorCheckpoint &c);
  void stop();
  void serve();

  TimeIntegrator &local() const { return *integ_; }
  const DistributedRhs &rhs() const { return *rhs_; }

  // Every rank's entries of a state-shaped vector of `blocks` blocks gathered to rank 0 in global
  // id order, and rank 0's whole vector scattered to the ranks' shares.
  std::vector<double> gather(std::span<const double> local, std::ptrdiff_t blocks) const;
  std::vector<double> share(std::span<const double> whole, std::ptrdiff_t blocks) const;

private:
  enum class Command : int { create, advance, state, checkpoint, restore, stop };
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  const Case &c_;
  std::vector<double> mass_;
  std::unique_ptr<DistributedRhs> rhs_;
  std::unique_ptr<TimeIntegrator> integ_;
  std::vector<double> state_;

  void broadcast(Command cmd, double t = 0.0);
  void setup(const std::vector<double> &y, double t0);
  void do_create(std::span<const double> mass, std::span<const double> y0);
  void do_advance(double t_out);
  void do_state();
  IntegratorCheckpoint do_checkpoint();
  void do_restore(const IntegratorCheckpoint *c);
};

} // namespace vdw::mpi
