#include "mpi/session.hpp"

#include "vdwsph/integrators/sundials_integrators.hpp"
#include "vdwsph/integrators/sundials_support.hpp"

#include <nvector/nvector_mpiplusx.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <iostream>
#include <numeric>

namespace vdw::mpi {

namespace {
template <class T> void bcast_vector(std::vector<T> &v, MPI_Datatype type, MPI_Comm comm) {
  auto n = static_cast<long long>(v.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, comm);
  v.resize(static_cast<std::size_t>(n));
  MPI_Bcast(v.data(), static_cast<int>(n), type, 0, comm);
}
void bcast_string(std::string &s, MPI_Comm comm) {
  std::vector<char> v(s.begin(), s.end());
  bcast_vector(v, MPI_CHAR, comm);
  s.assign(v.begin(), v.end());
}
} // namespace

Session::Session(MPI_Comm comm, const Case &c) : comm_(comm), c_(c) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

void Session::broadcast(Command cmd, double t) {
  std::array<double, 2> msg{static_cast<double>(static_cast<int>(cmd)), t};
  MPI_Bcast(msg.data(), 2, MPI_DOUBLE, 0, comm_);
}

void Session::create(std::span<const double> mass, std::span<const double> y0) {
  broadcast(Command::create);
  do_create(mass, y0);
}
void Session::advance(double t_out) {
  broadcast(Command::advance, t_out);
  do_advance(t_out);
}
std::span<const double> Session::state() {
  broadcast(Command::state);
  do_state();
  return state_;
}
IntegratorCheckpoint Session::checkpoint() {
  broadcast(Command::checkpoint);
  return do_checkpoint();
}
void Session::restore(const IntegratorCheckpoint &c) {
  broadcast(Command::restore);
  do_restore(&c);
}
void Session::stop() { broadcast(Command::stop); }

void Session::serve() {
  for (;;) {
    std::array<double, 2> msg{};
    MPI_Bcast(msg.data(), 2, MPI_DOUBLE, 0, comm_);
    const auto cmd = static_cast<Command>(static_cast<int>(msg[0]));
    try {
      switch (cmd) {
      case Command::create:
        do_create({}, {});
        break;
      case Command::advance:
        do_advance(msg[1]);
        break;
      case Command::state:
        do_state();
        break;
      case Command::checkpoint:
        do_checkpoint();
        break;
      case Command::restore:
        do_restore(nullptr);
        break;
      case Command::stop:
        return;
      }
    } catch (const PhysicsFault &) {
      // Collective (DistributedRhs): rank 0 has it too and reports it.
    } catch (const SundialsError &) {
      // The back ends take the same steps on every rank: rank 0 fails alike and reports it.
    } catch (const std::invalid_argument &) {
      // A checkpoint rank 0 refuses too (same data on every rank).
    } catch (const std::exception &e) {
      std::clog << "vdwsph: rank " << rank_ << ": " << e.what() << "\n";
      MPI_Abort(comm_, 1);
    }
  }
}

// The particles' shares in the state's block layout: rank r's entries of block b are the
// entries of its owned ids, ascending.
std::vector<double> Session::gather(std::span<const double> local, std::ptrdiff_t blocks) const {
  const auto &part = rhs_->partition();
  const auto nb = static_cast<std::size_t>(blocks);
  std::vector<int> counts(static_cast<std::size_t>(size_)), disp(counts.size());
  for (std::size_t r = 0; r < counts.size(); ++r)
    counts[r] = static_cast<int>(part.owned[r].size() * nb);
  std::exclusive_scan(counts.begin(), counts.end(), disp.begin(), 0);
  std::vector<double> buf(rank_ == 0 ? part.owner.size() * nb : 0);
  MPI_Gatherv(local.data(), static_cast<int>(local.size()), MPI_DOUBLE, buf.data(), counts.data(),
              disp.data(), MPI_DOUBLE, 0, comm_);
  if (rank_ != 0)
    return {};
  const std::size_t n = part.owner.size();
  std::vector<double> whole(n * nb);
  for (std::size_t r = 0; r < counts.size(); ++r) {
    const auto &ids = part.owned[r];
    const std::size_t m = ids.size();
    for (std::size_t b = 0; b < nb; ++b)
      for (std::size_t k = 0; k < m; ++k)
        whole[b * n + static_cast<std::size_t>(ids[k])] =
            buf[static_cast<std::size_t>(disp[r]) + b * m + k];
  }
  return whole;
}

std::vector<double> Session::share(std::span<const double> whole, std::ptrdiff_t blocks) const {
  // Every rank holds the whole vector here (setup broadcasts it): each takes its own entries.
  const auto &ids = rhs_->owned();
  const auto nb = static_cast<std::size_t>(blocks);
  const std::size_t n = rhs_->partition().owner.size(), m = ids.size();
  std::vector<double> local(m * nb);
  for (std::size_t b = 0; b < nb; ++b)
    for (std::size_t k = 0; k < m; ++k)
      local[b * m + k] = whole[b * n + static_cast<std::size_t>(ids[k])];
  return local;
}

// Every rank has the whole state y: partition by bisection of its positions, weighted by the
// pairs within H0.
void Session::setup(const std::vector<double> &y, double t0) {
  const std::size_t n = mass_.size();
  const std::span<const double> x(y.data(), n), yy(y.data() + n, n);
  const std::vector<double> weight = pair_weights(c_.model.box, x, yy, c_.model.H0);
  integ_.reset();
  rhs_ = std::make_unique<DistributedRhs>(comm_, c_.model, mass_,
                                          bisect(c_.model.box, x, yy, weight, size_));
  const auto local = share(y, rhs_->layout().blocks());
  MPI_Comm comm = comm_;
  const VectorWrap wrap = [comm](N_Vector v, SUNContext ctx) {
    return N_VMake_MPIPlusX(comm, v, ctx);
  };
  integ_ = make_integrator(c_.time, *rhs_, local, t0, wrap);
}

void Session::do_create(std::span<const double> mass, std::span<const double> y0) {
  std::vector<double> y(y0.begin(), y0.end());
  mass_.assign(mass.begin(), mass.end());
  bcast_vector(mass_, MPI_DOUBLE, comm_);
  bcast_vector(y, MPI_DOUBLE, comm_);
  setup(y, 0.0);
}

void Session::do_advance(double t_out) { integ_->advance(t_out); }

void Session::do_state() { state_ = gather(integ_->state(), rhs_->layout().blocks()); }

IntegratorCheckpoint Session::do_checkpoint() {
  IntegratorCheckpoint c = integ_->checkpoint();
  const auto blocks = rhs_->layout().blocks();
  c.y = gather(c.y, blocks);
  const bool rates = c_.time.integrator == Integrator::VerletPC;
  if (rates)
    c.rates = gather(c.rates, blocks);
  return c;
}

void Session::do_restore(const IntegratorCheckpoint *given) {
  IntegratorCheckpoint c;
  if (given)
    c = *given;
  bcast_string(c.integrator, comm_);
  std::array<double, 4> scalars{c.t, c.internal_t, static_cast<double>(c.step_count), c.next_dt};
  MPI_Bcast(scalars.data(), 4, MPI_DOUBLE, 0, comm_);
  c.t = scalars[0], c.internal_t = scalars[1];
  c.step_count = static_cast<std::int64_t>(scalars[2]), c.next_dt = scalars[3];
  bcast_vector(c.y, MPI_DOUBLE, comm_);
  bcast_vector(c.rates, MPI_DOUBLE, comm_);
  const auto blocks =
      StateLayout{static_cast<std::ptrdiff_t>(mass_.size()), c_.model.energy}.blocks();
  if (c.y.size() != mass_.size() * static_cast<std::size_t>(blocks))
    throw std::invalid_argument(local().name() + ": checkpoint has " + std::to_string(c.y.size()) +
                                " state entries; the scene needs " +
                                std::to_string(mass_.size() * static_cast<std::size_t>(blocks)));
  setup(c.y, c.t);
  c.y = share(c.y, blocks);
  if (!c.rates.empty())
    c.rates = share(c.rates, blocks);
  integ_->restore(c);
}

} // namespace vdw::mpi
