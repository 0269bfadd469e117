// Sweeps: a case template plus a parameter grid (a TOML sweep file) -> many runs, run
// concurrently as child `vdwsph run` processes (one per CPU of the affinity mask by default),
// each in its own folder, each skipped when its result already exists, and one results table at
// the end. On a cluster the scheduler runs the points one by one (--point) or in shards.
//
//   [sweep]
//   name = "fig1a"
//   template = "../default_drop.toml"   # relative to the sweep file
//   jobs = 0                            # concurrent runs; 0: from the CPU affinity
//   [set]                               # overrides of every run
//   "equilibrium.enabled" = true
//   [grid]                              # the cartesian product of these lists
//   "fluid.mass" = [0.4, 0.5, 0.7, 0.8, 1.0]
//   "fluid.T0" = [0.3, 0.5, 0.7, 0.9, 1.1]
//   [[runs]]                            # single extra points, each a table of overrides
//   "korteweg.K" = 1.0
//   "fluid.mass" = 0.8
//   "fluid.T0" = 0.5
//
// docs/sweeps.md has the format, the skip rules and the result columns.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace vdw {

struct SweepPoint {
  std::string name;                   // folder name, e.g. "mass_0.8-T0_0.5"
  std::vector<std::string> overrides; // "section.key=value", [set] first, then the point's own
  std::map<std::string, std::string> parameters; // the keys that vary (grid and run keys) -> value
  std::string case_toml; // to_toml of the case it generates (load_sweep validated it)
};

struct Sweep {
  std::filesystem::path file;
  std::string name;
  std::filesystem::path template_file;
  std::string template_text; // the template as read once by load_sweep
  int jobs = 0;
  std::vector<std::string> parameter_keys; // every key that varies, in column order
  std::vector<SweepPoint> points;
};

// Most points a sweep may have (grid product plus [[runs]]): each is validated before anything
// runs, and each becomes a folder and a child process.
inline constexpr std::size_t kMaxSweepPoints = 10000;

// Parses and validates the sweep file, and every case it generates (load_case with the point's
// overrides), so that bad input stops the sweep before any run starts. Throws CaseError naming
// the sweep file, the key and the value.
Sweep load_sweep(const std::filesystem::path &file);
// The same for a sweep file's text; `file` names it in messages and anchors a relative template.
Sweep parse_sweep(const std::string &text, const std::filesystem::path &file);

// A point of a sweep by its index (decimal digits: the position in Sweep::points, which is the
// grid product in the file's order, last key fastest, then the [[runs]] in order: it depends on
// the sweep file only) or by its folder name (names always hold a '_', so never read as an
// index). Throws CaseError naming `option`, the value and what is allowed.
std::size_t find_sweep_point(const Sweep &sweep, const std::string &index_or_name,
                             const std::string &option = "--point");

// "I/N" -> the indices k with k % N == I (round-robin, so that each shard gets points from all
// over the grid and shards of a grid whose cost grows along an axis take about equal time).
// N is at most the number of points (no empty shard). Throws CaseError naming `option`.
std::vector<std::size_t> sweep_shard(const Sweep &sweep, const std::string &shard,
                                     const std::string &option = "--shard");

// The points as `vdwsph sweep FILE --list` prints them: "INDEX<TAB>NAME" lines, or JSON.
void write_sweep_list(const Sweep &sweep, std::ostream &out, bool json);

// CPUs this process may run on (its affinity mask: 1 under `taskset -c 0`, the allocation under
// SLURM or cgroups), at least 1.
int affinity_cpus();

// Threads each run gets, and where the number comes from: OMP_NUM_THREADS when the caller set
// it (passed to the children as it is), else SLURM_CPUS_PER_TASK (validated: an integer in
// [1, 4096], else CaseError naming the variable), else 1. The arguments are the variables'
// values (nullptr: not set).
struct SweepThreads {
  int threads = 1;
  std::string source; // "OMP_NUM_THREADS", "SLURM_CPUS_PER_TASK" or "default"
};
SweepThreads sweep_threads(const char *omp_num_threads, const char *slurm_cpus_per_task);

struct SweepOptions {
  std::filesystem::path out_dir;    // default runs/<sweep.name>
  std::filesystem::path executable; // the vdwsph binary that runs each point
  int jobs = -1;                    // -1: the sweep file's value; 0: affinity CPUs / threads
  bool force = false;               // re-run points whose folder holds a different case
  bool dry_run = false;             // list what would run, run nothing
  // Indices of the points to run (--point, --shard). Set: only those are planned and run, and
  // nothing is written at the sweep level (no results.csv, results.json, report), so that
  // several invocations at once never write the same file; `--report-only` gathers them.
  std::optional<std::vector<std::size_t>> only;
  std::ostream *log = nullptr;
};

struct SweepSummary {
  int total = 0, skipped = 0, ran = 0, failed = 0, interrupted = 0;
  double wall_seconds = 0.0;
};

// Runs the points that have no result yet, then (unless options.only) writes <out>/results.csv
// and results.json. Throws CaseError before anything is written when a point's folder holds
// another case (without force) or SLURM_CPUS_PER_TASK is not a CPU count.
SweepSummary run_sweep(const Sweep &sweep, const SweepOptions &options);

// The results table of the points' folders as they are now (also what run_sweep writes).
nlohmann::json collect_sweep_results(const Sweep &sweep, const std::filesystem::path &out_dir);
void write_sweep_results(const Sweep &sweep, const std::filesystem::path &out_dir,
                         const nlohmann::json &results);
// The same table read back from a results.csv that write_sweep_results wrote (e.g. a committed
// copy), for a report without the point folders; `out_dir` is where their folders would be.
// Throws CaseError naming the file and line when it is not such a table.
nlohmann::json read_sweep_results_csv(const Sweep &sweep, const std::filesystem::path &csv_file,
                                      const std::filesystem::path &out_dir);

// The paper's Figs. 1-8 (PNG, <out>/figures/), report.md and report.json (fits, theory) from
// the results; returns the summary written to report.json.
nlohmann::json write_sweep_report(const Sweep &sweep, const std::filesystem::path &out_dir,
                                  const nlohmann::json &results, std::ostream *log);

// `vdwsph sweep FILE --theory`: each point's drop analyzed with its finite-drop theory, the
// deviations against the coexistence targets, and per temperature sequence (the points that
// differ only in fluid.T0) the Clausius-Clapeyron slope and dsigma/dT beside the same fits to the
// theory: <out>/coexistence.md, coexistence.json and coexistence.png. Returns the JSON.
nlohmann::json write_coexistence_report(const Sweep &sweep, const std::filesystem::path &out_dir,
                                        std::ostream *log);

// File name of the sweep's own record in each point folder.
inline constexpr const char *kSweepResultName = "sweep_result.json";
// A table made from point folders must be of the points' own cases: throws CaseError naming the
// folder, `what` (the command) and the remedy when a folder that holds a result (sweep_result.json)
// has snapshots but no case.toml, or a case.toml other than the one the sweep generates now (a
// folder copied from another sweep, or run with other [set] keys or another template).
void check_point_folders(const Sweep &sweep, const std::filesystem::path &out_dir,
                         const std::string &what);
// A sweep's -o is a folder of its own: throws CaseError when out_dir is one run's folder (it holds
// case.toml, run_stats.json or a run's lock at its top), where the points' folders and the table
// would mix with that run's files.
void check_not_a_run_folder(const std::filesystem::path &out_dir, const std::string &what);
// Whether out_dir holds the folder of at least one of the sweep's points.
bool holds_a_point_folder(const Sweep &sweep, const std::filesystem::path &out_dir);
// SHA-256 of the physical case (case.name and description left out) the sweep generates for
// point p: results.csv's case_sha256 column, which --results checks.
std::string point_case_digest(const Sweep &sweep, const SweepPoint &p);
// A run folder's text file (case.toml, a record) whole; empty when it cannot be read.
std::string read_folder_file(const std::filesystem::path &file);
// A run folder's JSON record (run_stats.json, a sweep record); null when missing or unreadable.
nlohmann::json read_json(const std::filesystem::path &file);
// Empty when `analysis` (analyze_path of `dir`) is of the run's last snapshot (run_stats.json's
// last_snapshot); else why not: the last one is damaged and an earlier one was analyzed, so the
// values are not those of the state the run's record (status, equilibrium) describes.
std::string stale_analysis_note(const std::filesystem::path &dir, const nlohmann::json &analysis);

} // namespace vdw
