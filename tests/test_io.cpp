// Tests of the snapshot and time-series I/O: H5Part round trip and layout (checked with the
// HDF5 C API directly, independent of the reader under test), the ParaView series file,
// list_snapshots, error messages, atomic writes, the SPLASH ASCII dump and the diagnostics.
#define BOOST_TEST_MODULE io
#include <boost/test/unit_test.hpp>

// vdwsph_lib keeps the HDF5 include path private; Debian installs the serial headers under
// hdf5/serial/, whose hdf5.h finds its siblings by quoted includes.
#if __has_include(<hdf5.h>)
#include <hdf5.h>
#else
#include <hdf5/serial/hdf5.h>
#endif

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/io/diagnostics_csv.hpp"
#include "vdwsph/io/h5part.hpp"
#include "vdwsph/io/splash_ascii.hpp"

namespace fs = std::filesystem;
using vdw::Snapshot;

namespace {

// A fresh folder per test, removed afterwards.
struct ScratchDir {
  fs::path path;
  ScratchDir() {
    static std::atomic<int> counter{0};
    path = fs::temp_directory_path() /
           ("vdwsph_test_io_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
};

std::vector<std::vector<double> Snapshot::*> all_fields() {
  return {&Snapshot::x,   &Snapshot::y,        &Snapshot::vx, &Snapshot::vy,
          &Snapshot::rho, &Snapshot::rho_long, &Snapshot::T,  &Snapshot::p,
          &Snapshot::u,   &Snapshot::h,        &Snapshot::H,  &Snapshot::mass};
}

// Random doubles over many binades plus values whose bits a lossy path would change:
// -0.0, the smallest subnormal, the largest double, a quiet NaN, infinity.
Snapshot random_snapshot(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-300, 300);
  Snapshot s;
  s.time = std::ldexp(mant(rng), expo(rng) / 10);
  s.step = static_cast<std::int64_t>(rng() >> 1);
  s.box_length = 1.0 + std::abs(mant(rng)) * 50.0;
  for (auto field : all_fields()) {
    auto &v = s.*field;
    v.resize(n);
    for (double &d : v) {
      d = std::ldexp(mant(rng), expo(rng));
    }
  }
  if (n >= 5) {
    s.rho[0] = -0.0;
    s.T[1] = std::numeric_limits<double>::denorm_min();
    s.p[2] = std::numeric_limits<double>::max();
    s.u[3] = std::numeric_limits<double>::quiet_NaN();
    s.h[4] = -std::numeric_limits<double>::infinity();
  }
  s.case_echo = {{"eos.alpha", "2.0"},
                 {"eos.beta", "0.5"},
                 {"run.name", "drop in vapour, T = 0.9 (\"liquid\")"},
                 {"run.note", ""},
                 {"output.dir", "/tmp/a b/c"},
                 {"unicode.text", "\xce\xb1\xce\xb2 \xe2\x88\x87\xc2\xb2"},
                 {"long.value", std::string(4000, 'v')},
                 {"slash/in.key", "x"},
                 {"nodots", "value"}};
  return s;
}

bool bitwise_equal(const std::vector<double> &a, const std::vector<double> &b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

bool bitwise_equal(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

std::string slurp(const fs::path &p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> files_in(const fs::path &dir) {
  std::vector<std::string> names;
  for (const auto &e : fs::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

bool any_tmp_in(const fs::path &dir) {
  for (const auto &name : files_in(dir)) {
    if (name.size() >= 4 && name.compare(name.size() - 4, 4, ".tmp") == 0) {
      return true;
    }
  }
  return false;
}

// --- HDF5 C API helpers used by the layout checks (independent of src/io/h5part.cpp) ---

std::vector<std::string> links_of(hid_t group) {
  H5G_info_t info;
  BOOST_REQUIRE(H5Gget_info(group, &info) >= 0);
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char buf[256] = {};
    H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, buf, sizeof buf, H5P_DEFAULT);
    names.emplace_back(buf);
  }
  std::sort(names.begin(), names.end());
  return names;
}

herr_t push_name(hid_t, const char *name, const H5A_info_t *, void *out) {
  static_cast<std::vector<std::string> *>(out)->emplace_back(name);
  return 0;
}

std::vector<std::string> attributes_of(hid_t loc) {
  std::vector<std::string> names;
  hsize_t idx = 0;
  BOOST_REQUIRE(H5Aiterate2(loc, H5_INDEX_NAME, H5_ITER_INC, &idx, push_name, &names) >= 0);
  std::sort(names.begin(), names.end());
  return names;
}

template <class T> T scalar_attribute(hid_t loc, const char *name, hid_t mem_type) {
  const hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  BOOST_REQUIRE_MESSAGE(a >= 0, "attribute " << name);
  const hid_t space = H5Aget_space(a);
  BOOST_TEST(H5Sget_simple_extent_npoints(space) == 1);
  T v{};
  BOOST_REQUIRE(H5Aread(a, mem_type, &v) >= 0);
  H5Sclose(space);
  H5Aclose(a);
  return v;
}

// Reads a 1-D dataset's extent and its native type class/size.
struct DatasetInfo {
  hsize_t length = 0;
  int rank = -1;
  bool native_double = false;
  bool native_int64 = false;
};

DatasetInfo dataset_info(hid_t group, const char *name) {
  DatasetInfo info;
  const hid_t ds = H5Dopen2(group, name, H5P_DEFAULT);
  BOOST_REQUIRE_MESSAGE(ds >= 0, "dataset " << name);
  const hid_t space = H5Dget_space(ds);
  info.rank = H5Sget_simple_extent_ndims(space);
  H5Sget_simple_extent_dims(space, &info.length, nullptr);
  const hid_t type = H5Dget_type(ds);
  const hid_t native = H5Tget_native_type(type, H5T_DIR_DEFAULT);
  info.native_double = H5Tequal(native, H5T_NATIVE_DOUBLE) > 0;
  info.native_int64 =
      H5Tget_class(type) == H5T_INTEGER && H5Tget_size(type) == 8 && H5Tget_sign(type) == H5T_SGN_2;
  H5Tclose(native);
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(ds);
  return info;
}

template <class T> std::vector<T> read_dataset(hid_t group, const char *name, hid_t mem_type) {
  const hid_t ds = H5Dopen2(group, name, H5P_DEFAULT);
  BOOST_REQUIRE(ds >= 0);
  const hid_t space = H5Dget_space(ds);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space, &n, nullptr);
  std::vector<T> v(n);
  BOOST_REQUIRE(H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0);
  H5Sclose(space);
  H5Dclose(ds);
  return v;
}

// Runs `f` with file descriptor 2 sent to a file and returns what was written there.
template <class F> std::string capture_stderr(const fs::path &sink, F &&f) {
  std::fflush(stderr);
  const int saved = ::dup(2);
  const int fd = ::open(sink.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  ::dup2(fd, 2);
  ::close(fd);
  try {
    f();
  } catch (...) {
    std::fflush(stderr);
    ::dup2(saved, 2);
    ::close(saved);
    throw;
  }
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  return slurp(sink);
}

// Checks that `f` throws std::runtime_error whose message contains every one of `parts`.
template <class F> void expect_runtime_error(F &&f, const std::vector<std::string> &parts) {
  try {
    f();
    BOOST_ERROR("no exception thrown");
  } catch (const std::runtime_error &e) {
    const std::string msg = e.what();
    for (const auto &part : parts) {
      BOOST_TEST(msg.find(part) != std::string::npos, "'" << msg << "' lacks '" << part << "'");
    }
  }
}

} // namespace

// ================================================================================== H5Part

BOOST_AUTO_TEST_CASE(h5part_round_trip_is_bitwise) {
  ScratchDir dir;
  const Snapshot s = random_snapshot(257, 12345);
  const fs::path file = dir.path / "roundtrip.h5part";
  vdw::io::write_h5part(file, s, 7);
  const Snapshot r = vdw::io::read_h5part(file);

  BOOST_TEST(bitwise_equal(r.time, s.time));
  BOOST_TEST(r.step == s.step);
  BOOST_TEST(bitwise_equal(r.box_length, s.box_length));
  BOOST_TEST(r.size() == s.size());
  for (auto field : all_fields()) {
    BOOST_TEST(bitwise_equal(r.*field, s.*field));
  }
  BOOST_TEST(r.case_echo.size() == s.case_echo.size());
  for (const auto &[key, value] : s.case_echo) {
    BOOST_REQUIRE_MESSAGE(r.case_echo.count(key) == 1, "case_echo key " << key);
    BOOST_TEST(r.case_echo.at(key) == value, "case_echo value of " << key);
  }
}

// A snapshot carries the SHA-256 of its bytes beside it; one flipped bit anywhere (here in the
// middle of the data, where HDF5 itself would not notice) is refused before HDF5 parses the file,
// naming the checksum. Without the checksum file the snapshot is read unchecked.
BOOST_AUTO_TEST_CASE(a_damaged_snapshot_is_refused_by_its_checksum) {
  ScratchDir dir;
  const Snapshot s = random_snapshot(257, 99);
  const fs::path file = dir.path / "snap_000003.h5part";
  vdw::io::write_h5part(file, s, 3);
  const fs::path sum = vdw::io::snapshot_checksum_path(file);
  BOOST_TEST_REQUIRE(fs::is_regular_file(sum));
  BOOST_TEST(vdw::io::read_h5part(file).size() == s.size());
  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  bytes[bytes.size() / 2] ^= 0x10;
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  try {
    vdw::io::read_h5part(file);
    BOOST_FAIL("a damaged snapshot was read");
  } catch (const std::runtime_error &e) {
    BOOST_TEST(std::string(e.what()).find("snap_000003.h5part.sha256") != std::string::npos);
  }
  fs::remove(sum);
  BOOST_CHECK_NO_THROW(vdw::io::read_h5part(file)); // the flip sits in raw data HDF5 does not check
}

BOOST_AUTO_TEST_CASE(h5part_round_trip_of_an_empty_snapshot) {
  ScratchDir dir;
  Snapshot s;
  s.time = 0.25;
  s.box_length = 3.0;
  const fs::path file = dir.path / "empty.h5part";
  vdw::io::write_h5part(file, s, 0);
  const Snapshot r = vdw::io::read_h5part(file);
  BOOST_TEST(r.size() == 0U);
  BOOST_TEST(r.time == 0.25);
  BOOST_TEST(r.case_echo.empty());
}

BOOST_AUTO_TEST_CASE(h5part_layout_is_what_paraview_reads) {
  ScratchDir dir;
  const std::size_t n = 33;
  const Snapshot s = random_snapshot(n, 99);
  const fs::path file = dir.path / vdw::io::snapshot_file_name(42);
  BOOST_TEST(file.filename() == "snap_000042.h5part");
  vdw::io::write_h5part(file, s, 42);

  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  BOOST_REQUIRE(f >= 0);
  // Exactly one member at the root: the step group, named as H5Part's first step.
  BOOST_TEST(links_of(f) == std::vector<std::string>{"Step#0"});
  const hid_t g = H5Gopen2(f, "Step#0", H5P_DEFAULT);
  BOOST_REQUIRE(g >= 0);

  BOOST_TEST(attributes_of(g) == (std::vector<std::string>{"Step", "TimeValue"}));
  {
    // ParaView accepts TimeValue only as a one-element native double.
    const hid_t a = H5Aopen(g, "TimeValue", H5P_DEFAULT);
    const hid_t t = H5Aget_type(a);
    const hid_t nt = H5Tget_native_type(t, H5T_DIR_DEFAULT);
    BOOST_TEST(H5Tequal(nt, H5T_NATIVE_DOUBLE) > 0);
    H5Tclose(nt);
    H5Tclose(t);
    H5Aclose(a);
  }
  BOOST_TEST(bitwise_equal(scalar_attribute<double>(g, "TimeValue", H5T_NATIVE_DOUBLE), s.time));
  BOOST_TEST(scalar_attribute<std::int64_t>(g, "Step", H5T_NATIVE_INT64) == 42);

  const std::vector<std::string> doubles = {"H", "T",  "h",  "mass", "p", "rho", "rho_long",
                                            "u", "vx", "vy", "vz",   "x", "y",   "z"};
  std::vector<std::string> expected = doubles;
  expected.push_back("id");
  std::sort(expected.begin(), expected.end());
  BOOST_TEST(links_of(g) == expected);
  for (const auto &name : doubles) {
    const DatasetInfo info = dataset_info(g, name.c_str());
    BOOST_TEST(info.rank == 1, name);
    BOOST_TEST(info.length == n, name);
    BOOST_TEST(info.native_double, name);
  }
  const DatasetInfo id = dataset_info(g, "id");
  BOOST_TEST(id.rank == 1);
  BOOST_TEST(id.length == n);
  BOOST_TEST(id.native_int64);
  const auto ids = read_dataset<std::int64_t>(g, "id", H5T_NATIVE_INT64);
  for (std::size_t i = 0; i < n; ++i) {
    BOOST_TEST(ids[i] == static_cast<std::int64_t>(i));
  }
  for (const char *zero : {"z", "vz"}) {
    const auto v = read_dataset<double>(g, zero, H5T_NATIVE_DOUBLE);
    BOOST_TEST(std::all_of(v.begin(), v.end(), [](double d) { return d == 0.0; }), zero);
  }
  BOOST_TEST(bitwise_equal(read_dataset<double>(g, "rho_long", H5T_NATIVE_DOUBLE), s.rho_long));

  std::vector<std::string> root_expected = {"box_length", "step", "time", "vdwsph_version"};
  for (const auto &[key, value] : s.case_echo) {
    root_expected.push_back(key);
  }
  std::sort(root_expected.begin(), root_expected.end());
  BOOST_TEST(attributes_of(f) == root_expected);
  BOOST_TEST(bitwise_equal(scalar_attribute<double>(f, "time", H5T_NATIVE_DOUBLE), s.time));
  BOOST_TEST(scalar_attribute<double>(f, "box_length", H5T_NATIVE_DOUBLE) == s.box_length);
  BOOST_TEST(scalar_attribute<std::int64_t>(f, "step", H5T_NATIVE_INT64) == s.step);
  {
    const hid_t a = H5Aopen(f, "vdwsph_version", H5P_DEFAULT);
    const hid_t t = H5Aget_type(a);
    BOOST_TEST(H5Tget_class(t) == H5T_STRING);
    std::vector<char> buf(H5Tget_size(t) + 1, '\0');
    H5Aread(a, t, buf.data());
    BOOST_TEST(std::string(buf.data()) == "0.1.0");
    H5Tclose(t);
    H5Aclose(a);
  }
  H5Gclose(g);
  H5Fclose(f);
  BOOST_TEST(!any_tmp_in(dir.path));
}

BOOST_AUTO_TEST_CASE(series_file_links_every_snapshot_in_index_order) {
  ScratchDir dir;
  const std::vector<std::int64_t> indices = {3, 0, 1};
  for (std::int64_t i : indices) {
    Snapshot s = random_snapshot(5, static_cast<std::uint64_t>(i) + 1);
    s.time = 0.5 * static_cast<double>(i);
    vdw::io::write_h5part(dir.path / vdw::io::snapshot_file_name(i), s, i);
  }
  const fs::path series = dir.path / vdw::io::kSnapshotSeriesName;
  BOOST_REQUIRE(fs::exists(series));
  BOOST_TEST(!any_tmp_in(dir.path));

  // Opened from another working folder: the links must resolve against the series file's folder.
  const fs::path cwd = fs::current_path();
  fs::current_path(fs::temp_directory_path());
  const hid_t f = H5Fopen(series.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  BOOST_REQUIRE(f >= 0);
  BOOST_TEST(links_of(f) == (std::vector<std::string>{"Step#0", "Step#1", "Step#2"}));
  const std::vector<double> times = {0.0, 0.5, 1.5}; // indices 0, 1, 3 in order
  for (std::size_t k = 0; k < times.size(); ++k) {
    const std::string link = "Step#" + std::to_string(k);
    H5L_info_t info;
    BOOST_REQUIRE(H5Lget_info(f, link.c_str(), &info, H5P_DEFAULT) >= 0);
    BOOST_TEST(info.type == H5L_TYPE_EXTERNAL);
    const hid_t g = H5Gopen2(f, link.c_str(), H5P_DEFAULT);
    BOOST_REQUIRE_MESSAGE(g >= 0, "external link " << link << " does not resolve");
    BOOST_TEST(scalar_attribute<double>(g, "TimeValue", H5T_NATIVE_DOUBLE) == times[k]);
    BOOST_TEST(dataset_info(g, "x").length == 5U);
    H5Gclose(g);
  }
  H5Fclose(f);
  fs::current_path(cwd);

  // Removing every snapshot and refreshing removes the series file too.
  for (const auto &p : vdw::io::list_snapshots(dir.path)) {
    fs::remove(p);
  }
  vdw::io::refresh_snapshot_series(dir.path);
  BOOST_TEST(!fs::exists(series));
}

BOOST_AUTO_TEST_CASE(list_snapshots_sorts_by_numeric_index) {
  ScratchDir dir;
  for (const char *name : {"snap_000010.h5part", "snap_1000000.h5part", "snap_000002.h5part",
                           "snap_000000.h5part", "snap_00012.h5part", "snapshots.h5part",
                           "snap_000003.h5part.tmp", "snap_000004.txt", "notes.txt"}) {
    std::ofstream(dir.path / name) << "x";
  }
  fs::create_directory(dir.path / "snap_000005.h5part"); // a folder is not a snapshot
  std::vector<std::string> got;
  for (const auto &p : vdw::io::list_snapshots(dir.path)) {
    BOOST_TEST(p.parent_path() == dir.path);
    got.push_back(p.filename().string());
  }
  const std::vector<std::string> want = {"snap_000000.h5part", "snap_000002.h5part",
                                         "snap_000010.h5part", "snap_1000000.h5part"};
  BOOST_TEST(got == want);
  expect_runtime_error([&] { vdw::io::list_snapshots(dir.path / "absent"); },
                       {(dir.path / "absent").string()});
}

BOOST_AUTO_TEST_CASE(read_errors_name_the_file_and_dataset_and_print_nothing) {
  ScratchDir dir;
  const fs::path sink = dir.path / "stderr.txt";

  const fs::path missing = dir.path / "missing.h5part";
  expect_runtime_error([&] { vdw::io::read_h5part(missing); }, {missing.string(), "no such"});

  const fs::path text = dir.path / "text.h5part";
  std::ofstream(text) << "this is not HDF5\n";
  const std::string printed = capture_stderr(sink, [&] {
    expect_runtime_error([&] { vdw::io::read_h5part(text); }, {text.string(), "not an HDF5"});
  });
  BOOST_TEST(printed.empty(), "HDF5 printed: " << printed);

  // Remove one dataset, and shorten another, with the C API; each must be reported by name.
  const Snapshot s = random_snapshot(6, 5);
  const fs::path no_rho = dir.path / "no_rho.h5part";
  const fs::path short_t = dir.path / "short_T.h5part";
  vdw::io::write_h5part(no_rho, s, 0);
  vdw::io::write_h5part(short_t, s, 0);
  {
    const hid_t f = H5Fopen(no_rho.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    BOOST_REQUIRE(H5Ldelete(f, "Step#0/rho", H5P_DEFAULT) >= 0);
    H5Fclose(f);
  }
  {
    const hid_t f = H5Fopen(short_t.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t g = H5Gopen2(f, "Step#0", H5P_DEFAULT);
    BOOST_REQUIRE(H5Ldelete(g, "T", H5P_DEFAULT) >= 0);
    const hsize_t five = 5;
    const hid_t sp = H5Screate_simple(1, &five, nullptr);
    const hid_t ds = H5Dcreate2(g, "T", H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    BOOST_REQUIRE(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.T.data()) >= 0);
    H5Dclose(ds);
    H5Sclose(sp);
    H5Gclose(g);
    H5Fclose(f);
  }
  // Edited after writing, so their checksums no longer match (a_damaged_snapshot_is_refused_by_its
  // _checksum); without them, as from another writer, the structural checks must name the dataset.
  for (const auto &f : {no_rho, short_t}) {
    expect_runtime_error([&] { vdw::io::read_h5part(f); }, {f.string(), "SHA-256"});
    fs::remove(vdw::io::snapshot_checksum_path(f));
  }
  const std::string printed2 = capture_stderr(sink, [&] {
    expect_runtime_error([&] { vdw::io::read_h5part(no_rho); }, {no_rho.string(), "Step#0/rho"});
    expect_runtime_error([&] { vdw::io::read_h5part(short_t); },
                         {short_t.string(), "Step#0/T", "5 entries", "6"});
  });
  BOOST_TEST(printed2.empty(), "HDF5 printed: " << printed2);

  // The series file holds several steps and is not a single snapshot.
  for (std::int64_t i = 0; i < 2; ++i) {
    vdw::io::write_h5part(dir.path / vdw::io::snapshot_file_name(i), s, i);
  }
  const fs::path series = dir.path / vdw::io::kSnapshotSeriesName;
  expect_runtime_error([&] { vdw::io::read_h5part(series); }, {series.string(), "found 2"});
}

BOOST_AUTO_TEST_CASE(write_rejects_inconsistent_snapshots) {
  ScratchDir dir;
  Snapshot s = random_snapshot(4, 1);
  s.rho_long.pop_back();
  try {
    vdw::io::write_h5part(dir.path / "bad.h5part", s, 0);
    BOOST_ERROR("no exception for a short rho_long");
  } catch (const std::invalid_argument &e) {
    BOOST_TEST(std::string(e.what()).find("rho_long") != std::string::npos);
  }
  Snapshot t = random_snapshot(4, 2);
  t.case_echo["time"] = "1";
  BOOST_CHECK_THROW(vdw::io::write_h5part(dir.path / "bad.h5part", t, 0), std::invalid_argument);
  BOOST_CHECK_THROW(vdw::io::write_h5part(dir.path / "bad.h5part", random_snapshot(4, 3), -1),
                    std::invalid_argument);
  BOOST_TEST(files_in(dir.path).empty());
}

BOOST_AUTO_TEST_CASE(failed_writes_leave_no_tmp_and_keep_the_old_file) {
  ScratchDir dir;
  const fs::path file = dir.path / "keep.h5part";
  const Snapshot good = random_snapshot(8, 11);
  vdw::io::write_h5part(file, good, 0);
  const std::string before = slurp(file);

  // Fails inside HDF5 after the .tmp exists: the classic (earliest) file format stores an
  // attribute in the object header, whose messages are limited to 64 KiB.
  Snapshot huge = random_snapshot(8, 12);
  huge.case_echo["big.value"] = std::string(70000, 'x');
  ScratchDir sink;
  const std::string printed = capture_stderr(sink.path / "stderr.txt", [&] {
    expect_runtime_error([&] { vdw::io::write_h5part(file, huge, 0); },
                         {file.string(), "big.value"});
  });
  BOOST_TEST(printed.empty(), "HDF5 printed: " << printed);
  BOOST_TEST(!any_tmp_in(dir.path));
  BOOST_TEST(slurp(file) == before);

  // Fails at the rename: the target is a non-empty folder.
  const fs::path blocked = dir.path / "blocked.h5part";
  fs::create_directories(blocked / "inside");
  expect_runtime_error([&] { vdw::io::write_h5part(blocked, good, 0); }, {blocked.string()});
  BOOST_TEST(!any_tmp_in(dir.path));

  // A folder that does not exist.
  const fs::path nowhere = dir.path / "absent" / "snap.h5part";
  expect_runtime_error([&] { vdw::io::write_h5part(nowhere, good, 0); }, {nowhere.string()});
  // keep.h5part's checksum still describes keep.h5part; the failed writes left none of their own.
  BOOST_TEST(files_in(dir.path) ==
             (std::vector<std::string>{"blocked.h5part", "keep.h5part", "keep.h5part.sha256"}));
  BOOST_CHECK_NO_THROW(vdw::io::read_h5part(file));
}

// ============================================================================ atomic text

BOOST_AUTO_TEST_CASE(write_text_atomically_replaces_whole_content) {
  ScratchDir dir;
  const fs::path file = dir.path / "a.txt";
  vdw::io::write_text_atomically(file, "first\n");
  std::string binary("x\0y\nz", 5);
  vdw::io::write_text_atomically(file, binary);
  BOOST_TEST(slurp(file) == binary);
  BOOST_TEST(files_in(dir.path) == std::vector<std::string>{"a.txt"});
  const fs::path nowhere = dir.path / "absent" / "b.txt";
  expect_runtime_error([&] { vdw::io::write_text_atomically(nowhere, "x"); }, {nowhere.string()});
}

// ================================================================================== SPLASH

BOOST_AUTO_TEST_CASE(splash_ascii_has_header_and_one_row_per_particle) {
  ScratchDir dir;
  const std::size_t n = 17;
  Snapshot s = random_snapshot(n, 77);
  s.time = 0.125;
  // Values whose printf text is easy to get wrong: signed zeros, subnormals, three-digit
  // exponents, infinities and NaNs of both signs (random_snapshot puts a NaN in u too).
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> special = {
      0.0, -0.0, 5e-324, -2.2250738585072014e-308, 1e300, -1e-300, inf, -inf, nan, -nan, 1.0 / 3.0};
  for (std::size_t k = 0; k < special.size(); ++k)
    s.rho[k] = special[k];
  const fs::path file = dir.path / "dump.ascii";
  vdw::io::write_splash_ascii(file, s);
  BOOST_TEST(!any_tmp_in(dir.path));

  std::ifstream in(file);
  std::string line;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<std::vector<std::string>> tokens;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '#') {
      BOOST_TEST(rows.empty(), "header line after data: " << line);
      header.push_back(line);
      continue;
    }
    std::istringstream ls(line);
    std::vector<double> row;
    std::vector<std::string> row_tokens;
    std::string tok;
    while (ls >> tok) {
      row.push_back(std::strtod(tok.c_str(), nullptr));
      row_tokens.push_back(tok);
    }
    rows.push_back(row);
    tokens.push_back(row_tokens);
  }
  BOOST_REQUIRE(!header.empty());
  // SPLASH takes the first number of the first header line as the time.
  BOOST_TEST(std::strtod(header[0].c_str() + 1, nullptr) == 0.125);
  BOOST_TEST(header.back() ==
             "# [ x ] [ y ] [ vx ] [ vy ] [ mass ] [ h ] [ rho ] [ T ] [ p ] [ u ]");
  const std::string all_header = [&] {
    std::string a;
    for (const auto &h : header) {
      a += h + "\n";
    }
    return a;
  }();
  BOOST_TEST(all_header.find("# N: 17\n") != std::string::npos);
  BOOST_TEST(all_header.find("# box_length: ") != std::string::npos);

  BOOST_REQUIRE(rows.size() == n);
  const std::vector<const std::vector<double> *> cols = {&s.x, &s.y,   &s.vx, &s.vy, &s.mass,
                                                         &s.h, &s.rho, &s.T,  &s.p,  &s.u};
  for (std::size_t i = 0; i < n; ++i) {
    BOOST_REQUIRE(rows[i].size() == 10U);
    for (std::size_t c = 0; c < cols.size(); ++c) {
      // %.16e carries 17 significant digits, which recover any double exactly (NaN as a NaN).
      const double v = (*cols[c])[i];
      BOOST_TEST((std::isnan(v) ? std::isnan(rows[i][c]) : bitwise_equal(rows[i][c], v)),
                 "row " << i << " col " << c);
      char printf_text[40];
      std::snprintf(printf_text, sizeof printf_text, "%.16e", (*cols[c])[i]);
      BOOST_TEST(tokens[i][c] == printf_text, "row " << i << " col " << c); // the documented format
    }
  }
}

// ============================================================================= diagnostics

// Three particles with dyadic values: every product and sum below is exact in binary, so the
// expected values are compared exactly.
Snapshot three_particles() {
  Snapshot s;
  s.time = 1.5;
  s.step = 12;
  s.x = {0.0, 1.0, 2.0};
  s.y = {0.0, 0.0, 1.0};
  s.mass = {1.0, 2.0, 0.5};
  s.vx = {1.0, 0.5, -2.0};
  s.vy = {0.0, -1.0, 4.0};
  s.u = {1.5, -0.25, 2.0};
  s.T = {1.0, 2.0, 4.0};
  s.rho = {0.25, 0.5, 0.375};
  s.h = {0.25, 0.75, 0.5};
  s.rho_long = s.rho;
  s.p = {0.0, 0.0, 0.0};
  s.H = {1.0, 1.0, 1.0};
  return s;
}

BOOST_AUTO_TEST_CASE(diagnostics_of_three_particles) {
  const vdw::io::DiagnosticsRow r = vdw::io::compute_diagnostics(three_particles());
  BOOST_TEST(r.t == 1.5);
  BOOST_TEST(r.step == 12);
  // 1/2 (1*1 + 2*(0.25 + 1) + 0.5*(4 + 16)) = 1/2 (1 + 2.5 + 10)
  BOOST_TEST(r.E_kinetic == 6.75);
  BOOST_TEST(r.E_internal == 2.0); // 1.5 - 0.5 + 1
  BOOST_TEST(r.E_total == 8.75);
  BOOST_TEST(r.Px == 1.0);     // 1 + 1 - 1
  BOOST_TEST(r.Py == 0.0);     // 0 - 2 + 2
  BOOST_TEST(r.T_mean == 2.0); // (1 + 4 + 2) / 3.5
  BOOST_TEST(r.T_min == 1.0);
  BOOST_TEST(r.T_max == 4.0);
  BOOST_TEST(r.rho_min == 0.25);
  BOOST_TEST(r.rho_max == 0.5);
  BOOST_TEST(r.h_min == 0.25);
  BOOST_TEST(r.h_max == 0.75);

  const vdw::io::DiagnosticsRow e = vdw::io::compute_diagnostics(Snapshot{});
  BOOST_TEST(e.E_total == 0.0);
  BOOST_TEST(std::isnan(e.rho_min));
  BOOST_TEST(std::isnan(e.T_mean));

  Snapshot bad = three_particles();
  bad.T.pop_back();
  BOOST_CHECK_THROW(vdw::io::compute_diagnostics(bad), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(diagnostics_csv_header_once_and_rows_flushed) {
  ScratchDir dir;
  const std::string header =
      "t,step,E_kinetic,E_internal,E_total,Px,Py,rho_min,rho_max,T_mean,T_min,T_max,h_min,h_max";
  BOOST_TEST(vdw::io::diagnostics_csv_header() == header);
  vdw::io::DiagnosticsRow r = vdw::io::compute_diagnostics(three_particles());
  {
    vdw::io::DiagnosticsCsv csv(dir.path);
    BOOST_TEST(csv.path() == dir.path / "diagnostics.csv");
    csv.append(r);
    // Flushed per row: visible to a reader while the writer is still open.
    BOOST_TEST(slurp(csv.path()) == header + "\n1.5,12,6.75,2,8.75,1,0,0.25,0.5,2,1,4,0.25,0.75\n");
    r.t = 0.1; // not a dyadic number: %.17g must still print it so that it reads back exactly
    r.step = 13;
    csv.append(r);
  }
  {
    vdw::io::DiagnosticsCsv again(dir.path, vdw::io::DiagnosticsCsv::Mode::Append);
    r.step = 14;
    again.append(r);
  }
  std::ifstream in(dir.path / "diagnostics.csv");
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) {
    lines.push_back(line);
  }
  BOOST_REQUIRE(lines.size() == 4U);
  BOOST_TEST(lines[0] == header);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    BOOST_TEST(std::count(lines[i].begin(), lines[i].end(), ',') == 13);
  }
  BOOST_TEST(std::strtod(lines[2].c_str(), nullptr) == 0.1);
  BOOST_TEST(lines[3].rfind("0.10000000000000001,14,", 0) == 0U);

  // Truncate starts over; Append refuses a file with a different header.
  { vdw::io::DiagnosticsCsv fresh(dir.path); }
  BOOST_TEST(slurp(dir.path / "diagnostics.csv") == header + "\n");
  std::ofstream(dir.path / "diagnostics.csv") << "a,b\n1,2\n";
  expect_runtime_error(
      [&] { vdw::io::DiagnosticsCsv bad(dir.path, vdw::io::DiagnosticsCsv::Mode::Append); },
      {(dir.path / "diagnostics.csv").string(), "header"});
}
