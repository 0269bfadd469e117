// Manufactured fields on a lattice that fills the periodic box (no edge): each pair term of the
// equations of motion (paper Eqs. 11-12, src/engine/force_stage.hpp) in sign and size against an
// analytic prediction.
//
// Each term's contribution to ydot is the difference of two evaluations of the same state with
// the term on and off; that difference is then compared with a prediction made here, not with the
// program's output: the continuum operator applied to the manufactured field, times the SPH
// interpolant's transfer function for a Fourier mode where the field is a mode (the kernel's 2D
// Fourier transform, by quadrature below), or times the lattice's second moment where the field
// is a polynomial (for which the SPH gradient has no truncation error on a symmetric lattice).
//
// Without the transfer functions the continuum alone misses by 1-50 % (the smoothing of a mode
// with kh = 0.8-3: e.g. the Korteweg amplitude at H = 8 dx, mode 2, is half the continuum's); with
// them the measured amplitudes match to 3e-5 - 4.5e-3, the lattice's quadrature error (below).
//
// Each scene runs twice: with the long range H0 = 2 h0 (the paper's; the RHS sweeps the short and
// long ranges over separate lists) and with one range (H0 = h0, or no long-range term), where one
// sweep does both. A wrong sign or factor in either path fails a test of that term.
#define BOOST_TEST_MODULE manufactured_fields
#include <boost/test/unit_test.hpp>

#include "scene_fixture.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

using namespace vdw;

namespace {

constexpr double pi = std::numbers::pi;

// nx x nx particles filling the box (L = nx dx, seam gap dx), at rest, ADKE off (h = h0, H = H0).
struct BoxLattice {
  Case c;
  InitialState init;
  double L = 0, dx = 0;
};

BoxLattice box_lattice(int nx, const std::vector<std::string> &extra) {
  const Case base = test::default_case();
  char box_l[40];
  std::snprintf(box_l, sizeof box_l, "box.L=%.17g", nx * base.lattice.spacing);
  std::vector<std::string> o{"lattice.nx=" + std::to_string(nx), "lattice.ny=" + std::to_string(nx),
                             box_l, "adke.enabled=false"};
  o.insert(o.end(), extra.begin(), extra.end());
  BoxLattice b;
  b.c = test::default_case(o);
  b.init = square_lattice(b.c);
  b.L = b.c.model.box.L;
  b.dx = b.c.lattice.spacing;
  return b;
}

// The scene with `term` on, and the case with it off on the same lattice: the difference of their
// right-hand sides is the term's contribution alone.
struct OnOff {
  BoxLattice on;
  Case off;
};
OnOff with_and_without(int nx, std::vector<std::string> o, const std::string &term) {
  auto off_o = o;
  o.push_back(term + "=true");
  off_o.push_back(term + "=false");
  return {box_lattice(nx, o), box_lattice(nx, off_o).c};
}

std::vector<double> rate(SphRhs &rhs, const std::vector<double> &y) {
  std::vector<double> d(y.size());
  rhs.evaluate(0.0, y.data(), d.data());
  return d;
}

// 2 pi ∫_0^h f(r) r dr by composite Simpson (the integrands below are smooth on [0, h]: a
// polynomial times J0; 4000 panels put the quadrature error below 1e-13).
template <class F> double radial_integral(F f, double h) {
  const int n = 4000;
  const double d = h / n;
  double s = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double r = k * d;
    s += (k == 0 || k == n ? 1.0 : k % 2 ? 4.0 : 2.0) * f(r) * r;
  }
  return 2.0 * pi * s * d / 3.0;
}

// The kernel interpolant of cos(k.x) is W^(k) cos(k.x), W^(k) = ∫ W cos(k.s) d^2s =
// 2 pi ∫ W J0(kr) r dr; the pair-sum gradient sum_j V_j f_j grad_i W_ij of a mode is the
// gradient of that interpolant, so it carries W^(k) too.
double smoothing_factor(double h, double k) {
  return radial_integral(
      [&](double r) { return LucyKernel::w(r, h) * std::cyl_bessel_j(0.0, k * r); }, h);
}

// The first-derivative Laplacian (laplacian.hpp) -2 sum_j V_j (f_j - f_i) W'(r)/r of cos(k.x) is
// -k^2 B(k) cos(k.x), B(k) = (2/k^2) 2 pi ∫ (-W'(r)/r)(1 - J0(kr)) r dr (-> 1 as k -> 0).
double laplacian_factor(double h, double k) {
  return 2.0 / (k * k) *
         radial_integral(
             [&](double r) {
               return -LucyKernel::dw_dr_over_r(r, h) * (1.0 - std::cyl_bessel_j(0.0, k * r));
             },
             h);
}

// Least-squares amplitude A of f_i ~ A s_i, and the largest residual |f_i - A s_i|.
struct Fit {
  double amplitude = 0, residual = 0;
};
Fit fit(const std::vector<double> &f, const std::vector<double> &s) {
  double fs = 0, ss = 0;
  for (std::size_t i = 0; i < f.size(); ++i)
    fs += f[i] * s[i], ss += s[i] * s[i];
  Fit r{fs / ss, 0.0};
  for (std::size_t i = 0; i < f.size(); ++i)
    r.residual = std::max(r.residual, std::abs(f[i] - r.amplitude * s[i]));
  return r;
}

// The lattice's second moment of the SPH gradient, mu = -sum_j V x_ij dW/dx(r_ij, h) (-> 1; its
// deviation from 1 is the quadrature error of the lattice sum). On a symmetric lattice the
// difference gradient of a linear field g.x is exactly mu g, and of a quadratic field c x^2 it is
// 2 c x mu. Computed here by a plain sum over a patch of the infinite lattice, with V = dx^2 / S
// and S = dx^2 sum_j W(r_ij, h) (the density of a uniform lattice is m S / dx^2).
double lattice_moment(double h, double dx) {
  const int reach = static_cast<int>(h / dx) + 1;
  double s = 0, m = 0;
  for (int a = -reach; a <= reach; ++a)
    for (int c = -reach; c <= reach; ++c) {
      const double x = a * dx, y = c * dx, r = std::hypot(x, y);
      s += LucyKernel::w(r, h);
      if (r > 0)
        m -= x * LucyKernel::dw_dr(r, h) * x / r;
    }
  return m / s;
}

// x - L/2 in (-L/2, L/2) for a lattice coordinate, and whether the particle is at least 2 h + dx
// from the seam (a force or heating sum at i reads gradients at partners within h, which read
// partners within h: farther than 2 h from the seam nothing sees the field's kink there).
struct Centred {
  double L, reach;
  double at(double x) const { return x - 0.5 * L; }
  bool interior(double x) const { return std::abs(at(x)) < 0.5 * L - reach; }
};

// Tolerance of a prediction through `ops` kernel sums of a mode with smoothing length h: each sum
// is a lattice quadrature of its continuum integral, with an error of the size of the second
// moment's, |mu(h) - 1| (2.3e-3 at h = 4 dx, 1.8e-4 at 8 dx); the aliased error of a mode differs
// from the moment's by O((kh)^2), covered by the factor 2 (measured: 0.96 |mu - 1| per sum at
// h = 4 dx, 0.4-0.8 at 8 dx, modes 1 and 2).
double mode_tolerance(int ops, double h, double dx) {
  return 2.0 * ops * std::abs(lattice_moment(h, dx) - 1.0);
}

} // namespace

// rho^H = rho0 + delta cos(k x), made by the masses m_i = m0 (1 + eps cos(k x_i)) on the lattice
// (then rho^H_i is exactly a cosine: the lattice is symmetric). The Korteweg tensor (Eq. 6) on it
// is K rho lap rho I + O(delta^2), and div K / rho = K grad lap rho, so the capillary acceleration
// is a_x = K k^3 delta sin(k x). Its SPH estimate carries the Laplacian's factor B_H(k) and the
// momentum sum's pair-sum gradient W^_H(k): a_x = K k^3 delta B_H W^_H sin(k x). Positive a_x
// where the density falls: the capillary force smooths the perturbation.
BOOST_AUTO_TEST_CASE(korteweg_acceleration_is_K_grad_laplacian_of_rho_H) {
  for (const std::string H0 : {"6.24", "3.12"})
    for (int mode : {1, 2}) {
      const std::vector<std::string> o{"kernel.H0=" + H0, "terms.viscosity=false",
                                       "terms.conduction=false", "korteweg.K=1"};
      OnOff scenes = with_and_without(32, o, "terms.korteweg");
      BoxLattice &b = scenes.on;
      const Case &off_c = scenes.off;
      const double k = 2.0 * pi * mode / b.L, eps = 1e-5, H = b.c.model.H0, K = b.c.model.K;
      const std::size_t n = b.init.mass.size();
      const StateLayout layout{static_cast<std::ptrdiff_t>(n), true};
      ConstStateView v(b.init.y.data(), layout);
      std::vector<double> cos_kx(n), sin_kx(n);
      for (std::size_t i = 0; i < n; ++i) {
        cos_kx[i] = std::cos(k * v.x[static_cast<Eigen::Index>(i)]);
        sin_kx[i] = std::sin(k * v.x[static_cast<Eigen::Index>(i)]);
        b.init.mass[i] *= 1.0 + eps * cos_kx[i];
      }
      SphRhs on(b.c.model, b.init.mass), off(off_c.model, b.init.mass);
      on.set_uniform_temperature(b.init.y.data(), b.c.T0);
      const auto d_on = rate(on, b.init.y), d_off = rate(off, b.init.y);
      // rho^H_i = rho^H_0 + delta cos(k x_i): the amplitude by least squares on the fluctuation.
      std::vector<double> rho_h = on.fields().rho_long;
      double mean = 0;
      for (double r : rho_h)
        mean += r / static_cast<double>(n);
      for (double &r : rho_h)
        r -= mean;
      const Fit density = fit(rho_h, cos_kx);
      std::vector<double> ax(n), ay(n);
      ConstStateView a_on(d_on.data(), layout), a_off(d_off.data(), layout);
      for (std::size_t i = 0; i < n; ++i) {
        const auto e = static_cast<Eigen::Index>(i);
        ax[i] = a_on.vx[e] - a_off.vx[e];
        ay[i] = a_on.vy[e] - a_off.vy[e];
      }
      const Fit force = fit(ax, sin_kx);
      const double continuum = K * k * k * k * density.amplitude;
      const double predicted = continuum * laplacian_factor(H, k) * smoothing_factor(H, k);
      double max_ay = 0, max_du = 0;
      for (std::size_t i = 0; i < n; ++i) {
        max_ay = std::max(max_ay, std::abs(ay[i]));
        const auto e = static_cast<Eigen::Index>(4 * n + i);
        max_du = std::max(max_du, std::abs(d_on[static_cast<std::size_t>(e)] -
                                           d_off[static_cast<std::size_t>(e)]));
      }
      BOOST_TEST_MESSAGE("H0 = " << H0 << " mode " << mode << ": delta " << density.amplitude
                                 << " (fit residual " << density.residual << "), a_x amplitude "
                                 << force.amplitude << ", continuum " << continuum
                                 << ", with transfer " << predicted << ": rel "
                                 << force.amplitude / predicted - 1.0 << ", shape residual "
                                 << force.residual / std::abs(force.amplitude) << ", max |a_y| "
                                 << max_ay << ", max |du| " << max_du);
      BOOST_TEST_CONTEXT("H0 = " << H0 << ", mode " << mode) {
        BOOST_TEST(force.amplitude > 0.0);
        // Other modes come only from the O(eps) nonlinearity (harmonics of relative size ~eps,
        // measured 6e-6): 10 eps.
        BOOST_TEST(force.residual <= 10.0 * eps * std::abs(force.amplitude));
        BOOST_TEST(std::abs(force.amplitude / predicted - 1.0) <=
                   mode_tolerance(2, H, b.dx) + 10.0 * eps);
      }
    }
}

// T = T0 + c x'^2 (x' = x - L/2, even about the middle so that T is continuous at the seam). The
// heat flux is q = -kappa grad T, and du/dt = -div q / rho = 2 kappa c / rho. On the lattice the
// difference gradient of T is 2 c x' mu exactly and the symmetric divergence of the linear q
// is again mu times exact, so du/dt = 2 kappa c mu^2 / rho: the tolerance is |mu^2 - 1|, the
// lattice moment's error, plus round-off.
BOOST_AUTO_TEST_CASE(conduction_heats_a_parabolic_temperature_at_two_kappa_c_over_rho) {
  for (const bool long_range : {true, false}) {
    std::vector<std::string> o{"terms.viscosity=false", "terms.korteweg=false"};
    if (!long_range)
      o.push_back("terms.cohesion=false");
    OnOff scenes = with_and_without(40, o, "terms.conduction");
    BoxLattice &b = scenes.on;
    const Case &off_c = scenes.off;
    const Model &model = b.c.model;
    const std::size_t n = b.init.mass.size();
    SphRhs on(model, b.init.mass), off(off_c.model, b.init.mass);
    on.set_uniform_temperature(b.init.y.data(), b.c.T0);
    // T0 + c x'^2 stays within T0 (1 + 0.4): the EOS is far from any limit.
    const double c = 0.4 * b.c.T0 / (0.25 * b.L * b.L);
    const Centred centred{b.L, 2.0 * model.h0 + b.dx};
    StateView v(b.init.y.data(), on.layout());
    for (Eigen::Index i = 0; i < v.x.size(); ++i)
      v.u[i] += model.eos.kB * c * centred.at(v.x[i]) * centred.at(v.x[i]);
    const auto d_on = rate(on, b.init.y), d_off = rate(off, b.init.y);
    const double mu = lattice_moment(model.h0, b.dx);
    const double rho = on.fields().rho[0]; // uniform lattice: every rho_i the same
    const double expected = 2.0 * model.kappa * c / rho;
    ConstStateView a_on(d_on.data(), on.layout()), a_off(d_off.data(), on.layout());
    double worst = 0;
    int count = 0;
    for (Eigen::Index i = 0; i < v.x.size(); ++i) {
      if (!centred.interior(v.x[i]))
        continue;
      ++count;
      const double T_expected = b.c.T0 + c * centred.at(v.x[i]) * centred.at(v.x[i]);
      BOOST_TEST_REQUIRE(std::abs(on.fields().T[static_cast<std::size_t>(i)] - T_expected) <=
                         1e-14);
      worst = std::max(worst, std::abs((a_on.u[i] - a_off.u[i]) / expected - 1.0));
    }
    BOOST_TEST_MESSAGE("long range " << long_range << ": " << count << " interior particles, mu = "
                                     << mu << ", |mu^2 - 1| = " << std::abs(mu * mu - 1.0)
                                     << ", worst relative deviation " << worst);
    BOOST_TEST_REQUIRE(count >= 100);
    // Round-off: du sums ~50 terms of size kappa |grad T| m |grad W| / rho^2 ~ du itself.
    BOOST_TEST(worst <= std::abs(mu * mu - 1.0) + 1e-10, "long range " << long_range);
    (void)n;
  }
}

// Linear velocity fields v = G x' (x' centred as above; interior particles only). The SPH gradient
// is mu G exactly, the viscous stress (Eq. 4 with d = 2) is eta (grad v + grad v^t) +
// (zeta - eta) div v I, uniform: its divergence, the viscous acceleration, vanishes, and the
// viscous heating is T'_visc : grad v / rho, times mu^2 on the lattice:
//   shear       v_x = g y':  du/dt = eta g^2 / rho
//   compression v_x = g x':  du/dt = (eta + zeta) g^2 / rho  (2 eta g^2 + (zeta - eta) g^2)
// The difference of viscosity on and off removes the pressure work -p div v / rho, common to both.
BOOST_AUTO_TEST_CASE(viscous_heating_of_linear_shear_and_compression) {
  for (const bool long_range : {true, false})
    for (const bool shear : {true, false}) {
      std::vector<std::string> o{"terms.conduction=false", "terms.korteweg=false"};
      if (!long_range)
        o.push_back("terms.cohesion=false");
      OnOff scenes = with_and_without(40, o, "terms.viscosity");
      BoxLattice &b = scenes.on;
      const Case &off_c = scenes.off;
      const Model &model = b.c.model;
      SphRhs on(model, b.init.mass), off(off_c.model, b.init.mass);
      on.set_uniform_temperature(b.init.y.data(), b.c.T0);
      const double g = 0.01;
      const Centred centred{b.L, 2.0 * model.h0 + b.dx};
      StateView v(b.init.y.data(), on.layout());
      for (Eigen::Index i = 0; i < v.x.size(); ++i)
        v.vx[i] = g * centred.at(shear ? v.y[i] : v.x[i]);
      const auto d_on = rate(on, b.init.y), d_off = rate(off, b.init.y);
      const double mu = lattice_moment(model.h0, b.dx);
      const double rho = on.fields().rho[0];
      const double coefficient = shear ? model.eta : model.eta + model.zeta;
      const double expected = coefficient * g * g / rho;
      ConstStateView a_on(d_on.data(), on.layout()), a_off(d_off.data(), on.layout());
      double worst = 0, worst_force = 0;
      int count = 0;
      for (Eigen::Index i = 0; i < v.x.size(); ++i) {
        if (!centred.interior(shear ? v.y[i] : v.x[i]))
          continue;
        ++count;
        worst = std::max(worst, std::abs((a_on.u[i] - a_off.u[i]) / expected - 1.0));
        worst_force = std::max(
            {worst_force, std::abs(a_on.vx[i] - a_off.vx[i]), std::abs(a_on.vy[i] - a_off.vy[i])});
      }
      BOOST_TEST_MESSAGE((shear ? "shear" : "compression")
                         << ", long range " << long_range << ": " << count
                         << " interior, mu^2 - 1 = " << mu * mu - 1.0
                         << ", worst heating deviation " << worst << ", largest viscous force "
                         << worst_force << " (eta g mu k-scale " << model.eta * g / model.h0
                         << ")");
      BOOST_TEST_CONTEXT((shear ? "shear" : "compression") << ", long range " << long_range) {
        BOOST_TEST_REQUIRE(count >= 100);
        BOOST_TEST(worst <= std::abs(mu * mu - 1.0) + 1e-10);
        // A uniform stress has no divergence: what is left is the rounding of ~50-term sums of
        // eta g m |grad W| / rho^2 ~ eta g / h (0.003 here), a few 1e-15 at most.
        BOOST_TEST(worst_force <= 1e-13);
      }
    }
}

// Sinusoidal shear v_x = v0 sin(k y): the viscous acceleration is (eta / rho) d^2 v_x / dy^2 =
// -eta k^2 v0 sin(k y) / rho. Its SPH estimate is two difference/pair-sum gradients of a mode,
// each carrying the kernel's smoothing factor W^_h(k): a_x = -eta k^2 W^_h(k)^2 v0 sin(k y) / rho.
BOOST_AUTO_TEST_CASE(viscous_acceleration_of_sinusoidal_shear) {
  for (const bool long_range : {true, false})
    for (int mode : {1, 2}) {
      std::vector<std::string> o{"terms.conduction=false", "terms.korteweg=false"};
      if (!long_range)
        o.push_back("terms.cohesion=false");
      OnOff scenes = with_and_without(32, o, "terms.viscosity");
      BoxLattice &b = scenes.on;
      const Case &off_c = scenes.off;
      const Model &model = b.c.model;
      const std::size_t n = b.init.mass.size();
      SphRhs on(model, b.init.mass), off(off_c.model, b.init.mass);
      on.set_uniform_temperature(b.init.y.data(), b.c.T0);
      const double k = 2.0 * pi * mode / b.L, v0 = 0.01;
      StateView v(b.init.y.data(), on.layout());
      std::vector<double> sin_ky(n);
      for (std::size_t i = 0; i < n; ++i) {
        sin_ky[i] = std::sin(k * v.y[static_cast<Eigen::Index>(i)]);
        v.vx[static_cast<Eigen::Index>(i)] = v0 * sin_ky[i];
      }
      const auto d_on = rate(on, b.init.y), d_off = rate(off, b.init.y);
      ConstStateView a_on(d_on.data(), on.layout()), a_off(d_off.data(), on.layout());
      std::vector<double> ax(n);
      for (std::size_t i = 0; i < n; ++i)
        ax[i] = a_on.vx[static_cast<Eigen::Index>(i)] - a_off.vx[static_cast<Eigen::Index>(i)];
      const Fit force = fit(ax, sin_ky);
      const double rho = on.fields().rho[0];
      const double continuum = -model.eta * k * k * v0 / rho;
      const double w = smoothing_factor(model.h0, k);
      const double predicted = continuum * w * w;
      BOOST_TEST_MESSAGE("long range " << long_range << " mode " << mode << ": a_x amplitude "
                                       << force.amplitude << ", continuum " << continuum
                                       << ", with transfer " << predicted << ": rel "
                                       << force.amplitude / predicted - 1.0 << ", shape residual "
                                       << force.residual / std::abs(force.amplitude));
      BOOST_TEST_CONTEXT("long range " << long_range << ", mode " << mode) {
        BOOST_TEST(force.amplitude < 0.0);
        // Linear in v: the same mode out, up to the sums' rounding (~4e-13 measured); 1e-9.
        BOOST_TEST(force.residual <= 1e-9 * std::abs(force.amplitude));
        BOOST_TEST(std::abs(force.amplitude / predicted - 1.0) <=
                   mode_tolerance(2, model.h0, b.dx));
      }
    }
}

// Cohesion (Eq. 11 second term, cohesion.hpp): a = 2 alpha sum_j m_j grad_i W^H_ij, which is
// exactly 2 alpha times the gradient of the interpolated field rho^H(x) = sum_j m_j W^H(x - x_j) at
// x_i. On rho^H = rho^H_0 + delta cos(k x) (masses as in the Korteweg test) it is
// a_x = -2 alpha k delta sin(k x): toward the denser fluid. delta is rho^H's measured amplitude,
// already smoothed, so no transfer function enters; what is left is the lattice's quadrature error
// of the pair-sum gradient of a mode against k times its sum.
BOOST_AUTO_TEST_CASE(cohesive_force_is_two_alpha_grad_rho_H) {
  for (const std::string H0 : {"6.24", "3.12"})
    for (int mode : {1, 2}) {
      const std::vector<std::string> o{"kernel.H0=" + H0, "terms.viscosity=false",
                                       "terms.conduction=false", "terms.korteweg=false"};
      OnOff scenes = with_and_without(32, o, "terms.cohesion");
      BoxLattice &b = scenes.on;
      const Case &off_c = scenes.off;
      const double k = 2.0 * pi * mode / b.L, eps = 1e-3, alpha = b.c.model.eos.alpha;
      const std::size_t n = b.init.mass.size();
      std::vector<double> cos_kx(n), sin_kx(n);
      {
        const StateLayout layout{static_cast<std::ptrdiff_t>(n), true};
        ConstStateView v(b.init.y.data(), layout);
        for (std::size_t i = 0; i < n; ++i) {
          cos_kx[i] = std::cos(k * v.x[static_cast<Eigen::Index>(i)]);
          sin_kx[i] = std::sin(k * v.x[static_cast<Eigen::Index>(i)]);
          b.init.mass[i] *= 1.0 + eps * cos_kx[i];
        }
      }
      SphRhs on(b.c.model, b.init.mass), off(off_c.model, b.init.mass);
      // Each model's own U for T = T0 (T = (U + alpha rho^H)/kB with cohesion, U/kB without), so
      // that the repulsive pressure, and so the stress, is the same in both.
      std::vector<double> y_off = b.init.y;
      on.set_uniform_temperature(b.init.y.data(), b.c.T0);
      off.set_uniform_temperature(y_off.data(), b.c.T0);
      const auto d_on = rate(on, b.init.y), d_off = rate(off, y_off);
      std::vector<double> rho_h = on.fields().rho_long;
      double mean = 0;
      for (double r : rho_h)
        mean += r / static_cast<double>(n);
      for (double &r : rho_h)
        r -= mean;
      const Fit density = fit(rho_h, cos_kx);
      ConstStateView a_on(d_on.data(), on.layout()), a_off(d_off.data(), on.layout());
      std::vector<double> ax(n);
      double max_ay = 0, max_du = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const auto e = static_cast<Eigen::Index>(i);
        ax[i] = a_on.vx[e] - a_off.vx[e];
        max_ay = std::max(max_ay, std::abs(a_on.vy[e] - a_off.vy[e]));
        max_du = std::max(max_du, std::abs(a_on.u[e]));
      }
      const Fit force = fit(ax, sin_kx);
      const double predicted = -2.0 * alpha * k * density.amplitude;
      BOOST_TEST_MESSAGE("H0 = " << H0 << " mode " << mode << ": a_x amplitude " << force.amplitude
                                 << ", predicted " << predicted << ": rel "
                                 << force.amplitude / predicted - 1.0 << ", shape residual "
                                 << force.residual / std::abs(force.amplitude) << ", max |a_y| "
                                 << max_ay << ", max |du| at rest " << max_du);
      BOOST_TEST_CONTEXT("H0 = " << H0 << ", mode " << mode) {
        BOOST_TEST(force.amplitude < 0.0);
        // The force is linear in the masses, so a mode in gives the same mode out; the rest is the
        // rounding of the sums, ~5e-12 of the amplitude (measured); 1e-9.
        BOOST_TEST(force.residual <= 1e-9 * std::abs(force.amplitude));
        BOOST_TEST(std::abs(force.amplitude / predicted - 1.0) <=
                   mode_tolerance(1, b.c.model.H0, b.dx));
      }
    }
}

// Cohesive heating (Eq. 12 second term): du/dt = alpha sum_j m_j (v_j - v_i).grad_i W^H_ij =
// -alpha d rho^H_i / dt, the rate of the cohesive energy -alpha rho^H (docs/deviations.md, Sec. 5).
// For v_x = v0 sin(k x) on the uniform lattice d rho^H/dt = -rho^H_0 d<v_x>/dx, <.> the H
// interpolant, so du/dt = alpha rho^H_0 W^_H(k) k v0 cos(k x): the fluid cools where it is
// compressed (the thermal energy is U + alpha rho^H, and cohesion alone does no thermal work).
BOOST_AUTO_TEST_CASE(cohesive_heating_is_minus_alpha_d_rho_H_dt) {
  for (const std::string H0 : {"6.24", "3.12"})
    for (int mode : {1, 2}) {
      const std::vector<std::string> o{"kernel.H0=" + H0, "terms.viscosity=false",
                                       "terms.conduction=false", "terms.korteweg=false"};
      OnOff scenes = with_and_without(32, o, "terms.cohesion");
      BoxLattice &b = scenes.on;
      const Case &off_c = scenes.off;
      const Model &model = b.c.model;
      const double k = 2.0 * pi * mode / b.L, v0 = 0.01, alpha = model.eos.alpha;
      const std::size_t n = b.init.mass.size();
      SphRhs on(model, b.init.mass), off(off_c.model, b.init.mass);
      std::vector<double> y_off = b.init.y;
      on.set_uniform_temperature(b.init.y.data(), b.c.T0);
      off.set_uniform_temperature(y_off.data(), b.c.T0);
      std::vector<double> cos_kx(n);
      StateView v(b.init.y.data(), on.layout()), w(y_off.data(), on.layout());
      for (std::size_t i = 0; i < n; ++i) {
        const auto e = static_cast<Eigen::Index>(i);
        cos_kx[i] = std::cos(k * v.x[e]);
        v.vx[e] = w.vx[e] = v0 * std::sin(k * v.x[e]);
      }
      const auto d_on = rate(on, b.init.y), d_off = rate(off, y_off);
      ConstStateView a_on(d_on.data(), on.layout()), a_off(d_off.data(), on.layout());
      std::vector<double> du(n);
      for (std::size_t i = 0; i < n; ++i)
        du[i] = a_on.u[static_cast<Eigen::Index>(i)] - a_off.u[static_cast<Eigen::Index>(i)];
      const Fit heating = fit(du, cos_kx);
      const double rho_h = on.fields().rho_long[0];
      const double continuum = alpha * rho_h * k * v0;
      const double predicted = continuum * smoothing_factor(model.H0, k);
      BOOST_TEST_MESSAGE("H0 = " << H0 << " mode " << mode << ": du amplitude " << heating.amplitude
                                 << ", continuum " << continuum << ", with transfer " << predicted
                                 << ": rel " << heating.amplitude / predicted - 1.0
                                 << ", shape residual "
                                 << heating.residual / std::abs(heating.amplitude));
      BOOST_TEST_CONTEXT("H0 = " << H0 << ", mode " << mode) {
        BOOST_TEST(heating.amplitude > 0.0);
        // A mode in gives the same mode out (the response is linear in v): what else is there is
        // the rounding of the sums, ~1e-14 of the amplitude (measured); 1e-9.
        BOOST_TEST(heating.residual <= 1e-9 * std::abs(heating.amplitude));
        BOOST_TEST(std::abs(heating.amplitude / predicted - 1.0) <=
                   mode_tolerance(1, model.H0, b.dx));
      }
    }
}
