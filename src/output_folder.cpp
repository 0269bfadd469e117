#include "vdwsph/output_folder.hpp"

#include "vdwsph/case.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <string_view>
#include <vector>

namespace vdw {

namespace fs = std::filesystem;

namespace {

// The holder's line "process <pid> on host <host>" as its lock file holds it.
std::string holder_text(int fd) {
  std::array<char, 512> buf{};
  const ssize_t got = pread(fd, buf.data(), buf.size() - 1, 0);
  std::string s = got > 0 ? std::string(buf.data(), static_cast<std::size_t>(got)) : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == '\0'))
    s.pop_back();
  return s.empty() ? "a process that has not yet written its pid" : s;
}

std::string in_use(const fs::path &dir, const std::string &holder) {
  return "output folder '" + dir.string() + "' is in use by another vdwsph run (" + holder +
         "; lock file " + (dir / kFolderLockName).string() +
         "); nothing was written. Wait for that run to end, or choose another folder with -o";
}

} // namespace

FolderLock::FolderLock(const fs::path &dir) : dir_(dir), file_(dir / kFolderLockName) {
  // A holder that ends removes the file before it unlocks: a file locked here that is no longer
  // the one at the path was removed meanwhile, and the lock is taken again on the new file.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = open(file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw CaseError("output folder '" + dir.string() + "' is not writable: cannot create '" +
                      file_.string() + "': " + std::strerror(errno));
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const std::string who = holder_text(fd);
      close(fd);
      if (err == EWOULDBLOCK)
        throw CaseError(in_use(dir, who));
      throw CaseError("cannot lock '" + file_.string() + "': " + std::strerror(err));
    }
    struct stat held {
    }, now{};
    if (fstat(fd, &held) == 0 && stat(file_.c_str(), &now) == 0 && held.st_ino == now.st_ino &&
        held.st_dev == now.st_dev) {
      std::array<char, 256> host{};
      gethostname(host.data(), host.size() - 1);
      const std::string text =
          "process " + std::to_string(getpid()) + " on host " + host.data() + "\n";
      if (ftruncate(fd, 0) != 0 ||
          pwrite(fd, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size())) {
        const int err = errno;
        unlink(file_.c_str());
        close(fd);
        throw CaseError("cannot write '" + file_.string() + "': " + std::strerror(err));
      }
      fd_ = fd;
      return;
    }
    close(fd);
  }
  throw CaseError("cannot lock '" + file_.string() + "': it keeps being replaced");
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) {
    unlink(file_.c_str());
    close(fd_);
  }
}

std::string folder_lock_holder(const fs::path &dir) {
  const fs::path file = dir / kFolderLockName;
  const int fd = open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    return "";
  std::string who;
  if (flock(fd, LOCK_EX | LOCK_NB) != 0)
    who = errno == EWOULDBLOCK ? holder_text(fd) : "";
  close(fd); // releases the probe's own lock, if it got one
  return who;
}

void refuse_if_locked(const fs::path &dir) {
  const std::string holder = folder_lock_holder(dir);
  if (!holder.empty())
    throw CaseError(in_use(dir, holder));
}

bool folder_is_empty(const fs::path &dir) {
  std::error_code ec;
  for (const auto &e : fs::directory_iterator(dir, ec))
    if (e.path().filename() != kFolderLockName)
      return false;
  return true;
}

bool is_run_output(const std::string &name_in) {
  std::string_view name = name_in;
  if (name.size() > 4 && name.substr(name.size() - 4) == ".tmp")
    name.remove_suffix(4);
  // A snapshot's checksum (io::snapshot_checksum_path) belongs with the snapshot.
  if (name.size() > 14 && name.substr(name.size() - 14) == ".h5part.sha256")
    name.remove_suffix(7);
  static constexpr std::array<std::string_view, 13> fixed = {
      "case.toml",         "diagnostics.csv",  "run_stats.json",   "checkpoint.h5",
      "snapshots.h5part",  "last_good.h5part", "failed.h5part",    "analysis.json",
      "profiles.csv",      "equilibrium.csv",  "equilibrium.json", "sweep_result.json",
      ".vdwsph_write_test"};
  if (std::find(fixed.begin(), fixed.end(), name) != fixed.end())
    return true;
  for (std::string_view plot : {"particles", "density_field", "profiles", "phase_diagram"})
    for (std::string_view ext : {".dat", ".gp", ".png", ".gnuplot.log"})
      if (name.size() == plot.size() + ext.size() && name.substr(0, plot.size()) == plot &&
          name.substr(plot.size()) == ext)
        return true;
  // snap_<digits>.h5part and snap_<digits>.ascii (io::snapshot_file_name and its SPLASH dump).
  for (std::string_view ext : {".h5part", ".ascii"}) {
    if (name.size() <= 5 + ext.size() || name.substr(0, 5) != "snap_" ||
        name.substr(name.size() - ext.size()) != ext)
      continue;
    const auto digits = name.substr(5, name.size() - 5 - ext.size());
    if (std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
      return true;
  }
  return false;
}

std::size_t remove_run_outputs(const fs::path &dir) {
  std::vector<fs::path> doomed;
  std::error_code ec;
  for (const auto &e : fs::directory_iterator(dir, ec))
    if ((e.is_regular_file(ec) || e.is_symlink(ec)) && is_run_output(e.path().filename().string()))
      doomed.push_back(e.path());
  for (const auto &f : doomed)
    if (!fs::remove(f, ec) && ec)
      throw CaseError("--force: cannot remove '" + f.string() +
                      "' of the earlier run: " + ec.message());
  return doomed.size();
}

} // namespace vdw
