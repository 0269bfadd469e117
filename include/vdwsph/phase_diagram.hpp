// `vdwsph phase-diagram`: the binodal and spinodal of a van der Waals fluid given by its three
// constants, with the input checked before anything is computed.
#pragma once

#include "vdwsph/eos.hpp"

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace vdw {

struct PhaseDiagramRequest {
  std::vector<std::string> sets;    // "fluid.kB=..", "fluid.alpha=..", "fluid.beta=.." only
  std::optional<std::string> T_min; // --T-min as typed; absent: 0.2 T_c / (32/27), 0.2 by default
  int points = 60;                  // rows per curve of --csv
  bool csv = false;
};

// The allowed --T-min, as fractions of the fluid's critical temperature: below 0.01 T_c the vapor
// density exp(-L/(kB T)) underflows, and the text table ends at 0.999 T_c.
inline constexpr double kPhaseDiagramTminLow = 0.01, kPhaseDiagramTminHigh = 0.99;

// The fluid of the --set overrides. Throws CaseError naming the option or key, the value and the
// allowed range (a key other than the three constants, a constant that is not a finite number
// > 0, or constants whose critical point is not a normal double).
VanDerWaals phase_diagram_fluid(const std::vector<std::string> &sets);

// Validates the request (CaseError as above; --T-min within [0.01 T_c, 0.99 T_c]) and writes the
// table, or with csv the CSV of write_phase_diagram_csv, to `out`.
void write_phase_diagram(const PhaseDiagramRequest &request, std::ostream &out);

} // namespace vdw
