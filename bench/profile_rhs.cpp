// A fixed amount of RHS work for instruction counting (callgrind), where the benchmark's
// variable iteration counts would not do:
//
//   profile_rhs SCALE COUNT MODE [--fill-box]   (N = 900 SCALE^2, COUNT repetitions of MODE)
//     rhs        evaluate() on the scene's state (the candidate list is reused: it still holds)
//     rhs_fresh  the same with the list rebuilt at every call (SphRhs::set_rebuild_every_call)
//     neighbors | density | gradients | forces   RhsEngine::run_phase after one evaluate()
//     verlet     COUNT Verlet-PC steps from the scene's state (one RHS each; the state moves)
//   --fill-box   the scene without an edge (bench_scene.hpp, Fill::box) instead of the drop
//
// Only the repeated part is instrumented (valgrind --tool=callgrind --instr-atstart=no), so the
// scene setup is not counted; scripts/bench.sh --callgrind runs it.
#include "bench_scene.hpp"
#include "engine/rhs_engine.hpp"

#include "vdwsph/integrators/verlet_pc.hpp"

#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

int main(int argc, char **argv) {
  if (argc != 4 && !(argc == 5 && std::string(argv[4]) == "--fill-box")) {
    std::fprintf(stderr, "usage: profile_rhs SCALE COUNT "
                         "rhs|rhs_fresh|neighbors|density|gradients|forces|verlet [--fill-box]\n");
    return 2;
  }
  const auto fill = argc == 5 ? vdw::bench::Fill::box : vdw::bench::Fill::drop;
  const int scale = std::stoi(argv[1]);
  const int count = std::stoi(argv[2]);
  const std::string mode = argv[3];
  const std::map<std::string, vdw::RhsEngine::Phase> phases{
      {"neighbors", vdw::RhsEngine::Phase::neighbors},
      {"density", vdw::RhsEngine::Phase::density},
      {"gradients", vdw::RhsEngine::Phase::gradients},
      {"forces", vdw::RhsEngine::Phase::forces}};
  if (mode != "rhs" && mode != "rhs_fresh" && mode != "verlet" && !phases.count(mode))
    throw std::invalid_argument(
        "profile_rhs: unknown mode '" + mode +
        "'; allowed: rhs, rhs_fresh, neighbors, density, gradients, forces, verlet");
  auto s = vdw::bench::make_scene(scale, "lucy", fill);
  auto &rhs = *s.rhs;
  std::vector<double> ydot(s.init.y.size());
  rhs.set_rebuild_every_call(mode == "rhs_fresh");
  rhs.evaluate(0.0, s.init.y.data(), ydot.data());
  if (mode == "verlet") {
    vdw::VerletPC vp(rhs, s.init.y, 0.0, s.c.time.dt);
    CALLGRIND_START_INSTRUMENTATION;
    for (int k = 0; k < count; ++k)
      vp.step();
    CALLGRIND_STOP_INSTRUMENTATION;
  } else {
    CALLGRIND_START_INSTRUMENTATION;
    for (int k = 0; k < count; ++k) {
      if (mode == "rhs" || mode == "rhs_fresh")
        rhs.evaluate(0.0, s.init.y.data(), ydot.data());
      else
        engine_of(rhs).run_phase(phases.at(mode), s.init.y.data(), ydot.data());
    }
    CALLGRIND_STOP_INSTRUMENTATION;
  }
  double checksum = 0;
  for (double v : ydot)
    checksum += v;
  std::printf("N %td, %d x %s, pairs %lld, list builds %lld, sum(ydot) %.17g\n", rhs.layout().n,
              count, mode.c_str(), static_cast<long long>(rhs.interacting_pairs()),
              static_cast<long long>(rhs.neighbor_builds()), checksum);
  return 0;
}
