// Exact mean-field thermodynamics of the 2D van der Waals fluid: state functions, spinodal,
// binodal (Maxwell construction) and latent heat. See include/vdwsph/thermo.hpp for the
// equations and docs/thermodynamics.md for their derivation.
//
// Every solver works in reduced variables, which take the constants out of the problem:
//   x = beta rho in (0, 1),  tau = kB T beta / alpha,  P = p beta^2 / alpha,  M = mu beta / alpha
//   P(x) = tau x/(1 - x) - x^2,   M(x) = tau [ln(x/(1 - x)) + 1/(1 - x)] - 2 x  (+ a(T)),
// so the critical point is always x_c = 1/3, tau_c = 8/27, P_c = 1/27.
#include "vdwsph/thermo.hpp"

#include <cmath>
#include <ios>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace vdw {
namespace {

constexpr double eps = std::numeric_limits<double>::epsilon();
constexpr double tau_c = 8.0 / 27.0;

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// Reduced isotherm and its density derivative.
double P_red(double x, double tau) { return tau * x / (1.0 - x) - x * x; }
double dP_red(double x, double tau) {
  const double s = 1.0 - x;
  return tau / (s * s) - 2.0 * x;
}
// Reduced chemical potential without its T-only part; ln(x/(1-x)) split to keep x -> 0 exact.
double M_red(double x, double tau) {
  return tau * (std::log(x) - std::log1p(-x) + 1.0 / (1.0 - x)) - 2.0 * x;
}

struct ValueSlope {
  double f, df;
};

// Safeguarded Newton (Numerical Recipes' rtsafe): Newton steps while they stay inside the
// bracket and shrink fast enough, bisection otherwise. x_neg and x_pos are points where
// f <= 0 and f >= 0 (either order); the ends are never evaluated, so they may be singular.
// Stops at a relative step of 2 eps, i.e. at round-off.
template <class F> double newton_bracketed(F &&fun, double x_neg, double x_pos, double x0) {
  double xl = x_neg, xh = x_pos;
  const double lo = std::fmin(xl, xh), hi = std::fmax(xl, xh);
  double x = (x0 > lo && x0 < hi) ? x0 : 0.5 * (lo + hi);
  double dxold = hi - lo, dx = dxold;
  ValueSlope v = fun(x);
  for (int it = 0; it < 400; ++it) {
    if (v.f == 0.0)
      return x;
    const bool newton_leaves = ((x - xh) * v.df - v.f) * ((x - xl) * v.df - v.f) > 0.0;
    const bool newton_slow = std::fabs(2.0 * v.f) > std::fabs(dxold * v.df);
    if (newton_leaves || newton_slow || !std::isfinite(v.df)) {
      dxold = dx;
      dx = 0.5 * (xh - xl);
      const double x_prev = x;
      x = xl + dx;
      if (x == x_prev || x == xl)
        return x;
    } else {
      dxold = dx;
      dx = v.f / v.df;
      const double x_prev = x;
      x -= dx;
      if (x == x_prev)
        return x;
    }
    if (std::fabs(dx) <= 2.0 * eps * std::fabs(x))
      return x;
    v = fun(x);
    if (v.f < 0.0)
      xl = x;
    else
      xh = x;
  }
  throw std::runtime_error("vdw::Thermodynamics: bracketed Newton did not converge in 400 steps");
}

// Brent's method (zeroin) for a root bracketed by [a, b], f(a) f(b) <= 0, to round-off.
template <class F> double brent(F &&f, double a, double b) {
  double fa = f(a), fb = f(b);
  double c = b, fc = fb, d = b - a, e = d;
  for (int it = 0; it < 300; ++it) {
    if ((fb > 0.0 && fc > 0.0) || (fb < 0.0 && fc < 0.0)) {
      c = a;
      fc = fa;
      e = d = b - a;
    }
    if (std::fabs(fc) < std::fabs(fb)) {
      a = b;
      b = c;
      c = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tol = 2.0 * eps * std::fabs(b);
    const double xm = 0.5 * (c - b);
    if (std::fabs(xm) <= tol || fb == 0.0)
      return b;
    if (std::fabs(e) >= tol && std::fabs(fa) > std::fabs(fb)) {
      const double s = fb / fa;
      double p, q;
      if (a == c) {
        p = 2.0 * xm * s;
        q = 1.0 - s;
      } else {
        const double qq = fa / fc, r = fb / fc;
        p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
        q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0.0)
        q = -q;
      p = std::fabs(p);
      if (2.0 * p < std::fmin(3.0 * xm * q - std::fabs(tol * q), std::fabs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = xm;
        e = d;
      }
    } else {
      d = xm;
      e = d;
    }
    a = b;
    fa = fb;
    b += (std::fabs(d) > tol) ? d : std::copysign(tol, xm);
    fb = f(b);
  }
  throw std::runtime_error("vdw::Thermodynamics: Brent root search did not converge");
}

// Reduced spinodal at tau < tau_c: roots of 2 x (1 - x)^2 = tau on either side of x_c = 1/3.
struct SpinodalRed {
  double x_low, x_high;
};
SpinodalRed spinodal_red(double tau) {
  const double delta = tau_c - tau;
  if (delta <= 0.0) // T below T_c by less than round-off in tau
    return {1.0 / 3.0, 1.0 / 3.0};
  auto h = [tau](double x) {
    const double s = 1.0 - x;
    return ValueSlope{2.0 * x * s * s - tau, 2.0 * s * (1.0 - 3.0 * x)};
  };
  // Starts: the square-root scaling x = 1/3 -+ sqrt(delta/2) near T_c, the asymptotes
  // x_low ~ tau/2 and x_high ~ 1 - sqrt(tau/2) for tau -> 0.
  const double r = std::sqrt(0.5 * delta);
  const bool near_c = delta < tau;
  const double g_low = near_c ? 1.0 / 3.0 - r : 0.5 * tau;
  const double g_high = near_c ? 1.0 / 3.0 + r : 1.0 - std::sqrt(0.5 * tau);
  // h < 0 at x = 0 and x = 1, h = delta > 0 at x = 1/3; h is monotone on each side.
  return {newton_bracketed(h, 0.0, 1.0 / 3.0, g_low), newton_bracketed(h, 1.0, 1.0 / 3.0, g_high)};
}
double spinodal_P(double x) { return x * x * (1.0 - 2.0 * x); } // P at 2x(1-x)^2 = tau

// Root of P(x) = Pi on a bracket where P - Pi changes sign, via the cubic
// c(x) = (1 - x)(P(x) - Pi) = x (tau - x (1 - x)) - Pi (1 - x), which has no pole at x = 1.
double isotherm_root(double Pi, double tau, double x_neg, double x_pos, double x0) {
  auto c = [Pi, tau](double x) {
    return ValueSlope{x * (tau - x * (1.0 - x)) - Pi * (1.0 - x), 3.0 * x * x - 2.0 * x + tau + Pi};
  };
  return newton_bracketed(c, x_neg, x_pos, x0);
}

// Lekner's parametrisation of the binodal (derivation in docs/thermodynamics.md). With
// w = 1/x - 1 and w_v = W e^y, w_l = W e^-y, equal p and mu hold exactly when
//   W(y) = (sinh y cosh y - y) / (y cosh y - sinh y),  tau(y) = (x_v + x_l)(1 - x_v)(1 - x_l),
// and L = T (s_v - s_l) = kB T ln(w_v/w_l) = 2 y kB T.
// Written with A = W e^-y and E = e^-2y so that nothing overflows for large y (T -> 0):
//   x_v = E/(E + A), x_l = 1/(1 + A), 1 - x_v = A/(E + A), 1 - x_l = A/(1 + A).
struct LeknerPoint {
  double x_v, x_l, tau;
};
LeknerPoint lekner(double y) {
  const double E = std::exp(-2.0 * y);
  double A;
  if (y < 1.0) {
    // Numerator and denominator of W are both O(y^3): use their series divided by y^3,
    //   N/y^3 = sum_k 4^k y^(2k-2)/(2k+1)!,  Q/y^3 = sum_k 2k y^(2k-2)/(2k+1)!,  k >= 1.
    const double y2 = y * y;
    double c = 1.0 / 6.0, four_k = 4.0, sn = 4.0 / 6.0, sq = 2.0 / 6.0;
    for (int k = 2; k < 40; ++k) {
      c *= y2 / ((2.0 * k) * (2.0 * k + 1.0));
      four_k *= 4.0;
      const double tn = four_k * c, tq = 2.0 * k * c;
      sn += tn;
      sq += tq;
      if (tn < eps * sn && tq < eps * sq)
        break;
    }
    A = (sn / sq) * std::exp(-y);
  } else {
    A = (1.0 - E * E - 4.0 * y * E) / (2.0 * (y * (1.0 + E) - (1.0 - E)));
  }
  const double x_v = E / (E + A), x_l = 1.0 / (1.0 + A);
  const double tau = (x_v + x_l) * (A / (E + A)) * (A / (1.0 + A));
  return {x_v, x_l, tau};
}

// Lekner parameter y(tau) for 0 < tau < tau_c; tau(y) decreases monotonically from tau_c at
// y = 0 to 0 as y -> infinity (tau ~ 1/(2y)).
double lekner_y(double tau) {
  const double t = tau / tau_c;
  // Starts: near T_c, x = x_c (1 -+ 2 sqrt(1 - t)) and x = 1/(3 +- 2y) give y ~ 3 sqrt(1 - t);
  // for T -> 0, tau ~ 1/(2y).
  // Kept > 0 so that the bracket search below can grow it even when t rounds to 1.
  const double y0 = std::fmax(t > 0.5 ? 3.0 * std::sqrt(1.0 - t) : 0.5 / tau, 1e-9);
  auto g = [tau](double y) { return lekner(y).tau - tau; };
  // Bracket search with explicit caps: 4^600 and 2^1100 cover every double start, and a NaN
  // from g (tau underflowed to 0) fails the comparisons and leaves the loop.
  double ya = y0, yb = y0;
  for (int k = 0; g(ya) <= 0.0; ++k) {
    if (ya < 1e-12) // tau equals tau_c to round-off: the scaling is exact there
      return y0;
    if (k == 600)
      throw std::runtime_error("vdw::Thermodynamics: no binodal parameter for tau = " + num(tau));
    ya *= 0.25;
  }
  for (int k = 0; g(yb) >= 0.0; ++k) {
    yb *= 2.0;
    if (!(yb < 1e300) || k == 1100)
      throw std::runtime_error("vdw::Thermodynamics: no binodal parameter for tau = " + num(tau));
  }
  return brent(g, ya, yb);
}

} // namespace

Thermodynamics::Thermodynamics(VanDerWaals eos) : eos_(eos) {
  auto ok = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!ok(eos_.kB) || !ok(eos_.alpha) || !ok(eos_.beta))
    throw std::invalid_argument("vdw::Thermodynamics: eos constants kB = " + num(eos_.kB) +
                                ", alpha = " + num(eos_.alpha) + ", beta = " + num(eos_.beta) +
                                " must all be finite and > 0");
}

void Thermodynamics::check_state(const char *who, double rho, double T) const {
  if (!(std::isfinite(rho) && rho > 0.0 && eos_.beta * rho < 1.0))
    throw std::invalid_argument(std::string("vdw::Thermodynamics::") + who + ": rho = " + num(rho) +
                                " must lie in (0, 1/beta) = (0, " + num(eos_.rho_max()) + ")");
  if (!(std::isfinite(T) && T > 0.0))
    throw std::invalid_argument(std::string("vdw::Thermodynamics::") + who + ": T = " + num(T) +
                                " must be finite and > 0");
}

void Thermodynamics::check_subcritical(const char *who, double T) const {
  const double Tc = eos_.T_critical();
  if (!(T > 0.0 && T < Tc))
    throw std::domain_error(std::string("vdw::Thermodynamics::") + who + ": T = " + num(T) +
                            " must satisfy 0 < T < T_c = " + num(Tc) +
                            " (two phases exist only below the critical temperature)");
}

double Thermodynamics::free_energy(double rho, double T) const {
  check_state("free_energy", rho, T);
  // ln(1/rho - beta) = ln(1 - beta rho) - ln(rho), kept apart for accuracy near both ends.
  return -eos_.kB * T * (std::log(T) + std::log1p(-eos_.beta * rho) - std::log(rho)) -
         eos_.alpha * rho;
}

double Thermodynamics::chemical_potential(double rho, double T) const {
  check_state("chemical_potential", rho, T);
  return free_energy(rho, T) + eos_.kB * T / (1.0 - eos_.beta * rho) - eos_.alpha * rho;
}

double Thermodynamics::entropy(double rho, double T) const {
  check_state("entropy", rho, T);
  return eos_.kB * (std::log(T) + std::log1p(-eos_.beta * rho) - std::log(rho) + 1.0);
}

double Thermodynamics::dp_drho(double rho, double T) const {
  check_state("dp_drho", rho, T);
  return eos_.c_isothermal_sq(rho, T);
}

double Thermodynamics::d2p_drho2(double rho, double T) const {
  check_state("d2p_drho2", rho, T);
  const double s = 1.0 - eos_.beta * rho;
  return 2.0 * eos_.kB * T * eos_.beta / (s * s * s) - 2.0 * eos_.alpha;
}

double Thermodynamics::isothermal_compressibility(double rho, double T) const {
  check_state("isothermal_compressibility", rho, T);
  const double c2 = eos_.c_isothermal_sq(rho, T);
  return c2 == 0.0 ? std::numeric_limits<double>::infinity() : 1.0 / (rho * c2);
}

CoexistencePoint Thermodynamics::critical_point() const {
  return {eos_.T_critical(), eos_.rho_critical(), eos_.rho_critical(), eos_.p_critical()};
}

SpinodalPoint Thermodynamics::spinodal(double T) const {
  check_subcritical("spinodal", T);
  const double tau = eos_.kB * T * eos_.beta / eos_.alpha;
  const SpinodalRed s = spinodal_red(tau);
  const double p_scale = eos_.alpha / (eos_.beta * eos_.beta);
  return {T, s.x_low / eos_.beta, s.x_high / eos_.beta, p_scale * spinodal_P(s.x_low),
          p_scale * spinodal_P(s.x_high)};
}

CoexistencePoint Thermodynamics::binodal(double T) const {
  check_subcritical("binodal", T);
  const double tau = eos_.kB * T * eos_.beta / eos_.alpha;
  const LeknerPoint b = lekner(lekner_y(tau));
  // The vapor side gives p without the cancellation that the liquid side has at low T.
  const double Pi = P_red(b.x_v, tau);
  return {T, b.x_v / eos_.beta, b.x_l / eos_.beta, Pi * eos_.alpha / (eos_.beta * eos_.beta)};
}

double Thermodynamics::latent_heat(double T) const {
  check_subcritical("latent_heat", T);
  const double tau = eos_.kB * T * eos_.beta / eos_.alpha;
  return 2.0 * lekner_y(tau) * eos_.kB * T;
}

CoexistencePoint Thermodynamics::binodal_newton(double T) const {
  check_subcritical("binodal_newton", T);
  const double tau = eos_.kB * T * eos_.beta / eos_.alpha;
  const double p_scale = eos_.alpha / (eos_.beta * eos_.beta);
  // Near T_c, Newton's round-off floor (~eps e^(-3/2), e = 1 - T/T_c: residuals ~eps over a
  // Jacobian ~e^(3/2)) exceeds the error of the critical expansion of the binodal (see the doc),
  //   (rho_l -+ rho_v)/(2 rho_c) = 2 sqrt(e)(1 - 13e/50 - 1359e^2/35000), 1 + 2e/5 + 128e^2/875,
  // which is O(e^(7/2)) < 1e-14 for e < 1e-4. There it is returned as is. The branch is decided
  // here, before any solve, with a tolerant threshold: within a few ulps of T_c the spinodal gap
  // is ~sqrt(eps) wide and the solves below would work on a (nearly) empty bracket with a
  // singular Jacobian. tau < tau_c gives e >= 0 already; fmax only guards against rounding.
  const double e = std::fmax(1.0 - tau / tau_c, 0.0);
  if (e < 1e-4) {
    const double half_gap = 2.0 * std::sqrt(e) * (1.0 - e * (13.0 / 50.0 + 1359.0 / 35000.0 * e));
    const double diameter = 1.0 + e * (0.4 + 128.0 / 875.0 * e);
    const double xv = (diameter - half_gap) / 3.0, xl = (diameter + half_gap) / 3.0;
    return {T, xv / eos_.beta, xl / eos_.beta, p_scale * P_red(xv, tau)};
  }
  // From here e >= 1e-4: the spinodal densities x_c -+ sqrt(e tau_c / 2) are >= 0.0077 apart.
  const SpinodalRed sp = spinodal_red(tau);
  const double P_max = spinodal_P(sp.x_low), P_min = spinodal_P(sp.x_high);

  // 1D start: for Pi in (max(P_min, 0), P_max) take the outer roots x_v(Pi), x_l(Pi);
  // F(Pi) = M(x_l) - M(x_v) has dF/dPi = 1/x_l - 1/x_v < 0 (Gibbs-Duhem), F -> +inf as
  // Pi -> 0 and F(P_max) < 0, so one root. Solved in s = ln Pi, where F is nearly linear at low T.
  auto roots = [&](double Pi) {
    const double xv = isotherm_root(Pi, tau, 0.0, sp.x_low, Pi / tau);
    const double xl = isotherm_root(Pi, tau, sp.x_high, 1.0, 0.5 * (sp.x_high + 1.0));
    return std::pair{xv, xl};
  };
  auto F = [&](double s) {
    const double Pi = std::exp(s);
    const auto [xv, xl] = roots(Pi);
    return ValueSlope{M_red(xl, tau) - M_red(xv, tau), Pi * (1.0 / xl - 1.0 / xv)};
  };
  const double s_hi = std::log(P_max);
  const double s_lo = P_min > 0.0 ? std::log(P_min) : std::log(std::numeric_limits<double>::min());
  // Start from the middle of the pressure loop near T_c, from Pi ~ e^(-1/tau) at low T.
  const double s0 = P_min > 0.0 ? std::log(0.5 * (P_min + P_max)) : -1.0 / tau;
  const auto start = roots(std::exp(newton_bracketed(F, s_hi, s_lo, s0)));
  double xv = start.first, xl = start.second;

  // Newton in (x_v, x_l) on r1 = P(x_v) - P(x_l), r2 = M(x_v) - M(x_l), Jacobian
  // [[a, -b], [a/x_v, -b/x_l]] with a = P'(x_v), b = P'(x_l) (dM/dx = P'/x).
  const double floor = 16.0 * eps * (std::pow(e, -1.5) + 1.0 / tau);
  double prev = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 50; ++it) {
    const double r1 = P_red(xv, tau) - P_red(xl, tau);
    const double r2 = M_red(xv, tau) - M_red(xl, tau);
    const double a = dP_red(xv, tau), b = dP_red(xl, tau);
    const double gap = 1.0 / xv - 1.0 / xl;
    double dxv = (r2 - r1 / xl) / (a * gap);
    double dxl = (r2 - r1 / xv) / (b * gap);
    if (!std::isfinite(dxv) || !std::isfinite(dxl))
      break;
    // Keep each density on its own stable branch (closed: the 1D start may sit on an end).
    auto inside = [&] {
      return xv - dxv > 0.0 && xv - dxv <= sp.x_low && xl - dxl >= sp.x_high && xl - dxl < 1.0;
    };
    for (int k = 0; k < 60 && !inside(); ++k) {
      dxv *= 0.5;
      dxl *= 0.5;
    }
    if (!inside()) // no admissible step: the 1D solution is as good as it gets
      return {T, xv / eos_.beta, xl / eos_.beta, p_scale * P_red(xv, tau)};
    xv -= dxv;
    xl -= dxl;
    const double step = std::fmax(std::fabs(dxv) / xv, std::fabs(dxl) / xl);
    // Converged, or at the round-off floor (steps stopped shrinking once near it).
    if (step <= 1e-13 || (step <= 100.0 * floor && step > 0.5 * prev))
      return {T, xv / eos_.beta, xl / eos_.beta, p_scale * P_red(xv, tau)};
    prev = step;
  }
  throw std::runtime_error("vdw::Thermodynamics::binodal_newton: no convergence at T = " + num(T));
}

double Thermodynamics::rho_vapor_at(double p, double T) const {
  if (!std::isfinite(p) || !(std::isfinite(T) && T > 0.0))
    throw std::invalid_argument("vdw::Thermodynamics::rho_vapor_at: p = " + num(p) +
                                ", T = " + num(T) + ": p must be finite and T finite and > 0");
  const double tau = eos_.kB * T * eos_.beta / eos_.alpha;
  const double Pi = p * eos_.beta * eos_.beta / eos_.alpha;
  double x = -1.0;
  if (tau >= tau_c) { // monotone isotherm: P runs over (0, inf)
    if (Pi > 0.0)
      x = isotherm_root(Pi, tau, 0.0, 1.0, Pi / tau);
  } else {
    const SpinodalRed sp = spinodal_red(tau);
    const double P_max = spinodal_P(sp.x_low), P_min = spinodal_P(sp.x_high);
    if (Pi > 0.0 && Pi < P_max)
      x = isotherm_root(Pi, tau, 0.0, sp.x_low, Pi / tau); // vapor branch
    else if (Pi == P_max)
      x = sp.x_low;
    else if (Pi > P_max)
      x = isotherm_root(Pi, tau, sp.x_high, 1.0, 0.5 * (1.0 + sp.x_high));
    else if (Pi > P_min) // P_min < Pi <= 0
      x = isotherm_root(Pi, tau, sp.x_high, sp.x_low, 0.5 * (sp.x_low + sp.x_high));
    else if (Pi == P_min)
      x = sp.x_high;
  }
  if (x < 0.0)
    throw std::domain_error("vdw::Thermodynamics::rho_vapor_at: no density with p(rho, T) = " +
                            num(p) + " at T = " + num(T));
  return x / eos_.beta;
}

double Thermodynamics::rho_liquid_at(double p, double T) const {
  if (!std::isfinite(p) || !(std::isfinite(T) && T > 0.0))
    throw std::invalid_argument("vdw::Thermodynamics::rho_liquid_at: p = " + num(p) +
                                ", T = " + num(T) + ": p must be finite and T finite and > 0");
  const double tau = eos_.kB * T * eos_.beta / eos_.alpha;
  const double Pi = p * eos_.beta * eos_.beta / eos_.alpha;
  double x = -1.0;
  if (tau >= tau_c) {
    if (Pi > 0.0)
      x = isotherm_root(Pi, tau, 0.0, 1.0, Pi / tau);
  } else {
    const SpinodalRed sp = spinodal_red(tau);
    const double P_min = spinodal_P(sp.x_high);
    if (Pi > P_min)
      x = isotherm_root(Pi, tau, sp.x_high, 1.0, 0.5 * (1.0 + sp.x_high)); // liquid branch
    else if (Pi == P_min)
      x = sp.x_high;
    else if (Pi > 0.0) // 0 < Pi < P_min < P_max: only the vapor branch reaches it
      x = isotherm_root(Pi, tau, 0.0, sp.x_low, Pi / tau);
  }
  if (x < 0.0)
    throw std::domain_error("vdw::Thermodynamics::rho_liquid_at: no density with p(rho, T) = " +
                            num(p) + " at T = " + num(T));
  return x / eos_.beta;
}

namespace {
void check_curve_args(const char *who, double T_min, double T_max, int n, double Tc) {
  if (!(T_min > 0.0 && T_min < T_max && T_max <= Tc) || n < 2)
    throw std::invalid_argument(std::string("vdw::Thermodynamics::") + who +
                                ": T_min = " + num(T_min) + ", T_max = " + num(T_max) +
                                ", n = " + std::to_string(n) +
                                ": need 0 < T_min < T_max <= T_c = " + num(Tc) + " and n >= 2");
}
double curve_T(double T_min, double T_max, int i, int n) {
  return i == n - 1 ? T_max : T_min + (T_max - T_min) * i / (n - 1);
}
} // namespace

std::vector<CoexistencePoint> Thermodynamics::binodal_curve(double T_min, double T_max,
                                                            int n) const {
  const double Tc = eos_.T_critical();
  check_curve_args("binodal_curve", T_min, T_max, n, Tc);
  std::vector<CoexistencePoint> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double T = curve_T(T_min, T_max, i, n);
    out.push_back(T >= Tc ? critical_point() : binodal(T));
  }
  return out;
}

std::vector<SpinodalPoint> Thermodynamics::spinodal_curve(double T_min, double T_max, int n) const {
  const double Tc = eos_.T_critical();
  check_curve_args("spinodal_curve", T_min, T_max, n, Tc);
  std::vector<SpinodalPoint> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double T = curve_T(T_min, T_max, i, n);
    const CoexistencePoint c = critical_point();
    out.push_back(T >= Tc ? SpinodalPoint{c.T, c.rho_vapor, c.rho_liquid, c.p_coex, c.p_coex}
                          : spinodal(T));
  }
  return out;
}

void write_phase_diagram_csv(std::ostream &out, const Thermodynamics &th, double T_min, int n) {
  const double Tc = th.eos().T_critical();
  const auto bin = th.binodal_curve(T_min, Tc, n);
  const auto spi = th.spinodal_curve(T_min, Tc, n);
  const auto old_flags = out.flags();
  const auto old_precision = out.precision(17);
  out.unsetf(std::ios::floatfield);
  out << "T,rho_vapor,rho_liquid,p_coex\n";
  for (const auto &b : bin)
    out << b.T << ',' << b.rho_vapor << ',' << b.rho_liquid << ',' << b.p_coex << '\n';
  out << "\nT,rho_low,rho_high,p_low,p_high\n";
  for (const auto &s : spi)
    out << s.T << ',' << s.rho_low << ',' << s.rho_high << ',' << s.p_low << ',' << s.p_high
        << '\n';
  out.flags(old_flags);
  out.precision(old_precision);
}

} // namespace vdw
