// Phase 5 of the RHS (rhs_engine.hpp): the force stage (ForceTerms), its records and its sweeps.
// Member functions of RhsEngine (rhs_engine.hpp), included by rhs_engine.cpp alone, so that
// run_stage inlines them into the one wavefront (the stages' pair loops are compiled there).
#pragma once

#include "engine/rhs_engine.hpp"
#include "engine/stage_support.hpp"

#include <array>
#include <utility>

namespace vdw {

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
    const ParticleFields<decltype(b), const DerivedFields> particle{b, work_, model_};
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
  struct Own {
    QuadLanes motion; // x, y, vx, vy
    Quads rest;
  };
  auto own = [&](auto sweep) {
    return [&](const LaneIndex &i) VDWSPH_INLINE {
      // quad 0 (x, y, vx, vy) and those of quads 1 ... that a term of the sweep reads
      return Own{gather_quad(rec, stride, i),
                 own_quads<Terms, L, decltype(sweep), 1, rest>(rec, i)};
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
          list_lanes_, model_.box, rec, RecordStride<stride>{}, groups, own(BothSweep{}),
          [&](Acc &acc, const Own &i, const LaneIndex &j, const QuadLanes &first, const Lanes &dx,
              const Lanes &dy, const Lanes &w)
              VDWSPH_INLINE { fold(BothSweep{}, acc, i, j, first, dx, dy, w); },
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
        short_lanes_, model_.box, rec, RecordStride<stride>{}, groups, own(ShortSweep{}),
        [&](Acc &acc, const Own &i, const LaneIndex &j, const QuadLanes &first, const Lanes &dx,
            const Lanes &dy, const Lanes &w)
            VDWSPH_INLINE { fold(ShortSweep{}, acc, i, j, first, dx, dy, w); },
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
        list_lanes_, model_.box, rec, RecordStride<stride>{}, groups, own(LongSweep{}),
        [&](Acc &acc, const Own &i, const LaneIndex &j, const QuadLanes &first, const Lanes &dx,
            const Lanes &dy, const Lanes &w)
            VDWSPH_INLINE { fold(LongSweep{}, acc, i, j, first, dx, dy, w); },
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

} // namespace vdw
