// The time integrators a case can name (time.integrator): the one table that the case parser,
// the integrator factory, the run checks and `vdwsph integrators` read. A new integrator is a new
// enumerator, a new row here and a branch in make_integrator.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace vdw {

enum class Integrator { VerletPC, Erk, CvodeAdams, CvodeBdf };

// How an integrator chooses its step.
enum class StepControl {
  Fixed,           // time.dt every step
  FixedOrAdaptive, // time.dt, or error-controlled with time.adaptive = true
  Adaptive,        // error-controlled (time.rtol, time.atol_*); time.dt is the first step
};

struct IntegratorInfo {
  Integrator id;
  std::string_view name;        // the value of time.integrator
  std::string_view description; // one line for `vdwsph integrators`
  StepControl steps;
};

inline constexpr std::array<IntegratorInfo, 4> kIntegrators{{
    {Integrator::VerletPC, "verlet-pc",
     "velocity Verlet predictor-corrector, order 2 (the paper's)", StepControl::Fixed},
    {Integrator::Erk, "erk", "ARKODE ERKStep with the Butcher table time.erk_table",
     StepControl::FixedOrAdaptive},
    {Integrator::CvodeAdams, "cvode-adams",
     "CVODE Adams-Moulton, fixed-point iteration (time.anderson_depth)", StepControl::Adaptive},
    {Integrator::CvodeBdf, "cvode-bdf", "CVODE BDF, Newton + matrix-free GMRES",
     StepControl::Adaptive},
}};

const IntegratorInfo &integrator_info(Integrator id);
std::string_view integrator_name(Integrator id);
// The integrator called `name`, or nothing when the table has no such name.
std::optional<Integrator> find_integrator(std::string_view name);
// The table's names in order, comma-separated: "verlet-pc, erk, cvode-adams, cvode-bdf".
std::string integrator_names();
// True when every step is time.dt: a Fixed integrator, or FixedOrAdaptive without adaptivity.
bool fixed_step(Integrator id, bool adaptive);

} // namespace vdw
