// `vdwsph phase-diagram`: input checks, then the table or CSV (include/vdwsph/phase_diagram.hpp).
#include "vdwsph/phase_diagram.hpp"

#include "vdwsph/case.hpp"
#include "vdwsph/thermo.hpp"

#include <toml++/toml.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ostream>

namespace vdw {

namespace {

std::string num6(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

bool normal_positive(double v) { return std::isnormal(v) && v > 0.0; }

std::string fluid_text(const VanDerWaals &f) {
  return "fluid.kB = " + num6(f.kB) + ", fluid.alpha = " + num6(f.alpha) +
         ", fluid.beta = " + num6(f.beta);
}

} // namespace

VanDerWaals phase_diagram_fluid(const std::vector<std::string> &sets) {
  VanDerWaals f;
  std::string given; // the keys set, for messages about their combination
  for (const auto &s : sets) {
    const auto eq = s.find('=');
    const std::string key = s.substr(0, eq);
    double *target = key == "fluid.kB"      ? &f.kB
                     : key == "fluid.alpha" ? &f.alpha
                     : key == "fluid.beta"  ? &f.beta
                                            : nullptr;
    if (eq == std::string::npos || !target)
      throw CaseError("--set '" + s +
                      "': phase-diagram uses only fluid.kB, fluid.alpha and fluid.beta "
                      "(section.key=value)");
    const std::string value = s.substr(eq + 1);
    std::optional<double> v;
    try {
      const toml::table t = toml::parse("v = " + value);
      if (const auto *n = t.get("v"); n && n->is_integer())
        v = static_cast<double>(n->as_integer()->get());
      else if (n && n->is_floating_point())
        v = n->as_floating_point()->get();
    } catch (const toml::parse_error &) {
    }
    if (!v || !std::isfinite(*v) || !(*v > 0.0))
      throw CaseError("--set: key '" + key + "' = " + value + ": must be a finite number > 0");
    *target = *v;
    given += (given.empty() ? "" : ", ") + key;
  }
  const double Tc = f.T_critical(), rho_c = f.rho_critical(), p_c = f.p_critical();
  // The solvers work in tau = kB T beta / alpha and p beta^2 / alpha: those products must be
  // exact to round-off over [0.01 T_c, T_c], which holds when every factor is a normal number.
  const double tau_low = f.kB * (kPhaseDiagramTminLow * Tc) * f.beta / f.alpha;
  const double p_scale = f.alpha / (f.beta * f.beta);
  if (!normal_positive(Tc) || !normal_positive(rho_c) || !normal_positive(p_c) ||
      !normal_positive(f.kB * kPhaseDiagramTminLow * Tc) || !normal_positive(p_scale) ||
      !(std::abs(tau_low / (kPhaseDiagramTminLow * 8.0 / 27.0) - 1.0) < 1e-12))
    throw CaseError(
        "--set " + (given.empty() ? std::string("fluid.*") : given) + ": " + fluid_text(f) +
        " give the critical point T_c = 8 alpha/(27 beta kB) = " + num6(Tc) +
        ", rho_c = 1/(3 beta) = " + num6(rho_c) + ", p_c = alpha/(27 beta^2) = " + num6(p_c) +
        ": each must be a finite number in [1e-300, 1e300] or so (normal doubles, "
        "with kB T, alpha/beta^2 representable)");
  return f;
}

void write_phase_diagram(const PhaseDiagramRequest &rq, std::ostream &out) {
  const VanDerWaals f = phase_diagram_fluid(rq.sets);
  const Thermodynamics th(f);
  const double Tc = f.T_critical();
  const double lo = kPhaseDiagramTminLow * Tc, hi = kPhaseDiagramTminHigh * Tc;
  // The default fluid's 0.2, scaled with T_c for another fluid.
  double T_min = 0.2 * (Tc / VanDerWaals{}.T_critical());
  if (rq.T_min) {
    const std::string &s = *rq.T_min;
    char *end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    const bool parsed = !s.empty() && end == s.c_str() + s.size();
    if (!parsed || !std::isfinite(v) || v < lo || v > hi)
      throw CaseError("--T-min = " + s + ": must be a number in [" + num6(kPhaseDiagramTminLow) +
                      " T_c, " + num6(kPhaseDiagramTminHigh) + " T_c] = [" + num6(lo) + ", " +
                      num6(hi) + "] (T_c = " + num6(Tc) + " of " + fluid_text(f) + ")");
    T_min = v;
  }
  if (rq.points < 2 || rq.points > 100000)
    throw CaseError("--points = " + std::to_string(rq.points) + ": must be in [2, 100000]");
  if (rq.csv) {
    write_phase_diagram_csv(out, th, T_min, rq.points);
    return;
  }
  const auto cp = th.critical_point();
  out << "critical point: T_c = " << cp.T << ", rho_c = " << cp.rho_liquid
      << ", p_c = " << cp.p_coex << "\n";
  out << "        T    rho_vapor   rho_liquid       p_coex\n";
  char line[128];
  for (const auto &b : th.binodal_curve(T_min, 0.999 * cp.T, 12)) {
    std::snprintf(line, sizeof line, "%9.5g  %11.6g  %11.6g  %11.6g\n", b.T, b.rho_vapor,
                  b.rho_liquid, b.p_coex);
    out << line;
  }
}

} // namespace vdw
