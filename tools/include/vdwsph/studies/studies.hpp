// Integrator studies (issue: SUNDIALS integrators beside Verlet-PC). Each writes a CSV table, a
// PNG figure (gnuplot) and a JSON summary into options.out_dir, and prints a short table.
//   convergence     observed order of Verlet-PC and each ERK table in fixed-step mode
//   work-precision  error against RHS evaluations and wall time for every integrator
//   stability       largest stable fixed step of each integrator on the hard cases
#pragma once

#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vdw {

struct StudyOptions {
  std::filesystem::path case_file;   // the drop the study runs (required)
  std::vector<std::string> sets;     // --set overrides applied to it
  std::filesystem::path out_dir;     // created; refused when it exists and is not empty
  bool quick = false;                // a reduced version for tests and CI
  std::ostream* log = nullptr;
};

void convergence_study(const StudyOptions& options);
void work_precision_study(const StudyOptions& options);
// Part (b)'s winners recomputed from DIR/work_precision_b.csv of a finished full study; writes
// DIR/winners_b.json and returns it.
nlohmann::json work_precision_reanalyze(const std::filesystem::path& dir, std::ostream* log);
void stability_study(const StudyOptions& options);

} // namespace vdw
