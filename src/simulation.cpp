#include "vdwsph/simulation.hpp"

#include "vdwsph/health.hpp"
#include "vdwsph/initial_conditions.hpp"
#include "vdwsph/integrators/sundials_integrators.hpp"
#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/io/diagnostics_csv.hpp"
#include "vdwsph/io/h5part.hpp"
#include "vdwsph/io/splash_ascii.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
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

Scene build_scene(const Case &c) {
  auto init = square_lattice(c);
  Scene s;
  s.rhs = std::make_unique<SphRhs>(c.model, init.mass);
  s.rhs->set_uniform_temperature(init.y.data(), c.T0);
  s.integrator = make_integrator(c.time, *s.rhs, init.y, 0.0);
  return s;
}

void prepare_output_folder(const fs::path &dir, bool force) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir))
      throw CaseError("output folder '" + dir.string() + "' exists and is not a folder");
    if (!fs::is_empty(dir) && !force)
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


RunSummary run_case(const Case &c, const RunOptions &opt) {
  using Clock = std::chrono::steady_clock;
  prepare_output_folder(opt.out_dir, opt.force);
  io::write_text_atomically(opt.out_dir / "case.toml", to_toml(c));

  Scene scene = build_scene(c);
  auto &integ = *scene.integrator;
  auto &rhs = *scene.rhs;
  io::DiagnosticsCsv diagnostics(opt.out_dir);
  HealthCheck health(opt.health, c.model.eos, c.lattice.spacing);

  RunSummary sum;
  const double dt = c.time.dt;
  const auto every = [&](double interval) {
    return std::max<std::int64_t>(1, std::llround(interval / dt));
  };
  const std::int64_t n_end = std::llround(c.time.t_end / dt);
  const std::int64_t snap_every = every(c.output.snapshot_every);
  const std::int64_t diag_every = every(c.output.diagnostics_every);
  const auto start = Clock::now();

  // The state at the previous healthy output, kept in memory for the failure report.
  Snapshot last_good;
  bool have_good = false;

  // Writes last_good.h5part and failed.h5part, the run statistics, and throws.
  auto stop = [&](const Snapshot &bad, const std::string &reason) {
    const fs::path good_file = opt.out_dir / kLastGoodSnapshotName;
    const fs::path bad_file = opt.out_dir / kFailedSnapshotName;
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
    sum.integrator = integ.name();
    sum.t_end = bad.time;
    sum.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    sum.stats = integ.stats();
    auto j = to_json(sum);
    j["stopped"] = msg.str();
    io::write_text_atomically(opt.out_dir / "run_stats.json", j.dump(2) + "\n");
    if (opt.log)
      *opt.log << "run stopped: " << msg.str() << std::endl;
    throw PhysicsFault(msg.str());
  };

  // The snapshot of the integrator's current state; a state the RHS refuses gives the raw state
  // and the refusal.
  auto current = [&](std::int64_t step, std::string *fault) {
    try {
      return make_snapshot(rhs, integ.state(), integ.time(), step, c);
    } catch (const PhysicsFault &e) {
      std::ostringstream m;
      m << "t = " << integ.time() << ": " << e.what();
      *fault = m.str();
      return raw_snapshot(rhs, integ.state(), integ.time(), step, c);
    }
  };

  auto write_outputs = [&](std::int64_t step, bool snapshot) {
    std::string fault;
    Snapshot snap = current(step, &fault);
    const auto row = io::compute_diagnostics(snap);
    diagnostics.append(row);
    if (!fault.empty())
      stop(snap, fault);
    const HealthReport report = health.check(snap, row);
    if (!report.ok)
      stop(snap, report.describe());
    if (snapshot) {
      const fs::path file = opt.out_dir / io::snapshot_file_name(sum.snapshots);
      io::write_h5part(file, snap, sum.snapshots);
      if (c.output.splash)
        io::write_splash_ascii(fs::path(file).replace_extension(".ascii"), snap);
      sum.last_snapshot = file;
      ++sum.snapshots;
    }
    last_good = std::move(snap);
    have_good = true;
  };

  // An integrator failure is reported like a failed check, on the state the integrator holds.
  auto integrator_failed = [&](const std::exception &e) {
    const auto step = static_cast<std::int64_t>(std::llround(integ.time() / dt));
    std::string fault;
    Snapshot snap = current(step, &fault);
    diagnostics.append(io::compute_diagnostics(snap));
    std::ostringstream m;
    m << "t = " << integ.time() << ": integrator " << integ.name() << " failed: " << e.what();
    stop(snap, m.str());
  };

  auto last_report = start;
  std::int64_t step = 0;
  write_outputs(0, true);
  while (step < n_end) {
    const std::int64_t next = std::min({n_end, (step / diag_every + 1) * diag_every});
    try {
      integ.advance(static_cast<double>(next) * dt);
    } catch (const PhysicsFault &e) {
      integrator_failed(e);
    } catch (const SundialsError &e) {
      integrator_failed(e);
    }
    step = next;
    write_outputs(step, step % snap_every == 0 || step == n_end);
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_report).count();
    if (opt.log && (since >= opt.progress_interval_seconds || step == n_end)) {
      const double wall = std::chrono::duration<double>(now - start).count();
      const double rate = static_cast<double>(step) / std::max(wall, 1e-9);
      // Formatted apart, so that the caller's stream keeps its own precision and flags.
      std::ostringstream line;
      line << "t = " << std::fixed << std::setprecision(3) << integ.time() << " / "
           << c.time.t_end << "  (" << std::setprecision(1)
           << 100.0 * static_cast<double>(step) / static_cast<double>(n_end) << "%)  "
           << std::setprecision(0) << rate << " steps/s  elapsed " << format_duration(wall)
           << "  ETA " << format_duration(static_cast<double>(n_end - step) / rate);
      *opt.log << line.str() << std::endl;
      last_report = now;
    }
  }
  sum.integrator = integ.name();
  sum.t_end = integ.time();
  sum.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  sum.stats = integ.stats();
  io::write_text_atomically(opt.out_dir / "run_stats.json", to_json(sum).dump(2) + "\n");
  return sum;
}

nlohmann::json to_json(const RunSummary &s) {
  const auto &st = s.stats;
  return {{"integrator", s.integrator},
          {"t_end", s.t_end},
          {"steps", st.steps},
          {"rhs_evaluations", st.rhs_evaluations},
          {"rejected_steps", st.rejected_steps},
          {"dt_min", st.dt_min},
          {"dt_mean", st.dt_mean},
          {"dt_max", st.dt_max},
          {"wall_seconds", s.wall_seconds},
          {"integrator_wall_seconds", st.wall_seconds},
          {"rhs_wall_seconds", st.rhs_wall_seconds},
          {"rhs_share", st.wall_seconds > 0 ? st.rhs_wall_seconds / st.wall_seconds : 0.0},
          {"snapshots", s.snapshots},
          {"last_snapshot", s.last_snapshot.string()}};
}

} // namespace vdw
