#include "engine/rhs_engine.hpp"

// The stages' bodies, one file per phase group (density, gradients and tensors, forces):
#include "engine/density_stage.hpp"
#include "engine/force_stage.hpp"
#include "engine/gradient_stage.hpp"
#include "engine/stage_support.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>

namespace vdw {

namespace {

[[noreturn]] void fault(std::size_t i, const char *quantity, double value, const char *allowed) {
  std::ostringstream msg;
  msg << "particle " << i << ": " << quantity << " = " << value << " (" << allowed << ")";
  throw PhysicsFault(msg.str());
}

// Margin of the list check against the rounding of the distances it bounds (relative ~1e-16 of
// lengths up to L): a pair can only be missed by an error 1e4 times larger than that rounding.
constexpr double check_margin = 1e-12;

} // namespace

RhsEngine::RhsEngine(Model model, std::vector<double> mass)
    : model_(std::move(model)), layout_{static_cast<std::ptrdiff_t>(mass.size()), model_.energy},
      mass_(std::move(mass)) {
  const std::size_t n = mass_.size();
  if (n > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw std::invalid_argument("SphRhs: " + std::to_string(n) + " particles; at most 2^31 - 1");
  skin_ = 0.1 * model_.h0;
  uniform_mass_ = std::all_of(mass_.begin(), mass_.end(), [&](double m) { return m == mass_[0]; });
  // H_i = lambda_i H0 = 2 (lambda_i h0) = 2 h_i exactly when H0 = 2 h0 (the paper's choice):
  // scaling by 2 is exact, so 1/H_ij = (1/h_ij)/2 bitwise and the pair loops save a division.
  // With H0 = h0 the two ranges are the same: 1/H_ij = 1/h_ij, and rho^H = rho bitwise.
  // With a fixed long range under ADKE (H_i = H0, h_i = lambda_i h0) neither holds.
  long_over_short_ = model_.adke.enabled && !model_.long_range_adapts() ? 0.0
                     : model_.H0 == 2.0 * model_.h0                     ? 0.5
                     : model_.H0 == model_.h0                           ? 1.0
                                                                        : 0.0;
  pilot_h_ = model_.adke.enabled ? model_.pilot_h() : model_.h0;
  supports_are_h0_ = !model_.adke.enabled && (!model_.needs_long_range() || model_.H0 <= model_.h0);
  split_ranges_ = model_.needs_long_range() && long_over_short_ != 1.0;
  work_.resize(n);
  fields_.resize(n);
  order_.resize(n);
  rank_.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    order_[k] = rank_[k] = static_cast<std::int32_t>(k);
  for (auto *v : {&x_, &y_, &vx_, &vy_, &m_, &support_, &list_radius_, &short_radius_,
                  &pilot_radius_, &x_build_, &y_build_, &state_a_, &state_b_})
    v->assign(n, 0.0);
  // Rate r (ax, ay, du) of the short-range term k, kept where it adds to it.
  short_rates_.resize(3 * ForceTerms::size);
  ForceTerms::each([&](auto k) {
    using Term = ForceTerms::at<k>;
    const bool kept =
        split_ranges_ && Term::range == Range::h && (!Term::optional || Term::on(model_));
    short_rates_[3 * k + 0].assign(kept && Term::adds.ax ? n : 0, 0.0);
    short_rates_[3 * k + 1].assign(kept && Term::adds.ay ? n : 0, 0.0);
    short_rates_[3 * k + 2].assign(kept && Term::adds.du ? n : 0, 0.0);
  });
  u_.assign(model_.energy ? n : 0, 0.0);
  particle_record_.assign(n * ParticleRecord::stride, 0.0);
  gradient_record_.assign(n * GradientLayout<GradientTerms>::stride, 0.0);
  force_record_.assign(n * (optional_force_terms_on(model_)
                                ? ForceLayout<ForceTerms>::stride
                                : ForceLayout<required_terms<ForceTerms>>::stride),
                       0.0);
  support_state_.assign(n, model_.h0);
  h_state_.assign(n, model_.h0);
}

void RhsEngine::set_neighbor_skin(double skin) {
  if (!(skin >= 0.0) || !std::isfinite(skin))
    throw std::invalid_argument("SphRhs: neighbor skin must be finite and >= 0, got " +
                                std::to_string(skin));
  skin_ = skin;
  list_valid_ = false;
}

// The state keeps continuous (unwrapped) trajectories; the pair loops work on positions wrapped
// into the box, gathered into internal order with the velocities and energies.
void RhsEngine::load_state(const ConstStateView &s) {
  const auto n = static_cast<std::ptrdiff_t>(mass_.size());
  const bool energy = model_.energy;
  const PeriodicBox &box = model_.box;
  // lane_count particles at a time (ParticleBlock); the state is read in internal order.
  const std::ptrdiff_t bad = min_over_blocks(mass_.size(), n, [&](auto b) VDWSPH_INLINE {
    using V = typename decltype(b)::V;
    constexpr std::size_t w = b.width;
    auto from = [&](const auto &v) VDWSPH_INLINE {
      if constexpr (w == 1)
        return v[static_cast<Eigen::Index>(order_[b.i])];
      else
        return Lanes([&](auto l) { return v[static_cast<Eigen::Index>(order_[b.i + l])]; });
    };
    const V x = from(s.x), y = from(s.y);
    V xw, yw;
    bool finite;
    if constexpr (w == 1) {
      finite = std::isfinite(x) && std::isfinite(y);
      xw = box.wrap(x), yw = box.wrap(y);
    } else {
      finite = all_of(stdx::isfinite(x) && stdx::isfinite(y));
      // PeriodicBox::wrap is the identity inside the box: lane by lane only when one is outside.
      xw = x, yw = y;
      if (!all_of(x >= 0.0 && x < box.L && y >= 0.0 && y < box.L))
        for (std::size_t l = 0; l < w; ++l)
          xw[l] = box.wrap(x[l]), yw[l] = box.wrap(y[l]);
    }
    b.put(x_, xw);
    b.put(y_, yw);
    b.put(vx_, from(s.vx));
    b.put(vy_, from(s.vy));
    if (energy)
      b.put(u_, from(s.u));
    for (std::size_t l = 0; l < w; ++l) {
      double *r = &particle_record_[(b.i + l) * ParticleRecord::stride];
      r[ParticleRecord::x] = x_[b.i + l], r[ParticleRecord::y] = y_[b.i + l];
    }
    std::ptrdiff_t least = n;
    if (!finite)
      for (std::size_t k = b.i; k < b.i + w; ++k) {
        const auto i = static_cast<Eigen::Index>(order_[k]);
        if (!(std::isfinite(s.x[i]) && std::isfinite(s.y[i])))
          least = std::min(least, static_cast<std::ptrdiff_t>(i));
      }
    return least;
  });
  if (bad < n) {
    const auto i = static_cast<Eigen::Index>(bad);
    fault(static_cast<std::size_t>(bad), "position", std::isfinite(s.x[i]) ? s.y[i] : s.x[i],
          "must be finite");
  }
}

// A new internal order: the cells' order at the current positions (CellGrid::members). The
// internal arrays are gathered again from the state; the list is invalid until build_list().
void RhsEngine::sort_into_cells(const ConstStateView &s) {
  const std::size_t n = mass_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    state_a_[i] = std::isfinite(s.x[k]) ? model_.box.wrap(s.x[k]) : 0.0; // load_state reports it
    state_b_[i] = std::isfinite(s.y[k]) ? model_.box.wrap(s.y[k]) : 0.0;
  }
  grid_.build(model_.box, state_a_, state_b_, model_.h0);
  const auto members = grid_.members();
  std::copy(members.begin(), members.end(), order_.begin());
  for (std::size_t k = 0; k < n; ++k) {
    rank_[static_cast<std::size_t>(order_[k])] = static_cast<std::int32_t>(k);
    m_[k] = mass_[static_cast<std::size_t>(order_[k])];
  }
  list_valid_ = false;
  computed_ = Phase::neighbors; // the internal fields are in the old order until recomputed
  load_state(s);
}

// The lists at the current (loaded) positions: list_ with radii R^l = max(h_p, R) + s and
// short_list_ with R^s = max(h_p, h) + s (split_ranges_; else h_p + s, the pilot sum's alone), R
// and h the last known supports and smoothing lengths; capped at L/2, where the minimum image stops
// being unique (R itself never exceeds it: AdaptiveKernel::lambda_cap), so each list always holds
// every pair of its own build.
void RhsEngine::build_list() {
  const std::size_t n = mass_.size();
  list_valid_ = false;
  const double cap = model_.box.max_cutoff();
  parallel_for(static_cast<std::ptrdiff_t>(n), [&](std::ptrdiff_t sk) {
    const auto k = static_cast<std::size_t>(sk);
    const auto i = static_cast<std::size_t>(order_[k]);
    list_radius_[k] = std::min(std::max(pilot_h_, support_state_[i]) + skin_, cap);
    pilot_radius_[k] = std::min(pilot_h_ + skin_, cap);
    short_radius_[k] =
        split_ranges_ ? std::min(std::max(pilot_h_, h_state_[i]) + skin_, cap) : pilot_radius_[k];
  });
  grid_.build(model_.box, x_, y_, model_.h0);
  grid_.set_radii(list_radius_);
  // Rows in state order: visit the particles by state index (rank_ maps it to internal).
  build_candidate_lists(model_.box, grid_, x_, y_, list_radius_, short_radius_, rank_, list_,
                        short_list_, list_scratch_);
  // The weights: the long range's in list_ and the short range's in short_list_ (split_ranges_),
  // or the one range's in list_.
  list_lanes_.assign(list_, true);
  short_lanes_.assign(short_list_, split_ranges_);
  // A chunk's stages read each list's index and weight per entry (of list_, on average).
  const double entry = sizeof(std::int32_t) + sizeof(double);
  const double short_share = split_ranges_
                                 ? static_cast<double>(short_list_.pairs()) /
                                       static_cast<double>(std::max<std::size_t>(list_.pairs(), 1))
                                 : 0.0;
  chunks_.assign(list_, LaneList::sort_window,
                 static_cast<std::size_t>(std::lround(entry * (1.0 + short_share))));
  std::copy(x_.begin(), x_.end(), x_build_.begin());
  std::copy(y_.begin(), y_.end(), y_build_.begin());
  list_valid_ = true;
  ++builds_.total;
}

// True when a list of radii list_radius holds every pair within the supports (support[k], or h0
// when empty): the condition R_k + 2 d_k <= R^l_k of rhs.hpp, with a margin for rounding. With
// radius2, in the same pass (one displacement per particle), also the list of radii radius2 for
// the supports support2.
bool RhsEngine::list_holds(const std::vector<double> &support,
                           const std::vector<double> &list_radius,
                           const std::vector<double> *support2,
                           const std::vector<double> *radius2) {
  const double L = model_.box.L;
  // 1 where every particle of a block keeps its room, 0 where one does not (ParticleBlock).
  return min_over_blocks(mass_.size(), 1, [&](auto b) VDWSPH_INLINE {
           using V = typename decltype(b)::V;
           const V dx = min_image_near(model_.box, b.at(x_) - b.at(x_build_));
           const V dy = min_image_near(model_.box, b.at(y_) - b.at(y_build_));
           const V d2 = dx * dx + dy * dy;
           auto fails_for = [&](const V &R, const V &radius) VDWSPH_INLINE {
             const V room = radius - (R * (1.0 + check_margin) + check_margin * L);
             return room < 0.0 || 4.0 * d2 > room * room;
           };
           auto fails = fails_for(support.empty() ? V(pilot_h_) : b.at(support), b.at(list_radius));
           if (radius2)
             fails = fails || fails_for(b.at(*support2), b.at(*radius2));
           if constexpr (b.width == 1)
             return std::ptrdiff_t{!fails};
           else
             return std::ptrdiff_t{!any_of(fails)};
         }) == 1;
}

// Phase 1, neighbors: the state loaded in internal order and the lists checked against the
// pilot radii h_p + s (a particle that moved more than s/2 since the build fails it), rebuilt
// (re-sorted into cells) where they fail.
bool RhsEngine::update_lists(const ConstStateView &s) {
  if (!list_valid_ || rebuild_every_call_) {
    sort_into_cells(s);
    build_list();
    ++builds_.moved;
    return false;
  }
  load_state(s);
  if (list_holds({}, pilot_radius_)) // and so the short list, whose radii are no smaller
    return true;
  sort_into_cells(s);
  build_list();
  ++builds_.moved;
  return false;
}

// Phase 2a, density and ADKE: the pilot density and the smoothing lengths (Eqs. 10, 23, 24). The
// pilot sum was exact (the lists were checked with h_p); the adaptive supports may have grown past
// the lists. With supports fixed at h0 that check is update_lists's, bit for bit (same radii, same
// margin): it is skipped when that one held.
void RhsEngine::smoothing_lengths(bool held) {
  with_kernel(model_.kernel, [&](auto k) { pilot_density(k); });
  if (!(held && supports_are_h0_) && !lists_hold_supports()) {
    build_list();
    ++builds_.grown;
  }
}

// The short list's check is implied by the long one wherever the list may be reused. With
// R = c h (c = H0/h0 >= 1, case.cpp; rounding is far inside the margin), M = max(h0, h^b), the
// long radius max(h0, c h^b) + s <= c M + s (caps only lower both), and x = s - margin L - 2 d >=
// 0: the long check gives h (1 + margin) <= M + x / c <= M + x, the short one. x >= 0 holds after
// the pilot check (2 d <= s - margin (h0 + L)) and after a build (d = 0) unless s < margin L: only
// a skin of about 0 leaves the short check a window (of width (1 - 1/c) margin L in h) where it
// alone fails. It stays for that case and for a fixed long range (R = max(h, H0): the argument
// needs R = c h); it costs no pass.
bool RhsEngine::lists_hold_supports() {
  return split_ranges_ ? list_holds(support_, list_radius_, &work_.h, &short_radius_)
                       : list_holds(support_, list_radius_);
}

void RhsEngine::eos_fault(std::ptrdiff_t bad) const {
  const auto &f = work_;
  const auto k = static_cast<std::size_t>(rank_[static_cast<std::size_t>(bad)]);
  const auto i = static_cast<std::size_t>(bad);
  if (!(f.rho[k] < model_.eos.rho_max()))
    fault(i, "density", f.rho[k], "must stay below close packing 1/beta");
  fault(i, "temperature", f.T[k], "must be finite");
}

// Phases 2b-5 on one chunk, each after its partners' previous phase (wavefront.hpp). The kernel is
// chosen per chunk (with_kernel), so that each pair loop is compiled for each kernel with the
// formulas inlined. A state the EOS cannot take is only noted in least (nothing may throw inside
// the wavefront's region).
VDWSPH_INLINE inline void RhsEngine::run_stage(Phase phase, RowRange rows, StateView *d,
                                               std::atomic<std::ptrdiff_t> &least) {
  with_kernel(model_.kernel, [&](auto kernel) VDWSPH_INLINE {
    switch (phase) {
    case Phase::neighbors:
      break;
    case Phase::density: {
      density_sums(kernel, rows);
      const std::ptrdiff_t bad = equation_of_state(rows);
      for (std::ptrdiff_t now = least.load(std::memory_order_relaxed);
           bad < now && !least.compare_exchange_weak(now, bad);) {
      }
      if (gradient_sweep_needed(model_))
        gradient_records(rows);
      break;
    }
    case Phase::gradients:
      gradient_sums(kernel, rows);
      stress_and_korteweg_tensors(rows);
      break;
    case Phase::forces:
      forces_and_heating(*d, kernel, rows);
      break;
    }
  });
}

void RhsEngine::run_wavefront(Phase first, Phase last, StateView *d, bool check_eos) {
  const auto n = static_cast<std::ptrdiff_t>(mass_.size());
  std::atomic<std::ptrdiff_t> bad{n};
  chunks_.run(stage_of(first), stage_of(last), [&](std::size_t stage, std::size_t c) VDWSPH_INLINE {
    run_stage(static_cast<Phase>(stage + 1), chunks_.rows_of(c), d, bad);
  });
  if (check_eos && bad.load() < n)
    eos_fault(bad.load());
}

void RhsEngine::update_fields(const double *y) {
  const ConstStateView s(y, layout_);
  fields_stale_ = pairs_stale_ = true;
  smoothing_lengths(update_lists(s));
  run_wavefront(Phase::density, Phase::gradients, nullptr);
  computed_ = Phase::gradients;
}

// One evaluation: the phases in order (rhs_engine.hpp).
void RhsEngine::evaluate(double /*t*/, const double *y, double *ydot) {
  ++evaluations_;
  const ConstStateView s(y, layout_);
  StateView d(ydot, layout_);
  fields_stale_ = pairs_stale_ = true;
  const bool held = update_lists(s); // 1. neighbors
  smoothing_lengths(held);           // 2a. density and ADKE: pilot density, h, H
  d.x = s.vx;                        // dx/dt = v
  d.y = s.vy;
  // 2b. density, 3. EOS, 4. gradients and Korteweg tensor, 5. forces and heating: chunk by chunk.
  run_wavefront(Phase::density, Phase::forces, &d);
  computed_ = Phase::gradients;
}

void RhsEngine::run_phase(Phase phase, const double *y, double *ydot) {
  const ConstStateView s(y, layout_);
  switch (phase) {
  case Phase::neighbors:
    sort_into_cells(s);
    build_list();
    break;
  case Phase::density: {
    if (!list_valid_)
      throw std::logic_error("RhsEngine::run_phase(density): call evaluate() first");
    load_state(s);
    if (!list_holds({}, pilot_radius_))
      throw std::logic_error("RhsEngine::run_phase(density): the list does not hold this state");
    smoothing_lengths(false);
    run_wavefront(Phase::density, Phase::density, nullptr);
    computed_ = Phase::density;
    break;
  }
  case Phase::gradients:
    if (computed_ < Phase::density)
      throw std::logic_error("RhsEngine::run_phase(gradients): run the density phase first");
    run_wavefront(Phase::gradients, Phase::gradients, nullptr);
    computed_ = Phase::gradients;
    break;
  case Phase::forces: {
    if (computed_ < Phase::gradients)
      throw std::logic_error("RhsEngine::run_phase(forces): run the gradients phase first");
    StateView d(ydot, layout_);
    d.x = s.vx;
    d.y = s.vy;
    run_wavefront(Phase::forces, Phase::forces, &d);
    break;
  }
  }
  fields_stale_ = pairs_stale_ = true;
}

void RhsEngine::run_phase_on_chunks(Phase phase, std::size_t first, std::size_t last,
                                    double *ydot) {
  // What the phase reads must be there: the loaded state and supports (run_phase(density)) for the
  // density and gradient sweeps, the gradients for the force sweep.
  const Phase needed = phase == Phase::forces ? Phase::gradients : Phase::density;
  if (phase == Phase::neighbors || computed_ < needed || last > chunks_.chunks() || first > last)
    throw std::logic_error(
        "RhsEngine::run_phase_on_chunks: a density, gradients or forces phase on "
        "chunks [first, last) of chunk_plan(), after run_phase(density) (and, "
        "for forces, a gradients phase)");
  StateView d(ydot, layout_);
  std::atomic<std::ptrdiff_t> bad{static_cast<std::ptrdiff_t>(mass_.size())};
  for (std::size_t c = first; c < last; ++c)
    run_stage(phase, chunks_.rows_of(c), &d, bad);
  if (phase == Phase::gradients)
    computed_ = Phase::gradients; // the caller's to run on every chunk before the forces
  fields_stale_ = pairs_stale_ = true;
}

void RhsEngine::set_uniform_temperature(double *y, double T0) {
  if (!model_.energy)
    return;
  fields_stale_ = pairs_stale_ = true;
  StateView s(y, layout_);
  smoothing_lengths(update_lists(ConstStateView(y, layout_)));
  run_wavefront(Phase::density, Phase::density, nullptr,
                false); // rho^H only: this y's U is replaced
  for (std::size_t k = 0; k < mass_.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(order_[k]);
    s.u[i] =
        model_.cohesion ? model_.eos.internal_energy(work_.rho_long[k], T0) : model_.eos.kB * T0;
  }
}

const DerivedFields &RhsEngine::fields() const {
  if (fields_stale_ && computed_ >= Phase::density) {
    auto scatter = [&](const std::vector<double> &from, std::vector<double> &to) {
      for (std::size_t k = 0; k < from.size(); ++k)
        to[static_cast<std::size_t>(order_[k])] = from[k];
    };
    const auto &w = work_;
    auto &f = fields_;
    for (auto [from, to] : {std::pair{&w.rho_pilot, &f.rho_pilot},
                            {&w.lambda, &f.lambda},
                            {&w.h, &f.h},
                            {&w.H, &f.H},
                            {&w.rho, &f.rho},
                            {&w.rho_long, &f.rho_long},
                            {&w.T, &f.T},
                            {&w.p_rep, &f.p_rep},
                            {&w.dvx_dx, &f.dvx_dx},
                            {&w.dvx_dy, &f.dvx_dy},
                            {&w.dvy_dx, &f.dvy_dx},
                            {&w.dvy_dy, &f.dvy_dy},
                            {&w.dT_dx, &f.dT_dx},
                            {&w.dT_dy, &f.dT_dy},
                            {&w.drho_dx, &f.drho_dx},
                            {&w.drho_dy, &f.drho_dy},
                            {&w.lap_rho, &f.lap_rho},
                            {&w.pressure_factor_sum, &f.pressure_factor_sum},
                            {&w.sxx, &f.sxx},
                            {&w.sxy, &f.sxy},
                            {&w.syy, &f.syy},
                            {&w.kxx, &f.kxx},
                            {&w.kxy, &f.kxy},
                            {&w.kyy, &f.kyy}})
      scatter(*from, *to);
    f.log_geometric_mean = w.log_geometric_mean;
    fields_stale_ = false;
  }
  return fields_;
}

const NeighborList &RhsEngine::neighbors() const {
  if (pairs_stale_) {
    const std::size_t n = mass_.size();
    auto &out = pairs_;
    out.offsets.assign(n + 1, 0);
    out.j.clear();
    out.dx.clear();
    out.dy.clear();
    out.r.clear();
    for (std::size_t i = 0; i < n && list_valid_; ++i) { // rows in state order
      const auto k = static_cast<std::size_t>(rank_[i]);
      for (auto e = list_.offsets[k]; e < list_.offsets[k + 1]; ++e) {
        const auto j = static_cast<std::size_t>(list_.j[static_cast<std::size_t>(e)]);
        const double dx = model_.box.min_image_near(x_[k] - x_[j]);
        const double dy = model_.box.min_image_near(y_[k] - y_[j]);
        const double cut = 0.5 * (support_[k] + support_[j]);
        if (dx * dx + dy * dy < cut * cut) {
          out.j.push_back(order_[j]);
          out.dx.push_back(dx);
          out.dy.push_back(dy);
          out.r.push_back(std::sqrt(dx * dx + dy * dy));
        }
      }
      out.offsets[i + 1] = static_cast<std::int64_t>(out.j.size());
    }
    pairs_stale_ = false;
  }
  return pairs_;
}

std::int64_t RhsEngine::interacting_pairs() const {
  if (!list_valid_)
    return 0;
  const auto n = static_cast<std::ptrdiff_t>(mass_.size());
  return parallel_count<std::int64_t>(n, [&](std::ptrdiff_t sk) {
    const auto k = static_cast<std::size_t>(sk);
    std::int64_t count = 0;
    for (auto e = list_.offsets[k]; e < list_.offsets[k + 1]; ++e) {
      const auto j = static_cast<std::size_t>(list_.j[static_cast<std::size_t>(e)]);
      const double dx = model_.box.min_image_near(x_[k] - x_[j]);
      const double dy = model_.box.min_image_near(y_[k] - y_[j]);
      const double cut = 0.5 * (support_[k] + support_[j]);
      count += j != k && dx * dx + dy * dy < cut * cut;
    }
    return count;
  });
}

} // namespace vdw
