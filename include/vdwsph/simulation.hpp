// Running a scene: initial state -> integrator -> outputs (H5Part snapshots, SPLASH dumps,
// diagnostics time series, checkpoint) with a progress line. The command-line driver calls only
// this.
//
// Checkpoints and restart (docs/robustness.md): at every snapshot and on a stop request
// (interrupt.hpp; polled between integrator steps) run_case replaces `<out_dir>/checkpoint.h5`.
// resume_case continues from it in the same folder: diagnostics rows and snapshots after the
// checkpoint are replaced, statistics accumulate. A stopped run throws RunInterrupted after its
// checkpoint and run_stats.json ("interrupted": true) are written.
#pragma once

#include "vdwsph/case.hpp"
#include "vdwsph/integrators/integrator.hpp"
#include "vdwsph/io/checkpoint.hpp"
#include "vdwsph/snapshot.hpp"

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace vdw {

struct RunOptions {
  std::filesystem::path out_dir; // resume_case: ignored, it writes into the checkpoint's folder
  bool force = false;            // allow writing into a non-empty folder (run_case only)
  std::ostream *log = nullptr;   // progress and messages (nullptr: silent)
  double progress_interval_seconds = 5.0;
};

class FolderLock; // output_folder.hpp

struct RunSummary {
  std::string integrator;
  double t_end = 0.0;
  double wall_seconds = 0.0;
  IntegratorStats stats;
  std::filesystem::path last_snapshot;
  std::int64_t snapshots = 0;
  std::filesystem::path checkpoint; // the last one written (empty: none)
  std::int64_t restarts = 0;        // how often the run was continued from a checkpoint
  // Candidate-list builds since this process started, and of those the ones forced by adaptive
  // supports that grew past the list (the others: a particle moved half the skin).
  std::int64_t neighbor_list_builds = 0, neighbor_list_builds_grown = 0;
  bool interrupted = false;          // stopped on a stop request before t_end
  std::vector<std::string> warnings; // legal but questionable inputs (T0 >= T_c, dt above estimate)
  // The output folder's lock (run_case, resume_case), held while a copy of the summary lives, so
  // that what the caller writes there next (the analysis) is written under it.
  std::shared_ptr<const FolderLock> folder_lock;
};

// Thrown by run_case / resume_case when a stop request (interrupt.hpp) ended the run: the step in
// progress was finished, the checkpoint and run_stats.json written. what(): "interrupted at
// t = <t>; checkpoint: <file>".
class RunInterrupted : public std::runtime_error {
public:
  RunInterrupted(RunSummary summary, int signal);
  const RunSummary &summary() const { return summary_; }
  int signal() const { return signal_; } // SIGINT, SIGTERM, or what request_interrupt was given

private:
  RunSummary summary_;
  int signal_;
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
// What build_scene makes the integrator with, from the whole scene's right-hand side and initial
// state; unset (the default): make_integrator. The MPI driver (src/mpi/) sets one whose integrator
// steps the ranks' shares together, so that run_case and resume_case run unchanged on rank 0.
using IntegratorFactory = std::function<std::unique_ptr<TimeIntegrator>(
    const Case &, SphRhs &, std::span<const double> y0)>;
void set_integrator_factory(IntegratorFactory factory);

// Checks the output folder before anything runs (exists and non-empty without force: error;
// unwritable: error). Throws CaseError. run_case also takes the folder's lock (a second writer is
// refused, naming the first) and, with force, removes the earlier run's files
// (output_folder.hpp); resume_case takes the lock too.
void prepare_output_folder(const std::filesystem::path &dir, bool force);

// File names of the two states written when a run goes unhealthy; io::list_snapshots ignores them
// (they do not match snap_<digits>.h5part), so analysis and the ParaView series skip them.
inline constexpr const char *kLastGoodSnapshotName = "last_good.h5part";
inline constexpr const char *kFailedSnapshotName = "failed.h5part";

// Checks the state's health (Case::health) at every diagnostics row. On a failure (or an
// integrator failure) writes last_good.h5part (the previous healthy output) and failed.h5part
// into out_dir, appends the failing diagnostics row and throws PhysicsFault (docs/stability.md
// has the message format); throws RunInterrupted on a stop request.
RunSummary run_case(const Case &c, const RunOptions &options);

// A run to continue: its checkpoint and its case, re-read from the checkpoint with overrides.
struct Restart {
  std::filesystem::path file; // the checkpoint; the run continues in its folder
  io::Checkpoint checkpoint;
  Case c;
};

// The keys a restart may override: the horizon and the outputs, not the trajectory's physics or
// scheme (the checkpointed state belongs to them).
bool restart_may_override(const std::string &key);
// The keys, other than those restart_may_override accepts, in which two echoes of a case differ:
// "key (<first_label> value, <second_label> value), ..."; empty when both describe the same
// trajectory. A key one echo lacks reads "(absent)" there.
std::string trajectory_differences(const std::map<std::string, std::string> &first,
                                   const std::map<std::string, std::string> &second,
                                   const std::string &first_label, const std::string &second_label);

// Reads `checkpoint_file` (or `<folder>/checkpoint.h5` when given a folder) and its case with
// `overrides` ("section.key=value"; only keys restart_may_override accepts). Throws CaseError
// naming the file, the key and what is allowed: a missing or damaged checkpoint, another key, a
// time.t_end that is not after the checkpoint's time.
Restart load_restart(const std::filesystem::path &checkpoint_file,
                     const std::vector<std::string> &overrides = {});

// Continues `r` in its checkpoint's folder. Checks the folder first (diagnostics.csv holds the
// checkpoint's rows; CaseError otherwise, nothing changed), then drops the diagnostics rows and
// snapshots written after the checkpoint and runs on as run_case does; statistics, wall time and
// the snapshot numbering continue the checkpoint's. Same exceptions as run_case.
RunSummary resume_case(const Restart &r, const RunOptions &options);

// The statistics a numerical analyst expects, as JSON (also written to run_stats.json).
nlohmann::json to_json(const RunSummary &s);

} // namespace vdw
