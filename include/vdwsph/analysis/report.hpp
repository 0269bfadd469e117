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
};

// A folder means its last snapshot. Warnings (e.g. no gnuplot) go to `log` when given.
nlohmann::json analyze_path(const std::filesystem::path &dir_or_snapshot,
                            const ReportOptions &options, std::ostream *log);

} // namespace vdw
