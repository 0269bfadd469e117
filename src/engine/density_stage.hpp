// The density phases of the RHS (rhs_engine.hpp): of 2a the pilot density and ADKE's bandwidths
// (smoothing_lengths, which calls it, and the lists' checks are in rhs_engine.cpp), 2b the density
// stage's sums (DensityTerms), 3 the equation of state.
// Member functions of RhsEngine (rhs_engine.hpp), included by rhs_engine.cpp alone, so that
// run_stage inlines them into the one wavefront (the stages' pair loops are compiled there).
#pragma once

#include "engine/rhs_engine.hpp"
#include "engine/stage_support.hpp"
#include "vdwsph/terms/density.hpp"

#include <cmath>
#include <utility>

namespace vdw {

namespace engine_detail {
// r2 < c^2 (1 + 1e-12) admits every pair with sqrt(r2) < c after rounding; the exact test on r
// follows, so the prefilter only skips the square root of pairs that are out anyway.
inline constexpr double prefilter = 1.0 + 1e-12;
} // namespace engine_detail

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
  with_constant(uniform_mass_, [&](auto uniform) {
    with_constant(!model_.adke.enabled, [&](auto fixed) {
      if (!split_ranges_) {
        sweep_candidates<Acc>(
            list_lanes_, model_.box, rec, RecordStride<stride>{}, groups, own_record,
            [&](Acc &acc, const QuadLanes &own, const LaneIndex &j, const QuadLanes &p,
                const Lanes &, const Lanes &, const Lanes &r2, const LaneMask &valid)
                VDWSPH_INLINE {
                  const Reach q = reach_of(fixed, own, p, r2, valid);
                  return fold(BothSweep{}, acc, mass_of(uniform, m, j), q, q.inv_h, r2);
                },
            store(BothSweep{}));
        return;
      }
      sweep_candidates<Acc>(
          short_lanes_, model_.box, rec, RecordStride<stride>{}, groups, own_record,
          [&](Acc &acc, const QuadLanes &own, const LaneIndex &j, const QuadLanes &p, const Lanes &,
              const Lanes &, const Lanes &r2, const LaneMask &valid) VDWSPH_INLINE {
            const Reach q = reach_of(fixed, own, p, r2, valid);
            return fold(ShortSweep{}, acc, mass_of(uniform, m, j), q, q.inv_h, r2);
          },
          store(ShortSweep{}));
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
            return fold(LongSweep{}, acc, mass_of(uniform, m, j), q, inv_H, r2);
          },
          store(LongSweep{}));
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

} // namespace vdw
