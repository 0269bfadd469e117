#include "vdwsph/simulation.hpp"

#include "vdwsph/analysis/equilibrium.hpp"
#include "vdwsph/health.hpp"
#include "vdwsph/initial_conditions.hpp"
#include "vdwsph/integrators/sundials_integrators.hpp"
#include "vdwsph/interrupt.hpp"
#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/io/diagnostics_csv.hpp"
#include "vdwsph/io/h5part.hpp"
#include "vdwsph/io/splash_ascii.hpp"
#include "vdwsph/output_folder.hpp"
#include "vdwsph/run_limits.hpp"
#include "vdwsph/step_estimate.hpp"
#include "vdwsph/thermo.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <optional>
#include <ostream>
#include <sstream>

namespace vdw {

namespace fs = std::filesystem;

namespace {

// The state alone, derived fields NaN: for a state the RHS refuses to evaluate (close packing,
// non-finite values), so that the failing state can still be written and inspected.
Snapshot raw_snapshot(const SphRhs &rhs, std::span<const double> y, double t, std::int64_t step,
                      const Case &c) {
  const auto &m = rhs.model();
  const ConstStateView s(y.data(), rhs.layout());
  const auto n = static_cast<std::size_t>(rhs.layout().n);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Snapshot out;
  out.time = t;
  out.step = step;
  out.box_length = m.box.L;
  out.case_echo = c.echo;
  for (auto *v : {&out.x, &out.y, &out.vx, &out.vy, &out.u})
    v->resize(n);
  for (auto *v : {&out.rho, &out.rho_long, &out.T, &out.p, &out.h, &out.H})
    v->assign(n, nan);
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    out.x[i] = std::isfinite(s.x[k]) ? m.box.wrap(s.x[k]) : s.x[k];
    out.y[i] = std::isfinite(s.y[k]) ? m.box.wrap(s.y[k]) : s.y[k];
    out.vx[i] = s.vx[k];
    out.vy[i] = s.vy[k];
    out.u[i] = m.energy ? s.u[k] : nan;
  }
  out.mass.assign(rhs.mass().begin(), rhs.mass().end());
  return out;
}

} // namespace

Snapshot make_snapshot(SphRhs &rhs, std::span<const double> y, double t, std::int64_t step,
                       const Case &c) {
  rhs.update_fields(y.data());
  const auto &f = rhs.fields();
  const auto &m = rhs.model();
  Snapshot out = raw_snapshot(rhs, y, t, step, c);
  out.rho = f.rho;
  out.rho_long = f.rho_long;
  out.T = f.T;
  out.h = f.h;
  out.H = f.H;
  const double alpha = m.cohesion ? m.eos.alpha : 0.0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    out.p[i] = f.p_rep[i] - alpha * f.rho[i] * f.rho[i]; // full vdW pressure at rho (Eq. 7)
    if (!m.energy)
      out.u[i] = m.eos.internal_energy(f.rho_long[i], f.T[i]);
  }
  return out;
}

// The Korteweg gradient energy E_K = sum m K |grad rho^H|^2 / (2 rho^H) of the state the RHS's
// fields were last computed for (health.hpp, check 5); 0 without the Korteweg stress.
double gradient_energy(const SphRhs &rhs, const Model &m) {
  if (!m.korteweg || m.K == 0.0)
    return 0.0;
  const auto &f = rhs.fields();
  const auto mass = rhs.mass();
  double E = 0.0;
  for (std::size_t i = 0; i < f.rho_long.size(); ++i)
    E += mass[i] * 0.5 * m.K * (f.drho_dx[i] * f.drho_dx[i] + f.drho_dy[i] * f.drho_dy[i]) /
         f.rho_long[i];
  return E;
}

namespace {
IntegratorFactory &integrator_factory() {
  static IntegratorFactory f;
  return f;
}
} // namespace

void set_integrator_factory(IntegratorFactory factory) {
  integrator_factory() = std::move(factory);
}

Scene build_scene(const Case &c) {
  auto init = square_lattice(c);
  Scene s;
  s.rhs = std::make_unique<SphRhs>(c.model, init.mass);
  s.rhs->set_uniform_temperature(init.y.data(), c.T0);
  const auto &factory = integrator_factory();
  s.integrator =
      factory ? factory(c, *s.rhs, init.y) : make_integrator(c.time, *s.rhs, init.y, 0.0);
  return s;
}

void prepare_output_folder(const fs::path &dir, bool force) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir))
      throw CaseError("output folder '" + dir.string() + "' exists and is not a folder");
    if (!folder_is_empty(dir) && !force)
      throw CaseError("output folder '" + dir.string() +
                      "' exists and is not empty; nothing was written. Use --force to write into "
                      "it, or choose another folder with -o");
  } else if (!fs::create_directories(dir, ec) || ec) {
    throw CaseError("cannot create output folder '" + dir.string() + "': " + ec.message());
  }
  const fs::path probe = dir / ".vdwsph_write_test";
  try {
    io::write_text_atomically(probe, "ok\n");
  } catch (const std::exception &e) {
    throw CaseError("output folder '" + dir.string() + "' is not writable: " + e.what());
  }
  fs::remove(probe, ec);
}

namespace {

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0)
    return "?";
  const auto t = static_cast<long>(std::lround(s));
  std::ostringstream o;
  if (t >= 3600)
    o << t / 3600 << "h" << std::setw(2) << std::setfill('0') << (t % 3600) / 60 << "m";
  else if (t >= 60)
    o << t / 60 << "m" << std::setw(2) << std::setfill('0') << t % 60 << "s";
  else
    o << t << "s";
  return o.str();
}

} // namespace

RunInterrupted::RunInterrupted(RunSummary summary, int signal)
    : std::runtime_error([&] {
        std::ostringstream m;
        m << "interrupted at t = " << summary.t_end
          << "; checkpoint: " << summary.checkpoint.string();
        return m.str();
      }()),
      summary_(std::move(summary)), signal_(signal) {}

namespace {

// Legal but questionable inputs of a fresh run: each gives a warning; the run goes on.
std::vector<std::string> questionable_inputs(const Case &c, const Snapshot &initial) {
  std::vector<std::string> w;
  const double Tc = Thermodynamics(c.model.eos).critical_point().T;
  if (c.model.cohesion && c.T0 >= Tc) {
    std::ostringstream m;
    m << "fluid.T0 = " << c.T0 << " is at or above the critical temperature T_c = " << Tc
      << " of this equation of state (fluid.kB, fluid.alpha, fluid.beta): the square cannot "
      << "separate into a drop in its vapor";
    w.push_back(m.str());
  }
  if (fixed_step(c.time.integrator, c.time.adaptive)) {
    const Estimates e = explicit_estimates(initial, c.model);
    if (c.time.dt > e.dt_estimate()) {
      std::ostringstream m;
      m << "time.dt = " << c.time.dt << " exceeds the explicit stability estimate "
        << e.dt_estimate() << " of the initial state (binding: " << e.binding
        << "; docs/stability.md); the health check stops the run if it goes unstable";
      w.push_back(m.str());
    }
  }
  return w;
}

// An initial state that the right-hand side refuses (a density at close packing, say) is input
// that could be refused before the run: the keys that make the initial state are named.
// Their effective values are quoted, since one of them may have come from --set, not the file.
[[noreturn]] void refuse_initial_state(const Case &c, const PhysicsFault &e) {
  std::ostringstream m;
  m << c.file.string() << ": the initial state (t = 0) is refused: " << e.what()
    << "; it is set by lattice.spacing = " << c.lattice.spacing << ", fluid.mass = " << c.mass
    << ", fluid.T0 = " << c.T0 << ", kernel.h0 = " << c.model.h0
    << " and kernel.H0 = " << c.model.H0
    << " (the case file with its --set overrides). Nothing was written";
  throw CaseError(m.str());
}

// The run loop of run_case and resume_case; `restart` is null for a fresh run. `prepare_folder`
// runs once the scene is built (and restored) and the initial state evaluated, before the first
// file is written, so that a checkpoint the scene refuses, or an initial state the RHS refuses,
// leaves the folder untouched; it returns the folder's lock.
RunSummary execute(const Case &c, const RunOptions &opt, const Restart *restart,
                   const std::function<std::shared_ptr<const FolderLock>()> &prepare_folder) {
  using Clock = std::chrono::steady_clock;
  const fs::path dir = opt.out_dir;
  const auto start = Clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };

  Scene scene = [&] {
    try {
      return build_scene(c);
    } catch (const PhysicsFault &e) {
      refuse_initial_state(c, e);
    }
  }();
  auto &integ = *scene.integrator;
  auto &rhs = *scene.rhs;
  HealthLimits limits = c.health;
  limits.check_energy = limits.check_energy && c.model.energy; // health.hpp: what is conserved
  HealthCheck health(limits, c.model.eos, c.lattice.spacing);

  RunSummary sum;
  if (!restart) {
    const Snapshot initial = [&] {
      try {
        return make_snapshot(rhs, integ.state(), integ.time(), 0, c);
      } catch (const PhysicsFault &e) {
        refuse_initial_state(c, e);
      }
    }();
    sum.warnings = questionable_inputs(c, initial);
    for (const auto &w : sum.warnings)
      (opt.log ? *opt.log : std::cerr) << "warning: " << w << std::endl;
  }
  const double dt = c.time.dt;
  // check_step_count bounds t_end / dt; an interval longer than the run is the run's length.
  const std::int64_t n_end = std::llround(c.time.t_end / dt);
  const auto every = [&](double interval) {
    return std::max<std::int64_t>(
        1, std::llround(
               std::min(interval / dt, static_cast<double>(std::max<std::int64_t>(n_end, 1)))));
  };
  const std::int64_t snap_every = every(c.output.snapshot_every);
  const std::int64_t diag_every = every(c.output.diagnostics_every);
  const fs::path checkpoint_file = dir / io::kCheckpointName;

  // Totals of the earlier runs that this one continues, and where they stopped.
  IntegratorStats earlier_stats;
  double earlier_wall = 0.0;
  std::int64_t earlier_builds = 0, earlier_builds_grown = 0;
  std::int64_t step = 0; // the last output step done
  std::int64_t diagnostics_rows = 0;
  // The digest of each snapshot written, for the checkpoint (none for a run continued from a
  // checkpoint that has none).
  std::optional<std::vector<std::string>> snapshot_sha256 = std::vector<std::string>{};
  if (restart) {
    const io::Checkpoint &ck = restart->checkpoint;
    // The health check's references (E0, energy scale, pair floor) come from the first checked
    // state: the initial one, rebuilt here exactly as the first run checked it.
    const Snapshot initial = make_snapshot(rhs, integ.state(), integ.time(), 0, c);
    health.check(initial, gradient_energy(rhs, c.model));
    try {
      integ.restore(ck.integrator);
    } catch (const std::invalid_argument &e) {
      throw CaseError("checkpoint '" + restart->file.string() + "': " + e.what());
    }
    earlier_stats = ck.stats;
    earlier_wall = ck.wall_seconds;
    earlier_builds = ck.neighbor_list_builds;
    earlier_builds_grown = ck.neighbor_list_builds_grown;
    sum.snapshots = ck.snapshots;
    sum.restarts = ck.restarts + 1;
    diagnostics_rows = ck.diagnostics_rows;
    snapshot_sha256 = ck.snapshot_sha256;
    if (ck.snapshots > 0)
      sum.last_snapshot = dir / io::snapshot_file_name(ck.snapshots - 1);
    // The last output step at or before the integrator's time on this run's cadence (the
    // checkpoint's own when the cadence is unchanged).
    const auto done = static_cast<std::int64_t>(std::floor(integ.time() / dt * (1.0 + 1e-12)));
    step = std::max(ck.output_step, done / diag_every * diag_every);
  }
  sum.folder_lock = prepare_folder();
  io::DiagnosticsCsv diagnostics(dir, restart ? io::DiagnosticsCsv::Mode::Append
                                              : io::DiagnosticsCsv::Mode::Truncate);
  EquilibriumRecorder equilibrium(c, dir, restart ? integ.time() : -1.0);
  bool equilibrated = false; // the criterion met (and equilibrium.stop): end the run here
  const std::int64_t first_step = step;

  auto fill_summary = [&] {
    sum.integrator = integ.name();
    sum.t_end = integ.time();
    sum.wall_seconds = earlier_wall + elapsed();
    sum.stats = combine(earlier_stats, integ.stats());
    sum.neighbor_list_builds = earlier_builds + rhs.neighbor_list_builds().total;
    sum.neighbor_list_builds_grown = earlier_builds_grown + rhs.neighbor_list_builds().grown;
  };
  auto write_run_stats = [&](nlohmann::json j) {
    io::write_text_atomically(dir / "run_stats.json", j.dump(2) + "\n");
  };

  auto write_checkpoint = [&](bool interrupted) {
    fill_summary();
    io::Checkpoint ck;
    ck.case_toml = to_toml(c);
    ck.output_step = step;
    ck.snapshots = sum.snapshots;
    ck.diagnostics_rows = diagnostics_rows;
    ck.restarts = sum.restarts;
    ck.interrupted = interrupted;
    ck.wall_seconds = sum.wall_seconds;
    ck.stats = sum.stats;
    ck.neighbor_list_builds = sum.neighbor_list_builds;
    ck.neighbor_list_builds_grown = sum.neighbor_list_builds_grown;
    ck.integrator = integ.checkpoint();
    ck.snapshot_sha256 = snapshot_sha256;
    io::write_checkpoint(checkpoint_file, ck);
    sum.checkpoint = checkpoint_file;
  };

  // The state at the previous healthy output, kept in memory for the failure report.
  Snapshot last_good;
  bool have_good = false;

  // Writes last_good.h5part and failed.h5part, the run statistics, and throws.
  auto stop = [&](const Snapshot &bad, const std::string &reason) {
    const fs::path good_file = dir / kLastGoodSnapshotName;
    const fs::path bad_file = dir / kFailedSnapshotName;
    std::ostringstream msg;
    msg << reason << "; ";
    if (have_good) {
      io::write_h5part(good_file, last_good, sum.snapshots);
      msg << "last good snapshot: " << good_file.string() << " (t = " << last_good.time << ")";
    } else {
      msg << "no healthy output before it";
    }
    io::write_h5part(bad_file, bad, sum.snapshots);
    msg << "; failing state: " << bad_file.string();
    fill_summary();
    sum.t_end = bad.time;
    auto j = to_json(sum);
    j["stopped"] = msg.str();
    write_run_stats(j);
    if (opt.log)
      *opt.log << "run stopped: " << msg.str() << std::endl;
    throw PhysicsFault(msg.str());
  };

  // The snapshot of the integrator's current state; a state the RHS refuses gives the raw state
  // and the refusal.
  auto current = [&](std::int64_t at_step, std::string *fault) {
    try {
      return make_snapshot(rhs, integ.state(), integ.time(), at_step, c);
    } catch (const PhysicsFault &e) {
      std::ostringstream m;
      m << "t = " << integ.time() << ": " << e.what();
      *fault = m.str();
      return raw_snapshot(rhs, integ.state(), integ.time(), at_step, c);
    }
  };

  auto append_row = [&](const io::DiagnosticsRow &row) {
    diagnostics.append(row);
    ++diagnostics_rows;
  };

  auto write_outputs = [&](bool snapshot) {
    std::string fault;
    Snapshot snap = current(step, &fault);
    const auto row = io::compute_diagnostics(snap);
    append_row(row);
    if (!fault.empty())
      stop(snap, fault);
    const HealthReport report = health.check(snap, row, gradient_energy(rhs, c.model));
    if (!report.ok)
      stop(snap, report.describe());
    if (equilibrium.observe(snap, row.E_kinetic, row.T_mean)) {
      equilibrated = true;
      snapshot = true; // the state the run ends with is always a snapshot
    }
    if (snapshot) {
      const fs::path file = dir / io::snapshot_file_name(sum.snapshots);
      const std::string digest = io::write_h5part(file, snap, sum.snapshots);
      if (snapshot_sha256)
        snapshot_sha256->push_back(digest);
      if (c.output.splash)
        io::write_splash_ascii(fs::path(file).replace_extension(".ascii"), snap);
      sum.last_snapshot = file;
      ++sum.snapshots;
      write_checkpoint(false);
    }
    last_good = std::move(snap);
    have_good = true;
  };

  // An integrator failure is reported like a failed check, on the state the integrator holds.
  auto integrator_failed = [&](const std::exception &e) {
    const auto at_step = static_cast<std::int64_t>(std::llround(integ.time() / dt));
    std::string fault;
    Snapshot snap = current(at_step, &fault);
    append_row(io::compute_diagnostics(snap));
    std::ostringstream m;
    m << "t = " << integ.time() << ": integrator " << integ.name() << " failed: " << e.what();
    stop(snap, m.str());
  };

  auto report_progress = [&, last_report = start](bool force) mutable {
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_report).count();
    if (!opt.log || (since < opt.progress_interval_seconds && !force))
      return;
    const double wall = std::chrono::duration<double>(now - start).count();
    const double rate = static_cast<double>(step - first_step) / std::max(wall, 1e-9);
    // Formatted apart, so that the caller's stream keeps its own precision and flags.
    std::ostringstream line;
    line << "t = " << std::fixed << std::setprecision(3) << integ.time() << " / " << c.time.t_end
         << "  (" << std::setprecision(1)
         << 100.0 * static_cast<double>(step) / static_cast<double>(n_end) << "%)  "
         << std::setprecision(0) << rate << " steps/s  elapsed " << format_duration(wall)
         << "  ETA " << format_duration(static_cast<double>(n_end - step) / rate);
    *opt.log << line.str() << std::endl;
    last_report = now;
  };

  // The one place that decides whether the run goes on (a new stop criterion goes here, its
  // handling after the loop).
  enum class Stop { no, t_end, in_equilibrium, interrupted };
  const auto stop_reason = [&] {
    if (interrupt_requested())
      return Stop::interrupted;
    if (equilibrated)
      return Stop::in_equilibrium;
    if (step >= n_end)
      return Stop::t_end;
    return Stop::no;
  };

  if (!restart)
    write_outputs(true);
  Stop why;
  while ((why = stop_reason()) == Stop::no) {
    const std::int64_t next = std::min({n_end, (step / diag_every + 1) * diag_every});
    const double t_next = static_cast<double>(next) * dt;
    try {
      integ.advance(t_next);
    } catch (const PhysicsFault &e) {
      integrator_failed(e);
    } catch (const SundialsError &e) {
      integrator_failed(e);
    }
    if (integ.time() < t_next)
      continue; // a stop request ended advance() between two steps
    step = next;
    write_outputs(step % snap_every == 0 || step == n_end);
    report_progress(step == n_end);
  }

  if (why == Stop::interrupted) {
    write_checkpoint(true);
    sum.interrupted = true;
    write_run_stats(to_json(sum));
    if (opt.log)
      *opt.log << "stop requested: checkpoint written at t = " << integ.time() << std::endl;
    throw RunInterrupted(sum, interrupt_signal());
  }
  fill_summary();
  auto stats = to_json(sum);
  // Check 5's balance over the checks of this invocation (health.hpp).
  stats["energy_balance"] = {
      {"max_drift", health.max_energy_drift()},
      {"max_drift_without_gradient_energy", health.max_energy_drift_without_gradient_energy()},
      {"limit", health.limits().energy_drift},
      {"checked", health.limits().enabled && health.limits().check_energy}};
  stats["momentum_balance"] = {{"max_drift", health.max_momentum_drift()},
                               {"limit", health.limits().momentum_drift}};
  // Check 4 over the same checks: the close pairs the run went on past (health.pair_dwell).
  const double closest = health.closest_pair_distance();
  stats["pair_check"] = {
      {"floor", health.pair_floor_distance()},
      {"dwell", health.limits().pair_dwell},
      {"episodes", health.pair_episodes()},
      {"longest_episode", health.longest_pair_episode()},
      {"closest", std::isnan(closest) ? nlohmann::json(nullptr) : nlohmann::json(closest)}};
  if (equilibrium.enabled()) {
    stats["equilibrium"] = equilibrium.json();
    // With equilibrium.stop = false the run goes on after the criterion was met: what the log
    // says comes from the record, not from whether this run stopped there.
    const nlohmann::json &eq = stats["equilibrium"];
    if (opt.log) {
      if (eq["reached"].get<bool>())
        *opt.log << "equilibrium reached at t = " << eq["t_reached"].get<double>()
                 << (equilibrated ? std::string()
                                  : "; the run went on to t = " + std::to_string(integ.time()))
                 << std::endl;
      else
        *opt.log << "equilibrium not reached by t = " << integ.time()
                 << " (unmet: " << eq["unmet_at_last_sample"].get<std::string>() << ")"
                 << std::endl;
    }
  }
  write_run_stats(stats);
  return sum;
}

// The checkpoint continues the run whose case is `<dir>/case.toml`: the same trajectory keys
// (those a restart may not override) and so the same particle count. A checkpoint copied in from
// another run would otherwise continue that run here, mixing its snapshots with this folder's.
void check_checkpoint_belongs_to_folder(const Restart &r, const fs::path &dir) {
  const fs::path case_file = dir / "case.toml";
  const std::string refused = "cannot continue the run: the checkpoint '" + r.file.string() + "' ";
  std::ifstream in(case_file, std::ios::binary);
  if (!in)
    throw CaseError(refused + "is not known to belong to folder '" + dir.string() + "': '" +
                    case_file.string() + "' cannot be read; nothing was written");
  std::ostringstream text;
  text << in.rdbuf();
  Case folder;
  try {
    folder = parse_case(text.str(), case_file.string());
  } catch (const CaseError &e) {
    throw CaseError(refused + "cannot be checked against '" + case_file.string() +
                    "': " + e.what() + "; nothing was written");
  }
  const std::string differs =
      trajectory_differences(r.c.echo, folder.echo, "checkpoint", "case.toml");
  const std::int64_t n_folder = static_cast<std::int64_t>(folder.lattice.nx) * folder.lattice.ny;
  const auto n_checkpoint =
      static_cast<std::int64_t>(r.checkpoint.integrator.y.size()) / (r.c.model.energy ? 5 : 4);
  if (differs.empty() && n_folder == n_checkpoint)
    return;
  throw CaseError(
      refused + "does not belong to the run in '" + dir.string() + "': particles: checkpoint " +
      std::to_string(n_checkpoint) + ", case.toml " + std::to_string(n_folder) +
      (differs.empty() ? ""
                       : "; its case differs from '" + case_file.string() + "' in " + differs) +
      "; nothing was written");
}

// The snapshots before the checkpoint are the ones this run wrote: a folder that mixes in
// another run's snapshots (copied over, or left by a run whose checkpoint was replaced) would be
// continued as one series. A snapshot that is missing is only reported: deleting old snapshots
// to save space leaves the rest of the series intact. Returns the warning ("" when none).
std::string check_earlier_snapshots(const Restart &r, const fs::path &dir) {
  if (!r.checkpoint.snapshot_sha256)
    return ""; // a version-2 checkpoint recorded none
  const auto &digests = *r.checkpoint.snapshot_sha256;
  std::vector<std::string> missing;
  for (std::size_t k = 0; k < digests.size(); ++k) {
    const fs::path file = dir / io::snapshot_file_name(static_cast<std::int64_t>(k));
    std::error_code ec;
    if (!fs::exists(file, ec)) {
      missing.push_back(file.filename().string());
      continue;
    }
    if (io::file_sha256(file) != digests[k])
      throw CaseError("cannot continue the run: '" + file.string() +
                      "' is not the snapshot this run wrote (its SHA-256 differs from the one "
                      "the checkpoint '" +
                      r.file.string() +
                      "' recorded), so the folder holds another run's snapshots; nothing was "
                      "written. Start the run anew in an empty folder");
  }
  if (missing.empty())
    return "";
  return std::to_string(missing.size()) + " of the " + std::to_string(digests.size()) +
         " snapshots before the checkpoint are missing (" + missing.front() +
         (missing.size() > 1 ? " ... " + missing.back() : "") +
         "): the continued series has a gap there";
}

// Data rows of `<dir>/diagnostics.csv`, after checking its header.
std::vector<std::string> diagnostics_rows(const fs::path &file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw CaseError("cannot continue the run: '" + file.string() + "' cannot be read");
  std::string line;
  std::getline(in, line);
  if (line != io::diagnostics_csv_header())
    throw CaseError("cannot continue the run: '" + file.string() +
                    "' does not start with the diagnostics header");
  std::vector<std::string> rows;
  while (std::getline(in, line))
    if (!line.empty())
      rows.push_back(line);
  return rows;
}

} // namespace

namespace {

// prepare_output_folder under the folder's lock; with force, the earlier run's files go (only
// those: output_folder.hpp), so that nothing of it is mixed into this one.
std::shared_ptr<const FolderLock> claim_output_folder(const fs::path &dir, bool force) {
  refuse_if_locked(dir); // before the checks of prepare_output_folder, which the holder's run
                         // would fail: the refusal names the holder
  prepare_output_folder(dir, force);
  auto lock = std::make_shared<const FolderLock>(dir);
  if (force)
    remove_run_outputs(dir);
  else if (!folder_is_empty(dir)) // another run wrote here between the check and the lock
    throw CaseError("output folder '" + dir.string() +
                    "' is no longer empty (another run wrote into it); nothing was written");
  return lock;
}

} // namespace

RunSummary run_case(const Case &c, const RunOptions &opt) {
  check_run_limits(c);
  return execute(c, opt, nullptr, [&] {
    auto lock = claim_output_folder(opt.out_dir, opt.force);
    io::write_text_atomically(opt.out_dir / "case.toml", to_toml(c));
    return lock;
  });
}

bool restart_may_override(const std::string &key) {
  return key == "time.t_end" || key.rfind("output.", 0) == 0 || key.rfind("equilibrium.", 0) == 0 ||
         key.rfind("health.", 0) == 0;
}

std::string trajectory_differences(const std::map<std::string, std::string> &first,
                                   const std::map<std::string, std::string> &second,
                                   const std::string &first_label,
                                   const std::string &second_label) {
  std::map<std::string, std::pair<std::string, std::string>> keys;
  for (const auto &[key, value] : first)
    keys[key] = {value, "(absent)"};
  for (const auto &[key, value] : second)
    keys.try_emplace(key, "(absent)", "").first->second.second = value;
  std::string differs;
  for (const auto &[key, values] : keys)
    if (!restart_may_override(key) && values.first != values.second)
      differs += (differs.empty() ? "" : ", ") + key + " (" + first_label + " " + values.first +
                 ", " + second_label + " " + values.second + ")";
  return differs;
}

Restart load_restart(const fs::path &checkpoint_file, const std::vector<std::string> &overrides) {
  Restart r;
  std::error_code ec;
  r.file = fs::is_directory(checkpoint_file, ec) ? checkpoint_file / io::kCheckpointName
                                                 : checkpoint_file;
  try {
    r.checkpoint = io::read_checkpoint(r.file);
  } catch (const std::runtime_error &e) {
    throw CaseError(std::string(e.what()) + "; nothing was written");
  }
  for (const auto &o : overrides) {
    const std::string key = o.substr(0, o.find('='));
    if (!restart_may_override(key))
      throw CaseError(
          "--set '" + o + "': a restart may change only time.t_end, output.*, equilibrium.* and " +
          "health.* keys; '" + key + "' belongs to the checkpointed trajectory (start a new " +
          "run to change it)");
  }
  r.c = parse_case(r.checkpoint.case_toml, r.file.string() + " (case_toml)", overrides);
  check_run_limits(r.c);
  const double t = r.checkpoint.integrator.t;
  const double t_last =
      static_cast<double>(std::llround(r.c.time.t_end / r.c.time.dt)) * r.c.time.dt;
  if (!(t_last > t)) {
    std::ostringstream m;
    m << r.file.string() << ": time.t_end = " << r.c.echo["time.t_end"]
      << " is not after the checkpoint's t = " << t
      << "; continue with --set time.t_end=<a later time>";
    throw CaseError(m.str());
  }
  return r;
}

RunSummary resume_case(const Restart &r, const RunOptions &options) {
  const fs::path dir = r.file.has_parent_path() ? r.file.parent_path() : fs::path(".");
  const auto lock = std::make_shared<const FolderLock>(dir);
  check_checkpoint_belongs_to_folder(r, dir);
  const std::string gap = check_earlier_snapshots(r, dir);
  const fs::path csv = dir / "diagnostics.csv";
  const std::int64_t keep = r.checkpoint.diagnostics_rows;
  std::vector<std::string> rows = diagnostics_rows(csv);
  if (static_cast<std::int64_t>(rows.size()) < keep)
    throw CaseError("cannot continue the run: '" + csv.string() + "' has " +
                    std::to_string(rows.size()) + " rows, the checkpoint '" + r.file.string() +
                    "' was written after " + std::to_string(keep));

  RunOptions opt = options;
  opt.out_dir = dir;
  // What the continued run replaces: rows, snapshots and failure files after the checkpoint.
  const auto prepare_folder = [&] {
    if (opt.log)
      *opt.log << "continuing from " << r.file.string() << " at t = " << r.checkpoint.integrator.t
               << " (next snapshot " << r.checkpoint.snapshots << ", restart "
               << r.checkpoint.restarts + 1 << ")" << std::endl;
    if (!gap.empty())
      (opt.log ? *opt.log : std::cerr) << "warning: " << gap << std::endl;
    rows.resize(static_cast<std::size_t>(keep));
    std::string text = io::diagnostics_csv_header() + "\n";
    for (const auto &row : rows)
      text += row + "\n";
    io::write_text_atomically(csv, text);
    bool removed = false;
    for (const auto &snap : io::list_snapshots(dir)) {
      std::int64_t index = 0;
      const std::string name = snap.stem().string(); // snap_<digits>
      std::from_chars(name.data() + 5, name.data() + name.size(), index);
      if (index >= r.checkpoint.snapshots) {
        std::error_code ec;
        fs::remove(snap, ec);
        fs::remove(fs::path(snap).replace_extension(".ascii"), ec);
        fs::remove(io::snapshot_checksum_path(snap), ec);
        removed = true;
      }
    }
    if (removed)
      io::refresh_snapshot_series(dir);
    for (const char *name : {kLastGoodSnapshotName, kFailedSnapshotName}) {
      std::error_code ec;
      fs::remove(dir / name, ec);
    }
    io::write_text_atomically(dir / "case.toml", to_toml(r.c));
    return lock;
  };
  return execute(r.c, opt, &r, prepare_folder);
}

nlohmann::json to_json(const RunSummary &s) {
  const auto &st = s.stats;
  return {{"integrator", s.integrator},
          {"t_end", s.t_end},
          {"steps", st.steps},
          {"rhs_evaluations", st.rhs_evaluations},
          {"rejected_steps", st.rejected_steps},
          {"convergence_failures", st.convergence_failures},
          {"dt_min", st.dt_min},
          {"dt_mean", st.dt_mean},
          {"dt_max", st.dt_max},
          {"wall_seconds", s.wall_seconds},
          {"integrator_wall_seconds", st.wall_seconds},
          {"rhs_wall_seconds", st.rhs_wall_seconds},
          {"rhs_share", st.wall_seconds > 0 ? st.rhs_wall_seconds / st.wall_seconds : 0.0},
          {"neighbor_list_builds", s.neighbor_list_builds},
          {"neighbor_list_builds_grown", s.neighbor_list_builds_grown},
          {"snapshots", s.snapshots},
          {"last_snapshot", s.last_snapshot.string()},
          {"checkpoint", s.checkpoint.string()},
          {"restarts", s.restarts},
          {"interrupted", s.interrupted},
          {"warnings", s.warnings}};
}

} // namespace vdw
