// The SPH right-hand side y' = f(t, y) of one scene (paper Eqs. 10-15 and 23-24).
//
// One evaluation, top to bottom:
//   1. neighbors      pilot pairs within h0 (cell grid)
//   2. density        pilot sum -> geometric mean -> lambda_i -> h_i, H_i -> pairs within H_ij
//                     -> rho_i (h_ij) and rho^H_i (H_ij)
//   3. per particle   EOS: T from (rho^H, U), p_rep from (rho, T)
//   4. gradients      grad v, div v, grad T (h); grad rho^H, lap rho^H (H) -> T', Korteweg tensor
//   5. forces/heating stress divergence and work, conduction (h); cohesion, Korteweg (H)
// f is a pure function of (t, y): everything in DerivedFields is recomputed from y, nothing is
// carried between calls. Terms switched off by the Model are skipped in every phase.
#pragma once

#include "vdwsph/derived_fields.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/neighbors.hpp"
#include "vdwsph/state.hpp"

#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

namespace vdw {

// A state the physics cannot evaluate (density at or beyond close packing, non-finite values).
class PhysicsFault : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

class SphRhs {
public:
  SphRhs(Model model, std::vector<double> mass);

  const Model& model() const { return model_; }
  const StateLayout& layout() const { return layout_; }
  std::span<const double> mass() const { return mass_; }

  // ydot = f(t, y). Both buffers have layout().size() entries.
  void evaluate(double t, const double* y, double* ydot);

  // Phases 1-4 only: fills fields() for output and analysis.
  void update_fields(const double* y);

  // U_i = U(rho^H_i, T0) so that the initial temperature is exactly T0 (needs the positions in y).
  void set_uniform_temperature(double* y, double T0);

  const DerivedFields& fields() const { return fields_; }
  const NeighborList& neighbors() const { return pairs_; }
  std::int64_t evaluations() const { return evaluations_; }

private:
  Model model_;
  StateLayout layout_;
  std::vector<double> mass_;
  DerivedFields fields_;
  CellGrid grid_;
  NeighborList pilot_pairs_, pairs_;
  std::vector<double> radius_, x_wrapped_, y_wrapped_;
  std::int64_t evaluations_ = 0;

  void find_neighbors_and_density(const ConstStateView& s);
  void evaluate_eos(const ConstStateView& s);
  void evaluate_gradients(const ConstStateView& s);
  void evaluate_forces(const ConstStateView& s, StateView& d) const;
};

} // namespace vdw
