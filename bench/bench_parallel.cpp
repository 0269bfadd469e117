// What an OpenMP parallel region costs around a loop of one RHS's per-particle size (900
// entries): the loop in a region of its own (`#pragma omp parallel for`), the same loop through
// parallel_for (parallel.hpp: direct on one thread), and the loop alone. libgomp ends each region
// with a futex system call even with one thread; on a virtual machine that call dominates
// (docs/performance.md, "Parallel regions"). Threads: OMP_NUM_THREADS.
#include "vdwsph/parallel.hpp"

#include <benchmark/benchmark.h>

#include <vector>

namespace {

constexpr std::ptrdiff_t entries = 900;

void scale(std::vector<double> &a, std::ptrdiff_t k) {
  a[static_cast<std::size_t>(k)] *= 1.0000001;
}

void bm_region(benchmark::State &st) {
  std::vector<double> a(entries, 1.0);
  for (auto _ : st) {
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < entries; ++k)
      scale(a, k);
    benchmark::DoNotOptimize(a.data());
  }
}

void bm_parallel_for(benchmark::State &st) {
  std::vector<double> a(entries, 1.0);
  for (auto _ : st) {
    vdw::parallel_for(entries, [&](std::ptrdiff_t k) { scale(a, k); });
    benchmark::DoNotOptimize(a.data());
  }
}

void bm_loop(benchmark::State &st) {
  std::vector<double> a(entries, 1.0);
  for (auto _ : st) {
    for (std::ptrdiff_t k = 0; k < entries; ++k)
      scale(a, k);
    benchmark::DoNotOptimize(a.data());
  }
}

} // namespace

BENCHMARK(bm_region)->Name("region_900");
BENCHMARK(bm_parallel_for)->Name("parallel_for_900");
BENCHMARK(bm_loop)->Name("loop_900");
BENCHMARK_MAIN();
