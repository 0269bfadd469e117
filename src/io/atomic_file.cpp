// Atomic file replacement (tmp + fsync + rename), see atomic_file.hpp.
#include "vdwsph/io/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

namespace vdw::io {

namespace {

// Without fsync the rename can reach the disk before the data does, and a crash would leave a
// complete-looking but empty file under the final name.
void fsync_path(const std::filesystem::path &p, bool directory) {
  const int flags = directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY;
  const int fd = ::open(p.c_str(), flags);
  if (fd < 0) {
    if (directory) {
      return; // some file systems refuse to open folders; the data file itself is already synced
    }
    throw std::runtime_error("cannot open '" + p.string() +
                             "' to sync it: " + std::strerror(errno));
  }
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  // EINVAL: the file system does not support syncing this kind of object (folders on some FS).
  if (rc != 0 && !(directory && err == EINVAL)) {
    throw std::runtime_error("cannot sync '" + p.string() + "': " + std::strerror(err));
  }
}

} // namespace

std::filesystem::path temporary_path_for(const std::filesystem::path &target) {
  std::filesystem::path tmp = target;
  tmp += ".tmp";
  return tmp;
}

void commit_temporary(const std::filesystem::path &tmp, const std::filesystem::path &target) {
  try {
    fsync_path(tmp, false);
    std::filesystem::rename(tmp, target);
  } catch (const std::exception &e) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("cannot replace '" + target.string() + "' by '" + tmp.string() +
                             "': " + e.what());
  }
  const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : ".";
  fsync_path(dir, true);
}

void write_text_atomically(const std::filesystem::path &file, const std::string &content) {
  const std::filesystem::path tmp = temporary_path_for(file);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw std::runtime_error("cannot create '" + tmp.string() + "' (to write '" + file.string() +
                               "'): " + std::strerror(errno));
    }
    errno = 0;
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      // The stream keeps no reason; write(2) left it in errno (ENOSPC: the disk is full).
      const int err = errno;
      out.close();
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw std::runtime_error("cannot write '" + tmp.string() + "' (to write '" + file.string() +
                               "')" + (err ? std::string(": ") + std::strerror(err) : ""));
    }
  }
  commit_temporary(tmp, file);
}

} // namespace vdw::io
