// Gnuplot-driven PNG plots (see the header for the file layout and the density interpolant).
#include "vdwsph/analysis/plots.hpp"

#include "vdwsph/box.hpp"
#include "vdwsph/kernel.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace vdw {

namespace {

namespace fs = std::filesystem;

std::string g17(double v) {
  if (!std::isfinite(v))
    return "NaN";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Plot data need no more than single-precision-like resolution; this keeps the density grid file
// at ~1 MB.
std::string g9(double v) {
  if (!std::isfinite(v))
    return "NaN";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string g4(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// The stem goes into a shell command and into gnuplot strings unquoted-safe.
void check_name(const std::string &name) {
  const bool ok = !name.empty() && std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.';
  });
  if (!ok)
    throw std::invalid_argument("plot: file stem '" + name +
                                "' is not allowed; use letters, digits, '_', '-', '.' only");
}

// POSIX single-quote escaping for the folder in the shell command.
std::string shell_quote(const std::string &s) {
  std::string q = "'";
  for (char c : s)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void write_text(const fs::path &path, const std::string &text) {
  std::ofstream out(path);
  if (!out)
    throw std::runtime_error("plot: cannot open '" + path.string() + "' for writing");
  out << text;
  if (!out)
    throw std::runtime_error("plot: error while writing '" + path.string() + "'");
}

// Terminal and style shared by all plots: cairo PNG, a font with Greek glyphs, a viridis palette.
std::string preamble(const std::string &name, int width, int height) {
  std::ostringstream s;
  s << "# Re-plot with: gnuplot " << name << ".gp\n"
    << "set encoding utf8\n"
    << "set terminal pngcairo enhanced size " << width << "," << height
    << " font 'DejaVu Sans,12' linewidth 1.5\n"
    << "set output '" << name << ".png'\n"
    << "set datafile missing 'NaN'\n"
    << "set palette defined (0 '#440154', 1 '#472c7a', 2 '#3b518b', 3 '#2c718e', 4 '#21908d', "
       "5 '#27ad81', 6 '#5cc863', 7 '#aadc32', 8 '#fde725')\n"
    << "set grid lc rgb '#dddddd'\n";
  return s.str();
}

// Writes the files, then runs gnuplot in the folder so that the script refers to its data by
// bare names and stays valid when the folder is moved.
fs::path render(const fs::path &dir, const std::string &name, const std::string &data,
                const std::string &script) {
  check_name(name);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error("plot: cannot create output folder '" + dir.string() +
                             "': " + ec.message());
  write_text(dir / (name + ".dat"), data);
  write_text(dir / (name + ".gp"), script);
  if (!gnuplot_available())
    throw std::runtime_error("plot: 'gnuplot' was not found on PATH, so " + name +
                             ".png was not made (install gnuplot with the pngcairo terminal, "
                             "e.g. Debian's gnuplot-nox); data and script are in '" +
                             dir.string() + "'");
  const fs::path log = dir / (name + ".gnuplot.log");
  const std::string cmd = "cd " + shell_quote(dir.string()) + " && gnuplot " + name + ".gp > " +
                          name + ".gnuplot.log 2>&1";
  const int rc = std::system(cmd.c_str());
  const fs::path png = dir / (name + ".png");
  if (rc != 0 || !fs::exists(png)) {
    std::ifstream in(log);
    std::string msg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (msg.size() > 2000)
      msg = msg.substr(msg.size() - 2000);
    throw std::runtime_error("plot: gnuplot failed on '" + (dir / (name + ".gp")).string() +
                             "' (exit status " + std::to_string(rc) + "): " + msg);
  }
  fs::remove(log, ec);
  return png;
}

// A y range for a panel whose data are constant up to round-off (e.g. an isothermal T profile),
// where gnuplot's autoscale would zoom into the round-off and print identical tic labels. Empty
// when the data vary, so that autoscale stays in charge.
std::string flat_yrange(const std::vector<double> &v) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double x : v)
    if (std::isfinite(x))
      lo = std::min(lo, x), hi = std::max(hi, x);
  if (!(lo <= hi))
    return "set autoscale y\n";
  const double scale = std::max(std::abs(lo), std::abs(hi));
  if (hi - lo > 1e-9 * scale)
    return "set autoscale y\n";
  const double mid = 0.5 * (lo + hi), half = scale > 0.0 ? 0.05 * scale : 1.0;
  return "set yrange [" + g17(mid - half) + ":" + g17(mid + half) + "]\n";
}

void check_snapshot_xy(const Snapshot &s, const char *who) {
  const std::size_t n = s.x.size();
  if (s.y.size() != n || s.rho.size() != n)
    throw std::invalid_argument(std::string(who) + ": Snapshot.y and Snapshot.rho must have the " +
                                "size of Snapshot.x (" + std::to_string(n) + ")");
  if (!(s.box_length > 0.0))
    throw std::invalid_argument(std::string(who) + ": Snapshot.box_length = " +
                                std::to_string(s.box_length) + ", must be > 0");
}

std::string box_axes(double L) {
  std::ostringstream s;
  s << "set size ratio -1\n"
    << "set xrange [0:" << g17(L) << "]\nset yrange [0:" << g17(L) << "]\n"
    << "set xlabel 'x (reduced units)'\nset ylabel 'y (reduced units)'\n"
    << "set cblabel 'density ρ (reduced units)'\n"
    << "set border lw 2\nset tics out\n";
  return s.str();
}

} // namespace

bool gnuplot_available() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

std::string plot_preamble(const std::string &name, int width, int height) {
  return preamble(name, width, height);
}

fs::path render_plot(const fs::path &dir, const std::string &name, const std::string &data,
                     const std::string &script) {
  return render(dir, name, data, script);
}

DensityGrid render_density_field(const Snapshot &snap, int n, KernelType kernel) {
  check_snapshot_xy(snap, "render_density_field");
  if (n < 1)
    throw std::invalid_argument("render_density_field: grid size n = " + std::to_string(n) +
                                ", must be >= 1");
  const std::size_t np = snap.x.size();
  if (snap.h.size() != np || snap.mass.size() != np)
    throw std::invalid_argument("render_density_field: Snapshot.h and Snapshot.mass must have the "
                                "size of Snapshot.x (" +
                                std::to_string(np) + "); h has " + std::to_string(snap.h.size()));
  const double L = snap.box_length;
  const PeriodicBox box{L};
  DensityGrid g;
  g.n = n;
  g.box_length = L;
  g.values.assign(static_cast<std::size_t>(n) * n, 0.0);
  const double dx = L / n;
  for (std::size_t j = 0; j < np; ++j) {
    const double h = snap.h[j];
    if (!(h > 0.0) || !std::isfinite(h))
      throw std::invalid_argument("render_density_field: Snapshot.h[" + std::to_string(j) +
                                  "] = " + std::to_string(h) + ", must be finite and > 0");
    // Cell centers (i + 1/2) dx within h of x_j; at most n per axis so that a kernel wider than
    // the box visits each cell once (through its minimum image).
    auto range = [&](double c, int &i0, int &cnt) {
      i0 = static_cast<int>(std::floor((c - h) / dx - 0.5));
      const int i1 = static_cast<int>(std::ceil((c + h) / dx - 0.5));
      cnt = std::min(i1 - i0 + 1, n);
    };
    int i0, ni, k0, nk;
    range(snap.x[j], i0, ni);
    range(snap.y[j], k0, nk);
    for (int kk = 0; kk < nk; ++kk) {
      const int k = ((k0 + kk) % n + n) % n;
      const double ddy = box.min_image((k + 0.5) * dx - snap.y[j]);
      for (int ii = 0; ii < ni; ++ii) {
        const int i = ((i0 + ii) % n + n) % n;
        const double ddx = box.min_image((i + 0.5) * dx - snap.x[j]);
        g.values[static_cast<std::size_t>(k) * n + i] +=
            snap.mass[j] * kernel_w(kernel, std::hypot(ddx, ddy), h);
      }
    }
  }
  return g;
}

fs::path plot_particles(const Snapshot &snap, const fs::path &out_dir, const std::string &name) {
  check_name(name);
  check_snapshot_xy(snap, "plot_particles");
  const std::size_t np = snap.x.size();
  // Dense last, so that the liquid is not hidden under vapor points.
  std::vector<std::size_t> order(np);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return snap.rho[a] < snap.rho[b]; });
  std::ostringstream d;
  d << "# x y rho   (particles of the snapshot at t = " << g17(snap.time) << ")\n";
  for (std::size_t j : order)
    d << g9(snap.x[j]) << ' ' << g9(snap.y[j]) << ' ' << g9(snap.rho[j]) << '\n';
  // Point size: about half the mean particle spacing on a ~700 px plot area (pt 7 at ps 1 is
  // ~9 px wide in pngcairo at this font size).
  const double spacing_px = 700.0 / std::sqrt(std::max<std::size_t>(np, 1));
  const double ps = std::clamp(0.6 * spacing_px / 9.0, 0.08, 1.2);
  std::ostringstream s;
  s << preamble(name, 900, 820) << box_axes(snap.box_length)
    << "set title 'Particles at t = " << g4(snap.time) << " (" << np
    << " particles), colored by density'\n"
    << "set key off\n"
    << "plot '" << name << ".dat' using 1:2:3 with points pt 7 ps " << g4(ps)
    << " lc palette notitle\n";
  return render(out_dir, name, d.str(), s.str());
}

fs::path plot_density_field(const Snapshot &snap, const fs::path &out_dir, const std::string &name,
                            int n, KernelType kernel) {
  check_name(name);
  const DensityGrid g = render_density_field(snap, n, kernel);
  std::ostringstream d;
  d << "# x y rho_SPH   (" << n << " x " << n << " grid, " << kernel_name(kernel)
    << " kernel with each particle's h)\n";
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < n; ++i)
      d << g9((i + 0.5) * g.cell()) << ' ' << g9((k + 0.5) * g.cell()) << ' ' << g9(g(i, k))
        << '\n';
    d << '\n';
  }
  std::ostringstream s;
  s << preamble(name, 900, 820) << box_axes(snap.box_length)
    << "set title 'SPH density field at t = " << g4(snap.time) << "'\n"
    << "set key off\n"
    << "plot '" << name << ".dat' using 1:2:3 with image notitle\n";
  return render(out_dir, name, d.str(), s.str());
}

fs::path plot_profiles(const DropAnalysis &a, const fs::path &out_dir, const std::string &name) {
  check_name(name);
  std::ostringstream d;
  d << "# r_mid count rho p T   (shell width " << g17(a.shell_width) << ")\n";
  for (const ProfileRow &r : a.profile)
    d << g17(r.r_mid) << ' ' << r.count << ' ' << g17(r.rho) << ' ' << g17(r.p) << ' ' << g17(r.T)
      << '\n';
  const double r_hi = a.profile.empty() ? 1.0 : a.profile.back().r_mid + 0.5 * a.shell_width;
  std::ostringstream s;
  s << preamble(name, 900, 1150) << "set xrange [0:" << g17(r_hi) << "]\n"
    << "set key top right box opaque\n"
    << "set lmargin 12\n"
    << "set multiplot layout 3,1 title 'Radial profiles about the drop center, t = " << g4(a.time)
    << "' font ',14'\n";
  // (a) density with the equimolar radius.
  std::vector<double> col_rho, col_p, col_T;
  for (const ProfileRow &r : a.profile)
    col_rho.push_back(r.rho), col_p.push_back(r.p), col_T.push_back(r.T);
  s << "set title '(a) density'\nset ylabel 'ρ (reduced units)'\nset xlabel ''\n"
    << flat_yrange(col_rho);
  if (std::isfinite(a.R_equimolar))
    s << "set arrow 1 from " << g17(a.R_equimolar) << ", graph 0 to " << g17(a.R_equimolar)
      << ", graph 1 nohead dt 2 lw 2 lc rgb '#d62728'\n";
  s << "plot '" << name << ".dat' using 1:3 with linespoints pt 7 ps 0.5 lc rgb '#1f77b4' "
    << "title 'shell mean ρ'";
  if (std::isfinite(a.R_equimolar))
    s << ", NaN with lines dt 2 lw 2 lc rgb '#d62728' title 'equimolar radius R = "
      << g4(a.R_equimolar) << "'";
  s << "\nunset arrow 1\n";
  // (b) pressure with the coexistence pressure.
  s << "set title '(b) pressure'\nset ylabel 'p (reduced units)'\n"
    << flat_yrange(col_p) << "plot '" << name
    << ".dat' using 1:4 with linespoints pt 7 ps 0.5 lc rgb '#2ca02c' "
    << "title 'shell mean p'";
  if (std::isfinite(a.binodal_p))
    s << ", " << g17(a.binodal_p) << " with lines dt 2 lw 2 lc rgb '#444444' "
      << "title 'p_{coex}(T_l) = " << g4(a.binodal_p) << "'";
  s << "\n";
  // (c) temperature.
  s << "set title '(c) temperature'\nset ylabel 'T (reduced units)'\n"
    << flat_yrange(col_T) << "set xlabel 'distance from drop center r (reduced units)'\n"
    << "plot '" << name << ".dat' using 1:5 with linespoints pt 7 ps 0.5 lc rgb '#ff7f0e' "
    << "title 'shell mean T'\n"
    << "unset multiplot\n";
  return render(out_dir, name, d.str(), s.str());
}

fs::path plot_phase_diagram(const DropAnalysis &a, const Thermodynamics &thermo,
                            const fs::path &out_dir, const std::string &name) {
  check_name(name);
  const VanDerWaals &eos = thermo.eos();
  const double Tc = eos.T_critical(), rc = eos.rho_critical();
  double T_meas_min = Tc;
  for (double T : {a.liquid.T, a.vapor.T})
    if (std::isfinite(T) && T > 0.0)
      T_meas_min = std::min(T_meas_min, T);
  const double T_lo = std::min(0.35 * Tc, 0.85 * T_meas_min);
  // T = Tc - (Tc - T_lo) s^2 with s uniform: the dome's width goes as sqrt(Tc - T), so this
  // spaces the points evenly along the curve near the critical point.
  const int npts = 160;
  std::vector<CoexistencePoint> bin;
  std::vector<SpinodalPoint> spi;
  for (int i = 0; i < npts; ++i) {
    const double sfrac = 1.0 - (1.0 - 0.02) * i / (npts - 1.0);
    const double T = Tc - (Tc - T_lo) * sfrac * sfrac;
    try {
      bin.push_back(thermo.binodal(T));
    } catch (const std::exception &) {
      // A root search that fails at one temperature leaves a gap in the curve, no more.
    }
    try {
      spi.push_back(thermo.spinodal(T));
    } catch (const std::exception &) {
    }
  }
  if (bin.empty())
    throw std::runtime_error("plot_phase_diagram: Thermodynamics::binodal failed at every "
                             "temperature in [" +
                             g4(T_lo) + ", " + g4(Tc) + ")");
  // Each curve as one closed line: vapor branch up to the critical point, liquid branch down.
  std::ostringstream d;
  d << "# index 0: binodal (rho T), vapor branch, critical point, liquid branch\n";
  for (const auto &b : bin)
    d << g17(b.rho_vapor) << ' ' << g17(b.T) << '\n';
  d << g17(rc) << ' ' << g17(Tc) << '\n';
  for (auto it = bin.rbegin(); it != bin.rend(); ++it)
    d << g17(it->rho_liquid) << ' ' << g17(it->T) << '\n';
  d << "\n\n# index 1: spinodal (rho T)\n";
  for (const auto &sp : spi)
    d << g17(sp.rho_low) << ' ' << g17(sp.T) << '\n';
  d << g17(rc) << ' ' << g17(Tc) << '\n';
  for (auto it = spi.rbegin(); it != spi.rend(); ++it)
    d << g17(it->rho_high) << ' ' << g17(it->T) << '\n';
  d << "\n\n# index 2: liquid state (rho T rho_err T_err)\n"
    << g17(a.liquid.rho) << ' ' << g17(a.liquid.T) << ' ' << g17(a.liquid.rho_err) << ' '
    << g17(a.liquid.T_err) << '\n';
  d << "\n\n# index 3: vapor state (rho T rho_err T_err)\n"
    << g17(a.vapor.rho) << ' ' << g17(a.vapor.T) << ' ' << g17(a.vapor.rho_err) << ' '
    << g17(a.vapor.T_err) << '\n';
  d << "\n\n# index 4: binodal densities at T_liquid (rho T)\n"
    << g17(a.binodal_rho_vapor) << ' ' << g17(a.liquid.T) << '\n'
    << g17(a.binodal_rho_liquid) << ' ' << g17(a.liquid.T) << '\n';
  d << "\n\n# index 5: critical point (rho T)\n" << g17(rc) << ' ' << g17(Tc) << '\n';

  double T_top = 1.08 * Tc;
  for (double T : {a.liquid.T, a.vapor.T})
    if (std::isfinite(T))
      T_top = std::max(T_top, 1.05 * T);
  // Error bars are standard errors; gnuplot draws NaN errors as none, so use 0 there.
  auto err = [](const std::string &col) { return "(valid(" + col + ") ? $" + col + " : 0)"; };
  std::ostringstream s;
  s << preamble(name, 950, 780) << "set xrange [0:" << g17(eos.rho_max()) << "]\n"
    << "set yrange [" << g17(0.9 * T_lo) << ":" << g17(T_top) << "]\n"
    << "set xlabel 'density ρ (reduced units)'\nset ylabel 'temperature T (reduced units)'\n"
    << "set title 'van der Waals phase diagram (k_B = " << g4(eos.kB) << ", α = " << g4(eos.alpha)
    << ", β = " << g4(eos.beta) << ") and the drop at t = " << g4(a.time) << "'\n"
    << "set key at graph 0.44, graph 0.02 center bottom box opaque samplen 3\n"
    << "plot '" << name << ".dat' index 0 using 1:2 with lines lw 2 lc rgb '#1f77b4' "
    << "title 'binodal (Maxwell construction)', \\\n"
    << "     '' index 1 using 1:2 with lines lw 2 dt 2 lc rgb '#ff7f0e' title 'spinodal', \\\n"
    << "     '' index 2 using 1:2:" << err("3") << ":" << err("4")
    << " with xyerrorbars pt 7 ps 1.4 lc rgb '#d62728' title 'drop liquid (central circle)'";
  if (a.vapor_present)
    s << ", \\\n     '' index 3 using 1:2:" << err("3") << ":" << err("4")
      << " with xyerrorbars pt 5 ps 1.4 lc rgb '#2ca02c' title 'drop vapor (far ring)'";
  // Drawn after the measured states, as rings around them, so that both stay visible.
  if (a.subcritical)
    s << ", \\\n     '' index 4 using 1:2 with points pt 6 ps 2.8 lw 2 lc rgb '#444444' "
      << "title 'binodal at T_{liquid}'";
  s << ", \\\n     '' index 5 using 1:2 with points pt 3 ps 2.5 lw 2 lc rgb 'black' "
    << "title sprintf('critical point (%.3g, %.3g)', " << g17(rc) << ", " << g17(Tc) << ")\n";
  return render(out_dir, name, d.str(), s.str());
}

} // namespace vdw
