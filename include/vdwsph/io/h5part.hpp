// H5Part particle snapshots (HDF5 C API), laid out for ParaView's H5Part reader.
//
// One file per output, `snap_<6-digit index>.h5part`, holding one step group `Step#0`:
//   datasets (1-D, length N): x y z vx vy vz rho rho_long T p u h H mass (double), id (int64)
//   group attributes: TimeValue (double, = time), Step (int64, = output index)
//   root attributes:  box_length, time (double); step (int64, integrator step);
//                     vdwsph_version (string); one string attribute per Snapshot::case_echo entry
// z and vz are written as zeros so that the 2D run opens as points in 3D viewers.
//
// Why `Step#0` and not `Step#<index>`: the H5Part library inside ParaView counts the root objects
// whose names begin with "Step" and then opens them as `Step#0 ... Step#<n-1>`; a lone
// `Step#17` would not be found. Animation uses the series file `snapshots.h5part` in the same
// folder, rewritten after each snapshot, whose members `Step#0 ... Step#<n-1>` are HDF5 external
// links to `snap_*.h5part:/Step#0` in index order. docs/output_format.md has the details.
//
// All writes are atomic (`<name>.tmp` + rename, see atomic_file.hpp). Errors throw
// std::runtime_error naming the file and the dataset or attribute; bad arguments throw
// std::invalid_argument. HDF5's own error-stack printing is silenced during each call.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vdwsph/snapshot.hpp"

namespace vdw::io {

// "snap_000042.h5part" (at least 6 digits; index must be >= 0).
std::string snapshot_file_name(std::int64_t index);

// Name of the series file that ParaView opens to animate all snapshots of a folder.
inline constexpr const char *kSnapshotSeriesName = "snapshots.h5part";

// Writes `s` to `file` atomically. When the file name has the form `snap_<digits>.h5part`, the
// series file `snapshots.h5part` of that folder is then rebuilt from list_snapshots(folder).
// Throws std::invalid_argument when the arrays of `s` differ in length (names the field), when a
// case_echo key collides with a reserved root attribute or is empty, or when a key or value
// contains a NUL byte. Returns the file's SHA-256 (hex), as its checksum file holds it.
std::string write_h5part(const std::filesystem::path &file, const Snapshot &s, std::int64_t index);

// Reads back everything write_h5part stores, case_echo included (z, vz and id are checked for
// length but not returned). The file must hold exactly one group whose name begins "Step#".
Snapshot read_h5part(const std::filesystem::path &file);
// `file`.sha256: the SHA-256 of the snapshot's bytes, written with it by write_h5part and checked
// by read_h5part before HDF5 opens the file (a file without one is read unchecked).
std::filesystem::path snapshot_checksum_path(const std::filesystem::path &file);
// SHA-256 (hex) of a file's bytes; "" when it cannot be read.
std::string file_sha256(const std::filesystem::path &file);

// The `snap_<digits>.h5part` files in `dir`, sorted by their numeric index. Throws
// std::runtime_error when `dir` is not a readable folder.
std::vector<std::filesystem::path> list_snapshots(const std::filesystem::path &dir);
// Entries of `dir` named like snapshots that are not regular files (a folder, a FIFO, a dangling
// link): list_snapshots leaves them out, and a reader must say so rather than skip them silently.
std::vector<std::filesystem::path> list_irregular_snapshots(const std::filesystem::path &dir);

// Rebuilds `<dir>/snapshots.h5part` (external links `Step#k` -> k-th snapshot's `/Step#0`).
// Removes it when the folder holds no snapshot. Called by write_h5part; public for tools that
// delete or copy snapshots.
void refresh_snapshot_series(const std::filesystem::path &dir);

} // namespace vdw::io
