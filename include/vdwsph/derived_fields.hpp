// Fields recomputed from the state at every right-hand-side evaluation (never carried between
// calls, so that f(t, y) is a pure function). Structure of arrays, one entry per particle;
// tensors are stored by component. Sized once; no allocation per call after the first.
#pragma once

#include <vector>

namespace vdw {

struct DerivedFields {
  // Density and adaptive kernel estimation (Eqs. 10, 23, 24).
  std::vector<double> rho_pilot;   // Eq. 10 with h0
  std::vector<double> lambda;      // Eq. 23 bandwidth factor
  std::vector<double> h, H;        // adapted short and long smoothing lengths
  std::vector<double> rho;         // Eq. 10 with h_ij
  std::vector<double> rho_long;    // Eq. 10 with H_ij (cohesion, Korteweg)
  double log_geometric_mean = 0.0; // Eq. 24

  // Per-particle equation of state (Eqs. 7, 8).
  std::vector<double> T, p_rep;

  // Gradients (Eqs. 14, 15 and the Korteweg operators).
  std::vector<double> dvx_dx, dvx_dy, dvy_dx, dvy_dy; // (grad v)^{ab} = d v^a / d x^b
  std::vector<double> dT_dx, dT_dy;
  std::vector<double> drho_dx, drho_dy, lap_rho; // of rho_long, with H
  // sum_j m_j r_ij W'(r_ij, h_ij), of the pressure factor S_i (terms/pressure_factor.hpp); zero
  // unless kernel.renormalize_pressure.
  std::vector<double> pressure_factor_sum;

  // Stresses: T' = -p_rep I + viscous (Eq. 4 with T' = T - alpha rho^2 I), Korteweg (Eq. 6).
  std::vector<double> sxx, sxy, syy;
  std::vector<double> kxx, kxy, kyy;

  void resize(std::size_t n);
};

} // namespace vdw
