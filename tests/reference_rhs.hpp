// A scalar reference for the SPH right-hand side y' = f(t, y) of vdw::SphRhs::evaluate: plain
// loops over all pairs (i, j) with the minimum image in the periodic box, no neighbor list, no
// cells, no SIMD, none of the RHS engine's code. It calls only the scalar kernel functions
// (kernel.hpp) and the equation of state (eos.hpp), which have their own tests; each term's pair
// algebra is written out here, in the order of the algorithm:
//
//   1. pilot density  rho~_i = sum_j m_j W(r_ij, h_p)                                  (Eq. 10)
//   2. ADKE           log g = mean_i log rho~_i (or log of adke.reference_density)     (Eq. 24)
//                     lambda_i = k exp(-epsilon (log rho~_i - log g)), clipped         (Eq. 23)
//                     h_i = lambda_i h0,  H_i = lambda_i H0 (or H0)
//   3. densities      rho_i = sum_j m_j W(r_ij, h_ij),  rho^H_i = sum_j m_j W(r_ij, H_ij)
//   4. EOS            T_i from (rho^H_i, U_i), p_rep,i = p_rep(rho_i, T_i)            (Eqs. 7-8)
//   5. gradients      grad v, grad T (h_ij, V_ij = m_j/rho_ij); grad rho^H, lap rho^H
//                     (H_ij, V_j = m_j/rho^H_j)                                   (Eqs. 14, 18)
//                     and, with kernel.renormalize_pressure, sum_j m_j x_ij . grad_i W_ij (h_ij)
//   6. tensors        T' = -p_rep I + viscous stress (Eq. 4), Korteweg K (Eq. 6); p_rep divided
//                     by max(S_i, 1/2), S_i = -(that sum)/(2 rho_i), where it is renormalized
//   7. rates          dv/dt: stress divergence, cohesion, Korteweg stress        (Eq. 11)
//                     dU/dt: stress work, cohesive heating, conduction           (Eq. 12)
//                     and, where it is on, Monaghan's artificial viscosity (not in the paper)
// with the deviations from the printed equations of docs/deviations.md.
//
// Every number carries a bound on its rounding error (Bounded): |v - exact| <= e to first order,
// "exact" being the same expressions in exact arithmetic on the same (exact) state. The bound
// holds for any evaluation that performs the same operations up to the order of its sums and a
// few roundings more or fewer per kernel value (see BoundedSum and kernel_w), i.e. for SphRhs as
// well as for this reference, so the two differ by at most 2 e.
#pragma once

#include "vdwsph/kernel.hpp"
#include "vdwsph/model.hpp"
#include "vdwsph/state.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

namespace vdw::reference {

// u = eps/2: every correctly rounded operation returns (exact result)(1 + delta), |delta| <= u.
inline constexpr double unit_roundoff = 0x1p-53;
// Higham's gamma_n = n u / (1 - n u) (Accuracy and Stability of Numerical Algorithms, Sec. 3.1).
inline double gamma_n(double n) { return n * unit_roundoff / (1.0 - n * unit_roundoff); }

// A value and a bound on its rounding error. The operations propagate the bound to first order
// (|a| e_b + |b| e_a for a product, and so on) and add the rounding of the operation itself,
// u |result|. Constants of the model (h0, eta, kB, ...) and the state are exact inputs.
struct Bounded {
  double v = 0.0, e = 0.0;
};

inline Bounded exact(double v) { return {v, 0.0}; }
inline Bounded rounded(double v, double e) { return {v, e + unit_roundoff * std::abs(v)}; }

inline Bounded operator-(Bounded a) { return {-a.v, a.e}; }
inline Bounded operator+(Bounded a, Bounded b) { return rounded(a.v + b.v, a.e + b.e); }
inline Bounded operator-(Bounded a, Bounded b) { return rounded(a.v - b.v, a.e + b.e); }
inline Bounded operator*(Bounded a, Bounded b) {
  return rounded(a.v * b.v, std::abs(a.v) * b.e + std::abs(b.v) * a.e);
}
// Divisors are densities, smoothing lengths and 1 - beta rho: positive and far from 0.
inline Bounded operator/(Bounded a, Bounded b) {
  const double q = a.v / b.v;
  return rounded(q, (a.e + std::abs(q) * b.e) / std::abs(b.v));
}
inline Bounded operator+(double a, Bounded b) { return exact(a) + b; }
inline Bounded operator+(Bounded a, double b) { return a + exact(b); }
inline Bounded operator-(double a, Bounded b) { return exact(a) - b; }
inline Bounded operator-(Bounded a, double b) { return a - exact(b); }
inline Bounded operator*(double a, Bounded b) { return exact(a) * b; }
inline Bounded operator*(Bounded a, double b) { return a * exact(b); }
inline Bounded operator/(Bounded a, double b) { return a / exact(b); }

inline Bounded sqrt(Bounded a) {
  const double s = std::sqrt(a.v);
  return rounded(s, a.e / (2.0 * s));
}
// glibc's log and exp are within 1 ulp (2u relative) of the exact function.
inline Bounded log(Bounded a) {
  const double l = std::log(a.v);
  return {l, a.e / a.v + 2.0 * unit_roundoff * std::abs(l)};
}
inline Bounded exp(Bounded a) {
  const double x = std::exp(a.v);
  return {x, x * a.e + 2.0 * unit_roundoff * x};
}
// Clipping is 1-Lipschitz: the clipped values differ by no more than the unclipped ones.
inline Bounded clamp(Bounded a, double lo, double hi) { return {std::clamp(a.v, lo, hi), a.e}; }

// A sum of n computed terms t_k in any order (any binary tree) has rounding error at most
// gamma_{n-1} sum_k |t_k| (Higham, Eq. 4.4), to which the terms' own errors add. S = sum |t_k| is
// kept beside the value: it is the "sum of the absolute values of the contributions".
struct BoundedSum {
  double v = 0.0, abs = 0.0, e = 0.0;
  std::size_t n = 0;

  void add(Bounded t) {
    v += t.v;
    abs += std::abs(t.v);
    e += t.e;
    ++n;
  }
  Bounded value() const { return {v, e + gamma_n(n > 0 ? double(n - 1) : 0.0) * abs}; }
};

// W(r, h) and w(r, h) = (dW/dr)/r with their bounds. Both kernels are W = F(q)/h^2 and
// w = G(q)/h^4 with q = r/h, F and G zero from q = 1 on and Lipschitz on [0, inf) with
// |F'| <= 3 F(0) and |G'| <= 3 |G(0)| (Lucy: max |F'| = 16/9 F(0) at q = 1/3, |G'| <= 2 |G(0)|;
// Wendland C2: 2.11 F(0) at q = 1/4, 3 |G(0)|). So an error dq in q moves W by at most
// 3 W(0, h) dq, also across the support's edge, where one evaluation may give 0 and the other not.
// Either form of q (r/h here, r (1/h) in SphRhs: one rounding more) is within q.e + u q of exact.
// The rest of each form (the prefactor and the polynomial in q, at most 12 roundings in either
// form, of factors that are all positive for q < 1) is bounded by gamma_16 relative. At fixed q,
// W ~ h^-2 and w ~ h^-4: an error dh moves them by 2 W dh/h and 4 |w| dh/h.
template <class Kernel> Bounded kernel_w(Bounded r, Bounded h) {
  const Bounded q = r / h;
  const double dq = q.e + unit_roundoff * q.v;
  if (q.v >= 1.0 + 2.0 * dq) // beyond the support in both evaluations: exactly 0
    return {};
  const double w = Kernel::w(r.v, h.v);
  return {w, 3.0 * Kernel::w0(h.v) * dq + 2.0 * w * h.e / h.v + gamma_n(16) * w};
}
template <class Kernel> Bounded kernel_w_over_r(Bounded r, Bounded h) {
  const Bounded q = r / h;
  const double dq = q.e + unit_roundoff * q.v;
  if (q.v >= 1.0 + 2.0 * dq)
    return {};
  const double w = Kernel::dw_dr(r.v, h.v) / r.v;
  const double w_at_0 = std::abs(Kernel::dw_dr_over_r(0.0, h.v));
  return {w, 3.0 * w_at_0 * dq + 4.0 * std::abs(w) * h.e / h.v + gamma_n(16) * std::abs(w)};
}

struct Vec {
  Bounded x, y;
};
struct Tensor { // symmetric
  Bounded xx, xy, yy;
};

// Everything the reference computes, per particle in state order.
struct Result {
  std::vector<Bounded> rho_pilot, lambda, h, H, rho, rho_long, T, p_rep;
  std::vector<Bounded> dvx_dx, dvx_dy, dvy_dx, dvy_dy, dT_dx, dT_dy;
  std::vector<Bounded> drho_dx, drho_dy, lap_rho, pressure_factor_sum;
  std::vector<Bounded> sxx, sxy, syy, kxx, kxy, kyy;
  std::vector<Bounded> ydot; // StateLayout order: x, y, vx, vy, (U)
};

template <class Kernel>
Result evaluate_with(const Model &model, std::span<const double> mass, std::span<const double> y) {
  const auto n = mass.size();
  const StateLayout layout{static_cast<std::ptrdiff_t>(n), model.energy};
  const auto at = [&](std::ptrdiff_t block, std::size_t i) {
    return y[static_cast<std::size_t>(block) + i];
  };
  const auto x = [&](std::size_t i) { return at(layout.offset_x(), i); };
  const auto yy = [&](std::size_t i) { return at(layout.offset_y(), i); };
  const auto vx = [&](std::size_t i) { return exact(at(layout.offset_vx(), i)); };
  const auto vy = [&](std::size_t i) { return exact(at(layout.offset_vy(), i)); };
  const auto m = [&](std::size_t i) { return exact(mass[i]); };
  const double L = model.box.L;
  const bool long_range = model.cohesion || model.korteweg;
  const bool conduction = model.conduction && model.energy;

  // x_ij = x_i - x_j, minimum image: both roundings (x_i - x_j, then the image shift) are at most
  // u |x_i - x_j| + u |x_ij|.
  struct Separation {
    Bounded dx, dy, r;
  };
  const auto separation = [&](std::size_t i, std::size_t j) {
    const double ax = x(i) - x(j), ay = yy(i) - yy(j);
    const double dx = model.box.min_image(ax), dy = model.box.min_image(ay);
    const Bounded bx{dx, unit_roundoff * (std::abs(ax) + std::abs(dx))};
    const Bounded by{dy, unit_roundoff * (std::abs(ay) + std::abs(dy))};
    return Separation{bx, by, sqrt(bx * bx + by * by)};
  };
  // The pairs j != i within a cutoff (with a margin far above rounding: the kernels decide).
  const auto near = [&](std::size_t i, std::size_t j, double cutoff) {
    const double dx = model.box.min_image(x(i) - x(j)), dy = model.box.min_image(yy(i) - yy(j));
    return j != i && dx * dx + dy * dy < cutoff * cutoff * (1.0 + 1e-8);
  };

  Result out;
  auto fields = {&out.rho_pilot, &out.lambda,   &out.h,       &out.H,
                 &out.rho,       &out.rho_long, &out.T,       &out.p_rep,
                 &out.dvx_dx,    &out.dvx_dy,   &out.dvy_dx,  &out.dvy_dy,
                 &out.dT_dx,     &out.dT_dy,    &out.drho_dx, &out.drho_dy,
                 &out.lap_rho,   &out.sxx,      &out.sxy,     &out.syy,
                 &out.kxx,       &out.kxy,      &out.kyy,     &out.pressure_factor_sum};
  for (auto *f : fields)
    f->assign(n, Bounded{});

  // 1-2. Pilot density and ADKE (Eqs. 10, 23, 24; docs/deviations.md sections 6 and 11).
  const AdkeParameters &adke = model.adke;
  if (adke.enabled) {
    const double hp = model.pilot_h();
    for (std::size_t i = 0; i < n; ++i) {
      BoundedSum rho;
      rho.add(m(i) * kernel_w<Kernel>(exact(0.0), exact(hp))); // the particle itself
      for (std::size_t j = 0; j < n; ++j)
        if (near(i, j, hp))
          rho.add(m(j) * kernel_w<Kernel>(separation(i, j).r, exact(hp)));
      out.rho_pilot[i] = rho.value();
    }
    Bounded log_g;
    if (adke.reference_density > 0.0) {
      log_g = log(exact(adke.reference_density));
    } else {
      BoundedSum sum_log;
      for (std::size_t i = 0; i < n; ++i)
        sum_log.add(log(out.rho_pilot[i]));
      log_g = sum_log.value() / static_cast<double>(n);
    }
    // lambda scales h0, and H0 only when the long range is on and follows lambda: the largest
    // scaled support stays a hair below L/2, where the minimum image is the only image.
    const double scaled_support =
        long_range && adke.scale_long_range ? std::max(model.H0, model.h0) : model.h0;
    const double box_cap = 0.5 * L / scaled_support * (1.0 - 1e-12);
    const double cap = std::min(adke.lambda_max, box_cap);
    for (std::size_t i = 0; i < n; ++i) {
      const Bounded lambda = adke.k * exp(-adke.epsilon * (log(out.rho_pilot[i]) - log_g));
      out.lambda[i] = clamp(lambda, adke.lambda_min, cap);
    }
  } else {
    std::fill(out.lambda.begin(), out.lambda.end(), exact(1.0));
  }
  for (std::size_t i = 0; i < n; ++i) {
    out.h[i] = adke.enabled ? out.lambda[i] * model.h0 : exact(model.h0);
    out.H[i] = adke.enabled && adke.scale_long_range ? out.lambda[i] * model.H0 : exact(model.H0);
  }
  // The symmetrized smoothing lengths of a pair (Sec. III: h_ij = (h_i + h_j)/2).
  const auto h_ij = [&](std::size_t i, std::size_t j) { return 0.5 * (out.h[i] + out.h[j]); };
  const auto H_ij = [&](std::size_t i, std::size_t j) { return 0.5 * (out.H[i] + out.H[j]); };
  const auto cutoff = [](Bounded s) { return s.v + s.e; };

  // 3. Densities (Eq. 10): rho with h_ij, rho^H with H_ij (only the long range reads it).
  for (std::size_t i = 0; i < n; ++i) {
    BoundedSum rho, rho_long;
    rho.add(m(i) * kernel_w<Kernel>(exact(0.0), h_ij(i, i)));
    if (long_range)
      rho_long.add(m(i) * kernel_w<Kernel>(exact(0.0), H_ij(i, i)));
    for (std::size_t j = 0; j < n; ++j) {
      if (near(i, j, cutoff(h_ij(i, j))))
        rho.add(m(j) * kernel_w<Kernel>(separation(i, j).r, h_ij(i, j)));
      if (long_range && near(i, j, cutoff(H_ij(i, j))))
        rho_long.add(m(j) * kernel_w<Kernel>(separation(i, j).r, H_ij(i, j)));
    }
    out.rho[i] = rho.value();
    out.rho_long[i] = long_range ? rho_long.value() : out.rho[i];
  }

  // 4. Equation of state. The cohesive energy per unit mass is -alpha rho^H (deviations.md
  // section 5), so kB T = U + alpha rho^H; without cohesion there is no cohesive energy and
  // kB T = U. The repulsive pressure takes the short-range rho (Eq. 7).
  const VanDerWaals &eos = model.eos;
  for (std::size_t i = 0; i < n; ++i) {
    if (!model.energy)
      out.T[i] = exact(model.T_isothermal);
    else if (model.cohesion)
      out.T[i] = eos.temperature(out.rho_long[i], exact(at(layout.offset_u(), i)));
    else
      out.T[i] = exact(at(layout.offset_u(), i)) / eos.kB;
    out.p_rep[i] = eos.p_repulsive(out.rho[i], out.T[i]);
  }

  // 5. Gradients in difference form, grad_i W_ij = w(r_ij) x_ij (Eq. 14, gradient.hpp): grad v
  // and grad T with h_ij and V_ij = m_j / ((rho_i + rho_j)/2); grad rho^H with H_ij and
  // V_j = m_j / rho^H_j, and lap rho^H = -2 sum_j V_j (rho^H_j - rho^H_i) w^H_ij (Eq. 18 with the
  // sign of deviations.md section 1).
  for (std::size_t i = 0; i < n; ++i) {
    BoundedSum gxx, gxy, gyx, gyy, gTx, gTy, grx, gry, lap, pf;
    for (std::size_t j = 0; j < n; ++j) {
      if (model.renormalize_pressure && near(i, j, cutoff(h_ij(i, j)))) {
        const Separation s = separation(i, j);
        const Bounded w = kernel_w_over_r<Kernel>(s.r, h_ij(i, j));
        pf.add(m(j) * (s.dx * (w * s.dx) + s.dy * (w * s.dy)));
      }
      if ((model.viscosity || conduction) && near(i, j, cutoff(h_ij(i, j)))) {
        const Separation s = separation(i, j);
        const Bounded w = kernel_w_over_r<Kernel>(s.r, h_ij(i, j));
        const Vec g{w * s.dx, w * s.dy};
        const Bounded V = m(j) / (0.5 * (out.rho[i] + out.rho[j]));
        if (model.viscosity) {
          const Bounded dvx = vx(j) - vx(i), dvy = vy(j) - vy(i);
          gxx.add(V * dvx * g.x);
          gxy.add(V * dvx * g.y);
          gyx.add(V * dvy * g.x);
          gyy.add(V * dvy * g.y);
        }
        if (conduction) {
          const Bounded dT = out.T[j] - out.T[i];
          gTx.add(V * dT * g.x);
          gTy.add(V * dT * g.y);
        }
      }
      if (model.korteweg && near(i, j, cutoff(H_ij(i, j)))) {
        const Separation s = separation(i, j);
        const Bounded w = kernel_w_over_r<Kernel>(s.r, H_ij(i, j));
        const Bounded V = m(j) / out.rho_long[j];
        const Bounded drho = out.rho_long[j] - out.rho_long[i];
        grx.add(V * drho * (w * s.dx));
        gry.add(V * drho * (w * s.dy));
        lap.add(-2.0 * (V * drho * w));
      }
    }
    out.dvx_dx[i] = gxx.value(), out.dvx_dy[i] = gxy.value();
    out.dvy_dx[i] = gyx.value(), out.dvy_dy[i] = gyy.value();
    out.dT_dx[i] = gTx.value(), out.dT_dy[i] = gTy.value();
    out.drho_dx[i] = grx.value(), out.drho_dy[i] = gry.value(), out.lap_rho[i] = lap.value();
    out.pressure_factor_sum[i] = pf.value();
  }

  // 6. The reduced stress T' = -p_rep I + eta (grad v + grad v^t) + (zeta - eta) (div v) I (Eq. 4
  // in 2D, deviations.md section 7) and the Korteweg tensor of rho^H,
  // K = K_g (rho^H lap rho^H + |grad rho^H|^2 / 2) I - K_g grad rho^H (x) grad rho^H (Eq. 6).
  std::vector<Tensor> S(n), K(n);
  for (std::size_t i = 0; i < n; ++i) {
    Bounded p = out.p_rep[i];
    if (model.renormalize_pressure) {
      const Bounded factor = -out.pressure_factor_sum[i] / (2.0 * out.rho[i]);
      p = p / (factor.v >= 0.5 ? factor : exact(0.5));
    }
    S[i] = {-p, exact(0.0), -p};
    if (model.viscosity) {
      const Bounded div = out.dvx_dx[i] + out.dvy_dy[i];
      const Bounded bulk = (model.zeta - model.eta) * div;
      S[i].xx = -p + 2.0 * model.eta * out.dvx_dx[i] + bulk;
      S[i].xy = model.eta * (out.dvx_dy[i] + out.dvy_dx[i]);
      S[i].yy = -p + 2.0 * model.eta * out.dvy_dy[i] + bulk;
    }
    out.sxx[i] = S[i].xx, out.sxy[i] = S[i].xy, out.syy[i] = S[i].yy;
    if (model.korteweg) {
      const Bounded gx = out.drho_dx[i], gy = out.drho_dy[i];
      const Bounded iso = model.K * (out.rho_long[i] * out.lap_rho[i] + 0.5 * (gx * gx + gy * gy));
      K[i] = {iso - model.K * gx * gx, -model.K * gx * gy, iso - model.K * gy * gy};
      out.kxx[i] = K[i].xx, out.kxy[i] = K[i].xy, out.kyy[i] = K[i].yy;
    }
  }

  // 7. Accelerations and heating (Eqs. 11-12), with dv = v_j - v_i:
  //   dv_i/dt = sum_j m_j (S_i/rho_i^2 + S_j/rho_j^2) . grad_i W_ij                 stress (h)
  //           + 2 alpha sum_j m_j grad_i W^H_ij                                     cohesion (H)
  //           + sum_j m_j (K_i/(rho^H_i)^2 + K_j/(rho^H_j)^2) . grad_i W^H_ij       Korteweg (H)
  //   dU_i/dt = 1/2 sum_j m_j dv . [(S_i/rho_i^2 + S_j/rho_j^2) . grad_i W_ij]       stress work
  //           + alpha sum_j m_j dv . grad_i W^H_ij                                  cohesive
  //           heating
  //           - sum_j m_j (q_i/rho_i^2 + q_j/rho_j^2) . grad_i W_ij,  q = -kappa grad T
  //             (or, with conduction_form = pairwise, + 2 kappa sum_j m_j (T_i - T_j) w_ij /
  //             (rho_i rho_j), w_ij = (dW_ij/dr)/r)
  // Eq. 12 has no Korteweg work (deviations.md section 4). Each component is one sum over all its
  // contributions, whatever their term: its bound holds for any grouping of them.
  const double alpha = eos.alpha;
  const auto over_rho2 = [](const Tensor &t, Bounded rho) {
    const Bounded rho2 = rho * rho;
    return Tensor{t.xx / rho2, t.xy / rho2, t.yy / rho2};
  };
  const auto heat_flux_over_rho2 = [&](std::size_t i) {
    const Bounded rho2 = out.rho[i] * out.rho[i];
    return Vec{-model.kappa * out.dT_dx[i] / rho2, -model.kappa * out.dT_dy[i] / rho2};
  };
  // Monaghan's artificial viscosity (terms/artificial_viscosity.hpp): with v_ij . x_ij = -dv . x_ij
  // and the pair means of h, c = sqrt(2 kB T)/(1 - beta rho) and rho,
  //   Pi_ij = (-alpha c_ij mu_ij + beta mu_ij^2)/rho_ij, mu_ij = h_ij v_ij.x_ij/(r^2 + 0.01 h_ij^2)
  // where v_ij . x_ij < 0, else 0; dv_i/dt -= m_j Pi_ij grad_i W_ij, dU_i/dt += m_j Pi_ij v_ij .
  // grad_i W_ij / 2. Pi is continuous (0) where v_ij . x_ij = 0: where the rounding of v_ij . x_ij
  // leaves its sign open, either evaluation may take either side, and the bound takes |Pi| in.
  const ArtificialViscosityParameters &av = model.artificial_viscosity;
  const auto sound = [&](std::size_t i) {
    const Bounded T = out.T[i].v < 0.0 ? exact(0.0) : out.T[i];
    return sqrt(2.0 * eos.kB * T) / (1.0 - eos.beta * out.rho[i]);
  };
  const auto viscosity_pi = [&](std::size_t i, std::size_t j, const Separation &s, Bounded dvx,
                                Bounded dvy) {
    const Bounded h = h_ij(i, j), c = 0.5 * (sound(i) + sound(j));
    const Bounded rho = 0.5 * (out.rho[i] + out.rho[j]);
    const Bounded vx = -(dvx * s.dx + dvy * s.dy);
    const Bounded mu = h * vx / (s.dx * s.dx + s.dy * s.dy + 0.01 * h * h);
    const Bounded pi = (-av.alpha * c * mu + av.beta * mu * mu) / rho;
    if (vx.v < -vx.e)
      return pi;
    if (vx.v > vx.e)
      return exact(0.0);
    return Bounded{vx.v < 0.0 ? pi.v : 0.0, pi.e + std::abs(pi.v)};
  };
  out.ydot.assign(static_cast<std::size_t>(layout.size()), Bounded{});
  for (std::size_t i = 0; i < n; ++i) {
    BoundedSum ax, ay, du;
    const Tensor Si = over_rho2(S[i], out.rho[i]);
    for (std::size_t j = 0; j < n; ++j) {
      const Bounded dvx = vx(j) - vx(i), dvy = vy(j) - vy(i);
      if (near(i, j, cutoff(h_ij(i, j)))) {
        const Separation s = separation(i, j);
        const Bounded w = kernel_w_over_r<Kernel>(s.r, h_ij(i, j));
        const Vec g{w * s.dx, w * s.dy};
        const Tensor Sj = over_rho2(S[j], out.rho[j]);
        const Bounded sxx = Si.xx + Sj.xx, sxy = Si.xy + Sj.xy, syy = Si.yy + Sj.yy;
        const Vec f{sxx * g.x + sxy * g.y, sxy * g.x + syy * g.y};
        ax.add(m(j) * f.x);
        ay.add(m(j) * f.y);
        if (model.energy)
          du.add(0.5 * m(j) * (dvx * f.x + dvy * f.y));
        if (conduction && model.conduction_form == ConductionForm::pairwise) {
          // dU_i/dt += 2 kappa m_j (T_i - T_j) (dW/dr)/r / (rho_i rho_j) (deviations.md 12)
          du.add(2.0 * model.kappa *
                 (m(j) * (out.T[i] - out.T[j]) * w / (out.rho[i] * out.rho[j])));
        } else if (conduction) {
          const Vec qi = heat_flux_over_rho2(i), qj = heat_flux_over_rho2(j);
          du.add(-(m(j) * ((qi.x + qj.x) * g.x + (qi.y + qj.y) * g.y)));
        }
        if (av.enabled) {
          const Bounded pi = viscosity_pi(i, j, s, dvx, dvy);
          ax.add(-(m(j) * pi * g.x));
          ay.add(-(m(j) * pi * g.y));
          if (model.energy)
            du.add(-(0.5 * m(j) * pi * (dvx * g.x + dvy * g.y)));
        }
      }
      if (long_range && near(i, j, cutoff(H_ij(i, j)))) {
        const Separation s = separation(i, j);
        const Bounded w = kernel_w_over_r<Kernel>(s.r, H_ij(i, j));
        const Vec g{w * s.dx, w * s.dy};
        if (model.cohesion) {
          ax.add(2.0 * alpha * m(j) * g.x);
          ay.add(2.0 * alpha * m(j) * g.y);
          if (model.energy)
            du.add(alpha * m(j) * (dvx * g.x + dvy * g.y));
        }
        if (model.korteweg) {
          const Tensor Ki = over_rho2(K[i], out.rho_long[i]);
          const Tensor Kj = over_rho2(K[j], out.rho_long[j]);
          const Bounded kxx = Ki.xx + Kj.xx, kxy = Ki.xy + Kj.xy, kyy = Ki.yy + Kj.yy;
          ax.add(m(j) * (kxx * g.x + kxy * g.y));
          ay.add(m(j) * (kxy * g.x + kyy * g.y));
        }
      }
    }
    out.ydot[static_cast<std::size_t>(layout.offset_x()) + i] = vx(i);
    out.ydot[static_cast<std::size_t>(layout.offset_y()) + i] = vy(i);
    out.ydot[static_cast<std::size_t>(layout.offset_vx()) + i] = ax.value();
    out.ydot[static_cast<std::size_t>(layout.offset_vy()) + i] = ay.value();
    if (model.energy)
      out.ydot[static_cast<std::size_t>(layout.offset_u()) + i] = du.value();
  }
  return out;
}

inline Result evaluate(const Model &model, std::span<const double> mass,
                       std::span<const double> y) {
  return model.kernel == KernelType::wendland_c2 ? evaluate_with<WendlandC2Kernel>(model, mass, y)
                                                 : evaluate_with<LucyKernel>(model, mass, y);
}

} // namespace vdw::reference
