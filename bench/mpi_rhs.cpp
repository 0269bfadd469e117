// The decomposed right-hand side's cost (docs/mpi.md, "Scaling"): a case's initial state,
// perturbed as the tests' scenes are (random velocities), partitioned over the ranks; then K
// evaluations, each timed as the slowest rank's, with the halo it needed and the bytes it sent.
//   mpirun -np P bench_mpi_rhs CASE [--set section.key=value ...] [--evals K] [--serial]
// --serial also times the serial SphRhs on the whole scene (rank 0) for the same state. Prints one
// JSON object (rank 0). Built with -DVDWSPH_MPI=ON.
#include "mpi/distributed_rhs.hpp"
#include "vdwsph/case.hpp"
#include "vdwsph/initial_conditions.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <random>
#include <string>
#include <vector>

using namespace vdw;

namespace {
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
} // namespace

int main(int argc, char **argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int status = 0;
  try {
    std::string file;
    std::vector<std::string> sets;
    int evals = 5;
    bool serial = false;
    for (int a = 1; a < argc; ++a) {
      const std::string arg = argv[a];
      if (arg == "--set" && a + 1 < argc)
        sets.emplace_back(argv[++a]);
      else if (arg == "--evals" && a + 1 < argc)
        evals = std::max(1, std::stoi(argv[++a]));
      else if (arg == "--serial")
        serial = true;
      else if (file.empty())
        file = arg;
      else
        throw CaseError("bench_mpi_rhs: unexpected argument '" + arg + "'");
    }
    if (file.empty())
      throw CaseError("usage: bench_mpi_rhs CASE [--set k=v ...] [--evals K] [--serial]");
    const Case c = load_case(file, sets);
    InitialState init = square_lattice(c);
    const std::size_t n = init.mass.size();
    // The energy block from T0 at the lattice's density: the initial state of a run without its
    // serial density sum (rho = m / dx^2, the lattice's), enough for timing.
    StateView v(init.y.data(), StateLayout{static_cast<std::ptrdiff_t>(n), c.model.energy});
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double rho0 = init.mass[0] / (c.lattice.spacing * c.lattice.spacing);
    for (Eigen::Index i = 0; i < v.x.size(); ++i) {
      v.vx[i] = 0.1 * u(rng), v.vy[i] = 0.1 * u(rng);
      if (v.u.size())
        v.u[i] = c.model.eos.kB * c.T0 - c.model.eos.alpha * rho0;
    }
    const std::span<const double> xs(init.y.data(), n), ys(init.y.data() + n, n);
    const std::vector<double> weight = mpi::pair_weights(c.model.box, xs, ys, c.model.H0);
    mpi::DistributedRhs d(MPI_COMM_WORLD, c.model, init.mass,
                          mpi::bisect(c.model.box, xs, ys, weight, size));
    const auto &ids = d.owned();
    const auto nb = static_cast<std::size_t>(d.layout().blocks());
    std::vector<double> y(ids.size() * nb), f(y.size());
    for (std::size_t b = 0; b < nb; ++b)
      for (std::size_t k = 0; k < ids.size(); ++k)
        y[b * ids.size() + k] = init.y[b * n + static_cast<std::size_t>(ids[k])];
    // The first call may redo itself with a higher lambda cap; the timed ones use the measured one.
    d.evaluate(0.0, y.data(), f.data());
    d.evaluate(0.0, y.data(), f.data());
    const auto before = d.traffic();
    std::vector<double> times;
    for (int e = 0; e < evals; ++e) {
      MPI_Barrier(MPI_COMM_WORLD);
      const double t0 = now();
      d.evaluate(0.0, y.data(), f.data());
      double dt = now() - t0, slowest = 0.0;
      MPI_Allreduce(&dt, &slowest, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
      times.push_back(slowest);
    }
    const auto &tr = d.traffic();
    const double per = 1.0 / evals;
    double mine[6] = {static_cast<double>(tr.halo),
                      (tr.bytes_sent - before.bytes_sent) * per,
                      static_cast<double>(tr.local_builds - before.local_builds),
                      (tr.exchange_seconds - before.exchange_seconds) * per,
                      (tr.local_seconds - before.local_seconds) * per,
                      (tr.reduce_seconds - before.reduce_seconds) * per};
    double sum[6] = {}, most[6] = {};
    MPI_Reduce(mine, sum, 6, MPI_DOUBLE, MPI_SUM, 0, MPI_COMM_WORLD);
    MPI_Reduce(mine, most, 6, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
    double serial_median = 0.0;
    if (serial && rank == 0) {
      SphRhs whole(c.model, init.mass);
      std::vector<double> fw(init.y.size());
      whole.evaluate(0.0, init.y.data(), fw.data());
      std::vector<double> ts;
      for (int e = 0; e < evals; ++e) {
        const double t0 = now();
        whole.evaluate(0.0, init.y.data(), fw.data());
        ts.push_back(now() - t0);
      }
      serial_median = median(ts);
    }
    if (rank == 0)
      std::printf("{\"case\": \"%s\", \"particles\": %zu, \"ranks\": %d, \"evals\": %d, "
                  "\"rhs_median_s\": %.6g, \"rhs_min_s\": %.6g, \"serial_median_s\": %.6g, "
                  "\"halo_total\": %.0f, \"halo_max\": %.0f, \"redundant_fraction\": %.4f, "
                  "\"bytes_per_rhs_total\": %.0f, \"bytes_per_rhs_max\": %.0f, "
                  "\"local_rebuilds\": %.0f, \"lambda_cap\": %.4g, \"exchange_s_max\": %.3g, "
                  "\"local_s_max\": %.3g, \"reduce_s_max\": %.3g}\n",
                  c.name.c_str(), n, size, evals, median(times),
                  *std::min_element(times.begin(), times.end()), serial_median, sum[0], most[0],
                  sum[0] / static_cast<double>(n), sum[1], most[1], most[2], d.lambda_cap(),
                  most[3], most[4], most[5]);
  } catch (const std::exception &e) {
    if (rank == 0)
      std::cerr << "bench_mpi_rhs: " << e.what() << "\n";
    status = 2;
  }
  MPI_Finalize();
  return status;
}
