#include "mpi/distributed_rhs.hpp"

#include "vdwsph/terms/density.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>
#include <regex>
#include <stdexcept>

namespace vdw::mpi {

namespace {

// A rank's owned particles as a rectangle in the periodic box: centre and half sides, clamped at
// L/2 (the whole axis). Empty: no particle.
struct Extent {
  double cx = 0.0, cy = 0.0, ax = 0.0, ay = 0.0, nonempty = 0.0;
};

// Periodic distance from a point (wrapped) to a rectangle: per axis the distance to the nearest
// image of the interval, exact while the half side is at most L/2.
double distance_sq(const PeriodicBox &box, const Extent &e, double x, double y) {
  const double dx = std::max(0.0, std::abs(box.min_image(x - e.cx)) - e.ax);
  const double dy = std::max(0.0, std::abs(box.min_image(y - e.cy)) - e.ay);
  return dx * dx + dy * dy;
}

double extent_gap_sq(const PeriodicBox &box, const Extent &a, const Extent &b) {
  const double dx = std::max(0.0, std::abs(box.min_image(a.cx - b.cx)) - a.ax - b.ax);
  const double dy = std::max(0.0, std::abs(box.min_image(a.cy - b.cy)) - a.ay - b.ay);
  return dx * dx + dy * dy;
}

} // namespace

DistributedRhs::DistributedRhs(MPI_Comm comm, Model model, std::vector<double> mass,
                               Partition partition)
    : comm_(comm), model_(std::move(model)), mass_(std::move(mass)), part_(std::move(partition)) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  if (part_.ranks != size_ || part_.owner.size() != mass_.size())
    throw std::invalid_argument("DistributedRhs: partition of " + std::to_string(part_.ranks) +
                                " ranks and " + std::to_string(part_.owner.size()) +
                                " particles for " + std::to_string(size_) + " ranks and " +
                                std::to_string(mass_.size()) + " particles");
  layout_ = StateLayout{static_cast<std::ptrdiff_t>(owned().size()), model_.energy};
  cap_real_ = AdaptiveKernel::lambda_cap(model_);
  if (model_.adke.enabled && !(model_.adke.reference_density > 0.0))
    mean_ = [this](std::span<const double> log_pilot) { return global_log_mean(log_pilot); };
  // The first call's cap: twice the liquid's lambda (k), raised by the redo check where the scene
  // needs more (starting from the box's cap would make the first halo the whole box); the next
  // calls' from the measured maximum.
  cap_ = std::min(cap_real_, std::max(2.0 * model_.adke.k, 1.25 * model_.adke.lambda_min));
}

// W = 3 R_max + h_p (docs/mpi.md), R_max the largest support the local scenes can give any
// particle, with a margin for the rounding of the distances.
double DistributedRhs::halo_width() const {
  const Model &m = model_;
  const double lambda = m.adke.enabled ? cap_ : 1.0;
  double R = lambda * m.h0;
  if (m.needs_long_range())
    R = m.long_range_adapts() ? lambda * std::max(m.H0, m.h0) : std::max(R, m.H0);
  const double pilot = m.adke.enabled ? m.pilot_h() : m.h0;
  return (3.0 * R + pilot) * (1.0 + 1e-9) + 1e-9 * m.box.L;
}

void DistributedRhs::gather_local_state(const double *y, double width) {
  const PeriodicBox &box = model_.box;
  const auto &mine = owned();
  const std::size_t n = mine.size();
  const auto blocks = static_cast<std::size_t>(layout_.blocks());
  const ConstStateView s(y, layout_);

  // This rank's extent around its bisection cell's centre, then everyone's.
  Extent e;
  if (n) {
    const auto c = part_.center[static_cast<std::size_t>(rank_)];
    double lox = 0.0, hix = 0.0, loy = 0.0, hiy = 0.0;
    bool first = true;
    for (std::size_t k = 0; k < n; ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      const double dx = box.min_image(box.wrap(s.x[i]) - c[0]);
      const double dy = box.min_image(box.wrap(s.y[i]) - c[1]);
      if (!(std::isfinite(dx) && std::isfinite(dy)))
        continue; // the local evaluation refuses it; it must not spoil the extent
      if (first || dx < lox)
        lox = dx;
      if (first || dx > hix)
        hix = dx;
      if (first || dy < loy)
        loy = dy;
      if (first || dy > hiy)
        hiy = dy;
      first = false;
    }
    if (!first)
      e = Extent{c[0] + 0.5 * (lox + hix), c[1] + 0.5 * (loy + hiy),
                 std::min(0.5 * (hix - lox), 0.5 * box.L), std::min(0.5 * (hiy - loy), 0.5 * box.L),
                 1.0};
  }
  std::vector<Extent> all(static_cast<std::size_t>(size_));
  MPI_Allgather(&e, 5, MPI_DOUBLE, all.data(), 5, MPI_DOUBLE, comm_);

  // The owned particles each other rank needs (within W), packed particle by particle. A rank is
  // sent the same particles as at the last call while they still include every one it needs, so
  // that its local scene (and the engine's neighbor list) is reused; when not, it is sent those
  // within W + skin, which lasts until a particle has moved about skin / 2 relative to the others.
  const double w2 = width * width, skin = halo_skin * model_.h0;
  const double wide2 = (width + skin) * (width + skin);
  std::vector<int> send_count(static_cast<std::size_t>(size_), 0);
  sent_.resize(static_cast<std::size_t>(size_));
  const bool same_width = width == sent_width_;
  for (int r = 0; r < size_; ++r) {
    const auto &other = all[static_cast<std::size_t>(r)];
    auto &list = sent_[static_cast<std::size_t>(r)];
    if (r == rank_ || !n || other.nonempty == 0.0 || extent_gap_sq(box, e, other) >= wide2) {
      list.clear();
      continue;
    }
    std::vector<char> was(n, 0);
    for (auto k : list)
      was[k] = 1;
    bool holds = same_width;
    std::vector<std::size_t> fresh;
    for (std::size_t k = 0; k < n; ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      const double d2 = distance_sq(box, other, box.wrap(s.x[i]), box.wrap(s.y[i]));
      if (d2 < w2 && !was[k])
        holds = false;
      if (d2 < wide2)
        fresh.push_back(k);
    }
    if (!holds)
      list = std::move(fresh);
    send_count[static_cast<std::size_t>(r)] = static_cast<int>(list.size());
  }
  sent_width_ = width;
  const auto &send = sent_;
  std::vector<int> recv_count(static_cast<std::size_t>(size_));
  MPI_Alltoall(send_count.data(), 1, MPI_INT, recv_count.data(), 1, MPI_INT, comm_);
  std::vector<int> sdisp(static_cast<std::size_t>(size_), 0), rdisp(sdisp);
  std::exclusive_scan(send_count.begin(), send_count.end(), sdisp.begin(), 0);
  std::exclusive_scan(recv_count.begin(), recv_count.end(), rdisp.begin(), 0);
  const auto nsend = static_cast<std::size_t>(sdisp.back() + send_count.back());
  const auto nrecv = static_cast<std::size_t>(rdisp.back() + recv_count.back());
  std::vector<std::int64_t> send_ids;
  std::vector<double> send_vals;
  send_ids.reserve(nsend);
  send_vals.reserve(nsend * blocks);
  for (const auto &list : send)
    for (auto k : list) {
      send_ids.push_back(mine[k]);
      for (std::size_t b = 0; b < blocks; ++b)
        send_vals.push_back(y[b * n + k]);
    }
  std::vector<std::int64_t> recv_ids(nrecv);
  std::vector<double> recv_vals(nrecv * blocks);
  MPI_Alltoallv(send_ids.data(), send_count.data(), sdisp.data(), MPI_INT64_T, recv_ids.data(),
                recv_count.data(), rdisp.data(), MPI_INT64_T, comm_);
  const auto scaled = [&](std::vector<int> v) {
    for (auto &x : v)
      x *= static_cast<int>(blocks);
    return v;
  };
  MPI_Alltoallv(send_vals.data(), scaled(send_count).data(), scaled(sdisp).data(), MPI_DOUBLE,
                recv_vals.data(), scaled(recv_count).data(), scaled(rdisp).data(), MPI_DOUBLE,
                comm_);
  traffic_.bytes_sent +=
      static_cast<double>(nsend * (sizeof(std::int64_t) + blocks * sizeof(double)));

  // Owned and halo particles merged in ascending global id: owned rows k < n, halo n + j.
  std::vector<std::size_t> src(n + nrecv);
  std::iota(src.begin(), src.end(), std::size_t{0});
  const auto id_of = [&](std::size_t q) { return q < n ? mine[q] : recv_ids[q - n]; };
  std::sort(src.begin(), src.end(),
            [&](std::size_t a, std::size_t b) { return id_of(a) < id_of(b); });
  const std::size_t m = src.size();
  std::vector<std::int64_t> ids(m);
  owned_at_.resize(n);
  y_local_.resize(m * blocks);
  for (std::size_t q = 0; q < m; ++q) {
    const std::size_t from = src[q];
    ids[q] = id_of(from);
    if (from < n)
      owned_at_[from] = q;
    for (std::size_t b = 0; b < blocks; ++b)
      y_local_[b * m + q] = from < n ? y[b * n + from] : recv_vals[(from - n) * blocks + b];
  }
  traffic_.halo = static_cast<std::int64_t>(nrecv);
  traffic_.halo_sum += static_cast<double>(nrecv);
  traffic_.owned_sum += static_cast<double>(n);
  if (!local_ || ids != local_ids_ || local_cap_ != cap_) {
    local_ids_ = std::move(ids);
    std::vector<double> mass(m);
    for (std::size_t q = 0; q < m; ++q)
      mass[q] = mass_[static_cast<std::size_t>(local_ids_[q])];
    Model local = model_;
    if (local.adke.enabled)
      local.adke.lambda_max = cap_;
    local_ = std::make_unique<SphRhs>(local, std::move(mass));
    local_cap_ = cap_;
    ++traffic_.local_builds;
  }
  ydot_local_.resize(m * blocks);
}

void DistributedRhs::evaluate(double t, const double *y, double *ydot) {
  ++traffic_.evaluations;
  const std::size_t n = owned().size();
  const auto blocks = static_cast<std::size_t>(layout_.blocks());
  for (;;) {
    using Clock = std::chrono::steady_clock;
    const auto seconds = [](Clock::time_point a, Clock::time_point b) {
      return std::chrono::duration<double>(b - a).count();
    };
    const auto t0 = Clock::now();
    gather_local_state(y, halo_width());
    const auto t1 = Clock::now();
    traffic_.exchange_seconds += seconds(t0, t1);
    std::string failure;
    double lambda_max = 0.0;
    // With Eq. 24's global mean every rank must reach the pilot sum's reduction: a position the
    // engine would refuse before it is refused here, on every rank.
    if (mean_) {
      const auto bad = first_nonfinite_position(y);
      if (bad < static_cast<std::int64_t>(mass_.size()))
        throw PhysicsFault("particle " + std::to_string(bad) +
                           ": position is not finite (must be finite)");
    }
    try {
      if (mean_) {
        const AdaptiveKernel::ScopedGeometricMean scope(mean_);
        local_->evaluate(t, y_local_.data(), ydot_local_.data());
      } else {
        local_->evaluate(t, y_local_.data(), ydot_local_.data());
      }
      if (model_.adke.enabled) {
        const auto &lambda = local_->fields().lambda;
        for (auto q : owned_at_)
          lambda_max = std::max(lambda_max, lambda[q]);
      }
    } catch (const PhysicsFault &e) {
      failure = e.what();
      // "particle <local index>: ..." names the particle by its global id.
      std::smatch mt;
      if (std::regex_search(failure, mt, std::regex("^particle ([0-9]+): ")) && mt.size() == 2) {
        const auto q = std::stoull(mt[1].str());
        if (q < local_ids_.size())
          failure = "particle " + std::to_string(local_ids_[q]) + ": " + mt.suffix().str();
      }
    }
    const auto t2 = Clock::now();
    traffic_.local_seconds += seconds(t1, t2);
    std::array<double, 2> local{lambda_max, failure.empty() ? 0.0 : 1.0}, global{};
    MPI_Allreduce(local.data(), global.data(), 2, MPI_DOUBLE, MPI_MAX, comm_);
    traffic_.reduce_seconds += seconds(t2, Clock::now());
    if (global[1] > 0.0) {
      int first = failure.empty() ? size_ : rank_, which = 0;
      MPI_Allreduce(&first, &which, 1, MPI_INT, MPI_MIN, comm_);
      int length = static_cast<int>(failure.size());
      MPI_Bcast(&length, 1, MPI_INT, which, comm_);
      failure.resize(static_cast<std::size_t>(length));
      MPI_Bcast(failure.data(), length, MPI_CHAR, which, comm_);
      throw PhysicsFault(failure);
    }
    // An owned lambda at the local cap may have been clipped by it: redo with room above it.
    if (model_.adke.enabled && cap_ < cap_real_ && global[0] >= cap_) {
      cap_ = std::min(cap_real_, std::max(1.25 * global[0], 1.5 * cap_));
      ++traffic_.redone;
      continue;
    }
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t b = 0; b < blocks; ++b)
        ydot[b * n + k] = ydot_local_[b * local_ids_.size() + owned_at_[k]];
    // The next call's cap: 25 % above the largest lambda, lowered only when far below the cap
    // (each change makes a new local scene).
    if (model_.adke.enabled) {
      const double want = std::min(cap_real_, 1.25 * global[0]);
      if (want > 0.0 && cap_ > 1.5 * want)
        cap_ = want;
    }
    return;
  }
}

// Eq. 24 as the serial engine sums it: every particle's log pilot density in global id order, one
// after another, over N (src/terms/density.cpp). The owned rows' pilot densities are exact (the
// halo holds their pilot partners), the halo's are not and are left out.
double DistributedRhs::global_log_mean(std::span<const double> log_pilot) const {
  const auto &mine = owned();
  std::vector<double> own(mine.size());
  for (std::size_t k = 0; k < mine.size(); ++k)
    own[k] = log_pilot[owned_at_[k]];
  std::vector<int> counts(static_cast<std::size_t>(size_)), disp(counts.size());
  for (std::size_t r = 0; r < counts.size(); ++r)
    counts[r] = static_cast<int>(part_.owned[r].size());
  std::exclusive_scan(counts.begin(), counts.end(), disp.begin(), 0);
  const std::size_t n = mass_.size();
  std::vector<double> buf(rank_ == 0 ? n : 0);
  MPI_Gatherv(own.data(), static_cast<int>(own.size()), MPI_DOUBLE, buf.data(), counts.data(),
              disp.data(), MPI_DOUBLE, 0, comm_);
  double log_g = 0.0;
  if (rank_ == 0 && n) {
    std::vector<double> by_id(n);
    for (std::size_t r = 0; r < counts.size(); ++r)
      for (std::size_t k = 0; k < part_.owned[r].size(); ++k)
        by_id[static_cast<std::size_t>(part_.owned[r][k])] =
            buf[static_cast<std::size_t>(disp[r]) + k];
    double sum_log = 0.0;
    for (double l : by_id)
      sum_log += l;
    log_g = sum_log / static_cast<double>(n);
  }
  MPI_Bcast(&log_g, 1, MPI_DOUBLE, 0, comm_);
  return log_g;
}

// The smallest global id whose position is not finite (N if none), agreed by every rank.
std::int64_t DistributedRhs::first_nonfinite_position(const double *y) const {
  const auto &mine = owned();
  const std::size_t n = mine.size();
  long long bad = static_cast<long long>(mass_.size()), first = 0;
  for (std::size_t k = 0; k < n; ++k)
    if (!(std::isfinite(y[k]) && std::isfinite(y[n + k])))
      bad = std::min(bad, static_cast<long long>(mine[k]));
  MPI_Allreduce(&bad, &first, 1, MPI_LONG_LONG, MPI_MIN, comm_);
  return static_cast<std::int64_t>(first);
}

} // namespace vdw::mpi
