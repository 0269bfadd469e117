// Tests of include/vdwsph/analysis/interface_theory.hpp: the square-gradient planar interface
// (sigma = ∫ sqrt(2 K omega) drho, Eq. 9), its near-critical limit, the cohesive gradient
// coefficient K_coh = alpha mu2 / 2 of the Lucy kernel, the non-local interface, and the
// Clausius-Clapeyron fits (Eqs. 28, 29) with the exact slope of the binodal.
#define BOOST_TEST_MODULE interface_theory
#include <boost/test/unit_test.hpp>

#include "vdwsph/analysis/interface_theory.hpp"
#include "vdwsph/kernel.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace {

using namespace vdw;

constexpr double eps = std::numeric_limits<double>::epsilon();

const VanDerWaals paper{1.0, 2.0, 0.5};
const VanDerWaals other{1.3, 0.7, 0.9}; // T_c = 0.17727..., alpha/beta = 7/9

double rel(double a, double b) { return std::fabs(a - b) / std::fabs(b); }

// Composite Simpson of f over [a, b] with n (even) intervals.
template <class F> double simpson(F &&f, double a, double b, int n) {
  const double h = (b - a) / n;
  double s = 0.0;
  for (int i = 0; i <= n; ++i)
    s += ((i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0)) * f(a + i * h);
  return s * h / 3.0;
}

// Deterministic standard normal deviates (splitmix64 + Box-Muller), the same on every platform.
struct Normal {
  std::uint64_t s;
  double uniform() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (static_cast<double>(z >> 11) + 0.5) * 0x1.0p-53;
  }
  double operator()() {
    const double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
};

// omega by its definition, from the state functions of thermo.hpp.
double omega_direct(const Thermodynamics &th, double T, double rho) {
  const CoexistencePoint c = th.binodal(T);
  const double mu_c = th.chemical_potential(c.rho_vapor, T);
  return rho * th.free_energy(rho, T) - mu_c * rho + c.p_coex;
}

// 1D Euler-Lagrange equation K rho'' = mu(rho) - mu_c relaxed by Newton on a uniform grid of
// spacing dz over [-L, L] (rho_v, rho_l beyond), node 0 pinned at (rho_v + rho_l)/2 so that the
// translation mode is fixed. Returns the discrete excess grand potential
//   dz sum omega(rho_k) + (K/2) sum (rho_{k+1} - rho_k)^2 / dz,
// which the relaxed profile makes stationary: sigma + O(dz^2).
double relaxed_sigma(const Thermodynamics &th, double T, double K, double L, double dz) {
  const CoexistencePoint c = th.binodal(T);
  const double mu_c = th.chemical_potential(c.rho_vapor, T);
  const int n = static_cast<int>(std::lround(L / dz)), N = 2 * n + 1;
  const double rv = c.rho_vapor, rl = c.rho_liquid, rm = 0.5 * (rv + rl);
  // Start: tanh of the near-critical width 2 sqrt(K/(alpha e)) (any smooth step converges).
  const double w = std::sqrt(K / (th.eos().alpha * (1.0 - T / th.eos().T_critical())));
  std::vector<double> rho(N), F(N), a(N), b(N), cc(N), d(N);
  for (int k = 0; k < N; ++k)
    rho[k] = rm + 0.5 * (rl - rv) * std::tanh((k - n) * dz / w);
  auto at = [&](int k) { return k < 0 ? rv : (k >= N ? rl : rho[k]); };
  for (int it = 0; it < 100; ++it) {
    double fmax = 0.0;
    for (int k = 0; k < N; ++k) {
      F[k] = k == n ? 0.0
                    : th.chemical_potential(rho[k], T) - mu_c -
                          K * (at(k + 1) - 2.0 * rho[k] + at(k - 1)) / (dz * dz);
      fmax = std::fmax(fmax, std::fabs(F[k]));
      a[k] = k == n ? 0.0 : -K / (dz * dz);
      cc[k] = a[k];
      b[k] = k == n ? 1.0 : th.dp_drho(rho[k], T) / rho[k] + 2.0 * K / (dz * dz);
      d[k] = -F[k];
    }
    if (fmax < 1e-13)
      break;
    for (int k = 1; k < N; ++k) { // Thomas algorithm
      const double m = a[k] / b[k - 1];
      b[k] -= m * cc[k - 1];
      d[k] -= m * d[k - 1];
    }
    d[N - 1] /= b[N - 1];
    for (int k = N - 2; k >= 0; --k)
      d[k] = (d[k] - cc[k] * d[k + 1]) / b[k];
    double lam = 1.0; // keep rho inside (0, 1/beta)
    for (int k = 0; k < N; ++k) {
      if (rho[k] + lam * d[k] <= 0.0)
        lam = -0.5 * rho[k] / d[k];
      if (rho[k] + lam * d[k] >= th.eos().rho_max())
        lam = 0.5 * (th.eos().rho_max() - rho[k]) / d[k];
    }
    for (int k = 0; k < N; ++k)
      rho[k] += lam * d[k];
  }
  double s = 0.0;
  for (int k = -1; k < N; ++k) {
    if (k >= 0)
      s += omega_direct(th, T, rho[k]) * dz;
    const double g = at(k + 1) - at(k);
    s += 0.5 * K * g * g / dz;
  }
  return s;
}

// Residual K rho'' - (mu - mu_c) of a profile by central differences at node k.
double el_residual(const Thermodynamics &th, const PlanarInterface &p, int k) {
  const double dz = p.z[1] - p.z[0], mu_c = th.chemical_potential(p.rho_v, p.T);
  return p.K * (p.rho[k + 1] - 2.0 * p.rho[k] + p.rho[k - 1]) / (dz * dz) -
         (th.chemical_potential(p.rho[k], p.T) - mu_c);
}

} // namespace

BOOST_AUTO_TEST_CASE(omega_is_the_grand_potential_density_with_double_zeros) {
  for (const VanDerWaals &e : {paper, other}) {
    const Thermodynamics th(e);
    for (double t : {0.3, 0.7, 1.1}) {
      const double T = t / (32.0 / 27.0) * e.T_critical();
      const CoexistencePoint c = th.binodal(T);
      const double mu_c = th.chemical_potential(c.rho_vapor, T);
      for (int i = 1; i < 40; ++i) {
        const double rho = c.rho_vapor + (c.rho_liquid - c.rho_vapor) * i / 40.0;
        const double om = interface_omega(th, T, rho);
        // The direct formula loses everything below the round-off of its four terms.
        const double scale =
            std::fabs(rho * th.free_energy(rho, T)) + std::fabs(mu_c * rho) + std::fabs(c.p_coex);
        BOOST_TEST(om > 0.0);
        BOOST_TEST(std::fabs(om - omega_direct(th, T, rho)) <= 16.0 * eps * scale);
      }
      // Double zeros: omega(rho_a + d) = (dmu/drho)(rho_a) d^2/2 (1 + O(d/rho_a)), so the
      // relative deviation at d = 1e-6 rho_a is ~1e-6 (its cubic term); 1e-5 bounds it.
      for (double ra : {c.rho_vapor, c.rho_liquid}) {
        const double d = (ra == c.rho_vapor ? 1e-6 : -1e-6) * ra;
        const double expect = 0.5 * th.dp_drho(ra, T) / ra * d * d;
        BOOST_TEST(rel(interface_omega(th, T, ra + d), expect) < 1e-5);
        BOOST_TEST(interface_omega(th, T, ra) == 0.0);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(sigma_and_width_match_a_40_digit_reference) {
  // mpmath, 40 digits: binodal by Newton on (p, mu), tanh-sinh quadrature of sqrt(2 K omega)
  // and of sqrt(K/(2 omega)) between theta = 0.1 and 0.9 (script in docs/interface_theory.md).
  struct Ref {
    double T, sigma, width;
  };
  const Ref refs[] = {{0.3, 0.60317504929966386409, 0.40634411380614962512},
                      {0.7, 0.25816329246612411145, 0.64506119457121809954},
                      {1.1, 0.020183539566877467532, 1.7814715999663862659}};
  const Thermodynamics th(paper);
  for (const Ref &r : refs) {
    const PlanarInterface p = planar_interface(th, r.T, 0.1);
    // Quadrature converged to round-off (next test); ~1000 integrand values each good to a few
    // eps, and the binodal to ~1e-15: 2e-14 relative.
    BOOST_TEST(rel(p.sigma, r.sigma) < 2e-14);
    BOOST_TEST(rel(p.width_10_90, r.width) < 2e-13); // profile integrals: the same, + inversion
  }
}

BOOST_AUTO_TEST_CASE(quadrature_converges_when_panels_double) {
  for (const VanDerWaals &e : {paper, other}) {
    const Thermodynamics th(e);
    for (double t : {0.02, 0.1, 0.3, 0.7, 1.1, 1.18}) {
      const double T = t / (32.0 / 27.0) * e.T_critical();
      const double K = 0.1;
      const double s = square_gradient_sigma(th, T, K), s2 = square_gradient_sigma(th, T, K, 2);
      const double s4 = square_gradient_sigma(th, T, K, 4);
      // The integrand is analytic in u = logit(beta rho) in a strip of half-width >= ~0.3 around
      // the interval (poles of logistic(u) at Im u = pi, the other end's double zero): with
      // panels of width <= 0.5 the Gauss-Legendre error is ~(6)^-32 per panel, below round-off
      // at the default. The stated bound is 1e-14 relative.
      BOOST_TEST(rel(s, s4) < 1e-14);
      BOOST_TEST(rel(s2, s4) < 1e-14);
      const PlanarInterface p = planar_interface(th, T, K, 20);
      BOOST_TEST(p.sigma == s);
      BOOST_TEST(p.sigma_quadrature_error <= 1e-14 * p.sigma);
      // sigma ∝ sqrt(K) exactly (K enters as a prefactor only).
      BOOST_TEST(rel(square_gradient_sigma(th, T, 4.0 * K), 2.0 * s) < 4.0 * eps);
    }
  }
}

BOOST_AUTO_TEST_CASE(sigma_approaches_the_near_critical_expansion) {
  for (const VanDerWaals &e : {paper, other}) {
    const Thermodynamics th(e);
    const double Tc = e.T_critical(), K = 0.37;
    // r(e) = (sigma/sigma_0 - 1)/e + 41/250 is O(e) if -41/250 is the right first-order
    // coefficient (a wrong one leaves r -> const). Check r(1e-2)/r(1e-3) and r(1e-3)/r(1e-4) are
    // 10 to within the O(e) drift of the e^2 coefficient (20%). sigma is good to ~1e-15
    // relative, so r(1e-4) carries ~1e-11 of it, and T = Tc (1 - e) rounds e by ~eps/e.
    double r_prev = 0.0;
    for (double ee : {1e-2, 1e-3, 1e-4}) {
      const double T = Tc * (1.0 - ee);
      const double s = square_gradient_sigma(th, T, K);
      const double s0 = sigma_near_critical(e, T, K, 0), s1 = sigma_near_critical(e, T, K, 1);
      const double r = (s / s0 - 1.0) / ee + 41.0 / 250.0;
      BOOST_TEST_MESSAGE("near T_c, e = " << ee
                                          << ": (sigma/sigma_0 - 1)/e = " << (s / s0 - 1.0) / ee
                                          << ", remainder/e^2 = " << (s / s1 - 1.0) / (ee * ee));
      if (r_prev != 0.0) {
        BOOST_TEST(r_prev / r > 8.0);
        BOOST_TEST(r_prev / r < 12.0);
      }
      r_prev = r;
      // The remainder after the O(e) term: |coefficient of e^2| <= 0.05 (measured 0.0226).
      BOOST_TEST(rel(s, s1) < 0.05 * ee * ee);
      // Leading order alone is off by ~(41/250) e.
      BOOST_TEST(rel(s, s0) > 0.15 * ee);
    }
    // Near T_c the 10-90 width tends to that of the tanh profile, 2 atanh(0.8) sqrt(K/(alpha e)),
    // with an O(e) relative correction (bound 2e at e = 1e-3).
    const double ee = 1e-3;
    const PlanarInterface p = planar_interface(th, Tc * (1.0 - ee), K, 20);
    BOOST_TEST(rel(p.width_10_90, 2.0 * std::atanh(0.8) * std::sqrt(K / (e.alpha * ee))) <
               2.0 * ee);
  }
}

BOOST_AUTO_TEST_CASE(profile_ends_midpoint_and_equimolar_surface) {
  const Thermodynamics th(paper);
  for (double T : {0.3, 0.7, 1.1}) {
    const double K = 0.1, tail = 1e-6;
    const int n = 2001;
    const PlanarInterface p = planar_interface(th, T, K, n, tail);
    const double drho = p.rho_l - p.rho_v, dz = p.z[1] - p.z[0];
    BOOST_TEST(p.z.size() == static_cast<std::size_t>(n));
    // Ends at theta = tail and 1 - tail, to the relative rounding of the densities.
    BOOST_TEST(std::fabs(p.rho.front() - (p.rho_v + tail * drho)) < 1e-9 * tail * drho);
    BOOST_TEST(std::fabs(p.rho.back() - (p.rho_l - tail * drho)) < 1e-9 * tail * drho + 4 * eps);
    double d2max = 0.0;
    for (int k = 1; k < n; ++k) {
      BOOST_TEST(p.rho[k] > p.rho[k - 1]);
      BOOST_TEST(std::fabs((p.z[k] - p.z[k - 1]) - dz) < 1e-12 * (p.z.back() - p.z.front()));
      if (k < n - 1)
        d2max = std::fmax(d2max, std::fabs(p.rho[k + 1] - 2.0 * p.rho[k] + p.rho[k - 1]));
    }
    // Mid-point: rho interpolated linearly at z_half is (rho_v + rho_l)/2 within the
    // interpolation error dz^2 max|rho''|/8 = max|second difference|/8 (+ its own O(dz^3)).
    int j = 0;
    while (p.z[j + 1] < p.z_half)
      ++j;
    const double f = (p.z_half - p.z[j]) / dz;
    const double rho_half = p.rho[j] + f * (p.rho[j + 1] - p.rho[j]);
    BOOST_TEST(std::fabs(rho_half - 0.5 * (p.rho_v + p.rho_l)) <= 0.2 * d2max);
    // Equimolar surface at z = 0: ∫_{z0}^0 (rho - rho_v) dz = ∫_0^{zN} (rho_l - rho) dz. Trapezoid
    // error <= (range) max|rho''| dz^2/12 per side; the tails beyond the ends hold tail drho xi.
    double left = 0.0, right = 0.0;
    for (int k = 0; k + 1 < n; ++k) {
      const double z0 = p.z[k], z1 = p.z[k + 1];
      const double g0 = p.rho[k], g1 = p.rho[k + 1];
      if (z1 <= 0.0)
        left += 0.5 * (g0 + g1 - 2.0 * p.rho_v) * (z1 - z0);
      else if (z0 >= 0.0)
        right += 0.5 * (2.0 * p.rho_l - g0 - g1) * (z1 - z0);
      else { // the cell holding z = 0, split at the linear interpolant
        const double gm = g0 + (g1 - g0) * (-z0) / (z1 - z0);
        left += 0.5 * (g0 + gm - 2.0 * p.rho_v) * (-z0);
        right += 0.5 * (2.0 * p.rho_l - gm - g1) * z1;
      }
    }
    const double range = p.z.back() - p.z.front();
    const double tol = 2.0 * range * d2max / 12.0 + tail * drho * (p.xi_v + p.xi_l) + 4.0 * d2max;
    BOOST_TEST_MESSAGE("equimolar T = " << T << ": left - right " << left - right << ", tol " << tol
                                        << ", z_half " << p.z_half << ", rho(z_half) - mid "
                                        << rho_half - 0.5 * (p.rho_v + p.rho_l) << " (tol "
                                        << 0.2 * d2max << ")");
    BOOST_TEST(std::fabs(left - right) <= tol);
    BOOST_TEST(left > 1e3 * tol); // the check is not vacuous
  }
}

BOOST_AUTO_TEST_CASE(profile_solves_the_euler_lagrange_equation) {
  // K rho'' = mu(rho) - mu_c by central differences on grids dz and dz/2 (same z range, so node
  // k of the first is node 2k of the second). The difference formula's error is
  // K dz^2 rho''''/12 + K dz^4 rho^(6)/360 + ...: R(dz/2) = R(dz)/4 to relative O((dz/xi)^2),
  // and the extrapolation (4 R(dz/2) - R(dz))/3 leaves only the O(dz^4) term, bounded by
  // 10 (dz/xi_min)^2/30 of max|R(dz)|, plus round-off 8 eps K rho_l/dz^2 + 8 eps |mu|.
  const Thermodynamics th(paper);
  for (double T : {0.7, 1.1}) {
    const double K = 0.1;
    const PlanarInterface a = planar_interface(th, T, K, 201), b = planar_interface(th, T, K, 401);
    const double dz = a.z[1] - a.z[0], xi = std::fmin(a.xi_v, a.xi_l);
    double Ra_max = 0.0, Rb_max = 0.0, ext_max = 0.0;
    for (int k = 1; k < 200; ++k) {
      const double Ra = el_residual(th, a, k), Rb = el_residual(th, b, 2 * k);
      Ra_max = std::fmax(Ra_max, std::fabs(Ra));
      Rb_max = std::fmax(Rb_max, std::fabs(Rb));
      ext_max = std::fmax(ext_max, std::fabs(4.0 * Rb - Ra) / 3.0);
    }
    const double roundoff = 8.0 * eps * (K * a.rho_l / (dz * dz) * 4.0 + 10.0);
    BOOST_TEST_MESSAGE("EL T = " << T << ": R(dz) " << Ra_max << ", ratio " << Ra_max / Rb_max
                                 << ", extrapolated " << ext_max << " (bound "
                                 << 10.0 * (dz / xi) * (dz / xi) / 30.0 * Ra_max + roundoff << ")");
    BOOST_TEST(Ra_max / Rb_max > 3.8);
    BOOST_TEST(Ra_max / Rb_max < 4.2);
    BOOST_TEST(ext_max <= 10.0 * (dz / xi) * (dz / xi) / 30.0 * Ra_max + roundoff);
  }
}

BOOST_AUTO_TEST_CASE(relaxed_euler_lagrange_gives_the_same_sigma) {
  // Second, independent method: Newton relaxation of the discretized Euler-Lagrange equation,
  // sigma from the discrete energy at dz and dz/2, Richardson-extrapolated (error O(dz^4));
  // tolerance: the extrapolation's own correction plus the truncated tails (< 1e-12).
  const Thermodynamics th(paper);
  for (double T : {0.7, 1.1}) {
    const double K = 0.1;
    const PlanarInterface p = planar_interface(th, T, K, 20);
    const double L = 40.0 * std::fmax(p.xi_v, p.xi_l) + 2.0 * p.width_10_90;
    const double dz = std::fmin(p.xi_v, p.xi_l) / 4.0;
    const double s1 = relaxed_sigma(th, T, K, L, dz), s2 = relaxed_sigma(th, T, K, L, 0.5 * dz);
    const double s_ext = (4.0 * s2 - s1) / 3.0;
    BOOST_TEST_MESSAGE("relaxed T = " << T << ": sigma " << p.sigma << ", relaxed " << s1 << ", "
                                      << s2 << ", extrapolated - sigma " << s_ext - p.sigma);
    BOOST_TEST(std::fabs(s_ext - p.sigma) <= std::fabs(s2 - s1) / 3.0 + 1e-12);
    BOOST_TEST(std::fabs(s2 - p.sigma) > std::fabs(s_ext - p.sigma)); // extrapolation helps
  }
}

BOOST_AUTO_TEST_CASE(lucy_second_moment_and_projection) {
  for (double H : {1.0, 6.24, 0.37}) {
    // Composite Simpson over r of 2 pi r W(r) and 2 pi r^3 W(r) (polynomials of degree 5 and 7
    // in r): error <= H h^4 max|f''''|/180, below 1e-12 relative for 2000 intervals.
    const int n = 2000;
    const double h = H / n;
    double m0 = 0.0, m2 = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double r = i * h, wt = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      const double f = 2.0 * std::numbers::pi * r * LucyKernel::w(r, H);
      m0 += wt * f;
      m2 += wt * f * r * r;
    }
    m0 *= h / 3.0;
    m2 *= h / 3.0;
    BOOST_TEST(std::fabs(m0 - 1.0) < 1e-12);
    BOOST_TEST(rel(lucy_second_moment(H), m2) < 1e-12);
    BOOST_TEST(rel(lucy_second_moment(H), 5.0 / 28.0 * H * H) < 4.0 * eps);
    BOOST_TEST(rel(cohesive_gradient_coefficient(2.0, H), 0.5 * 2.0 * m2) < 1e-12);
    // W1 = ∫ W(sqrt(zeta^2 + y^2)) dy: closed form against Simpson in y (integrand smooth but
    // with a (Y - y)^3 edge: error ~ h^4, < 1e-10 relative for 4000 intervals).
    for (double q : {0.0, 0.1, 0.5, 0.9}) {
      const double zeta = q * H, Y = std::sqrt(H * H - zeta * zeta);
      const double s =
          2.0 *
          simpson([&](double y) { return LucyKernel::w(std::hypot(zeta, y), H); }, 0.0, Y, 4000);
      BOOST_TEST(std::fabs(lucy_projected(zeta, H) - s) < 1e-10 * LucyKernel::w0(H) * H);
    }
    BOOST_TEST(lucy_projected(H, H) == 0.0);
    BOOST_TEST(lucy_projected(1.5 * H, H) == 0.0);
    // Moments of W1: ∫ W1 = 1, ∫ zeta^2 W1 = mu2/2 (isotropy), Simpson in zeta (W1 ~ zeta^4
    // ln zeta at 0 and (H - zeta)^(7/2) at H: error ~ h^4, 1e-9 for 4000 intervals).
    const double w0 = 2.0 * simpson([&](double z) { return lucy_projected(z, H); }, 0.0, H, 4000);
    const double w2 =
        2.0 * simpson([&](double z) { return z * z * lucy_projected(z, H); }, 0.0, H, 4000);
    BOOST_TEST(std::fabs(w0 - 1.0) < 1e-9);
    BOOST_TEST(rel(w2, 0.5 * lucy_second_moment(H)) < 1e-9);
  }
}

// The Wendland C2 projection is a quadrature (kernel_projected): against Simpson in y as above,
// and its moments ∫ W1 = 1, ∫ zeta^2 W1 = mu2/2 = 5 H^2/72 (W1 ~ (H - zeta)^(9/2) at the edge,
// smooth inside: Simpson error ~ h^4, below 1e-9 for 4000 intervals). K_coh = alpha mu2/2 with its
// mu2.
BOOST_AUTO_TEST_CASE(wendland_projection_and_cohesive_coefficient) {
  using vdw::KernelType;
  const auto wc2 = KernelType::wendland_c2;
  for (double H : {1.0, 6.24}) {
    for (double q : {0.0, 0.05, 0.5, 0.9}) {
      const double zeta = q * H, Y = std::sqrt(H * H - zeta * zeta);
      const double s =
          2.0 * simpson([&](double y) { return vdw::WendlandC2Kernel::w(std::hypot(zeta, y), H); },
                        0.0, Y, 4000);
      BOOST_TEST(std::fabs(kernel_projected(wc2, zeta, H) - s) <
                 1e-10 * vdw::WendlandC2Kernel::w0(H) * H);
    }
    BOOST_TEST(kernel_projected(wc2, H, H) == 0.0);
    BOOST_TEST(kernel_projected(KernelType::lucy, 0.3 * H, H) == lucy_projected(0.3 * H, H));
    const double w0 =
        2.0 * simpson([&](double z) { return kernel_projected(wc2, z, H); }, 0.0, H, 4000);
    const double w2 =
        2.0 * simpson([&](double z) { return z * z * kernel_projected(wc2, z, H); }, 0.0, H, 4000);
    BOOST_TEST(std::fabs(w0 - 1.0) < 1e-9);
    BOOST_TEST(rel(w2, 5.0 / 72.0 * H * H) < 1e-9);
    BOOST_TEST(rel(cohesive_gradient_coefficient(2.0, H, wc2), 2.0 * 5.0 / 72.0 * H * H) <
               4.0 * eps);
  }
}

BOOST_AUTO_TEST_CASE(nonlocal_sigma_tends_to_square_gradient_with_k_coh) {
  // The gradient expansion -alpha ∫∫ rho rho' W = -alpha ∫ rho^2 + (alpha mu2/4) ∫ |grad rho|^2
  // + O(H^4) predicts sigma_nl(H) - sigma_sg(K + alpha mu2/2) = O(H^4): halving H divides the
  // difference by ~16 (by 4 if the H^2 coefficient were wrong). sigma_nl is Richardson-
  // extrapolated in dz (O(dz^2) scheme). Widths ~5 >> H = 0.8, 0.4.
  const Thermodynamics th(paper);
  const double T = 1.0, K = 1.0;
  double diff[2], shift[2];
  int i = 0;
  for (double H : {0.8, 0.4}) {
    const NonlocalInterface a = planar_interface_nonlocal(th, T, K, H, H / 16.0);
    const NonlocalInterface b = planar_interface_nonlocal(th, T, K, H, H / 32.0);
    BOOST_TEST(a.max_residual < 1e-11);
    BOOST_TEST(b.pin_residual < 1e-9);
    const double nl = (4.0 * b.sigma - a.sigma) / 3.0;
    const double Kc = cohesive_gradient_coefficient(th.eos().alpha, H);
    diff[i] = nl - square_gradient_sigma(th, T, K + Kc);
    shift[i] = square_gradient_sigma(th, T, K + Kc) - square_gradient_sigma(th, T, K);
    ++i;
  }
  BOOST_TEST_MESSAGE("non-local - square-gradient(K + K_coh): H = 0.8: "
                     << diff[0] << ", H = 0.4: " << diff[1] << " (K_coh shifts sigma by "
                     << shift[1] << ")");
  BOOST_TEST(std::fabs(diff[0] / diff[1]) > 11.0);  // O(H^4) with its O(H^6) drift (measured 14)
  BOOST_TEST(std::fabs(diff[1]) < 2e-3 * shift[1]); // K_coh verified to 0.2%
}

BOOST_AUTO_TEST_CASE(nonlocal_interface_is_stationary_and_between_bounds) {
  // At the paper's H0 the interface width is comparable to H: no small parameter. The non-local
  // sigma must then lie below the square-gradient one with K_tot (which over-counts the
  // long-range gradient energy where rho varies on the scale H) and above the one with K alone.
  const Thermodynamics th(paper);
  for (double T : {0.5, 0.9}) {
    const double H = 6.24, K = 0.1;
    const NonlocalInterface nl = planar_interface_nonlocal(th, T, K, H);
    BOOST_TEST(nl.max_residual < 1e-11);
    const double s_tot = square_gradient_sigma(th, T, K + cohesive_gradient_coefficient(2.0, H));
    BOOST_TEST(nl.sigma < s_tot);
    BOOST_TEST(nl.sigma > square_gradient_sigma(th, T, K));
    BOOST_TEST(nl.rho.front() - nl.rho_v < 1e-9);
    BOOST_TEST(nl.rho_l - nl.rho.back() < 1e-9);
  }
}

BOOST_AUTO_TEST_CASE(bad_arguments_throw) {
  const Thermodynamics th(paper);
  const double Tc = paper.T_critical();
  BOOST_CHECK_THROW(planar_interface(th, Tc, 0.1), std::domain_error);
  BOOST_CHECK_THROW(planar_interface(th, 0.5, 0.0), std::invalid_argument);
  BOOST_CHECK_THROW(planar_interface(th, 0.5, 0.1, 1), std::invalid_argument);
  BOOST_CHECK_THROW(planar_interface(th, 0.5, 0.1, 10, 0.5), std::invalid_argument);
  BOOST_CHECK_THROW(square_gradient_sigma(th, 0.5, 0.1, 0), std::invalid_argument);
  BOOST_CHECK_THROW(interface_omega(th, 0.5, 2.0), std::invalid_argument);
  BOOST_CHECK_THROW(sigma_near_critical(paper, 1.3, 0.1), std::domain_error);
  BOOST_CHECK_THROW(lucy_second_moment(0.0), std::invalid_argument);
  BOOST_CHECK_THROW(cohesive_gradient_coefficient(-1.0, 1.0), std::invalid_argument);
  BOOST_CHECK_THROW(planar_interface_nonlocal(th, 0.5, 0.1, 1.0, 0.5), std::invalid_argument);
  const std::vector<double> T{0.5, 0.6}, p{0.1, 0.2, 0.3}, pneg{0.1, -0.2}, Tsame{0.5, 0.5};
  BOOST_CHECK_THROW(line_fit(T, p), std::invalid_argument);
  BOOST_CHECK_THROW(line_fit(Tsame, pneg), std::invalid_argument);
  BOOST_CHECK_THROW(clapeyron_fit(T, pneg), std::invalid_argument);
  BOOST_CHECK_THROW(exponential_fit(T, p), std::invalid_argument);
  BOOST_CHECK_THROW(exact_clapeyron_slope(th, 0.6, 0.5), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(line_fit_recovers_lines_and_textbook_standard_errors) {
  const std::vector<double> x{0.9, 1.1, 1.3, 1.7, 2.0, 2.6, 3.3};
  std::vector<double> y;
  for (double v : x)
    y.push_back(-3.4 * v + 1.2);
  const LineFit exact = line_fit(x, y);
  BOOST_TEST(std::fabs(exact.slope + 3.4) < 1e-14);
  BOOST_TEST(std::fabs(exact.intercept - 1.2) < 1e-14);
  BOOST_TEST(exact.slope_stderr < 1e-14);
  BOOST_TEST(std::fabs(exact.r2 - 1.0) < 1e-15);
  BOOST_TEST(exact.n == 7);

  // Standard errors against the textbook covariance s^2 (X^T X)^-1, X = [1 x], computed from
  // raw sums (algebraically equal, numerically independent): agreement to round-off.
  Normal g{42};
  std::vector<double> yn;
  for (double v : x)
    yn.push_back(-3.4 * v + 1.2 + 0.05 * g());
  const LineFit f = line_fit(x, yn);
  const double n = static_cast<double>(x.size());
  double Sx = 0.0, Sxx = 0.0, Sy = 0.0, Sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    Sx += x[i];
    Sxx += x[i] * x[i];
    Sy += yn[i];
    Sxy += x[i] * yn[i];
  }
  const double det = n * Sxx - Sx * Sx;
  const double b = (n * Sxy - Sx * Sy) / det, a = (Sxx * Sy - Sx * Sxy) / det;
  double rss = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    rss += (yn[i] - a - b * x[i]) * (yn[i] - a - b * x[i]);
  const double s2 = rss / (n - 2.0);
  BOOST_TEST(rel(f.slope, b) < 1e-12);
  BOOST_TEST(rel(f.intercept, a) < 1e-12);
  BOOST_TEST(rel(f.slope_stderr, std::sqrt(s2 * n / det)) < 1e-10);
  BOOST_TEST(rel(f.intercept_stderr, std::sqrt(s2 * Sxx / det)) < 1e-10);

  // Monte Carlo: over 4000 replicas with noise sd 0.05 the spread of the fitted slope equals
  // 0.05/sqrt(Sxx_c), and the mean reported variance too. Sample variance of 4000 normals has
  // relative sd sqrt(2/3999) = 2.2%: 5 sd = 11%.
  const int reps = 4000;
  double sxx_c = Sxx - Sx * Sx / n, m = 0.0, m2 = 0.0, var_rep = 0.0;
  for (int r = 0; r < reps; ++r) {
    for (std::size_t i = 0; i < x.size(); ++i)
      yn[i] = -3.4 * x[i] + 1.2 + 0.05 * g();
    const LineFit fr = line_fit(x, yn);
    m += fr.slope;
    m2 += fr.slope * fr.slope;
    var_rep += fr.slope_stderr * fr.slope_stderr;
  }
  m /= reps;
  const double var_mc = m2 / reps - m * m, var_theory = 0.05 * 0.05 / sxx_c;
  BOOST_TEST(rel(var_mc, var_theory) < 0.11);
  // mean of s^2: relative sd sqrt(2/(n-2))/sqrt(reps) = 1% -> 5%
  BOOST_TEST(rel(var_rep / reps, var_theory) < 0.05);
  BOOST_TEST(std::fabs(m + 3.4) < 5.0 * std::sqrt(var_theory / reps));
}

BOOST_AUTO_TEST_CASE(clapeyron_and_exponential_fits_recover_synthetic_parameters) {
  const std::vector<double> T{0.45, 0.5, 0.55, 0.62, 0.7, 0.8, 0.95};
  const double A = 1.69, B = 3.42; // the paper's dashed line of Fig. 8
  std::vector<double> p;
  for (double t : T)
    p.push_back(A * std::exp(-B / t));
  const LineFit c = clapeyron_fit(T, p);
  BOOST_TEST(std::fabs(-c.slope - B) < 1e-13);
  BOOST_TEST(rel(std::exp(c.intercept), A) < 1e-13);
  const ExponentialFit e = exponential_fit(T, p);
  BOOST_TEST(rel(e.B, B) < 1e-11);
  BOOST_TEST(rel(e.A, A) < 1e-11);
  BOOST_TEST(e.rms < 1e-15);

  // Noisy data (relative noise 3%): the fit is a stationary point of the p-space residual
  // (normal equations to round-off of the sums) and differs from the ln-space fit.
  Normal g{7};
  std::vector<double> pn(T.size());
  for (std::size_t i = 0; i < T.size(); ++i)
    pn[i] = p[i] * (1.0 + 0.03 * g());
  const ExponentialFit en = exponential_fit(T, pn);
  double g0 = 0.0, g1 = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < T.size(); ++i) {
    const double m = en.A * std::exp(-en.B / T[i]), r = pn[i] - m;
    g0 += m * r;
    g1 += -m / T[i] * r;
    scale += m * m / T[i];
  }
  BOOST_TEST(std::fabs(g0) < 1e-10 * scale);
  BOOST_TEST(std::fabs(g1) < 1e-10 * scale);
  BOOST_TEST(en.B != -clapeyron_fit(T, pn).slope);

  // Monte Carlo of the linearised standard error of B with additive noise sd 5e-4 (p >= 5.6e-3
  // here, so p stays > 0): spread of fitted B over 2000 replicas against the mean reported
  // variance (3% sampling sd each, plus the O(noise) nonlinearity): 15%.
  const std::vector<double> Tw{0.6, 0.65, 0.7, 0.8, 0.9, 1.0, 1.1};
  std::vector<double> pw(Tw.size()), pwn(Tw.size());
  for (std::size_t i = 0; i < Tw.size(); ++i)
    pw[i] = A * std::exp(-B / Tw[i]);
  const int reps = 2000;
  double m = 0.0, m2 = 0.0, vr = 0.0;
  for (int r = 0; r < reps; ++r) {
    for (std::size_t i = 0; i < Tw.size(); ++i)
      pwn[i] = pw[i] + 5e-4 * g();
    const ExponentialFit fr = exponential_fit(Tw, pwn);
    m += fr.B;
    m2 += fr.B * fr.B;
    vr += fr.B_stderr * fr.B_stderr;
  }
  m /= reps;
  BOOST_TEST(rel(m2 / reps - m * m, vr / reps) < 0.15);
}

BOOST_AUTO_TEST_CASE(exact_clapeyron_slope_is_the_binodal_slope_and_tends_to_alpha_over_beta) {
  for (const VanDerWaals &e : {paper, other}) {
    const Thermodynamics th(e);
    const double Tc = e.T_critical(), ab = e.alpha / (e.beta * e.kB);
    // Local slope = -d ln p_coex / d(1/T) by Richardson-extrapolated central differences in
    // v = 1/T (error estimate |D(h) - D(h/2)|, plus round-off 8 eps |ln p|/h).
    for (double t : {0.3, 0.6, 0.9}) {
      const double T = t * Tc, v = 1.0 / T, h = 1e-2 * v;
      auto lnp = [&](double vv) { return std::log(th.binodal(1.0 / vv).p_coex); };
      auto D = [&](double s) { return -(lnp(v + s) - lnp(v - s)) / (2.0 * s); };
      const double d1 = D(h), d2 = D(0.5 * h), ext = (4.0 * d2 - d1) / 3.0;
      const double tol = std::fabs(d1 - d2) / 3.0 + 8.0 * eps * std::fabs(lnp(v)) / h;
      BOOST_TEST(std::fabs(clapeyron_local_slope(th, T) - ext) < tol);
      // The secant over [T, 1.2 T] is the mean of the local slope over 1/T (Gauss-Legendre,
      // 8 points, smooth integrand: error ~1e-12).
      const double T2 = std::fmin(1.2 * T, 0.99 * Tc), v2 = 1.0 / T2;
      const double xg[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                            0.9602898564975363};
      const double wg[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                            0.1012285362903763};
      double mean = 0.0;
      for (int i = 0; i < 4; ++i)
        for (double sgn : {-1.0, 1.0}) {
          const double vv = 0.5 * (v + v2) + sgn * 0.5 * (v - v2) * xg[i];
          mean += 0.5 * wg[i] * clapeyron_local_slope(th, 1.0 / vv);
        }
      BOOST_TEST(rel(exact_clapeyron_slope(th, T, T2), mean) < 1e-9);
      BOOST_TEST(exact_clapeyron_slope(th, T, T) == clapeyron_local_slope(th, T));
    }
    // T -> 0: -d ln p/d(1/T) = L/(kB (Z_v - Z_l)) with Z_v - Z_l = 1 - O(e^(-1/tau)/tau^2) and
    // L beta/alpha = 1 - tau^2 C(tau)^2, C the Catalan series: 1 - tau^2 (1 + 2 tau + 5 tau^2)
    // - 14 tau^5 - 42 tau^6 - ...; remainder bound 20 tau^5 for tau <= 0.025.
    for (double t : {0.0169, 0.042, 0.084}) {
      const double T = t * Tc, tau = e.kB * T * e.beta / e.alpha;
      const double series = 1.0 - tau * tau * (1.0 + 2.0 * tau + 5.0 * tau * tau);
      BOOST_TEST(tau <= 0.0251);
      BOOST_TEST(std::fabs(clapeyron_local_slope(th, T) / ab - series) <= 20.0 * std::pow(tau, 5));
    }
    // The fit through exact coexistence pressures is the same fit as through any data.
    const std::vector<double> Ts{0.5 * Tc, 0.6 * Tc, 0.75 * Tc, 0.9 * Tc};
    std::vector<double> ps;
    for (double T : Ts)
      ps.push_back(th.binodal(T).p_coex);
    const LineFit a = exact_clapeyron_fit(th, Ts), b = clapeyron_fit(Ts, ps);
    BOOST_TEST(a.slope == b.slope);
    BOOST_TEST(a.intercept == b.intercept);
    // and its slope lies between the extreme local slopes of its range (monotone for these T)
    const double lo = clapeyron_local_slope(th, Ts.front()),
                 hi = clapeyron_local_slope(th, Ts.back());
    BOOST_TEST(-a.slope > std::fmin(lo, hi));
    BOOST_TEST(-a.slope < std::fmax(lo, hi));
  }
}
