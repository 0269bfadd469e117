// vdwsph side of the LAMMPS comparison (scripts/lammps_compare.sh): times SphRhs::evaluate on the
// default drop's square lattice and counts the pairs it visits.
//
// Pair interactions per second, the one definition used for both codes:
//   throughput = sum over passes p of P(c_p) / t,
//   P(c) = number of unordered pairs {i, j}, i != j, with r_ij^2 < c^2 (each pair once),
//   t    = wall time of one RHS evaluation (here) or of one LAMMPS step's Pair section.
// A pass is one sweep over a neighbor list that evaluates the kernel for its pairs. vdwsph's lists
// are full (i,j and j,i both listed), so one pass makes 2 P(c) kernel calls; LAMMPS's
// sph/taitwater uses a half list (P(c) calls, newton on) and sph/rhosum a full one (2 P(c)). Both
// are credited P(c) per pass: the count is of pairs, not of kernel calls.
//
// The passes of SphRhs::evaluate (src/engine/*_stage.hpp; override with
// --passes-pilot / --passes-final if the RHS is restructured):
//   pilot list (radius h0):        pilot density (Eq. 10), with ADKE only        1 pass
//                                  (without ADKE the pilot density is rho itself)
//   final list (radius max(h, H)): density rho, rho^H                            1 pass
//                                  grad v, grad T, grad rho^H and lap rho^H in one fused
//                                  sweep (if viscosity, conduction or korteweg)  1 pass
//                                  forces and heating                            1 pass
// The candidate lists carry a skin and are reused while no particle has moved more than half of
// it (src/engine/rhs_engine.cpp), so at rest, as here and as in LAMMPS's sph/stationary runs, the
// timed evaluations build no list. The cost of the builds (LAMMPS: its Neigh section) is timed
// separately with the same grid and list code and reported as neighbor_build_s.
//
// Usage: vdwsph_pair_timer --case FILE --side NX --box L --h0 H0 --H0 H0L [--adke on|off]
//                          [--samples S] [--min-sample-s T] [--lammps-data FILE] [--skin S]
// --skin sets the candidate lists' skin (default 0.1 h0); lammps_compare.sh gives both codes the
// same skin, LAMMPS's `neighbor SKIN bin`.
// Prints one JSON object on stdout.
#include "vdwsph/case.hpp"
#include "vdwsph/initial_conditions.hpp"
#include "vdwsph/neighbors.hpp"
#include "vdwsph/rhs.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

using Clock = std::chrono::steady_clock;

// Process CPU time: on one thread, the time the evaluation actually ran, which a loaded machine
// (other processes preempting this one) inflates far less than the wall time.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Options {
  std::string case_file = "cases/default_drop.toml";
  int side = 30;
  double box = 60.0;
  double h0 = 3.12, H0 = 6.24;
  bool adke = false;
  int samples = 7;
  double skin = -1.0; // < 0: the RHS's default, 0.1 h0
  double min_sample_s = 0.2;
  int passes_pilot = -1, passes_final = -1; // -1: from the model (see the header)
  std::string lammps_data;
};

[[noreturn]] void usage(const std::string &why) {
  throw std::invalid_argument(
      "vdwsph_pair_timer: " + why +
      " (options: --case FILE --side N --box L --h0 X --H0 X --adke on|off"
      " --samples S --min-sample-s T --passes-pilot K --passes-final K --skin S"
      " --lammps-data FILE)");
}

double to_number(const std::string &key, const std::string &v) {
  std::size_t used = 0;
  double x = 0.0;
  try {
    x = std::stod(v, &used);
  } catch (const std::logic_error &) {
    used = 0;
  }
  if (used != v.size() || v.empty())
    usage("bad value '" + v + "' for " + key + " (a number)");
  return x;
}

int to_int(const std::string &key, const std::string &v) {
  const double x = to_number(key, v);
  if (x != static_cast<int>(x))
    usage("bad value '" + v + "' for " + key + " (an integer)");
  return static_cast<int>(x);
}

Options parse(int argc, char **argv) {
  Options o;
  for (int a = 1; a < argc; ++a) {
    const std::string key = argv[a];
    if (a + 1 >= argc)
      usage("option " + key + " needs a value");
    const std::string v = argv[++a];
    if (key == "--case")
      o.case_file = v;
    else if (key == "--side")
      o.side = to_int(key, v);
    else if (key == "--box")
      o.box = to_number(key, v);
    else if (key == "--h0")
      o.h0 = to_number(key, v);
    else if (key == "--H0")
      o.H0 = to_number(key, v);
    else if (key == "--adke") {
      if (v != "on" && v != "off")
        usage("--adke must be on or off, got '" + v + "'");
      o.adke = v == "on";
    } else if (key == "--samples")
      o.samples = to_int(key, v);
    else if (key == "--min-sample-s")
      o.min_sample_s = to_number(key, v);
    else if (key == "--passes-pilot")
      o.passes_pilot = to_int(key, v);
    else if (key == "--passes-final")
      o.passes_final = to_int(key, v);
    else if (key == "--lammps-data")
      o.lammps_data = v;
    else if (key == "--skin") {
      o.skin = std::stod(v);
      if (!(o.skin >= 0.0))
        usage("--skin must be >= 0, got '" + v + "'");
    } else
      usage("unknown option " + key);
  }
  if (o.side < 2 || o.samples < 1 || !(o.min_sample_s > 0.0))
    usage("--side must be >= 2, --samples >= 1, --min-sample-s > 0");
  return o;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Unordered pairs i < j with r^2 < c^2, minimum image: the same test as the neighbor search and
// as LAMMPS's pair styles (rsq < cutsq), on the same coordinates.
long long count_pairs_brute_force(const vdw::PeriodicBox &box, const std::vector<double> &x,
                                  const std::vector<double> &y, double c) {
  long long n = 0;
  const double c2 = c * c;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      const double dx = box.min_image_near(x[i] - x[j]), dy = box.min_image_near(y[i] - y[j]);
      n += dx * dx + dy * dy < c2;
    }
  return n;
}

// A full list with the self entries: (entries - N) / 2 unordered pairs.
long long unordered_pairs(const vdw::NeighborList &list) {
  return (static_cast<long long>(list.pairs()) - static_cast<long long>(list.rows())) / 2;
}

void write_lammps_data(const std::string &file, const vdw::Case &c, const std::vector<double> &x,
                       const std::vector<double> &y) {
  std::ofstream out(file);
  if (!out)
    throw std::runtime_error("vdwsph_pair_timer: cannot write LAMMPS data file '" + file + "'");
  out << std::setprecision(17);
  out << "# vdwsph default-drop lattice: " << c.lattice.nx << " x " << c.lattice.ny << ", spacing "
      << c.lattice.spacing << ", mass " << c.mass << "\n\n";
  out << x.size() << " atoms\n1 atom types\n\n";
  out << "0 " << c.model.box.L << " xlo xhi\n0 " << c.model.box.L << " ylo yhi\n"
      << "-0.5 0.5 zlo zhi\n\nMasses\n\n1 " << c.mass << "\n\nAtoms # sph\n\n";
  // atom_style sph: id type rho esph cv x y z
  for (std::size_t i = 0; i < x.size(); ++i)
    out << i + 1 << " 1 " << c.initial_density() << " 0 1 " << x[i] << " " << y[i] << " 0\n";
  if (!out)
    throw std::runtime_error("vdwsph_pair_timer: write failed for '" + file + "'");
}

int run(const Options &o) {
  auto num = [](double v) {
    std::ostringstream s;
    s << std::setprecision(17) << v;
    return s.str();
  };
  const std::vector<std::string> sets = {"lattice.nx=" + std::to_string(o.side),
                                         "lattice.ny=" + std::to_string(o.side),
                                         "lattice.jitter=0",
                                         "box.L=" + num(o.box),
                                         "kernel.h0=" + num(o.h0),
                                         "kernel.H0=" + num(o.H0),
                                         std::string("adke.enabled=") +
                                             (o.adke ? "true" : "false")};
  const vdw::Case c = vdw::load_case(o.case_file, sets);
  auto init = vdw::square_lattice(c);
  const std::size_t n = init.mass.size();
  vdw::SphRhs rhs(c.model, init.mass);
  if (o.skin >= 0.0)
    rhs.set_neighbor_skin(o.skin); // the same skin as LAMMPS's `neighbor SKIN bin`
  rhs.set_uniform_temperature(init.y.data(), c.T0);
  std::vector<double> ydot(init.y.size());

  // Wrapped positions, as the RHS's neighbor search sees them (and as LAMMPS gets them).
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = c.model.box.wrap(init.y[i]);
    y[i] = c.model.box.wrap(init.y[n + i]);
  }
  if (!o.lammps_data.empty())
    write_lammps_data(o.lammps_data, c, x, y);

  // Warm-up (allocations, caches), then block size so that one sample lasts min_sample_s.
  const auto t0 = Clock::now();
  for (int k = 0; k < 3; ++k)
    rhs.evaluate(0.0, init.y.data(), ydot.data());
  const double t_first = std::chrono::duration<double>(Clock::now() - t0).count() / 3.0;
  const int block = std::max(1, static_cast<int>(o.min_sample_s / std::max(t_first, 1e-9)));
  std::vector<double> per_eval, per_eval_cpu;
  for (int s = 0; s < o.samples; ++s) {
    const auto a = Clock::now();
    const double a_cpu = cpu_seconds();
    for (int k = 0; k < block; ++k)
      rhs.evaluate(0.0, init.y.data(), ydot.data());
    per_eval_cpu.push_back((cpu_seconds() - a_cpu) / block);
    per_eval.push_back(std::chrono::duration<double>(Clock::now() - a).count() / block);
  }

  // The two neighbor builds of one evaluation, alone (same grid and list code as the RHS).
  const auto &f = rhs.fields();
  const bool long_range = c.model.needs_long_range();
  std::vector<double> r_pilot(n, c.model.h0), r_final(n);
  for (std::size_t i = 0; i < n; ++i)
    r_final[i] = long_range ? std::max(f.h[i], f.H[i]) : f.h[i];
  vdw::CellGrid grid;
  vdw::NeighborList pilot, final_list;
  auto build_both = [&] {
    grid.build(c.model.box, x, y, c.model.h0);
    grid.set_radii(r_pilot);
    vdw::build_neighbor_list(c.model.box, grid, x, y, r_pilot, pilot);
    grid.set_radii(r_final);
    vdw::build_neighbor_list(c.model.box, grid, x, y, r_final, final_list);
  };
  build_both();
  std::vector<double> per_build;
  for (int s = 0; s < o.samples; ++s) {
    const auto a = Clock::now();
    for (int k = 0; k < block; ++k)
      build_both();
    per_build.push_back(std::chrono::duration<double>(Clock::now() - a).count() / block);
  }

  // Pairs of the final list within the short range h_ij (the short-range terms use only these).
  long long within_h = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (auto k = final_list.offsets[i]; k < final_list.offsets[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const auto j = static_cast<std::size_t>(final_list.j[uk]);
      within_h += j > i && final_list.r[uk] < 0.5 * (f.h[i] + f.h[j]);
    }

  const auto &m = c.model;
  const int passes_pilot = o.passes_pilot >= 0 ? o.passes_pilot : (m.adke.enabled ? 1 : 0);
  const int passes_final =
      o.passes_final >= 0 ? o.passes_final
                          : 2 + ((m.viscosity || (m.conduction && m.energy) || m.korteweg) ? 1 : 0);
  const long long p_pilot = unordered_pairs(pilot), p_final = unordered_pairs(final_list);
  const double pairs_per_eval = static_cast<double>(passes_pilot) * static_cast<double>(p_pilot) +
                                static_cast<double>(passes_final) * static_cast<double>(p_final);
  const double t_eval = median(per_eval), t_build = median(per_build);
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif

  nlohmann::json j = {
      {"code", "vdwsph"},
      {"n", n},
      {"side", o.side},
      {"spacing", c.lattice.spacing},
      {"mass", c.mass},
      {"box_L", m.box.L},
      {"h0", m.h0},
      {"H0", m.H0},
      {"adke", m.adke.enabled},
      {"skin", rhs.neighbor_skin()},
      {"threads", threads},
      {"pairs_pilot_list", p_pilot},
      {"pairs_final_list", p_final},
      {"pairs_final_within_h", within_h},
      {"pairs_brute_force_h0", count_pairs_brute_force(m.box, x, y, m.h0)},
      {"pairs_brute_force_H0", count_pairs_brute_force(m.box, x, y, m.H0)},
      {"mean_neighbors_pilot", 2.0 * static_cast<double>(p_pilot) / static_cast<double>(n)},
      {"mean_neighbors_final", 2.0 * static_cast<double>(p_final) / static_cast<double>(n)},
      {"passes_pilot", passes_pilot},
      {"passes_final", passes_final},
      {"pair_interactions_per_eval", pairs_per_eval},
      {"evals_per_sample", block},
      {"eval_s_samples", per_eval},
      {"eval_s_median", t_eval},
      {"eval_s_min", *std::min_element(per_eval.begin(), per_eval.end())},
      {"eval_cpu_s_median", median(per_eval_cpu)},
      {"neighbor_build_s_median", t_build},
      {"pair_interactions_per_s", pairs_per_eval / t_eval},
      {"pair_interactions_per_cpu_s", pairs_per_eval / median(per_eval_cpu)},
      {"pair_interactions_per_s_without_builds",
       pairs_per_eval / std::max(t_eval - t_build, 1e-12)},
  };
  std::cout << j.dump(2) << "\n";
  return 0;
}

} // namespace

int main(int argc, char **argv) {
  try {
    return run(parse(argc, argv));
  } catch (const std::exception &e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
}
