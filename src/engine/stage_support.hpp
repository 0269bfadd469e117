// What the stages of the RHS engine (density_stage.hpp, gradient_stage.hpp, force_stage.hpp)
// share: the compile-time cases of a sweep, the particle blocks of the per-particle loops, and the
// views through which a term reads and writes the derived fields (terms/term.hpp). Private to
// the engine, and included by rhs_engine.cpp alone (directly and through the stages). The names
// live in vdw::engine_detail, so that they can never merge at link time with a namesake of the
// library's.
#pragma once

#include "engine/lane_pairs.hpp"
#include "engine/simd.hpp"
#include "engine/term_list.hpp"
#include "engine/wavefront.hpp"
#include "vdwsph/derived_fields.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/parallel.hpp"

#include <algorithm>
#include <cstddef>
#include <type_traits>
#include <utility>
#include <vector>

namespace vdw {
namespace engine_detail {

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
// any other set of terms, testing them. The density sweep is compiled for a constant mass and for
// constant smoothing lengths (density_stage.hpp).
inline bool paper_terms_on(const Model &m) {
  return m.energy && m.viscosity && m.conduction && m.cohesion && m.korteweg;
}
// Whether one of the force stage's optional terms is on (TermList: the list compiled with them).
inline bool optional_force_terms_on(const Model &m) {
  bool any = false;
  ForceTerms::each([&](auto k) {
    using Term = ForceTerms::at<k>;
    any = any || (Term::optional && Term::on(m));
  });
  return any;
}
// The force sweep's constant case: the paper's terms on and no optional one.
inline bool all_terms_on(const Model &m) {
  return paper_terms_on(m) && !optional_force_terms_on(m);
}
// The gradient sweep has a sum to make: a term of GradientTerms is on. Without one, neither the
// sweep nor its partner records are made.
inline bool gradient_sweep_needed(const Model &m) {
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
template <class F>
inline std::ptrdiff_t min_over_blocks(std::size_t n, std::ptrdiff_t init, F &&f) {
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

// A particle block as a force term's record() (Fields = const DerivedFields: it reads) and a
// tensor term's evaluate() (DerivedFields: it also writes) see it (terms/term.hpp).
template <class Block, class Fields> struct ParticleFields {
  using V = typename Block::V;
  const Block &b;
  Fields &f;
  const Model &model;
  VDWSPH_INLINE V field(std::vector<double> DerivedFields::*member) const {
    return b.at(f.*member);
  }
  VDWSPH_INLINE void put(std::vector<double> DerivedFields::*member, const V &v) const
      requires(!std::is_const_v<Fields>) {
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

// The quads [first, first + n) of the rows' records (Layout: ForceLayout or GradientLayout of
// Terms) in which a term that the sweep S folds reads a field, and zeros for the others, which no
// term of the sweep reads. A partner's quads are gathered where a term reads them (ForcePair,
// GradientPair).
template <class Terms, class Layout, class S, std::size_t first, std::size_t n>
VDWSPH_INLINE inline RecordQuads<n> own_quads(const double *rec, const LaneIndex &i) {
  auto quad = [&](auto q) VDWSPH_INLINE {
    constexpr bool read = [] {
      bool any = false;
      Terms::each([&](auto k) {
        any = any ||
              (folds<typename Terms::template at<k>, S> && Layout::reads(k, decltype(q)::value));
      });
      return any;
    }();
    if constexpr (read)
      return gather_quad(rec + 4 * q, Layout::stride, i);
    else
      return QuadLanes{};
  };
  return [&]<std::size_t... q>(std::index_sequence<q...>) VDWSPH_INLINE {
    return RecordQuads<n>{{quad(std::integral_constant<std::size_t, first + q>{})...}};
  }
  (std::make_index_sequence<n>{});
}

} // namespace engine_detail
using namespace engine_detail;
} // namespace vdw
