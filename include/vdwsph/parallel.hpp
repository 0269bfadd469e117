// Loops over particles (the RHS's per-particle passes, the list layout, the N_Vector operations):
// split among the OpenMP threads with a static schedule when more than one is available, and run
// directly, with no OpenMP region, when only one is (OMP_NUM_THREADS=1, or inside a parallel
// region of the caller's, such as the stability study's one-core runs).
//
// Why not always a region: libgomp ends every parallel region, even a one-thread one, with a
// futex system call that wakes the team. On the development box, a virtual machine, a region
// around a trivial loop costs about 1.4 us with one thread (docs/performance.md, "Parallel
// regions"), and one RHS would open 10 to 15 of them. The pair sweeps run inside their wavefront's
// region (src/engine/wavefront.hpp; one per evaluation, two with ADKE's pilot sum), where each
// thread needs one anyway.
//
// The direct loop visits the indices in the order the one-thread static schedule does, so the
// results are the same bits; the reductions are of integers, exact in any order.
#pragma once

#include <algorithm>
#include <cstddef>
#include <type_traits>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace vdw {

// True when a loop here would be split among more than one thread.
inline bool threads_available() {
#ifdef _OPENMP
  return omp_get_max_threads() > 1 && !omp_in_parallel();
#else
  return false;
#endif
}

namespace detail {
// The direct loop, in a function of its own on its own copy of f, as the region's loop is (GCC
// outlines it): inlined beside the region it would share a closure whose address has escaped.
template <class F> [[gnu::noinline]] void serial_for(std::ptrdiff_t n, F f) {
  for (std::ptrdiff_t k = 0; k < n; ++k)
    f(k);
}
} // namespace detail

// f(k) for k = 0 ... n - 1.
template <class F> void parallel_for(std::ptrdiff_t n, F &&f) {
#ifdef _OPENMP
  if (threads_available()) {
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < n; ++k)
      f(k);
    return;
  }
#endif
  detail::serial_for(n, f);
}

// The smallest of init and f(k), k = 0 ... n - 1 (an integer: the index of a fault, say).
template <class T, class F> T parallel_min(std::ptrdiff_t n, T init, F &&f) {
  static_assert(std::is_integral_v<T>, "a floating-point reduction would depend on the threads");
  T least = init;
#ifdef _OPENMP
  if (threads_available()) {
#pragma omp parallel for schedule(static) reduction(min : least)
    for (std::ptrdiff_t k = 0; k < n; ++k)
      least = std::min(least, f(k));
    return least;
  }
#endif
  for (std::ptrdiff_t k = 0; k < n; ++k)
    least = std::min(least, f(k));
  return least;
}

// The sum of the integers f(k), k = 0 ... n - 1.
template <class T, class F> T parallel_count(std::ptrdiff_t n, F &&f) {
  static_assert(std::is_integral_v<T>, "a floating-point reduction would depend on the threads");
  T total = 0;
#ifdef _OPENMP
  if (threads_available()) {
#pragma omp parallel for schedule(static) reduction(+ : total)
    for (std::ptrdiff_t k = 0; k < n; ++k)
      total += f(k);
    return total;
  }
#endif
  for (std::ptrdiff_t k = 0; k < n; ++k)
    total += f(k);
  return total;
}

} // namespace vdw
