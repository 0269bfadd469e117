// What memory costs a sweep at large N: the same K consecutive chunks of the wavefront
// (RhsEngine::chunk_plan(), chunks in the middle of the internal order, in the drop's bulk) timed
//   cold  inside a whole sweep of the phase (the sweep runs up to them, times them, and goes on),
//         where their slots come from memory and their partners' records from wherever the sweep
//         left them, as in every evaluation;
//   warm  repeated on their own, so that their slots and records stay in cache once K chunks fit.
// The ratio cold / warm is the part of the sweep's time that is memory; K sets the warm working
// set (about 370 kB of slots a chunk at N = 57,600 in the paper's setting: K = 2 fits a 1 MiB L2).
// Rounds alternate cold and warm, so that the machine's slow phases meet both; prints the median
// and quartiles of the per-round ratios, one JSON object per line (docs/performance.md, "Where the
// large-N cost is").
//
//   cache_penalty [S] [ROUNDS] [K ...]     (default S = 8: N = 57,600; 15 rounds; K = 2 8 32)
//
// One thread is the setting of the measurement: run it with OMP_NUM_THREADS=1.
#include "bench_scene.hpp"
#include "engine/rhs_engine.hpp"
#include "paired_stats.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
using vdw::bench::quantile;
using Phase = vdw::RhsEngine::Phase;

int positive(const char *arg, const char *what) {
  return vdw::bench::positive_argument("cache_penalty", arg, what);
}

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

} // namespace

int main(int argc, char **argv) try {
  const int scale = argc > 1 ? positive(argv[1], "S") : 8;
  const int rounds = argc > 2 ? positive(argv[2], "ROUNDS") : 15;
  std::vector<std::size_t> windows;
  for (int a = 3; a < argc; ++a)
    windows.push_back(static_cast<std::size_t>(positive(argv[a], "K")));
  if (windows.empty())
    windows = {2, 8, 32};
  auto scene = vdw::bench::make_scene(scale);
  auto &rhs = *scene.rhs;
  const double *y = scene.init.y.data();
  std::vector<double> ydot(scene.init.y.size());
  rhs.evaluate(0.0, y, ydot.data());
  for (const Phase p : {Phase::density, Phase::gradients, Phase::forces})
    engine_of(rhs).run_phase(p, y, ydot.data());
  const std::size_t n = engine_of(rhs).chunk_plan().chunks();
  const char *names[] = {"density", "gradients", "forces"};
  for (const std::size_t k : windows) {
    if (k > n)
      throw std::invalid_argument("cache_penalty: K = " + std::to_string(k) + " exceeds the " +
                                  std::to_string(n) +
                                  " chunks of N = " + std::to_string(scene.init.mass.size()));
    const std::size_t c0 = (n - k) / 2, c1 = c0 + k;
    const int reps = static_cast<int>(std::max<std::size_t>(1, n / k));
    int name = 0;
    for (const Phase p : {Phase::density, Phase::gradients, Phase::forces}) {
      std::vector<double> cold, warm, ratio;
      for (int r = 0; r < rounds; ++r) {
        engine_of(rhs).run_phase_on_chunks(p, 0, c0, ydot.data());
        const auto t0 = Clock::now();
        engine_of(rhs).run_phase_on_chunks(p, c0, c1, ydot.data());
        const auto t1 = Clock::now();
        engine_of(rhs).run_phase_on_chunks(p, c1, n, ydot.data());
        engine_of(rhs).run_phase_on_chunks(p, c0, c1, ydot.data()); // brings them into cache
        const auto t2 = Clock::now();
        for (int q = 0; q < reps; ++q)
          engine_of(rhs).run_phase_on_chunks(p, c0, c1, ydot.data());
        const auto t3 = Clock::now();
        cold.push_back(seconds(t0, t1));
        warm.push_back(seconds(t2, t3) / reps);
        ratio.push_back(cold.back() / warm.back());
      }
      std::printf("{\"n\": %zu, \"phase\": \"%s\", \"K\": %zu, \"chunks\": %zu, "
                  "\"cold_us_per_chunk\": %.4g, \"warm_us_per_chunk\": %.4g, "
                  "\"cold_over_warm_median\": %.4f, \"q1\": %.4f, \"q3\": %.4f}\n",
                  scene.init.mass.size(), names[name++], k, n,
                  quantile(cold, 0.5) / static_cast<double>(k) * 1e6,
                  quantile(warm, 0.5) / static_cast<double>(k) * 1e6, quantile(ratio, 0.5),
                  quantile(ratio, 0.25), quantile(ratio, 0.75));
      std::fflush(stdout);
    }
  }
  return 0;
} catch (const std::exception &e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
}
