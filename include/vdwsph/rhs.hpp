// The SPH right-hand side y' = f(t, y) of one scene (paper Eqs. 10-15 and 23-24): neighbors ->
// density and ADKE -> equation of state -> gradients and Korteweg tensor -> forces and heating.
// f is a pure function of (t, y): densities, h, H and every derived field are recomputed from y,
// bitwise the same whatever the thread count, the neighbor skin or the list's reuse.
//
// The computation is the library's private engine (src/engine/rhs_engine.hpp: SIMD lanes, lists,
// a wavefront over chunks of rows), built with its own -march; this header holds none of its
// types, so a program that includes it sees the same SphRhs whatever its own compiler flags.
#pragma once

#include "vdwsph/derived_fields.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/neighbors.hpp"
#include "vdwsph/ode_rhs.hpp"
#include "vdwsph/state.hpp"

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

namespace vdw {

// A state the physics cannot evaluate (density at or beyond close packing, non-finite values).
class PhysicsFault : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

class RhsEngine; // src/engine/rhs_engine.hpp
class SphRhs;
RhsEngine &engine_of(SphRhs &rhs);
const RhsEngine &engine_of(const SphRhs &rhs);

class SphRhs final : public OdeRhs {
public:
  SphRhs(Model model, std::vector<double> mass);
  SphRhs(SphRhs &&) noexcept;
  SphRhs &operator=(SphRhs &&) noexcept;
  ~SphRhs() override;

  const Model &model() const;
  const StateLayout &layout() const override;
  std::span<const double> mass() const;

  // ydot = f(t, y). Both buffers have layout().size() entries. Throws PhysicsFault (naming the
  // smallest state index) for a state the physics cannot evaluate; ydot is then undefined.
  void evaluate(double t, const double *y, double *ydot) override;

  // Up to the gradients and the Korteweg tensor only: fills fields() for output and analysis.
  void update_fields(const double *y);

  // U_i = U(rho^H_i, T0) so that the initial temperature is exactly T0 (needs the positions in y).
  void set_uniform_temperature(double *y, double T0);

  // Fields of the last evaluation, in state order.
  const DerivedFields &fields() const;
  // Pairs of the last evaluation in state order with r_ij < (R_i + R_j)/2, geometry included (as
  // build_neighbor_list gives them): for tests and analysis, assembled on request.
  const NeighborList &neighbors() const;
  std::int64_t evaluations() const;

  // The candidate list is reused between calls while it still holds every pair (a Verlet list).
  // Its skin s (a length, >= 0; default 0.1 h0) and whether it is rebuilt at every call regardless
  // (a fresh list per call, for tests and benchmarks). Neither changes f.
  void set_neighbor_skin(double skin);
  double neighbor_skin() const;
  void set_rebuild_every_call(bool on);
  // Candidate-list builds so far: all of them, those forced because a particle moved too far
  // (or set_rebuild_every_call, or the first call), and those because the supports grew.
  struct ListBuilds {
    std::int64_t total = 0, moved = 0, grown = 0;
  };
  const ListBuilds &neighbor_list_builds() const;
  std::int64_t neighbor_builds() const;
  // Ordered pairs (i, j), i != j, of the last evaluation with r_ij < max(h_ij, H_ij) (with only the
  // short range on: r_ij < h_ij): the pair interactions of one RHS (docs/performance.md).
  std::int64_t interacting_pairs() const;

private:
  std::unique_ptr<RhsEngine> engine_;
  friend RhsEngine &engine_of(SphRhs &rhs);
  friend const RhsEngine &engine_of(const SphRhs &rhs);
};

} // namespace vdw
