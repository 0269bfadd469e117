// Tests of Lucy's quartic kernel in 2D (include/vdwsph/kernel.hpp; paper Sec. III, ref. [42]), and
// at the end of Wendland's C2 kernel, the kernel.type alternative:
//
//   W(r, h) = 5/(pi h^2) (1 + 3q)(1 - q)^3 = c (1 - 6q^2 + 8q^3 - 3q^4),  c = 5/(pi h^2),  q = r/h
//
// normalization ∫ W d^2x = 1 by quadrature in polar coordinates, dW/dr against a central
// difference, compact support, dW/dr / r, W(0), and the lattice sum sum_j dx^2 W_ij -> 1.
// Every tolerance is the error estimate of the numerical method used plus a round-off bound.
#define BOOST_TEST_MODULE kernel
#include <boost/test/unit_test.hpp>

#include "vdwsph/kernel.hpp"

#include <array>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <vector>

namespace {

using vdw::LucyKernel;

constexpr double eps = std::numeric_limits<double>::epsilon();
constexpr double pi = std::numbers::pi;

// Smoothing lengths: unit, the paper's h0 = 4 dx and H0 = 8 dx for dx = 0.78, and a small one.
const std::vector<double> lengths{1.0, 3.12, 6.24, 0.37};

// Radial integrand of ∫ W d^2x in polar coordinates (the angular integral of a radial W is 2 pi).
double radial(double r, double h) { return 2.0 * pi * r * LucyKernel::w(r, h); }

} // namespace

// Inside the support f(r) = 2 pi r W(r) is the quintic 2 pi c (r - 6r^3/h^2 + 8r^4/h^3 - 3r^5/h^4),
// so f'''' = 2 pi c (192/h^3 - 360 r/h^4) is linear. Composite Simpson with n panels of width
// d = h/n has the error E = -(d^4/180) sum_k 2d f''''(m_k), m_k the panel midpoints, exactly (the
// rule integrates (x-m)^5 exactly by symmetry); the midpoint sum of a linear function is its
// integral, so E = -(d^4/180)(f'''(h) - f'''(0)) = -(d^4/180)(120/h^4) = -2/(3 n^4) and the rule
// returns 1 + 2/(3 n^4). The a-priori bound is |E| <= h d^4/180 max|f''''| = 1920/(180 n^4).
BOOST_AUTO_TEST_CASE(normalization_by_simpson_quadrature) {
  for (double h : lengths) {
    for (int n : {8, 32, 128}) {
      const double d = h / n;
      double sum = radial(0.0, h) + radial(h, h), abs_sum = std::fabs(sum);
      for (int k = 1; k < n; ++k) {
        const double t = (k % 2 ? 4.0 : 2.0) * radial(k * d, h);
        sum += t;
        abs_sum += std::fabs(t);
      }
      const double q = sum * d / 3.0;
      // Round-off: n + 10 roundings of terms of size at most abs_sum (each radial() value carries
      // a few eps relative error, the sum n, the final scaling 2).
      const double roundoff = (n + 10) * eps * abs_sum * d / 3.0;
      const double apriori = 1920.0 / (180.0 * std::pow(n, 4));
      const double predicted_error = 2.0 / (3.0 * std::pow(n, 4));
      BOOST_TEST_CONTEXT("h = " << h << ", n = " << n) {
        BOOST_TEST(std::fabs(q - 1.0) <= apriori + roundoff);
        BOOST_TEST(std::fabs(q - 1.0 - predicted_error) <= roundoff);
      }
    }
  }
}

// Three-point Gauss-Legendre integrates polynomials of degree 5 exactly, and f is a quintic on
// [0, h]: the result is 1 to round-off.
BOOST_AUTO_TEST_CASE(normalization_by_gauss_legendre) {
  const std::array<double, 3> nodes{-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
  const std::array<double, 3> weights{5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  for (double h : lengths) {
    double q = 0.0, abs_q = 0.0;
    for (std::size_t k = 0; k < 3; ++k) {
      const double t = weights[k] * radial(0.5 * h * (1.0 + nodes[k]), h) * 0.5 * h;
      q += t;
      abs_q += std::fabs(t);
    }
    // Each term: ~10 roundings in W and the node (the kernel's (1-q)^3 amplifies none: q < 1).
    BOOST_TEST(std::fabs(q - 1.0) <= 20.0 * eps * abs_q, "h = " << h << ": " << q);
  }
}

// Central difference D = (W(r+d) - W(r-d))/(2d): by Taylor with integral remainder (valid because
// W'' is continuous and W''' bounded, also across r = h), |D - W'| <= d^2/6 sup|W'''|, and
// W''' = 12 c/h^3 (4 - 6q) inside, 0 outside, so sup|W'''| = 48 c/h^3. Round-off: each W value has
// absolute error below 20 eps c (the factors are O(1) and (1-q)^3 loses at most 3 eps absolute),
// divided by 2d and doubled.
BOOST_AUTO_TEST_CASE(derivative_matches_central_difference) {
  for (double h : lengths) {
    const double c = 5.0 / (pi * h * h);
    const double d = 1e-4 * h;
    const double tol = d * d / 6.0 * 48.0 * c / (h * h * h) + 2.0 * 20.0 * eps * c / (2.0 * d);
    double worst = 0.0;
    for (int k = 1; k <= 140; ++k) { // q = 0.01 ... 1.40, across the support edge
      const double r = 0.01 * k * h;
      const double fd = (LucyKernel::w(r + d, h) - LucyKernel::w(r - d, h)) / (2.0 * d);
      const double err = std::fabs(fd - LucyKernel::dw_dr(r, h));
      worst = std::max(worst, err);
      BOOST_TEST(err <= tol, "h = " << h << ", q = " << r / h << ": |D - W'| = " << err);
    }
    // The tolerance is meaningful only if it is far below the size of W' (max 60/(pi h^3) 4/27).
    BOOST_TEST(tol < 1e-6 * 60.0 / (pi * h * h * h) * 4.0 / 27.0);
    BOOST_TEST_MESSAGE("h = " << h << ": max |D - W'| = " << worst << " (tol " << tol << ")");
  }
}

BOOST_AUTO_TEST_CASE(compact_support) {
  for (double h : lengths) {
    BOOST_TEST_CONTEXT("h = " << h) {
      for (double q : {1.0, std::nextafter(1.0, 2.0), 1.1, 2.0, 10.0}) {
        BOOST_TEST(LucyKernel::w(q * h, h) == 0.0);
        BOOST_TEST(LucyKernel::dw_dr(q * h, h) == 0.0);
        BOOST_TEST(LucyKernel::dw_dr_over_r(q * h, h) == 0.0);
      }
      // Positive inside, including just inside the edge, where W ~ 4 c (1-q)^3 and (1-q) = 1e-5.
      for (double q : {0.0, 0.1, 0.5, 0.9, 0.999, 1.0 - 1e-5}) {
        BOOST_TEST(LucyKernel::w(q * h, h) > 0.0, "q = " << q);
        BOOST_TEST(LucyKernel::dw_dr_over_r(q * h, h) < 0.0, "q = " << q);
        if (q > 0.0)
          BOOST_TEST(LucyKernel::dw_dr(q * h, h) < 0.0, "q = " << q);
      }
      BOOST_TEST(LucyKernel::dw_dr(0.0, h) == 0.0); // smooth peak
    }
  }
}

// dw_dr_over_r is the same closed form divided by r: both are a handful of roundings (8 eps).
// At r = 0 it is the limit -60/(pi h^4), which dw_dr/r cannot give.
BOOST_AUTO_TEST_CASE(dw_dr_over_r_is_dw_dr_divided_by_r) {
  for (double h : lengths) {
    for (int k = 1; k < 100; ++k) {
      const double r = 0.01 * k * h;
      const double a = LucyKernel::dw_dr_over_r(r, h), b = LucyKernel::dw_dr(r, h) / r;
      BOOST_TEST(std::fabs(a - b) <= 8.0 * eps * std::fabs(b), "h = " << h << ", q = " << k * 0.01);
    }
    const double limit = -60.0 / (pi * std::pow(h, 4));
    BOOST_TEST(std::fabs(LucyKernel::dw_dr_over_r(0.0, h) - limit) <= 8.0 * eps * std::fabs(limit));
  }
}

BOOST_AUTO_TEST_CASE(peak_value_is_w0) {
  for (double h : lengths) {
    const double w0 = LucyKernel::w0(h);
    BOOST_TEST(std::fabs(LucyKernel::w(0.0, h) - w0) <= 4.0 * eps * w0);
    BOOST_TEST(std::fabs(w0 - 5.0 / (pi * h * h)) <= 4.0 * eps * w0);
  }
}

// sum_j dx^2 W(|x_i - x_j|, h) over a square lattice is the trapezoidal rule for ∫ W d^2x. By
// Poisson summation its error is sum_{k != 0} W^(2 pi k/dx), and the Fourier transform of a radial
// kernel with the edge behaviour (1-q)^3 decays like |k|^(-4.5): the error falls roughly like
// (dx/h)^4.5 with an oscillating prefactor (it is not monotonic at every h/dx, which is why the
// test uses the doubling sequence 2, 4, 8 and compares each step with the previous one).
BOOST_AUTO_TEST_CASE(lattice_sum_converges_to_one) {
  const double dx = 0.78; // the paper's spacing; the relative error depends only on h/dx
  std::vector<double> err;
  for (double ratio : {2.0, 4.0, 8.0}) {
    const double h = ratio * dx;
    const int reach = static_cast<int>(ratio) + 1;
    double sum = 0.0;
    for (int a = -reach; a <= reach; ++a)
      for (int b = -reach; b <= reach; ++b)
        sum += dx * dx * LucyKernel::w(std::hypot(a * dx, b * dx), h);
    err.push_back(std::fabs(sum - 1.0));
    BOOST_TEST_MESSAGE("h/dx = " << ratio << ": |sum - 1| = " << err.back());
    // Round-off of a sum of ~200 positive terms adding up to ~1 is below 1e-13, far under the
    // quadrature error measured here, so the decrease below is the lattice error itself.
    BOOST_TEST(err.back() > 1e-12);
  }
  BOOST_TEST(err[1] < err[0]);
  BOOST_TEST(err[2] < err[1]);
  // With a (dx/h)^4.5 law each doubling gains a factor ~22; require at least 4 per doubling
  // (second order), which the trapezoidal rule delivers for any C^2 integrand.
  BOOST_TEST(err[2] < err[0] / 16.0);
}

// ---------------------------------------------------------------------------------------------
// Wendland's C2 kernel in 2D, W = 7/(pi h^2) (1 + 4q)(1 - q)^4 = c (1 - 10q^2 + 20q^3 - 15q^4 +
// 4q^5), c = 7/(pi h^2), the pairing-resistant alternative (kernel.type = "wendland-c2").

namespace {

using vdw::KernelType;
using vdw::WendlandC2Kernel;

// n-point Gauss-Legendre on [0, h] of f(r), n = 5: exact for polynomials of degree <= 9.
template <class F> double gauss5(F &&f, double h) {
  const std::array<double, 5> x{0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                                0.9061798459386640};
  const std::array<double, 5> w{0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                0.2369268850561891, 0.2369268850561891};
  double s = 0.0;
  for (std::size_t k = 0; k < 5; ++k)
    s += w[k] * f(0.5 * h * (1.0 + x[k]));
  return 0.5 * h * s;
}

// 2D Fourier transform of a radial kernel, W^(k) = ∫ W(r) J0(k r) 2 pi r dr, by 64 panels of
// 5-point Gauss: the integrand is smooth on [0, h], and at k h = 40 a panel holds 0.1 period.
template <class F> double hankel(F &&w, double k, double h) {
  const int panels = 64;
  const double d = h / panels;
  double s = 0.0;
  for (int p = 0; p < panels; ++p)
    s += gauss5(
        [&](double t) {
          return w(p * d + t) * std::cyl_bessel_j(0.0, k * (p * d + t)) * 2.0 * pi * (p * d + t);
        },
        d);
  return s;
}

} // namespace

// Normalization and second moment are polynomial integrals of degree 6 and 8 in r: Gauss with 5
// points is exact, so both agree with 1 and 5 h^2/36 (Lucy: 5 h^2/28) to round-off (~20 eps).
BOOST_AUTO_TEST_CASE(wendland_normalization_and_second_moment) {
  for (double h : lengths) {
    BOOST_TEST_CONTEXT("h = " << h) {
      const double norm =
          gauss5([&](double r) { return 2.0 * pi * r * WendlandC2Kernel::w(r, h); }, h);
      BOOST_TEST(std::fabs(norm - 1.0) <= 20.0 * eps);
      for (KernelType t : {KernelType::lucy, KernelType::wendland_c2}) {
        const double m2 =
            gauss5([&](double r) { return 2.0 * pi * r * r * r * vdw::kernel_w(t, r, h); }, h);
        BOOST_TEST(std::fabs(m2 - vdw::kernel_second_moment(t, h)) <= 20.0 * eps * h * h);
      }
      BOOST_TEST(std::fabs(WendlandC2Kernel::w0(h) - 7.0 / (pi * h * h)) <= 4.0 * eps / (h * h));
    }
  }
}

// W''' = c/h^3 (120 - 360 q + 240 q^2) inside (0 outside), so sup|W'''| = 120 c/h^3 (at q = 0);
// the central-difference bound is d^2/6 sup|W'''|, and round-off as for Lucy above.
BOOST_AUTO_TEST_CASE(wendland_derivatives) {
  for (double h : lengths) {
    const double c = 7.0 / (pi * h * h);
    const double d = 1e-4 * h;
    const double tol = d * d / 6.0 * 120.0 * c / (h * h * h) + 2.0 * 20.0 * eps * c / (2.0 * d);
    for (int k = 1; k <= 140; ++k) {
      const double r = 0.01 * k * h;
      const double fd = (WendlandC2Kernel::w(r + d, h) - WendlandC2Kernel::w(r - d, h)) / (2.0 * d);
      BOOST_TEST(std::fabs(fd - WendlandC2Kernel::dw_dr(r, h)) <= tol,
                 "h = " << h << ", q = " << r / h);
      if (k < 100) {
        const double b = WendlandC2Kernel::dw_dr(r, h) / r;
        BOOST_TEST(std::fabs(WendlandC2Kernel::dw_dr_over_r(r, h) - b) <= 8.0 * eps * std::fabs(b));
        // q = r (1/h) and q = r/h differ by ~2 eps q; (1 - q)^n turns that into 2 n eps q/(1 - q)
        // relative (n <= 4), on top of the ~16 roundings of the formulas.
        const double q = r / h, amp = (16.0 + 8.0 * q / (1.0 - q)) * eps;
        BOOST_TEST(std::fabs(WendlandC2Kernel::dw_dr_over_r_inv(r, 1.0 / h) - b) <=
                   amp * std::fabs(b));
        const double w = WendlandC2Kernel::w(r, h);
        BOOST_TEST(std::fabs(WendlandC2Kernel::w_inv(r, 1.0 / h) - w) <= amp * w);
      }
    }
    for (double q : {1.0, 1.1, 3.0}) {
      BOOST_TEST(WendlandC2Kernel::w(q * h, h) == 0.0);
      BOOST_TEST(WendlandC2Kernel::dw_dr(q * h, h) == 0.0);
      BOOST_TEST(WendlandC2Kernel::w_inv(q * h, 1.0 / h) == 0.0);
    }
    BOOST_TEST(vdw::kernel_w(KernelType::wendland_c2, 0.3 * h, h) ==
               WendlandC2Kernel::w(0.3 * h, h));
    BOOST_TEST(vdw::kernel_w(KernelType::lucy, 0.3 * h, h) == LucyKernel::w(0.3 * h, h));
  }
}

// Why the option exists (Dehnen & Aly 2012): SPH with a kernel whose Fourier transform is negative
// somewhere admits the pairing instability at large neighbor numbers. Lucy's quartic is Wendland's
// C2 function for one dimension; in 2D its transform has negative lobes. The 2D Wendland C2 kernel
// is positive definite in 2D: its transform is positive at every k. Scanned on k h in (0, 40]
// (the first lobes; beyond, both decay like (kh)^-3.5 or faster and the quadrature, ~1e-12 of W^(0)
// here, would need more panels). Thresholds: Lucy's lobe must be clearly negative (below -1e-5,
// 1e7 times the quadrature error; measured -6.4e-5); Wendland's minimum (measured 2.7e-5) must
// stay above 10x the quadrature error.
BOOST_AUTO_TEST_CASE(fourier_transform_sign) {
  const double h = 1.0;
  double lucy_min = 1.0, wendland_min = 1.0;
  for (int k = 1; k <= 400; ++k) {
    const double kh = 0.1 * k;
    lucy_min = std::min(lucy_min, hankel([&](double r) { return LucyKernel::w(r, h); }, kh, h));
    wendland_min =
        std::min(wendland_min, hankel([&](double r) { return WendlandC2Kernel::w(r, h); }, kh, h));
  }
  BOOST_TEST_MESSAGE("min W^(k), k h in (0, 40]: Lucy " << lucy_min << ", Wendland C2 "
                                                        << wendland_min);
  BOOST_TEST(lucy_min < -1e-5);
  BOOST_TEST(wendland_min > 1e-11);
  BOOST_TEST(std::fabs(hankel([&](double r) { return WendlandC2Kernel::w(r, h); }, 0.0, h) - 1.0) <=
             1e-12);
}
