// The RHS's pair loops, lane_count rows at a time (simd.hpp): lane l of a group of rows walks row
// l in list order, so each row is summed term by term as a scalar loop would sum it, and the
// result is bitwise independent of the lane and thread counts. Rows are independent (gather form:
// each row's accumulator is private), so threads sweeping different groups (the chunks of the
// RHS's wavefront, wavefront.hpp) have no write conflicts.
//
// The candidate rows are laid out for the lanes once per list build (LaneList: step t of the
// group's lane l in slot first + t W + l, so a step's partners are one vector load). Two loops:
//   sweep_candidates  computes each pair's geometry from the positions. The density sweep also
//                     stores the pair's kernel weight in the list's slots.
//   sweep_stored      the later sweeps of the same evaluation, which load the weight instead of
//                     recomputing distances, square roots and kernels (the weight is 0 where a
//                     pair is out of range, so those slots add +0). The displacement is recomputed
//                     from the positions, exactly as the density sweep computed it: one more
//                     record read from cache is cheaper than two more streams from memory.
// The two share their group scaffolding (rows, own fields, accumulator, store: about 7 lines) but
// not their steps (a length mask and weights stored, against weights loaded). They are written
// apart on purpose: a shared loop would take a per-group step factory on the RHS's hottest path,
// more machinery than the lines it saves. (A reading of the code, not a measurement.)
#pragma once

#include "engine/aligned.hpp"
#include "engine/candidate_lists.hpp"
#include "engine/simd.hpp"
#include "vdwsph/box.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>
#include <vector>

namespace vdw {

// A CandidateList in lanes. Group g holds rows order[g W] ... order[g W + W - 1] (W = lane_count;
// a short last group repeats its last row in lanes that store nothing) and steps[g] steps, its
// longest row. A row shorter than that is padded with its own index, and `valid` marks its real
// entries. `order` sorts the rows by length within windows of sort_window consecutive rows, so
// that a group's rows are about as long as each other (less padding) and still close in memory;
// no row's own order changes, so no sum does. The per-slot weights are written by the density
// sweep of each evaluation.
struct LaneList {
  std::size_t rows = 0;
  std::vector<std::int32_t> order; // rows in group order
  std::vector<std::int64_t> first; // per group: its first slot
  std::vector<std::int32_t> steps; // per group
  std::vector<double> length;      // per row (lanes compare it with the step)
  AlignedVector<std::int32_t> j;   // per slot
  // Per slot: the kernel weight (dW/dr)/r of the list's range, 0 out of range (the RHS keeps one
  // list per range, rhs.hpp).
  AlignedVector<double> geometry;
  // Set by assign when the slots' indices and weights exceed cache_bytes: the sweeps then prefetch
  // them prefetch_steps ahead, which the hardware prefetcher alone does not do far enough for a
  // loop this busy (docs/performance.md, "Prefetching"); below it they stay in cache and the
  // prefetches would only cost instructions. 16 MiB, measured on the development box (AMD EPYC,
  // 1 MiB L2 per core, shared L3): the lists of N = 3,600 (12 MB) gained nothing measurable with
  // one thread or two; those of N = 14,400 (50 MB) and up gain 3-26 % per sweep on one thread.
  bool streams = false;
  static constexpr std::size_t cache_bytes = std::size_t{16} << 20;
  static constexpr std::size_t prefetch_steps = 16;
  static constexpr std::size_t sort_window = 16 * lane_count;

  // Lays out `list`; with_geometry sizes the per-slot weights too.
  void assign(const CandidateList &list, bool with_geometry);
  std::size_t groups() const { return steps.size(); }
  LaneIndex group_rows(std::size_t g) const {
    LaneIndex r{};
    for (std::size_t l = 0; l < lane_count; ++l)
      r[l] = order[std::min(g * lane_count + l, rows - 1)];
    return r;
  }
};

// The rows of one group (lane l holding row index[l], the first `count` lanes real), as the sweeps
// hand them to their store functions: put() writes a lane value per row; each(f) calls f(row,
// lane) for every row. put() takes its value by copy and reads the lanes from an array: reading
// lane l of an accumulator itself (v[l], l not a constant) makes GCC keep the whole accumulator
// struct in memory during the sweep, and the gradient sweep then ran 7-17 % slower.
struct GroupRows {
  LaneIndex index{};
  std::size_t count = 0;
  VDWSPH_INLINE void put(double *out, Lanes v) const {
    alignas(64) double lanes[lane_count];
    v.copy_to(lanes, stdx::vector_aligned);
    for (std::size_t l = 0; l < count; ++l)
      out[static_cast<std::size_t>(index[l])] = lanes[l];
  }
  VDWSPH_INLINE Lanes get(const double *in) const { return gather(in, index); }
  template <class F> VDWSPH_INLINE void each(F &&f) const {
    for (std::size_t l = 0; l < count; ++l)
      f(static_cast<std::size_t>(index[l]), l);
  }
};

namespace detail {

VDWSPH_INLINE inline GroupRows group_of(const LaneList &list, std::size_t g,
                                        const LaneIndex &rows) {
  return {rows, std::min(lane_count, list.rows - g * lane_count)};
}

// Prefetches the partner indices and (weights) the weights of the step prefetch_steps after slot
// s (for writing when `write`); a hint only, so an address past the end is harmless.
template <bool weights, bool write>
VDWSPH_INLINE inline void prefetch_step(const LaneList &list, std::size_t s) {
  const std::size_t ahead = s + LaneList::prefetch_steps * lane_count;
  auto at = [](const void *base, std::size_t bytes) {
    return reinterpret_cast<const void *>(reinterpret_cast<std::uintptr_t>(base) + bytes);
  };
  if constexpr (weights)
    for (std::size_t b = 0; b < lane_count * sizeof(double); b += 64)
      __builtin_prefetch(at(list.geometry.data(), ahead * sizeof(double) + b), write ? 1 : 0, 0);
  __builtin_prefetch(at(list.j.data(), ahead * sizeof(std::int32_t)), 0, 0);
}

// The partners of the step that starts at slot s, read into j: their first four record fields
// and their minimum-image displacements from the rows' own positions (mine_xy.a, mine_xy.b). Both
// sweeps take their steps through here, so they compute the displacements alike.
struct StepPartners {
  QuadLanes p;
  Lanes dx, dy;
};
template <bool weights, bool write>
VDWSPH_INLINE inline StepPartners
step_partners(const LaneList &list, const PeriodicBox &box, const double *record,
              std::size_t stride, const QuadLanes &mine_xy, std::size_t s, LaneIndex &j) {
  if (list.streams)
    prefetch_step<weights, write>(list, s);
  std::memcpy(j.data(), &list.j[s], sizeof j);
  const QuadLanes p = gather_quad(record, stride, j);
  return {p, min_image_near(box, mine_xy.a - p.a), min_image_near(box, mine_xy.b - p.b)};
}

// What both sweeps start a group with: its rows, their own positions (x, y first in `record`)
// and its range of slots.
struct GroupStart {
  LaneIndex rows;
  QuadLanes mine_xy;
  std::size_t slot0, steps;
};
VDWSPH_INLINE inline GroupStart group_start(const LaneList &list, const double *record,
                                            std::size_t stride, std::size_t g) {
  const LaneIndex rows = list.group_rows(g);
  return {rows, gather_quad(record, stride, rows), static_cast<std::size_t>(list.first[g]),
          static_cast<std::size_t>(list.steps[g])};
}

} // namespace detail

// The fields per particle record, a compile-time constant, so that the sweeps compute each
// partner's record address once for all the records they read (GCC does not share a run-time
// multiply with the pair function's constant one).
template <std::size_t n> using RecordStride = std::integral_constant<std::size_t, n>;

// The groups [begin, end) of a lane list (those of a chunk, wavefront.hpp, or all of them).
struct GroupRange {
  std::size_t begin = 0, end = 0;
};
// The groups that hold the rows [rows.begin, rows.end) (rows.begin a multiple of lane_count).
inline GroupRange groups_of_rows(std::size_t begin, std::size_t end) {
  return {begin / lane_count, (end + lane_count - 1) / lane_count};
}

// Positions come from per-particle records (`record` + i * stride: x, y and two more fields, read
// with gather_quad). For each group of `groups`, own(rows) loads what the pair function needs of
// the rows' own particles; then pair(acc, own, j, p, dx, dy, r2, valid) sees each row's partners in
// list order (itself included), p being the partners' first four record fields, and applies its
// own cutoff, the list being a superset. If pair returns the pair's weight (Lanes), it is stored in
// the list's slots (sweep_stored). store(rows, acc) writes the group's rows (GroupRows). Run by the
// calling thread (the RHS calls it per chunk inside its wavefront's OpenMP region, wavefront.hpp).
//
// Why the loop is an undeferred task (`omp task if (0)`: it runs at once, on the calling thread,
// also outside any parallel region, for 2-25 ns more than a plain call): GCC compiles the body of
// an OpenMP construct as a function of its own, and only there did it compile these loops well.
// Compiled in the function of its caller, GCC kept eight dead 64-byte stores of the partners'
// records per step of the force sweep, and every sweep ran 4-8 % slower (docs/performance.md,
// "Wavefront").
template <class Acc, std::size_t stride, class OwnFn, class PairFn, class StoreFn>
VDWSPH_INLINE inline void
sweep_candidates(LaneList &list, const PeriodicBox &box, const double *record, RecordStride<stride>,
                 GroupRange groups, OwnFn &&own, PairFn &&pair, StoreFn &&store) {
  constexpr bool stores =
      !std::is_void_v<decltype(pair(std::declval<Acc &>(), own(LaneIndex{}), LaneIndex{},
                                    QuadLanes(), Lanes(), Lanes(), Lanes(), LaneMask()))>;
  double *geometry = list.geometry.data();
#pragma omp task if (0) default(shared)
  for (std::size_t g = groups.begin; g < groups.end; ++g) {
    const auto [rows, mine_xy, slot0, steps] = detail::group_start(list, record, stride, g);
    const Lanes length = gather(list.length.data(), rows);
    const auto mine = own(rows);
    Acc acc{};
    LaneIndex j{};
    for (std::size_t t = 0; t < steps; ++t) {
      const std::size_t s = slot0 + t * lane_count;
      const auto [p, dx, dy] =
          detail::step_partners<stores, true>(list, box, record, stride, mine_xy, s, j);
      const LaneMask valid = Lanes(static_cast<double>(t)) < length;
      if constexpr (stores) {
        const Lanes w = pair(acc, mine, j, p, dx, dy, dx * dx + dy * dy, valid);
        w.copy_to(geometry + s, stdx::element_aligned);
      } else {
        pair(acc, mine, j, p, dx, dy, dx * dx + dy * dy, valid);
      }
    }
    store(detail::group_of(list, g, rows), acc);
  }
}

// Over the slots of `groups` that the density sweep of this evaluation filled: pair(acc, own, j,
// p, dx, dy, w); own, store and the task as above. `record` is the caller's own record with x, y
// first, the same values the density sweep read (so dx, dy are its bits), and p its first four
// fields.
template <class Acc, std::size_t stride, class OwnFn, class PairFn, class StoreFn>
VDWSPH_INLINE inline void
sweep_stored(const LaneList &list, const PeriodicBox &box, const double *record,
             RecordStride<stride>, GroupRange groups, OwnFn &&own, PairFn &&pair, StoreFn &&store) {
  const double *geometry = list.geometry.data();
#pragma omp task if (0) default(shared)
  for (std::size_t g = groups.begin; g < groups.end; ++g) {
    const auto [rows, mine_xy, slot0, steps] = detail::group_start(list, record, stride, g);
    const auto mine = own(rows);
    Acc acc{};
    LaneIndex j{};
    for (std::size_t t = 0; t < steps; ++t) {
      const std::size_t s = slot0 + t * lane_count;
      const auto [p, dx, dy] =
          detail::step_partners<true, false>(list, box, record, stride, mine_xy, s, j);
      pair(acc, mine, j, p, dx, dy, Lanes(geometry + s, stdx::element_aligned));
    }
    store(detail::group_of(list, g, rows), acc);
  }
}

} // namespace vdw
