// Density summation with adaptive kernel estimation (paper Eqs. 10, 23, 24).
//
//   rho_i      = sum_j m_j W(r_ij, h_ij),  h_ij = (h_i + h_j)/2                   (Eq. 10)
//   lambda_i   = k (rho~_i / g)^(-epsilon),  rho~_i = sum_j m_j W(r_ij, h_p)      (Eq. 23)
//   log g      = (1/N) sum_i log rho~_i      (Eq. 24; or g = adke.reference_density)
//   h_i = lambda_i h0,  H_i = lambda_i H0    (or H_i = H0: adke.scale_long_range = false)
//   h_p = h0 (the paper's) or adke.pilot_h
//
// Bound: in a sparse vapor lambda_i grows like (rho~_i/g)^(-epsilon) and lambda_i H0 can exceed
// half the box, where the minimum image would miss periodic images inside the support. lambda_i
// is therefore clipped to [lambda_min, min(lambda_max, L / (2 R0))], R0 being the largest support
// that lambda scales (H0 when the long range is on and adapts, else h0). See docs/deviations.md.
#pragma once

#include "vdwsph/derived_fields.hpp"
#include "vdwsph/kernel.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/terms/term.hpp"

#include <functional>
#include <span>

namespace vdw {

struct DensitySum {
  // Contribution of j to rho_i (Eq. 10) with 1/s_ij given (Kernel::w_inv); T is double or Lanes.
  template <class Kernel, class T> static T term(const T &m_j, const T &r, const T &inv_s) {
    return m_j * Kernel::w_inv(r, inv_s);
  }
};

// A kernel sum of the density stage (terms/term.hpp), V double or the engine's lane vector.
template <class V> struct KernelSumOf { V sum{}; };

// The density stage's terms (terms/term.hpp): Eq. 10 over a range, into a field,
//   sum_j m_j W(r_ij, s_ij),  s_ij = h_ij or H_ij.
// Both are always on: the EOS reads rho and rho^H, the later stages their weights.
template <Range r, std::vector<double> DerivedFields::*field> struct KernelSumTerm {
  static constexpr Range range = r;
  template <class V> using Acc = KernelSumOf<V>;
  template <class A, class P> static void add(A &acc, const P &p) { acc.sum += p.m_j * p.w; }
  template <class O, class A> static void store(const O &out, const A &acc) {
    out.put(field, acc.sum);
  }
};
using ShortRangeDensityTerm = KernelSumTerm<Range::h, &DerivedFields::rho>;     // rho
using LongRangeDensityTerm = KernelSumTerm<Range::H, &DerivedFields::rho_long>; // rho^H

struct AdaptiveKernel {
  // Upper bound on lambda: the user's cap and the box cap.
  static double lambda_cap(const Model &model);

  // lambda_i from the pilot densities; returns log of the geometric mean g.
  static double bandwidth_factors(const Model &model, std::span<const double> rho_pilot,
                                  std::span<double> lambda);

  // Eq. 24 for a scene spread over MPI ranks (src/mpi/distributed_rhs.cpp): log g from the
  // logarithms of the pilot densities of the particles being evaluated (in their order), in place
  // of their mean, on the calling thread while a ScopedGeometricMean lives. The decomposed RHS
  // sums there every rank's owned particles in global id order, as the serial sum does.
  using GeometricMean = std::function<double(std::span<const double> log_pilot)>;
  class ScopedGeometricMean {
  public:
    explicit ScopedGeometricMean(const GeometricMean &mean);
    ~ScopedGeometricMean();
    ScopedGeometricMean(const ScopedGeometricMean &) = delete;
    ScopedGeometricMean &operator=(const ScopedGeometricMean &) = delete;

  private:
    const GeometricMean *previous_;
  };
};

} // namespace vdw
