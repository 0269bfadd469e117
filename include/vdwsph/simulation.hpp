// Running a scene: initial state -> integrator -> outputs (H5Part snapshots, SPLASH dumps,
// diagnostics time series) with a progress line. The command-line driver calls only this.
#pragma once

#include "vdwsph/case.hpp"
#include "vdwsph/integrators/integrator.hpp"
#include "vdwsph/snapshot.hpp"

#include <filesystem>
#include <iosfwd>
#include <memory>
#include <nlohmann/json.hpp>

namespace vdw {

struct RunOptions {
  std::filesystem::path out_dir;
  bool force = false;                   // allow writing into a non-empty folder
  std::ostream* log = nullptr;          // progress and messages (nullptr: silent)
  double progress_interval_seconds = 5.0;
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
Snapshot make_snapshot(SphRhs& rhs, std::span<const double> y, double t, std::int64_t step,
                       const Case& c);

// The scene's right-hand side, its initial state (temperature set) and its integrator.
struct Scene {
  std::unique_ptr<SphRhs> rhs;
  std::unique_ptr<TimeIntegrator> integrator;
};
Scene build_scene(const Case& c);

// Checks the output folder before anything runs (exists and non-empty without force: error;
// unwritable: error). Throws CaseError.
void prepare_output_folder(const std::filesystem::path& dir, bool force);

RunSummary run_case(const Case& c, const RunOptions& options);

// The statistics a numerical analyst expects, as JSON (also written to run_stats.json).
nlohmann::json to_json(const RunSummary& s);

} // namespace vdw
