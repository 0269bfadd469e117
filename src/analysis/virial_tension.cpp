#include "vdwsph/analysis/virial_tension.hpp"

#include "vdwsph/rhs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace vdw {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// (a . n)(b . n) - (a . t)(b . t) for the unit vector n and t = n rotated by 90 degrees.
double radial_minus_tangential(double ax, double ay, double bx, double by, double nx, double ny) {
  const double an = ax * nx + ay * ny, bn = bx * nx + by * ny;
  const double at = -ax * ny + ay * nx, bt = -bx * ny + by * nx;
  return an * bn - at * bt;
}

// Gauss-Legendre nodes and weights on (0, 1) (Newton on P_n from the Chebyshev guess).
void gauss_legendre(int n, std::vector<double> &x, std::vector<double> &w) {
  x.assign(static_cast<std::size_t>(n), 0.0);
  w.assign(static_cast<std::size_t>(n), 0.0);
  for (int k = 0; k < n; ++k) {
    double z = std::cos(std::numbers::pi * (k + 0.75) / (n + 0.5)), dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int l = 2; l <= n; ++l) {
        const double p2 = ((2.0 * l - 1.0) * z * p1 - (l - 1.0) * p0) / l;
        p0 = p1, p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16)
        break;
    }
    x[static_cast<std::size_t>(k)] = 0.5 * (1.0 - z);
    w[static_cast<std::size_t>(k)] = 1.0 / ((1.0 - z * z) * dp * dp);
  }
}

} // namespace

VirialTension virial_tension(const Model &model, const Snapshot &snap, double cx, double cy,
                             double R_equimolar, double delta_p) {
  const std::size_t n = snap.size();
  for (const auto *v : {&snap.y, &snap.vx, &snap.vy, &snap.mass, &snap.rho})
    if (v->size() != n)
      throw std::invalid_argument("virial_tension: snapshot arrays of different lengths");
  if (model.energy && snap.u.size() != n)
    throw std::invalid_argument("virial_tension: snapshot has no internal energies");

  SphRhs rhs(model, snap.mass);
  const StateLayout layout = rhs.layout();
  std::vector<double> y(static_cast<std::size_t>(layout.size()));
  StateView s(y.data(), layout);
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    s.x[k] = snap.x[i], s.y[k] = snap.y[i], s.vx[k] = snap.vx[i], s.vy[k] = snap.vy[i];
    if (model.energy)
      s.u[k] = snap.u[i];
  }
  rhs.update_fields(y.data());
  const DerivedFields &f = rhs.fields();
  const NeighborList &list = rhs.neighbors();

  VirialTension out;
  for (std::size_t i = 0; i < n; ++i)
    out.max_rel_density_mismatch =
        std::max(out.max_rel_density_mismatch, std::abs(f.rho[i] / snap.rho[i] - 1.0));
  // The snapshot's densities come from the same f of the same state: a rounding-level difference
  // (the positions were wrapped) is all that may separate them.
  if (!(out.max_rel_density_mismatch <= 1e-9))
    throw std::runtime_error("the densities recomputed from the snapshot's state differ from its "
                             "own by " +
                             std::to_string(out.max_rel_density_mismatch) +
                             " relative: its case does not describe it");

  const PeriodicBox &box = model.box;
  const double alpha = model.eos.alpha;
  double D_stress = 0.0, D_korteweg = 0.0, D_cohesion = 0.0, D_kin = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dxi = box.min_image(snap.x[i] - cx), dyi = box.min_image(snap.y[i] - cy);
    const double mi = snap.mass[i];
    if (const double ri = std::hypot(dxi, dyi); ri > 0.0)
      D_kin += mi * radial_minus_tangential(snap.vx[i], snap.vy[i], snap.vx[i], snap.vy[i],
                                            dxi / ri, dyi / ri);
    const double si_xx = f.sxx[i] / (f.rho[i] * f.rho[i]), si_xy = f.sxy[i] / (f.rho[i] * f.rho[i]),
                 si_yy = f.syy[i] / (f.rho[i] * f.rho[i]);
    const double rHi2 = f.rho_long[i] * f.rho_long[i];
    const double ki_xx = f.kxx[i] / rHi2, ki_xy = f.kxy[i] / rHi2, ki_yy = f.kyy[i] / rHi2;
    for (auto k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const auto j = static_cast<std::size_t>(list.j[uk]);
      const double dx = list.dx[uk], dy = list.dy[uk], r = list.r[uk];
      if (!(r > 0.0))
        continue;
      // The pair's midpoint, relative to the centre: x_i - x_ij / 2.
      const double mx = dxi - 0.5 * dx, my = dyi - 0.5 * dy, rm = std::hypot(mx, my);
      if (!(rm > 0.0))
        continue;
      const double nx = mx / rm, ny = my / rm, mm = 0.5 * mi * snap.mass[j];
      const double ws = kernel_dw_dr(model.kernel, r, 0.5 * (f.h[i] + f.h[j])) / r;
      if (ws != 0.0) {
        const double rj2 = f.rho[j] * f.rho[j];
        const double sxx = si_xx + f.sxx[j] / rj2, sxy = si_xy + f.sxy[j] / rj2,
                     syy = si_yy + f.syy[j] / rj2;
        D_stress += mm * radial_minus_tangential(dx, dy, ws * (sxx * dx + sxy * dy),
                                                 ws * (sxy * dx + syy * dy), nx, ny);
      }
      if (model.needs_long_range()) {
        const double wl = kernel_dw_dr(model.kernel, r, 0.5 * (f.H[i] + f.H[j])) / r;
        if (model.korteweg) {
          const double rHj2 = f.rho_long[j] * f.rho_long[j];
          const double kxx = ki_xx + f.kxx[j] / rHj2, kxy = ki_xy + f.kxy[j] / rHj2,
                       kyy = ki_yy + f.kyy[j] / rHj2;
          D_korteweg += mm * radial_minus_tangential(dx, dy, wl * (kxx * dx + kxy * dy),
                                                     wl * (kxy * dx + kyy * dy), nx, ny);
        }
        if (model.cohesion)
          D_cohesion += mm * radial_minus_tangential(dx, dy, 2.0 * alpha * wl * dx,
                                                     2.0 * alpha * wl * dy, nx, ny);
      }
    }
  }
  out.anisotropy_kinetic = D_kin;
  out.anisotropy_stress = D_stress;
  out.anisotropy_korteweg = D_korteweg;
  out.anisotropy_cohesion = D_cohesion;
  out.anisotropy = D_stress + D_korteweg + D_cohesion + D_kin;
  out.sigma_equimolar =
      R_equimolar > 0.0 ? out.anisotropy / (2.0 * std::numbers::pi * R_equimolar) : kNaN;
  if (out.anisotropy > 0.0 && delta_p > 0.0) {
    out.R_tension = std::sqrt(out.anisotropy / (2.0 * std::numbers::pi * delta_p));
    out.sigma_tension = delta_p * out.R_tension;
  } else {
    out.R_tension = out.sigma_tension = kNaN;
  }
  return out;
}

TheoryAnisotropy theory_anisotropy(const FiniteDrop &d, double alpha, int radial_nodes,
                                   int angular_nodes) {
  const std::size_t n = d.rho.size();
  if (n < 2 || d.r.size() != n || !(d.dr > 0.0) || radial_nodes < 1 || angular_nodes < 4)
    throw std::invalid_argument("theory_anisotropy: no profile, or too few quadrature nodes");
  // rho at radius q: linear between the cell centres (i + 1/2) dr, the end values beyond them.
  auto rho_at = [&](double q) {
    const double u = q / d.dr - 0.5;
    if (u <= 0.0)
      return d.rho.front();
    const auto i = static_cast<std::size_t>(u);
    if (i + 1 >= n)
      return d.rho.back();
    const double t = u - static_cast<double>(i);
    return (1.0 - t) * d.rho[i] + t * d.rho[i + 1];
  };
  const double two_pi = 2.0 * std::numbers::pi;
  TheoryAnisotropy a;
  // Gradient term: K rho'^2 at the faces r = (i + 1) dr, where the discrete F has its differences.
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double g = (d.rho[i + 1] - d.rho[i]) / d.dr;
    a.korteweg += two_pi * (static_cast<double>(i) + 1.0) * d.dr * d.dr * d.K * g * g;
  }
  // Cohesion: alpha ∫ dA rho(x) ∫ d^2s rho(x - s) W_H'(s) s [(s^ . n)^2 - (s^ . t)^2], n the
  // direction of the midpoint x - s/2 (the pair force 2 alpha W_H' s^ per unit mass squared,
  // halved for the double count).
  std::vector<double> gx, gw;
  gauss_legendre(radial_nodes, gx, gw);
  const double dphi = two_pi / angular_nodes;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = d.r[i];
    double inner = 0.0;
    for (std::size_t q = 0; q < gx.size(); ++q) {
      const double s = d.H * gx[q], ws = d.H * gw[q];
      const double wp = kernel_dw_dr(d.kernel, s, d.H);
      for (int k = 0; k < angular_nodes; ++k) {
        const double phi = (k + 0.5) * dphi;
        const double sx = s * std::cos(phi), sy = s * std::sin(phi);
        const double mx = r - 0.5 * sx, my = -0.5 * sy, rm = std::hypot(mx, my);
        if (!(rm > 0.0))
          continue;
        const double c = (sx * mx + sy * my) / (s * rm);
        inner += ws * dphi * s * rho_at(std::hypot(r - sx, sy)) * wp * s * (2.0 * c * c - 1.0);
      }
    }
    a.cohesion += alpha * two_pi * r * d.dr * d.rho[i] * inner;
  }
  a.total = a.korteweg + a.cohesion;
  return a;
}

TheoryAnisotropy theory_anisotropy(const FiniteDropRichardson &pair, double alpha) {
  const TheoryAnisotropy f = theory_anisotropy(pair.fine, alpha),
                         c = theory_anisotropy(pair.coarse, alpha);
  const auto rich = [](double fine, double coarse) { return (4.0 * fine - coarse) / 3.0; };
  return {rich(f.total, c.total), rich(f.korteweg, c.korteweg), rich(f.cohesion, c.cohesion)};
}

} // namespace vdw
