#include "engine/rhs_engine.hpp"

#include "engine/lane_pairs.hpp"
#include "engine/term_list.hpp"
#include "engine/wavefront.hpp"
#include "vdwsph/parallel.hpp"
#include "vdwsph/terms/cohesion.hpp"
#include "vdwsph/terms/density.hpp"
#include "vdwsph/terms/gradient.hpp"
#include "vdwsph/terms/heat_conduction.hpp"
#include "vdwsph/terms/korteweg.hpp"
#include "vdwsph/terms/laplacian.hpp"
#include "vdwsph/terms/stress_force.hpp"
#include "vdwsph/terms/viscous_stress.hpp"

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
// r2 < c^2 (1 + 1e-12) admits every pair with sqrt(r2) < c after rounding; the exact test on r
// follows, so the prefilter only skips the square root of pairs that are out anyway.
constexpr double prefilter = 1.0 + 1e-12;

// Calls f(std::true_type) when `flag` holds, else f(std::false_type), so that a sweep is compiled
// for each case: with a constant mass when every mass is the same (one record field fewer per
// partner) or a gathered one; with constant smoothing lengths when ADKE is off or per-pair ones.
template <class F> VDWSPH_INLINE inline void with_constant(bool flag, F &&f) {
  if (flag)
    f(std::true_type{});
  else
    f(std::false_type{});
}
// Every term of the model on (the paper's model). The gradient and force sweeps are compiled twice
// (with_constant): for this case with the terms' flags as constants, so that the pair loops neither
// reload nor test them per step (they are not kept in registers: the loops use all 32), and for
// any other set of terms, testing them. The density sweep does the same for H = h (below).
bool paper_terms_on(const Model &m) {
  return m.energy && m.viscosity && m.conduction && m.cohesion && m.korteweg;
}
// Whether one of the force stage's optional terms is on (TermList: the list compiled with them).
bool optional_force_terms_on(const Model &m) {
  bool any = false;
  ForceTerms::each([&](auto k) {
    using Term = ForceTerms::at<k>;
    any = any || (Term::optional && Term::on(m));
  });
  return any;
}
// The force sweep's constant case: the paper's terms on and no optional one.
bool all_terms_on(const Model &m) { return paper_terms_on(m) && !optional_force_terms_on(m); }
// The gradient sweep has a sum to make: a term of GradientTerms is on. Without one, neither the
// sweep nor its partner records are made.
bool gradient_sweep_needed(const Model &m) {
  bool any = false;
  GradientTerms::each([&](auto k) { any = any || GradientTerms::at<k>::on(m); });
  return any;
}
// Particles i ... i + width - 1 of the per-particle arrays, for the loops that handle lane_count
// of them at a time (V = Lanes) and the last few one by one (width 1, V = double). Division is
// correctly rounded in vector registers too, so both give the same bits.
template <std::size_t w> struct ParticleBlock {
  static constexpr std::size_t width = w;
  using V = std::conditional_t<w == 1, double, Lanes>;
  std::size_t i;
  VDWSPH_INLINE V at(const std::vector<double> &v) const {
    if constexpr (w == 1)
      return v[i];
    else
      return Lanes(&v[i], stdx::element_aligned);
  }
  VDWSPH_INLINE void put(std::vector<double> &v, const V &x) const {
    if constexpr (w == 1)
      v[i] = x;
    else
      x.copy_to(&v[i], stdx::element_aligned);
  }
};
// The smallest of init and of f(block) over the blocks of n particles (the whole ones split among
// the threads, then the rest): an integer, as parallel_min requires.
template <class F> std::ptrdiff_t min_over_blocks(std::size_t n, std::ptrdiff_t init, F &&f) {
  const std::size_t whole = n / lane_count;
  std::ptrdiff_t least =
      parallel_min(static_cast<std::ptrdiff_t>(whole), init, [&](std::ptrdiff_t sb) {
        return f(ParticleBlock<lane_count>{static_cast<std::size_t>(sb) * lane_count});
      });
  for (std::size_t i = whole * lane_count; i < n; ++i)
    least = std::min(least, f(ParticleBlock<1>{i}));
  return least;
}
// f(block) over the particles [rows.begin, rows.end) of a chunk (wavefront.hpp), on the calling
// thread: whole blocks from rows.begin (a multiple of lane_count), then the rest one by one.
template <class F> VDWSPH_INLINE inline void for_rows(RowRange rows, F &&f) {
  std::size_t i = rows.begin;
  for (; i + lane_count <= rows.end; i += lane_count)
    f(ParticleBlock<lane_count>{i});
  for (; i < rows.end; ++i)
    f(ParticleBlock<1>{i});
}
// The partners' masses m_j (internal order): m[0] broadcast when all are equal, else gathered.
template <class Uniform>
VDWSPH_INLINE inline Lanes mass_of(Uniform, const double *m, const LaneIndex &j) {
  if constexpr (Uniform::value)
    return Lanes(m[0]);
  else
    return gather(m, j);
}

// A particle block as a force term's record() and a tensor term's evaluate() see it
// (terms/term.hpp).
template <class Block> struct ParticleFields {
  using V = typename Block::V;
  const Block &b;
  DerivedFields &f;
  const Model &model;
  VDWSPH_INLINE V field(std::vector<double> DerivedFields::*member) const {
    return b.at(f.*member);
  }
  VDWSPH_INLINE void put(std::vector<double> DerivedFields::*member, const V &v) const {
    b.put(f.*member, v);
  }
  VDWSPH_INLINE static V sqrt(const V &v) { return lane_sqrt(v); }
};
// A group of rows as a density or gradient term's store() sees it (terms/term.hpp).
struct FieldOut {
  const GroupRows &rows;
  DerivedFields &f;
  VDWSPH_INLINE void put(std::vector<double> DerivedFields::*member, const Lanes &v) const {
    rows.put((f.*member).data(), v);
  }
};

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

// Pilot density with h_p (pilot_h_, Eq. 10), then the bandwidth factors (Eqs. 23-24) and h, H, the
// supports. Without ADKE the pilot density is the density itself (h = h0): density_sums copies it
// instead of a second sum.
template <class Kernel> void RhsEngine::pilot_density(Kernel) {
  // Without ADKE every h_k is h0 and every H_k H0 at every call, whatever the order of the
  // particles: the radii and the records' R, h written once stay right.
  if (!model_.adke.enabled && fixed_radii_written_)
    return;
  const std::size_t n = mass_.size();
  auto &f = work_;
  const double h0 = pilot_h_, h0_sq = h0 * h0;
  const Lanes inv_h0(1.0 / h0);
  const double *m = m_.data();
  if (model_.adke.enabled)
    with_constant(uniform_mass_, [&](auto uniform) {
      chunks_.run(0, 0, [&](std::size_t, std::size_t c) VDWSPH_INLINE {
        const RowRange chunk = chunks_.rows_of(c);
        sweep_candidates<Lanes>(
            short_lanes_, model_.box, particle_record_.data(),
            RecordStride<ParticleRecord::stride>{}, groups_of_rows(chunk.begin, chunk.end),
            [](const LaneIndex &) { return 0; },
            [&](Lanes &acc, int, const LaneIndex &j, const QuadLanes &, const Lanes &,
                const Lanes &, const Lanes &r2, const LaneMask &valid) VDWSPH_INLINE {
              acc += zero_where(
                  !(valid && r2 < h0_sq),
                  DensitySum::term<Kernel>(mass_of(uniform, m, j), lane_sqrt(r2), inv_h0));
            },
            [&](const GroupRows &rows, const Lanes &acc) { rows.put(f.rho_pilot.data(), acc); });
      });
    });

  // The geometric mean is summed in state order, so that it does not depend on the cell order.
  const auto sn = static_cast<std::ptrdiff_t>(n);
  if (model_.adke.enabled) {
    parallel_for(sn, [&](std::ptrdiff_t sk) {
      const auto k = static_cast<std::size_t>(sk);
      state_a_[static_cast<std::size_t>(order_[k])] = f.rho_pilot[k];
    });
    f.log_geometric_mean = AdaptiveKernel::bandwidth_factors(model_, state_a_, state_b_);
    parallel_for(sn, [&](std::ptrdiff_t sk) {
      const auto k = static_cast<std::size_t>(sk);
      f.lambda[k] = state_b_[static_cast<std::size_t>(order_[k])];
    });
  } else {
    std::fill(f.lambda.begin(), f.lambda.end(), 1.0);
    f.log_geometric_mean = 0.0;
  }
  const bool long_range = model_.needs_long_range();
  parallel_for(sn, [&](std::ptrdiff_t sk) {
    const auto k = static_cast<std::size_t>(sk);
    f.h[k] = f.lambda[k] * model_.h0;
    f.H[k] = model_.long_range_adapts() ? f.lambda[k] * model_.H0 : model_.H0;
    support_[k] = long_range ? std::max(f.h[k], f.H[k]) : f.h[k];
    double *r = &particle_record_[k * ParticleRecord::stride];
    r[ParticleRecord::R] = support_[k], r[ParticleRecord::h] = f.h[k];
    support_state_[static_cast<std::size_t>(order_[k])] = support_[k];
    if (split_ranges_) // the short list's radii
      h_state_[static_cast<std::size_t>(order_[k])] = f.h[k];
  });
  fixed_radii_written_ = !model_.adke.enabled;
}

// Phase 2b, density: the terms of the density stage (term_list.hpp, DensityTerms), rho (h_ij) and
// rho^H (H_ij) of Eq. 10; stores each pair's (dW/dr)/r for the sweeps that follow
// (lane_pairs.hpp): with split_ranges_ the short range's sums and weight over short_list_ and the
// long range's over list_, else all sums over list_ with the one weight of H_ij = h_ij (or of h_ij
// alone without the long range; rho^H is then rho bitwise). Without ADKE the pilot density is rho.
template <class Kernel> VDWSPH_INLINE inline void RhsEngine::density_sums(Kernel, RowRange chunk) {
  using Terms = DensityTerms;
  using Acc = Terms::Accumulators<Lanes>;
  auto &f = work_;
  const double scale = long_over_short_; // 1/H_ij = scale / h_ij where exact, else 0
  const double *m = m_.data(), *rec = particle_record_.data(), *H = f.H.data();
  constexpr std::size_t stride = ParticleRecord::stride;
  const GroupRange groups = groups_of_rows(chunk.begin, chunk.end);
  // Without ADKE every h_i is h0 and every R_i and H_i the same: the pair means are constants,
  // 2/(h0 + h0) and 0.5 (R + R), which are bitwise what the per-pair expressions give, without a
  // division per pair.
  const double h0 = model_.h0, R0 = support_.empty() ? h0 : support_[0];
  const Lanes fixed_inv_h(2.0 / (h0 + h0)), fixed_inv_H(2.0 / (model_.H0 + model_.H0));
  const Lanes fixed_cut2(0.5 * (R0 + R0) * (0.5 * (R0 + R0)) * prefilter);
  // A pair's distance, 1/h_ij and whether it is within the supports' cut (own, first: the rows'
  // and the partners' ParticleRecord); the sums then test their own range exactly.
  struct Reach {
    Lanes r, inv_h;
    LaneMask in;
  };
  auto reach_of = [&](auto fixed, const QuadLanes &own, const QuadLanes &partner, const Lanes &r2,
                      const LaneMask &valid) VDWSPH_INLINE {
    Lanes cut2 = fixed_cut2, inv_h = fixed_inv_h;
    if constexpr (!decltype(fixed)::value) {
      const auto &[x_i, y_i, R_i, h_i] = own; // ParticleRecord
      const auto &[x_j, y_j, R_j, h_j] = partner;
      const Lanes cut = 0.5 * (R_i + R_j);
      cut2 = cut * cut * prefilter;
      inv_h = 2.0 / (h_i + h_j);
    }
    return Reach{lane_sqrt(r2), inv_h, valid && r2 < cut2};
  };
  // One pair of a sweep, with 1/s_ij of its range: each term of the sweep adds to its sum; returns
  // the pair's weight (the gradients have no self term, so the weight of i itself, r = 0, is 0).
  auto fold = [](auto sweep, Acc &acc, const Lanes &m_j, const Reach &q, const Lanes &inv_s,
                 const Lanes &r2) VDWSPH_INLINE {
    const LaneMask in = q.in && q.r * inv_s < 1.0;
    const DensityPair p{m_j, zero_where(!in, Kernel::w_inv(q.r, inv_s))};
    Terms::each([&](auto k) VDWSPH_INLINE {
      using Term = Terms::at<k>;
      if constexpr (folds<Term, decltype(sweep)>)
        Term::add(std::get<k>(acc), p);
    });
    return zero_where(!(in && r2 != 0.0), Kernel::dw_dr_over_r_inv(q.r, inv_s));
  };
  auto store = [&](auto sweep) {
    return [&](const GroupRows &rows, const Acc &acc) {
      const FieldOut out{rows, work_};
      Terms::each([&](auto k) {
        using Term = Terms::at<k>;
        if constexpr (folds<Term, decltype(sweep)>)
          Term::store(out, std::get<k>(acc));
      });
    };
  };
  auto own_record = [&](const LaneIndex &i) { return gather_quad(rec, stride, i); };
  using Short = std::integral_constant<Sweep, Sweep::h>;
  using Long = std::integral_constant<Sweep, Sweep::H>;
  using Both = std::integral_constant<Sweep, Sweep::both>;
  with_constant(uniform_mass_, [&](auto uniform) {
    with_constant(!model_.adke.enabled, [&](auto fixed) {
      if (!split_ranges_) {
        sweep_candidates<Acc>(
            list_lanes_, model_.box, rec, RecordStride<stride>{}, groups, own_record,
            [&](Acc &acc, const QuadLanes &own, const LaneIndex &j, const QuadLanes &p,
                const Lanes &, const Lanes &, const Lanes &r2, const LaneMask &valid)
                VDWSPH_INLINE {
                  const Reach q = reach_of(fixed, own, p, r2, valid);
                  return fold(Both{}, acc, mass_of(uniform, m, j), q, q.inv_h, r2);
                },
            store(Both{}));
        return;
      }
      sweep_candidates<Acc>(
          short_lanes_, model_.box, rec, RecordStride<stride>{}, groups, own_record,
          [&](Acc &acc, const QuadLanes &own, const LaneIndex &j, const QuadLanes &p, const Lanes &,
              const Lanes &, const Lanes &r2, const LaneMask &valid) VDWSPH_INLINE {
            const Reach q = reach_of(fixed, own, p, r2, valid);
            return fold(Short{}, acc, mass_of(uniform, m, j), q, q.inv_h, r2);
          },
          store(Short{}));
      sweep_candidates<Acc>(
          list_lanes_, model_.box, rec, RecordStride<stride>{}, groups,
          [&](const LaneIndex &i) {
            return std::pair{own_record(i), scale != 0.0 ? Lanes(0.0) : gather(H, i)};
          },
          [&](Acc &acc, const std::pair<QuadLanes, Lanes> &own, const LaneIndex &j,
              const QuadLanes &p, const Lanes &, const Lanes &, const Lanes &r2,
              const LaneMask &valid) VDWSPH_INLINE {
            // own.second: H of the rows
            const Reach q = reach_of(fixed, own.first, p, r2, valid);
            const Lanes inv_H = scale != 0.0             ? scale * q.inv_h
                                : decltype(fixed)::value ? fixed_inv_H
                                                         : 2.0 / (own.second + gather(H, j));
            return fold(Long{}, acc, mass_of(uniform, m, j), q, inv_H, r2);
          },
          store(Long{}));
    });
  });
  if (!model_.adke.enabled)
    std::copy(f.rho.begin() + static_cast<std::ptrdiff_t>(chunk.begin),
              f.rho.begin() + static_cast<std::ptrdiff_t>(chunk.end),
              f.rho_pilot.begin() + static_cast<std::ptrdiff_t>(chunk.begin));
}

// Phase 3, EOS (Eqs. 7, 8): T from (rho^H, U) and p_rep from (rho, T), for a chunk's particles,
// lane_count at a time (ParticleBlock), and the smallest state index among them that it cannot take
// (n if none). The fault is reported for the smallest over all chunks, whatever the thread count:
// the sweeps only find that index, eos_fault makes the message after them.
VDWSPH_INLINE inline std::ptrdiff_t RhsEngine::equation_of_state(RowRange rows) {
  const auto &eos = model_.eos;
  auto &f = work_;
  const auto n = static_cast<std::ptrdiff_t>(mass_.size());
  std::ptrdiff_t bad = n;
  for_rows(rows, [&](auto b) VDWSPH_INLINE {
    using V = typename decltype(b)::V;
    const V rho = b.at(f.rho);
    // The cohesive energy per unit mass is -alpha rho^H (cohesion.hpp), so kB T = U + alpha rho^H.
    V T(model_.T_isothermal);
    if (model_.energy)
      T = model_.cohesion ? eos.temperature(b.at(f.rho_long), b.at(u_)) : b.at(u_) / eos.kB;
    b.put(f.T, T);
    b.put(f.p_rep, eos.p_repulsive(rho, T));
    bool ok;
    if constexpr (b.width == 1)
      ok = rho < eos.rho_max() && std::isfinite(T);
    else
      ok = all_of(rho < eos.rho_max() && stdx::isfinite(T));
    std::ptrdiff_t least = n;
    if (!ok)
      for (std::size_t k = b.i; k < b.i + b.width; ++k)
        if (!(f.rho[k] < eos.rho_max() && std::isfinite(f.T[k])))
          least = std::min(least, static_cast<std::ptrdiff_t>(order_[k]));
    bad = std::min(bad, least);
  });
  return bad;
}

void RhsEngine::eos_fault(std::ptrdiff_t bad) const {
  const auto &f = work_;
  const auto k = static_cast<std::size_t>(rank_[static_cast<std::size_t>(bad)]);
  const auto i = static_cast<std::size_t>(bad);
  if (!(f.rho[k] < model_.eos.rho_max()))
    fault(i, "density", f.rho[k], "must stay below close packing 1/beta");
  fault(i, "temperature", f.T[k], "must be finite");
}

// The gradient record (GradientLayout of GradientTerms), for a chunk's particles: x, y and the
// fields of the shared table that its terms read.
VDWSPH_INLINE inline void RhsEngine::gradient_records(RowRange rows) {
  using L = GradientLayout<GradientTerms>;
  using F = GradientField;
  const auto &f = work_;
  // The table's fields, in its order: V_j = m_j / rho^H_j, the volume of the Korteweg gradients,
  // and the others as they are.
  const std::array<const double *, L::fields> source{nullptr,    f.rho_long.data(), vx_.data(),
                                                     vy_.data(), f.rho.data(),      f.T.data()};
  static_assert(static_cast<std::size_t>(F::T) + 1 == L::fields);
  auto value = [&](auto q, std::size_t k) VDWSPH_INLINE {
    if constexpr (static_cast<F>(decltype(q)::value) == F::vol_long)
      return m_[k] / f.rho_long[k];
    else
      return source[q][k];
  };
  for (std::size_t k = rows.begin; k < rows.end; ++k) {
    double *r = &gradient_record_[k * L::stride];
    r[L::x] = x_[k], r[L::y] = y_[k];
    [&]<std::size_t... q>(std::index_sequence<q...>) VDWSPH_INLINE {
      ((L::read(static_cast<F>(q))
            ? void(r[L::offset[q]] = value(std::integral_constant<std::size_t, q>{}, k))
            : void()),
       ...);
    }
    (std::make_index_sequence<L::fields>{});
  }
}

// Phase 4, gradients: the terms of the gradient stage (term_list.hpp, GradientTerms) over their
// ranges: grad v and grad T (h_ij, Eq. 14 with V_ij = m_j / rho_ij), grad rho^H and lap rho^H
// (H_ij, Eq. 14 and the corrected Eq. 18 with V_j = m_j / rho^H_j: docs/deviations.md). The
// paper's model is compiled with the terms' flags as constants (paper_terms_on).
template <class Kernel> VDWSPH_INLINE inline void RhsEngine::gradient_sums(Kernel, RowRange chunk) {
  with_constant(paper_terms_on(model_), [&](auto all) {
    if (all || gradient_sweep_needed(model_))
      gradient_sweeps<GradientTerms>(chunk, all);
  });
}

template <class Terms, class All>
VDWSPH_INLINE inline void RhsEngine::gradient_sweeps(RowRange chunk, All) {
  using L = GradientLayout<Terms>;
  constexpr std::size_t stride = L::stride;
  using Quads = RecordQuads<L::quads>;
  using Acc = typename Terms::template Accumulators<Lanes>;
  const std::array<bool, Terms::size> on = Terms::on(model_);
  const auto params = Terms::params(model_);
  // The partner's fields, one record per particle (GradientLayout), filled by the density stage.
  const double *rec = gradient_record_.data();
  const double *m = m_.data();
  const GroupRange groups = groups_of_rows(chunk.begin, chunk.end);
  using Short = std::integral_constant<Sweep, Sweep::h>;
  using Long = std::integral_constant<Sweep, Sweep::H>;
  using Both = std::integral_constant<Sweep, Sweep::both>;
  // Whether a term of the sweep is on (each sum keeps its own accumulator, so whether the ranges
  // share a sweep changes no result).
  auto any_on = [&](auto sweep) {
    bool any = false;
    Terms::each([&](auto k) {
      any = any ||
            (sweeps(std::remove_cvref_t<decltype(sweep)>::value, Terms::template at<k>::range) &&
             on[k]);
    });
    return any;
  };
  // The rows' own quads that a term of the sweep reads (zeros for the others).
  auto own = [&](auto sweep) {
    return [&](const LaneIndex &i) VDWSPH_INLINE {
      constexpr Sweep s = std::remove_cvref_t<decltype(sweep)>::value;
      auto quad = [&](auto q) VDWSPH_INLINE {
        constexpr bool read = [] {
          bool any = false;
          Terms::each([&](auto k) {
            using Term = typename Terms::template at<k>;
            any = any || (sweeps(s, Term::range) && L::template reads<Term>(decltype(q)::value));
          });
          return any;
        }();
        if constexpr (read)
          return gather_quad(rec + 4 * q, stride, i);
        else
          return QuadLanes{};
      };
      return [&]<std::size_t... q>(std::index_sequence<q...>) VDWSPH_INLINE {
        return Quads{{quad(std::integral_constant<std::size_t, q>{})...}};
      }
      (std::make_index_sequence<L::quads>{});
    };
  };
  // A sum that is off is never written: its fields keep the zeros of their allocation (the
  // model's terms are fixed).
  auto store = [&](auto sweep) {
    return [&](const GroupRows &rows, const Acc &acc) {
      const FieldOut out{rows, work_};
      Terms::each([&](auto k) {
        using Term = typename Terms::template at<k>;
        if constexpr (folds<Term, decltype(sweep)>)
          if (All::value || on[k])
            Term::store(out, std::get<k>(acc));
      });
    };
  };
  with_constant(uniform_mass_, [&](auto uniform) {
    // One pair: each term of the sweep that is on adds to its accumulator.
    auto fold = [&](auto sweep) {
      return [&](Acc &acc, const Quads &i, const LaneIndex &j, const QuadLanes &first,
                 const Lanes &dx, const Lanes &dy, const Lanes &w) VDWSPH_INLINE {
        const Lanes m_j = mass_of(uniform, m, j);
        const GradientPair<L> p{i, first, rec, j, m_j, w, gradient_from(w, dx, dy)};
        Terms::each([&](auto k) VDWSPH_INLINE {
          using Term = typename Terms::template at<k>;
          if constexpr (folds<Term, decltype(sweep)>)
            if (All::value || on[k])
              Term::add(std::get<k>(acc), p, std::get<k>(params));
        });
      };
    };
    if (!split_ranges_) {
      sweep_stored<Acc>(list_lanes_, model_.box, rec, RecordStride<stride>{}, groups, own(Both{}),
                        fold(Both{}), store(Both{}));
      return;
    }
    if (All::value || any_on(Short{}))
      sweep_stored<Acc>(short_lanes_, model_.box, rec, RecordStride<stride>{}, groups, own(Short{}),
                        fold(Short{}), store(Short{}));
    if (All::value || any_on(Long{}))
      sweep_stored<Acc>(list_lanes_, model_.box, rec, RecordStride<stride>{}, groups, own(Long{}),
                        fold(Long{}), store(Long{}));
  });
}

// Phase 4, tensors: the terms of the tensor stage (term_list.hpp, TensorTerms), per particle, the
// reduced stress T' = -p_rep I + viscous (Eq. 4 with the cohesive pressure moved to the long
// range, Eq. 11) and the Korteweg tensor K from rho^H (Eqs. 6, 16; docs/deviations.md); then the
// force sweep's records.
VDWSPH_INLINE inline void RhsEngine::stress_and_korteweg_tensors(RowRange chunk) {
  using Terms = TensorTerms;
  const auto on = Terms::on(model_);
  const auto params = Terms::params(model_);
  for_rows(chunk, [&](auto b) VDWSPH_INLINE {
    const ParticleFields<decltype(b)> particle{b, work_, model_};
    Terms::each([&](auto k) VDWSPH_INLINE {
      if (on[k])
        Terms::at<k>::evaluate(particle, std::get<k>(params));
    });
  });
  if (optional_force_terms_on(model_))
    force_records<ForceTerms>(chunk);
  else
    force_records<required_terms<ForceTerms>>(chunk);
}

// The force sweep's records (ForceLayout of the list): x, y, vx, vy and each term's fields, the
// per-particle operands (S/rho^2, K/(rho^H)^2, q/rho^2, ...) computed once per particle rather
// than per pair.
template <class Terms> VDWSPH_INLINE inline void RhsEngine::force_records(RowRange chunk) {
  using L = ForceLayout<Terms>;
  double *rec = force_record_.data();
  const auto on = Terms::on(model_);
  for_rows(chunk, [&](auto b) VDWSPH_INLINE {
    using T = typename decltype(b)::V;
    constexpr std::size_t w = b.width;
    const std::size_t i = b.i;
    T field[L::stride] = {}; // the fields of a term that is off stay 0
    field[L::x] = b.at(x_);
    field[L::y] = b.at(y_);
    field[L::vx] = b.at(vx_);
    field[L::vy] = b.at(vy_);
    const ParticleFields<decltype(b)> particle{b, work_, model_};
    Terms::each([&](auto k) VDWSPH_INLINE {
      using Term = typename Terms::template at<k>;
      if (on[k]) {
        const auto values = Term::record(particle);
        for (std::size_t q = 0; q < Term::fields; ++q)
          field[L::base[k] + q] = values[q];
      }
    });
    for (std::size_t q = 0; q < L::stride; ++q) {
      if constexpr (w == 1) {
        rec[i * L::stride + q] = field[q];
      } else {
        for (std::size_t l = 0; l < w; ++l)
          rec[(i + l) * L::stride + q] = field[q][l];
      }
    }
  });
}

// Phase 5, forces and heating (Eqs. 11, 12): the terms of the force stage (term_list.hpp,
// ForceTerms), over their ranges: the stress divergence and its work, conduction (h_ij); cohesion
// and its heating, the Korteweg stress without work (H_ij; docs/deviations.md). The paper's model
// (every term on, none optional) is compiled with the terms' flags as constants (all_terms_on);
// a model without optional terms runs the list without them, so they cost it nothing.
template <class Kernel>
VDWSPH_INLINE inline void RhsEngine::forces_and_heating(StateView &d, Kernel, RowRange chunk) {
  with_constant(all_terms_on(model_), [&](auto all) {
    if constexpr (decltype(all)::value)
      force_sweeps<required_terms<ForceTerms>>(d, chunk, all);
    else if (optional_force_terms_on(model_))
      force_sweeps<ForceTerms>(d, chunk, all);
    else
      force_sweeps<required_terms<ForceTerms>>(d, chunk, all);
  });
}

template <class Terms, class All>
VDWSPH_INLINE inline void RhsEngine::force_sweeps(StateView &d, RowRange chunk, All all) {
  using L = ForceLayout<Terms>;
  constexpr std::size_t stride = L::stride, rest = L::quads - 1;
  using Quads = RecordQuads<rest>;
  using Acc = typename Terms::template Accumulators<Lanes>;
  const bool energy = all || model_.energy;
  // Whether term k is on: on[k], or a constant where All is (`All::value || on[k]` folds to true
  // before the sweep's loop is outlined into its task, lane_pairs.hpp, so it costs no load).
  const std::array<bool, Terms::size> on = Terms::on(model_);
  const auto params = Terms::params(model_);
  // The partner's fields, one record per particle (ForceLayout), filled by the gradient stage.
  const double *rec = force_record_.data();
  const double *m = m_.data();
  const GroupRange groups = groups_of_rows(chunk.begin, chunk.end);
  // The terms a sweep folds: those of the short range (h), the long range (H) or both.
  using Short = std::integral_constant<Sweep, Sweep::h>;
  using Long = std::integral_constant<Sweep, Sweep::H>;
  using Both = std::integral_constant<Sweep, Sweep::both>;
  // The rows' own quads 1 ... of the records: those in which a term of the sweep has a field
  // (zeros for the others, which no term reads). A partner's are gathered where a term reads them
  // (ForcePair::partner).
  auto gather_rest = [&](auto sweep, const LaneIndex &i) VDWSPH_INLINE {
    constexpr Sweep s = std::remove_cvref_t<decltype(sweep)>::value;
    auto quad = [&](auto q) VDWSPH_INLINE {
      constexpr bool read = [] {
        bool any = false;
        Terms::each([&](auto k) {
          any = any || (sweeps(s, Terms::template at<k>::range) && L::reads(k, decltype(q)::value));
        });
        return any;
      }();
      if constexpr (read)
        return gather_quad(rec + 4 * q, stride, i);
      else
        return QuadLanes{};
    };
    return [&]<std::size_t... q>(std::index_sequence<q...>) VDWSPH_INLINE {
      return Quads{{quad(std::integral_constant<std::size_t, q + 1>{})...}};
    }
    (std::make_index_sequence<rest>{});
  };
  struct Own {
    QuadLanes motion; // x, y, vx, vy
    Quads rest;
  };
  auto own = [&](auto sweep) {
    return [&](const LaneIndex &i) VDWSPH_INLINE {
      return Own{gather_quad(rec, stride, i), gather_rest(sweep, i)};
    };
  };
  with_constant(uniform_mass_, [&](auto uniform) {
    // One pair: each term of the sweep that is on adds to its accumulator.
    auto fold = [&](auto sweep, Acc &acc, const Own &i, const LaneIndex &j, const QuadLanes &first,
                    const Lanes &dx, const Lanes &dy, const Lanes &w) VDWSPH_INLINE {
      const Lanes dvx = first.c - i.motion.c, dvy = first.d - i.motion.d; // v_j - v_i
      const Lanes m_j = mass_of(uniform, m, j);
      const auto g = gradient_from(w, dx, dy);
      Terms::each([&](auto k) VDWSPH_INLINE {
        using Term = typename Terms::template at<k>;
        if constexpr (folds<Term, decltype(sweep)>)
          if (All::value || on[k])
            Term::add(std::get<k>(acc),
                      ForcePair<L::base[k], rest, stride>{i.motion, first, i.rest, rec, j, m_j, dx,
                                                          dy, dvx, dvy, w, g, energy, model_},
                      std::get<k>(params));
      });
    };
    // A rate of the rows, summed over the terms in list order: rate(k) of each term k that adds
    // to it (adds(Term)).
    auto total = [](auto adds, auto rate) VDWSPH_INLINE {
      Lanes sum(0.0);
      bool first = true;
      Terms::each([&](auto k) VDWSPH_INLINE {
        if constexpr (adds(std::type_identity<typename Terms::template at<k>>{})) {
          sum = first ? rate(k) : sum + rate(k);
          first = false;
        }
      });
      return sum;
    };
    constexpr auto adds_ax = [](auto t) { return decltype(t)::type::adds.ax; };
    constexpr auto adds_ay = [](auto t) { return decltype(t)::type::adds.ay; };
    constexpr auto adds_du = [](auto t) { return decltype(t)::type::adds.du; };
    auto put = [&](const GroupRows &rows, const Lanes &ax, const Lanes &ay, const Lanes &du) {
      rows.each([&](std::size_t k, std::size_t l) {
        const auto i = static_cast<Eigen::Index>(order_[k]);
        d.vx[i] = ax[l];
        d.vy[i] = ay[l];
        if (energy)
          d.u[i] = du[l];
      });
    };
    if (!split_ranges_) {
      sweep_stored<Acc>(
          list_lanes_, model_.box, rec, RecordStride<stride>{}, groups, own(Both{}),
          [&](Acc &acc, const Own &i, const LaneIndex &j, const QuadLanes &first, const Lanes &dx,
              const Lanes &dy, const Lanes &w)
              VDWSPH_INLINE { fold(Both{}, acc, i, j, first, dx, dy, w); },
          [&](const GroupRows &rows, const Acc &acc) {
            put(rows, total(adds_ax, [&](auto k) { return std::get<k>(acc).ax; }),
                total(adds_ay, [&](auto k) { return std::get<k>(acc).ay; }),
                total(adds_du, [&](auto k) { return std::get<k>(acc).du; }));
          });
      return;
    }
    // The short-range terms' rates are kept per particle for the long-range sweep's store.
    auto kept = [&](std::size_t k, std::size_t rate) { return short_rates_[3 * k + rate].data(); };
    sweep_stored<Acc>(
        short_lanes_, model_.box, rec, RecordStride<stride>{}, groups, own(Short{}),
        [&](Acc &acc, const Own &i, const LaneIndex &j, const QuadLanes &first, const Lanes &dx,
            const Lanes &dy, const Lanes &w)
            VDWSPH_INLINE { fold(Short{}, acc, i, j, first, dx, dy, w); },
        [&](const GroupRows &rows, const Acc &acc) {
          Terms::each([&](auto k) {
            using Term = typename Terms::template at<k>;
            if constexpr (Term::range == Range::h) {
              if constexpr (Term::adds.ax)
                rows.put(kept(k, 0), std::get<k>(acc).ax);
              if constexpr (Term::adds.ay)
                rows.put(kept(k, 1), std::get<k>(acc).ay);
              if constexpr (Term::adds.du)
                rows.put(kept(k, 2), std::get<k>(acc).du);
            }
          });
        });
    sweep_stored<Acc>(
        list_lanes_, model_.box, rec, RecordStride<stride>{}, groups, own(Long{}),
        [&](Acc &acc, const Own &i, const LaneIndex &j, const QuadLanes &first, const Lanes &dx,
            const Lanes &dy, const Lanes &w)
            VDWSPH_INLINE { fold(Long{}, acc, i, j, first, dx, dy, w); },
        [&](const GroupRows &rows, const Acc &acc) {
          auto rate = [&](auto k, std::size_t r, const Lanes &value) {
            return Terms::template at<k>::range == Range::h ? rows.get(kept(k, r)) : value;
          };
          put(rows, total(adds_ax, [&](auto k) { return rate(k, 0, std::get<k>(acc).ax); }),
              total(adds_ay, [&](auto k) { return rate(k, 1, std::get<k>(acc).ay); }),
              total(adds_du, [&](auto k) { return rate(k, 2, std::get<k>(acc).du); }));
        });
  });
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
