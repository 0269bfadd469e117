// H5Part snapshot writer/reader on the HDF5 C API; layout and rationale in h5part.hpp and
// docs/output_format.md. No physics here: every field is stored as the Snapshot carries it.
#include "vdwsph/io/h5part.hpp"

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <regex>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "hdf5_handles.hpp"
#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/io/sha256.hpp"

#include <fstream>

namespace vdw::io {

namespace {

constexpr const char *kVersion = "0.1.0";
constexpr const char *kStepGroup = "Step#0";
constexpr std::array<const char *, 4> kReservedRootAttributes = {"box_length", "time", "step",
                                                                 "vdwsph_version"};

using hdf5::Handle;
using hdf5::QuietHdf5;

[[noreturn]] void fail(const std::filesystem::path &file, const std::string &what) {
  throw std::runtime_error("H5Part file '" + file.string() + "': " + what);
}

// The system's reason for a failed write (ENOSPC: a full disk), when the failing call set errno;
// writers clear errno first, so that a stale value is not reported.
std::string os_cause() {
  return errno != 0 ? std::string(": ") + std::strerror(errno) : std::string();
}

struct Field {
  const char *name;
  std::vector<double> Snapshot::*member;
};

// Per-particle double fields of a Snapshot, in the order they are written.
const std::array<Field, 12> kFields = {{{"x", &Snapshot::x},
                                        {"y", &Snapshot::y},
                                        {"vx", &Snapshot::vx},
                                        {"vy", &Snapshot::vy},
                                        {"rho", &Snapshot::rho},
                                        {"rho_long", &Snapshot::rho_long},
                                        {"T", &Snapshot::T},
                                        {"p", &Snapshot::p},
                                        {"u", &Snapshot::u},
                                        {"h", &Snapshot::h},
                                        {"H", &Snapshot::H},
                                        {"mass", &Snapshot::mass}}};

bool is_reserved_root_attribute(const std::string &name) {
  return std::find(kReservedRootAttributes.begin(), kReservedRootAttributes.end(), name) !=
         kReservedRootAttributes.end();
}

// ---------------------------------------------------------------------------------------------
// writing

void write_dataset(const std::filesystem::path &file, hid_t group, const char *name,
                   hid_t file_type, hid_t mem_type, const void *data, hsize_t n) {
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  if (!space.valid()) {
    fail(file,
         std::string("cannot create the dataspace of dataset '") + kStepGroup + "/" + name + "'");
  }
  Handle ds(H5Dcreate2(group, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
            H5Dclose);
  if (!ds.valid()) {
    fail(file, std::string("cannot create dataset '") + kStepGroup + "/" + name + "'" + os_cause());
  }
  // A zero-length dataset needs no write, and std::vector::data() may be null then.
  if (n > 0 && H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    fail(file, std::string("cannot write dataset '") + kStepGroup + "/" + name + "'" + os_cause());
  }
}

void write_scalar_attribute(const std::filesystem::path &file, hid_t loc, const char *where,
                            const char *name, hid_t file_type, hid_t mem_type, const void *value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(loc, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!space.valid() || !attr.valid() || H5Awrite(attr.get(), mem_type, value) < 0) {
    // The classic file format keeps attributes in the object header: at most 64 KiB each.
    fail(file, std::string("cannot write attribute '") + name + "' on " + where +
                   " (an attribute holds at most 64 KiB)");
  }
}

void write_string_attribute(const std::filesystem::path &file, hid_t loc, const char *where,
                            const std::string &name, const std::string &value) {
  // Fixed-length, NUL-terminated, UTF-8: what h5dump and h5py show as a plain string.
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  if (!type.valid() || H5Tset_size(type.get(), value.size() + 1) < 0 ||
      H5Tset_strpad(type.get(), H5T_STR_NULLTERM) < 0 ||
      H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0) {
    fail(file, "cannot build the string type of attribute '" + name + "'");
  }
  write_scalar_attribute(file, loc, where, name.c_str(), type.get(), type.get(), value.c_str());
}

void validate(const Snapshot &s, std::int64_t index) {
  if (index < 0) {
    throw std::invalid_argument("write_h5part: output index " + std::to_string(index) +
                                " is negative; it must be >= 0");
  }
  const std::size_t n = s.x.size();
  for (const Field &f : kFields) {
    const std::size_t m = (s.*(f.member)).size();
    if (m != n) {
      throw std::invalid_argument("write_h5part: Snapshot field '" + std::string(f.name) +
                                  "' has " + std::to_string(m) + " entries but 'x' has " +
                                  std::to_string(n) + "; all per-particle fields must be equal");
    }
  }
  for (const auto &[key, value] : s.case_echo) {
    if (key.empty()) {
      throw std::invalid_argument("write_h5part: case_echo has an empty key; HDF5 attribute "
                                  "names must be non-empty");
    }
    if (is_reserved_root_attribute(key)) {
      throw std::invalid_argument("write_h5part: case_echo key '" + key +
                                  "' collides with a reserved root attribute (box_length, time, "
                                  "step, vdwsph_version)");
    }
    if (key.find('\0') != std::string::npos || value.find('\0') != std::string::npos) {
      throw std::invalid_argument("write_h5part: case_echo entry '" + key +
                                  "' contains a NUL byte, which HDF5 strings cannot hold");
    }
  }
}

void write_snapshot_file(const std::filesystem::path &target, const std::filesystem::path &tmp,
                         const Snapshot &s, std::int64_t index) {
  errno = 0;
  Handle fid(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (!fid.valid()) {
    fail(target, "cannot create temporary file '" + tmp.string() + "'" + os_cause());
  }
  {
    const hid_t root = fid.get();
    const char *where = "the file root";
    write_scalar_attribute(target, root, where, "box_length", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                           &s.box_length);
    write_scalar_attribute(target, root, where, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &s.time);
    write_scalar_attribute(target, root, where, "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &s.step);
    write_string_attribute(target, root, where, "vdwsph_version", kVersion);
    for (const auto &[key, value] : s.case_echo) {
      write_string_attribute(target, root, where, key, value);
    }

    Handle group(H5Gcreate2(root, kStepGroup, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!group.valid()) {
      fail(target, std::string("cannot create group '") + kStepGroup + "'");
    }
    const std::string gwhere = std::string("group '") + kStepGroup + "'";
    // ParaView's reader takes TimeValue only when it is a native double with one element.
    write_scalar_attribute(target, group.get(), gwhere.c_str(), "TimeValue", H5T_IEEE_F64LE,
                           H5T_NATIVE_DOUBLE, &s.time);
    write_scalar_attribute(target, group.get(), gwhere.c_str(), "Step", H5T_STD_I64LE,
                           H5T_NATIVE_INT64, &index);

    const std::size_t n = s.size();
    const std::vector<double> zeros(n, 0.0);
    std::vector<std::int64_t> ids(n);
    for (std::size_t i = 0; i < n; ++i) {
      ids[i] = static_cast<std::int64_t>(i);
    }
    auto put = [&](const char *name, const double *data) {
      write_dataset(target, group.get(), name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data, n);
    };
    put("x", s.x.data());
    put("y", s.y.data());
    put("z", zeros.data());
    put("vx", s.vx.data());
    put("vy", s.vy.data());
    put("vz", zeros.data());
    for (const Field &f : kFields) {
      const std::string name = f.name;
      if (name != "x" && name != "y" && name != "vx" && name != "vy") {
        put(f.name, (s.*(f.member)).data());
      }
    }
    write_dataset(target, group.get(), "id", H5T_STD_I64LE, H5T_NATIVE_INT64, ids.data(), n);
  }
  if (H5Fflush(fid.get(), H5F_SCOPE_GLOBAL) < 0 || fid.close() < 0) {
    fail(target, "cannot flush and close temporary file '" + tmp.string() + "'" + os_cause());
  }
}

// ---------------------------------------------------------------------------------------------
// reading

std::vector<std::string> link_names(const std::filesystem::path &file, hid_t group) {
  H5G_info_t info;
  if (H5Gget_info(group, &info) < 0) {
    fail(file, "cannot list the root group");
  }
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t len =
        H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len < 0) {
      fail(file, "cannot read the name of root link #" + std::to_string(i));
    }
    std::string name(static_cast<std::size_t>(len) + 1, '\0');
    H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(),
                       H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(len));
    names.push_back(std::move(name));
  }
  return names;
}

herr_t collect_attribute_name(hid_t, const char *name, const H5A_info_t *, void *out) noexcept {
  try {
    static_cast<std::vector<std::string> *>(out)->emplace_back(name);
    return 0;
  } catch (...) {
    return -1; // exceptions must not unwind through HDF5's C frames
  }
}

std::vector<std::string> attribute_names(const std::filesystem::path &file, hid_t loc) {
  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Aiterate2(loc, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_attribute_name, &names) < 0) {
    fail(file, "cannot list the root attributes");
  }
  return names;
}

Handle open_attribute(const std::filesystem::path &file, hid_t loc, const std::string &where,
                      const char *name) {
  if (H5Aexists(loc, name) <= 0) {
    fail(file, "missing attribute '" + std::string(name) + "' on " + where);
  }
  Handle attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  Handle space(attr.valid() ? H5Aget_space(attr.get()) : H5I_INVALID_HID, H5Sclose);
  if (!space.valid() || H5Sget_simple_extent_npoints(space.get()) != 1) {
    fail(file, "attribute '" + std::string(name) + "' on " + where + " is not a single value");
  }
  return attr;
}

template <class T>
T read_scalar_attribute(const std::filesystem::path &file, hid_t loc, const std::string &where,
                        const char *name, hid_t mem_type, H5T_class_t expected_class) {
  Handle attr = open_attribute(file, loc, where, name);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (!type.valid() || H5Tget_class(type.get()) != expected_class) {
    fail(file, "attribute '" + std::string(name) + "' on " + where + " has the wrong type");
  }
  T value{};
  if (H5Aread(attr.get(), mem_type, &value) < 0) {
    fail(file, "cannot read attribute '" + std::string(name) + "' on " + where);
  }
  return value;
}

std::string read_string_attribute(const std::filesystem::path &file, hid_t loc,
                                  const std::string &where, const std::string &name) {
  Handle attr = open_attribute(file, loc, where, name.c_str());
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  const auto bad = [&] { fail(file, "cannot read string attribute '" + name + "' on " + where); };
  if (!type.valid()) {
    bad();
  }
  if (H5Tis_variable_str(type.get()) > 0) {
    // Written by other tools (h5py's default); read as a C string the library allocates.
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    char *p = nullptr;
    if (!mem.valid() || H5Tset_size(mem.get(), H5T_VARIABLE) < 0 ||
        H5Tset_cset(mem.get(), H5Tget_cset(type.get())) < 0 ||
        H5Aread(attr.get(), mem.get(), &p) < 0) {
      bad();
    }
    std::string value = p != nullptr ? std::string(p) : std::string();
    H5free_memory(p);
    return value;
  }
  const std::size_t size = H5Tget_size(type.get());
  std::string buf(size, '\0');
  if (size == 0 || H5Aread(attr.get(), type.get(), buf.data()) < 0) {
    bad();
  }
  buf.resize(std::strlen(buf.c_str())); // NULLTERM/NULLPAD: the value ends at the first NUL
  if (H5Tget_strpad(type.get()) == H5T_STR_SPACEPAD) {
    buf.erase(buf.find_last_not_of(' ') + 1);
  }
  return buf;
}

// Opens `<group>/<name>`, checks it is 1-D of length `expected` (or sets `expected` when it is
// negative) and of class `cls`.
Handle open_dataset(const std::filesystem::path &file, hid_t group, const std::string &group_name,
                    const char *name, H5T_class_t cls, long long &expected, const char *length_of) {
  const std::string path = group_name + "/" + name;
  if (H5Lexists(group, name, H5P_DEFAULT) <= 0) {
    fail(file, "missing dataset '" + path + "'");
  }
  Handle ds(H5Dopen2(group, name, H5P_DEFAULT), H5Dclose);
  if (!ds.valid()) {
    fail(file, "cannot open dataset '" + path + "'");
  }
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  if (!space.valid() || H5Sget_simple_extent_ndims(space.get()) != 1) {
    fail(file, "dataset '" + path + "' is not one-dimensional");
  }
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space.get(), &n, nullptr);
  Handle type(H5Dget_type(ds.get()), H5Tclose);
  if (!type.valid() || H5Tget_class(type.get()) != cls) {
    fail(file, "dataset '" + path + "' has the wrong type (expected " +
                   (cls == H5T_FLOAT ? "floating point" : "integer") + ")");
  }
  if (expected < 0) {
    expected = static_cast<long long>(n);
  } else if (static_cast<long long>(n) != expected) {
    fail(file, "dataset '" + path + "' has " + std::to_string(n) + " entries but '" + group_name +
                   "/" + length_of + "' has " + std::to_string(expected));
  }
  return ds;
}

std::vector<double> read_doubles(const std::filesystem::path &file, hid_t group,
                                 const std::string &group_name, const char *name,
                                 long long &expected) {
  Handle ds = open_dataset(file, group, group_name, name, H5T_FLOAT, expected, "x");
  std::vector<double> values(static_cast<std::size_t>(expected));
  if (!values.empty() &&
      H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
    fail(file, "cannot read dataset '" + group_name + "/" + name + "'");
  }
  return values;
}

bool is_hdf5(const std::filesystem::path &file) {
#if H5_VERSION_GE(1, 12, 0)
  return H5Fis_accessible(file.c_str(), H5P_DEFAULT) > 0; // H5Fis_hdf5 is deprecated from 1.12
#else
  return H5Fis_hdf5(file.c_str()) > 0;
#endif
}

const std::regex &snapshot_name_pattern() {
  static const std::regex re(R"(snap_([0-9]{6,})\.h5part)");
  return re;
}

bool parse_snapshot_index(const std::string &filename, std::int64_t &index) {
  std::smatch m;
  if (!std::regex_match(filename, m, snapshot_name_pattern())) {
    return false;
  }
  const std::string digits = m[1].str();
  const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
  return ec == std::errc() && ptr == digits.data() + digits.size();
}

} // namespace

std::string file_sha256(const std::filesystem::path &file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    return "";
  Sha256 h;
  std::array<char, 1 << 16> buf;
  while (in.read(buf.data(), buf.size()) || in.gcount() > 0)
    h.update(buf.data(), static_cast<std::size_t>(in.gcount()));
  return h.hex_digest();
}

// -----------------------------------------------------------------------------------------------

std::filesystem::path snapshot_checksum_path(const std::filesystem::path &file) {
  return std::filesystem::path(file.string() + ".sha256");
}

std::string snapshot_file_name(std::int64_t index) {
  if (index < 0) {
    throw std::invalid_argument("snapshot_file_name: output index " + std::to_string(index) +
                                " is negative; it must be >= 0");
  }
  char buf[48];
  std::snprintf(buf, sizeof buf, "snap_%06lld.h5part", static_cast<long long>(index));
  return buf;
}

std::string write_h5part(const std::filesystem::path &file, const Snapshot &s, std::int64_t index) {
  validate(s, index);
  const QuietHdf5 quiet;
  const std::filesystem::path tmp = temporary_path_for(file);
  std::string digest;
  try {
    write_snapshot_file(file, tmp, s, index);
    // The checksum first, then the file: a reader finds either both or a mismatch, never a
    // damaged file that HDF5 has to parse (it can crash on corrupt metadata).
    const std::filesystem::path sum = snapshot_checksum_path(file);
    digest = file_sha256(tmp);
    write_text_atomically(sum, digest + "\n");
    try {
      commit_temporary(tmp, file);
    } catch (...) {
      // The file was not replaced: its checksum goes back to describing what is there.
      std::error_code ignored;
      if (std::filesystem::is_regular_file(file, ignored))
        write_text_atomically(sum, file_sha256(file) + "\n");
      else
        std::filesystem::remove(sum, ignored);
      throw;
    }
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }

  std::int64_t parsed = 0;
  if (parse_snapshot_index(file.filename().string(), parsed)) {
    refresh_snapshot_series(file.has_parent_path() ? file.parent_path()
                                                   : std::filesystem::path("."));
  }
  return digest;
}

Snapshot read_h5part(const std::filesystem::path &file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    fail(file, "no such file");
  }
  const QuietHdf5 quiet;
  if (std::filesystem::is_directory(file, ec) || !is_hdf5(file)) {
    fail(file, "not an HDF5 file");
  }
  const std::filesystem::path sum = snapshot_checksum_path(file);
  if (std::filesystem::is_regular_file(sum, ec)) {
    std::ifstream in(sum);
    std::string expected;
    in >> expected;
    if (expected != file_sha256(file))
      fail(file, "damaged: its SHA-256 does not match " + sum.filename().string());
  }
  Handle fid(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!fid.valid()) {
    fail(file, "cannot open as HDF5");
  }
  const hid_t root = fid.get();

  std::vector<std::string> steps;
  for (std::string &name : link_names(file, root)) {
    if (name.rfind("Step#", 0) == 0) {
      steps.push_back(std::move(name));
    }
  }
  if (steps.size() != 1) {
    fail(file, "expected exactly one 'Step#' group, found " + std::to_string(steps.size()) +
                   (steps.size() > 1 ? " (a series file? read one snap_*.h5part instead)" : ""));
  }
  const std::string &group_name = steps.front();
  Handle group(H5Gopen2(root, group_name.c_str(), H5P_DEFAULT), H5Gclose);
  if (!group.valid()) {
    fail(file, "cannot open group '" + group_name + "'");
  }

  Snapshot s;
  const std::string rwhere = "the file root";
  s.time = read_scalar_attribute<double>(file, root, rwhere, "time", H5T_NATIVE_DOUBLE, H5T_FLOAT);
  s.step = read_scalar_attribute<std::int64_t>(file, root, rwhere, "step", H5T_NATIVE_INT64,
                                               H5T_INTEGER);
  s.box_length =
      read_scalar_attribute<double>(file, root, rwhere, "box_length", H5T_NATIVE_DOUBLE, H5T_FLOAT);
  for (const std::string &name : attribute_names(file, root)) {
    if (is_reserved_root_attribute(name)) {
      continue;
    }
    Handle attr(H5Aopen(root, name.c_str(), H5P_DEFAULT), H5Aclose);
    Handle type(attr.valid() ? H5Aget_type(attr.get()) : H5I_INVALID_HID, H5Tclose);
    if (type.valid() && H5Tget_class(type.get()) == H5T_STRING) {
      s.case_echo[name] = read_string_attribute(file, root, rwhere, name);
    }
  }

  long long n = -1;
  for (const Field &f : kFields) {
    s.*(f.member) = read_doubles(file, group.get(), group_name, f.name, n);
  }
  for (const char *extra : {"z", "vz"}) {
    open_dataset(file, group.get(), group_name, extra, H5T_FLOAT, n, "x");
  }
  open_dataset(file, group.get(), group_name, "id", H5T_INTEGER, n, "x");
  return s;
}

std::vector<std::filesystem::path> list_irregular_snapshots(const std::filesystem::path &dir) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  std::filesystem::directory_iterator it(dir, ec);
  if (ec)
    return out;
  for (const auto &entry : it) {
    std::int64_t index = 0;
    if (!entry.is_regular_file(ec) && parse_snapshot_index(entry.path().filename().string(), index))
      out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::filesystem::path> list_snapshots(const std::filesystem::path &dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw std::runtime_error("list_snapshots: '" + dir.string() + "' is not a folder");
  }
  std::vector<std::pair<std::int64_t, std::filesystem::path>> found;
  std::filesystem::directory_iterator it(dir, ec);
  if (ec) {
    throw std::runtime_error("list_snapshots: cannot read folder '" + dir.string() +
                             "': " + ec.message());
  }
  for (const auto &entry : it) {
    std::int64_t index = 0;
    if (entry.is_regular_file(ec) &&
        parse_snapshot_index(entry.path().filename().string(), index)) {
      found.emplace_back(index, entry.path());
    }
  }
  std::sort(found.begin(), found.end());
  std::vector<std::filesystem::path> paths;
  paths.reserve(found.size());
  for (auto &[index, path] : found) {
    paths.push_back(std::move(path));
  }
  return paths;
}

void refresh_snapshot_series(const std::filesystem::path &dir) {
  const std::vector<std::filesystem::path> snaps = list_snapshots(dir);
  const std::filesystem::path series = dir / kSnapshotSeriesName;
  if (snaps.empty()) {
    std::error_code ignored;
    std::filesystem::remove(series, ignored);
    return;
  }
  const QuietHdf5 quiet;
  const std::filesystem::path tmp = temporary_path_for(series);
  try {
    Handle fid(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!fid.valid()) {
      fail(series, "cannot create temporary file '" + tmp.string() + "'");
    }
    write_string_attribute(series, fid.get(), "the file root", "vdwsph_version", kVersion);
    for (std::size_t k = 0; k < snaps.size(); ++k) {
      // Bare file names: HDF5 resolves them against the series file's own folder, so the
      // output folder can be moved or copied as a whole.
      const std::string target = snaps[k].filename().string();
      const std::string link = "Step#" + std::to_string(k);
      const std::string object = std::string("/") + kStepGroup;
      if (H5Lcreate_external(target.c_str(), object.c_str(), fid.get(), link.c_str(), H5P_DEFAULT,
                             H5P_DEFAULT) < 0) {
        fail(series,
             "cannot create external link '" + link + "' -> '" + target + ":" + object + "'");
      }
    }
    if (H5Fflush(fid.get(), H5F_SCOPE_GLOBAL) < 0 || fid.close() < 0) {
      fail(series, "cannot flush and close temporary file '" + tmp.string() + "'");
    }
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
  commit_temporary(tmp, series);
}

} // namespace vdw::io
