// Sweeps: a case template plus a parameter grid (a TOML sweep file) -> many runs, run
// concurrently as child `vdwsph run` processes (one per core by default), each in its own folder,
// each skipped when its result already exists, and one results table at the end.
//
//   [sweep]
//   name = "fig1a"
//   template = "../default_drop.toml"   # relative to the sweep file
//   jobs = 0                            # concurrent runs; 0: one per core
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

struct SweepOptions {
  std::filesystem::path out_dir;    // default runs/<sweep.name>
  std::filesystem::path executable; // the vdwsph binary that runs each point
  int jobs = -1;                    // -1: the sweep file's value
  bool force = false;               // re-run points whose folder holds a different case
  bool dry_run = false;             // list what would run, run nothing
  std::ostream *log = nullptr;
};

struct SweepSummary {
  int total = 0, skipped = 0, ran = 0, failed = 0, interrupted = 0;
  double wall_seconds = 0.0;
};

// Runs the points that have no result yet, then writes <out>/results.csv and results.json.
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

// File name of the sweep's own record in each point folder.
inline constexpr const char *kSweepResultName = "sweep_result.json";

} // namespace vdw
