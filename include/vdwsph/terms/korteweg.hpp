// Korteweg capillary tensor (paper Eqs. 6 and 16):
//
//   K = K_g ( rho lap rho + |grad rho|^2 / 2 ) I  -  K_g grad rho (x) grad rho
//
// evaluated with the long-range density rho^H and its derivatives with W^H: grad rho^H from the
// difference gradient (Eq. 14 form), lap rho^H from the first-derivative-of-kernel Laplacian
// (corrected Eq. 18). The paper's Eqs. (20)-(22) instead rewrite grad rho grad rho through second
// derivatives; as printed they do not converge to -K_g d_k rho d_l rho (docs/deviations.md), so
// the product of the SPH gradients is used. div K = K_g rho grad(lap rho), the capillary force.
#pragma once

#include "vdwsph/terms/viscous_stress.hpp"

namespace vdw {

struct KortewegTensor {
  double K;

  // T: double, or Lanes for lane_count particles at once.
  template <class T> SymmetricTensorOf<T> operator()(T rho, T gx, T gy, T lap) const {
    const T iso = K * (rho * lap + 0.5 * (gx * gx + gy * gy));
    return {iso - K * gx * gx, -K * gx * gy, iso - K * gy * gy};
  }
};

} // namespace vdw
