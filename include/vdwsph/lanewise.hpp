// What the formulas templated on T (double, or the RHS engine's SIMD lane vector) share beyond
// arithmetic, written without naming a SIMD type: the installed headers that use it (kernel.hpp)
// stay free of the engine's types and of its -march, while the engine instantiates them for its
// lanes.
#pragma once

#include <type_traits>

namespace vdw {

// v where c is false, +0 where it is true: `c ? 0.0 : v` for one value (c a bool), and lane by
// lane for a lane vector and its mask, through the mask's where(), which argument-dependent lookup
// finds beside the SIMD type. A term masked off adds +0: an accumulator that starts at +0 never
// becomes -0 under round-to-nearest, so adding +0 or -0 leaves it bitwise unchanged, as skipping
// the term does.
template <class Mask, class V> [[gnu::always_inline]] inline V zero_where(const Mask &c, V v) {
  if constexpr (std::is_same_v<Mask, bool>) {
    return c ? V(0.0) : v;
  } else {
    where(c, v) = 0.0;
    return v;
  }
}

} // namespace vdw
