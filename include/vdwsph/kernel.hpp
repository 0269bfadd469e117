// The smoothing kernels in 2D, support radius equal to the smoothing length h, q = r/h < 1.
//
// Lucy's quartic (the paper's, Sec. III, ref. [42]):
//   W(r, h)  = 5 / (pi h^2) (1 + 3q)(1 - q)^3,   dW/dr = -60 / (pi h^3) q (1 - q)^2
//   second moment ∫ r^2 W d^2x = 5 h^2 / 28
// Wendland's C2 for 2D and 3D (Wendland 1995; Dehnen & Aly, MNRAS 425, 1068, 2012):
//   W(r, h)  = 7 / (pi h^2) (1 + 4q)(1 - q)^4,   dW/dr = -140 / (pi h^3) q (1 - q)^3
//   second moment ∫ r^2 W d^2x = 5 h^2 / 36
// Both: ∫ W d^2x = 1, zero outside q < 1, grad_i W_ij = (dW/dr)(r_ij) x_ij/r_ij, x_ij = x_i - x_j.
//
// Why two: Lucy's kernel is Wendland's C2 function for one dimension. In 2D its Fourier transform
// changes sign, so SPH with it is open to the pairing instability at the neighbor numbers of the
// paper's h0 = 4 dx (Dehnen & Aly 2012); the 2D Wendland C2 kernel has a positive transform and is
// not. docs/pairing.md measures both on the paper's sweep. The same kernel is used with the short
// smoothing length h and the long range H.
#pragma once

#include "vdwsph/lanewise.hpp"

#include <numbers>
#include <string_view>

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
  // T is double or the engine's lane vector: the same operations lane by lane.
  template <class T> static T w_inv(T r, T inv_h) {
    const T q = r * inv_h;
    const T s = 1.0 - q;
    return zero_where(q >= 1.0,
                      (5.0 / std::numbers::pi) * (inv_h * inv_h) * (1.0 + 3.0 * q) * s * s * s);
  }
  template <class T> static T dw_dr_over_r_inv(T r, T inv_h) {
    const T q = r * inv_h;
    const T s = 1.0 - q;
    const T inv_h2 = inv_h * inv_h;
    return zero_where(q >= 1.0, (-60.0 / std::numbers::pi) * (inv_h2 * inv_h2) * s * s);
  }
};

struct WendlandC2Kernel {
  static double w(double r, double h) {
    const double q = r / h;
    if (q >= 1.0)
      return 0.0;
    const double s = 1.0 - q;
    return 7.0 / (std::numbers::pi * h * h) * (1.0 + 4.0 * q) * (s * s) * (s * s);
  }

  static double dw_dr(double r, double h) {
    const double q = r / h;
    if (q >= 1.0)
      return 0.0;
    const double s = 1.0 - q;
    return -140.0 / (std::numbers::pi * h * h * h) * q * s * s * s;
  }

  static double dw_dr_over_r(double r, double h) {
    const double q = r / h;
    if (q >= 1.0)
      return 0.0;
    const double s = 1.0 - q;
    return -140.0 / (std::numbers::pi * h * h * h * h) * s * s * s;
  }

  static double w0(double h) { return 7.0 / (std::numbers::pi * h * h); }

  template <class T> static T w_inv(T r, T inv_h) {
    const T q = r * inv_h;
    const T s = 1.0 - q;
    return zero_where(q >= 1.0, (7.0 / std::numbers::pi) * (inv_h * inv_h) * (1.0 + 4.0 * q) *
                                    (s * s) * (s * s));
  }
  template <class T> static T dw_dr_over_r_inv(T r, T inv_h) {
    const T q = r * inv_h;
    const T s = 1.0 - q;
    const T inv_h2 = inv_h * inv_h;
    return zero_where(q >= 1.0, (-140.0 / std::numbers::pi) * (inv_h2 * inv_h2) * s * s * s);
  }
};

// The case file's choice (kernel.type).
enum class KernelType { lucy, wendland_c2 };

constexpr std::string_view kernel_name(KernelType t) {
  return t == KernelType::lucy ? "lucy" : "wendland-c2";
}

// Calls f with the kernel type as a value (LucyKernel{} or WendlandC2Kernel{}): the hot loops are
// compiled once per kernel and the choice is made once per sweep (once per chunk of the RHS's
// wavefront), not per pair. Always inlined: the RHS's sweeps must stay in the wavefront's OpenMP
// region, not in a call that GCC may outline.
template <class F> [[gnu::always_inline]] inline decltype(auto) with_kernel(KernelType t, F &&f) {
  if (t == KernelType::wendland_c2)
    return f(WendlandC2Kernel{});
  return f(LucyKernel{});
}

// For the code outside the pair loops (analysis, plots, theory).
inline double kernel_w(KernelType t, double r, double h) {
  return with_kernel(t, [&](auto k) { return decltype(k)::w(r, h); });
}
inline double kernel_dw_dr(KernelType t, double r, double h) {
  return with_kernel(t, [&](auto k) { return decltype(k)::dw_dr(r, h); });
}
// ∫ r^2 W(r, h) d^2x
constexpr double kernel_second_moment(KernelType t, double h) {
  return (t == KernelType::lucy ? 5.0 / 28.0 : 5.0 / 36.0) * h * h;
}

} // namespace vdw
