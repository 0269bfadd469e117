// Work-precision study (docs/integrator_studies.md).
//
// (a) Short horizon: the problem, norm and reference of the convergence study (start at t_a = 2,
//     horizon T_h = 1, e = max_B max_i |y_i - y_ref,i|) for every integrator configuration:
//     Verlet-PC over dt; ERK tables fixed step over dt and adaptive over rtol (atol = rtol on
//     every block); CVODE Adams (plain fixed point, and with Anderson acceleration m = 1) and BDF
//     over rtol. Cost: RHS evaluations and wall time.
// (b) Equilibrium observables (full study only): full runs from the square to time.t_end of the
//     case (override with --set time.t_end=...). Single states of a drop that still breathes
//     fluctuate (sigma by ~3 % between snapshots), so each observable q = (rho_l, rho_v, T_l, R,
//     sigma) is the mean over samples every 5 time units in the last third of the run
//     [2/3 t_end, t_end]. Reference: Verlet-PC dt = 0.0025. Deviation per observable
//     d_q = |q - q_ref| / |q_ref|, d = max_q d_q. Trajectories decorrelate over a full run (the
//     system is chaotic), so d has a floor set by chaos, not by the step: the floor is the largest
//     deviation of runs as accurate as each other, Verlet-PC dt = 0.005 from the square and from
//     three squares displaced by 1e-9 (the standard error of the window means is reported too).
//     The winner at 1 % (0.1 %) is the configuration with the least integrator CPU time whose d <=
//     1 % (0.1 %); its speed factor is the median cpu of those four Verlet-PC dt = 0.005 runs over
//     cpu(winner). An observable whose floor exceeds the bound cannot rank configurations at that
//     bound and is listed as such (winners_from_csv).
#include "study_common.hpp"

#include "vdwsph/analysis/drop_analysis.hpp"
#include "vdwsph/case.hpp"
#include "vdwsph/initial_conditions.hpp"
#include "vdwsph/integrators/butcher_tables.hpp"
#include "vdwsph/integrators/sundials_integrators.hpp"
#include "vdwsph/rhs.hpp"
#include "vdwsph/simulation.hpp"
#include "vdwsph/studies/studies.hpp"
#include "vdwsph/thermo.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <limits>
#include <ostream>
#include <random>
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
  for (double r : rtols)
    out.push_back({cvode_method("adams", r, 1.0, 1), "adaptive", r});
  return out;
}

// Observables of part (b): means over the samples of the window and their standard errors.
constexpr int kObservables = 5;
const std::array<const char *, kObservables> kObservableNames = {"rho_l", "rho_v", "T_l", "R",
                                                                 "sigma"};
struct Observables {
  bool ok = false;
  std::string failure;
  std::array<double, kObservables> mean{nan_v, nan_v, nan_v, nan_v, nan_v};
  std::array<double, kObservables> stderr_mean{nan_v, nan_v, nan_v, nan_v, nan_v};
  int samples = 0;
  double wall = 0.0; // inside the integrator (IntegratorStats::wall_seconds)
  double cpu = 0.0;  // this thread's CPU time in the integrator and the sampling
  std::int64_t rhs = 0, steps = 0, rejected = 0;
};

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// perturbation > 0: every initial coordinate displaced by a uniform random amount of at most
// that much (random stream `seed`), to measure how far equally accurate runs drift apart.
Observables full_run(const Case &c, const TimeSpec &spec, double sample_every,
                     double perturbation = 0.0, std::uint64_t seed = 12345) {
  Observables o;
  auto init = square_lattice(c);
  if (perturbation > 0.0) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const auto n2 = 2 * static_cast<std::size_t>(init.mass.size());
    for (std::size_t i = 0; i < n2; ++i)
      init.y[i] += perturbation * unit(rng);
  }
  SphRhs rhs(c.model, init.mass);
  rhs.set_uniform_temperature(init.y.data(), c.T0);
  const double t_window = c.time.t_end * 2.0 / 3.0;
  const double cpu0 = thread_cpu_seconds();
  std::array<std::vector<double>, kObservables> samples;
  try {
    auto integ = make_integrator(spec, rhs, init.y, 0.0);
    const Thermodynamics th(c.model.eos);
    const auto n_samples =
        static_cast<int>(std::floor((c.time.t_end - t_window) / sample_every + 1e-9)) + 1;
    for (int k = n_samples - 1; k >= 0; --k) {
      integ->advance(c.time.t_end - k * sample_every);
      const Snapshot snap = make_snapshot(rhs, integ->state(), integ->time(), 0, c);
      const DropAnalysis a = analyze_drop(snap, th);
      const std::array<double, kObservables> q = {a.liquid.rho, a.vapor.rho, a.liquid.T,
                                                  a.R_equimolar, a.sigma};
      for (int i = 0; i < kObservables; ++i)
        samples[i].push_back(q[i]);
    }
    const auto st = integ->stats();
    o.wall = st.wall_seconds;
    o.rhs = st.rhs_evaluations;
    o.steps = st.steps;
    o.rejected = st.rejected_steps;
    o.samples = n_samples;
    for (int i = 0; i < kObservables; ++i) {
      const auto &v = samples[i];
      double m = 0.0, var = 0.0;
      for (double x : v)
        m += x;
      m /= static_cast<double>(v.size());
      for (double x : v)
        var += (x - m) * (x - m);
      o.mean[i] = m;
      o.stderr_mean[i] =
          v.size() > 1
              ? std::sqrt(var / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()))
              : nan_v;
    }
    o.ok = true;
  } catch (const std::exception &e) {
    o.failure = e.what();
  }
  o.cpu = thread_cpu_seconds() - cpu0;
  return o;
}

// Per-observable relative deviations; NaN for a failed run or a non-finite observable. Observables
// that are NaN in the reference (e.g. no vapor ring) are not compared (0).
std::array<double, kObservables> deviations(const Observables &a, const Observables &ref) {
  std::array<double, kObservables> d{};
  for (int i = 0; i < kObservables; ++i) {
    const double r = ref.mean[i], x = a.mean[i];
    if (!std::isfinite(r))
      d[i] = 0.0;
    else if (!a.ok || !std::isfinite(x))
      d[i] = nan_v;
    else
      d[i] = std::abs(x - r) / std::abs(r);
  }
  return d;
}

double max_of(const std::array<double, kObservables> &d) {
  double m = 0.0;
  for (double x : d) {
    if (!std::isfinite(x))
      return nan_v;
    m = std::max(m, x);
  }
  return m;
}

nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

// The equally accurate twins of Verlet-PC dt = 0.005 that set the chaos floor: the square displaced
// by at most 1e-9, each from its own random stream. Rows "verlet-pc perturbed 1e-9" (the first,
// the only one before 2026-12-17) and "verlet-pc perturbed 1e-9 #k".
constexpr int kFloorTwins = 3;
const std::string kPerturbedLabel = "verlet-pc perturbed 1e-9";

// Winners of part (b) from its CSV (the study's own table; `--reanalyze` reads it back).
// Per observable q the chaos floor is f_q = the largest d_q of Verlet-PC dt = 0.005 and of its
// perturbed twins. At a bound b only the observables with f_q < b can rank configurations;
// the winner is the least CPU time among the runs with d_q <= b for all of those. The others are
// listed with their floors: no integrator can be told apart from the reference on them at b.
// Speed factors are against the median CPU time of those equally costly runs (one disturbed run
// of a shared machine does not set them).
nlohmann::json winners_from_csv(const std::string &csv_text) {
  struct Row {
    std::string method, mode;
    double parameter = nan_v, cpu = nan_v;
    double rhs = nan_v;
    std::array<double, kObservables> d{};
  };
  std::vector<Row> rows;
  const Row *verlet = nullptr;
  std::vector<const Row *> perturbed;
  std::istringstream in(csv_text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("part,", 0) == 0)
      continue;
    std::vector<std::string> f;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ','))
      f.push_back(cell);
    if (f.size() < 15 || f[0] != "b")
      continue;
    auto val = [](const std::string &t) {
      return t.empty() ? nan_v : std::strtod(t.c_str(), nullptr);
    };
    Row r;
    r.method = f[1];
    r.mode = f[2];
    r.parameter = val(f[3]);
    r.rhs = val(f[4]);
    for (int i = 0; i < kObservables; ++i)
      r.d[static_cast<std::size_t>(i)] = val(f[7 + static_cast<std::size_t>(i)]);
    r.cpu = val(f[14]);
    rows.push_back(r);
  }
  for (const auto &r : rows) {
    if (r.method == "verlet-pc" && r.parameter == 0.005)
      verlet = &r;
    // A twin that failed has no deviations and no meaningful time: it sets neither floor nor speed.
    const bool finished = std::isfinite(r.cpu) && std::all_of(r.d.begin(), r.d.end(), [](double x) {
                            return std::isfinite(x);
                          });
    if (r.method.rfind(kPerturbedLabel, 0) == 0 && finished)
      perturbed.push_back(&r);
  }
  nlohmann::json out;
  if (!verlet || perturbed.empty()) {
    out["error"] = "the table has no Verlet-PC dt = 0.005 row or no perturbed row";
    return out;
  }
  std::vector<const Row *> twins = perturbed;
  twins.push_back(verlet);
  std::array<double, kObservables> floor{};
  for (int i = 0; i < kObservables; ++i) {
    const auto k = static_cast<std::size_t>(i);
    for (const Row *t : twins)
      floor[k] = std::max(floor[k], t->d[k]);
    out["floor"][kObservableNames[k]] = jnum(floor[k]);
  }
  std::vector<double> twin_cpu;
  for (const Row *t : twins)
    twin_cpu.push_back(t->cpu);
  std::sort(twin_cpu.begin(), twin_cpu.end());
  const std::size_t mid = twin_cpu.size() / 2;
  const double verlet_cpu =
      twin_cpu.size() % 2 ? twin_cpu[mid] : 0.5 * (twin_cpu[mid - 1] + twin_cpu[mid]);
  out["floor_runs"] = twins.size();
  out["verlet_dt_0.005_cpu_s_median"] = verlet_cpu;
  for (double b : {1e-2, 1e-3}) {
    nlohmann::json w;
    std::vector<std::string> ranked, unresolved;
    for (int i = 0; i < kObservables; ++i) {
      const auto k = static_cast<std::size_t>(i);
      (floor[k] < b ? ranked : unresolved).push_back(kObservableNames[k]);
    }
    const Row *best = nullptr;
    for (const auto &r : rows) {
      if (r.method.rfind(kPerturbedLabel, 0) == 0 || r.method.rfind("reference", 0) == 0 ||
          !std::isfinite(r.cpu))
        continue;
      bool ok = !ranked.empty();
      for (int i = 0; i < kObservables; ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (floor[k] < b && !(r.d[k] <= b))
          ok = false;
      }
      if (ok && (!best || r.cpu < best->cpu))
        best = &r;
    }
    w["observables_ranked"] = ranked;
    w["observables_below_floor"] = unresolved;
    if (best) {
      w["winner"] = {{"method", best->method},
                     {"mode", best->mode},
                     {"parameter", best->parameter},
                     {"cpu_s", best->cpu},
                     {"rhs_evals", best->rhs},
                     {"speedup_cpu_over_verlet_dt_0.005", verlet_cpu / best->cpu},
                     {"rhs_ratio_over_verlet_dt_0.005", verlet->rhs / best->rhs}};
      for (int i = 0; i < kObservables; ++i)
        w["winner"]["deviation"][kObservableNames[static_cast<std::size_t>(i)]] =
            jnum(best->d[static_cast<std::size_t>(i)]);
    } else {
      w["winner"] = nullptr;
    }
    out[num(b, 1)] = w;
  }
  return out;
}

std::string describe_winners(const nlohmann::json &w) {
  std::ostringstream s;
  if (w.contains("error"))
    return "(b) " + w["error"].get<std::string>() + "\n";
  s << "(b) chaos floor per observable:";
  for (auto &[k, v] : w["floor"].items())
    s << " " << k << " " << (v.is_number() ? num(v.get<double>(), 3) : "nan");
  s << "\n";
  for (const char *b : {"0.01", "0.001"}) {
    const auto &e = w[b];
    s << "(b) winner at " << b << " on {";
    for (std::size_t i = 0; i < e["observables_ranked"].size(); ++i)
      s << (i ? ", " : "") << e["observables_ranked"][i].get<std::string>();
    s << "}: ";
    if (e["winner"].is_null()) {
      s << "none";
    } else {
      const auto &x = e["winner"];
      s << x["method"].get<std::string>() << " " << x["mode"].get<std::string>() << " "
        << num(x["parameter"].get<double>()) << ", speed factor over Verlet-PC dt = 0.005: "
        << num(x["speedup_cpu_over_verlet_dt_0.005"].get<double>(), 3) << " (CPU), "
        << num(x["rhs_ratio_over_verlet_dt_0.005"].get<double>(), 3) << " (RHS evaluations)";
    }
    if (!e["observables_below_floor"].empty()) {
      s << "; not comparable at this bound (floor above it):";
      for (const auto &q : e["observables_below_floor"])
        s << " " << q.get<std::string>();
    }
    s << "\n";
  }
  return s.str();
}

} // namespace

nlohmann::json work_precision_reanalyze(const std::filesystem::path &dir, std::ostream *log) {
  std::ifstream in(dir / "work_precision_b.csv");
  if (!in)
    throw CaseError("work-precision --reanalyze: no '" + (dir / "work_precision_b.csv").string() +
                    "' (part b of a full study: -o names the study's folder)");
  std::ostringstream text;
  text << in.rdbuf();
  const auto w = winners_from_csv(text.str());
  write_file(dir, "winners_b.json", w.dump(2) + "\n");
  if (log)
    *log << describe_winners(w) << "wrote " << (dir / "winners_b.json").string() << "\n";
  return w;
}

void work_precision_study(const StudyOptions &options) {
  std::ostream *log = options.log;
  const Case c = load_study_case(options);
  prepare_output_folder(options.out_dir, false); // after the case: bad input writes nothing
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
    const double sample_every = 5.0;
    if (log)
      *log << "work-precision (b): full runs to t = " << c.time.t_end
           << ", observables averaged over t in [" << c.time.t_end * 2.0 / 3.0 << ", "
           << c.time.t_end << "] every " << sample_every << " (reference Verlet-PC dt = 0.0025)\n";
    const Observables obs_ref = full_run(c, verlet_method(0.0025).spec, sample_every);
    if (!obs_ref.ok)
      throw std::runtime_error("work-precision (b): reference run failed: " + obs_ref.failure);
    std::vector<Config> b = {
        {verlet_method(0.005), "fixed", 0.005},
        {verlet_method(0.01), "fixed", 0.01},
        {verlet_method(0.02), "fixed", 0.02},
        {verlet_method(0.05), "fixed", 0.05},
        {verlet_method(0.1), "fixed", 0.1},
        {erk_fixed_method("ARKODE_BOGACKI_SHAMPINE_4_2_3", 0.05), "fixed", 0.05},
        {erk_fixed_method("ARKODE_DORMAND_PRINCE_7_4_5", 0.1), "fixed", 0.1},
        {erk_fixed_method("ARKODE_DORMAND_PRINCE_7_4_5", 0.2), "fixed", 0.2},
        {erk_adaptive_method("ARKODE_BOGACKI_SHAMPINE_4_2_3", 1e-3, 1.0), "adaptive", 1e-3},
        {erk_adaptive_method("ARKODE_DORMAND_PRINCE_7_4_5", 1e-3, 1.0), "adaptive", 1e-3},
        {erk_adaptive_method("ARKODE_DORMAND_PRINCE_7_4_5", 1e-5, 1.0), "adaptive", 1e-5},
        {cvode_method("adams", 1e-3, 1.0), "adaptive", 1e-3},
        {cvode_method("adams", 1e-5, 1.0), "adaptive", 1e-5},
        {cvode_method("adams", 1e-3, 1.0, 1), "adaptive", 1e-3},
        {cvode_method("adams", 1e-4, 1.0, 1), "adaptive", 1e-4},
        {cvode_method("adams", 1e-5, 1.0, 1), "adaptive", 1e-5},
        {cvode_method("bdf", 1e-4, 1.0), "adaptive", 1e-4}};
    csv_b << "# work-precision (b): observables = means over t in [" << c.time.t_end * 2.0 / 3.0
          << ", " << c.time.t_end << "] every " << sample_every
          << "; deviations relative to the reference (Verlet-PC dt = 0.0025)\n"
          << "part,method,mode,parameter,rhs_evals,steps,rejected,d_rho_l,d_rho_v,d_T_l,d_R,"
             "d_sigma,d_max,wall_s,cpu_s,failure\n";
    auto row_b = [&](const std::string &label, const std::string &mode, double par,
                     const Observables &o, const std::array<double, kObservables> &d) {
      csv_b << "b," << label << "," << mode << "," << num(par) << "," << o.rhs << "," << o.steps
            << "," << o.rejected;
      for (double x : d)
        csv_b << "," << num(x, 4);
      csv_b << "," << num(max_of(d), 4) << "," << num(o.wall, 4) << "," << num(o.cpu, 4) << ",\""
            << o.failure << "\"\n";
    };
    row_b("reference verlet-pc", "fixed", 0.0025, obs_ref, std::array<double, kObservables>{});
    struct BRow {
      Config cfg;
      Observables o;
      std::array<double, kObservables> d;
    };
    std::vector<BRow> rows;
    for (const auto &cfg : b) {
      const Observables o = full_run(c, cfg.m.spec, sample_every);
      const auto d = deviations(o, obs_ref);
      row_b(cfg.m.label, cfg.mode, cfg.parameter, o, d);
      if (log)
        *log << std::left << std::setw(36) << cfg.m.label + " " + cfg.mode << " "
             << num(cfg.parameter, 3) << " deviation " << num(max_of(d), 3) << " cpu "
             << num(o.cpu, 4) << " s, rhs " << o.rhs << (o.ok ? "" : " failed: " + o.failure)
             << "\n";
      rows.push_back({cfg, o, d});
    }
    // The floor: runs as accurate as each other, Verlet-PC dt = 0.005 from the square and from
    // the square displaced by 1e-9 (kFloorTwins random displacements), differ from the reference
    // by chaos alone (the step bias of dt = 0.005 against 0.0025 is measured in part (a) at ~1e-5
    // over T_h = 1). One pair of runs gave a floor on rho_v of 0.98 % once and 3.0 % once.
    double d_pert = 0.0;
    nlohmann::json d_twins = nlohmann::json::array();
    for (int k = 0; k < kFloorTwins; ++k) {
      const Observables o = full_run(c, verlet_method(0.005).spec, sample_every, 1e-9,
                                     12345 + static_cast<std::uint64_t>(k));
      const auto d = deviations(o, obs_ref);
      const std::string label =
          k == 0 ? kPerturbedLabel : kPerturbedLabel + " #" + std::to_string(k + 1);
      row_b(label, "fixed", 0.005, o, d);
      if (log)
        *log << std::left << std::setw(36) << label << " deviation " << num(max_of(d), 3) << "\n";
      d_pert = std::max(d_pert, std::isfinite(max_of(d)) ? max_of(d) : 0.0);
      d_twins.push_back(jnum(max_of(d)));
    }
    double ref_stderr = 0.0;
    for (int i = 0; i < kObservables; ++i)
      if (std::isfinite(obs_ref.mean[i]))
        ref_stderr = std::max(ref_stderr, obs_ref.stderr_mean[i] / std::abs(obs_ref.mean[i]));
    const double d_verlet = max_of(rows[0].d);
    const double floor =
        std::max(std::isfinite(d_verlet) ? d_verlet : 0.0, std::isfinite(d_pert) ? d_pert : 0.0);
    nlohmann::json jref = {{"integrator", "verlet-pc dt = 0.0025"},
                           {"t_end", c.time.t_end},
                           {"window", {c.time.t_end * 2.0 / 3.0, c.time.t_end}},
                           {"sample_every", sample_every},
                           {"samples", obs_ref.samples},
                           {"wall_s", obs_ref.wall},
                           {"cpu_s", obs_ref.cpu},
                           {"rhs_evals", obs_ref.rhs}};
    for (int i = 0; i < kObservables; ++i)
      jref[kObservableNames[i]] = {{"mean", jnum(obs_ref.mean[i])},
                                   {"stderr", jnum(obs_ref.stderr_mean[i])}};
    j["reference_b"] = jref;
    j["floor_b"] = {{"reference_relative_stderr_max", ref_stderr},
                    {"verlet_dt_0.005_deviation", jnum(d_verlet)},
                    {"verlet_dt_0.005_perturbed_deviation", jnum(d_pert)},
                    {"verlet_dt_0.005_perturbed_deviations", d_twins},
                    {"floor", floor}};
    if (log)
      *log << "(b) floor: Verlet-PC dt = 0.005 deviation " << num(d_verlet, 3) << ", the same from "
           << kFloorTwins << " squares perturbed by 1e-9 up to " << num(d_pert, 3)
           << " (reference relative standard error of the window means " << num(ref_stderr, 3)
           << ")\n";
    j["winners_b"] = winners_from_csv(csv_b.str());
    if (log)
      *log << describe_winners(j["winners_b"]);
    for (const auto &r : rows) {
      nlohmann::json e = {{"method", r.cfg.m.label},      {"mode", r.cfg.mode},
                          {"parameter", r.cfg.parameter}, {"deviation", jnum(max_of(r.d))},
                          {"wall_s", r.o.wall},           {"cpu_s", r.o.cpu},
                          {"rhs_evals", r.o.rhs},         {"steps", r.o.steps},
                          {"rejected", r.o.rejected},     {"failure", r.o.failure}};
      for (int i = 0; i < kObservables; ++i)
        e["observables"][kObservableNames[i]] = {{"mean", jnum(r.o.mean[i])},
                                                 {"deviation", jnum(r.d[i])}};
      j["part_b"].push_back(e);
    }
  }
  write_file(options.out_dir, "work_precision.csv", csv.str());
  if (!options.quick) {
    write_file(options.out_dir, "work_precision_b.csv", csv_b.str());
    // Deviation of the equilibrium observables against integrator CPU time, one point per
    // configuration, labelled; the floor as a horizontal line.
    std::ostringstream dat_b, gp_b;
    for (const auto &e : j["part_b"])
      if (e["deviation"].is_number())
        dat_b << e["cpu_s"].get<double>() << " " << std::max(e["deviation"].get<double>(), 1e-6)
              << " \"" << e["method"].get<std::string>() << " " << num(e["parameter"].get<double>())
              << "\"\n";
    write_file(options.out_dir, "work_precision_b.dat", dat_b.str());
    gp_b << "# Re-plot with: gnuplot work_precision_b.gp\n"
         << "set terminal pngcairo noenhanced size 1100,750\nset output 'work_precision_b.png'\n"
         << "set logscale xy\nset grid\nset key top right\nset xlabel 'integrator CPU time [s]'\n"
         << "set ylabel 'max relative deviation of rho_l, rho_v, T_l, R, sigma'\n"
         << "set title 'equilibrium observables (window means) vs reference Verlet-PC dt = 0.0025, "
         << n << " particles'\n"
         << "plot 'work_precision_b.dat' using 1:2 with points pt 7 ps 1.5 title 'configurations', "
         << "'' using 1:2:3 with labels offset 1,0.6 left font ',8' notitle, "
         << j["floor_b"]["floor"].get<double>()
         << " with lines dt 2 lw 2 title 'statistical floor', "
         << "0.01 with lines lw 1 title '1 %', 0.001 with lines lw 1 title '0.1 %'\n";
    if (!run_gnuplot(options.out_dir, "work_precision_b", gp_b.str()) && log)
      *log << "warning: gnuplot failed; work_precision_b.dat and work_precision_b.gp are written\n";
  }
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
         << "/{work_precision.csv,work_precision.png,work_precision.json"
         << (options.quick ? "" : ",work_precision_b.csv,work_precision_b.png") << "}\n";
}

} // namespace vdw
