#include "data_files.hpp"

#include <system_error>

namespace fs = std::filesystem;

std::filesystem::path default_case_file() {
  std::error_code ec;
  const fs::path program = fs::read_symlink("/proc/self/exe", ec);
  const fs::path dir = ec ? fs::path(".") : program.parent_path();
  const fs::path installed = (dir / VDWSPH_INSTALLED_DATA / "default_drop.toml").lexically_normal();
  const fs::path build = (dir / VDWSPH_BUILD_DATA / "default_drop.toml").lexically_normal();
  if (fs::is_regular_file(installed, ec))
    return installed;
  if (fs::is_regular_file(build, ec))
    return build;
  return installed;
}
