// No heap allocation inside the RHS once its buffers have their size: every global operator new
// (all threads, OpenMP workers included) is counted while evaluate() runs, for a reused list, for a
// list rebuilt from scratch, and for a moving state that triggers rebuilds.
#define BOOST_TEST_MODULE rhs_allocation
#include <boost/test/unit_test.hpp>

#include "scene_fixture.hpp"

#include "engine/aligned.hpp"

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
} // namespace

void *operator new(std::size_t size) {
  if (counting.load(std::memory_order_relaxed))
    allocations.fetch_add(1, std::memory_order_relaxed);
  if (void *p = std::malloc(size ? size : 1))
    return p;
  throw std::bad_alloc();
}
void *operator new[](std::size_t size) { return operator new(size); }
// Not inlined: GCC would otherwise see free() applied to what it knows as operator new's result
// and warn (-Wmismatched-new-delete), though this operator new does return malloc's pointer.
[[gnu::noinline]] void operator delete(void *p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void *p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void *p, std::size_t) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void *p, std::size_t) noexcept { std::free(p); }
// The aligned forms, which the lane buffers use (aligned.hpp).
void *operator new(std::size_t size, std::align_val_t align) {
  if (counting.load(std::memory_order_relaxed))
    allocations.fetch_add(1, std::memory_order_relaxed);
  const auto a = static_cast<std::size_t>(align);
  if (void *p = std::aligned_alloc(a, (size + a - 1) / a * a)) // a multiple of the alignment
    return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void *p, std::align_val_t) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void *p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

using namespace vdw;
using vdw::test::perturbed_scene;

namespace {

long allocations_in(SphRhs &rhs, const std::vector<double> &y, std::vector<double> &ydot) {
  allocations = 0;
  counting = true;
  rhs.evaluate(0.0, y.data(), ydot.data());
  counting = false;
  return allocations.load();
}

} // namespace

BOOST_AUTO_TEST_CASE(counter_sees_allocations) { // the replacement is active: the test can fail
  counting = true;
  auto *v = new std::vector<double>(10);
  counting = false;
  delete v;
  BOOST_TEST(allocations.load() >= 2);
}

BOOST_AUTO_TEST_CASE(counter_sees_aligned_allocations) {
  counting = true;
  auto *v = new AlignedVector<double>(10);
  counting = false;
  const bool aligned = reinterpret_cast<std::uintptr_t>(v->data()) % 64 == 0;
  delete v;
  BOOST_TEST(allocations.load() >= 2);
  BOOST_TEST(aligned);
}

BOOST_AUTO_TEST_CASE(evaluate_does_not_allocate) {
  auto s = perturbed_scene();
  std::vector<double> ydot(s.init.y.size());
  // Warm-up: the first calls size the lists and the per-thread scratch.
  s.rhs.evaluate(0.0, s.init.y.data(), ydot.data());
  s.rhs.set_rebuild_every_call(true);
  s.rhs.evaluate(0.0, s.init.y.data(), ydot.data());
  s.rhs.set_rebuild_every_call(false);
  BOOST_TEST(allocations_in(s.rhs, s.init.y, ydot) == 0); // list reused

  s.rhs.set_rebuild_every_call(true);
  const auto builds = s.rhs.neighbor_builds();
  BOOST_TEST(allocations_in(s.rhs, s.init.y, ydot) == 0); // sort and list built from scratch
  BOOST_TEST(s.rhs.neighbor_builds() > builds);
  s.rhs.set_rebuild_every_call(false);

  // A small uniform shift per call (no density change: the same list sizes) crosses the skin
  // after a few calls; rebuilds of a list that does not grow reuse its buffers.
  auto y = s.init.y;
  const auto before = s.rhs.neighbor_builds();
  long total = 0;
  for (int c = 0; c < 10; ++c) {
    StateView v(y.data(), s.rhs.layout());
    v.x.array() += 0.05;
    total += allocations_in(s.rhs, y, ydot);
  }
  BOOST_TEST(s.rhs.neighbor_builds() > before);
  BOOST_TEST(total == 0);
}
