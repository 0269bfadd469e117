#include "vdwsph/analysis/profile_remap.hpp"

#include "vdwsph/rhs.hpp"
#include "vdwsph/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace vdw {

double profile_radius_of_mass(std::span<const double> rho, double dr, double F) {
  if (rho.empty() || !(dr > 0.0))
    throw std::invalid_argument("profile_radius_of_mass: empty profile or dr <= 0");
  if (!(F >= 0.0))
    throw std::invalid_argument("profile_radius_of_mass: negative mass " + std::to_string(F));
  constexpr double pi = std::numbers::pi;
  double G = 0.0;
  for (std::size_t k = 0; k < rho.size(); ++k) {
    if (!(rho[k] > 0.0))
      throw std::invalid_argument("profile_radius_of_mass: density " + std::to_string(rho[k]) +
                                  " in cell " + std::to_string(k));
    const double e0 = static_cast<double>(k) * dr, e1 = e0 + dr;
    const double cell = pi * rho[k] * (e1 * e1 - e0 * e0);
    if (F <= G + cell || k + 1 == rho.size())
      return std::sqrt(e0 * e0 + (F - G) / (pi * rho[k]));
    G += cell;
  }
  return 0.0; // not reached: the last cell returns
}

ProfileRemap remap_to_profile(const Case &c, const Snapshot &snap, double cx, double cy,
                              const FiniteDrop &drop) {
  const std::size_t n = snap.size();
  for (const auto *v : {&snap.y, &snap.mass})
    if (v->size() != n)
      throw std::invalid_argument("remap_to_profile: snapshot arrays of different lengths");
  if (drop.rho.empty() || drop.rho.size() != drop.r.size())
    throw std::invalid_argument("remap_to_profile: the theory has no profile");
  const PeriodicBox &box = c.model.box;
  ProfileRemap out;
  out.r_blend_outer = 0.5 * box.L;
  out.r_blend_inner = out.r_blend_outer - drop.H;
  // The map is only the identity in the corners if the profile is the flat vapor there.
  const double rho_edge = drop.rho.back();
  for (std::size_t k = 0; k < drop.r.size(); ++k)
    if (drop.r[k] > out.r_blend_inner - drop.H && std::abs(drop.rho[k] / rho_edge - 1.0) > 1e-2)
      throw std::invalid_argument(
          "remap_to_profile: the theory's density at r = " + std::to_string(drop.r[k]) + " is " +
          std::to_string(drop.rho[k]) + ", not the flat vapor " + std::to_string(rho_edge) +
          ": the box is too small to move the drop's particles onto its profile");

  std::vector<double> dx(n), dy(n), r(n);
  for (std::size_t i = 0; i < n; ++i) {
    dx[i] = box.min_image(snap.x[i] - cx), dy[i] = box.min_image(snap.y[i] - cy);
    r[i] = std::hypot(dx[i], dy[i]);
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return r[a] < r[b]; });

  Snapshot moved = snap;
  double F = 0.0, nearest_inner = std::numeric_limits<double>::infinity();
  for (const std::size_t i : order) {
    const double Fi = F + 0.5 * snap.mass[i];
    F += snap.mass[i];
    if (r[i] >= out.r_blend_outer)
      break;
    const double mapped = profile_radius_of_mass(drop.rho, drop.dr, Fi);
    const double s = std::clamp((r[i] - out.r_blend_inner) / drop.H, 0.0, 1.0);
    const double w = s * s * (3.0 - 2.0 * s);
    const double r_new = (1.0 - w) * mapped + w * r[i];
    if (std::abs(r[i] - out.r_blend_inner) < nearest_inner) {
      nearest_inner = std::abs(r[i] - out.r_blend_inner);
      out.edge_mismatch = std::abs(mapped - r[i]) / r[i];
    }
    out.max_shift = std::max(out.max_shift, std::abs(r_new - r[i]));
    if (r[i] > 0.0) {
      moved.x[i] = box.wrap(cx + dx[i] * (r_new / r[i]));
      moved.y[i] = box.wrap(cy + dy[i] * (r_new / r[i]));
    }
  }

  SphRhs rhs(c.model, snap.mass);
  const StateLayout layout = rhs.layout();
  std::vector<double> y(static_cast<std::size_t>(layout.size()), 0.0);
  StateView sv(y.data(), layout);
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    sv.x[k] = moved.x[i], sv.y[k] = moved.y[i];
  }
  if (c.model.energy)
    rhs.set_uniform_temperature(y.data(), drop.T);
  out.snapshot = make_snapshot(rhs, y, snap.time, snap.step, c);
  return out;
}

} // namespace vdw
