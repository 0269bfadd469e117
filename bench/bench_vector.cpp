// Benchmarks of the state vector's operations (serial_vector_ops.hpp): this project's compiled
// loops against SUNDIALS' own serial functions as Debian ships them (built without optimization),
// on vectors of 5 N entries, the state of N = 900, 3,600, 14,400 and 57,600 particles with the
// energy equation. Two operations: N_VLinearSum with general coefficients (the most frequent
// call of CVODE and ARKODE) and N_VWrmsNorm (their error and convergence tests).
//
// Threads: OpenMP's, from OMP_NUM_THREADS; only our elementwise loops of 2^15 entries and up use
// them. Output: --benchmark_out=F --benchmark_format=json.
#include "vdwsph/integrators/sundials_support.hpp"

#include <benchmark/benchmark.h>

#include <string>

namespace {

using namespace vdw;

struct Operands {
  SundialsContext ctx;
  SerialVector x, y, z; // our operations
  N_Vector lx, ly, lz;  // SUNDIALS' own
  explicit Operands(long n)
      : x(n, ctx), y(n, ctx), z(n, ctx), lx(N_VNew_Serial(n, ctx.get())),
        ly(N_VNew_Serial(n, ctx.get())), lz(N_VNew_Serial(n, ctx.get())) {
    for (long i = 0; i < n; ++i) {
      x.data()[i] = NV_Ith_S(lx, i) = 1.0 + 1e-6 * static_cast<double>(i);
      y.data()[i] = NV_Ith_S(ly, i) = 2.0 - 1e-7 * static_cast<double>(i);
    }
  }
  ~Operands() {
    for (N_Vector v : {lx, ly, lz})
      N_VDestroy_Serial(v);
  }
  Operands(const Operands &) = delete;
  Operands &operator=(const Operands &) = delete;
};

void bm_linear_sum(benchmark::State &st, long n, bool sundials) {
  Operands v(n);
  for (auto _ : st) {
    if (sundials)
      N_VLinearSum_Serial(0.3, v.lx, 0.7, v.ly, v.lz);
    else
      N_VLinearSum(0.3, v.x.get(), 0.7, v.y.get(), v.z.get());
    benchmark::ClobberMemory();
  }
  st.counters["entries_per_s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}

void bm_wrms_norm(benchmark::State &st, long n, bool sundials) {
  Operands v(n);
  double sum = 0.0;
  for (auto _ : st) {
    sum += sundials ? N_VWrmsNorm_Serial(v.lx, v.ly) : N_VWrmsNorm(v.x.get(), v.y.get());
    benchmark::DoNotOptimize(sum);
  }
  st.counters["entries_per_s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}

} // namespace

int main(int argc, char **argv) {
  benchmark::Initialize(&argc, argv);
  for (const int particles : {900, 3600, 14400, 57600}) {
    const long n = 5L * particles;
    const std::string suffix = "/N:" + std::to_string(particles);
    for (const bool sundials : {false, true}) {
      const std::string who = sundials ? "_sundials" : "_vdwsph";
      benchmark::RegisterBenchmark(("linear_sum" + who + suffix).c_str(), bm_linear_sum, n,
                                   sundials)
          ->UseRealTime()
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(("wrms_norm" + who + suffix).c_str(), bm_wrms_norm, n, sundials)
          ->UseRealTime()
          ->Unit(benchmark::kMicrosecond);
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
