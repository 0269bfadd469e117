// Stability study: the largest stable fixed step dt_max of each integrator on the hard cases.
//
// "Stable" means that run_case reaches the horizon with every HealthCheck passing (health.hpp:
// finite state, 0 < rho < 1/beta, T > 0, pair distance >= 0.1 dx, |E - E0|/E_scale <= 1 %) and no
// integrator failure. dt_max is searched on a log scale inside [dt_lo, dt_hi]: from a guess, the
// step is doubled (or halved) until a stable and an unstable step bracket the limit, then the
// bracket is bisected geometrically down to a ratio of 2^(1/4) (full) or 2^(1/2) (quick). Runs
// near dt_max are the cheap ones (a stable run costs stages x horizon / dt evaluations), so a
// bracket grown from a guess costs far less than bisecting [0.005, 0.5] from its middle.
//
// Beside each dt_max, the explicit estimates of the initial state and of the state at the horizon
// (from the largest stable Verlet-PC run):
//   tau_CFL  = min_i h_i / (c_s,i + |v_i|),  c_s^2 = (dp/drho)_s (eos.hpp)
//   tau_visc = min_i h_i^2 rho_i / eta                 (momentum diffusion, nu = eta / rho)
//   tau_cond = min_i h_i^2 rho_i c_v / kappa, c_v = kB (heat diffusion, Eq. 12)
// with h the short smoothing length (Lucy support radius). The binding one is the smallest of
// 0.3 tau_CFL, 0.125 tau_visc, 0.125 tau_cond (the customary SPH coefficients; docs/stability.md).
#include "vdwsph/health.hpp"
#include "vdwsph/integrators/integrator_names.hpp"
#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/io/h5part.hpp"
#include "vdwsph/simulation.hpp"
#include "vdwsph/step_estimate.hpp"
#include "vdwsph/studies/studies.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <mutex>
#include <optional>
#include <ostream>
#include <sstream>
#include <thread>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace vdw {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct StudyCase {
  std::string name;
  std::vector<std::string> sets;
};

struct StudyIntegrator {
  std::string name;              // short label for tables and plots
  std::vector<std::string> sets; // time.* keys
  double guess;                  // first dt tried (the default drop's dt_max, roughly)
};

struct Probe {
  double dt = 0.0;
  bool stable = false;
  std::string reason; // the PhysicsFault message without the file part ("" when stable)
  double t_fail = std::numeric_limits<double>::quiet_NaN();
  std::int64_t rhs_evaluations = 0;
  double wall = 0.0;
};

struct Search {
  std::string case_name, integrator;
  double dt_stable = std::numeric_limits<double>::quiet_NaN();   // largest stable dt tried
  double dt_unstable = std::numeric_limits<double>::quiet_NaN(); // smallest unstable dt tried
  std::vector<Probe> probes;
  fs::path failure_folder;               // the run at dt_unstable (last_good.h5part, failed.h5part)
  std::optional<Snapshot> horizon_state; // at the horizon of the run at dt_stable
  double wall = 0.0;
};

nlohmann::json to_json(const Estimates &e) {
  auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  return {{"t", e.t},
          {"tau_cfl", num(e.tau_cfl)},
          {"tau_visc", num(e.tau_visc)},
          {"tau_cond", num(e.tau_cond)},
          {"particle_cfl", e.i_cfl},
          {"particle_visc", e.i_visc},
          {"particle_cond", e.i_cond},
          {"binding", e.binding}};
}

std::string g(double v, int digits = 4) {
  if (!std::isfinite(v))
    return std::isinf(v) ? "inf" : "nan";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string csv_quote(const std::string &s) {
  std::string q = "\"";
  for (char ch : s)
    q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

// The fault message up to the file names (they are in the JSON), and its leading "t = <t>".
std::pair<std::string, double> split_reason(const std::string &msg) {
  std::string r = msg.substr(0, msg.find("; last good snapshot"));
  r = r.substr(0, r.find("; no healthy output"));
  double t = std::numeric_limits<double>::quiet_NaN();
  if (r.rfind("t = ", 0) == 0)
    t = std::strtod(r.c_str() + 4, nullptr);
  return {r, t};
}

double round_dt(double dt) { return std::stod(g(dt, 4)); }

class Study {
public:
  explicit Study(const StudyOptions &o) : opt_(o) {}

  void run();

private:
  const StudyOptions &opt_;
  mutable std::mutex log_mutex_;
  double horizon_ = 20.0, dt_lo_ = 0.005, dt_hi_ = 0.5, ratio_ = std::pow(2.0, 0.25);
  std::vector<std::string> base_sets_;

  void log(const std::string &line) const {
    if (!opt_.log)
      return;
    std::lock_guard<std::mutex> lock(log_mutex_);
    *opt_.log << line << std::endl;
  }

  Case make_case(const StudyCase &sc, const StudyIntegrator *integ, double dt) const {
    std::vector<std::string> sets = base_sets_;
    sets.insert(sets.end(), opt_.sets.begin(), opt_.sets.end());
    sets.insert(sets.end(), sc.sets.begin(), sc.sets.end());
    // The horizon on the step grid (t_end is a whole number of steps, cases/README.md).
    double t_end = horizon_;
    if (integ) {
      sets.insert(sets.end(), integ->sets.begin(), integ->sets.end());
      sets.push_back("time.dt=" + g(dt, 17));
      if (const auto n = std::llround(horizon_ / dt); n >= 1)
        t_end = static_cast<double>(n) * dt;
    }
    sets.push_back("time.t_end=" + g(t_end, 17));
    sets.push_back("output.snapshot_every=" + g(horizon_, 17));
    sets.push_back("output.diagnostics_every=0.5");
    sets.push_back("output.splash=false");
    return load_case(opt_.case_file, sets);
  }

  Probe probe(const StudyCase &sc, const StudyIntegrator &integ, double dt, const fs::path &dir,
              Search &s) const {
    Probe p;
    p.dt = dt;
    const Case c = make_case(sc, &integ, dt);
    RunOptions ro;
    ro.out_dir = dir;
    ro.force = true;
    const auto start = Clock::now();
    try {
      const RunSummary sum = run_case(c, ro);
      p.stable = true;
      p.rhs_evaluations = sum.stats.rhs_evaluations;
      if (std::isnan(s.dt_stable) || dt > s.dt_stable)
        s.horizon_state = io::read_h5part(sum.last_snapshot);
    } catch (const PhysicsFault &e) {
      std::tie(p.reason, p.t_fail) = split_reason(e.what());
    } catch (const std::exception &e) { // anything else a run can throw: reported, not stable
      p.reason = std::string("error: ") + e.what();
    }
    p.wall = std::chrono::duration<double>(Clock::now() - start).count();
    if (!p.stable) {
      std::ifstream in(dir / "run_stats.json");
      if (in) {
        try {
          p.rhs_evaluations = nlohmann::json::parse(in).value("rhs_evaluations", std::int64_t{0});
        } catch (const std::exception &) {
        }
      }
    }
    return p;
  }

  Search search(const StudyCase &sc, const StudyIntegrator &integ, const fs::path &root) const {
    Search s;
    s.case_name = sc.name;
    s.integrator = integ.name;
    const auto start = Clock::now();
    const fs::path base = root / sc.name / integ.name;
    double dt = std::clamp(integ.guess, dt_lo_, dt_hi_);
    for (int n = 0; n < 16; ++n) {
      dt = round_dt(dt);
      const fs::path dir = base / ("dt_" + g(dt, 4));
      Probe p = probe(sc, integ, dt, dir, s);
      log("  " + sc.name + " / " + integ.name + ": dt = " + g(dt) +
          (p.stable ? "  stable" : "  UNSTABLE: " + p.reason) + "  (" + g(p.wall, 3) + " s)");
      std::error_code ec;
      if (p.stable) {
        s.dt_stable = std::isnan(s.dt_stable) ? dt : std::max(s.dt_stable, dt);
        fs::remove_all(dir, ec);
      } else if (std::isnan(s.dt_unstable) || dt < s.dt_unstable) {
        s.dt_unstable = dt;
        if (!s.failure_folder.empty())
          fs::remove_all(s.failure_folder, ec);
        s.failure_folder = dir;
      } else {
        fs::remove_all(dir, ec);
      }
      s.probes.push_back(std::move(p));
      const bool lo = !std::isnan(s.dt_stable), hi = !std::isnan(s.dt_unstable);
      if (lo && hi) {
        if (s.dt_unstable / s.dt_stable <= ratio_ * 1.001)
          break;
        dt = std::sqrt(s.dt_stable * s.dt_unstable);
      } else if (lo) {
        if (dt >= dt_hi_)
          break;
        dt = std::min(2.0 * dt, dt_hi_);
      } else {
        if (dt <= dt_lo_)
          break;
        dt = std::max(0.5 * dt, dt_lo_);
      }
    }
    s.wall = std::chrono::duration<double>(Clock::now() - start).count();
    return s;
  }

  void write_plot(const fs::path &dir, const std::vector<StudyCase> &cases,
                  const std::vector<StudyIntegrator> &integs,
                  const std::vector<Search> &results) const;
};

void Study::write_plot(const fs::path &dir, const std::vector<StudyCase> &cases,
                       const std::vector<StudyIntegrator> &integs,
                       const std::vector<Search> &results) const {
  std::ostringstream dat;
  dat << "case";
  for (const auto &in : integs)
    dat << " " << in.name;
  dat << "\n";
  for (std::size_t k = 0; k < cases.size(); ++k) {
    dat << cases[k].name;
    for (std::size_t j = 0; j < integs.size(); ++j) {
      const double v = results[k * integs.size() + j].dt_stable;
      dat << " " << (std::isfinite(v) ? g(v, 6) : "NaN");
    }
    dat << "\n";
  }
  io::write_text_atomically(dir / "stability_plot.dat", dat.str());
  std::ostringstream gp;
  gp << "# Re-plot with: gnuplot stability.gp\n"
     << "set terminal pngcairo noenhanced size 1100,600 font 'DejaVu Sans,11'\n"
     << "set output 'stability.png'\n"
     << "set title 'Largest stable fixed step (horizon t = " << g(horizon_) << ")'\n"
     << "set ylabel 'dt_max'\nset logscale y\nset yrange [" << g(dt_lo_) << ":" << g(dt_hi_ * 1.5)
     << "]\nset grid ytics\nset key outside right\nset xtics rotate by -30\n"
     << "set xrange [-0.5:" << static_cast<double>(cases.size()) - 0.5
     << "]\nset datafile missing 'NaN'\n"
     << "set xtics (";
  for (std::size_t k = 0; k < cases.size(); ++k)
    gp << (k ? ", " : "") << "'" << cases[k].name << "' " << k;
  gp << ")\n"
     << "n = " << integs.size() << "\n"
     << "plot for [k=2:n+1] 'stability_plot.dat' using ($0 + (k - 2 - (n - 1) / 2.0) * 0.08):k "
        "with points pt (k % 7 + 4) ps 1.6 title columnheader(k)\n";
  io::write_text_atomically(dir / "stability.gp", gp.str());
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    log("gnuplot not found: stability.png not written (stability.gp is there)");
    return;
  }
  const std::string cmd =
      "cd '" + dir.string() + "' && gnuplot stability.gp > stability.gnuplot.log 2>&1";
  if (std::system(cmd.c_str()) != 0 || !fs::exists(dir / "stability.png"))
    log("gnuplot failed: see " + (dir / "stability.gnuplot.log").string());
}

void Study::run() {
  const fs::path dir = opt_.out_dir;
  const auto start = Clock::now();

  std::vector<StudyCase> cases;
  std::vector<StudyIntegrator> integs;
  const std::string set_integrator = "time.integrator=";
  const std::string verlet_pc(integrator_name(Integrator::VerletPC));
  const auto erk = [&](const std::string &table, double guess) {
    return StudyIntegrator{table,
                           {set_integrator + std::string(integrator_name(Integrator::Erk)),
                            "time.adaptive=false", "time.erk_table=ARKODE_" + table},
                           guess};
  };
  if (opt_.quick) {
    horizon_ = 10.0;
    ratio_ = std::pow(2.0, 0.5);
    base_sets_ = {"lattice.nx=10", "lattice.ny=10", "box.L=24"};
    cases = {{"default", {}}, {"stiff_conduction", {"fluid.mass=0.4", "transport.kappa=50"}}};
    integs = {{verlet_pc, {set_integrator + verlet_pc}, 0.2}, erk("BOGACKI_SHAMPINE_4_2_3", 0.35)};
  } else {
    cases = {{"default", {}},
             {"near_critical", {"fluid.mass=0.4", "fluid.T0=1.1"}},
             {"cold_dense", {"fluid.mass=1.0", "fluid.T0=0.3"}},
             {"K1", {"korteweg.K=1"}},
             {"jitter0.3", {"lattice.jitter=0.3"}},
             {"eps0.2", {"adke.epsilon=0.2"}},
             {"eps0.95", {"adke.epsilon=0.95"}},
             {"stiff_conduction", {"fluid.mass=0.4", "transport.kappa=50"}}};
    integs = {{verlet_pc, {set_integrator + verlet_pc}, 0.2},
              erk("HEUN_EULER_2_1_2", 0.15),
              erk("BOGACKI_SHAMPINE_4_2_3", 0.35),
              erk("ZONNEVELD_5_3_4", 0.35),
              erk("DORMAND_PRINCE_7_4_5", 0.4),
              erk("VERNER_8_5_6", 0.45),
              erk("FEHLBERG_13_7_8", 0.5)};
  }
  // Validate every case once before any run (a bad --set fails here, nothing long started).
  for (const auto &sc : cases)
    (void)make_case(sc, &integs.front(), integs.front().guess);
  prepare_output_folder(dir, false); // after validation: bad input writes nothing

  const unsigned workers = std::max(1u, std::min(2u, std::thread::hardware_concurrency()));
  log("vdwsph study stability: " + std::to_string(cases.size()) + " cases x " +
      std::to_string(integs.size()) + " integrators, horizon t = " + g(horizon_) + ", dt in [" +
      g(dt_lo_) + ", " + g(dt_hi_) + "], bracket ratio " + g(ratio_) + ", " +
      std::to_string(workers) + " parallel runs");

  // Jobs (case, integrator), the most expensive integrators first so that the two workers end
  // together.
  std::vector<Search> results(cases.size() * integs.size());
  std::vector<std::size_t> order(results.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return a % integs.size() > b % integs.size();
  });
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto worker = [&] {
#ifdef _OPENMP
    omp_set_num_threads(1); // one core per run: the runs, not the pair loops, are parallel
#endif
    for (std::size_t q; (q = next++) < order.size();) {
      const std::size_t k = order[q];
      try {
        results[k] = search(cases[k / integs.size()], integs[k % integs.size()], dir / "runs");
        const auto &r = results[k];
        log(r.case_name + " / " + r.integrator + ": dt_max = " + g(r.dt_stable) + " (unstable at " +
            g(r.dt_unstable) + "), " + g(r.wall, 3) + " s");
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error)
          error = std::current_exception();
        next = order.size();
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned w = 0; w < workers; ++w)
    pool.emplace_back(worker);
  for (auto &t : pool)
    t.join();
  if (error)
    std::rethrow_exception(error);

  // Estimates: initial state of each case, and the horizon state of its largest stable Verlet run.
  nlohmann::json j_cases = nlohmann::json::array();
  std::ostringstream csv, est_csv;
  csv << "case,integrator,dt_max_stable,dt_first_unstable,failure_time,failure_reason,runs,"
         "rhs_evaluations,wall_seconds\n";
  est_csv << "case,state,t,tau_cfl,tau_visc,tau_cond,binding,dt_max_verlet_over_0.3tau_cfl\n";
  std::vector<std::pair<Estimates, std::optional<Estimates>>> estimates;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case c = make_case(cases[k], &integs.front(), integs.front().guess);
    Scene scene = build_scene(c);
    const Snapshot s0 = make_snapshot(*scene.rhs, scene.integrator->state(), 0.0, 0, c);
    const Estimates e0 = explicit_estimates(s0, c.model);
    std::optional<Estimates> eh;
    const Search &verlet = results[k * integs.size()];
    if (verlet.horizon_state)
      eh = explicit_estimates(*verlet.horizon_state, c.model);
    estimates.emplace_back(e0, eh);
    for (const Estimates *e : std::initializer_list<const Estimates *>{&e0, eh ? &*eh : nullptr}) {
      if (!e)
        continue;
      est_csv << cases[k].name << "," << (e == &e0 ? "initial" : "horizon") << "," << g(e->t, 6)
              << "," << g(e->tau_cfl, 6) << "," << g(e->tau_visc, 6) << "," << g(e->tau_cond, 6)
              << "," << e->binding << "," << g(verlet.dt_stable / (0.3 * e->tau_cfl), 4) << "\n";
    }
    nlohmann::json j_int = nlohmann::json::array();
    for (std::size_t m = 0; m < integs.size(); ++m) {
      const Search &r = results[k * integs.size() + m];
      std::string reason = "stable up to the search cap";
      double t_fail = std::numeric_limits<double>::quiet_NaN();
      std::int64_t evals = 0;
      nlohmann::json probes = nlohmann::json::array();
      for (const auto &p : r.probes) {
        evals += p.rhs_evaluations;
        if (!p.stable && p.dt == r.dt_unstable) {
          reason = p.reason;
          t_fail = p.t_fail;
        }
        probes.push_back({{"dt", p.dt},
                          {"stable", p.stable},
                          {"reason", p.reason},
                          {"t_fail", std::isfinite(p.t_fail) ? nlohmann::json(p.t_fail) : nullptr},
                          {"rhs_evaluations", p.rhs_evaluations},
                          {"wall_seconds", p.wall}});
      }
      csv << cases[k].name << "," << r.integrator << "," << g(r.dt_stable, 6) << ","
          << g(r.dt_unstable, 6) << "," << g(t_fail, 6) << "," << csv_quote(reason) << ","
          << r.probes.size() << "," << evals << "," << g(r.wall, 4) << "\n";
      auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; };
      j_int.push_back({{"integrator", r.integrator},
                       {"dt_max_stable", num(r.dt_stable)},
                       {"dt_first_unstable", num(r.dt_unstable)},
                       {"failure_reason", reason},
                       {"failure_time", num(t_fail)},
                       {"failure_folder", r.failure_folder.string()},
                       {"rhs_evaluations", evals},
                       {"wall_seconds", r.wall},
                       {"probes", probes}});
    }
    j_cases.push_back({{"case", cases[k].name},
                       {"sets", cases[k].sets},
                       {"estimates_initial", to_json(e0)},
                       {"estimates_horizon", eh ? to_json(*eh) : nlohmann::json(nullptr)},
                       {"integrators", j_int}});
  }
  io::write_text_atomically(dir / "stability.csv", csv.str());
  io::write_text_atomically(dir / "stability_estimates.csv", est_csv.str());
  write_plot(dir, cases, integs, results);
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  nlohmann::json j{{"study", "stability"},
                   {"case_file", opt_.case_file.string()},
                   {"sets", opt_.sets},
                   {"quick", opt_.quick},
                   {"base_sets", base_sets_},
                   {"horizon", horizon_},
                   {"dt_search_range", {dt_lo_, dt_hi_}},
                   {"bracket_ratio", ratio_},
                   {"health_limits",
                    {{"energy_drift", HealthLimits{}.energy_drift},
                     {"pair_floor_lattice_fraction", HealthLimits{}.pair_floor}}},
                   {"parallel_runs", workers},
                   {"wall_seconds", wall},
                   {"cases", j_cases}};
  io::write_text_atomically(dir / "stability.json", j.dump(2) + "\n");

  if (opt_.log) {
    auto &o = *opt_.log;
    char line[256];
    o << "\nlargest stable fixed step (horizon t = " << g(horizon_) << "):\n";
    std::snprintf(line, sizeof line, "%-17s %-24s %9s %9s  %s\n", "case", "integrator", "dt_max",
                  "unstable", "first failure at the unstable dt");
    o << line;
    for (const auto &r : results) {
      std::string reason;
      for (const auto &p : r.probes)
        if (!p.stable && p.dt == r.dt_unstable)
          reason = p.reason;
      if (reason.size() > 90)
        reason = reason.substr(0, 87) + "...";
      std::snprintf(line, sizeof line, "%-17s %-24s %9s %9s  %s\n", r.case_name.c_str(),
                    r.integrator.c_str(), g(r.dt_stable).c_str(), g(r.dt_unstable).c_str(),
                    reason.c_str());
      o << line;
    }
    o << "\nexplicit estimates (initial | horizon): tau_CFL, tau_visc, tau_cond, binding\n";
    for (std::size_t k = 0; k < cases.size(); ++k) {
      const auto &[e0, eh] = estimates[k];
      o << "  " << cases[k].name << ": " << g(e0.tau_cfl) << ", " << g(e0.tau_visc) << ", "
        << g(e0.tau_cond) << ", " << e0.binding;
      if (eh)
        o << " | " << g(eh->tau_cfl) << ", " << g(eh->tau_visc) << ", " << g(eh->tau_cond) << ", "
          << eh->binding;
      o << "\n";
    }
    o << "wrote " << (dir / "stability.csv").string() << ", stability_estimates.csv, "
      << "stability.json, stability.png (" << g(wall, 4) << " s)\n";
  }
}

} // namespace

void stability_study(const StudyOptions &options) { Study(options).run(); }

} // namespace vdw
