// The engine behind vdw::SphRhs (include/vdwsph/rhs.hpp): the SPH right-hand side y' = f(t, y)
// of one scene (paper Eqs. 10-15 and 23-24). Private to the library (src/engine/): it is built with
// the engine's -march (cmake/arch.cmake), and its SIMD types must not reach an installed header.
//
// One evaluation, top to bottom (RhsEngine::evaluate; each phase a member function, and where
// the phase is a sum of terms, the term list it folds: term_list.hpp):
//   1. neighbors         update_lists: candidate lists (cell grid, particles sorted in cell
//                        order), rebuilt only when they may miss a pair (see below)
//   2. density, ADKE     smoothing_lengths: pilot sum (h_p) -> g -> lambda_i -> h_i, H_i
//                        (Eqs. 10, 23, 24); density_sums (DensityTerms): rho_i (h_ij), rho^H_i
//                        (H_ij) (Eq. 10)
//   3. EOS               equation_of_state: T from (rho^H, U), p_rep from (rho, T) (Eqs. 7, 8)
//   4. gradients, K      gradient_sums (GradientTerms): grad v, div v, grad T (h); grad rho^H,
//                        lap rho^H (H) (Eqs. 14, 15, 18); stress_and_korteweg_tensors
//                        (TensorTerms): T', K (Eqs. 4, 6, 16)
//   5. forces, heating   forces_and_heating (ForceTerms): stress divergence and work, conduction
//                        (h); cohesion, Korteweg stress (H) (Eqs. 11, 12)
// The deviations from the printed equations are in docs/deviations.md.
// f is a pure function of (t, y): densities, h, H and every derived field are recomputed from y.
// Terms switched off by the Model are skipped in every phase.
//
// What is reused between calls is the candidate list, with a skin s (Verlet list): built at
// positions x^b with list radii R^l_i = max(h_p, R_i) + s (R_i = max(h_i, H_i), the support), it
// holds every pair (i, j) with |x^b_i - x^b_j| < (R^l_i + R^l_j)/2. By the triangle inequality it
// still holds every pair with r_ij < (R_i + R_j)/2 now as long as R_i + 2 |x_i - x^b_i| <= R^l_i
// for every i (R_i the current support); this is checked at every call, with h_p on the pilot
// sub-list (radii h_p + s; h_p the pilot's smoothing length, Model::pilot_h(), h0 by default)
// before the pilot sum and with the adaptive R_i once they are known, and the list is rebuilt when
// it fails (re-sorted into cells after a displacement failure). Each row is sorted by the partner's
// index in the state and the density sweep tests the exact cutoffs with the current positions, so
// each sum runs over the same pairs in the same order whatever the list, the skin or the internal
// particle order: f with a reused list is bitwise f with a fresh one
// (tests/test_rhs_neighbor_reuse.cpp).
//
// Phases 2-5 after the supports run as a wavefront over chunks of rows (wavefront.hpp,
// run_wavefront, run_stage): a chunk's
// gradients follow its density as soon as its partners' densities are known, its forces as soon as
// their gradients are, so that its slots of the list are read again from cache. Each row is still
// summed whole, in list order, by one thread: f is bitwise that of whole sweeps one after another.
//
// The sweeps run in SIMD lanes, one particle row per lane (lane_pairs.hpp): the result is bitwise
// that of a scalar loop. The density sweep stores each candidate pair's kernel weight (dW/dr)/r,
// zero where the pair is out of range; the gradient and force sweeps read it instead of
// recomputing distances, square roots and kernels. Where H_ij != h_ij each stage sweeps two lists:
// the short-range sums (rho, grad v, grad T, the stress and conduction) a short list with radii
// R^s_i = max(h_p, h_i) + s, the long-range ones (rho^H, the Korteweg gradients, cohesion and the
// Korteweg stress) the full list. Rows are sorted alike and each sum keeps its own accumulator,
// so the split changes no bit; it runs the short terms' algebra over the short list's slots only
// (about a third of the full list's in the paper's setting) instead of over every slot with a
// zero weight. The short list is checked like the full one, with h_i for R_i.
#pragma once

#include "engine/candidate_lists.hpp"
#include "engine/lane_pairs.hpp"
#include "engine/wavefront.hpp"
#include "vdwsph/derived_fields.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/neighbors.hpp"
#include "vdwsph/rhs.hpp"
#include "vdwsph/state.hpp"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace vdw {

// The per-particle records of the sweeps (RhsEngine: particle_record_ and the others): each
// field's offset, and the stride. The sweeps read them in quads of four consecutive fields
// (simd.hpp: gather_quad), so a partner's fields are one to three loads.
struct ParticleRecord {
  enum : std::size_t { x, y, R, h, stride };
};
// The gradient and force records' layouts are those of their terms (term_list.hpp, GradientLayout
// and ForceLayout).

class RhsEngine {
public:
  RhsEngine(Model model, std::vector<double> mass);

  // The members of SphRhs, which forwards to them (rhs.hpp says what each does).
  const Model &model() const { return model_; }
  const StateLayout &layout() const { return layout_; }
  std::span<const double> mass() const { return mass_; }
  void evaluate(double t, const double *y, double *ydot);
  void update_fields(const double *y);
  void set_uniform_temperature(double *y, double T0);
  const DerivedFields &fields() const;
  const NeighborList &neighbors() const;
  std::int64_t evaluations() const { return evaluations_; }
  void set_neighbor_skin(double skin);
  double neighbor_skin() const { return skin_; }
  void set_rebuild_every_call(bool on) { rebuild_every_call_ = on; }
  using ListBuilds = SphRhs::ListBuilds;
  const ListBuilds &neighbor_list_builds() const { return builds_; }
  std::int64_t neighbor_builds() const { return builds_.total; }
  std::int64_t interacting_pairs() const;

  // Profiling entry points (bench/): the phases of one evaluate(), in order. run_phase(p, y, ydot)
  // redoes phase p alone, reading what the earlier phases left; call it after evaluate() of the
  // same y, and it recomputes exactly what evaluate() computed (the results do not change).
  //   neighbors  one rebuild of the candidate list: sort into cells, grid, list
  //   density    positions into cell order, list check, pilot density, bandwidth factors, rho
  //              and rho^H sums, equation of state, the gradient sweep's records
  //   gradients  grad v, grad T, grad rho^H, lap rho^H, viscous and Korteweg tensors, the force
  //              sweep's records
  //   forces     accelerations and heating (ydot)
  // Each runs its sweep over the whole list, so the three together do what one evaluate() does in
  // its wavefront, and give the same bits (tests/test_wavefront.cpp).
  enum class Phase { neighbors, density, gradients, forces };
  void run_phase(Phase phase, const double *y, double *ydot);
  // The sweep of run_phase(p) (p not neighbors) on the wavefront's chunks [first, last) only
  // (chunk_plan()), without the work before it (load, list check, pilot sum); the fields it writes
  // for those rows get the values run_phase gives them. For timing a sweep whose slots and partner
  // records stay in cache against the whole sweep (bench/cache_penalty.cpp). Call it after
  // run_phase(density) of the state, and the forces after a gradients phase on every chunk.
  void run_phase_on_chunks(Phase phase, std::size_t first, std::size_t last, double *ydot);
  // The chunks of the sweeps' wavefront at the last list build (wavefront.hpp): for tests and
  // benchmarks (whether the stages interleave, the window).
  const ChunkPlan &chunk_plan() const { return chunks_; }

private:
  Model model_;
  StateLayout layout_;
  std::vector<double> mass_;

  // Everything below is in internal order: particle k is particle order_[k] of the state, the
  // order of the cells at the last sort, so that the partners of a particle are close in memory.
  std::vector<std::int32_t> order_, rank_;      // internal -> state, state -> internal
  std::vector<double> x_, y_, vx_, vy_, u_, m_; // u_ empty for an isothermal scene
  DerivedFields work_;
  // What the density, gradient and force sweeps read of a partner, packed per particle once per
  // call so that its fields are two or three 32-byte loads (simd.hpp: gather_quad); the force
  // sweep's operands S/rho^2, K/(rho^H)^2 and q/rho^2 = -kappa grad T/rho^2 (stress_force.hpp,
  // heat_conduction.hpp) are computed once per particle rather than per pair:
  //   ParticleRecord  x, y, R, h                   (load_state, pilot_density)
  //   gradient record x, y, then the gradient terms' fields (GradientLayout of GradientTerms,
  //                   term_list.hpp): m/rho^H, rho^H | vx, vy, rho, T
  //   force record    x, y, vx, vy, then each force term's fields (ForceLayout of ForceTerms,
  //                   term_list.hpp): S_xx, S_xy, S_yy | q_x, q_y | K_xx, K_xy, K_yy
  // The later sweeps take the positions from their own records, so each step reads one record per
  // partner fewer. The mass is in none of them: it is a constant when all masses are equal (the
  // usual case, uniform_mass_), else gathered from m_; H is gathered from the fields only where
  // 1/H_ij is not a multiple of 1/h_ij (long_over_short_ = 0).
  AlignedVector<double> particle_record_, gradient_record_, force_record_; // aligned.hpp
  bool uniform_mass_ = true;         // every mass equal to mass_[0], bitwise
  double long_over_short_ = 0.0;     // 1/H_ij = this / h_ij exactly: 0.5 (H0 = 2 h0), 1, else 0
  bool supports_are_h0_ = false;     // no ADKE and R_k = h0 for every k at every call
  double pilot_h_ = 0.0;             // the pilot sum's smoothing length (h0 without ADKE)
  bool fixed_radii_written_ = false; // no ADKE, and h, H, R and the records' R, h are written
  std::vector<double> support_;      // R_k = max(h_k, H_k) (h_k without the long range)
  CellGrid grid_;
  // short_list_: the pairs of list_ within the short radii R^s (the pilot sum's, and with
  // split_ranges_ those of the short-range sums); list_ those within R^l.
  CandidateList list_, short_list_;
  ChunkPlan chunks_; // list_'s rows in chunks, with their partner ranges
  CandidateScratch list_scratch_;
  LaneList list_lanes_, short_lanes_; // the two lists laid out for the lanes (lane_pairs.hpp)
  // R^l_k, R^s_k and h0 + s (build_list). The displacement check runs with h0 + s, so that a
  // particle that moved more than s/2 re-sorts the cells whatever its h.
  std::vector<double> list_radius_, short_radius_, pilot_radius_;
  // H_ij != h_ij (the long range on, H0 != h0): the short-range sums (h_ij) sweep short_list_ and
  // the long-range ones (H_ij) list_, each storing its own weight, so that the short terms'
  // algebra runs only over short_list_'s slots, a quarter of list_'s in the paper's setting.
  // Otherwise one sweep per stage over list_ does both, with one weight.
  bool split_ranges_ = false;
  // The force sweep's short-range rates, per particle, kept for the long-range sweep that adds
  // its own to them (split_ranges_): rate r (a_x, a_y, dU/dt) of force term k at 3 k + r, each
  // term's apart (empty where the term does not add to it).
  std::vector<std::vector<double>> short_rates_;
  std::vector<double> x_build_, y_build_; // the positions of the build
  bool list_valid_ = false, rebuild_every_call_ = false;
  // The last phase whose internal fields are computed for the current order (run_phase checks
  // it): neighbors when none is.
  Phase computed_ = Phase::neighbors;
  double skin_ = 0.0;
  ListBuilds builds_;
  std::int64_t evaluations_ = 0;
  // State order: scratch of the bandwidth factors (summed in state order), the last supports
  // R_k and smoothing lengths h_k.
  std::vector<double> state_a_, state_b_, support_state_, h_state_;

  // Assembled on request from the internal fields (fields(), neighbors()).
  mutable DerivedFields fields_;
  mutable NeighborList pairs_;
  mutable bool fields_stale_ = true, pairs_stale_ = true;

  void sort_into_cells(const ConstStateView &s);
  void build_list();
  void load_state(const ConstStateView &s);
  bool list_holds(const std::vector<double> &support, const std::vector<double> &list_radius,
                  const std::vector<double> *support2 = nullptr,
                  const std::vector<double> *radius2 = nullptr);
  // Both lists hold every pair within the current supports (after the pilot sum).
  bool lists_hold_supports();
  // The phases of one evaluation, in order (rhs_engine.cpp: evaluate).
  //   1. neighbors: positions loaded, the lists checked, rebuilt where they may miss a pair.
  //      Returns whether the lists held at the current positions without a rebuild.
  bool update_lists(const ConstStateView &s);
  //   2a. density and ADKE: pilot density, lambda, h, H and the supports (Eqs. 10, 23, 24), and
  //       the lists rebuilt if the supports grew past them (held: update_lists's answer).
  void smoothing_lengths(bool held);
  template <class Kernel> void pilot_density(Kernel);
  //   2b-5, per chunk of rows in a wavefront (run_wavefront, run_stage):
  //   2b. density: rho (h_ij) and rho^H (H_ij), each pair's kernel weight stored (Eq. 10)
  template <class Kernel> void density_sums(Kernel, RowRange chunk);
  //   3.  EOS: T and p_rep (Eqs. 7, 8); returns the smallest state index it cannot take (or N)
  std::ptrdiff_t equation_of_state(RowRange chunk);
  void gradient_records(RowRange chunk);
  //   4.  gradients and Korteweg tensor: grad v, grad T (Eq. 14), grad rho^H, lap rho^H (Eqs. 14,
  //       18), then the stress T' (Eq. 4) and the Korteweg tensor K (Eqs. 6, 16)
  template <class Kernel> void gradient_sums(Kernel, RowRange chunk);
  template <class Terms, class All> void gradient_sweeps(RowRange chunk, All all);
  void stress_and_korteweg_tensors(RowRange chunk);
  //   5.  forces and heating: dv/dt, dU/dt (Eqs. 11, 12), into d
  template <class Kernel> void forces_and_heating(StateView &d, Kernel, RowRange chunk);
  // The force stage of a term list (term_list.hpp), and its records.
  template <class Terms, class All> void force_sweeps(StateView &d, RowRange chunk, All all);
  template <class Terms> void force_records(RowRange chunk);
  // Phases first ... last of 2b-5 over every chunk (density, gradients or forces), in one OpenMP
  // region; a state the EOS cannot take is reported after it unless check_eos is false.
  void run_wavefront(Phase first, Phase last, StateView *d, bool check_eos = true);
  // One phase on one chunk (least: the first state index whose equation of state failed).
  void run_stage(Phase phase, RowRange rows, StateView *d, std::atomic<std::ptrdiff_t> &least);
  // The wavefront's stage index of a phase: density 0, gradients 1, forces 2.
  static constexpr std::size_t stage_of(Phase p) { return static_cast<std::size_t>(p) - 1; }
  [[noreturn]] void eos_fault(std::ptrdiff_t state_index) const;
};

// The engine of an SphRhs, for the profiling entry points (bench/, tests/).
RhsEngine &engine_of(SphRhs &rhs);
const RhsEngine &engine_of(const SphRhs &rhs);

} // namespace vdw
