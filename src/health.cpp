// Run health criterion (see health.hpp; limits justified in docs/stability.md).
#include "vdwsph/health.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace vdw {

std::string HealthReport::describe() const {
  if (ok)
    return "healthy";
  std::ostringstream m;
  m.precision(6);
  m << "t = " << time << ": ";
  if (particle >= 0 && partner >= 0)
    m << "particles " << particle << " and " << partner << ": ";
  else if (particle >= 0)
    m << "particle " << particle << ": ";
  m << quantity << " = " << value << " (" << limit << ")";
  return m.str();
}

std::vector<ClosestPair> pairs_within(const Snapshot &s, double radius) {
  const std::size_t n = s.size();
  if (s.y.size() != n)
    throw std::invalid_argument("pairs_within: y has " + std::to_string(s.y.size()) +
                                " entries, x has " + std::to_string(n));
  std::vector<ClosestPair> pairs;
  if (n < 2 || !(radius > 0.0))
    return pairs;
  const double L = s.box_length;
  auto wrap = [L](double v) {
    if (!(L > 0.0))
      return v;
    double w = std::fmod(v, L);
    return w < 0.0 ? w + L : w;
  };
  auto min_image = [L](double d) { return L > 0.0 ? d - L * std::nearbyint(d / L) : d; };
  std::vector<double> xs(n);
  for (std::size_t i = 0; i < n; ++i)
    xs[i] = wrap(s.x[i]);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return xs[a] < xs[b]; });

  for (std::size_t a = 0; a < n; ++a) {
    const std::size_t i = order[a];
    // Forward in x around the periodic circle; each pair is met from its left member.
    for (std::size_t k = 1; k < n; ++k) {
      const std::size_t j = order[(a + k) % n];
      double dx = xs[j] - xs[i];
      if (dx < 0.0)
        dx += L;
      if (dx >= radius)
        break;
      const double dy = min_image(s.y[j] - s.y[i]);
      const double r = std::hypot(dx, dy);
      if (r < radius)
        pairs.push_back(ClosestPair{r, static_cast<std::int64_t>(std::min(i, j)),
                                    static_cast<std::int64_t>(std::max(i, j))});
    }
  }
  return pairs;
}

std::optional<ClosestPair> closest_pair_within(const Snapshot &s, double radius) {
  const auto pairs = pairs_within(s, radius);
  if (pairs.empty())
    return std::nullopt;
  return *std::min_element(
      pairs.begin(), pairs.end(),
      [](const ClosestPair &a, const ClosestPair &b) { return a.distance < b.distance; });
}

HealthCheck::HealthCheck(HealthLimits limits, VanDerWaals eos, double lattice_spacing)
    : limits_(limits), eos_(eos), spacing_(lattice_spacing),
      floor_(limits.pair_floor * lattice_spacing) {
  if (!(limits_.energy_drift > 0.0))
    throw std::invalid_argument("health: energy_drift limit must be > 0, got " +
                                std::to_string(limits_.energy_drift));
  if (!(limits_.pair_floor >= 0.0) || !(limits_.pair_dwell >= 0.0) || !(lattice_spacing > 0.0))
    throw std::invalid_argument(
        "health: pair_floor and pair_dwell must be >= 0 and the lattice spacing > 0");
}

HealthReport HealthCheck::check(const Snapshot &s, double E_gradient) {
  return check(s, io::compute_diagnostics(s), E_gradient);
}

HealthReport HealthCheck::check(const Snapshot &s, const io::DiagnosticsRow &row,
                                double E_gradient) {
  const std::size_t n = s.size();
  for (const auto *v : {&s.y, &s.vx, &s.vy, &s.u, &s.rho, &s.rho_long, &s.T})
    if (v->size() != n)
      throw std::invalid_argument("health: snapshot arrays differ in length (x has " +
                                  std::to_string(n) + " entries)");
  HealthReport r;
  r.time = s.time;
  if (!limits_.enabled)
    return r;
  auto fail = [&](std::size_t i, const char *q, double v, std::string limit) {
    r.ok = false;
    r.particle = static_cast<std::int64_t>(i);
    r.quantity = q;
    r.value = v;
    r.limit = std::move(limit);
    return r;
  };

  // 1. Non-finite state: the first particle, in the order of the state blocks.
  const std::pair<const char *, const std::vector<double> *> blocks[] = {
      {"x", &s.x}, {"y", &s.y}, {"vx", &s.vx}, {"vy", &s.vy}, {"internal energy U", &s.u}};
  for (const auto &[name, v] : blocks)
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite((*v)[i]))
        return fail(i, name, (*v)[i], "must be finite");

  // 2. Density inside (0, 1/beta): the worst particle of either kernel.
  const double rho_cp = eos_.rho_max();
  std::ostringstream cp;
  cp << "must stay in (0, 1/beta = " << rho_cp << "): close packing";
  for (const auto &[name, v] :
       {std::pair{"density", &s.rho}, std::pair{"long-range density", &s.rho_long}}) {
    std::size_t worst = n;
    double worst_excess = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double rho = (*v)[i];
      if (!std::isfinite(rho))
        return fail(i, name, rho, cp.str());
      // Distance outside the interval (0 inside): above close packing or at/below zero.
      const double excess = rho >= rho_cp ? rho - rho_cp + 1.0 : (rho <= 0.0 ? 1.0 - rho : 0.0);
      if (excess > worst_excess) {
        worst_excess = excess;
        worst = i;
      }
    }
    if (worst < n)
      return fail(worst, name, (*v)[worst], cp.str());
  }

  // 3. Temperature: the coldest particle.
  {
    std::size_t worst = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.T[i]))
        return fail(i, "temperature", s.T[i], "must be finite and > 0");
      if (s.T[i] <= 0.0 && (worst == n || s.T[i] < s.T[worst]))
        worst = i;
    }
    if (worst < n)
      return fail(worst, "temperature", s.T[worst], "must be finite and > 0");
  }

  // 4. Pairing: the closest pair under the floor.
  if (!has_E0_ && floor_ > 0.0)
    if (const auto p = closest_pair_within(s, floor_))
      floor_ = 0.5 * p->distance;
  const double floor = floor_;
  if (floor > 0.0) {
    // Of the pairs below the floor, the one below it longest; ties: the closest.
    std::map<std::pair<std::int64_t, std::int64_t>, double> since;
    std::optional<ClosestPair> worst;
    double worst_since = s.time;
    for (const auto &p : pairs_within(s, floor)) {
      const auto key = std::make_pair(p.i, p.j);
      const auto seen = close_since_.find(key);
      const double t0 = seen == close_since_.end() ? s.time : seen->second;
      since[key] = t0;
      pair_episodes_ += seen == close_since_.end() ? 1 : 0;
      longest_pair_episode_ = std::max(longest_pair_episode_, s.time - t0);
      if (!(p.distance >= closest_pair_distance_))
        closest_pair_distance_ = p.distance;
      if (!worst || t0 < worst_since || (t0 == worst_since && p.distance < worst->distance)) {
        worst = p;
        worst_since = t0;
      }
    }
    close_since_ = std::move(since);
    if (worst && s.time - worst_since >= limits_.pair_dwell) {
      std::ostringstream lim;
      lim << "must stay >= " << floor << " = " << floor / spacing_ << " x lattice spacing";
      if (limits_.pair_dwell > 0.0)
        lim << " (below it since t = " << worst_since << ", pair_dwell = " << limits_.pair_dwell
            << ")";
      lim << ": particle pairing (tensile instability)";
      fail(static_cast<std::size_t>(worst->i), "pair distance", worst->distance, lim.str());
      r.partner = worst->j;
      return r;
    }
  }

  // 5. Energy drift against the first checked state, relative to its gross energy content.
  const double E = row.E_total + E_gradient;
  if (!has_E0_) {
    E0_ = E;
    E0_plain_ = row.E_total;
    E_scale_ = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      E_scale_ += s.mass[i] * (0.5 * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]) +
                               eos_.kB * std::abs(s.T[i]) + eos_.alpha * std::abs(s.rho_long[i]));
    E_scale_ = std::max(E_scale_, std::abs(E0_));
    has_E0_ = true;
  }
  const double drift = std::abs(E - E0_) / std::max(E_scale_, 1e-300);
  max_drift_ = std::max(max_drift_, drift);
  max_drift_plain_ =
      std::max(max_drift_plain_, std::abs(row.E_total - E0_plain_) / std::max(E_scale_, 1e-300));
  if (limits_.check_energy && (!std::isfinite(E) || drift > limits_.energy_drift)) {
    std::ostringstream lim;
    lim << "must stay <= " << limits_.energy_drift << "; E = " << E;
    if (E_gradient != 0.0)
      lim << " (of which Korteweg gradient energy " << E_gradient << ")";
    lim << ", E0 = " << E0_ << ", E_scale = " << E_scale_;
    r.ok = false;
    r.quantity = "energy drift |E - E0|/E_scale";
    r.value = drift;
    r.limit = lim.str();
    return r;
  }

  // 6. Momentum drift against the first checked state.
  double gross = 0.0, mass = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    gross += s.mass[i] * std::hypot(s.vx[i], s.vy[i]);
    mass += s.mass[i];
  }
  if (!has_P0_) {
    P0x_ = row.Px;
    P0y_ = row.Py;
    P_scale_ = mass * std::sqrt(eos_.kB * std::max(row.T_mean, 0.0));
    has_P0_ = true;
  }
  P_scale_ = std::max(P_scale_, gross);
  const double p_drift = std::hypot(row.Px - P0x_, row.Py - P0y_) / std::max(P_scale_, 1e-300);
  max_momentum_drift_ = std::max(max_momentum_drift_, p_drift);
  if (!(p_drift <= limits_.momentum_drift)) {
    std::ostringstream lim;
    lim << "must stay <= " << limits_.momentum_drift << "; P = (" << row.Px << ", " << row.Py
        << "), P0 = (" << P0x_ << ", " << P0y_ << "), P_scale = " << P_scale_
        << ": the pair forces no longer cancel";
    r.ok = false;
    r.quantity = "momentum drift |P - P0|/P_scale";
    r.value = p_drift;
    r.limit = lim.str();
  }
  return r;
}

} // namespace vdw
