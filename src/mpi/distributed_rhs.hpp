// One rank's share of the right-hand side of a scene decomposed over MPI ranks (docs/mpi.md).
//
// The rank's ODE state holds the particles it owns (Partition), in ascending global id, in the
// usual block layout. evaluate() exchanges a deep halo, once per call: every particle within
// W = 3 R_max + h_p of the rank's owned particles (periodic distance), R_max bounding every
// support max(h_i, H_i) and h_p the pilot sum's smoothing length. The rank then runs the ordinary
// serial SphRhs on owned + halo particles ordered by global id, and keeps the owned rows. Those are
// bitwise the serial ones: the engine sums each row over its partners in state order, and a row's
// dependencies (force <- gradients <- density <- h <- pilot density) reach at most 3 supports and
// one pilot radius. Halo rows near the halo's edge are wrong and discarded; so that their wrong
// (larger) supports cannot reach into the rows that matter, the local scene caps lambda at a bound
// of the true global maximum (checked after each call, and the call redone with a higher cap when
// an owned lambda reaches it).
//
// ADKE's global geometric mean (adke.reference_density = 0, Eq. 24) is not the local scene's:
// during the local evaluation the pilot sum's reduction (AdaptiveKernel::ScopedGeometricMean)
// gathers every rank's owned log pilot densities to rank 0, sums them in global id order as the
// serial engine does, and broadcasts log g.
#pragma once

#include "mpi/partition.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/ode_rhs.hpp"
#include "vdwsph/rhs.hpp"
#include "vdwsph/terms/density.hpp"

#include <mpi.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace vdw::mpi {

class DistributedRhs final : public OdeRhs {
public:
  // Collective: every rank of comm, each with the whole scene's masses and the same partition.
  DistributedRhs(MPI_Comm comm, Model model, std::vector<double> mass, Partition partition);

  const StateLayout &layout() const override { return layout_; }
  // Collective. Throws PhysicsFault on every rank when the physics fails on any (the message is
  // the first failing rank's, with the particle's global id).
  void evaluate(double t, const double *y, double *ydot) override;

  const Partition &partition() const { return part_; }
  const std::vector<std::int64_t> &owned() const {
    return part_.owned[static_cast<std::size_t>(rank_)];
  }

  // What the calls so far cost this rank.
  struct Traffic {
    std::int64_t evaluations = 0;  // evaluate() calls
    std::int64_t local_builds = 0; // local SphRhs made anew (halo set or lambda cap changed)
    std::int64_t redone = 0;       // calls redone with a higher lambda cap
    std::int64_t halo = 0;         // halo particles of the last call
    double bytes_sent = 0.0;       // halo payload sent, all calls
    double halo_sum = 0.0, owned_sum = 0.0; // sums over calls, for the mean redundant fraction
    double exchange_seconds = 0.0;          // in the halo exchange and the local scene's assembly
    double local_seconds = 0.0;             // in the local scene's evaluation
    double reduce_seconds = 0.0; // in the closing reduction (waiting for the slowest rank)
  };
  const Traffic &traffic() const { return traffic_; }
  double lambda_cap() const { return cap_; }

private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  Model model_;
  std::vector<double> mass_; // global
  Partition part_;
  StateLayout layout_;
  double cap_real_ = 0.0, cap_ = 0.0, local_cap_ = -1.0;
  std::vector<std::int64_t> local_ids_; // the local scene's particles, ascending global id
  std::vector<std::size_t> owned_at_;   // each owned row's index in the local scene
  std::unique_ptr<SphRhs> local_;
  std::vector<double> y_local_, ydot_local_;
  Traffic traffic_;
  // The owned rows sent to each rank at the last call (indices into the owned block), and the
  // halo width they were chosen for; the skin beyond W, in units of h0.
  std::vector<std::vector<std::size_t>> sent_;
  double sent_width_ = -1.0;
  static constexpr double halo_skin = 0.25;

  AdaptiveKernel::GeometricMean mean_; // set with Eq. 24's global mean

  double halo_width() const;
  double global_log_mean(std::span<const double> log_pilot) const;
  std::int64_t first_nonfinite_position(const double *y) const;
  void gather_local_state(const double *y, double width);
};

} // namespace vdw::mpi
