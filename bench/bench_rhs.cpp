// Benchmarks of the SPH right-hand side (paper Eqs. 10-24) and of one step of each integrator, on
// the default drop scaled at fixed lattice spacing: nx = ny = 30 s and L = 60 s for s = 1, 2, 4, 8
// (N = 900, 3,600, 14,400, 57,600), so the liquid fraction of the box and every smoothing length
// stay those of cases/default_drop.toml. The state is perturbed as in tests/scene_fixture.hpp
// (jittered lattice, random velocities and internal energies), so every term does real work and the
// steps move particles across cells.
//
// Threads: OpenMP's, from OMP_NUM_THREADS (scripts/bench.sh runs 1 and 2). Times are wall times
// (UseRealTime). Counters: N; pairs = ordered pairs (i, j), i != j, with r_ij < max(h_ij, H_ij)
// in one RHS (SphRhs::interacting_pairs); pairs_per_s = pairs of every RHS evaluated per second;
// for the steps also rhs_per_step and steps_per_s. Output: --benchmark_out=F
// --benchmark_format=json.
#include "bench_scene.hpp"
#include "engine/rhs_engine.hpp"

#include "vdwsph/integrators/sundials_integrators.hpp"
#include "vdwsph/integrators/verlet_pc.hpp"
#include "vdwsph/rhs.hpp"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

using namespace vdw;
using vdw::bench::make_scene;
using vdw::bench::Scene;

// One scene per size and kernel, built once (set_uniform_temperature is an RHS evaluation).
Scene &scene(int scale, const std::string &kernel = "lucy") {
  static std::map<std::pair<int, std::string>, Scene> scenes;
  const auto key = std::make_pair(scale, kernel);
  auto it = scenes.find(key);
  if (it == scenes.end())
    it = scenes.emplace(key, make_scene(scale, kernel)).first;
  return it->second;
}

void set_common_counters(benchmark::State &st, const Scene &s, double rhs_per_iteration) {
  const auto pairs = static_cast<double>(s.rhs->interacting_pairs());
  st.counters["N"] = static_cast<double>(s.rhs->layout().n);
  st.counters["pairs"] = pairs;
  st.counters["pairs_per_s"] =
      benchmark::Counter(pairs * rhs_per_iteration * static_cast<double>(st.iterations()),
                         benchmark::Counter::kIsRate);
}

// The whole RHS, as the integrators call it: on one state the candidate list is reused at every
// call (the least a call costs); with `fresh` it is rebuilt at every call (the most).
void bm_rhs(benchmark::State &st, int scale, bool fresh, const std::string &kernel) {
  auto &s = scene(scale, kernel);
  s.rhs->set_rebuild_every_call(fresh);
  std::vector<double> ydot(s.init.y.size());
  s.rhs->evaluate(0.0, s.init.y.data(), ydot.data()); // warm-up: buffers sized, caches filled
  const auto builds_before = s.rhs->neighbor_builds();
  for (auto _ : st) {
    s.rhs->evaluate(0.0, s.init.y.data(), ydot.data());
    benchmark::DoNotOptimize(ydot.data());
    benchmark::ClobberMemory();
  }
  s.rhs->set_rebuild_every_call(false);
  set_common_counters(st, s, 1.0);
  st.counters["list_builds"] =
      benchmark::Counter(static_cast<double>(s.rhs->neighbor_builds() - builds_before),
                         benchmark::Counter::kAvgIterations);
}

// One phase alone, on the outputs of a full evaluation of the same state.
void bm_phase(benchmark::State &st, int scale, RhsEngine::Phase phase) {
  auto &s = scene(scale);
  std::vector<double> ydot(s.init.y.size());
  s.rhs->evaluate(0.0, s.init.y.data(), ydot.data());
  for (auto _ : st) {
    engine_of(*s.rhs).run_phase(phase, s.init.y.data(), ydot.data());
    benchmark::DoNotOptimize(ydot.data());
    benchmark::ClobberMemory();
  }
  set_common_counters(st, s, 1.0);
}

// One step of an integrator (fixed dt for verlet-pc and erk; cvode takes its own steps, so each
// iteration advances by the case's dt and the counters give the steps and RHS calls it took).
// The integrator is built outside the timed loop, from the scene's initial state each time.
void bm_step(benchmark::State &st, int scale, const std::string &integrator) {
  auto &s = scene(scale);
  TimeSpec spec = s.c.time;
  std::unique_ptr<TimeIntegrator> ti;
  if (integrator == "verlet-pc") {
    ti = std::make_unique<VerletPC>(*s.rhs, s.init.y, 0.0, spec.dt);
  } else {
    spec.integrator = find_integrator(integrator).value();
    ti = make_integrator(spec, *s.rhs, s.init.y, 0.0);
  }
  ti->advance(spec.dt); // warm-up step (SUNDIALS allocates its workspace on the first)
  const auto before = ti->stats();
  const auto builds_before = s.rhs->neighbor_builds();
  double t = ti->time();
  for (auto _ : st) {
    t += spec.dt;
    ti->advance(t);
  }
  const auto after = ti->stats();
  const auto steps = static_cast<double>(after.steps - before.steps);
  const auto calls = static_cast<double>(after.rhs_evaluations - before.rhs_evaluations);
  const double its = static_cast<double>(st.iterations());
  set_common_counters(st, s, its > 0 ? calls / its : 0.0);
  st.counters["rhs_per_step"] = steps > 0 ? calls / steps : 0.0;
  st.counters["list_builds_per_step"] =
      steps > 0 ? static_cast<double>(s.rhs->neighbor_builds() - builds_before) / steps : 0.0;
  st.counters["steps_per_s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
}

} // namespace

int main(int argc, char **argv) {
  benchmark::Initialize(&argc, argv);
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  benchmark::AddCustomContext("omp_threads", std::to_string(threads));
  const char *wait = std::getenv("OMP_WAIT_POLICY");
  benchmark::AddCustomContext("omp_wait_policy", wait ? wait : "(default)");
  const std::vector<std::pair<const char *, RhsEngine::Phase>> phases{
      {"neighbors", RhsEngine::Phase::neighbors},
      {"density", RhsEngine::Phase::density},
      {"gradients", RhsEngine::Phase::gradients},
      {"forces", RhsEngine::Phase::forces}};
  for (int scale : {1, 2, 4, 8}) {
    const std::string n = "/N:" + std::to_string(900 * scale * scale);
    for (const auto &[name, phase] : phases)
      benchmark::RegisterBenchmark((std::string("phase_") + name + n).c_str(), bm_phase, scale,
                                   phase)
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
    for (bool fresh : {false, true})
      benchmark::RegisterBenchmark(((fresh ? "rhs_fresh" : "rhs") + n).c_str(), bm_rhs, scale,
                                   fresh, std::string("lucy"))
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
    // The same state with kernel.type = "wendland-c2" (docs/pairing.md): the kernel's own cost.
    benchmark::RegisterBenchmark(("rhs_wendland" + n).c_str(), bm_rhs, scale, false,
                                 std::string("wendland-c2"))
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    for (const char *integrator : {"verlet-pc", "erk", "cvode-adams", "cvode-bdf"})
      benchmark::RegisterBenchmark((std::string("step_") + integrator + n).c_str(), bm_step, scale,
                                   std::string(integrator))
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
