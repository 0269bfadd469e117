// The sweep report: the paper's Figs. 1-8 as PNG (gnuplot) from a sweep's results, the exact
// theory beside them (binodal and spinodal, square-gradient surface tension, the Clapeyron slope
// of the binodal), the Clausius-Clapeyron and exponential fits, and report.md with the tables.
// docs/sweeps.md describes each figure and the fit filters.
#include "vdwsph/analysis/interface_theory.hpp"
#include "vdwsph/analysis/plots.hpp"
#include "vdwsph/case.hpp"
#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/io/h5part.hpp"
#include "vdwsph/sweep/sweep.hpp"
#include "vdwsph/thermo.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <ostream>
#include <sstream>

namespace vdw {

namespace fs = std::filesystem;

namespace {

constexpr double nan_v = std::numeric_limits<double>::quiet_NaN();

double num(const nlohmann::json &row, const char *key) {
  return row.contains(key) && row[key].is_number() ? row[key].get<double>() : nan_v;
}

std::string g(double v, int digits = 5) {
  if (!std::isfinite(v))
    return "NaN";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// A row of the sweep as the figures need it.
struct Row {
  const nlohmann::json *j;
  std::string name, folder;
  double mass, K, rho0, T0, T_l, T_v, rho_l, rho_v, p_v, R, R_sd, sigma, sigma_sd, sg_K, sg_Kt,
      rho_lb;
  bool equilibrium, vapor;
};

Row row_of(const nlohmann::json &j) {
  Row r{&j,
        j.value("name", ""),
        j.value("folder", ""),
        num(j, "mass"),
        num(j, "K"),
        num(j, "rho0"),
        num(j, "T0"),
        num(j, "T_liquid"),
        num(j, "T_vapor"),
        num(j, "rho_liquid"),
        num(j, "rho_vapor"),
        num(j, "p_vapor"),
        num(j, "R"),
        num(j, "R_sd"),
        num(j, "sigma"),
        num(j, "sigma_sd"),
        num(j, "sigma_sg_K"),
        num(j, "sigma_sg_K_total"),
        num(j, "rho_liquid_binodal"),
        j.value("equilibrium", "") == "reached",
        false};
  r.vapor = std::isfinite(r.rho_v) && r.rho_v > 0.0 && std::isfinite(r.p_v) && r.p_v > 0.0;
  return r;
}

// Series: one per (mass, K), in increasing mass then K; gnuplot data blocks in that order.
using SeriesKey = std::pair<double, double>;
// With equilibrium_only, only the drops that reached equilibrium (the coexistence figures).
std::map<SeriesKey, std::vector<const Row *>> series_of(const std::vector<Row> &rows,
                                                        bool equilibrium_only = false) {
  std::map<SeriesKey, std::vector<const Row *>> s;
  for (const auto &r : rows)
    if (!equilibrium_only || r.equilibrium)
      s[{r.mass, r.K}].push_back(&r);
  for (auto &[k, v] : s)
    std::sort(v.begin(), v.end(), [](const Row *a, const Row *b) { return a->T0 < b->T0; });
  return s;
}

// A run name inside a gnuplot enhanced-text title: '_' would start a subscript.
std::string enhanced_literal(const std::string &s) {
  std::string out;
  for (char c : s)
    out += c == '_' ? std::string("\\_") : std::string(1, c);
  return out;
}

std::string series_title(const SeriesKey &k) {
  return "m = " + g(k.first, 3) + ", K = " + g(k.second, 3);
}

// Writes one block per series with `columns(row)` and returns the plot clauses that draw them
// (filled points for K = the smallest K, open points otherwise; one point type per mass).
// `block` is the gnuplot index of the first series block: the number of blocks already in `dat`;
// on return it is the index after the last series block.
template <class Columns>
std::string series_plot(const std::map<SeriesKey, std::vector<const Row *>> &series,
                        std::ostringstream &dat, int &block, const std::string &file,
                        const std::string &using_, Columns columns,
                        const std::string &style = "points") {
  std::map<double, int> mass_index;
  double K_min = std::numeric_limits<double>::infinity();
  for (const auto &[k, v] : series) {
    mass_index.emplace(k.first, 0);
    K_min = std::min(K_min, k.second);
  }
  int m = 0;
  for (auto &[mass, idx] : mass_index)
    idx = m++;
  const int filled[] = {7, 5, 9, 11, 13, 15};
  const int open[] = {6, 4, 8, 10, 12, 14};
  std::ostringstream plot;
  const int first = block;
  for (const auto &[k, rows] : series) {
    dat << "# " << series_title(k) << "\n";
    for (const Row *r : rows)
      dat << columns(*r) << "\n";
    dat << "\n\n";
    const int mi = mass_index[k.first] % 6;
    plot << (block > first ? ", \\\n     " : "") << "'" << file << "' index " << block << " using "
         << using_ << " with " << style << " pt " << (k.second == K_min ? filled[mi] : open[mi])
         << " ps 1.6 lc " << mi + 1 << " title '" << series_title(k) << "'";
    ++block;
  }
  return plot.str();
}

struct Figures {
  fs::path dir;
  std::ostream *log;
  std::vector<std::string> made;
  void render(const std::string &name, const std::string &data, const std::string &script) {
    try {
      render_plot(dir, name, data, script);
      made.push_back(name + ".png");
    } catch (const std::exception &e) {
      if (log)
        *log << "warning: " << e.what() << "\n";
    }
  }
};

// Binodal and spinodal (rho, T) blocks 0 and 1 of a data file.
constexpr int kPhaseCurveBlocks = 2;
std::string phase_curves(const Thermodynamics &th) {
  std::ostringstream d;
  const auto cp = th.critical_point();
  const double Tc = cp.T, T_lo = std::min(0.2, 0.5 * Tc);
  // T = T_c (1 - s^2), s uniform: both curves open as sqrt(T_c - T), so equal steps in s are
  // equal steps along the curve near the critical point, where equal steps in T leave a corner.
  constexpr int n = 300;
  const double s_max = std::sqrt(1.0 - T_lo / Tc);
  auto T_at = [&](int i) {
    const double s = s_max * (n - 1 - i) / (n - 1);
    return i == 0 ? T_lo : Tc * (1.0 - s * s);
  };
  d << "# binodal: rho_v rho_l T\n";
  for (int i = 0; i < n; ++i) {
    const auto b = i == n - 1 ? cp : th.binodal(T_at(i));
    d << g(b.rho_vapor, 10) << " " << g(b.rho_liquid, 10) << " " << g(b.T, 10) << "\n";
  }
  d << "\n\n# spinodal: rho_low rho_high T\n";
  for (int i = 0; i < n; ++i) {
    const auto s = i == n - 1 ? SpinodalPoint{Tc, cp.rho_vapor, cp.rho_liquid, cp.p_coex, cp.p_coex}
                              : th.spinodal(T_at(i));
    d << g(s.rho_low, 10) << " " << g(s.rho_high, 10) << " " << g(s.T, 10) << "\n";
  }
  d << "\n\n";
  return d.str();
}

std::string phase_curve_plot(const std::string &file) {
  return "'" + file + "' index 0 using 1:3 with lines lw 2 lc rgb 'black' title 'binodal', '" +
         file + "' index 0 using 2:3 with lines lw 2 lc rgb 'black' notitle, '" + file +
         "' index 1 using 1:3 with lines lw 1.5 dt 2 lc rgb '#555555' title 'spinodal', '" + file +
         "' index 1 using 2:3 with lines lw 1.5 dt 2 lc rgb '#555555' notitle";
}

const Row *closest(const std::vector<Row> &rows, double mass, double K, double T) {
  const Row *best = nullptr;
  for (const auto &r : rows)
    if (r.mass == mass && r.K == K && std::isfinite(r.T_l) &&
        (!best || std::abs(r.T_l - T) < std::abs(best->T_l - T)))
      best = &r;
  return best;
}

// profiles.csv of a run folder as gnuplot columns r rho p T.
std::string profile_block(const Row &r) {
  std::ifstream in(fs::path(r.folder) / "profiles.csv");
  std::string line, out;
  std::getline(in, line); // header r_mid,count,rho,p,T
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string c[5];
    for (auto &x : c)
      std::getline(ss, x, ',');
    out += c[0] + " " + c[2] + " " + c[3] + " " + c[4] + "\n";
  }
  return out;
}

nlohmann::json fit_json(const LineFit &f) {
  return {{"slope", f.slope},
          {"intercept", f.intercept},
          {"slope_stderr", f.slope_stderr},
          {"intercept_stderr", f.intercept_stderr},
          {"r2", f.r2},
          {"n", f.n}};
}

} // namespace

nlohmann::json write_sweep_report(const Sweep &sw, const fs::path &out,
                                  const nlohmann::json &results, std::ostream *log) {
  std::vector<Row> rows;
  for (const auto &j : results["rows"])
    rows.push_back(row_of(j));
  const Case base = load_case(sw.template_file);
  const Thermodynamics th(base.model.eos);
  const double Tc = th.critical_point().T;
  Figures fig{out / "figures", log, {}};
  const auto series = series_of(rows);
  const auto settled = series_of(rows, true); // Figs. 1b, 5, 6: coexistence states only
  nlohmann::json summary;

  // Fig. 1a: initial states on the phase diagram.
  {
    std::ostringstream d;
    d << phase_curves(th);
    int block = kPhaseCurveBlocks;
    const std::string pts = series_plot(series, d, block, "fig1a.dat", "1:2", [](const Row &r) {
      return g(r.rho0, 8) + " " + g(r.T0, 8);
    });
    std::ostringstream gp;
    gp << plot_preamble("fig1a", 1000, 750)
       << "set xlabel 'density'\nset ylabel 'temperature'\nset key outside right\n"
       << "set title 'Fig. 1a: initial states (rho0 = m / dx^2, T0) and the vdW phase diagram'\n"
       << "set xrange [0:2]\nset yrange [0.2:" << g(std::max(1.25, Tc * 1.05)) << "]\n"
       << "plot " << phase_curve_plot("fig1a.dat") << ", \\\n     " << pts << "\n";
    fig.render("fig1a", d.str(), gp.str());
  }
  // Fig. 1b: coexistence states against the binodal.
  {
    std::ostringstream d;
    d << phase_curves(th);
    int block = kPhaseCurveBlocks;
    const std::string liq = series_plot(settled, d, block, "fig1b.dat", "1:2", [](const Row &r) {
      return g(r.rho_l, 8) + " " + g(r.T_l, 8) + " " + g(r.rho_v, 8) + " " + g(r.T_v, 8);
    });
    std::string vap = liq;
    for (std::size_t p = 0; (p = vap.find("using 1:2", p)) != std::string::npos; p += 9)
      vap.replace(p, 9, "using 3:4");
    for (std::size_t p = 0; (p = vap.find("title '", p)) != std::string::npos;) {
      const auto e = vap.find('\'', p + 7);
      vap.replace(p, e - p + 1, "notitle");
    }
    std::ostringstream gp;
    gp << plot_preamble("fig1b", 1000, 750)
       << "set xlabel 'density'\nset ylabel 'temperature'\nset key outside right\n"
       << "set title 'Fig. 1b: liquid and vapor states of the drops (open: K = 1)'\n"
       << "set xrange [0:2]\nset yrange [0.2:" << g(std::max(1.25, Tc * 1.05)) << "]\n"
       << "plot " << phase_curve_plot("fig1b.dat")
       << (liq.empty() ? "" : ", \\\n     " + liq + ", \\\n     " + vap) << "\n";
    fig.render("fig1b", d.str(), gp.str());
  }
  // Fig. 2: four equilibrated drops spread in temperature: (rho_i, T_i) over the phase diagram
  // and the particle positions coloured by density.
  {
    // Only drops whose folder still holds a snapshot: each picked drop is one data block.
    std::vector<const Row *> eq;
    for (const auto &r : rows)
      if (std::isfinite(r.T_l) && r.vapor && fs::is_directory(r.folder) &&
          !io::list_snapshots(r.folder).empty())
        eq.push_back(&r);
    std::sort(eq.begin(), eq.end(), [](const Row *a, const Row *b) { return a->T_l < b->T_l; });
    std::vector<const Row *> pick;
    for (int k = 0; k < 4 && !eq.empty(); ++k) {
      const Row *r = eq[static_cast<std::size_t>(k) * (eq.size() - 1) / 3];
      if (std::find(pick.begin(), pick.end(), r) == pick.end())
        pick.push_back(r);
    }
    if (!pick.empty()) {
      std::ostringstream d, gp;
      d << phase_curves(th);
      for (const Row *r : pick) {
        const Snapshot s = io::read_h5part(io::list_snapshots(r->folder).back());
        d << "# " << r->name << ": x y rho T\n";
        for (std::size_t i = 0; i < s.size(); ++i)
          d << g(s.x[i], 7) << " " << g(s.y[i], 7) << " " << g(s.rho[i], 7) << " " << g(s.T[i], 7)
            << "\n";
        d << "\n\n";
      }
      gp << plot_preamble("fig2", 1200, 560 * static_cast<int>(pick.size()))
         << "set multiplot layout " << pick.size() << ",2\nset cbrange [0:2]\n";
      for (std::size_t k = 0; k < pick.size(); ++k) {
        const Row &r = *pick[k];
        const int block = kPhaseCurveBlocks + static_cast<int>(k);
        gp << "set size noratio\nunset key\nset xlabel 'density'\nset ylabel 'temperature'\n"
           << "set xrange [0:2]\nset yrange [0.2:" << g(std::max(1.25, Tc * 1.05)) << "]\n"
           << "set title '" << enhanced_literal(r.name) << ": T_l = " << g(r.T_l, 3)
           << ", rho_l = " << g(r.rho_l, 4) << "'\nplot " << phase_curve_plot("fig2.dat")
           << ", 'fig2.dat' index " << block << " using 3:4:3 with points pt 7 ps 0.5 lc palette\n"
           << "set size ratio -1\nset xlabel 'x'\nset ylabel 'y'\nset xrange [0:"
           << g(base.model.box.L) << "]\nset yrange [0:" << g(base.model.box.L) << "]\n"
           << "set title 'particles (colour: density)'\nplot 'fig2.dat' index " << block
           << " using 1:2:3 with points pt 7 ps 0.6 lc palette\n";
      }
      gp << "unset multiplot\n";
      fig.render("fig2", d.str(), gp.str());
      for (const Row *r : pick)
        summary["fig2_runs"].push_back(r->name);
    }
  }
  // Figs. 3 and 4: radial profiles (the m = 0.8 drop near T = 0.64; m = 0.5 near T = 0.66 with
  // K = 0.1 against K = 1).
  auto profiles = [&](const std::string &name, const std::vector<const Row *> &runs,
                      const std::string &title) {
    std::ostringstream d, gp;
    for (const Row *r : runs) {
      const std::string block = profile_block(*r);
      if (block.empty()) { // a report from a results table alone, or a run without analysis
        if (log)
          *log << "sweep report: " << name << " left out: no profiles.csv in " << r->folder << "\n";
        return;
      }
      d << "# " << r->name << ": r rho p T\n" << block << "\n\n";
    }
    gp << plot_preamble(name, 1500, 500) << "set multiplot layout 1,3 title '" << title << "'\n"
       << "set xlabel 'r'\nset key top right\n";
    const char *ylabel[] = {"density", "pressure", "temperature"};
    for (int panel = 0; panel < 3; ++panel) {
      gp << "set ylabel '" << ylabel[panel] << "'\nunset arrow\n";
      if (panel == 0)
        for (const Row *r : runs)
          if (std::isfinite(r->R))
            gp << "set arrow from " << g(r->R) << ", graph 0 to " << g(r->R)
               << ", graph 1 nohead dt 3 lc rgb 'gray'\n";
      gp << "plot ";
      for (std::size_t k = 0; k < runs.size(); ++k)
        gp << (k ? ", " : "") << "'" << name << ".dat' index " << k << " using 1:" << panel + 2
           << " with linespoints pt 7 ps 0.5 lw 2 dt " << k + 1
           << " title 'K = " << g(runs[k]->K, 3) << ", T_l = " << g(runs[k]->T_l, 3) << "'";
      gp << "\n";
    }
    gp << "unset multiplot\n";
    fig.render(name, d.str(), gp.str());
  };
  if (const Row *r = closest(rows, 0.8, 0.1, 0.64))
    profiles("fig3", {r}, "Fig. 3: radial profiles, " + r->name + " (dotted: equimolar radius)");
  {
    const Row *a = closest(rows, 0.5, 0.1, 0.66);
    const Row *b = nullptr;
    if (a)
      for (const auto &r : rows)
        if (r.mass == 0.5 && r.K == 1.0 && r.T0 == a->T0)
          b = &r;
    if (a && b)
      profiles("fig4", {a, b},
               "Fig. 4: radial profiles, m = 0.5, T0 = " + g(a->T0, 3) + ": K = 0.1 against K = 1");
  }
  // Fig. 5: sigma(T) with the square-gradient theory.
  {
    std::ostringstream d, gp;
    int block = 0;
    const std::string pts = series_plot(
        settled, d, block, "fig5.dat", "1:2:3",
        [](const Row &r) { return g(r.T_l, 8) + " " + g(r.sigma, 8) + " " + g(r.sigma_sd, 8); },
        "yerrorbars");
    // Theory curves for the template's K and, with the cohesive coefficient, for the median H
    // of the interfaces measured.
    std::vector<double> Hs;
    for (const auto &r : rows)
      if (std::isfinite(num(*r.j, "H_interface")))
        Hs.push_back(num(*r.j, "H_interface"));
    std::sort(Hs.begin(), Hs.end());
    const double H_med = Hs.empty() ? base.model.H0 : Hs[Hs.size() / 2];
    const double K0 = base.model.K;
    const KernelType kernel = base.model.kernel;
    const double Kc = cohesive_gradient_coefficient(base.model.eos.alpha, H_med, kernel);
    d << "# theory: T sigma(K) sigma(K + K_coh(H_med)) sigma(K=1 + K_coh) sigma_nonlocal(K, "
         "H_med)\n";
    for (int k = 0; k <= 40; ++k) {
      const double T = 0.3 + (Tc - 0.3) * (k / 40.0) * 0.99;
      d << g(T, 8) << " " << g(square_gradient_sigma(th, T, K0), 8) << " "
        << g(square_gradient_sigma(th, T, K0 + Kc), 8) << " "
        << g(square_gradient_sigma(th, T, 1.0 + Kc), 8) << " "
        << g(planar_interface_nonlocal(th, T, K0, H_med, 0.0, kernel).sigma, 8) << "\n";
    }
    const int theory = block;
    gp << plot_preamble("fig5", 1000, 700)
       << "set xlabel 'T'\nset ylabel 'sigma = R (p_l - p_v)'\nset key outside right\n"
       << "set title 'Fig. 5: surface tension (2D Young-Laplace) and square-gradient theory'\n"
       << "plot " << (pts.empty() ? "" : pts + ", \\\n     ") << "'fig5.dat' index " << theory
       << " using 1:2 with lines lw 2 lc rgb 'black' title 'square gradient, K = " << g(K0, 3)
       << "', \\\n     'fig5.dat' index " << theory
       << " using 1:3 with lines lw 2 dt 2 lc rgb 'black' title 'K + K_{coh}(H = " << g(H_med, 3)
       << ")', \\\n     'fig5.dat' index " << theory
       << " using 1:4 with lines lw 1 dt 3 lc rgb 'black' title 'K = 1 + K_{coh}', \\\n     "
          "'fig5.dat' index "
       << theory
       << " using 1:5 with lines lw 2 lc rgb '#cc4400' title 'non-local cohesion, K = " << g(K0, 3)
       << "'\n";
    fig.render("fig5", d.str(), gp.str());
    summary["sigma_theory"] = {{"K", K0}, {"H_median_interface", H_med}, {"K_coh", Kc}};
  }
  // Fig. 6: R(T).
  {
    std::ostringstream d, gp;
    int block = 0;
    const std::string pts = series_plot(
        settled, d, block, "fig6.dat", "1:2:3",
        [](const Row &r) { return g(r.T_l, 8) + " " + g(r.R, 8) + " " + g(r.R_sd, 8); },
        "yerrorbars");
    gp << plot_preamble("fig6", 1000, 700)
       << "set xlabel 'T'\nset ylabel 'equimolar radius R (Eq. 27)'\nset key outside right\n"
       << "set title 'Fig. 6: equimolar radius against temperature'\nplot " << pts << "\n";
    // No drop in equilibrium (none checked it, or a gather of a few points): nothing to draw.
    if (pts.empty()) {
      if (log)
        *log << "sweep report: fig6 left out: no drop reached equilibrium\n";
    } else {
      fig.render("fig6", d.str(), gp.str());
    }
  }
  // Figs. 7 and 8: Clausius-Clapeyron, all points with vapor and the filtered ones (drops in
  // equilibrium with a vapor atmosphere), and the exact binodal.
  {
    std::vector<double> T_all, p_all, T_f, p_f;
    for (const auto &r : rows)
      if (r.vapor && std::isfinite(r.T_l)) {
        T_all.push_back(r.T_l);
        p_all.push_back(r.p_v);
        if (r.equilibrium) {
          T_f.push_back(r.T_l);
          p_f.push_back(r.p_v);
        }
      }
    nlohmann::json fits;
    LineFit fa{}, ff{};
    ExponentialFit ea{}, ef{};
    bool have_a = false, have_f = false;
    try {
      if (T_all.size() >= 3) {
        fa = clapeyron_fit(T_all, p_all);
        ea = exponential_fit(T_all, p_all);
        have_a = true;
        fits["all"] = fit_json(fa);
        fits["all"]["delta_H_vap"] = -fa.slope;
        fits["all"]["exponential"] = {{"A", ea.A}, {"B", ea.B}, {"B_stderr", ea.B_stderr}};
        fits["all"]["exact_binodal_fit_same_T"] = fit_json(exact_clapeyron_fit(th, T_all));
      }
      if (T_f.size() >= 3) {
        ff = clapeyron_fit(T_f, p_f);
        ef = exponential_fit(T_f, p_f);
        have_f = true;
        fits["filtered"] = fit_json(ff);
        fits["filtered"]["delta_H_vap"] = -ff.slope;
        fits["filtered"]["exponential"] = {{"A", ef.A}, {"B", ef.B}, {"B_stderr", ef.B_stderr}};
        const auto ex = exact_clapeyron_fit(th, T_f);
        fits["filtered"]["exact_binodal_fit_same_T"] = fit_json(ex);
      }
    } catch (const std::exception &e) {
      if (log)
        *log << "warning: Clapeyron fit: " << e.what() << "\n";
    }
    fits["low_T_limit_alpha_over_beta"] =
        base.model.eos.alpha / (base.model.eos.beta * base.model.eos.kB);
    summary["clapeyron"] = fits;
    std::ostringstream d, gp7, gp8;
    int block = 0;
    const std::string pts7 =
        series_plot(series, d, block, "fig7.dat", "(1/$1):(log($2))",
                    [](const Row &r) { return g(r.T_l, 8) + " " + g(r.vapor ? r.p_v : nan_v, 8); });
    std::string pts8 = pts7;
    for (std::size_t p = 0; (p = pts8.find("(1/$1):(log($2))", p)) != std::string::npos; p += 3)
      pts8.replace(p, 16, "1:2");
    const int exact = block;
    d << "# exact binodal: T p_coex\n";
    for (int k = 0; k <= 80; ++k) {
      const double T = 0.3 + (Tc - 0.3) * (k / 80.0) * 0.999;
      d << g(T, 8) << " " << g(th.binodal(T).p_coex, 10) << "\n";
    }
    gp7 << plot_preamble("fig7", 1000, 700)
        << "set xlabel '1/T'\nset ylabel 'ln p_v'\nset key outside right\n"
        << "set title 'Fig. 7: Clausius-Clapeyron'\nplot " << pts7 << ", \\\n     'fig7.dat' index "
        << exact
        << " using (1/$1):(log($2)) with lines lw 1.5 lc rgb 'gray' title 'exact binodal p_{coex}'";
    gp8 << plot_preamble("fig8", 1000, 700)
        << "set xlabel 'T'\nset ylabel 'p_v'\nset key outside right\n"
        << "set title 'Fig. 8: vapor pressure and exponential fits'\nplot " << pts8
        << ", \\\n     'fig7.dat' index " << exact
        << " using 1:2 with lines lw 1.5 lc rgb 'gray' title 'exact binodal p_{coex}'";
    if (have_a) {
      gp7 << ", \\\n     " << g(fa.intercept, 10) << " + (" << g(fa.slope, 10)
          << ")*x with lines lw 2 lc rgb 'black' title 'fit, all: {/Symbol D}H/k = "
          << g(-fa.slope, 3) << "'";
      gp8 << ", \\\n     " << g(ea.A, 10) << "*exp(-(" << g(ea.B, 10)
          << ")/x) with lines lw 2 lc rgb 'black' title 'all: " << g(ea.A, 3) << " exp(-"
          << g(ea.B, 3) << "/T)'";
    }
    if (have_f) {
      gp7 << ", \\\n     " << g(ff.intercept, 10) << " + (" << g(ff.slope, 10)
          << ")*x with lines lw 2 dt 2 lc rgb 'black' title 'fit, in equilibrium: {/Symbol D}H/k = "
          << g(-ff.slope, 3) << "'";
      gp8 << ", \\\n     " << g(ef.A, 10) << "*exp(-(" << g(ef.B, 10)
          << ")/x) with lines lw 2 dt 2 lc rgb 'black' title 'in equilibrium: " << g(ef.A, 3)
          << " exp(-" << g(ef.B, 3) << "/T)'";
    }
    gp7 << "\n";
    gp8 << "\n";
    fig.render("fig7", d.str(), gp7.str());
    // fig8 reads fig7.dat; it is written again under its own name for a self-contained folder.
    std::string gp8s = gp8.str();
    for (std::size_t p = 0; (p = gp8s.find("'fig7.dat'", p)) != std::string::npos; p += 10)
      gp8s.replace(p, 10, "'fig8.dat'");
    fig.render("fig8", d.str(), gp8s);
  }
  summary["figures"] = fig.made;
  // A gather of a sweep run point by point or in shards names what is not there yet, so that
  // a table with fewer results is not mistaken for the whole sweep.
  summary["missing"] = nlohmann::json::array();
  summary["unfinished"] = nlohmann::json::array();
  for (const auto &j : results["rows"]) {
    const std::string status = j.value("status", "");
    if (status == "missing" || status == "unfinished")
      summary[status].push_back(j.value("name", ""));
  }

  // report.md: the table of coexistence states and the fits.
  std::ostringstream md;
  md << "# Sweep '" << sw.name << "'\n\nSweep file: `" << sw.file.string() << "`; template `"
     << sw.template_file.string() << "`. Observables are means over the equilibrium window "
     << "(equilibrium.json) where the run reached equilibrium, else over the last window.\n\n"
     << "| run | status | equilibrium | t_eq | T_l | T_v | rho_l | rho_l binodal | dev | rho_v | "
        "p_v | R | sigma | sigma SG (K) | sigma SG (K+K_coh) | sigma non-local |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto &r : rows)
    md << "| " << r.name << " | " << r.j->value("status", "") << " | "
       << r.j->value("equilibrium", "") << " | " << g(num(*r.j, "t_equilibrium"), 4) << " | "
       << g(r.T_l, 4) << " | " << g(r.T_v, 4) << " | " << g(r.rho_l, 5) << " | " << g(r.rho_lb, 5)
       << " | " << g(100 * num(*r.j, "dev_rho_liquid"), 3) << " % | " << g(r.rho_v, 3) << " | "
       << g(r.p_v, 3) << " | " << g(r.R, 4) << " | " << g(r.sigma, 3) << " ± " << g(r.sigma_sd, 2)
       << " | " << g(r.sg_K, 3) << " | " << g(r.sg_Kt, 3) << " | "
       << g(num(*r.j, "sigma_nonlocal"), 3) << " |\n";
  const std::size_t n_absent = summary["missing"].size() + summary["unfinished"].size();
  if (n_absent > 0) {
    md << "\n## Points without a result (" << n_absent << " of " << rows.size() << ")\n\n";
    for (const char *status : {"missing", "unfinished"})
      for (const auto &name : summary[status])
        md << "- " << name.get<std::string>() << ": " << status << "\n";
  }
  md << "\n## Clausius-Clapeyron\n\n```\n"
     << summary["clapeyron"].dump(2) << "\n```\n\n## Figures\n\n";
  for (const auto &f : fig.made)
    md << "![" << f << "](figures/" << f << ")\n\n";
  io::write_text_atomically(out / "report.md", md.str());
  io::write_text_atomically(out / "report.json", summary.dump(2) + "\n");
  if (log)
    for (const char *status : {"missing", "unfinished"})
      if (!summary[status].empty()) {
        *log << "sweep report: " << summary[status].size() << " of " << rows.size() << " points "
             << status
             << (std::string(status) == "missing" ? " (no folder)" : " (a folder, no result)")
             << ":";
        for (const auto &name : summary[status])
          *log << " " << name.get<std::string>();
        *log << "\n";
      }
  if (log)
    *log << "sweep report: " << (out / "report.md").string() << ", " << fig.made.size()
         << " figures in " << fig.dir.string() << "\n";
  return summary;
}

} // namespace vdw
