// Atomic replacement of output files: write `<name>.tmp` in the same folder, flush it to disk,
// then rename it over `<name>`.
//
// rename(2) within one file system replaces the target in a single step, so a reader (ParaView,
// gnuplot, a restart) sees either the old complete file or the new complete file, never a
// half-written one, even if the simulation is killed mid-write.
#pragma once

#include <filesystem>
#include <string>

namespace vdw::io {

// `<target>.tmp`, in the same folder as `target` (rename is only atomic within one file system).
std::filesystem::path temporary_path_for(const std::filesystem::path &target);

// fsync `tmp`, rename it onto `target`, fsync the folder. On failure removes `tmp` and throws
// std::runtime_error naming both paths.
void commit_temporary(const std::filesystem::path &tmp, const std::filesystem::path &target);

// Writes `content` byte for byte to `file` through `<file>.tmp` + rename. The folder must exist.
// Throws std::runtime_error naming the file when it cannot be written; no `.tmp` is left behind.
void write_text_atomically(const std::filesystem::path &file, const std::string &content);

} // namespace vdw::io
