// An allocator for the buffers that the pair loops read as whole vectors (lane_pairs.hpp: the
// slots' partners and weights; rhs.hpp: the partner records): 64-byte (cache-line) alignment,
// which std::allocator does not give (glibc's malloc returns addresses 16 bytes past a line).
// Unaligned, every 64-byte lane vector of the weights and every other 32-byte record quad
// (simd.hpp: gather_quad) spans two cache lines, and a load that splits is two accesses. Aligned,
// the RHS is 2-4 % faster for N <= 14,400 and the same at 57,600 (docs/performance.md, "Memory
// layout"); the values, and so every result, are the same bits.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace vdw {

template <class T> struct CacheAligned {
  using value_type = T;
  static constexpr std::size_t alignment = 64;
  CacheAligned() = default;
  template <class U> constexpr CacheAligned(const CacheAligned<U> &) noexcept {}
  T *allocate(std::size_t n) {
    return static_cast<T *>(::operator new (n * sizeof(T), std::align_val_t{alignment}));
  }
  void deallocate(T *p, std::size_t) noexcept {
    ::operator delete (p, std::align_val_t{alignment});
  }
  template <class U> bool operator==(const CacheAligned<U> &) const noexcept { return true; }
};

// A std::vector whose data() is cache-line aligned.
template <class T> using AlignedVector = std::vector<T, CacheAligned<T>>;

} // namespace vdw
