// The cost-per-particle target (docs/performance.md, "Targets") as one paired measurement:
// SphRhs::evaluate on the benchmark scene at N = 900 and at N = 900 S^2, in alternating blocks of
// about equal wall time (S^2 evaluations of the small scene, then one of the large), so that the
// slow phases of a shared machine, which last seconds and slow both sizes alike, fall into both
// halves of a block. A separate benchmark run per size takes its two medians minutes apart, in
// whichever phases they happen to meet, and its ratio moves by several per cent between runs.
//
//   scaling_ratio [S] [BLOCKS] [--phases] [--fill-box]   (default S = 8: N = 57,600; 40 blocks)
//
// Prints, per block, the ratio (t_large / N_large) / (t_small / 900) summarized as median and
// quartiles, beside the medians of the two times, the interacting pairs per particle of each scene
// and the median ratio per pair; one JSON object on stdout. --fill-box runs the scene without an
// edge (bench_scene.hpp, Fill::box), whose pairs per particle do not grow with N. With --phases,
// the same for each phase of the RHS (RhsEngine::run_phase: density, gradients, forces), run one
// after another on each scene in each block, and for evaluate() after them. One thread is the
// target's setting: run it with OMP_NUM_THREADS=1.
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

int positive(const char *arg, const char *what) {
  return vdw::bench::positive_argument("scaling_ratio", arg, what);
}

using Scene = vdw::bench::Scene;
using Phase = vdw::RhsEngine::Phase;

// Per block and phase (density, gradients, forces, then a whole evaluate()): the per-particle
// ratio.
void phase_ratios(Scene &small, Scene &large, int scale, int blocks) {
  std::vector<double> ds(small.init.y.size()), dl(large.init.y.size());
  auto sequence = [](Scene &s, std::vector<double> &d, double *t) {
    const double *y = s.init.y.data();
    s.rhs->evaluate(0.0, y, d.data());
    int k = 0;
    for (const Phase p : {Phase::density, Phase::gradients, Phase::forces}) {
      const auto t0 = Clock::now();
      engine_of(*s.rhs).run_phase(p, y, d.data());
      t[k++] += std::chrono::duration<double>(Clock::now() - t0).count();
    }
    const auto t0 = Clock::now();
    s.rhs->evaluate(0.0, y, d.data());
    t[k] += std::chrono::duration<double>(Clock::now() - t0).count();
  };
  double warm[4] = {};
  for (int k = 0; k < 3; ++k) {
    sequence(small, ds, warm);
    sequence(large, dl, warm);
  }
  const int per_block = scale * scale;
  const double per_particle = static_cast<double>(small.init.mass.size()) /
                              static_cast<double>(large.init.mass.size()) * per_block;
  std::vector<double> ratio[4], t_small[4], t_large[4];
  for (int b = 0; b < blocks; ++b) {
    double ts[4] = {}, tl[4] = {};
    for (int k = 0; k < per_block; ++k)
      sequence(small, ds, ts);
    sequence(large, dl, tl);
    for (int p = 0; p < 4; ++p) {
      ratio[p].push_back(tl[p] / ts[p] * per_particle);
      t_small[p].push_back(ts[p] / per_block * 1e3);
      t_large[p].push_back(tl[p] * 1e3);
    }
  }
  const char *names[] = {"density", "gradients", "forces", "rhs"};
  for (int p = 0; p < 4; ++p)
    std::printf("{\"phase\": \"%s\", \"n_small\": %zu, \"n_large\": %zu, \"blocks\": %d, "
                "\"small_ms_median\": %.5g, \"large_ms_median\": %.5g, "
                "\"per_particle_ratio_median\": %.4f, \"per_particle_ratio_q1\": %.4f, "
                "\"per_particle_ratio_q3\": %.4f}\n",
                names[p], small.init.mass.size(), large.init.mass.size(), blocks,
                quantile(t_small[p], 0.5), quantile(t_large[p], 0.5), quantile(ratio[p], 0.5),
                quantile(ratio[p], 0.25), quantile(ratio[p], 0.75));
}

} // namespace

int main(int argc, char **argv) try {
  std::vector<const char *> numbers;
  bool phases = false;
  auto fill = vdw::bench::Fill::drop;
  for (int a = 1; a < argc; ++a) {
    if (std::string(argv[a]) == "--phases")
      phases = true;
    else if (std::string(argv[a]) == "--fill-box")
      fill = vdw::bench::Fill::box;
    else
      numbers.push_back(argv[a]);
  }
  const int scale = numbers.size() > 0 ? positive(numbers[0], "S") : 8;
  const int blocks = numbers.size() > 1 ? positive(numbers[1], "BLOCKS") : 40;
  auto small = vdw::bench::make_scene(1, "lucy", fill);
  auto large = vdw::bench::make_scene(scale, "lucy", fill);
  if (phases) {
    phase_ratios(small, large, scale, blocks);
    return 0;
  }
  std::vector<double> ds(small.init.y.size()), dl(large.init.y.size());
  auto eval_small = [&] { small.rhs->evaluate(0.0, small.init.y.data(), ds.data()); };
  auto eval_large = [&] { large.rhs->evaluate(0.0, large.init.y.data(), dl.data()); };
  for (int k = 0; k < 3; ++k) { // warm-up: lists built, buffers sized, caches filled
    eval_small();
    eval_large();
  }
  const int per_block = scale * scale;
  const double n_small = static_cast<double>(small.init.mass.size());
  const double n_large = static_cast<double>(large.init.mass.size());
  std::vector<double> t_small, t_large, ratio;
  for (int b = 0; b < blocks; ++b) {
    const auto t0 = Clock::now();
    for (int k = 0; k < per_block; ++k)
      eval_small();
    const auto t1 = Clock::now();
    eval_large();
    const auto t2 = Clock::now();
    const double s = std::chrono::duration<double>(t1 - t0).count() / per_block;
    const double l = std::chrono::duration<double>(t2 - t1).count();
    t_small.push_back(s * 1e3);
    t_large.push_back(l * 1e3);
    ratio.push_back((l / n_large) / (s / n_small));
  }
  const double pairs_small = static_cast<double>(small.rhs->interacting_pairs()) / n_small;
  const double pairs_large = static_cast<double>(large.rhs->interacting_pairs()) / n_large;
  std::printf("{\"scene\": \"%s\", \"n_small\": %.0f, \"n_large\": %.0f, \"blocks\": %d,\n"
              " \"small_ms_median\": %.5g, \"large_ms_median\": %.5g,\n"
              " \"per_particle_ratio_median\": %.4f, \"per_particle_ratio_q1\": %.4f, "
              "\"per_particle_ratio_q3\": %.4f,\n"
              " \"pairs_per_particle_small\": %.2f, \"pairs_per_particle_large\": %.2f, "
              "\"per_pair_ratio_median\": %.4f,\n"
              " \"list_builds_small\": %lld, \"list_builds_large\": %lld}\n",
              fill == vdw::bench::Fill::box ? "fill-box" : "drop", n_small, n_large, blocks,
              quantile(t_small, 0.5), quantile(t_large, 0.5), quantile(ratio, 0.5),
              quantile(ratio, 0.25), quantile(ratio, 0.75), pairs_small, pairs_large,
              quantile(ratio, 0.5) * pairs_small / pairs_large,
              static_cast<long long>(small.rhs->neighbor_list_builds().total),
              static_cast<long long>(large.rhs->neighbor_list_builds().total));
  return 0;
} catch (const std::exception &e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
}
