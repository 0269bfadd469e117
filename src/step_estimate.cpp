#include "vdwsph/step_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vdw {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

double Estimates::dt_estimate() const {
  return std::min({0.3 * tau_cfl, 0.125 * tau_visc, 0.125 * tau_cond});
}

Estimates explicit_estimates(const Snapshot &s, const Model &m) {
  Estimates e;
  e.t = s.time;
  e.tau_cfl = e.tau_visc = e.tau_cond = kInf;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double c2 = std::max(0.0, m.eos.c_adiabatic_sq(s.rho[i], s.T[i]));
    const double v = std::hypot(s.vx[i], s.vy[i]);
    const double h = s.h[i];
    const auto k = static_cast<std::int64_t>(i);
    const double cfl = h / (std::sqrt(c2) + v);
    if (cfl < e.tau_cfl) {
      e.tau_cfl = cfl;
      e.i_cfl = k;
    }
    if (m.viscosity && m.eta > 0.0) {
      const double tv = h * h * s.rho[i] / m.eta;
      if (tv < e.tau_visc) {
        e.tau_visc = tv;
        e.i_visc = k;
      }
    }
    if (m.conduction && m.kappa > 0.0 && m.energy) {
      const double tc = h * h * s.rho[i] * m.eos.kB / m.kappa;
      if (tc < e.tau_cond) {
        e.tau_cond = tc;
        e.i_cond = k;
      }
    }
  }
  const double a = 0.3 * e.tau_cfl, b = 0.125 * e.tau_visc, c = 0.125 * e.tau_cond;
  e.binding = a <= b && a <= c ? "CFL" : (b <= c ? "viscous" : "conduction");
  return e;
}

} // namespace vdw
