// SIMD lanes for the pair loops: one lane per particle row, so that each row is still summed
// term by term in its own list order, exactly as a scalar loop sums it.
//
// Why lanes across rows and not within a row: a vector reduction inside one row would split the
// row's sum into partial sums, whose grouping would depend on where a partner sits in the row
// (and so on the skin, which adds candidates the cutoff then drops). Across rows, lane l of every
// operation is the scalar operation of row l (IEEE add, multiply, divide and square root are
// correctly rounded in vector registers too), so the result is bitwise that of the scalar loop
// for any lane width. The build must not contract a * b + c into fused multiply-adds differently
// in scalar and vector code: CMakeLists.txt sets -ffp-contract=off.
//
// A term masked off in a lane adds +0 (zero_where): an accumulator that starts at +0 never
// becomes -0 under round-to-nearest, so adding +0 or -0 leaves it bitwise unchanged, as skipping
// the term does.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <experimental/simd>

namespace vdw {

namespace stdx = std::experimental;

// 4 lanes with AVX2 (x86-64-v3), 2 with the SSE2 baseline.
using Lanes = stdx::native_simd<double>;
using LaneMask = Lanes::mask_type;
inline constexpr std::size_t lane_count = Lanes::size();
// The particle (or partner) index of each lane.
using LaneIndex = std::array<std::int32_t, lane_count>;

inline Lanes gather(const double *base, const LaneIndex &index) {
  return Lanes([&](auto l) { return base[index[l]]; });
}

// The pair functions must be inlined into the lane loop, where their lanes stay in registers
// (GCC otherwise calls the larger ones out of line): `[&](...) VDWSPH_INLINE { ... }`.
#define VDWSPH_INLINE __attribute__((always_inline))

// v where c is false, +0 where it is true: the scalar code's `c ? 0.0 : v`, lane by lane.
inline double zero_where(bool c, double v) { return c ? 0.0 : v; }
inline Lanes zero_where(const LaneMask &c, Lanes v) {
  where(c, v) = 0.0;
  return v;
}

inline double lane_sqrt(double v) { return std::sqrt(v); }
inline Lanes lane_sqrt(const Lanes &v) { return stdx::sqrt(v); }

} // namespace vdw
