// Integrator studies (issue: SUNDIALS integrators beside Verlet-PC). Each writes a CSV table, a
// PNG figure (gnuplot) and a JSON summary into options.out_dir, and prints a short table.
//   convergence     observed order of Verlet-PC and each ERK table in fixed-step mode
//   work-precision  error against RHS evaluations and wall time for every integrator
//   stability       largest stable fixed step of each integrator on the hard cases
//   resolution      one drop at several lattice spacings against its finite-drop theory
#pragma once

#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vdw {

struct StudyOptions {
  std::filesystem::path case_file; // the drop the study runs (required)
  std::vector<std::string> sets;   // --set overrides applied to it
  std::filesystem::path out_dir;   // created; refused when it exists and is not empty
  bool quick = false;              // a reduced version for tests and CI
  std::ostream *log = nullptr;
};

void convergence_study(const StudyOptions &options);
void work_precision_study(const StudyOptions &options);
// Part (b)'s winners recomputed from DIR/work_precision_b.csv of a finished full study; writes
// DIR/winners_b.json and returns it.
nlohmann::json work_precision_reanalyze(const std::filesystem::path &dir, std::ostream *log);
void stability_study(const StudyOptions &options);

// The resolution study of one drop (docs/resolution_study.md): the same physical drop (box,
// total mass, initial square, H0, K, ADKE's k and epsilon) at lattices nx = levels, each run to
// equilibrium through the sweep runner (resumable: finished levels are skipped), analyzed with the
// finite-drop theory of that drop, tabulated with the observed order and limit of each deviation.
// converging: fixed cohesive range, ADKE reference m0/dx0^2, h <= H0 (adke.lambda_max = H0/h0),
// the pairwise heat conduction (each of these unless --set gives the key); local_h: converging's
// keys with h tied to the local spacing (ADKE's epsilon 0.5, pilot sum over H0), a 1 % lattice
// jitter, a close-pair dwell of 10 and a liquid temperature stationary to 5e-4 over the window;
// paper: the paper's ADKE and conduction. Writes resolution.{toml,md,json,dat,gp,png} and runs/
// into out_dir.
enum class ResolutionMode { converging, local_h, paper };
const char *resolution_mode_name(ResolutionMode mode);
struct ResolutionStudyOptions {
  std::filesystem::path case_file, out_dir;
  std::filesystem::path executable; // the vdwsph binary that runs each level
  std::vector<std::string> sets;
  std::vector<int> levels{30, 40, 60};
  ResolutionMode mode = ResolutionMode::converging;
  bool report_only = false; // tabulate the levels that exist, run nothing
  std::ostream *log = nullptr;
};
// Throws CaseError (before anything is written) for a case that does not load, a non-square
// lattice, bad levels or level folders of another case. The JSON's failed_levels counts the
// levels whose run failed in this call.
nlohmann::json resolution_study(const ResolutionStudyOptions &options);

} // namespace vdw
