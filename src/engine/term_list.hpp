// The terms of each stage of the RHS, one line each (DensityTerms, GradientTerms, TensorTerms,
// ForceTerms), and what the engine derives from the lists: the records' layouts and what a term
// sees of a pair (docs/engine.md, "Adding a term"). What a term declares is in
// include/vdwsph/terms/term.hpp.
#pragma once

#include "engine/simd.hpp"
#include "vdwsph/terms/artificial_viscosity.hpp"
#include "vdwsph/terms/cohesion.hpp"
#include "vdwsph/terms/density.hpp"
#include "vdwsph/terms/gradient.hpp"
#include "vdwsph/terms/heat_conduction.hpp"
#include "vdwsph/terms/korteweg.hpp"
#include "vdwsph/terms/laplacian.hpp"
#include "vdwsph/terms/pressure_factor.hpp"
#include "vdwsph/terms/stress_force.hpp"
#include "vdwsph/terms/viscous_stress.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <tuple>
#include <type_traits>
#include <utility>

namespace vdw {

template <class... Ts> struct TermList;

// The density stage's terms (phase 2b): rho (h_ij) and rho^H (H_ij), Eq. 10.
using DensityTerms = TermList<ShortRangeDensityTerm, LongRangeDensityTerm>;

// The gradient stage's terms (phase 4): grad v, grad T (h_ij), grad rho^H and lap rho^H (H_ij),
// and the pressure factor's sum (h_ij; optional).
using GradientTerms = TermList<VelocityGradientTerm, TemperatureGradientTerm, DensityGradientTerm,
                               LaplacianTerm, PressureFactorTerm>;

// The tensor stage's terms (phase 4, per particle): the stress T' (Eq. 4) and the Korteweg tensor
// K (Eqs. 6, 16).
using TensorTerms = TermList<ReducedStressTerm, KortewegTensorTerm>;

// The force stage's terms (phase 5), in the order in which their rates are summed (a = stress +
// cohesion + Korteweg, dU/dt = stress + cohesion + conduction) and their record fields laid out.
using ForceTerms =
    TermList<StressTerm, CohesionTerm, ConductionTerm, KortewegStressTerm, ArtificialViscosityTerm>;

// A list's accumulators, one per term (a term of the other range keeps its zeros).
template <class List, class V> struct AccumulatorsOf;
template <class... Ts, class V> struct AccumulatorsOf<TermList<Ts...>, V> {
  using type = std::tuple<typename Ts::template Acc<V>...>;
};

// What a stage's terms have (on, params, Accumulators) is only asked of the stages that declare it
// (terms/term.hpp: density terms have no flags, tensor terms no accumulators).
template <class... Ts> struct TermList {
  static constexpr std::size_t size = sizeof...(Ts);
  template <std::size_t k> using at = std::tuple_element_t<k, std::tuple<Ts...>>;
  template <class V> using Accumulators = typename AccumulatorsOf<TermList, V>::type;
  static std::array<bool, sizeof...(Ts)> on(const Model &m) { return {Ts::on(m)...}; }
  static auto params(const Model &m) {
    return std::tuple<typename Ts::Params...>{Ts::params(m)...};
  }
  // f(k) for each term k = std::integral_constant<std::size_t, k>, in list order.
  template <class F> VDWSPH_INLINE static constexpr void each(F &&f) {
    [&]<std::size_t... k>(std::index_sequence<k...>) VDWSPH_INLINE {
      (f(std::integral_constant<std::size_t, k>{}), ...);
    }
    (std::index_sequence_for<Ts...>{});
  }
};
template <class... As, class... Bs>
TermList<As..., Bs...> operator+(TermList<As...>, TermList<Bs...>);
// The list without its optional terms: what a model that has none of them runs.
template <class List> struct RequiredTerms;
template <class... Ts> struct RequiredTerms<TermList<Ts...>> {
  using type =
      decltype((std::conditional_t<Ts::optional, TermList<>, TermList<Ts>>{} + ... + TermList<>{}));
};
template <class List> using required_terms = typename RequiredTerms<List>::type;

// The force record of a list: x, y, vx, vy, then each term's fields in list order, padded to whole
// quads of four (simd.hpp: gather_quad reads a quad per load).
template <class List> struct ForceLayout;
template <class... Ts> struct ForceLayout<TermList<Ts...>> {
  enum : std::size_t { x, y, vx, vy, head };
  // base[k]: the offset of term k's first field; base[size] the end of the last.
  static constexpr std::array<std::size_t, sizeof...(Ts) + 1> base = [] {
    std::array<std::size_t, sizeof...(Ts) + 1> b{};
    std::size_t at = head, k = 0;
    ((b[k++] = at, at += Ts::fields), ...);
    b[k] = at;
    return b;
  }();
  static constexpr std::size_t stride = (base[sizeof...(Ts)] + 3) / 4 * 4;
  static constexpr std::size_t quads = stride / 4;
  // Whether term k has a field in quad q.
  static constexpr bool reads(std::size_t k, std::size_t q) {
    return base[k] < base[k + 1] && base[k] < 4 * q + 4 && base[k + 1] > 4 * q;
  }
};

// The stages' sweeps: the short range's terms, the long range's, or both in one sweep (where
// H_ij = h_ij).
enum class Sweep { h, H, both };
constexpr bool sweeps(Sweep sweep, Range range) {
  return sweep == Sweep::both || (sweep == Sweep::h) == (range == Range::h);
}
// A sweep as a compile-time constant, so that a stage's pair function is compiled for each.
using ShortSweep = std::integral_constant<Sweep, Sweep::h>;
using LongSweep = std::integral_constant<Sweep, Sweep::H>;
using BothSweep = std::integral_constant<Sweep, Sweep::both>;
// Whether the sweep S (one of these, or a reference to one) folds Term.
template <class Term, class S>
constexpr bool folds = sweeps(std::remove_cvref_t<S>::value, Term::range);

// One pair as a density term sees it (terms/term.hpp).
struct DensityPair {
  const Lanes &m_j;
  Lanes w; // W(r_ij, s_ij) of the sweep's range, 0 out of it
};

// Field f of a quad.
template <std::size_t f> VDWSPH_INLINE inline const Lanes &field_of(const QuadLanes &q) {
  if constexpr (f == 0)
    return q.a;
  else if constexpr (f == 1)
    return q.b;
  else if constexpr (f == 2)
    return q.c;
  else
    return q.d;
}

// Quads 1 ... n of a record (quad 0, x, y, vx, vy, is the sweep's own).
template <std::size_t n> struct RecordQuads { QuadLanes q[n > 0 ? n : 1]; };

// One pair as a force term sees it (terms/term.hpp): its fields at offset `base` of the rows' and
// the partners' records (of `stride` fields), quad 0 of each apart. A partner's field is gathered
// where a term reads it: the terms that read the same quad share its gather (the compiler merges
// the identical loads of one step), and no aggregate of the partner's quads is kept.
template <std::size_t base, std::size_t n, std::size_t stride> struct ForcePair {
  using V = Lanes;
  const QuadLanes &own0, &partner0;
  const RecordQuads<n> &own_rest;
  const double *record;
  const LaneIndex &j;
  const Lanes &m_j, &dx, &dy, &dvx, &dvy, &w;
  PairGradient<Lanes> g;
  bool energy;
  const Model &model;
  template <std::size_t k> VDWSPH_INLINE const Lanes &own() const {
    constexpr std::size_t at = base + k;
    if constexpr (at < 4)
      return field_of<at>(own0);
    else
      return field_of<at % 4>(own_rest.q[at / 4 - 1]);
  }
  template <std::size_t k> VDWSPH_INLINE Lanes partner() const {
    constexpr std::size_t at = base + k;
    if constexpr (at < 4)
      return field_of<at>(partner0);
    else
      return field_of<at % 4>(gather_quad(record + at / 4 * 4, stride, j));
  }
};

// The gradient record of a list: x, y, then each field of the shared table (GradientField) that a
// term reads, once however many terms read it, in the table's order, padded to whole quads.
template <class List> struct GradientLayout;
template <class... Ts> struct GradientLayout<TermList<Ts...>> {
  enum : std::size_t { x, y, head };
  static constexpr std::size_t fields = static_cast<std::size_t>(GradientField::count);
  static constexpr bool read(GradientField f) {
    return (... || (std::ranges::find(Ts::reads, f) != Ts::reads.end()));
  }
  // offset[f]: the slot of field f (of one that no term reads, none: `fields` beyond the end).
  static constexpr std::array<std::size_t, fields + 1> offset = [] {
    std::array<std::size_t, fields + 1> o{};
    std::size_t at = head;
    for (std::size_t f = 0; f < fields; ++f)
      o[f] = read(static_cast<GradientField>(f)) ? at++ : ~std::size_t{0};
    o[fields] = at;
    return o;
  }();
  static constexpr std::size_t stride = (offset[fields] + 3) / 4 * 4;
  static constexpr std::size_t quads = stride / 4;
  static constexpr std::size_t at(GradientField f) { return offset[static_cast<std::size_t>(f)]; }
  // Whether Term reads a field in quad q; whether term k of the list does.
  template <class Term> static constexpr bool term_reads(std::size_t q) {
    return std::ranges::any_of(Term::reads, [&](GradientField f) { return at(f) / 4 == q; });
  }
  static constexpr bool reads(std::size_t k, std::size_t q) {
    return std::array<bool, sizeof...(Ts)>{term_reads<Ts>(q)...}[k];
  }
};

// One pair as a gradient term sees it (terms/term.hpp): field f of the row's quads (own, those the
// sweep's terms read) and of the partner's record, whose first quad the sweep has read (partner0)
// and whose others are gathered where a term reads them, the terms that read the same quad sharing
// its gather.
template <class L> struct GradientPair {
  using V = Lanes;
  const RecordQuads<L::quads> &own_q;
  const QuadLanes &partner0;
  const double *record;
  const LaneIndex &j;
  const Lanes &m_j, &w;
  PairGradient<Lanes> g;
  const Lanes &dx, &dy; // x_i - x_j
  template <GradientField f> VDWSPH_INLINE const Lanes &own() const {
    constexpr std::size_t at = L::at(f);
    return field_of<at % 4>(own_q.q[at / 4]);
  }
  template <GradientField f> VDWSPH_INLINE Lanes partner() const {
    constexpr std::size_t at = L::at(f);
    if constexpr (at < 4)
      return field_of<at>(partner0);
    else
      return field_of<at % 4>(gather_quad(record + at / 4 * 4, L::stride, j));
  }
};

} // namespace vdw
