// Lucy's quartic kernel in 2D (paper Sec. III, ref. [42]); support radius equal to h.
//
//   W(r, h)  = 5 / (pi h^2) (1 + 3q)(1 - q)^3,   q = r/h < 1,  zero otherwise
//   dW/dr    = -60 / (pi h^3) q (1 - q)^2
//   ∫ W d^2x = 1;  grad_i W_ij = (dW/dr)(r_ij) x_ij / r_ij  with x_ij = x_i - x_j.
//
// The same kernel is used with the short smoothing length h and the long range H.
#pragma once

#include <numbers>

namespace vdw {

struct LucyKernel {
  static double w(double r, double h) {
    const double q = r / h;
    if (q >= 1.0)
      return 0.0;
    const double s = 1.0 - q;
    return 5.0 / (std::numbers::pi * h * h) * (1.0 + 3.0 * q) * s * s * s;
  }

  static double dw_dr(double r, double h) {
    const double q = r / h;
    if (q >= 1.0)
      return 0.0;
    const double s = 1.0 - q;
    return -60.0 / (std::numbers::pi * h * h * h) * q * s * s;
  }

  // (dW/dr) / r, finite at r = 0; the weight of Brookshaw-type second-derivative operators.
  static double dw_dr_over_r(double r, double h) {
    const double q = r / h;
    if (q >= 1.0)
      return 0.0;
    const double s = 1.0 - q;
    return -60.0 / (std::numbers::pi * h * h * h * h) * s * s;
  }

  static double w0(double h) { return 5.0 / (std::numbers::pi * h * h); }
};

} // namespace vdw
