// A scene: the case file (TOML) turned into a validated, typed configuration.
//
// Every key has an explicit default (cases/README.md documents meaning and unit). Unknown keys,
// wrong types and out-of-range values raise CaseError, whose message names the file, line, key,
// the value given and what is allowed. `--set section.key=value` overrides use the same checks.
#pragma once

#include "vdwsph/health_limits.hpp"
#include "vdwsph/integrators/integrator_names.hpp"
#include "vdwsph/model.hpp"

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace vdw {

class CaseError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

struct LatticeSpec {
  int nx = 30, ny = 30;
  double spacing = 0.78; // Δx = Δy
  double jitter = 0.0;   // uniform displacement, fraction of the spacing (0: regular lattice)
  std::uint64_t seed = 1;
};

struct TimeSpec {
  Integrator integrator = Integrator::VerletPC; // time.integrator, a name of kIntegrators
  double dt = 0.005; // fixed step (verlet-pc, erk); initial step when adaptive
  double t_end = 300.0;
  std::string erk_table = "ARKODE_DORMAND_PRINCE_7_4_5";
  bool adaptive = false; // erk: error-controlled steps (cvode is always adaptive)
  double rtol = 1e-6;
  double atol_position = 1e-6, atol_velocity = 1e-6, atol_energy = 1e-6;
  long max_steps = 1000000; // per output interval (SUNDIALS back ends)
  // cvode-adams: vectors of Anderson acceleration in its fixed-point iteration (0: plain).
  long anderson_depth = 0;
};

struct OutputSpec {
  double snapshot_every = 10.0;
  double diagnostics_every = 0.5;
  bool splash = true;
  bool analyze = true; // analyze the last snapshot at the end of `vdwsph run`
  bool plots = true;
};

// Stop a run once its drop is in equilibrium (docs/equilibrium.md;
// vdwsph/analysis/equilibrium.hpp).
struct EquilibriumSpec {
  bool enabled = false;          // check the criterion (and record when it is met)
  bool stop = true;              // end the run at the first time the criterion is met
  double check_every = 5.0;      // analysis interval (a multiple of output.diagnostics_every)
  double window = 50.0;          // the criterion must hold over the last `window` time units
  double kinetic_tol = 1e-4;     // E_kinetic / (M kB T_mean) at every sample of the window
  double temperature_tol = 0.01; // |T_l - T_v| / T_l at every sample
  double drift_T = 0.005;        // (max - min) / mean of T_l over the window
  double drift_rho = 0.005;      // the same for rho_l
  double drift_R = 0.01;         // the same for the equimolar radius R
  double drift_rho_vapor = 0.01; // the same for rho_v (the vapor ring's SPH mean)
};

struct Case {
  std::filesystem::path file;
  std::string name = "drop";
  std::string description;
  Model model;
  double mass = 0.8; // particle mass m (all particles equal)
  double T0 = 0.5;   // initial temperature
  LatticeSpec lattice;
  TimeSpec time;
  OutputSpec output;
  EquilibriumSpec equilibrium;
  HealthLimits health; // health.pair_floor, health.pair_dwell; the rest fixed (docs/stability.md)
  // Every key with its effective value, "section.key" -> TOML text; echoed into every output.
  std::map<std::string, std::string> echo;

  double initial_density() const { return mass / (lattice.spacing * lattice.spacing); }
};

// Parses `file`, applies `overrides` ("section.key=value"; a bare word is taken as a string),
// validates, and returns the case. Throws CaseError.
Case load_case(const std::filesystem::path &file, const std::vector<std::string> &overrides = {});

// The text of an input file (case or sweep file, `what` in messages). Throws CaseError naming
// the file when it is missing, a directory, not a regular file (e.g. /dev/zero) or larger than
// kMaxInputFileBytes.
inline constexpr std::size_t kMaxInputFileBytes = 1 << 20;
std::string read_input_file(const std::filesystem::path &file, const std::string &what);

// The same from TOML text (the name is used in messages).
Case parse_case(const std::string &toml_text, const std::string &source_name,
                const std::vector<std::string> &overrides = {});

// The effective case as TOML text (all keys, defaults included); the second form from an echo
// ("section.key" -> TOML text, as Case::echo and every snapshot hold it), for parse_case.
std::string to_toml(const Case &c);
std::string to_toml(const std::map<std::string, std::string> &echo);

// True when `stored` (a case.toml an earlier vdwsph wrote, perhaps without keys added since,
// which take their defaults) gives the effective case `expected` (a to_toml text). A stored text
// that does not parse is not the same case.
bool same_effective_case(const std::string &stored, const std::string &expected);
// The same, except for case.name and case.description, which change no result: a run folder
// copied from a sweep of another name (or from a plain `vdwsph run`) holds the same drop.
bool same_physical_case(const std::string &stored, const std::string &expected);

} // namespace vdw
