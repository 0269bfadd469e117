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

  // The same from the inverse smoothing length, for the pair loops: one division per pair and
  // smoothing length (1/h_ij) instead of two to four. Equal to w and dw_dr_over_r up to rounding
  // (a few ulp); grad_i W_ij = dw_dr_over_r * x_ij needs no division by r.
  static double w_inv(double r, double inv_h) {
    const double q = r * inv_h;
    if (q >= 1.0)
      return 0.0;
    const double s = 1.0 - q;
    return (5.0 / std::numbers::pi) * (inv_h * inv_h) * (1.0 + 3.0 * q) * s * s * s;
  }
  static double dw_dr_over_r_inv(double r, double inv_h) {
    const double q = r * inv_h;
    if (q >= 1.0)
      return 0.0;
    const double s = 1.0 - q;
    const double inv_h2 = inv_h * inv_h;
    return (-60.0 / std::numbers::pi) * (inv_h2 * inv_h2) * s * s;
  }
};

} // namespace vdw
