// A run's output folder: the lock that keeps a second writer out, and the set of files a run
// writes there (what --force clears). docs/robustness.md, "The output folder".
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace vdw {

// The lock file, `<dir>/.vdwsph.lock`: a POSIX flock (exclusive) on it is held while a run (or a
// restart, and the analysis that follows it) writes into dir. The kernel drops the lock when its
// process ends however it ends (SIGKILL included), so a lock file left behind is no lock.
inline constexpr const char *kFolderLockName = ".vdwsph.lock";

class FolderLock {
public:
  // Takes the lock of `dir` (an existing folder), creating the lock file, and writes this
  // process's pid and host into it. Throws CaseError naming the holder when another process
  // holds it, or naming the cause when the file cannot be created or locked.
  explicit FolderLock(const std::filesystem::path &dir);
  // Removes the lock file, then releases the lock (in that order, so that a process that opened
  // the old file finds it gone and tries again, never holding a lock on a removed file).
  ~FolderLock();
  FolderLock(const FolderLock &) = delete;
  FolderLock &operator=(const FolderLock &) = delete;

  const std::filesystem::path &file() const { return file_; }

private:
  std::filesystem::path dir_, file_;
  int fd_ = -1;
};

// "process <pid> on host <host>" when another open file description (another process, or
// another FolderLock) holds dir's lock; empty when nobody does. Writes nothing.
std::string folder_lock_holder(const std::filesystem::path &dir);

// Throws the CaseError of FolderLock's constructor when another holds dir's lock; writes nothing
// (nothing either when dir does not exist).
void refuse_if_locked(const std::filesystem::path &dir);

// True when the folder holds nothing but perhaps a lock file.
bool folder_is_empty(const std::filesystem::path &dir);

// True when `name` (a file name, no folder) is one a run or its analysis writes: case.toml,
// diagnostics.csv, run_stats.json, checkpoint.h5, snap_<digits>.h5part and .ascii,
// snapshots.h5part, last_good.h5part, failed.h5part, analysis.json, profiles.csv,
// equilibrium.csv, equilibrium.json, sweep_result.json, the plots' NAME.dat, .gp, .png and
// .gnuplot.log (NAME: particles, density_field, profiles, phase_diagram), and the temporary
// <any of these>.tmp of an atomic write.
bool is_run_output(const std::string &name);

// Removes the files of `dir` that is_run_output names (files only, no sub-folder; any other
// file stays); returns how many. Throws CaseError naming a file that cannot be removed.
std::size_t remove_run_outputs(const std::filesystem::path &dir);

} // namespace vdw
