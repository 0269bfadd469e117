#include "mpi/mpi_run.hpp"

#include "mpi/distributed_rhs.hpp"
#include "mpi/session.hpp"
#include "vdwsph/simulation.hpp"

#include <iostream>
#include <streambuf>

namespace vdw::mpi {

namespace {
class NullBuffer : public std::streambuf {
protected:
  int overflow(int c) override { return c == traits_type::eof() ? 0 : c; }
};
NullBuffer null_buffer;

// rank 0's integrator: every call broadcast to the serving ranks, then made together.
class RootIntegrator final : public TimeIntegrator {
public:
  explicit RootIntegrator(Session &s) : s_(s) {}
  std::string name() const override { return s_.local().name(); }
  void advance(double t_out) override { s_.advance(t_out); }
  double time() const override { return s_.local().time(); }
  std::span<const double> state() const override { return s_.state(); }
  IntegratorStats stats() const override { return s_.local().stats(); }
  IntegratorCheckpoint checkpoint() const override { return s_.checkpoint(); }
  void restore(const IntegratorCheckpoint &c) override { s_.restore(c); }

private:
  Session &s_;
};
} // namespace

Environment::Environment(int *argc, char ***argv) {
  MPI_Init(argc, argv);
  if (world_rank() != 0) {
    std::cout.rdbuf(&null_buffer);
    std::cerr.rdbuf(&null_buffer);
  }
}
Environment::~Environment() { MPI_Finalize(); }

int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}
int world_size() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

int run_distributed(const Case &c, const std::function<int()> &body) {
  Session session(MPI_COMM_WORLD, c);
  if (world_rank() != 0) {
    session.serve();
    return 0;
  }
  struct Guard {
    Session &s;
    ~Guard() {
      set_integrator_factory({});
      s.stop();
    }
  } guard{session};
  set_integrator_factory([&](const Case &, SphRhs &rhs, std::span<const double> y0) {
    session.create(rhs.mass(), y0);
    return std::make_unique<RootIntegrator>(session);
  });
  return body();
}

} // namespace vdw::mpi
