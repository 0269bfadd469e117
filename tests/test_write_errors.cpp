#define BOOST_TEST_MODULE write_errors
#include <boost/test/unit_test.hpp>

// A failed write names its cause (on a full disk: "No space left on device", not only "cannot
// write"). /dev/full fails every write with ENOSPC, as a full disk does; the temporary
// file of write_text_atomically is made a link to it.

#include "vdwsph/io/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

#include <unistd.h>

namespace fs = std::filesystem;

BOOST_AUTO_TEST_CASE(a_full_disk_is_named_in_the_message) {
  if (!fs::exists("/dev/full"))
    return; // not Linux: nothing to simulate a full disk with
  const fs::path dir =
      fs::temp_directory_path() / ("vdwsph_test_write_errors_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path target = dir / "out.json";
  fs::create_symlink("/dev/full", vdw::io::temporary_path_for(target));
  std::string what;
  try {
    // Larger than any stream buffer, so that the write reaches the device before the flush.
    vdw::io::write_text_atomically(target, std::string(1 << 20, 'x'));
  } catch (const std::runtime_error &e) {
    what = e.what();
  }
  BOOST_TEST(what.find(std::strerror(ENOSPC)) != std::string::npos, what);
  BOOST_TEST(what.find(target.string()) != std::string::npos, what);
  BOOST_TEST(!fs::exists(target));
  fs::remove_all(dir);
}
