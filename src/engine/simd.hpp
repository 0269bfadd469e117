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
// A term masked off in a lane adds +0 (zero_where, lanewise.hpp), which leaves a sum bitwise as
// skipping the term does.
//
// Engine only (src/engine/): lane_count depends on the -march of the engine's objects, so no
// installed header may include this one (tests/installed_headers.cmake checks it).
#pragma once

#include "vdwsph/box.hpp"
#include "vdwsph/lanewise.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <experimental/simd>
#include <type_traits>
#if defined(__AVX__)
#include <immintrin.h>
#endif

// The pair functions and these helpers must be inlined into the lane loops, where their lanes stay
// in registers (GCC otherwise calls some of them out of line): `[&](...) VDWSPH_INLINE { ... }`.
#define VDWSPH_INLINE __attribute__((always_inline))
// Seen by an installed header, it fails tests/installed_headers.cmake.
#define VDWSPH_ENGINE_HEADER 1

namespace vdw {

namespace stdx = std::experimental;

// 8 lanes with AVX-512 (x86-64-v4), 4 with AVX2 (x86-64-v3), 2 with the SSE2 baseline.
using Lanes = stdx::native_simd<double>;
using LaneMask = Lanes::mask_type;
inline constexpr std::size_t lane_count = Lanes::size();
// The particle (or partner) index of each lane.
using LaneIndex = std::array<std::int32_t, lane_count>;

VDWSPH_INLINE inline Lanes gather(const double *base, const LaneIndex &index) {
  return Lanes([&](auto l) { return base[index[l]]; });
}

// Four consecutive fields of a particle record (base + index * stride): one 32-byte load per lane
// and a 4 x 4 transpose instead of one load per field and lane. Exact: the values are moved, not
// computed.
struct QuadLanes {
  Lanes a, b, c, d;
};
#if defined(__AVX__)
namespace detail {
// Rows first..first+3 of the records, transposed: out[k] holds field k of the four rows (the
// AVX2 path of gather_quad; the AVX-512 one loads by halves instead).
VDWSPH_INLINE inline void transpose_quads(const double *base, std::size_t stride,
                                          const LaneIndex &index, std::size_t first,
                                          __m256d out[4]) {
  auto row = [&](std::size_t l) {
    return _mm256_loadu_pd(base + static_cast<std::size_t>(index[first + l]) * stride);
  };
  const __m256d r0 = row(0), r1 = row(1), r2 = row(2), r3 = row(3);
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  out[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
  out[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
  out[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
  out[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
}
} // namespace detail
#endif

// (native_simd<double> is as wide as the widest of these instruction sets the build targets.)
VDWSPH_INLINE inline QuadLanes gather_quad(const double *base, std::size_t stride,
                                           const LaneIndex &index) {
#if defined(__AVX512F__)
  static_assert(lane_count == 8);
  // The 8 records go into four registers by halves (lanes 0 | 2, 1 | 3, 4 | 6, 5 | 7: a 32-byte
  // load and a masked one into the upper half), so that one in-lane unpack and one shuffle of
  // 128-bit lanes put each field in lane order: 16 instructions, where two 4 x 4 transposes and
  // their concatenation took 32 (docs/performance.md, "Tenth stop"). The all-true zero-masked
  // forms compile to the plain instructions; the plain intrinsics pass _mm512_undefined_pd, which
  // GCC 12 reports as maybe-uninitialized.
  auto pair = [&](std::size_t l) {
    const __m256d lo = _mm256_loadu_pd(base + static_cast<std::size_t>(index[l]) * stride);
    const __m256d hi = _mm256_loadu_pd(base + static_cast<std::size_t>(index[l + 2]) * stride);
    return _mm512_mask_broadcast_f64x4(_mm512_maskz_broadcast_f64x4(0xFF, lo), 0xF0, hi);
  };
  const __m512d r0 = pair(0), r1 = pair(1), r2 = pair(4), r3 = pair(5);
  // t0 = (a0 a1 | c0 c1 | a2 a3 | c2 c3), t1 the same of b and d; t2, t3 those of lanes 4-7.
  const __m512d t0 = _mm512_maskz_unpacklo_pd(0xFF, r0, r1);
  const __m512d t1 = _mm512_maskz_unpackhi_pd(0xFF, r0, r1);
  const __m512d t2 = _mm512_maskz_unpacklo_pd(0xFF, r2, r3);
  const __m512d t3 = _mm512_maskz_unpackhi_pd(0xFF, r2, r3);
  auto lanes = [](__m512d x, __m512d y, auto select) {
    return Lanes(_mm512_maskz_shuffle_f64x2(0xFF, x, y, decltype(select)::value));
  };
  using even = std::integral_constant<int, 0x88>; // 128-bit lanes 0, 2 of x, then of y
  using odd = std::integral_constant<int, 0xDD>;  // lanes 1, 3
  return {lanes(t0, t2, even{}), lanes(t1, t3, even{}), lanes(t0, t2, odd{}), lanes(t1, t3, odd{})};
#elif defined(__AVX__)
  static_assert(lane_count == 4);
  __m256d f[4];
  detail::transpose_quads(base, stride, index, 0, f);
  return {Lanes(f[0]), Lanes(f[1]), Lanes(f[2]), Lanes(f[3])};
#else
  auto field = [&](std::size_t k) {
    return Lanes([&](auto l) { return base[static_cast<std::size_t>(index[l]) * stride + k]; });
  };
  return {field(0), field(1), field(2), field(3)};
#endif
}

// The minimum image of PeriodicBox::min_image_near, lane by lane (and of one value, for the code
// that handles the last few particles one by one).
inline double min_image_near(const PeriodicBox &box, double d) { return box.min_image_near(d); }
VDWSPH_INLINE inline Lanes min_image_near(const PeriodicBox &box, const Lanes &d) {
  const double half = 0.5 * box.L;
  Lanes r = d;
  where(d > half, r) = d - box.L;
  where(d < -half, r) = d + box.L;
  return r;
}

inline double lane_sqrt(double v) { return std::sqrt(v); }
VDWSPH_INLINE inline Lanes lane_sqrt(const Lanes &v) {
#if defined(__AVX512F__)
  // The same vsqrtpd; the zero-masked form avoids _mm512_undefined_pd, which GCC 12 reports as
  // maybe-uninitialized inside stdx::sqrt.
  return Lanes(_mm512_maskz_sqrt_pd(0xFF, static_cast<__m512d>(v)));
#else
  return stdx::sqrt(v);
#endif
}

} // namespace vdw
