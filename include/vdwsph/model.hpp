// The physical model of one scene: constants and which terms are on. Built from a case file;
// the right-hand side reads nothing else. A term that is off is not computed.
#pragma once

#include "vdwsph/box.hpp"
#include "vdwsph/eos.hpp"
#include "vdwsph/kernel.hpp"

#include <limits>

namespace vdw {

struct AdkeParameters {
  bool enabled = true;
  double k = 0.9;          // Eq. 23 scale factor
  double epsilon = 0.6;    // Eq. 23 sensitivity, 0 <= epsilon <= 1
  double lambda_min = 0.0; // optional floor on lambda_i (0: none)
  double lambda_max = std::numeric_limits<double>::infinity(); // user cap; the box cap applies too
  // Reference density of Eq. 23: 0 takes the geometric mean g of the pilot densities of all
  // particles (Eq. 24, the paper's), which falls with the vapor fraction; > 0 fixes it.
  double reference_density = 0.0;
  // Smoothing length of the pilot sum rho~_i; 0: kernel.h0 (the paper's). In a vapor sparser than
  // h0 the pilot sum with h0 is mostly the particle's own term, so a longer pilot resolves it.
  double pilot_h = 0.0;
  // H_i = lambda_i H0 (true, the paper's) or H_i = H0: the range of the cohesion is physics, and
  // with scale_long_range = false it does not follow the numerical bandwidth.
  bool scale_long_range = true;
};

// Monaghan's artificial viscosity (terms/artificial_viscosity.hpp): not in the paper, off by
// default.
struct ArtificialViscosityParameters {
  bool enabled = false;
  double alpha = 1.0; // the linear (bulk) coefficient
  double beta = 2.0;  // the quadratic (von Neumann-Richtmyer) coefficient
};

// The discretization of Eq. 12's heat flux term (terms/heat_conduction.hpp, docs/deviations.md
// section 12): flux is Eq. 12 as printed, pairwise moves heat from hot to cold at any density.
enum class ConductionForm { flux, pairwise };

struct Model {
  PeriodicBox box{};
  VanDerWaals eos{};
  KernelType kernel = KernelType::lucy; // the paper's; kernel.hpp
  double h0 = 3.12; // short smoothing length at t = 0 (the kernel's support radius)
  double H0 = 6.24; // long range for cohesion and the Korteweg tensor
  AdkeParameters adke{};

  double eta = 1.0;                                      // shear viscosity, Eq. 4
  double zeta = 0.1;                                     // bulk viscosity, Eq. 4
  double kappa = 5.0;                                    // heat conductivity, Eq. 5
  double K = 0.1;                                        // gradient energy coefficient, Eq. 6
  ConductionForm conduction_form = ConductionForm::flux; // the paper's

  bool viscosity = true;
  bool conduction = true;
  bool korteweg = true;
  bool cohesion = true;
  ArtificialViscosityParameters artificial_viscosity{};
  // The stress with p_rep / S_i, S_i the short kernel's pressure factor (not in the paper;
  // terms/pressure_factor.hpp). false: the paper's p_rep.
  bool renormalize_pressure = false;
  bool energy = true;        // false: isothermal at T_isothermal, no energy equation in the state
  double T_isothermal = 0.5; // used only when energy == false

  bool needs_long_range() const { return cohesion || korteweg; }
  // The pilot sum's smoothing length (AdkeParameters::pilot_h, or h0).
  double pilot_h() const { return adke.pilot_h > 0.0 ? adke.pilot_h : h0; }
  // Whether H_i = lambda_i H0 varies with ADKE's lambda_i.
  bool long_range_adapts() const { return adke.enabled && adke.scale_long_range; }
};

} // namespace vdw
