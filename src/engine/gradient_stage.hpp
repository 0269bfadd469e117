// Phase 4 of the RHS (rhs_engine.hpp): the gradient stage's sums (GradientTerms) and the tensor
// stage's terms (TensorTerms); and the gradient record, which the density phase fills for it.
// Member functions of RhsEngine (rhs_engine.hpp), included by rhs_engine.cpp alone, so that
// run_stage inlines them into the one wavefront (the stages' pair loops are compiled there).
#pragma once

#include "engine/rhs_engine.hpp"
#include "engine/stage_support.hpp"

#include <array>
#include <utility>

namespace vdw {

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
// paper's model is compiled with the terms' flags as constants (paper_terms_on), and without the
// optional terms unless one is on (the record is the same: they read no field).
template <class Kernel> VDWSPH_INLINE inline void RhsEngine::gradient_sums(Kernel, RowRange chunk) {
  static_assert(GradientLayout<GradientTerms>::stride ==
                GradientLayout<required_terms<GradientTerms>>::stride);
  with_constant(paper_terms_on(model_), [&](auto all) {
    if (!(all || gradient_sweep_needed(model_)))
      return;
    if (model_.renormalize_pressure)
      gradient_sweeps<GradientTerms>(chunk, all);
    else
      gradient_sweeps<required_terms<GradientTerms>>(chunk, all);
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
  // Whether a term of the sweep is on (each sum keeps its own accumulator, so whether the ranges
  // share a sweep changes no result).
  auto any_on = [&](auto sweep) {
    bool any = false;
    Terms::each([&](auto k) {
      any = any || (folds<typename Terms::template at<k>, decltype(sweep)> && on[k]);
    });
    return any;
  };
  // The rows' own quads that a term of the sweep reads (zeros for the others).
  auto own = [&](auto sweep) {
    return [&](const LaneIndex &i)
               VDWSPH_INLINE { return own_quads<Terms, L, decltype(sweep), 0, L::quads>(rec, i); };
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
        const GradientPair<L> p{i, first, rec, j, m_j, w, gradient_from(w, dx, dy), dx, dy};
        Terms::each([&](auto k) VDWSPH_INLINE {
          using Term = typename Terms::template at<k>;
          if constexpr (folds<Term, decltype(sweep)>)
            if (All::value || on[k])
              Term::add(std::get<k>(acc), p, std::get<k>(params));
        });
      };
    };
    if (!split_ranges_) {
      sweep_stored<Acc>(list_lanes_, model_.box, rec, RecordStride<stride>{}, groups,
                        own(BothSweep{}), fold(BothSweep{}), store(BothSweep{}));
      return;
    }
    if (All::value || any_on(ShortSweep{}))
      sweep_stored<Acc>(short_lanes_, model_.box, rec, RecordStride<stride>{}, groups,
                        own(ShortSweep{}), fold(ShortSweep{}), store(ShortSweep{}));
    if (All::value || any_on(LongSweep{}))
      sweep_stored<Acc>(list_lanes_, model_.box, rec, RecordStride<stride>{}, groups,
                        own(LongSweep{}), fold(LongSweep{}), store(LongSweep{}));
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
    const ParticleFields<decltype(b), DerivedFields> particle{b, work_, model_};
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

} // namespace vdw
