// Restart files: everything `vdwsph run --restart` needs to continue a run, in one HDF5 file
// `<out_dir>/checkpoint.h5` (HDF5 C API), replaced atomically (atomic_file.hpp) at every snapshot
// and when a run is interrupted.
//
// Layout (format "vdwsph-checkpoint", version 3; docs/robustness.md "Checkpoints and restart"):
//   root attributes  format (string), format_version, vdwsph_version (string), content_sha256
//                    (string: SHA-256 of everything below, in hex; checkpoint.cpp content_digest)
//   case_toml        scalar string dataset: to_toml of the case the run used (all keys)
//   /run             attributes output_step, snapshots, diagnostics_rows, restarts, interrupted
//                    (int64), wall_seconds (double); dataset snapshot_sha256 (string: the
//                    SHA-256 of each snapshot the run wrote, snap_0 first, one per line)
//   /stats           IntegratorStats totals up to the checkpoint, earlier runs included
//   /integrator      attributes name (string), t, internal_t, next_dt (double), step_count
//                    (int64); datasets y and rates (double, 1-D; rates may be empty)
// y and rates are stored as IEEE float64 with a Fletcher-32 checksum, so a restart sees the state
// bit for bit or refuses a damaged file; content_sha256 covers the stored case and every counter
// too, so that a file changed after it was written (an edited kappa in case_toml, a state written
// back through HDF5, which recomputes Fletcher-32) is refused as well. Version 2 is version 3
// without snapshot_sha256; it is read, and written for a run continued from one.
#pragma once

#include "vdwsph/integrators/integrator.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace vdw::io {

inline constexpr const char *kCheckpointName = "checkpoint.h5";

struct Checkpoint {
  std::string case_toml;
  std::int64_t output_step = 0; // last output step done (a multiple of the diagnostics cadence)
  std::int64_t snapshots = 0;   // snapshots written; the next one is snap_<snapshots>
  std::int64_t diagnostics_rows = 0; // data rows of diagnostics.csv written
  std::int64_t restarts = 0;         // how often this run has been continued
  bool interrupted = false;          // written on a stop request (else at a snapshot)
  double wall_seconds = 0.0;         // of run_case, earlier runs included
  std::int64_t neighbor_list_builds = 0, neighbor_list_builds_grown = 0; // earlier runs included
  IntegratorStats stats;                                                 // earlier runs included
  IntegratorCheckpoint integrator;
  // SHA-256 (hex) of snap_0 .. snap_<snapshots - 1> as the run wrote them, so that a restart can
  // tell this run's snapshots from another's; none for a version-2 file.
  std::optional<std::vector<std::string>> snapshot_sha256;
};

// Writes `c` to `file` through `<file>.tmp` + rename. Throws std::runtime_error naming the file
// and the item that could not be written.
void write_checkpoint(const std::filesystem::path &file, const Checkpoint &c);

// Throws std::runtime_error naming the file and what is missing, malformed, damaged or changed
// (content_sha256 does not match), and for another format version.
Checkpoint read_checkpoint(const std::filesystem::path &file);

} // namespace vdw::io
