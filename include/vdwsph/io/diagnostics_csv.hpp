// Global diagnostics of a snapshot and their CSV time series `<dir>/diagnostics.csv`.
//
//   E_kinetic  = sum_i m_i |v_i|^2 / 2
//   E_internal = sum_i m_i U_i          (U: specific vdW internal energy, paper Eq. 8; it holds the
//                                        cohesive -alpha rho term, so no separate potential)
//   E_total    = E_kinetic + E_internal (conserved by the adiabatic equations, Eqs. 3-4)
//   P          = sum_i m_i v_i          (conserved by the symmetric SPH forces)
//   T_mean     = sum_i m_i T_i / sum_i m_i
// Sums are compensated (Neumaier) so that their round-off stays near one ulp of the result,
// well below the drift that a conservation check looks for.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "vdwsph/snapshot.hpp"

namespace vdw::io {

struct DiagnosticsRow {
  double t = 0.0;
  std::int64_t step = 0;
  double E_kinetic = 0.0;
  double E_internal = 0.0;
  double E_total = 0.0;
  double Px = 0.0;
  double Py = 0.0;
  double rho_min = 0.0;
  double rho_max = 0.0;
  double T_mean = 0.0;
  double T_min = 0.0;
  double T_max = 0.0;
  double h_min = 0.0;
  double h_max = 0.0;
};

// Throws std::invalid_argument when vx, vy, mass, u, rho, T or h differ in length from x (names
// the field). With no particle the sums are 0 and the extrema and T_mean are NaN.
DiagnosticsRow compute_diagnostics(const Snapshot &s);

// "t,step,E_kinetic,E_internal,E_total,Px,Py,rho_min,rho_max,T_mean,T_min,T_max,h_min,h_max"
const std::string &diagnostics_csv_header();

// Appends one row per call to `<dir>/diagnostics.csv`, flushed at once so that a plot of a
// running or killed simulation sees every finished row. Numbers use %.17g (exact doubles).
class DiagnosticsCsv {
public:
  // Truncate: start a new file with the header. Append (restarts): keep existing rows; the header
  // is written only if the file is new or empty, and an existing header must match exactly.
  enum class Mode { Truncate, Append };

  // Throws std::runtime_error naming the file when it cannot be opened or, in Append mode, when
  // its first line is not the expected header.
  explicit DiagnosticsCsv(const std::filesystem::path &dir, Mode mode = Mode::Truncate);

  void append(const DiagnosticsRow &row);
  const std::filesystem::path &path() const { return path_; }

private:
  std::filesystem::path path_;
  std::ofstream out_;
};

} // namespace vdw::io
