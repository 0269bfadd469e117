// Square-gradient planar interface, cohesive gradient coefficient, non-local interface and the
// Clausius-Clapeyron fits. Equations in include/vdwsph/analysis/interface_theory.hpp; derivations,
// accuracy and the reference table in docs/interface_theory.md.
//
// Everything is done in the reduced variables of src/thermo.cpp: x = beta rho, tau = kB T beta /
// alpha, Omega = omega beta^2 / alpha, so that
//   Omega''(x) = M'(x) = tau / (x (1 - x)^2) - 2,   sigma = sqrt(2 K alpha)/beta^2 ∫ sqrt(Omega)
//   dx.
// The integrals run in u = logit(x) = ln(x / (1 - x)), which sends the singularities of ln x and
// ln(1 - x) to infinity (at low T, x_v ~ 1e-5 lies that close to x = 0). Each half of the interface
// is measured from its own coexisting density a (delta = u - u_a), where Omega is expanded exactly
// (Taylor with integral remainder, Omega(a) = Omega'(a) = 0), so that Omega has its double zero to
// full relative accuracy. The profile integrals, singular like 1/delta at the ends, run in
// s = ln|delta|, where the integrand tends to the tail length xi.
#include "vdwsph/analysis/interface_theory.hpp"

#include "theory_common.hpp"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace vdw {
namespace {

constexpr double eps = std::numeric_limits<double>::epsilon();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string num(double v) { return detail::full_precision(v); }

// The 16-point Gauss-Legendre rule of the panels below.
using GaussLegendre = detail::GaussLegendreRule;
const GaussLegendre &gl16() {
  static const GaussLegendre rule = detail::gauss_legendre(16);
  return rule;
}

// ∫_a^b f with `panels` equal Gauss-Legendre panels.
template <class F> double integrate(F &&f, double a, double b, int panels) {
  const GaussLegendre &g = gl16();
  const double h = (b - a) / panels;
  double sum = 0.0;
  for (int p = 0; p < panels; ++p) {
    const double mid = a + (p + 0.5) * h;
    double s = 0.0;
    for (int i = 0; i < 16; ++i)
      s += g.w[i] * f(mid + 0.5 * h * g.x[i]);
    sum += 0.5 * h * s;
  }
  return sum;
}
int panels_for(double length, double width) {
  return std::max(1, static_cast<int>(std::ceil(std::fabs(length) / width - 1e-9)));
}

// phi(t) = t - ln(1 + t) and psi(t) = (1 + t) ln(1 + t) - t, both >= 0 and O(t^2); series near 0
// (ratio |t| <= 1/8: 18 terms reach eps).
double phi(double t) {
  if (std::fabs(t) > 0.125)
    return t - std::log1p(t);
  double s = 0.0, tk = t * t;
  for (int k = 2; k < 40; ++k, tk *= -t) {
    const double term = tk / k;
    s += term;
    if (std::fabs(term) < 0.1 * eps * s)
      break;
  }
  return s;
}
double psi(double t) {
  if (std::fabs(t) > 0.125)
    return (1.0 + t) * std::log1p(t) - t;
  double s = 0.0, tk = t * t;
  for (int k = 2; k < 40; ++k, tk *= -t) {
    const double term = tk / (k * (k - 1.0));
    s += term;
    if (std::fabs(term) < 0.1 * eps * s)
      break;
  }
  return s;
}

double logit(double x) { return std::log(x) - std::log1p(-x); }

// Reduced coexistence at T. side 0 = vapor, 1 = liquid.
struct Coex {
  double tau = 0.0, alpha = 0.0, beta = 0.0;
  std::array<double, 2> x{}, u{};
  double x_mid = 0.0, u_mid = 0.0;
  std::array<double, 2> half{}; // |u_mid - u_side|: length of each half in u
  CoexistencePoint c{};
};

void check_K(const char *who, double K, bool zero_ok) {
  if (!(std::isfinite(K) && (K > 0.0 || (zero_ok && K == 0.0))))
    throw std::invalid_argument(std::string("vdw::") + who +
                                ": gradient coefficient K = " + num(K) +
                                (zero_ok ? " must be finite and >= 0" : " must be finite and > 0"));
}

Coex coexistence(const Thermodynamics &th, double T) {
  Coex r;
  r.c = th.binodal(T); // throws std::domain_error unless 0 < T < T_c
  const VanDerWaals &e = th.eos();
  r.alpha = e.alpha;
  r.beta = e.beta;
  r.tau = e.kB * T * e.beta / e.alpha;
  r.x = {e.beta * r.c.rho_vapor, e.beta * r.c.rho_liquid};
  r.u = {logit(r.x[0]), logit(r.x[1])};
  r.x_mid = 0.5 * (r.x[0] + r.x[1]);
  r.u_mid = logit(r.x_mid);
  r.half = {r.u_mid - r.u[0], r.u[1] - r.u_mid};
  if (!(r.x[1] > r.x[0]) || !(r.half[0] > 0.0) || !(r.half[1] > 0.0))
    throw std::domain_error("vdw::planar_interface: T = " + num(T) +
                            " is too close to T_c for the interface to be resolved in doubles");
  return r;
}

struct Point {
  double x, omx, d, Omega;
};
// At x = a + d, a = x_side: Omega = ∫_a^x (x - s) M'(s) ds in closed form,
//   Omega = tau [a psi(d/a) + d^2/(1 - a) + x phi(-d/(1 - a))] - d^2,
// whose bracket has three non-negative terms (no cancellation).
Point at_d(const Coex &c, int side, double d) {
  const double a = c.x[side], b = 1.0 - a;
  const double x = a + d, omx = b - d;
  const double Om = c.tau * (a * psi(d / a) + d * d / b + x * phi(-d / b)) - d * d;
  return {x, omx, d, std::fmax(Om, 0.0)};
}
// At u = u_side + delta: d = logistic(u) - a without cancellation.
Point at(const Coex &c, int side, double delta) {
  const double a = c.x[side], b = 1.0 - a;
  const double d = delta >= 0.0 ? -a * b * std::expm1(-delta) / (a + b * std::exp(-delta))
                                : a * b * std::expm1(delta) / (b + a * std::exp(delta));
  return at_d(c, side, d);
}
// delta of the point d away from x_side.
double delta_of(const Coex &c, int side, double d) {
  const double a = c.x[side], b = 1.0 - a;
  return std::log1p(d / a) - std::log1p(-d / b);
}
double sign_of(int side) { return side == 0 ? 1.0 : -1.0; }

// dmu/drho / alpha = M'(x) at the coexisting density of `side`.
double Mprime(const Coex &c, int side) {
  const double a = c.x[side], b = 1.0 - a;
  return c.tau / (a * b * b) - 2.0;
}

// Panel width in u on `side`: the pole of dz/du at the other coexisting density lies
// half[other] beyond the end of this half.
double u_panel_width(const Coex &c, int side) { return std::min(0.5, c.half[1 - side]); }

// I = ∫ sqrt(Omega) dx = ∫ sqrt(Omega) x (1 - x) du over both halves, with `refine` times the
// default number of panels (at least 4 per half and 2 per unit of u).
int default_panels(const Coex &c, int side) {
  return std::max(4, panels_for(c.half[side], u_panel_width(c, side)));
}
double sigma_integral(const Coex &c, int refine) {
  double I = 0.0;
  for (int side = 0; side < 2; ++side) {
    const int n = refine * default_panels(c, side);
    const double sg = sign_of(side);
    I += integrate(
        [&](double t) {
          const Point p = at(c, side, sg * t);
          return std::sqrt(p.Omega) * p.x * p.omx;
        },
        0.0, c.half[side], n);
  }
  return I;
}
// omega(rho) in real units, expanded about the nearer coexisting density.
double omega_of(const Coex &c, double rho) {
  const double x = c.beta * rho;
  const int side = x < c.x_mid ? 0 : 1;
  return c.alpha / (c.beta * c.beta) * at_d(c, side, x - c.x[side]).Omega;
}

// The profile on one side in s = ln|delta|: dz/ds = sign(side) G(s), G = |delta| x (1 - x)
// sqrt(K / (2 alpha Omega)) -> xi as s -> -inf. z = 0 at theta = 1/2 (s = ln half[side]).
struct Side {
  const Coex &c;
  int side;
  double K;
  double xi() const { return std::sqrt(K / (c.alpha * Mprime(c, side))); }
  double s_mid() const { return std::log(c.half[side]); }
  double ds_width() const {
    return std::min(0.25, std::log((c.half[0] + c.half[1]) / c.half[side]));
  }
  double G(double s) const {
    const double delta = sign_of(side) * std::exp(s);
    const Point p = at(c, side, delta);
    if (!(p.Omega > 0.0))
      return xi();
    return std::exp(s) * p.x * p.omx * std::sqrt(K / (2.0 * c.alpha * p.Omega));
  }
  // z(s2) - z(s1)
  double dz(double s1, double s2) const {
    if (s1 == s2)
      return 0.0;
    return sign_of(side) *
           integrate([this](double s) { return G(s); }, s1, s2, panels_for(s2 - s1, ds_width()));
  }
  double s_of_theta_distance(double dtheta) const { // s where |theta - theta_side| = dtheta
    const double d = sign_of(side) * dtheta * (c.x[1] - c.x[0]);
    return std::log(std::fabs(delta_of(c, side, d)));
  }
  double rho(double s) const {
    const double rho_side = side == 0 ? c.c.rho_vapor : c.c.rho_liquid;
    return rho_side + at(c, side, sign_of(side) * std::exp(s)).d / c.beta;
  }
};

// Solve z(s) = z_target on a side, from a point (s_ref, z_ref) with z_target between z_ref and
// z(s_lo) (s_lo < s_ref). Safeguarded Newton: z is monotone in s with |dz/ds| = G ~ xi.
double solve_s(const Side &sd, double s_lo, double s_ref, double z_ref, double z_target) {
  double lo = s_lo, hi = s_ref;
  double s = s_ref - std::fabs(z_target - z_ref) / sd.G(s_ref);
  if (!(s > lo && s < hi))
    s = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    const double f = z_ref + sd.dz(s_ref, s) - z_target;
    const double fs = sign_of(sd.side) * f; // increasing in s
    if (fs > 0.0)
      hi = s;
    else
      lo = s;
    const double step = fs / sd.G(s);
    double next = s - step;
    if (!(next > lo && next < hi))
      next = 0.5 * (lo + hi);
    if (std::fabs(next - s) <= 4.0 * eps * (std::fabs(s) + 1.0) ||
        hi - lo <= 4.0 * eps * (std::fabs(s) + 1.0))
      return next;
    s = next;
  }
  throw std::runtime_error("vdw::planar_interface: profile inversion did not converge");
}

} // namespace

double square_gradient_sigma(const Thermodynamics &th, double T, double K, int refine) {
  check_K("square_gradient_sigma", K, false);
  if (refine < 1)
    throw std::invalid_argument("vdw::square_gradient_sigma: refine = " + std::to_string(refine) +
                                " must be >= 1");
  const Coex c = coexistence(th, T);
  return std::sqrt(2.0 * K * c.alpha) / (c.beta * c.beta) * sigma_integral(c, refine);
}

double interface_omega(const Thermodynamics &th, double T, double rho) {
  const Coex c = coexistence(th, T);
  const double x = th.eos().beta * rho;
  if (!(std::isfinite(rho) && x > 0.0 && x < 1.0))
    throw std::invalid_argument("vdw::interface_omega: rho = " + num(rho) +
                                " must lie in (0, 1/beta) = (0, " + num(th.eos().rho_max()) + ")");
  return omega_of(c, rho);
}

double sigma_near_critical(const VanDerWaals &eos, double T, double K, int order) {
  check_K("sigma_near_critical", K, false);
  const double Tc = eos.T_critical();
  if (!(T > 0.0 && T < Tc))
    throw std::domain_error("vdw::sigma_near_critical: T = " + num(T) +
                            " must satisfy 0 < T < T_c = " + num(Tc));
  if (order != 0 && order != 1)
    throw std::invalid_argument("vdw::sigma_near_critical: order = " + std::to_string(order) +
                                " must be 0 or 1");
  const double e = 1.0 - T / Tc;
  const double s0 =
      16.0 / 27.0 * std::sqrt(K * eos.alpha) / (eos.beta * eos.beta) * e * std::sqrt(e);
  return order == 0 ? s0 : s0 * (1.0 - 41.0 / 250.0 * e);
}

PlanarInterface planar_interface(const Thermodynamics &th, double T, double K, int n_profile,
                                 double tail) {
  check_K("planar_interface", K, false);
  if (n_profile < 2)
    throw std::invalid_argument("vdw::planar_interface: n_profile = " + std::to_string(n_profile) +
                                " must be >= 2");
  if (!(tail > 0.0 && tail <= 0.01))
    throw std::invalid_argument("vdw::planar_interface: tail = " + num(tail) +
                                " must lie in (0, 0.01]");
  const Coex c = coexistence(th, T);
  PlanarInterface r;
  r.T = T;
  r.K = K;
  r.rho_v = c.c.rho_vapor;
  r.rho_l = c.c.rho_liquid;
  r.p_coex = c.c.p_coex;
  r.tail = tail;
  const double pref = std::sqrt(2.0 * K * c.alpha) / (c.beta * c.beta);
  r.sigma = pref * sigma_integral(c, 1);
  r.sigma_quadrature_error = std::fabs(pref * sigma_integral(c, 2) - r.sigma);

  const Side vap{c, 0, K}, liq{c, 1, K};
  r.xi_v = vap.xi();
  r.xi_l = liq.xi();

  // Equimolar surface relative to theta = 1/2: z_e = [∫_liq (x_l - x) dz - ∫_vap (x - x_v) dz]/dx,
  // i.e. the mean of z(rho) over rho, integrated by parts (bounded integrands).
  double ze = 0.0;
  for (int side = 0; side < 2; ++side) {
    const double sg = sign_of(side);
    const int n = default_panels(c, side);
    ze -= sg * integrate(
                   [&](double t) {
                     const Point p = at(c, side, sg * t);
                     if (!(p.Omega > 0.0))
                       return std::fabs(p.d) / t * (side == 0 ? r.xi_v : r.xi_l);
                     return std::fabs(p.d) * p.x * p.omx * std::sqrt(K / (2.0 * c.alpha * p.Omega));
                   },
                   0.0, c.half[side], n);
  }
  ze /= (c.x[1] - c.x[0]);
  r.z_half = -ze;

  const double s10 = vap.s_of_theta_distance(0.1), s90 = liq.s_of_theta_distance(0.1);
  r.width_10_90 = liq.dz(liq.s_mid(), s90) - vap.dz(vap.s_mid(), s10);

  // Profile: equally spaced z between the two tail points, found side by side moving outwards.
  const double sv_tail = vap.s_of_theta_distance(tail), sl_tail = liq.s_of_theta_distance(tail);
  const double z_lo = vap.dz(vap.s_mid(), sv_tail), z_hi = liq.dz(liq.s_mid(), sl_tail);
  r.z.resize(n_profile);
  r.rho.resize(n_profile);
  const double h = (z_hi - z_lo) / (n_profile - 1);
  for (int k = 0; k < n_profile; ++k)
    r.z[k] = k == n_profile - 1 ? z_hi : z_lo + k * h;
  r.rho.front() = vap.rho(sv_tail);
  r.rho.back() = liq.rho(sl_tail);
  int k_split = 0; // first k with z > 0
  while (k_split < n_profile && r.z[k_split] <= 0.0)
    ++k_split;
  {
    double s_ref = vap.s_mid(), z_ref = 0.0;
    for (int k = k_split - 1; k >= 1; --k) {
      const double s = solve_s(vap, sv_tail, s_ref, z_ref, r.z[k]);
      z_ref += vap.dz(s_ref, s);
      s_ref = s;
      r.rho[k] = vap.rho(s);
    }
  }
  {
    double s_ref = liq.s_mid(), z_ref = 0.0;
    for (int k = std::max(k_split, 1); k <= n_profile - 2; ++k) {
      const double s = solve_s(liq, sl_tail, s_ref, z_ref, r.z[k]);
      z_ref += liq.dz(s_ref, s);
      s_ref = s;
      r.rho[k] = liq.rho(s);
    }
  }
  for (double &z : r.z)
    z -= ze;
  return r;
}

// ---------------------------------------------------------------------------------------------
// Cohesive smoothing.

double lucy_second_moment(double H) {
  if (!(std::isfinite(H) && H > 0.0))
    throw std::invalid_argument("vdw::lucy_second_moment: H = " + num(H) +
                                " must be finite and > 0");
  return 5.0 / 28.0 * H * H;
}

double cohesive_gradient_coefficient(double alpha, double H, KernelType kernel) {
  if (!(std::isfinite(alpha) && alpha > 0.0))
    throw std::invalid_argument("vdw::cohesive_gradient_coefficient: alpha = " + num(alpha) +
                                " must be finite and > 0");
  const double mu2 = lucy_second_moment(H); // checks H
  return 0.5 * alpha * (kernel == KernelType::lucy ? mu2 : kernel_second_moment(kernel, H));
}

double lucy_projected(double zeta, double H) {
  if (!(std::isfinite(H) && H > 0.0))
    throw std::invalid_argument("vdw::lucy_projected: H = " + num(H) + " must be finite and > 0");
  const double a = std::fabs(zeta);
  if (!(a < H))
    return 0.0;
  // W = 5/(pi H^2) (1 - 6 r^2/H^2 + 8 r^3/H^3 - 3 r^4/H^4); y from -Y to Y, Y^2 = H^2 - zeta^2.
  const double a2 = a * a, Y = std::sqrt((H - a) * (H + a)), Y3 = Y * Y * Y;
  const double i0 = Y;
  const double i2 = a2 * Y + Y3 / 3.0;
  const double i4 = a2 * a2 * Y + 2.0 * a2 * Y3 / 3.0 + Y3 * Y * Y / 5.0;
  const double i3 =
      (Y * (2.0 * Y * Y + 5.0 * a2) * H + (a > 0.0 ? 3.0 * a2 * a2 * std::log((Y + H) / a) : 0.0)) /
      8.0;
  const double H2 = H * H;
  return 2.0 * 5.0 / (std::numbers::pi * H2) *
         (i0 - 6.0 * i2 / H2 + 8.0 * i3 / (H2 * H) - 3.0 * i4 / (H2 * H2));
}

double kernel_projected(KernelType kernel, double zeta, double H) {
  if (kernel == KernelType::lucy)
    return lucy_projected(zeta, H);
  if (!(std::isfinite(H) && H > 0.0))
    throw std::invalid_argument("vdw::kernel_projected: H = " + num(H) + " must be finite and > 0");
  const double a = std::fabs(zeta);
  if (!(a < H))
    return 0.0;
  // 2 ∫_0^Y W(sqrt(zeta^2 + y^2)) dy, Y^2 = H^2 - zeta^2: a polynomial in r, smooth in y except
  // near y = 0 for small zeta (r ~ |y|); 16 panels of 16-point Gauss give ~1e-12 (tested).
  const double Y = std::sqrt((H - a) * (H + a));
  return 2.0 *
         integrate([&](double y) { return kernel_w(kernel, std::hypot(a, y), H); }, 0.0, Y, 16);
}

namespace {
// ∫ W1(zeta) cosh(kappa zeta) d zeta: the symbol of the convolution for exponential tails.
double cosh_transform(KernelType kernel, double kappa, double H) {
  return 2.0 *
         integrate([&](double t) { return kernel_projected(kernel, t, H) * std::cosh(kappa * t); },
                   0.0, H, 16);
}
// Decay rate of rho - rho_side ∝ exp(-kappa |z|): mu' = 2 alpha (W^(kappa) - 1) + K kappa^2.
double tail_rate(double mup, double alpha, double K, double H, KernelType kernel) {
  const double Ktot = K + cohesive_gradient_coefficient(alpha, H, kernel);
  double lo = 0.0, hi = std::sqrt(mup / Ktot); // f(hi) <= 0 since W^ - 1 >= kappa^2 mu2/4
  for (int it = 0; it < 100; ++it) {
    const double k = 0.5 * (lo + hi);
    const double f = mup - 2.0 * alpha * (cosh_transform(kernel, k, H) - 1.0) - K * k * k;
    (f > 0.0 ? lo : hi) = k;
  }
  return 0.5 * (lo + hi);
}
} // namespace

NonlocalInterface planar_interface_nonlocal(const Thermodynamics &th, double T, double K, double H,
                                            double dz, KernelType kernel) {
  check_K("planar_interface_nonlocal", K, true);
  if (!(std::isfinite(H) && H > 0.0))
    throw std::invalid_argument("vdw::planar_interface_nonlocal: H = " + num(H) +
                                " must be finite and > 0");
  const Coex c = coexistence(th, T);
  const VanDerWaals &e = th.eos();
  const double mup_v = e.alpha * Mprime(c, 0), mup_l = e.alpha * Mprime(c, 1);
  if (dz == 0.0)
    dz = H / 32.0;
  if (!(std::isfinite(dz) && dz > 0.0 && dz <= 0.25 * H))
    throw std::invalid_argument("vdw::planar_interface_nonlocal: dz = " + num(dz) +
                                " must lie in (0, H/4] = (0, " + num(0.25 * H) + "] (0: H/32)");
  const double kv = tail_rate(mup_v, e.alpha, K, H, kernel),
               kl = tail_rate(mup_l, e.alpha, K, H, kernel);
  // Tails down to e^-30 of the density jump, beyond the kernel range of the core.
  const double Lv = 2.0 * H + 30.0 / kv, Ll = 2.0 * H + 30.0 / kl;
  const int nv = static_cast<int>(std::ceil(Lv / dz)), nl = static_cast<int>(std::ceil(Ll / dz));
  const int N = nv + nl + 1, kp = nv; // z_k = (k - kp) dz; pinned node at z = 0
  const int M = static_cast<int>(std::ceil(H / dz));
  if (N > 200000)
    throw std::invalid_argument("vdw::planar_interface_nonlocal: dz = " + num(dz) + " needs " +
                                std::to_string(N) + " grid points (limit 200000)");

  std::vector<double> w(M + 1);
  double wsum = 0.0;
  for (int m = 0; m <= M; ++m) {
    w[m] = kernel_projected(kernel, m * dz, H) * dz;
    wsum += (m == 0 ? 1.0 : 2.0) * w[m];
  }
  for (double &v : w)
    v /= wsum; // bulk states stay exact solutions

  const double rv = c.c.rho_vapor, rl = c.c.rho_liquid, r_mid = 0.5 * (rv + rl);
  const double mu_c = th.chemical_potential(rv, T);
  auto rho_ext = [&](const std::vector<double> &r, int k) {
    return k < 0 ? rv : (k >= N ? rl : r[k]);
  };

  // Initial guess: the square-gradient profile with K + K_coh, theta = 1/2 moved to z = 0.
  std::vector<double> rho(N);
  {
    const PlanarInterface sg =
        planar_interface(th, T, K + cohesive_gradient_coefficient(e.alpha, H, kernel), 400, 1e-8);
    for (int k = 0; k < N; ++k) {
      const double z = (k - kp) * dz + sg.z_half;
      if (z <= sg.z.front())
        rho[k] = rv;
      else if (z >= sg.z.back())
        rho[k] = rl;
      else {
        const auto it = std::upper_bound(sg.z.begin(), sg.z.end(), z);
        const auto j = static_cast<std::size_t>(it - sg.z.begin());
        const double f = (z - sg.z[j - 1]) / (sg.z[j] - sg.z[j - 1]);
        rho[k] = sg.rho[j - 1] + f * (sg.rho[j] - sg.rho[j - 1]);
      }
    }
    rho[kp] = r_mid;
  }

  const double idz2 = 1.0 / (dz * dz);
  auto residual = [&](const std::vector<double> &r, std::vector<double> &F) {
    F.assign(N, 0.0);
    for (int k = 0; k < N; ++k) {
      double conv = 0.0;
      for (int m = -M; m <= M; ++m)
        conv += w[std::abs(m)] * (r[k] - rho_ext(r, k + m));
      F[k] = th.chemical_potential(r[k], T) - mu_c + 2.0 * e.alpha * conv -
             K * (rho_ext(r, k + 1) - 2.0 * r[k] + rho_ext(r, k - 1)) * idz2;
    }
  };
  const double mu_scale = e.alpha / e.beta;
  auto norm_off_pin = [&](const std::vector<double> &F) {
    double m = 0.0;
    for (int k = 0; k < N; ++k)
      if (k != kp)
        m = std::fmax(m, std::fabs(F[k]));
    return m;
  };

  // Excess grand potential of the discrete functional; F_k = (dE/drho_k)/dz.
  auto energy = [&](const std::vector<double> &r) {
    double E = 0.0;
    for (int k = -M - 1; k < N; ++k) {
      const double rk = rho_ext(r, k);
      if (k >= 0)
        E += omega_of(c, rk) * dz;
      double pair = 0.0;
      for (int m = 1; m <= M; ++m) {
        const double dr = rk - rho_ext(r, k + m);
        pair += w[m] * dr * dr;
      }
      E += e.alpha * pair * dz; // (alpha/2) over ordered pairs = alpha over m > 0
      const double g = (rho_ext(r, k + 1) - rk) / dz;
      E += 0.5 * K * g * g * dz;
    }
    return E;
  };
  auto l2 = [&](const std::vector<double> &Fv) {
    double s2 = 0.0;
    for (int k = 0; k < N; ++k)
      if (k != kp)
        s2 += Fv[k] * Fv[k];
    return std::sqrt(s2);
  };

  // Minimise E over u_k = logit(beta rho_k) (rho stays inside (0, 1/beta), and mu ~ kB T u is
  // nearly linear in u at both ends) with rho_kp fixed, using the exact Hessian in u: each
  // iteration tries the plain Newton step, then Levenberg-Marquardt damping of growing size (E is
  // not convex far from the solution). A step is accepted when E falls or, once the residual is
  // small and E changes only by round-off, when |F| falls.
  std::vector<double> F, Ftrial, trial(N), u(N), utrial(N), drdu(N), d2rdu2(N);
  for (int k = 0; k < N; ++k)
    u[k] = logit(e.beta * rho[k]);
  auto rho_of_u = [&](double uk) { return 1.0 / (e.beta * (1.0 + std::exp(-uk))); };
  residual(rho, F);
  double fn = norm_off_pin(F), f2 = l2(F), E = energy(rho), nu = 1e-3;
  NonlocalInterface out;
  int it = 0;
  for (; it < 300 && fn > 1e-12 * mu_scale; ++it) {
    for (int k = 0; k < N; ++k) {
      const double x = e.beta * rho[k];
      drdu[k] = x * (1.0 - x) / e.beta;
      d2rdu2[k] = drdu[k] * (1.0 - 2.0 * x);
    }
    std::vector<Eigen::Triplet<double>> tr;
    tr.reserve(static_cast<std::size_t>(N) * (2 * M + 3));
    std::vector<double> diag(N);
    Eigen::VectorXd rhs(N);
    for (int k = 0; k < N; ++k) {
      if (k == kp) {
        diag[k] = 1.0;
        rhs[k] = 0.0;
        continue;
      }
      diag[k] = (th.dp_drho(rho[k], T) / rho[k] + 2.0 * e.alpha * (1.0 - w[0]) + 2.0 * K * idz2) *
                    drdu[k] * drdu[k] +
                F[k] * d2rdu2[k];
      for (int m = -M; m <= M; ++m) {
        const int j = k + m;
        if (m == 0 || j < 0 || j >= N || j == kp)
          continue;
        tr.emplace_back(k, j,
                        (-2.0 * e.alpha * w[std::abs(m)] - (std::abs(m) == 1 ? K * idz2 : 0.0)) *
                            drdu[k] * drdu[j]);
      }
      rhs[k] = -F[k] * drdu[k];
    }
    const bool close = fn < 1e-6 * mu_scale;
    bool accepted = false;
    for (int attempt = 0; attempt < 40 && !accepted; ++attempt) {
      const double damp = attempt == 0 ? 0.0 : nu; // a plain Newton step first
      std::vector<Eigen::Triplet<double>> all = tr;
      for (int k = 0; k < N; ++k)
        all.emplace_back(k, k, diag[k] + damp * std::fabs(diag[k]));
      Eigen::SparseMatrix<double> A(N, N);
      A.setFromTriplets(all.begin(), all.end());
      Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
      lu.compute(A);
      if (lu.info() != Eigen::Success) {
        nu = std::fmax(8.0 * nu, 1e-4);
        continue;
      }
      const Eigen::VectorXd step = lu.solve(rhs);
      // Steps in u of more than 2 (a factor e^2 in a dilute density) are scaled down.
      const double lam = std::fmin(1.0, 2.0 / std::fmax(step.cwiseAbs().maxCoeff(), 1e-300));
      for (int k = 0; k < N; ++k) {
        utrial[k] = k == kp ? u[k] : u[k] + lam * step[k];
        trial[k] = k == kp ? rho[k] : rho_of_u(utrial[k]);
      }
      residual(trial, Ftrial);
      const double E_trial = energy(trial), f2_trial = l2(Ftrial);
      accepted = close ? f2_trial < f2 : E_trial < E;
      if (accepted) {
        u.swap(utrial);
        rho.swap(trial);
        F.swap(Ftrial);
        E = E_trial;
        f2 = f2_trial;
        fn = norm_off_pin(F);
        if (damp != 0.0)
          nu = std::fmax(0.25 * nu, 1e-8);
      } else if (damp != 0.0) {
        nu = std::fmax(8.0 * nu, 1e-4);
      }
    }
    if (!accepted)
      break; // no descent left: at the round-off floor (checked below)
  }
  if (!(fn <= 1e-9 * mu_scale))
    throw std::runtime_error("vdw::planar_interface_nonlocal: Newton did not converge at T = " +
                             num(T) + ", H = " + num(H) + " (residual " + num(fn) + ")");
  const double sigma = E;

  out.T = T;
  out.K = K;
  out.H = H;
  out.dz = dz;
  out.rho_v = rv;
  out.rho_l = rl;
  out.sigma = sigma;
  out.max_residual = fn;
  out.pin_residual = std::fabs(F[kp]);
  out.newton_iterations = it;
  // Equimolar surface: ∫ theta dz over the grid = z_end - z_e (each node stands for one cell).
  double theta_sum = 0.0;
  for (int k = 0; k < N; ++k)
    theta_sum += (rho[k] - rv) / (rl - rv) * dz;
  const double z_last = (N - 1 - kp) * dz + 0.5 * dz;
  const double ze = z_last - theta_sum;
  out.z.resize(N);
  for (int k = 0; k < N; ++k)
    out.z[k] = (k - kp) * dz - ze;
  out.rho = rho;
  auto z_at_theta = [&](double th_) {
    const double target = rv + th_ * (rl - rv);
    for (int k = 1; k < N; ++k)
      if (rho[k] >= target && rho[k - 1] < target)
        return out.z[k - 1] + (target - rho[k - 1]) / (rho[k] - rho[k - 1]) * dz;
    return kNaN;
  };
  out.width_10_90 = z_at_theta(0.9) - z_at_theta(0.1);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Fits.

LineFit line_fit(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size())
    throw std::invalid_argument("vdw::line_fit: x has " + std::to_string(x.size()) +
                                " values but y has " + std::to_string(y.size()));
  const std::size_t n = x.size();
  if (n < 2)
    throw std::invalid_argument("vdw::line_fit: " + std::to_string(n) +
                                " points; at least 2 are needed");
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      throw std::invalid_argument("vdw::line_fit: point " + std::to_string(i) + " (" + num(x[i]) +
                                  ", " + num(y[i]) + ") is not finite");
  double xm = 0.0, ym = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    xm += x[i];
    ym += y[i];
  }
  const auto nd = static_cast<double>(n);
  xm /= nd;
  ym /= nd;
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - xm) * (x[i] - xm);
    sxy += (x[i] - xm) * (y[i] - ym);
    syy += (y[i] - ym) * (y[i] - ym);
  }
  if (!(sxx > 0.0))
    throw std::invalid_argument("vdw::line_fit: all x are equal (" + num(xm) +
                                "); the slope is undetermined");
  LineFit f;
  f.n = static_cast<int>(n);
  f.slope = sxy / sxx;
  f.intercept = ym - f.slope * xm;
  double rss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = y[i] - (f.intercept + f.slope * x[i]);
    rss += r * r;
  }
  f.r2 = syy > 0.0 ? 1.0 - rss / syy : 1.0;
  if (n > 2) {
    const double s = std::sqrt(rss / (nd - 2.0));
    f.slope_stderr = s / std::sqrt(sxx);
    f.intercept_stderr = s * std::sqrt(1.0 / nd + xm * xm / sxx);
  } else {
    f.slope_stderr = f.intercept_stderr = kNaN;
  }
  return f;
}

namespace {
void check_Tp(const char *who, std::span<const double> T, std::span<const double> p) {
  if (T.size() != p.size())
    throw std::invalid_argument(std::string("vdw::") + who + ": T has " + std::to_string(T.size()) +
                                " values but p_v has " + std::to_string(p.size()));
  for (std::size_t i = 0; i < T.size(); ++i)
    if (!(std::isfinite(T[i]) && T[i] > 0.0 && std::isfinite(p[i]) && p[i] > 0.0))
      throw std::invalid_argument(std::string("vdw::") + who + ": point " + std::to_string(i) +
                                  " (T = " + num(T[i]) + ", p_v = " + num(p[i]) +
                                  ") must have finite T > 0 and p_v > 0");
}
} // namespace

LineFit clapeyron_fit(std::span<const double> T, std::span<const double> p_v) {
  check_Tp("clapeyron_fit", T, p_v);
  std::vector<double> x(T.size()), y(T.size());
  for (std::size_t i = 0; i < T.size(); ++i) {
    x[i] = 1.0 / T[i];
    y[i] = std::log(p_v[i]);
  }
  return line_fit(x, y);
}

ExponentialFit exponential_fit(std::span<const double> T, std::span<const double> p_v) {
  check_Tp("exponential_fit", T, p_v);
  const LineFit start = clapeyron_fit(T, p_v);
  const std::size_t n = T.size();
  double lnA = start.intercept, B = -start.slope;
  auto rss_of = [&](double l, double b) {
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double r = p_v[i] - std::exp(l - b / T[i]);
      s += r * r;
    }
    return s;
  };
  // Normal matrix J^T J and gradient J^T r of the model m = exp(lnA - B/T), J = dm/d(lnA, B).
  auto normal = [&](double l, double b, double N[3], double g[2]) {
    N[0] = N[1] = N[2] = g[0] = g[1] = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double m = std::exp(l - b / T[i]), j0 = m, j1 = -m / T[i], r = p_v[i] - m;
      N[0] += j0 * j0;
      N[1] += j0 * j1;
      N[2] += j1 * j1;
      g[0] += j0 * r;
      g[1] += j1 * r;
    }
  };
  double rss = rss_of(lnA, B), lambda = 1e-3;
  ExponentialFit f;
  f.n = static_cast<int>(n);
  int it = 0;
  bool converged = false;
  for (; it < 500 && !converged; ++it) {
    double N[3], g[2];
    normal(lnA, B, N, g);
    for (;;) {
      const double a00 = N[0] * (1.0 + lambda), a11 = N[2] * (1.0 + lambda), a01 = N[1];
      const double det = a00 * a11 - a01 * a01;
      const double d0 = (a11 * g[0] - a01 * g[1]) / det, d1 = (a00 * g[1] - a01 * g[0]) / det;
      const double rss_new = rss_of(lnA + d0, B + d1);
      if (rss_new <= rss) {
        lnA += d0;
        B += d1;
        converged = std::fabs(d0) <= 1e-12 && std::fabs(d1) <= 1e-12 * std::fmax(1.0, std::fabs(B));
        rss = rss_new;
        lambda = std::fmax(lambda * 0.1, 1e-12);
        break;
      }
      lambda *= 10.0;
      if (lambda > 1e12) { // no descent left: at the minimum to round-off
        converged = true;
        break;
      }
    }
  }
  if (!converged)
    throw std::runtime_error("vdw::exponential_fit: Levenberg-Marquardt did not converge in 500 "
                             "iterations");
  f.iterations = it;
  f.A = std::exp(lnA);
  f.B = B;
  f.rms = std::sqrt(rss / static_cast<double>(n));
  if (n > 2) {
    double N[3], g[2];
    normal(lnA, B, N, g);
    const double s2 = rss / (static_cast<double>(n) - 2.0), det = N[0] * N[2] - N[1] * N[1];
    f.lnA_stderr = std::sqrt(s2 * N[2] / det);
    f.B_stderr = std::sqrt(s2 * N[0] / det);
    f.A_stderr = f.A * f.lnA_stderr;
  } else {
    f.lnA_stderr = f.A_stderr = f.B_stderr = kNaN;
  }
  return f;
}

double clapeyron_local_slope(const Thermodynamics &th, double T) {
  const CoexistencePoint c = th.binodal(T);
  const double L = th.latent_heat(T);
  return T * L / (c.p_coex * (1.0 / c.rho_vapor - 1.0 / c.rho_liquid));
}

double exact_clapeyron_slope(const Thermodynamics &th, double T_min, double T_max) {
  if (!(T_min <= T_max))
    throw std::invalid_argument("vdw::exact_clapeyron_slope: T_min = " + num(T_min) +
                                " must be <= T_max = " + num(T_max));
  if (T_min == T_max)
    return clapeyron_local_slope(th, T_min);
  const double p1 = th.binodal(T_min).p_coex, p2 = th.binodal(T_max).p_coex;
  return -std::log(p2 / p1) / (1.0 / T_max - 1.0 / T_min);
}

LineFit exact_clapeyron_fit(const Thermodynamics &th, std::span<const double> T) {
  std::vector<double> p(T.size());
  for (std::size_t i = 0; i < T.size(); ++i)
    p[i] = th.binodal(T[i]).p_coex;
  return clapeyron_fit(T, p);
}

} // namespace vdw
