// Drop analysis (paper Sec. IV; Eqs. 26, 27). Equations and conventions are in the header and in
// docs/analysis.md; the comments here explain the choices made on noisy particle data.
#include "vdwsph/analysis/drop_analysis.hpp"

#include "vdwsph/box.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace vdw {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string fmt(const char *f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

void check_size(const std::vector<double> &v, std::size_t n, const char *name) {
  if (v.size() != n)
    throw std::invalid_argument(std::string("analyze_drop: Snapshot.") + name + " has " +
                                std::to_string(v.size()) + " entries, expected " +
                                std::to_string(n) + " (the size of Snapshot.x)");
}

void validate(const Snapshot &s, const AnalysisOptions &o) {
  const std::size_t n = s.x.size();
  check_size(s.y, n, "y");
  check_size(s.rho, n, "rho");
  check_size(s.p, n, "p");
  check_size(s.T, n, "T");
  check_size(s.mass, n, "mass");
  if (!(s.box_length > 0.0) || !std::isfinite(s.box_length))
    throw std::invalid_argument("analyze_drop: Snapshot.box_length = " +
                                std::to_string(s.box_length) + ", must be finite and > 0");
  if (o.min_liquid_particles < 1)
    throw std::invalid_argument("analyze_drop: min_liquid_particles = " +
                                std::to_string(o.min_liquid_particles) + ", must be >= 1");
  if (n < static_cast<std::size_t>(o.min_liquid_particles))
    throw std::invalid_argument(
        "analyze_drop: snapshot has " + std::to_string(n) +
        " particles, fewer than min_liquid_particles = " + std::to_string(o.min_liquid_particles));
  if (o.min_vapor_particles < 1)
    throw std::invalid_argument("analyze_drop: min_vapor_particles = " +
                                std::to_string(o.min_vapor_particles) + ", must be >= 1");
  if (!(o.liquid_radius_fraction > 0.0))
    throw std::invalid_argument("analyze_drop: liquid_radius_fraction = " +
                                std::to_string(o.liquid_radius_fraction) + ", must be > 0");
}

// Mean and standard error of the mean of the selected values.
struct Accum {
  std::size_t n = 0;
  double s_rho = 0, s_p = 0, s_T = 0, q_rho = 0, q_p = 0, q_T = 0;
  void add(double rho, double p, double T) {
    ++n;
    s_rho += rho, s_p += p, s_T += T;
    q_rho += rho * rho, q_p += p * p, q_T += T * T;
  }
};

// Two-pass variance would be more accurate; the bulk values here vary by a few percent, so the
// one-pass cancellation error (~eps * mean^2 / var) stays far below the statistical error.
void mean_err(double s, double q, std::size_t n, double &mean, double &err) {
  if (n == 0) {
    mean = err = kNaN;
    return;
  }
  mean = s / static_cast<double>(n);
  if (n < 2) {
    err = kNaN;
    return;
  }
  const double var =
      std::max(0.0, (q - static_cast<double>(n) * mean * mean) / static_cast<double>(n - 1));
  err = std::sqrt(var / static_cast<double>(n));
}

PhaseAverage to_phase(const Accum &a) {
  PhaseAverage r;
  r.count = a.n;
  mean_err(a.s_rho, a.q_rho, a.n, r.rho, r.rho_err);
  mean_err(a.s_p, a.q_p, a.n, r.p, r.p_err);
  mean_err(a.s_T, a.q_T, a.n, r.T, r.T_err);
  return r;
}

// Circular mean (Bai & Breen 2008) of one periodic coordinate: map to an angle, average the unit
// vectors, map the mean angle back. Exact for any distribution symmetric about its center, and
// blind to where the periodic cut lies.
double circular_mean(const std::vector<double> &x, const std::vector<double> &w, double L) {
  double c = 0.0, s = 0.0;
  for (std::size_t j = 0; j < x.size(); ++j) {
    const double th = 2.0 * std::numbers::pi * x[j] / L;
    c += w[j] * std::cos(th);
    s += w[j] * std::sin(th);
  }
  return L * (std::atan2(-s, -c) + std::numbers::pi) / (2.0 * std::numbers::pi);
}

// Shell densities with the empty shells filled, for the Eq. 27 sum: leading empty shells (a
// sparse center) take the first non-empty value, gaps are interpolated linearly in r, and
// trailing empty shells (beyond the last particle) are vapor.
std::vector<double> filled_shell_density(const std::vector<ProfileRow> &prof, double rho_v) {
  std::vector<double> f(prof.size(), kNaN);
  std::vector<std::size_t> full;
  for (std::size_t i = 0; i < prof.size(); ++i)
    if (prof[i].count > 0)
      full.push_back(i);
  if (full.empty())
    return std::vector<double>(prof.size(), rho_v);
  for (std::size_t i = 0; i <= full.front(); ++i)
    f[i] = prof[full.front()].rho;
  for (std::size_t k = 0; k + 1 < full.size(); ++k) {
    const std::size_t a = full[k], b = full[k + 1];
    for (std::size_t i = a; i <= b; ++i) {
      const double t = static_cast<double>(i - a) / static_cast<double>(b - a);
      f[i] = (1.0 - t) * prof[a].rho + t * prof[b].rho;
    }
  }
  for (std::size_t i = full.back() + 1; i < prof.size(); ++i)
    f[i] = rho_v;
  return f;
}

// R^2 (rho_l - rho_v) = Σ_i (r_{i+1}^2 - r_i^2)(rho_i - rho_v): Eq. 27 integrated by parts, with
// ∫_{r_i}^{r_{i+1}} 2r dr done exactly, so a profile that is constant within each shell is summed
// without quadrature error.
double equimolar_from_profile(const std::vector<double> &filled, double dr, double rho_l,
                              double rho_v) {
  const double drho = rho_l - rho_v;
  if (!(drho > 0.0))
    return kNaN;
  double sum = 0.0;
  for (std::size_t i = 0; i < filled.size(); ++i) {
    const double r0 = dr * static_cast<double>(i), r1 = dr * static_cast<double>(i + 1);
    sum += (r1 * r1 - r0 * r0) * (filled[i] - rho_v);
  }
  const double R2 = sum / drho;
  return R2 >= 0.0 ? std::sqrt(R2) : kNaN;
}

} // namespace

DropAnalysis analyze_drop(const Snapshot &snap, const Thermodynamics &thermo,
                          const AnalysisOptions &opt) {
  validate(snap, opt);
  const std::size_t n = snap.x.size();
  const double L = snap.box_length;
  const PeriodicBox box{L};

  DropAnalysis a;
  a.time = snap.time;
  a.box_length = L;
  a.n_particles = n;

  const double r_max = opt.r_max.value_or(0.5 * L);
  if (!(r_max > 0.0) || r_max > 0.5 * L)
    throw std::invalid_argument("analyze_drop: r_max = " + std::to_string(r_max) +
                                ", must be in (0, L/2 = " + std::to_string(0.5 * L) + "]");
  if (!(opt.shell_width > 0.0) || opt.shell_width > r_max)
    throw std::invalid_argument("analyze_drop: shell_width = " + std::to_string(opt.shell_width) +
                                ", must be in (0, r_max = " + std::to_string(r_max) + "]");
  a.vapor_r_inner = opt.vapor_r_inner.value_or(0.5 * L - 3.0);
  a.vapor_r_outer = opt.vapor_r_outer.value_or(0.5 * L - 1.0);
  if (!(a.vapor_r_inner >= 0.0) || !(a.vapor_r_outer > a.vapor_r_inner) ||
      a.vapor_r_outer > 0.5 * L)
    throw std::invalid_argument(
        "analyze_drop: vapor ring [" + std::to_string(a.vapor_r_inner) + ", " +
        std::to_string(a.vapor_r_outer) +
        "] must satisfy 0 <= inner < outer <= L/2 = " + std::to_string(0.5 * L) +
        " (for small boxes set vapor_r_inner "
        "and vapor_r_outer)");

  // --- Center. Weight m * max(rho - rho_mid, 0): vapor particles get exactly zero weight however
  // many there are, and the densest (bulk) liquid counts most, so interface noise matters little.
  const auto [mn, mx] = std::minmax_element(snap.rho.begin(), snap.rho.end());
  a.rho_liquid_threshold = 0.5 * (*mn + *mx);
  std::vector<double> w(n);
  double wsum = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    w[j] = snap.mass[j] * std::max(snap.rho[j] - a.rho_liquid_threshold, 0.0);
    wsum += w[j];
  }
  if (!(wsum > 0.0)) // uniform density: no liquid/vapor contrast, plain mass weights
    for (std::size_t j = 0; j < n; ++j)
      w[j] = snap.mass[j];
  double cx = box.wrap(circular_mean(snap.x, w, L));
  double cy = box.wrap(circular_mean(snap.y, w, L));

  // Refinement: the circular mean is biased for a drop that is not symmetric; the mass-weighted
  // mean of minimum-image displacements of the liquid is the true center of mass once the center
  // is within L/2 of it, and its fixed point is reached in a few iterations.
  std::vector<std::size_t> liq;
  for (std::size_t j = 0; j < n; ++j)
    if (snap.rho[j] > a.rho_liquid_threshold)
      liq.push_back(j);
  if (liq.empty())
    for (std::size_t j = 0; j < n; ++j)
      liq.push_back(j);
  for (int it = 0; it < 100; ++it) {
    double mx_ = 0.0, my_ = 0.0, m = 0.0;
    for (std::size_t j : liq) {
      mx_ += snap.mass[j] * box.min_image(snap.x[j] - cx);
      my_ += snap.mass[j] * box.min_image(snap.y[j] - cy);
      m += snap.mass[j];
    }
    if (!(m > 0.0))
      break;
    const double dx = mx_ / m, dy = my_ / m;
    cx = box.wrap(cx + dx);
    cy = box.wrap(cy + dy);
    if (std::hypot(dx, dy) < 1e-13 * L)
      break;
  }
  a.center_x = cx;
  a.center_y = cy;

  std::vector<double> r(n);
  for (std::size_t j = 0; j < n; ++j)
    r[j] = std::hypot(box.min_image(snap.x[j] - cx), box.min_image(snap.y[j] - cy));

  // --- Radial profile. The 1e-9 keeps r_max/dr = integer from losing its last shell to round-off.
  a.shell_width = opt.shell_width;
  const auto n_shells = static_cast<std::size_t>(std::floor(r_max / opt.shell_width + 1e-9));
  const double r_edge = opt.shell_width * static_cast<double>(n_shells);
  std::vector<Accum> shells(n_shells);
  double mass_inside = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    const auto k = static_cast<std::size_t>(r[j] / opt.shell_width);
    if (k < n_shells) {
      shells[k].add(snap.rho[j], snap.p[j], snap.T[j]);
      mass_inside += snap.mass[j];
    }
  }
  a.profile.resize(n_shells);
  for (std::size_t k = 0; k < n_shells; ++k) {
    const PhaseAverage s = to_phase(shells[k]);
    a.profile[k] = {opt.shell_width * (static_cast<double>(k) + 0.5), s.count, s.rho, s.p, s.T};
  }

  // --- Vapor ring.
  Accum vap;
  for (std::size_t j = 0; j < n; ++j)
    if (r[j] >= a.vapor_r_inner && r[j] < a.vapor_r_outer)
      vap.add(snap.rho[j], snap.p[j], snap.T[j]);
  a.vapor_present = vap.n >= static_cast<std::size_t>(opt.min_vapor_particles);
  if (a.vapor_present) {
    a.vapor = to_phase(vap);
  } else {
    a.vapor = PhaseAverage{vap.n, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
  }
  // Without measurable vapor, the vapor density in Eq. 27 is taken as zero: a ring that holds
  // fewer than min_vapor_particles bounds it far below the liquid density.
  const double rho_v_R = a.vapor_present ? a.vapor.rho : 0.0;

  // --- Liquid circle and equimolar radius; the default circle depends on R, so iterate.
  std::vector<double> r_sorted = r;
  const auto kmin = static_cast<std::size_t>(opt.min_liquid_particles - 1);
  std::nth_element(r_sorted.begin(), r_sorted.begin() + static_cast<std::ptrdiff_t>(kmin),
                   r_sorted.end());
  const double r_min_count = r_sorted[kmin];
  auto liquid_average = [&](double rl) {
    Accum acc;
    for (std::size_t j = 0; j < n; ++j)
      if (r[j] <= rl)
        acc.add(snap.rho[j], snap.p[j], snap.T[j]);
    return to_phase(acc);
  };
  auto equimolar = [&](double rho_l) {
    return equimolar_from_profile(filled_shell_density(a.profile, rho_v_R), opt.shell_width, rho_l,
                                  rho_v_R);
  };
  if (opt.r_liquid) {
    if (!(*opt.r_liquid > 0.0))
      throw std::invalid_argument("analyze_drop: r_liquid = " + std::to_string(*opt.r_liquid) +
                                  ", must be > 0");
    a.r_liquid = *opt.r_liquid;
    a.liquid = liquid_average(a.r_liquid);
    a.R_equimolar = equimolar(a.liquid.rho);
  } else {
    // The particle set changes in steps, so the map r_liquid -> R could in principle cycle; after
    // the iteration cap the last radius is used, with the averages recomputed to match it.
    a.r_liquid = r_min_count;
    bool settled = false;
    for (int it = 0; it < 50 && !settled; ++it) {
      a.liquid = liquid_average(a.r_liquid);
      a.R_equimolar = equimolar(a.liquid.rho);
      if (!std::isfinite(a.R_equimolar))
        break;
      const double next = std::max(opt.liquid_radius_fraction * a.R_equimolar, r_min_count);
      settled = std::abs(next - a.r_liquid) <= 1e-12 * L;
      if (!settled)
        a.r_liquid = next;
    }
    if (!settled && std::isfinite(a.R_equimolar)) {
      a.liquid = liquid_average(a.r_liquid);
      a.R_equimolar = equimolar(a.liquid.rho);
    }
  }
  if (a.liquid.count == 0)
    throw std::runtime_error("analyze_drop: no particle within r_liquid = " +
                             std::to_string(a.r_liquid) + " of the drop center");

  const double drho = a.liquid.rho - rho_v_R;
  if (drho > 0.0) {
    const double R2m = (mass_inside / std::numbers::pi - rho_v_R * r_edge * r_edge) / drho;
    a.R_equimolar_mass = R2m >= 0.0 ? std::sqrt(R2m) : kNaN;
    const std::vector<double> filled = filled_shell_density(a.profile, rho_v_R);
    a.R2_boundary_term = filled.empty() ? 0.0 : r_edge * r_edge * (filled.back() - rho_v_R) / drho;
  } else {
    a.R_equimolar_mass = kNaN;
    a.R2_boundary_term = kNaN;
  }

  // --- Young-Laplace.
  if (a.vapor_present) {
    a.delta_p = a.liquid.p - a.vapor.p;
    a.sigma = a.R_equimolar * a.delta_p;
    a.sigma_err = a.R_equimolar * std::hypot(a.liquid.p_err, a.vapor.p_err);
    a.sigma_paper_eq26 = 0.5 * a.sigma;
  } else {
    a.delta_p = a.sigma = a.sigma_err = a.sigma_paper_eq26 = kNaN;
  }

  // --- The pressure of the momentum equation, over the same liquid circle and vapor ring.
  const double alpha = thermo.eos().alpha;
  // Snapshots without rho^H (or H) leave these NaN.
  const bool has_long = snap.rho_long.size() == n, has_H = snap.H.size() == n;
  auto dynamic_p = [&](double r_lo, double r_hi) {
    if (!has_long)
      return kNaN;
    double sum = 0.0;
    std::size_t count = 0;
    for (std::size_t j = 0; j < n; ++j)
      if (r[j] >= r_lo && r[j] < r_hi) {
        sum += snap.p[j] + alpha * snap.rho[j] * (snap.rho[j] - snap.rho_long[j]);
        ++count;
      }
    return count ? sum / static_cast<double>(count) : kNaN;
  };
  a.p_liquid_dynamic = dynamic_p(-1.0, std::nextafter(a.r_liquid, kInf));
  a.p_vapor_dynamic = a.vapor_present ? dynamic_p(a.vapor_r_inner, a.vapor_r_outer) : kNaN;
  a.sigma_dynamic = a.R_equimolar * (a.p_liquid_dynamic - a.p_vapor_dynamic);

  // --- The vapor by mass count.
  if (opt.vapor_count_r_inner) {
    a.vapor_count_r_inner = *opt.vapor_count_r_inner;
  } else if (has_H && a.vapor_present) {
    double H_sum = 0.0;
    std::size_t H_count = 0;
    for (std::size_t j = 0; j < n; ++j)
      if (r[j] >= a.vapor_r_inner && r[j] < a.vapor_r_outer && std::isfinite(snap.H[j]))
        H_sum += snap.H[j], ++H_count;
    a.vapor_count_r_inner =
        H_count ? std::min(a.R_equimolar + H_sum / static_cast<double>(H_count), a.vapor_r_inner)
                : kNaN;
  } else {
    a.vapor_count_r_inner = kNaN;
  }
  const double rc = a.vapor_count_r_inner;
  if (std::isfinite(rc) && rc > 0.0 && rc <= 0.5 * L) {
    double m_out = 0.0;
    for (std::size_t j = 0; j < n; ++j)
      if (r[j] >= rc)
        m_out += snap.mass[j];
    a.rho_vapor_count = m_out / (L * L - std::numbers::pi * rc * rc);
  } else {
    a.rho_vapor_count = kNaN;
  }

  // --- vdW reference at the liquid temperature. Each lookup is guarded on its own so that one
  // failing root search (e.g. p_l below the liquid spinodal pressure) does not hide the others.
  a.T_critical = thermo.eos().T_critical();
  const double Tl = a.liquid.T;
  a.subcritical = std::isfinite(Tl) && Tl > 0.0 && Tl < a.T_critical;
  a.binodal_rho_liquid = a.binodal_rho_vapor = a.binodal_p = kNaN;
  a.rel_dev_rho_liquid = a.rel_dev_rho_vapor = kNaN;
  a.rho_liquid_laplace_expected = a.rho_liquid_compressibility_expected = a.kappa_T_liquid = kNaN;
  a.spinodal_rho_low = a.spinodal_rho_high = kNaN;
  auto note = [&](const std::string &what, const std::exception &e) {
    a.reference_note += (a.reference_note.empty() ? "" : "; ") + what + ": " + e.what();
  };
  if (!a.subcritical) {
    a.reference_note = "T_liquid = " + fmt("%.6g", Tl) +
                       " is not in (0, T_c = " + fmt("%.6g", a.T_critical) +
                       "): no liquid-vapor coexistence";
  } else {
    try {
      const CoexistencePoint b = thermo.binodal(Tl);
      a.binodal_rho_liquid = b.rho_liquid;
      a.binodal_rho_vapor = b.rho_vapor;
      a.binodal_p = b.p_coex;
      a.rel_dev_rho_liquid = (a.liquid.rho - b.rho_liquid) / b.rho_liquid;
      if (a.vapor_present)
        a.rel_dev_rho_vapor = (a.vapor.rho - b.rho_vapor) / b.rho_vapor;
      a.kappa_T_liquid = thermo.isothermal_compressibility(b.rho_liquid, Tl);
      a.rho_liquid_compressibility_expected =
          b.rho_liquid * (1.0 + a.kappa_T_liquid * (a.liquid.p - b.p_coex));
    } catch (const std::exception &e) {
      note("binodal", e);
    }
    try {
      a.rho_liquid_laplace_expected = thermo.rho_liquid_at(a.liquid.p, Tl);
    } catch (const std::exception &e) {
      note("rho_liquid_at(p_liquid, T_liquid)", e);
    }
    try {
      const SpinodalPoint s = thermo.spinodal(Tl);
      a.spinodal_rho_low = s.rho_low;
      a.spinodal_rho_high = s.rho_high;
    } catch (const std::exception &e) {
      note("spinodal", e);
    }
  }
  return a;
}

namespace {
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
} // namespace

nlohmann::json to_json(const DropAnalysis &a) {
  nlohmann::json j;
  j["time"] = num(a.time);
  j["box_length"] = num(a.box_length);
  j["n_particles"] = a.n_particles;
  j["center_x"] = num(a.center_x);
  j["center_y"] = num(a.center_y);
  j["rho_liquid_threshold"] = num(a.rho_liquid_threshold);
  j["shell_width"] = num(a.shell_width);
  j["r_liquid"] = num(a.r_liquid);
  j["vapor_r_inner"] = num(a.vapor_r_inner);
  j["vapor_r_outer"] = num(a.vapor_r_outer);
  j["n_liquid"] = a.liquid.count;
  j["n_vapor"] = a.vapor.count;
  j["vapor_present"] = a.vapor_present;
  j["rho_liquid"] = num(a.liquid.rho);
  j["rho_liquid_err"] = num(a.liquid.rho_err);
  j["p_liquid"] = num(a.liquid.p);
  j["p_liquid_err"] = num(a.liquid.p_err);
  j["T_liquid"] = num(a.liquid.T);
  j["T_liquid_err"] = num(a.liquid.T_err);
  j["rho_vapor"] = num(a.vapor.rho);
  j["rho_vapor_err"] = num(a.vapor.rho_err);
  j["p_vapor"] = num(a.vapor.p);
  j["p_vapor_err"] = num(a.vapor.p_err);
  j["T_vapor"] = num(a.vapor.T);
  j["T_vapor_err"] = num(a.vapor.T_err);
  j["R_equimolar"] = num(a.R_equimolar);
  j["R_equimolar_mass"] = num(a.R_equimolar_mass);
  j["R2_boundary_term"] = num(a.R2_boundary_term);
  j["delta_p"] = num(a.delta_p);
  j["sigma"] = num(a.sigma);
  j["sigma_err"] = num(a.sigma_err);
  j["sigma_paper_eq26"] = num(a.sigma_paper_eq26);
  j["sigma_paper_eq26_err"] = num(0.5 * a.sigma_err);
  j["vapor_count_r_inner"] = num(a.vapor_count_r_inner);
  j["rho_vapor_count"] = num(a.rho_vapor_count);
  j["p_liquid_dynamic"] = num(a.p_liquid_dynamic);
  j["p_vapor_dynamic"] = num(a.p_vapor_dynamic);
  j["sigma_dynamic"] = num(a.sigma_dynamic);
  j["T_critical"] = num(a.T_critical);
  j["subcritical"] = a.subcritical;
  j["reference_note"] = a.reference_note;
  j["binodal_rho_liquid"] = num(a.binodal_rho_liquid);
  j["binodal_rho_vapor"] = num(a.binodal_rho_vapor);
  j["binodal_p"] = num(a.binodal_p);
  j["rel_dev_rho_liquid"] = num(a.rel_dev_rho_liquid);
  j["rel_dev_rho_vapor"] = num(a.rel_dev_rho_vapor);
  j["rho_liquid_laplace_expected"] = num(a.rho_liquid_laplace_expected);
  j["rho_liquid_compressibility_expected"] = num(a.rho_liquid_compressibility_expected);
  j["kappa_T_liquid"] = num(a.kappa_T_liquid);
  j["spinodal_rho_low"] = num(a.spinodal_rho_low);
  j["spinodal_rho_high"] = num(a.spinodal_rho_high);
  nlohmann::json prof = nlohmann::json::array();
  for (const ProfileRow &row : a.profile)
    prof.push_back({{"r_mid", num(row.r_mid)},
                    {"count", row.count},
                    {"rho", num(row.rho)},
                    {"p", num(row.p)},
                    {"T", num(row.T)}});
  j["profile"] = std::move(prof);
  return j;
}

std::string format_report(const DropAnalysis &a) {
  auto pm = [](double v, double e) {
    if (!std::isfinite(v))
      return std::string("n/a");
    return fmt("%.6g", v) + (std::isfinite(e) ? " +- " + fmt("%.2g", e) : std::string());
  };
  auto g = [](double v) { return std::isfinite(v) ? fmt("%.6g", v) : std::string("n/a"); };
  auto pct = [](double v) {
    return std::isfinite(v) ? fmt("%+.2f %%", 100.0 * v) : std::string("n/a");
  };
  std::string s;
  s += "Drop analysis at t = " + g(a.time) + " (L = " + g(a.box_length) + ", " +
       std::to_string(a.n_particles) + " particles; reduced units)\n";
  s += "  center             (" + g(a.center_x) + ", " + g(a.center_y) + ")\n";
  s += "  liquid  r < " + g(a.r_liquid) + "  (" + std::to_string(a.liquid.count) + " particles)\n";
  s += "    rho_l = " + pm(a.liquid.rho, a.liquid.rho_err) +
       "   p_l = " + pm(a.liquid.p, a.liquid.p_err) + "   T_l = " + pm(a.liquid.T, a.liquid.T_err) +
       "\n";
  s += "  vapor   " + g(a.vapor_r_inner) + " <= r < " + g(a.vapor_r_outer) + "  (" +
       std::to_string(a.vapor.count) + " particles)" +
       (a.vapor_present ? std::string() : "  -> vapor absent") + "\n";
  if (a.vapor_present)
    s += "    rho_v = " + pm(a.vapor.rho, a.vapor.rho_err) +
         "   p_v = " + pm(a.vapor.p, a.vapor.p_err) + "   T_v = " + pm(a.vapor.T, a.vapor.T_err) +
         "\n";
  s += "  equimolar radius   R = " + g(a.R_equimolar) + " (profile, Eq. 27), " +
       g(a.R_equimolar_mass) + " (mass count)\n";
  s += "  Young-Laplace      p_l - p_v = " +
       pm(a.delta_p, std::hypot(a.liquid.p_err, a.vapor.p_err)) + "\n";
  s += "    sigma = R (p_l - p_v)       = " + pm(a.sigma, a.sigma_err) + "   (2D)\n";
  s += "    sigma_paper_eq26 = sigma/2  = " + pm(a.sigma_paper_eq26, 0.5 * a.sigma_err) +
       "   (Eq. 26 as printed, 3D form)\n";
  s += "    sigma_dynamic = R (p_l - p_v), p = p_rep - alpha rho rho^H = " + g(a.sigma_dynamic) +
       "\n";
  s += "  vapor by mass count, r >= " + g(a.vapor_count_r_inner) +
       ":  rho_v = " + g(a.rho_vapor_count) + "\n";
  s += "  vdW reference at T_l (T_c = " + g(a.T_critical) + ")\n";
  if (a.subcritical) {
    s += "    binodal rho_l = " + g(a.binodal_rho_liquid) + "  (deviation " +
         pct(a.rel_dev_rho_liquid) + ")\n";
    s += "    binodal rho_v = " + g(a.binodal_rho_vapor) + "  (deviation " +
         pct(a.rel_dev_rho_vapor) + ")\n";
    s += "    p_coex = " + g(a.binodal_p) + "   spinodal rho = " + g(a.spinodal_rho_low) + ", " +
         g(a.spinodal_rho_high) + "\n";
    s += "    liquid at (p_l, T_l): rho = " + g(a.rho_liquid_laplace_expected) +
         "   linearised (kappa_T = " + g(a.kappa_T_liquid) +
         "): " + g(a.rho_liquid_compressibility_expected) + "\n";
  }
  if (!a.reference_note.empty())
    s += "    note: " + a.reference_note + "\n";
  return s;
}

void write_profiles_csv(const std::filesystem::path &path, const DropAnalysis &a) {
  std::ofstream out(path);
  if (!out)
    throw std::runtime_error("write_profiles_csv: cannot open '" + path.string() + "' for writing");
  out.precision(17);
  out << "r_mid,count,rho,p,T\n";
  auto v = [](double x) { return std::isfinite(x) ? fmt("%.17g", x) : std::string("nan"); };
  for (const ProfileRow &row : a.profile)
    out << v(row.r_mid) << ',' << row.count << ',' << v(row.rho) << ',' << v(row.p) << ','
        << v(row.T) << '\n';
  if (!out)
    throw std::runtime_error("write_profiles_csv: error while writing '" + path.string() + "'");
}

} // namespace vdw
