// `vdwsph sweep FILE --theory`: every drop of a sweep beside the finite-drop theory of that drop
// (docs/finite_drop_theory.md), and each temperature sequence's Clausius-Clapeyron slope and
// sigma(T) beside the same fits to the theory's values, with the targets of the coexistence
// issue (docs/resolution_study.md, "Targets").
#include "vdwsph/analysis/interface_theory.hpp"
#include "vdwsph/analysis/plots.hpp"
#include "vdwsph/analysis/report.hpp"
#include "vdwsph/case.hpp"
#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/sweep/sweep.hpp"
#include "vdwsph/thermo.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <ostream>
#include <sstream>

namespace vdw {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double number(const nlohmann::json &j, const char *key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : kNaN;
}

std::string fmt(double v, const char *f) {
  if (!std::isfinite(v))
    return "—";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The per-drop deviations from the theory and their bounds. The Young-Laplace target is the
// transmitted pressure's; the EOS pressure's (sigma_dynamic) is shown beside it and not counted:
// the SPH liquid's pressure factor biases it by ~30 % at every resolution
// (transmitted_pressure.hpp). So is the vapor density that the ring's pressure factor S_v alone
// implies at the theory's p_v, the part of dev rho_v that refinement does not remove while ADKE
// holds S_v fixed (vapor_density_transmitting).
struct Target {
  const char *key, *label;
  double bound;
  bool counted;
};
constexpr Target kTargets[] = {
    {"rel_dev_rho_liquid", "ρ_l", 0.003, true},
    {"rel_dev_rho_vapor", "ρ_v ring", 0.05, true},
    {"rel_dev_rho_vapor_count", "ρ_v count", 0.05, true},
    {"rel_dev_sigma_transmitted", "σ_trans", 0.10, true},
    {"rel_dev_sigma_virial", "σ_virial", 0.10, true},
    {"rel_dev_sigma_dynamic", "σ_dyn (not a target)", 0.10, false},
    {"rel_dev_rho_vapor_pressure_factor", "ρ_v floor at S_v (not a target)", 0.05, false}};
// The Clausius-Clapeyron target is the fit to the vapor pressures the particles transmit
// (p_vapor_transmitted): the EOS pressure of the vapor, p_rep(rho) - alpha rho^2, is not the
// force per length its pairs carry, and its pressure factor S_v runs from 0.955 (T_l = 0.64) to
// 0.991 (T_l = 0.73) at N = 5,625, which tilts that fit by 5 points (docs/resolution_study.md).
// The fit to the EOS pressures is shown beside it and not counted.
constexpr double kClapeyronBound = 0.05;

struct Drop {
  std::string name, sequence, status;
  bool equilibrium = false, theory_drop = false;
  std::string theory_note;
  double T_l = kNaN, p_v = kNaN, p_v_transmitted = kNaN, p_v_theory = kNaN, sigma = kNaN,
         sigma_theory = kNaN, sigma_transmitted = kNaN, sigma_virial = kNaN,
         sigma_virial_theory = kNaN;
  nlohmann::json theory;
};

// The sequence of a point: every varying parameter but the initial temperature.
std::string sequence_of(const SweepPoint &p) {
  std::string s;
  for (const auto &[k, v] : p.parameters)
    if (k != "fluid.T0")
      s += (s.empty() ? "" : ", ") + k + " = " + v;
  return s.empty() ? "all points" : s;
}

// Slope of sigma(T) and the Clausius-Clapeyron fit of one sequence, measured and theory.
struct SequenceFit {
  int n = 0;
  double T_min = kNaN, T_max = kNaN;
  double dH_transmitted = kNaN, dH = kNaN, dH_theory = kNaN, dH_flat = kNaN;
  bool transmits_nonpositive = false; // a drop whose vapor transmits p <= 0: no ln p to fit
  double sigma_slope = kNaN, sigma_slope_theory = kNaN, transmitted_slope = kNaN,
         virial_slope = kNaN, virial_slope_theory = kNaN;
};

double slope_of(const std::vector<double> &x, const std::vector<double> &y) {
  std::vector<double> xs, ys;
  for (std::size_t k = 0; k < x.size(); ++k)
    if (std::isfinite(x[k]) && std::isfinite(y[k])) {
      xs.push_back(x[k]);
      ys.push_back(y[k]);
    }
  if (xs.size() < 2)
    return kNaN;
  try {
    return line_fit(xs, ys).slope;
  } catch (const std::invalid_argument &) {
    return kNaN;
  }
}

SequenceFit fit_sequence(const std::vector<const Drop *> &drops, const Thermodynamics &th) {
  SequenceFit f;
  std::vector<double> T, pv, pvtr, pvt, s, st, stm, sv, svt;
  for (const Drop *d : drops) {
    if (!(std::isfinite(d->T_l) && d->p_v > 0 && d->p_v_theory > 0))
      continue;
    T.push_back(d->T_l);
    pv.push_back(d->p_v);
    pvtr.push_back(d->p_v_transmitted);
    pvt.push_back(d->p_v_theory);
    s.push_back(d->sigma);
    st.push_back(d->sigma_theory);
    stm.push_back(d->sigma_transmitted);
    sv.push_back(d->sigma_virial);
    svt.push_back(d->sigma_virial_theory);
  }
  f.n = static_cast<int>(T.size());
  // The range and the flag describe the drops of the sequence even where there is no fit.
  f.transmits_nonpositive = std::any_of(pvtr.begin(), pvtr.end(), [](double p) { return p <= 0; });
  if (f.n == 0)
    return f;
  f.T_min = *std::min_element(T.begin(), T.end());
  f.T_max = *std::max_element(T.begin(), T.end());
  if (f.n < 2)
    return f;
  try {
    f.dH = -clapeyron_fit(T, pv).slope;
    f.dH_theory = -clapeyron_fit(T, pvt).slope;
    f.dH_flat = -exact_clapeyron_fit(th, T).slope;
    // No fit when a drop lacks a transmitted pressure (adaptive range: NaN) or has p <= 0.
    if (std::all_of(pvtr.begin(), pvtr.end(), [](double p) { return p > 0; }))
      f.dH_transmitted = -clapeyron_fit(T, pvtr).slope;
  } catch (const std::invalid_argument &) {
    // All temperatures equal: no slope to read.
  }
  f.sigma_slope = slope_of(T, s);
  f.sigma_slope_theory = slope_of(T, st);
  f.transmitted_slope = slope_of(T, stm);
  f.virial_slope = slope_of(T, sv);
  f.virial_slope_theory = slope_of(T, svt);
  return f;
}

std::string verdict(bool met) { return met ? "met" : "not met"; }

} // namespace

nlohmann::json write_coexistence_report(const Sweep &sw, const fs::path &out, std::ostream *log) {
  check_point_folders(sw, out, "sweep --theory");
  const Case base = load_case(sw.template_file);
  const Thermodynamics th(base.model.eos);
  std::vector<Drop> drops;
  std::vector<std::pair<std::string, std::string>> left_out; // point, why
  for (const SweepPoint &p : sw.points) {
    const fs::path d = out / p.name;
    if (!fs::exists(d / kSweepResultName))
      continue;
    ReportOptions ro;
    ro.theory = true;
    ro.plots = false;
    nlohmann::json a, eq = nlohmann::json::object();
    try {
      a = analyze_path(d, ro, nullptr);
    } catch (const std::exception &e) {
      left_out.emplace_back(p.name, std::string("not analyzed: ") + e.what());
      continue;
    }
    if (const std::string stale = stale_analysis_note(d, a); !stale.empty()) {
      left_out.emplace_back(p.name, stale);
      continue;
    }
    if (fs::exists(d / "equilibrium.json")) {
      eq = nlohmann::json::parse(std::ifstream(d / "equilibrium.json"), nullptr, false);
      if (eq.is_discarded() && log)
        *log << "sweep --theory: " << p.name
             << ": equilibrium.json unreadable: counted as not in "
                "equilibrium\n";
    }
    Drop r;
    r.name = p.name;
    r.sequence = sequence_of(p);
    // A run that failed after it met the criterion (equilibrium.stop = false) is not a drop in
    // equilibrium: its last snapshot may be of the failure's approach.
    const nlohmann::json rec =
        nlohmann::json::parse(std::ifstream(d / kSweepResultName), nullptr, false);
    r.status = rec.is_object() && rec.contains("status") && rec["status"].is_string()
                   ? rec["status"].get<std::string>()
                   : "unknown";
    r.equilibrium = r.status == "ok" && eq.is_object() && eq.contains("reached") &&
                    eq["reached"].is_boolean() && eq["reached"].get<bool>();
    const auto th_it = a.find("finite_drop_theory");
    if (th_it != a.end() && th_it->is_object())
      r.theory = *th_it;
    else
      r.theory = nlohmann::json::object();
    r.theory_drop = r.theory.value("drop_exists", false);
    if (r.theory.contains("note") && r.theory["note"].is_string())
      r.theory_note = r.theory["note"].get<std::string>();
    r.T_l = number(a, "T_liquid");
    r.p_v = number(a, "p_vapor");
    r.p_v_transmitted = number(a, "p_vapor_transmitted");
    r.sigma = number(a, "sigma_dynamic");
    r.sigma_transmitted = number(a, "sigma_transmitted");
    r.sigma_virial = number(a, "sigma_virial");
    if (r.theory_drop) {
      r.p_v_theory = number(r.theory, "p_vapor");
      r.sigma_theory = number(r.theory, "sigma_laplace");
      r.sigma_virial_theory = number(r.theory, "sigma_virial");
    }
    drops.push_back(std::move(r));
  }

  std::ostringstream md;
  md << "# Coexistence against the finite-drop theory\n\nsweep `" << sw.file.string() << "`, "
     << drops.size() << " of " << sw.points.size()
     << " points analyzed. Deviations are measured / theory − 1 of the same drop (N, M, L², K, H0, "
        "kernel) at its own T_l; targets: ρ_l 0.3 %, ρ_v 5 %, σ 10 %, drops in equilibrium "
        "only.\n\n| point | eq. | T_l |";
  for (const auto &t : kTargets)
    md << " dev " << t.label << " |";
  md << " p_v trans. / EOS (theory) |\n|---|---|---|";
  for (std::size_t k = 0; k < std::size(kTargets); ++k)
    md << "---|";
  md << "---|\n";
  int counted = 0, met = 0, no_theory_drop = 0;
  nlohmann::json jdrops = nlohmann::json::array();
  for (const Drop &d : drops) {
    md << "| " << d.name << " | " << (d.equilibrium ? "yes" : "no")
       << (d.status == "ok" ? "" : " (" + d.status + ")") << " | " << fmt(d.T_l, "%.4f") << " |";
    nlohmann::json jd = {{"point", d.name},
                         {"sequence", d.sequence},
                         {"status", d.status},
                         {"equilibrium", d.equilibrium},
                         {"T_l", d.T_l},
                         {"theory_drop", d.theory_drop},
                         {"p_vapor", d.p_v},
                         {"p_vapor_transmitted", d.p_v_transmitted},
                         {"p_vapor_theory", d.p_v_theory}};
    if (!d.theory_drop) {
      ++no_theory_drop;
      md << " theory: no drop (" << d.theory_note << ") |";
      for (std::size_t k = 1; k < std::size(kTargets); ++k)
        md << " |";
      md << " — |\n";
      jdrops.push_back(jd);
      continue;
    }
    for (const auto &t : kTargets) {
      const double e = number(d.theory, t.key);
      jd[t.key] = e;
      md << " " << fmt(100.0 * e, "%+.2f %%") << " |";
      if (t.counted && d.equilibrium && std::isfinite(e)) {
        ++counted;
        met += std::abs(e) < t.bound;
      }
    }
    md << " " << fmt(d.p_v_transmitted, "%.5f") << " / " << fmt(d.p_v, "%.5f") << " ("
       << fmt(d.p_v_theory, "%.5f") << ") |\n";
    jdrops.push_back(jd);
  }
  if (!left_out.empty()) {
    md << "\nPoints with a result that are left out:\n\n";
    for (const auto &[name, why] : left_out) {
      md << "- " << name << ": " << why << "\n";
      if (log)
        *log << "sweep --theory: " << name << ": " << why << "\n";
    }
  }
  md << "\nPer-drop targets met: " << met << " of " << counted
     << " (drops in equilibrium that the theory has). Points where the theory has no drop: "
     << no_theory_drop << ".\n";

  std::map<std::string, std::vector<const Drop *>> sequences;
  for (const Drop &d : drops)
    if (d.equilibrium && d.theory_drop)
      sequences[d.sequence].push_back(&d);
  for (auto &[name, list] : sequences)
    std::sort(list.begin(), list.end(),
              [](const Drop *a, const Drop *b) { return a->T_l < b->T_l; });
  md << "\n## Temperature sequences (drops in equilibrium)\n\nΔH/k_B = −d ln p_v/d(1/T) fitted "
        "(Eq. 29) to the vapor pressures the drops' particles transmit (the target), to their EOS "
        "pressures (not a target), to the theory's at the same T_l, and to the flat binodal's; "
        "dσ/dT of the Young–Laplace routes (transmitted and EOS pressure; one theory) and of the "
        "virial route.\n\n"
        "| sequence | drops | T_l range | ΔH/k_B | theory | flat binodal | ΔH / theory − 1 | "
        "ΔH/k_B, EOS p (dev) | dσ_trans/dT (theory) | dσ_dyn/dT | dσ_vir/dT (theory) |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
  nlohmann::json jseq = nlohmann::json::array();
  std::ostringstream dat;
  for (const auto &[name, list] : sequences) {
    const SequenceFit f = fit_sequence(list, th);
    const double rel = f.dH_transmitted / f.dH_theory - 1, rel_eos = f.dH / f.dH_theory - 1;
    md << "| " << name << " | " << f.n << " | " << fmt(f.T_min, "%.3f") << "–"
       << fmt(f.T_max, "%.3f") << " | " << fmt(f.dH_transmitted, "%.3f") << " | "
       << fmt(f.dH_theory, "%.3f") << " | " << fmt(f.dH_flat, "%.3f") << " | "
       << fmt(100.0 * rel, "%+.1f %%") << " ("
       << (std::isfinite(rel)        ? verdict(std::abs(rel) < kClapeyronBound)
           : f.transmits_nonpositive ? "not met: a vapor transmits p ≤ 0"
                                     : "—")
       << ") | " << fmt(f.dH, "%.3f") << " (" << fmt(100.0 * rel_eos, "%+.1f %%") << ") | "
       << fmt(f.transmitted_slope, "%+.3f") << " (" << fmt(f.sigma_slope_theory, "%+.3f") << ") | "
       << fmt(f.sigma_slope, "%+.3f") << " | " << fmt(f.virial_slope, "%+.3f") << " ("
       << fmt(f.virial_slope_theory, "%+.3f") << ") |\n";
    jseq.push_back({{"sequence", name},
                    {"drops", f.n},
                    {"dH_transmitted", f.dH_transmitted},
                    {"dH_transmitted_rel_dev", rel},
                    {"vapor_transmits_nonpositive_pressure", f.transmits_nonpositive},
                    {"dH", f.dH},
                    {"dH_theory", f.dH_theory},
                    {"dH_flat_binodal", f.dH_flat},
                    {"dH_rel_dev", rel_eos},
                    {"dsigma_dT", f.sigma_slope},
                    {"dsigma_dT_theory", f.sigma_slope_theory},
                    {"dsigma_transmitted_dT", f.transmitted_slope},
                    {"dsigma_virial_dT", f.virial_slope},
                    {"dsigma_virial_dT_theory", f.virial_slope_theory}});
    // One gnuplot block per sequence: 1/T, ln p_v, ln p_v theory, T, sigma, theory, ln p_coex,
    // sigma transmitted, ln p_v transmitted.
    dat << "# 1/T_l ln_p_v ln_p_v_theory T_l sigma_dynamic sigma_laplace_theory ln_p_coex "
           "sigma_transmitted ln_p_v_transmitted: "
        << name << "\n";
    for (const Drop *d : list)
      dat << fmt(1.0 / d->T_l, "%.8g") << " " << fmt(std::log(d->p_v), "%.8g") << " "
          << fmt(std::log(d->p_v_theory), "%.8g") << " " << fmt(d->T_l, "%.8g") << " "
          << fmt(d->sigma, "%.8g") << " " << fmt(d->sigma_theory, "%.8g") << " "
          << fmt(std::log(th.binodal(d->T_l).p_coex), "%.8g") << " "
          << fmt(d->sigma_transmitted, "%.8g") << " " << fmt(std::log(d->p_v_transmitted), "%.8g")
          << "\n";
    dat << "\n\n";
  }
  nlohmann::json jleft = nlohmann::json::array();
  for (const auto &[name, why] : left_out)
    jleft.push_back({{"point", name}, {"reason", why}});
  const nlohmann::json summary = {{"drops", jdrops},
                                  {"left_out", jleft},
                                  {"sequences", jseq},
                                  {"targets_met", met},
                                  {"targets_counted", counted}};
  io::write_text_atomically(out / "coexistence.md", md.str());
  io::write_text_atomically(out / "coexistence.json", summary.dump(1) + "\n");
  if (!sequences.empty()) {
    std::ostringstream gp;
    gp << plot_preamble("coexistence", 1450, 700)
       << "set multiplot layout 1,2\nset key outside below left Left reverse noenhanced\n"
       << "set xlabel '1/T_l'\nset ylabel 'ln p_v'\n"
       << "set title 'Clausius–Clapeyron: transmitted p (filled), EOS p (open), theory (lines)'\n"
          "plot ";
    int block = 0;
    for (const auto &[name, list] : sequences) {
      gp << (block ? ", \\\n     " : "") << "'coexistence.dat' index " << block
         << " u 1:9 w p pt 7 lc " << block + 1 << " t '" << name << "', '' index " << block
         << " u 1:2 w p pt 6 lc " << block + 1 << " t 'EOS p', '' index " << block
         << " u 1:3 w l lc " << block + 1 << " t 'theory', '' index " << block
         << " u 1:7 w l dt 2 lc black t " << (block ? "''" : "'flat binodal'");
      ++block;
    }
    gp << "\nset xlabel 'T_l'\nset ylabel 'σ (Young–Laplace)'\n"
       << "set title 'Surface tension: transmitted p (filled), EOS p (open), theory (lines)'\n"
          "plot ";
    block = 0;
    for (const auto &[name, list] : sequences) {
      gp << (block ? ", \\\n     " : "") << "'coexistence.dat' index " << block
         << " u 4:8 w p pt 7 lc " << block + 1 << " t '" << name << "', '' index " << block
         << " u 4:5 w p pt 6 lc " << block + 1 << " t 'EOS p', '' index " << block
         << " u 4:6 w l lc " << block + 1 << " t 'theory σ_L'";
      ++block;
    }
    gp << "\nunset multiplot\n";
    try {
      render_plot(out, "coexistence", dat.str(), gp.str());
    } catch (const std::exception &e) {
      if (log)
        *log << "sweep --theory: " << e.what() << "; coexistence.gp kept\n";
    }
  }
  if (log)
    *log << md.str();
  return summary;
}

} // namespace vdw
