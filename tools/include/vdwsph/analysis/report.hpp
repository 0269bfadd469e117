// Analysis of a run folder or a snapshot file, as `vdwsph analyze` and the end of `vdwsph run`
// do it: read the snapshot, analyze the drop against the exact vdW thermodynamics, write
// analysis.json, profiles.csv and the PNG plots next to it, and return the JSON.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>

namespace vdw {

struct ReportOptions {
  bool plots = true;
  std::filesystem::path out_dir; // empty: the folder of the snapshot
  // Solve the finite-drop theory of this drop (docs/finite_drop_theory.md) at its T_l and add
  // "finite_drop_theory" with the deviations from it: 0.1-1 s, tens of seconds where the
  // theory has no drop (the mass continuation runs to the fold).
  bool theory = false;
};

// A folder means its last snapshot. Warnings (e.g. no gnuplot) go to `log` when given.
nlohmann::json analyze_path(const std::filesystem::path &dir_or_snapshot,
                            const ReportOptions &options, std::ostream *log);

} // namespace vdw
