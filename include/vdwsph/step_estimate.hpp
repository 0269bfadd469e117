// Explicit step-size estimates of a state (docs/stability.md), minimum over particles, with h the
// short smoothing length (Lucy support radius):
//   tau_CFL  = h / (c_s + |v|),  c_s^2 = (dp/drho)_s (eos.hpp; 0 inside the adiabatic spinodal)
//   tau_visc = h^2 rho / eta         (momentum diffusion, nu = eta / rho)
//   tau_cond = h^2 rho c_v / kappa   (heat diffusion, Eq. 12; c_v = kB)
// The binding one is the smallest of 0.3 tau_CFL, 0.125 tau_visc, 0.125 tau_cond (the customary
// SPH coefficients). Used by the stability study and by run_case's warning for a large fixed dt.
#pragma once

#include "vdwsph/model.hpp"
#include "vdwsph/snapshot.hpp"

#include <cstdint>
#include <string>

namespace vdw {

struct Estimates {
  double t = 0.0;
  double tau_cfl = 0.0, tau_visc = 0.0, tau_cond = 0.0;
  std::int64_t i_cfl = -1, i_visc = -1, i_cond = -1;
  std::string binding;
  // min(0.3 tau_CFL, 0.125 tau_visc, 0.125 tau_cond)
  double dt_estimate() const;
};

Estimates explicit_estimates(const Snapshot &s, const Model &m);

} // namespace vdw
