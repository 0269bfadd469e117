// Global diagnostics and their CSV time series; equations in diagnostics_csv.hpp.
#include "vdwsph/io/diagnostics_csv.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

namespace vdw::io {

namespace {

// Neumaier's compensated sum: error bounded by ~2 eps |sum| instead of ~N eps sum |terms|.
class CompensatedSum {
public:
  void add(double v) {
    const double t = sum_ + v;
    if (std::abs(sum_) >= std::abs(v)) {
      c_ += (sum_ - t) + v;
    } else {
      c_ += (v - t) + sum_;
    }
    sum_ = t;
  }
  double value() const { return sum_ + c_; }

private:
  double sum_ = 0.0;
  double c_ = 0.0;
};

void append_number(std::string &out, double v) {
  char buf[40];
  const int len = std::snprintf(buf, sizeof buf, "%.17g", v);
  out.append(buf, static_cast<std::size_t>(len));
}

} // namespace

DiagnosticsRow compute_diagnostics(const Snapshot &s) {
  const std::size_t n = s.x.size();
  const std::array<std::pair<const char *, const std::vector<double> *>, 7> fields = {
      {{"vx", &s.vx},
       {"vy", &s.vy},
       {"mass", &s.mass},
       {"u", &s.u},
       {"rho", &s.rho},
       {"T", &s.T},
       {"h", &s.h}}};
  for (const auto &[name, v] : fields) {
    if (v->size() != n) {
      throw std::invalid_argument("compute_diagnostics: Snapshot field '" + std::string(name) +
                                  "' has " + std::to_string(v->size()) + " entries but 'x' has " +
                                  std::to_string(n));
    }
  }

  DiagnosticsRow r;
  r.t = s.time;
  r.step = s.step;
  CompensatedSum ek, ei, px, py, mt, m;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.rho_min = r.T_min = r.h_min = n > 0 ? std::numeric_limits<double>::infinity() : nan;
  r.rho_max = r.T_max = r.h_max = n > 0 ? -std::numeric_limits<double>::infinity() : nan;
  for (std::size_t i = 0; i < n; ++i) {
    const double mi = s.mass[i];
    ek.add(0.5 * mi * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]));
    ei.add(mi * s.u[i]);
    px.add(mi * s.vx[i]);
    py.add(mi * s.vy[i]);
    mt.add(mi * s.T[i]);
    m.add(mi);
    r.rho_min = std::min(r.rho_min, s.rho[i]);
    r.rho_max = std::max(r.rho_max, s.rho[i]);
    r.T_min = std::min(r.T_min, s.T[i]);
    r.T_max = std::max(r.T_max, s.T[i]);
    r.h_min = std::min(r.h_min, s.h[i]);
    r.h_max = std::max(r.h_max, s.h[i]);
  }
  r.E_kinetic = ek.value();
  r.E_internal = ei.value();
  r.E_total = r.E_kinetic + r.E_internal;
  r.Px = px.value();
  r.Py = py.value();
  r.T_mean = n > 0 ? mt.value() / m.value() : nan;
  return r;
}

const std::string &diagnostics_csv_header() {
  static const std::string header =
      "t,step,E_kinetic,E_internal,E_total,Px,Py,rho_min,rho_max,T_mean,T_min,T_max,h_min,h_max";
  return header;
}

DiagnosticsCsv::DiagnosticsCsv(const std::filesystem::path &dir, Mode mode)
    : path_(dir / "diagnostics.csv") {
  bool write_header = true;
  if (mode == Mode::Append) {
    std::error_code ec;
    if (std::filesystem::exists(path_, ec) && std::filesystem::file_size(path_, ec) > 0 && !ec) {
      std::ifstream in(path_);
      std::string first;
      std::getline(in, first);
      if (first != diagnostics_csv_header()) {
        throw std::runtime_error("DiagnosticsCsv: '" + path_.string() +
                                 "' starts with a different header ('" + first + "'); expected '" +
                                 diagnostics_csv_header() + "'");
      }
      write_header = false;
    }
  }
  out_.open(path_, mode == Mode::Append ? std::ios::app : std::ios::trunc);
  if (!out_) {
    throw std::runtime_error("DiagnosticsCsv: cannot open '" + path_.string() + "' for writing");
  }
  if (write_header) {
    out_ << diagnostics_csv_header() << '\n' << std::flush;
    if (!out_) {
      throw std::runtime_error("DiagnosticsCsv: cannot write the header of '" + path_.string() +
                               "'");
    }
  }
}

void DiagnosticsCsv::append(const DiagnosticsRow &r) {
  std::string line;
  line.reserve(14 * 26);
  const std::array<double, 12> values = {r.E_kinetic, r.E_internal, r.E_total, r.Px,
                                         r.Py,        r.rho_min,    r.rho_max, r.T_mean,
                                         r.T_min,     r.T_max,      r.h_min,   r.h_max};
  append_number(line, r.t);
  line += ',';
  line += std::to_string(r.step);
  for (double v : values) {
    line += ',';
    append_number(line, v);
  }
  line += '\n';
  errno = 0;
  out_ << line << std::flush;
  if (!out_) {
    throw std::runtime_error("DiagnosticsCsv: cannot append a row to '" + path_.string() + "'" +
                             (errno ? std::string(": ") + std::strerror(errno) : ""));
  }
}

} // namespace vdw::io
