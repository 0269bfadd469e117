// Young-Laplace with the transmitted pressure; see transmitted_pressure.hpp.
#include "vdwsph/analysis/transmitted_pressure.hpp"
#include "vdwsph/terms/pressure_factor.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace vdw {

namespace {

double min_image(double d, double L) { return d - L * std::round(d / L); }

// Square cells of side >= the largest h: a partner within h_ij <= max h of a particle lies in the
// 3 x 3 cells around the particle's own. Fewer than 3 cells a side would visit a cell twice: then
// every particle is visited, once.
class CellGrid {
public:
  CellGrid(const std::vector<double> &x, const std::vector<double> &y, double L, double h_max)
      : n_(x.size()),
        // At most ~N cells: a finer grid than the particles only costs memory.
        side_(std::max(
            1, static_cast<int>(std::min(L / h_max, std::sqrt(static_cast<double>(n_)) + 1.0)))),
        L_(L), start_(static_cast<std::size_t>(side_) * side_ + 1, 0), members_(n_) {
    if (side_ < 3)
      return;
    std::vector<std::size_t> cell(n_);
    for (std::size_t i = 0; i < n_; ++i)
      ++start_[(cell[i] = index(x[i], y[i])) + 1];
    for (std::size_t c = 1; c < start_.size(); ++c)
      start_[c] += start_[c - 1];
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < n_; ++i)
      members_[fill[cell[i]]++] = i;
  }

  template <class F> void each_near(double x, double y, F &&f) const {
    if (side_ < 3) {
      for (std::size_t j = 0; j < n_; ++j)
        f(j);
      return;
    }
    const int cx = coordinate(x), cy = coordinate(y);
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b) {
        const std::size_t c = static_cast<std::size_t>((cx + a + side_) % side_) * side_ +
                              static_cast<std::size_t>((cy + b + side_) % side_);
        for (std::size_t k = start_[c]; k < start_[c + 1]; ++k)
          f(members_[k]);
      }
  }

private:
  int coordinate(double v) const {
    const double w = v - L_ * std::floor(v / L_); // in [0, L], L itself by rounding
    return std::min(side_ - 1, static_cast<int>(w / L_ * side_));
  }
  std::size_t index(double x, double y) const {
    return static_cast<std::size_t>(coordinate(x)) * side_ +
           static_cast<std::size_t>(coordinate(y));
  }

  std::size_t n_;
  int side_;
  double L_;
  std::vector<std::size_t> start_, members_;
};

std::string value_error(std::size_t i, const char *name, double v, const char *allowed) {
  std::ostringstream msg;
  msg << "transmitted_pressure: particle " << i << " has " << name << " = " << v << " (" << allowed
      << ")";
  return msg.str();
}

// |S - 1| < 1e-3 for the long kernel from H / dx = 6 on (tests/test_transmitted_pressure.cpp).
constexpr double kMinLongOverDx = 6.0;

} // namespace

TransmittedPressure transmitted_pressure(const Snapshot &snap, KernelType kernel, double alpha,
                                         double cx, double cy, double r_liquid, double ring_inner,
                                         double ring_outer, double R_equimolar,
                                         bool renormalized_pressure) {
  const std::size_t n = snap.x.size();
  if (snap.y.size() != n || snap.rho.size() != n || snap.p.size() != n || snap.h.size() != n ||
      snap.H.size() != n || snap.mass.size() != n || snap.rho_long.size() != n)
    throw std::invalid_argument("transmitted_pressure: the snapshot lacks h, H, rho_long or mass");
  // Every particle's position, h and mass enter every row's sums: one NaN there would turn all of
  // them into NaN (and pass the rho check below, whose comparisons NaN fails).
  for (std::size_t i = 0; i < n; ++i)
    for (const auto &[name, v] : {std::pair{"x", snap.x[i]}, std::pair{"y", snap.y[i]}}) {
      if (!std::isfinite(v))
        throw std::invalid_argument(value_error(i, name, v, "must be finite"));
    }
  for (std::size_t i = 0; i < n; ++i)
    for (const auto &[name, v] :
         {std::pair{"h", snap.h[i]}, std::pair{"H", snap.H[i]}, std::pair{"mass", snap.mass[i]}}) {
      if (!(std::isfinite(v) && v > 0.0))
        throw std::invalid_argument(value_error(i, name, v, "must be finite and > 0"));
    }
  for (std::size_t i = 0; i < n; ++i)
    if (std::fabs(snap.H[i] - snap.H[0]) > 1e-12 * snap.H[0])
      throw std::domain_error("transmitted_pressure: the cohesive range H varies between "
                              "particles (adke.scale_long_range = true); the long kernel's own "
                              "pressure factor is then not 1 and is not taken out");
  const double L = snap.box_length;
  TransmittedPressure out;
  double S_sum[2] = {0.0, 0.0}, p_sum[2] = {0.0, 0.0};
  std::size_t count[2] = {0, 0};
  double min_H_over_dx = HUGE_VAL;
  const CellGrid grid(snap.x, snap.y, L, *std::max_element(snap.h.begin(), snap.h.end()));
  for (std::size_t i = 0; i < n; ++i) {
    const double ri = std::hypot(min_image(snap.x[i] - cx, L), min_image(snap.y[i] - cy, L));
    const int region = ri <= r_liquid ? 0 : (ri >= ring_inner && ri < ring_outer ? 1 : -1);
    if (region < 0)
      continue;
    for (const auto &[name, v] : {std::pair{"rho", snap.rho[i]}, std::pair{"p", snap.p[i]},
                                  std::pair{"rho_long", snap.rho_long[i]}}) {
      if (!std::isfinite(v))
        throw std::invalid_argument(value_error(i, name, v, "must be finite"));
    }
    double rho_sum = 0.0, virial = 0.0;
    grid.each_near(snap.x[i], snap.y[i], [&](std::size_t j) {
      const double h_ij = 0.5 * (snap.h[i] + snap.h[j]);
      const double dx = min_image(snap.x[j] - snap.x[i], L),
                   dy = min_image(snap.y[j] - snap.y[i], L);
      const double r = std::hypot(dx, dy);
      if (r >= h_ij)
        return;
      rho_sum += snap.mass[j] * kernel_w(kernel, r, h_ij);
      virial += snap.mass[j] * r * kernel_dw_dr(kernel, r, h_ij);
    });
    // Not fmax, which drops a NaN: a mismatch that is not a number must fail the check below.
    if (const double mismatch = std::fabs(rho_sum / snap.rho[i] - 1.0);
        !(mismatch <= out.max_rel_density_mismatch))
      out.max_rel_density_mismatch = mismatch;
    if (region == 0)
      min_H_over_dx = std::fmin(min_H_over_dx, snap.H[i] * std::sqrt(snap.rho[i] / snap.mass[i]));
    const double S = -virial / (2.0 * snap.rho[i]);
    const double p_rep = snap.p[i] + alpha * snap.rho[i] * snap.rho[i];
    S_sum[region] += S;
    const double p_stress = renormalized_pressure ? p_rep / PressureFactor::divisor(S) : p_rep;
    p_sum[region] += S * p_stress - alpha * snap.rho[i] * snap.rho_long[i];
    ++count[region];
  }
  if (!(out.max_rel_density_mismatch <= 1e-9))
    throw std::runtime_error("transmitted_pressure: the kernel sum with h_ij = (h_i + h_j)/2 "
                             "rebuilds the snapshot's rho only to " +
                             std::to_string(out.max_rel_density_mismatch) + " relative");
  if (min_H_over_dx < kMinLongOverDx)
    throw std::domain_error("transmitted_pressure: H / dx = " + std::to_string(min_H_over_dx) +
                            " in the liquid, below " + std::to_string(kMinLongOverDx) +
                            ": the long kernel's own pressure factor is not 1 there");
  const double nan = std::nan("");
  out.S_liquid = count[0] ? S_sum[0] / static_cast<double>(count[0]) : nan;
  out.p_liquid = count[0] ? p_sum[0] / static_cast<double>(count[0]) : nan;
  out.S_vapor = count[1] ? S_sum[1] / static_cast<double>(count[1]) : nan;
  out.p_vapor = count[1] ? p_sum[1] / static_cast<double>(count[1]) : nan;
  out.sigma = R_equimolar * (out.p_liquid - out.p_vapor);
  return out;
}

double vapor_density_transmitting(const VanDerWaals &eos, double S, double T, double p) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(S > 0.0 && S <= 1.5 && T > 0.0 && p > 0.0) || !std::isfinite(T) || !std::isfinite(p))
    return nan;
  const auto f = [&](double rho) { return S * eos.p_repulsive(rho, T) + eos.p_cohesive(rho); };
  // f' = S kB T / (1 - beta rho)^2 - 2 alpha rho falls up to its minimum, where
  // (1 - beta rho)^3 = S kB T beta / alpha: above rho_c when S T < T_c, so f' falls monotonically
  // on [0, rho_c], f'(rho_c) = 9/4 kB (S T - T_c) < 0, and its one zero there is the vapor
  // branch's maximum. Where S T >= T_c, f' >= 0 everywhere and f rises up to 1/beta.
  const auto slope = [&](double rho) {
    const double s = 1.0 - eos.beta * rho;
    return S * eos.kB * T / (s * s) - 2.0 * eos.alpha * rho;
  };
  // Halves [lo, hi] to adjacent doubles, keeping below(lo) true and below(hi) false.
  const auto bisect = [](double lo, double hi, auto below) {
    while (true) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi)
        return std::pair{lo, hi};
      (below(mid) ? lo : hi) = mid;
    }
  };
  double top = std::nextafter(eos.rho_max(), 0.0);
  if (slope(eos.rho_critical()) < 0.0)
    top = bisect(0.0, eos.rho_critical(), [&](double rho) { return slope(rho) > 0.0; }).first;
  if (!(f(top) >= p))
    return nan;
  return bisect(0.0, top, [&](double rho) { return f(rho) < p; }).second;
}

} // namespace vdw
