// Running a scene: initial state -> integrator -> outputs (H5Part snapshots, SPLASH dumps,
// diagnostics time series) with a progress line. The command-line driver calls only this.
#pragma once

#include "vdwsph/case.hpp"
#include "vdwsph/health.hpp"
#include "vdwsph/integrators/integrator.hpp"
#include "vdwsph/snapshot.hpp"

#include <filesystem>
#include <iosfwd>
#include <memory>
#include <nlohmann/json.hpp>

namespace vdw {

struct RunOptions {
  std::filesystem::path out_dir;
  bool force = false;          // allow writing into a non-empty folder
  std::ostream *log = nullptr; // progress and messages (nullptr: silent)
  double progress_interval_seconds = 5.0;
  // Checked at every diagnostics row. On a failure (or an integrator failure) run_case writes
  // last_good.h5part (the previous healthy output) and failed.h5part into out_dir, appends the
  // failing diagnostics row and throws PhysicsFault (docs/stability.md has the message format).
  HealthLimits health;
};

struct RunSummary {
  std::string integrator;
  double t_end = 0.0;
  double wall_seconds = 0.0;
  IntegratorStats stats;
  std::filesystem::path last_snapshot;
  std::int64_t snapshots = 0;
};

// Derived fields of state y evaluated and packed for output.
Snapshot make_snapshot(SphRhs &rhs, std::span<const double> y, double t, std::int64_t step,
                       const Case &c);

// The scene's right-hand side, its initial state (temperature set) and its integrator.
struct Scene {
  std::unique_ptr<SphRhs> rhs;
  std::unique_ptr<TimeIntegrator> integrator;
};
Scene build_scene(const Case &c);

// Checks the output folder before anything runs (exists and non-empty without force: error;
// unwritable: error). Throws CaseError.
void prepare_output_folder(const std::filesystem::path &dir, bool force);

// File names of the two states written when a run goes unhealthy; io::list_snapshots ignores them
// (they do not match snap_<digits>.h5part), so analysis and the ParaView series skip them.
inline constexpr const char *kLastGoodSnapshotName = "last_good.h5part";
inline constexpr const char *kFailedSnapshotName = "failed.h5part";

// Throws PhysicsFault when the health check or the integrator fails (see RunOptions::health).
RunSummary run_case(const Case &c, const RunOptions &options);

// The statistics a numerical analyst expects, as JSON (also written to run_stats.json).
nlohmann::json to_json(const RunSummary &s);

} // namespace vdw
