// Work-precision study (docs/integrator_studies.md).
//
// (a) Short horizon: the problem, norm and reference of the convergence study (start at t_a = 2,
//     horizon T_h = 1, e = max_B max_i |y_i - y_ref,i|) for every integrator configuration:
//     Verlet-PC over dt; ERK tables fixed step over dt and adaptive over rtol (atol = rtol on
//     every block); CVODE Adams and BDF over rtol. Cost: RHS evaluations and wall time.
// (b) Equilibrium observables (full study only): full runs from the square to time.t_end of the
//     case (override with --set time.t_end=...), analyze_drop on the final state, observables
//     q = (rho_l, rho_v, T_l, R, sigma) against a tight reference (Verlet-PC dt = 0.0025);
//     deviation d = max_q |q - q_ref| / |q_ref|. The winner at 1% (0.1%) is the configuration
//     with the smallest wall time whose d <= 1% (0.1%); its speed factor is
//     wall(Verlet-PC dt = 0.005) / wall(winner).
#include "study_common.hpp"

#include "vdwsph/analysis/drop_analysis.hpp"
#include "vdwsph/initial_conditions.hpp"
#include "vdwsph/integrators/butcher_tables.hpp"
#include "vdwsph/integrators/sundials_integrators.hpp"
#include "vdwsph/rhs.hpp"
#include "vdwsph/simulation.hpp"
#include "vdwsph/studies/studies.hpp"
#include "vdwsph/thermo.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>

namespace vdw {

namespace {

using namespace studies;
constexpr double nan_v = std::numeric_limits<double>::quiet_NaN();

struct Config {
  Method m;
  std::string mode; // fixed | adaptive
  double parameter; // dt or rtol
};

struct ShortResult {
  Config cfg;
  ShortRun run;
  BlockErrors err;
};

std::vector<Config> configurations(bool quick) {
  std::vector<Config> out;
  const std::vector<double> verlet_dt = quick ? std::vector<double>{0.05, 0.025, 0.0125}
                                              : std::vector<double>{0.05, 0.025, 0.0125, 0.00625};
  for (double dt : verlet_dt)
    out.push_back({verlet_method(dt), "fixed", dt});
  const std::vector<std::string> tables =
      quick ? std::vector<std::string>{"ARKODE_HEUN_EULER_2_1_2", "ARKODE_BOGACKI_SHAMPINE_4_2_3",
                                       "ARKODE_DORMAND_PRINCE_7_4_5"}
            : std::vector<std::string>{"ARKODE_HEUN_EULER_2_1_2", "ARKODE_BOGACKI_SHAMPINE_4_2_3",
                                       "ARKODE_ZONNEVELD_5_3_4",  "ARKODE_DORMAND_PRINCE_7_4_5",
                                       "ARKODE_VERNER_8_5_6",     "ARKODE_FEHLBERG_13_7_8"};
  for (const auto &t : tables) {
    const int p = erk_table(t).order;
    std::vector<double> dts = p <= 3 ? std::vector<double>{0.1, 0.05, 0.025, 0.0125}
                                     : std::vector<double>{0.2, 0.1, 0.05, 0.025};
    if (quick)
      dts.pop_back();
    for (double dt : dts)
      out.push_back({erk_fixed_method(t, dt), "fixed", dt});
  }
  const std::vector<double> rtols = quick ? std::vector<double>{1e-3, 1e-5, 1e-7}
                                          : std::vector<double>{1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8};
  for (const auto &t : tables)
    for (double r : rtols)
      out.push_back({erk_adaptive_method(t, r, 1.0), "adaptive", r});
  for (const char *w : {"adams", "bdf"})
    for (double r : rtols)
      out.push_back({cvode_method(w, r, 1.0), "adaptive", r});
  return out;
}

struct Observables {
  bool ok = false;
  std::string failure;
  double rho_l = nan_v, rho_v = nan_v, T_l = nan_v, R = nan_v, sigma = nan_v;
  double wall = 0.0;
  std::int64_t rhs = 0;
};

Observables full_run(const Case &c, const TimeSpec &spec) {
  using Clock = std::chrono::steady_clock;
  Observables o;
  auto init = square_lattice(c);
  SphRhs rhs(c.model, init.mass);
  rhs.set_uniform_temperature(init.y.data(), c.T0);
  const auto t0 = Clock::now();
  try {
    auto integ = make_integrator(spec, rhs, init.y, 0.0);
    integ->advance(c.time.t_end);
    o.wall = std::chrono::duration<double>(Clock::now() - t0).count();
    o.rhs = integ->stats().rhs_evaluations;
    const Snapshot snap = make_snapshot(rhs, integ->state(), integ->time(), 0, c);
    const DropAnalysis a = analyze_drop(snap, Thermodynamics(c.model.eos));
    o.rho_l = a.liquid.rho;
    o.rho_v = a.vapor.rho;
    o.T_l = a.liquid.T;
    o.R = a.R_equimolar;
    o.sigma = a.sigma;
    o.ok = true;
  } catch (const std::exception &e) {
    o.wall = std::chrono::duration<double>(Clock::now() - t0).count();
    o.failure = e.what();
  }
  return o;
}

double deviation(const Observables &a, const Observables &ref) {
  if (!a.ok)
    return nan_v;
  double d = 0.0;
  for (auto [x, r] : {std::pair{a.rho_l, ref.rho_l},
                      {a.rho_v, ref.rho_v},
                      {a.T_l, ref.T_l},
                      {a.R, ref.R},
                      {a.sigma, ref.sigma}}) {
    if (!std::isfinite(r))
      continue; // e.g. no vapor ring in the reference: that observable is not compared
    if (!std::isfinite(x))
      return nan_v;
    d = std::max(d, std::abs(x - r) / std::abs(r));
  }
  return d;
}

nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

} // namespace

void work_precision_study(const StudyOptions &options) {
  std::ostream *log = options.log;
  prepare_output_folder(options.out_dir, false);
  const Case c = load_study_case(options);
  const double t_a = 2.0, T_h = 1.0;
  const double dt_ref = options.quick ? 0.01 : 0.005;
  const auto n = static_cast<std::ptrdiff_t>(c.lattice.nx) * c.lattice.ny;
  const StartState start = prepare_start(c, t_a, 0.005);
  const Reference ref = make_reference(start, T_h, "ARKODE_FEHLBERG_13_7_8", dt_ref);
  if (log)
    *log << "work-precision (a): " << n << " particles, reference FEHLBERG_13_7_8 dt = " << dt_ref
         << ", self error " << num(ref.self_error.max(), 3) << "\n";

  std::vector<ShortResult> results;
  std::ostringstream csv;
  csv << "# work-precision (a): error at t_a + T_h = " << t_a + T_h
      << ", err = max over blocks and particles of |y - y_ref| (Euclidean per particle for x, v)\n"
      << "# parameter: dt (fixed) or rtol (adaptive; atol = rtol on every block)\n"
      << "part,method,mode,parameter,rhs_evals,steps,err_x,err_v,err_u,err_max,wall_s\n";
  for (const auto &cfg : configurations(options.quick)) {
    ShortResult r{cfg, run_short(start, cfg.m.spec, T_h), {}};
    r.err = r.run.ok ? block_errors(r.run.y, ref.y, n, c.model.energy)
                     : BlockErrors{nan_v, nan_v, nan_v};
    csv << "a," << cfg.m.label << "," << cfg.mode << "," << num(cfg.parameter) << ","
        << r.run.rhs_evaluations << "," << r.run.steps << "," << num(r.err.x, 4) << ","
        << num(r.err.v, 4) << "," << num(r.err.u, 4) << "," << num(r.err.max(), 4) << ","
        << num(r.run.wall_seconds, 4) << "\n";
    if (log)
      *log << std::left << std::setw(36) << cfg.m.label + " " + cfg.mode << " " << std::setw(8)
           << num(cfg.parameter, 3) << " rhs " << std::setw(7) << r.run.rhs_evaluations << " err "
           << num(r.err.max(), 3) << "\n";
    results.push_back(std::move(r));
  }

  // Winners of (a): the fewest RHS evaluations and the least wall time reaching an error bound.
  nlohmann::json j;
  j["study"] = "work-precision";
  j["quick"] = options.quick;
  j["particles"] = n;
  j["t_a"] = t_a;
  j["horizon"] = T_h;
  j["reference_a"] = {{"table", "ARKODE_FEHLBERG_13_7_8"},
                      {"dt", dt_ref},
                      {"self_error_max", ref.self_error.max()}};
  j["case_overrides"] = options.sets;
  for (double bound : {1e-4, 1e-6}) {
    const ShortResult *by_rhs = nullptr, *by_wall = nullptr;
    for (const auto &r : results) {
      if (!(r.err.max() <= bound))
        continue;
      if (!by_rhs || r.run.rhs_evaluations < by_rhs->run.rhs_evaluations)
        by_rhs = &r;
      if (!by_wall || r.run.wall_seconds < by_wall->run.wall_seconds)
        by_wall = &r;
    }
    auto describe = [](const ShortResult *r) -> nlohmann::json {
      if (!r)
        return nullptr;
      return {{"method", r->cfg.m.label},      {"mode", r->cfg.mode},
              {"parameter", r->cfg.parameter}, {"rhs_evals", r->run.rhs_evaluations},
              {"wall_s", r->run.wall_seconds}, {"err_max", r->err.max()}};
    };
    j["winners_a"][num(bound, 1)] = {{"fewest_rhs_evals", describe(by_rhs)},
                                     {"least_wall", describe(by_wall)}};
    if (log && by_rhs)
      *log << "(a) error <= " << num(bound, 1) << ": fewest RHS evaluations " << by_rhs->cfg.m.label
           << " " << by_rhs->cfg.mode << " " << num(by_rhs->cfg.parameter) << " ("
           << by_rhs->run.rhs_evaluations << ")\n";
  }

  // (b) equilibrium observables of full runs.
  std::ostringstream csv_b;
  if (!options.quick) {
    if (log)
      *log << "work-precision (b): full runs to t = " << c.time.t_end
           << " (reference Verlet-PC dt = 0.0025)\n";
    const Observables obs_ref = full_run(c, verlet_method(0.0025).spec);
    if (!obs_ref.ok)
      throw std::runtime_error("work-precision (b): reference run failed: " + obs_ref.failure);
    std::vector<Config> b = {
        {verlet_method(0.01), "fixed", 0.01},
        {verlet_method(0.005), "fixed", 0.005},
        {erk_fixed_method("ARKODE_BOGACKI_SHAMPINE_4_2_3", 0.02), "fixed", 0.02},
        {erk_fixed_method("ARKODE_DORMAND_PRINCE_7_4_5", 0.05), "fixed", 0.05},
        {erk_adaptive_method("ARKODE_DORMAND_PRINCE_7_4_5", 1e-4, 1.0), "adaptive", 1e-4},
        {erk_adaptive_method("ARKODE_DORMAND_PRINCE_7_4_5", 1e-6, 1.0), "adaptive", 1e-6},
        {cvode_method("adams", 1e-4, 1.0), "adaptive", 1e-4},
        {cvode_method("adams", 1e-6, 1.0), "adaptive", 1e-6},
        {cvode_method("bdf", 1e-4, 1.0), "adaptive", 1e-4}};
    csv_b << "b,reference verlet-pc,fixed,0.0025," << obs_ref.rhs << ",,,,,0,"
          << num(obs_ref.wall, 4) << "\n";
    struct BRow {
      Config cfg;
      Observables o;
      double d;
    };
    std::vector<BRow> rows;
    double wall_verlet = nan_v;
    for (const auto &cfg : b) {
      const Observables o = full_run(c, cfg.m.spec);
      const double d = deviation(o, obs_ref);
      if (cfg.m.label == "verlet-pc" && cfg.parameter == 0.005)
        wall_verlet = o.wall;
      csv_b << "b," << cfg.m.label << "," << cfg.mode << "," << num(cfg.parameter) << "," << o.rhs
            << ",,,,," << num(d, 4) << "," << num(o.wall, 4) << "\n";
      if (log)
        *log << std::left << std::setw(36) << cfg.m.label + " " + cfg.mode << " "
             << num(cfg.parameter, 3) << " deviation " << num(d, 3) << " wall " << num(o.wall, 4)
             << (o.ok ? "" : " failed: " + o.failure) << "\n";
      rows.push_back({cfg, o, d});
    }
    j["reference_b"] = {{"integrator", "verlet-pc dt = 0.0025"},
                        {"t_end", c.time.t_end},
                        {"rho_l", jnum(obs_ref.rho_l)},
                        {"rho_v", jnum(obs_ref.rho_v)},
                        {"T_l", jnum(obs_ref.T_l)},
                        {"R", jnum(obs_ref.R)},
                        {"sigma", jnum(obs_ref.sigma)},
                        {"wall_s", obs_ref.wall}};
    for (double acc : {1e-2, 1e-3}) {
      const BRow *best = nullptr;
      for (const auto &r : rows)
        if (r.d <= acc && (!best || r.o.wall < best->o.wall))
          best = &r;
      nlohmann::json w = nullptr;
      if (best)
        w = {{"method", best->cfg.m.label},
             {"mode", best->cfg.mode},
             {"parameter", best->cfg.parameter},
             {"deviation", best->d},
             {"wall_s", best->o.wall},
             {"speedup_over_verlet_dt_0.005", wall_verlet / best->o.wall}};
      j["winners_b"][num(acc, 1)] = w;
      if (log)
        *log << "(b) winner at " << num(acc * 100, 2) << "%: "
             << (best ? best->cfg.m.label + " " + best->cfg.mode + " " + num(best->cfg.parameter) +
                            ", speed factor " + num(wall_verlet / best->o.wall, 3)
                      : std::string("none"))
             << "\n";
    }
    for (const auto &r : rows)
      j["part_b"].push_back({{"method", r.cfg.m.label},
                             {"mode", r.cfg.mode},
                             {"parameter", r.cfg.parameter},
                             {"deviation", jnum(r.d)},
                             {"wall_s", r.o.wall},
                             {"rhs_evals", r.o.rhs},
                             {"failure", r.o.failure}});
  }
  write_file(options.out_dir, "work_precision.csv", csv.str() + csv_b.str());
  write_file(options.out_dir, "work_precision.json", j.dump(2) + "\n");

  // Plot data: one block per (method, mode) series.
  std::ostringstream dat;
  std::vector<std::string> titles;
  std::string current;
  for (const auto &r : results) {
    const std::string key = r.cfg.m.label + " " + r.cfg.mode;
    if (key != current) {
      if (!current.empty())
        dat << "\n\n";
      dat << "# " << key << "\n";
      titles.push_back(key);
      current = key;
    }
    dat << r.run.rhs_evaluations << " " << num(r.run.wall_seconds, 6) << " " << num(r.err.max(), 6)
        << "\n";
  }
  write_file(options.out_dir, "work_precision.dat", dat.str());
  std::ostringstream gp;
  gp << "# Re-plot with: gnuplot work_precision.gp\n"
     << "set terminal pngcairo noenhanced size 1600,700\nset output 'work_precision.png'\n"
     << "set multiplot layout 1,2\nset logscale xy\nset format y '%.0e'\nset grid\n"
     << "set key outside right font ',8'\nset ylabel 'max block error at t_a + T_h'\n";
  for (int panel = 0; panel < 2; ++panel) {
    gp << "set xlabel '" << (panel ? "wall time [s]" : "RHS evaluations") << "'\n"
       << "set title '" << (panel ? "error vs wall time" : "error vs RHS evaluations") << ", " << n
       << " particles'\n"
       << (panel ? "set key outside right\n" : "unset key\n") << "plot ";
    for (std::size_t k = 0; k < titles.size(); ++k)
      gp << (k ? ", \\\n     " : "") << "'work_precision.dat' index " << k << " using "
         << (panel ? 2 : 1) << ":3 with linespoints lw 2 title '" << titles[k] << "'";
    gp << "\n";
  }
  gp << "unset multiplot\n";
  if (!run_gnuplot(options.out_dir, "work_precision", gp.str()) && log)
    *log << "warning: gnuplot failed; work_precision.dat and work_precision.gp are written\n";
  if (log)
    *log << "wrote " << options.out_dir.string()
         << "/{work_precision.csv,work_precision.png,work_precision.json}\n";
}

} // namespace vdw
