// Restart file writer/reader on the HDF5 C API; layout in checkpoint.hpp.
#include "vdwsph/io/checkpoint.hpp"

#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/io/sha256.hpp"

#include "hdf5_handles.hpp"

#include <hdf5.h>

#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace vdw::io {

namespace {

constexpr const char *kFormat = "vdwsph-checkpoint";
constexpr std::int64_t kFormatVersion = 3;
constexpr std::int64_t kFormatVersionWithoutSnapshots = 2; // no snapshot_sha256 (still read)
constexpr const char *kVersion = "0.1.0";

using hdf5::Handle;
using hdf5::QuietHdf5;

std::string joined_lines(const std::vector<std::string> &lines) {
  std::string s;
  for (const auto &l : lines)
    s += l + "\n";
  return s;
}

// SHA-256 of everything read_checkpoint returns, each item tagged with its name and numbers in
// the machine's byte order (little-endian on every machine vdwsph builds for).
std::string content_digest(const Checkpoint &c) {
  Sha256 h;
  const auto tag = [&](std::string_view name) {
    h.update(name);
    h.update("=", 1);
  };
  const auto i64 = [&](std::string_view name, std::int64_t v) {
    tag(name);
    h.update(&v, sizeof v);
  };
  const auto f64 = [&](std::string_view name, double v) {
    tag(name);
    h.update(&v, sizeof v);
  };
  const auto text = [&](std::string_view name, const std::string &v) {
    i64(name, static_cast<std::int64_t>(v.size()));
    h.update(v);
  };
  const auto doubles = [&](std::string_view name, const std::vector<double> &v) {
    i64(name, static_cast<std::int64_t>(v.size()));
    h.update(v.data(), v.size() * sizeof(double));
  };
  text("case_toml", c.case_toml);
  i64("output_step", c.output_step);
  i64("snapshots", c.snapshots);
  i64("diagnostics_rows", c.diagnostics_rows);
  i64("restarts", c.restarts);
  i64("interrupted", c.interrupted ? 1 : 0);
  f64("wall_seconds", c.wall_seconds);
  i64("neighbor_list_builds", c.neighbor_list_builds);
  i64("neighbor_list_builds_grown", c.neighbor_list_builds_grown);
  const IntegratorStats &s = c.stats;
  i64("steps", s.steps);
  i64("rhs_evaluations", s.rhs_evaluations);
  i64("rejected_steps", s.rejected_steps);
  i64("convergence_failures", s.convergence_failures);
  f64("dt_min", s.dt_min);
  f64("dt_max", s.dt_max);
  f64("dt_mean", s.dt_mean);
  f64("stats_wall_seconds", s.wall_seconds);
  f64("rhs_wall_seconds", s.rhs_wall_seconds);
  const IntegratorCheckpoint &ic = c.integrator;
  text("name", ic.integrator);
  f64("t", ic.t);
  f64("internal_t", ic.internal_t);
  f64("next_dt", ic.next_dt);
  i64("step_count", ic.step_count);
  doubles("y", ic.y);
  doubles("rates", ic.rates);
  if (c.snapshot_sha256)
    text("snapshot_sha256", joined_lines(*c.snapshot_sha256));
  return h.hex_digest();
}

class Writer {
public:
  explicit Writer(std::filesystem::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string &what) const {
    throw std::runtime_error("checkpoint '" + file_.string() + "': cannot write " + what);
  }

  Handle group(hid_t parent, const char *name) const {
    Handle g(H5Gcreate2(parent, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!g.valid())
      fail(std::string("group '") + name + "'");
    return g;
  }

  void scalar(hid_t loc, const char *name, hid_t file_type, hid_t mem_type,
              const void *value) const {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle attr(H5Acreate2(loc, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (!space.valid() || !attr.valid() || H5Awrite(attr.get(), mem_type, value) < 0)
      fail(std::string("attribute '") + name + "'");
  }
  void number(hid_t loc, const char *name, double v) const {
    scalar(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v);
  }
  void integer(hid_t loc, const char *name, std::int64_t v) const {
    scalar(loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &v);
  }
  Handle string_type(const std::string &value) const {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    if (!type.valid() || H5Tset_size(type.get(), value.size() + 1) < 0 ||
        H5Tset_strpad(type.get(), H5T_STR_NULLTERM) < 0 ||
        H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0)
      fail("a string type");
    return type;
  }
  void text(hid_t loc, const char *name, const std::string &value) const {
    Handle type = string_type(value);
    scalar(loc, name, type.get(), type.get(), value.c_str());
  }
  // A string of any length (attributes hold at most 64 KiB).
  void text_dataset(hid_t loc, const char *name, const std::string &value) const {
    Handle type = string_type(value);
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle ds(H5Dcreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
              H5Dclose);
    if (!ds.valid() ||
        H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, value.c_str()) < 0)
      fail(std::string("dataset '") + name + "'");
  }
  void doubles(hid_t loc, const char *name, const std::vector<double> &v) const {
    const hsize_t n = v.size();
    Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
    Handle plist(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    // Fletcher-32 needs a chunked layout (one chunk: the whole vector); HDF5 verifies the sum on
    // every read.
    if (!space.valid() || !plist.valid() ||
        (n > 0 && (H5Pset_chunk(plist.get(), 1, &n) < 0 || H5Pset_fletcher32(plist.get()) < 0)))
      fail(std::string("dataset '") + name + "' (layout)");
    Handle ds(
        H5Dcreate2(loc, name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
        H5Dclose);
    if (!ds.valid() || (n > 0 && H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL,
                                          H5P_DEFAULT, v.data()) < 0))
      fail(std::string("dataset '") + name + "'");
  }

private:
  std::filesystem::path file_;
};

class Reader {
public:
  explicit Reader(std::filesystem::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string &what) const {
    throw std::runtime_error("checkpoint '" + file_.string() + "': " + what +
                             " (not a vdwsph checkpoint, or a damaged one)");
  }

  Handle group(hid_t parent, const char *name) const {
    if (H5Lexists(parent, name, H5P_DEFAULT) <= 0)
      fail(std::string("missing group '") + name + "'");
    Handle g(H5Gopen2(parent, name, H5P_DEFAULT), H5Gclose);
    if (!g.valid())
      fail(std::string("cannot open group '") + name + "'");
    return g;
  }

  Handle attribute(hid_t loc, const char *name, H5T_class_t cls) const {
    if (H5Aexists(loc, name) <= 0)
      fail(std::string("missing attribute '") + name + "'");
    Handle attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
    Handle space(attr.valid() ? H5Aget_space(attr.get()) : H5I_INVALID_HID, H5Sclose);
    Handle type(attr.valid() ? H5Aget_type(attr.get()) : H5I_INVALID_HID, H5Tclose);
    if (!space.valid() || !type.valid() || H5Sget_simple_extent_npoints(space.get()) != 1 ||
        H5Tget_class(type.get()) != cls)
      fail(std::string("attribute '") + name + "' is not a single value of the expected type");
    return attr;
  }
  double number(hid_t loc, const char *name) const {
    Handle a = attribute(loc, name, H5T_FLOAT);
    double v = 0.0;
    if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v) < 0)
      fail(std::string("cannot read attribute '") + name + "'");
    return v;
  }
  std::int64_t integer(hid_t loc, const char *name) const {
    Handle a = attribute(loc, name, H5T_INTEGER);
    std::int64_t v = 0;
    if (H5Aread(a.get(), H5T_NATIVE_INT64, &v) < 0)
      fail(std::string("cannot read attribute '") + name + "'");
    return v;
  }
  // Fixed-length strings, as Writer writes them.
  std::string read_string(hid_t obj, hid_t type, bool is_attribute, const char *name) const {
    const std::size_t size = H5Tget_size(type);
    if (H5Tget_class(type) != H5T_STRING || H5Tis_variable_str(type) != 0 || size == 0)
      fail(std::string("'") + name + "' is not a fixed-length string");
    std::string buf(size, '\0');
    const herr_t rc = is_attribute ? H5Aread(obj, type, buf.data())
                                   : H5Dread(obj, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data());
    if (rc < 0)
      fail(std::string("cannot read '") + name + "'");
    buf.resize(std::strlen(buf.c_str()));
    return buf;
  }
  std::string text(hid_t loc, const char *name) const {
    Handle a = attribute(loc, name, H5T_STRING);
    Handle type(H5Aget_type(a.get()), H5Tclose);
    return read_string(a.get(), type.get(), true, name);
  }
  Handle dataset(hid_t loc, const char *name) const {
    if (H5Lexists(loc, name, H5P_DEFAULT) <= 0)
      fail(std::string("missing dataset '") + name + "'");
    Handle ds(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose);
    if (!ds.valid())
      fail(std::string("cannot open dataset '") + name + "'");
    return ds;
  }
  std::string text_dataset(hid_t loc, const char *name) const {
    Handle ds = dataset(loc, name);
    Handle type(H5Dget_type(ds.get()), H5Tclose);
    Handle space(H5Dget_space(ds.get()), H5Sclose);
    if (!type.valid() || !space.valid() || H5Sget_simple_extent_npoints(space.get()) != 1)
      fail(std::string("dataset '") + name + "' is not a single string");
    return read_string(ds.get(), type.get(), false, name);
  }
  std::vector<double> doubles(hid_t loc, const char *name) const {
    Handle ds = dataset(loc, name);
    Handle space(H5Dget_space(ds.get()), H5Sclose);
    Handle type(H5Dget_type(ds.get()), H5Tclose);
    if (!space.valid() || !type.valid() || H5Sget_simple_extent_ndims(space.get()) != 1 ||
        H5Tget_class(type.get()) != H5T_FLOAT || H5Tget_size(type.get()) != 8)
      fail(std::string("dataset '") + name + "' is not a 1-D array of float64");
    hsize_t n = 0;
    H5Sget_simple_extent_dims(space.get(), &n, nullptr);
    std::vector<double> v(static_cast<std::size_t>(n));
    if (n > 0 && H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      fail(std::string("cannot read dataset '") + name + "' (checksum mismatch?)");
    return v;
  }

private:
  std::filesystem::path file_;
};

void write_file(const std::filesystem::path &file, const std::filesystem::path &tmp,
                const Checkpoint &c) {
  const Writer w(file);
  Handle fid(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (!fid.valid())
    w.fail("its temporary file '" + tmp.string() + "'");
  {
    const hid_t root = fid.get();
    w.text(root, "format", kFormat);
    w.integer(root, "format_version",
              c.snapshot_sha256 ? kFormatVersion : kFormatVersionWithoutSnapshots);
    w.text(root, "vdwsph_version", kVersion);
    w.text(root, "content_sha256", content_digest(c));
    w.text_dataset(root, "case_toml", c.case_toml);

    Handle run = w.group(root, "run");
    w.integer(run.get(), "output_step", c.output_step);
    w.integer(run.get(), "snapshots", c.snapshots);
    w.integer(run.get(), "diagnostics_rows", c.diagnostics_rows);
    w.integer(run.get(), "restarts", c.restarts);
    w.integer(run.get(), "interrupted", c.interrupted ? 1 : 0);
    w.number(run.get(), "wall_seconds", c.wall_seconds);
    w.integer(run.get(), "neighbor_list_builds", c.neighbor_list_builds);
    w.integer(run.get(), "neighbor_list_builds_grown", c.neighbor_list_builds_grown);
    if (c.snapshot_sha256)
      w.text_dataset(run.get(), "snapshot_sha256", joined_lines(*c.snapshot_sha256));

    Handle st = w.group(root, "stats");
    const IntegratorStats &s = c.stats;
    w.integer(st.get(), "steps", s.steps);
    w.integer(st.get(), "rhs_evaluations", s.rhs_evaluations);
    w.integer(st.get(), "rejected_steps", s.rejected_steps);
    w.integer(st.get(), "convergence_failures", s.convergence_failures);
    w.number(st.get(), "dt_min", s.dt_min);
    w.number(st.get(), "dt_max", s.dt_max);
    w.number(st.get(), "dt_mean", s.dt_mean);
    w.number(st.get(), "wall_seconds", s.wall_seconds);
    w.number(st.get(), "rhs_wall_seconds", s.rhs_wall_seconds);

    Handle in = w.group(root, "integrator");
    const IntegratorCheckpoint &ic = c.integrator;
    w.text(in.get(), "name", ic.integrator);
    w.number(in.get(), "t", ic.t);
    w.number(in.get(), "internal_t", ic.internal_t);
    w.number(in.get(), "next_dt", ic.next_dt);
    w.integer(in.get(), "step_count", ic.step_count);
    w.doubles(in.get(), "y", ic.y);
    w.doubles(in.get(), "rates", ic.rates);
  }
  if (H5Fflush(fid.get(), H5F_SCOPE_GLOBAL) < 0 || fid.close() < 0)
    w.fail("(flush and close) its temporary file '" + tmp.string() + "'");
}

} // namespace

void write_checkpoint(const std::filesystem::path &file, const Checkpoint &c) {
  if (c.snapshot_sha256) {
    if (static_cast<std::int64_t>(c.snapshot_sha256->size()) != c.snapshots)
      throw std::runtime_error("checkpoint '" + file.string() + "': cannot write " +
                               std::to_string(c.snapshot_sha256->size()) +
                               " snapshot digests for " + std::to_string(c.snapshots) +
                               " snapshots");
    for (const auto &d : *c.snapshot_sha256)
      if (d.find('\n') != std::string::npos)
        throw std::runtime_error("checkpoint '" + file.string() +
                                 "': a snapshot digest holds a line break");
  }
  const QuietHdf5 quiet;
  const std::filesystem::path tmp = temporary_path_for(file);
  try {
    write_file(file, tmp, c);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
  commit_temporary(tmp, file);
}

Checkpoint read_checkpoint(const std::filesystem::path &file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw std::runtime_error("checkpoint '" + file.string() + "': no such file");
  const QuietHdf5 quiet;
  const Reader r(file);
#if H5_VERSION_GE(1, 12, 0)
  const bool hdf5 = H5Fis_accessible(file.c_str(), H5P_DEFAULT) > 0; // H5Fis_hdf5: deprecated
#else
  const bool hdf5 = H5Fis_hdf5(file.c_str()) > 0;
#endif
  if (!hdf5)
    r.fail("not an HDF5 file");
  Handle fid(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!fid.valid())
    r.fail("cannot open as HDF5");
  const hid_t root = fid.get();
  if (r.text(root, "format") != kFormat)
    r.fail(std::string("attribute 'format' is not '") + kFormat + "'");
  const std::int64_t version = r.integer(root, "format_version");
  if (version != kFormatVersion && version != kFormatVersionWithoutSnapshots)
    throw std::runtime_error("checkpoint '" + file.string() + "': format version " +
                             std::to_string(version) + "; this vdwsph reads versions " +
                             std::to_string(kFormatVersionWithoutSnapshots) + " and " +
                             std::to_string(kFormatVersion) +
                             " (version 1 carries no content checksum): start the run anew");
  const std::string stored_digest = r.text(root, "content_sha256");

  Checkpoint c;
  c.case_toml = r.text_dataset(root, "case_toml");

  Handle run = r.group(root, "run");
  c.output_step = r.integer(run.get(), "output_step");
  c.snapshots = r.integer(run.get(), "snapshots");
  c.diagnostics_rows = r.integer(run.get(), "diagnostics_rows");
  c.restarts = r.integer(run.get(), "restarts");
  c.interrupted = r.integer(run.get(), "interrupted") != 0;
  c.wall_seconds = r.number(run.get(), "wall_seconds");
  c.neighbor_list_builds = r.integer(run.get(), "neighbor_list_builds");
  c.neighbor_list_builds_grown = r.integer(run.get(), "neighbor_list_builds_grown");
  if (c.output_step < 0 || c.snapshots < 0 || c.diagnostics_rows < 0 || c.restarts < 0)
    r.fail("a negative counter in group 'run'");
  if (version == kFormatVersion) {
    std::vector<std::string> digests;
    std::istringstream lines(r.text_dataset(run.get(), "snapshot_sha256"));
    for (std::string line; std::getline(lines, line);)
      digests.push_back(line);
    if (static_cast<std::int64_t>(digests.size()) != c.snapshots)
      r.fail("dataset 'run/snapshot_sha256' holds " + std::to_string(digests.size()) +
             " digests for " + std::to_string(c.snapshots) + " snapshots");
    c.snapshot_sha256 = std::move(digests);
  }

  Handle st = r.group(root, "stats");
  IntegratorStats &s = c.stats;
  s.steps = r.integer(st.get(), "steps");
  s.rhs_evaluations = r.integer(st.get(), "rhs_evaluations");
  s.rejected_steps = r.integer(st.get(), "rejected_steps");
  s.convergence_failures = r.integer(st.get(), "convergence_failures");
  s.dt_min = r.number(st.get(), "dt_min");
  s.dt_max = r.number(st.get(), "dt_max");
  s.dt_mean = r.number(st.get(), "dt_mean");
  s.wall_seconds = r.number(st.get(), "wall_seconds");
  s.rhs_wall_seconds = r.number(st.get(), "rhs_wall_seconds");

  Handle in = r.group(root, "integrator");
  IntegratorCheckpoint &ic = c.integrator;
  ic.integrator = r.text(in.get(), "name");
  ic.t = r.number(in.get(), "t");
  ic.internal_t = r.number(in.get(), "internal_t");
  ic.next_dt = r.number(in.get(), "next_dt");
  ic.step_count = r.integer(in.get(), "step_count");
  ic.y = r.doubles(in.get(), "y");
  ic.rates = r.doubles(in.get(), "rates");
  const std::string digest = content_digest(c);
  if (digest != stored_digest)
    r.fail("its content (case_toml, counters, statistics, state) does not match its checksum "
           "content_sha256 (stored " +
           stored_digest + ", computed " + digest + "): it was changed after vdwsph wrote it");
  return c;
}

} // namespace vdw::io
