// The radially symmetric drop of the non-local functional in a disc. Equations in
// include/vdwsph/analysis/finite_drop_theory.hpp; derivations and accuracy in
// docs/finite_drop_theory.md.
//
// Discretisation: n annular cells of width dr, centres r_i = (i + 1/2) dr, areas A_i = 2 pi r_i dr
// (exact). The density is piecewise constant; the cohesion's quadratic form is the exact overlap
// S_ij = ∫_{cell i} ∫_{cell j} W_H(|x - x'|) dA dA' (plus its image part, symmetrised), so that a
// uniform density far from the wall has rho^H = rho exactly; the gradient term is the
// finite-volume (K/2) sum_k 2 pi r_{k+1/2} (rho_{k+1} - rho_k)^2 / dr with no flux at r = 0 and at
// r = R_box. The discrete equations are the exact gradient of the discrete F, whose error is
// O(dr^2).
#include "vdwsph/analysis/finite_drop_theory.hpp"

#include "theory_common.hpp"

#include "vdwsph/analysis/interface_theory.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace vdw {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double pi = std::numbers::pi;

std::string num(double v) { return detail::full_precision(v); }

using Rule = detail::GaussLegendreRule;
using detail::gauss_legendre;

// G(r, s) = ∫_0^{2 pi} W(|x - x'|, H) dphi for |x| = r, |x'| = s. The integrand is smooth on
// [0, phi_max] (phi_max where the distance reaches H; W is C^2 there) and varies fastest near
// phi = 0 when r ~ s, hence the graded panels.
double ring_kernel(KernelType kernel, double r, double s, double H, const Rule &g) {
  const double d0 = std::fabs(r - s);
  if (d0 >= H)
    return 0.0;
  double phi_max = pi;
  if (r + s > H)
    phi_max = std::acos(std::clamp((r * r + s * s - H * H) / (2.0 * r * s), -1.0, 1.0));
  const double edges[4] = {0.0, phi_max / 8.0, phi_max / 2.0, phi_max};
  double sum = 0.0;
  for (int p = 0; p < 3; ++p) {
    const double mid = 0.5 * (edges[p] + edges[p + 1]), half = 0.5 * (edges[p + 1] - edges[p]);
    double ps = 0.0;
    for (std::size_t k = 0; k < g.x.size(); ++k) {
      const double sh = std::sin(0.5 * (mid + half * g.x[k]));
      ps += g.w[k] * kernel_w(kernel, std::sqrt(d0 * d0 + 4.0 * r * s * sh * sh), H);
    }
    sum += half * ps;
  }
  return 2.0 * sum;
}

struct Disc {
  int n = 0, band = 0;
  double dr = 0.0, R = 0.0;
  std::vector<double> r, A, c; // c_k = 2 pi r_{k+1/2} / dr, k = 0 .. n - 2
  std::vector<double> S;       // band storage: S(i, j) at i (2 band + 1) + (j - i + band)
  double s(int i, int j) const {
    return S[static_cast<std::size_t>(i) * static_cast<std::size_t>(2 * band + 1) +
             static_cast<std::size_t>(j - i + band)];
  }
  double &s_ref(int i, int j) {
    return S[static_cast<std::size_t>(i) * static_cast<std::size_t>(2 * band + 1) +
             static_cast<std::size_t>(j - i + band)];
  }
};

Disc make_disc(double R, int n, double H, KernelType kernel, DiscBoundary boundary) {
  Disc d;
  d.n = n;
  d.R = R;
  d.dr = R / n;
  const double dr = d.dr;
  // The image of cell j lies closer to the wall than the cell (s - R <= R - r), so pairs through
  // the image stay within (H + H^2/R)/dr cells of each other.
  d.band = static_cast<int>(std::ceil((H + H * H / R) / dr)) + 2;
  d.r.resize(static_cast<std::size_t>(n));
  d.A.resize(static_cast<std::size_t>(n));
  d.c.resize(static_cast<std::size_t>(std::max(n - 1, 0)));
  for (int i = 0; i < n; ++i) {
    d.r[static_cast<std::size_t>(i)] = (i + 0.5) * dr;
    d.A[static_cast<std::size_t>(i)] = 2.0 * pi * (i + 0.5) * dr * dr;
  }
  for (int k = 0; k + 1 < n; ++k)
    d.c[static_cast<std::size_t>(k)] = 2.0 * pi * (k + 1.0);
  d.S.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(2 * d.band + 1), 0.0);

  const Rule phi_rule = gauss_legendre(16), cell_rule = gauss_legendre(4);
  const std::size_t q = cell_rule.x.size();
  // Quadrature points of a radial interval in s ds.
  auto points = [&](double a, double b, std::vector<double> &x, std::vector<double> &w) {
    x.resize(q);
    w.resize(q);
    for (std::size_t k = 0; k < q; ++k) {
      x[k] = 0.5 * (a + b) + 0.5 * (b - a) * cell_rule.x[k];
      w[k] = 0.5 * (b - a) * cell_rule.w[k] * x[k];
    }
  };
  auto overlap = [&](const std::vector<double> &x1, const std::vector<double> &w1,
                     const std::vector<double> &x2, const std::vector<double> &w2) {
    double sum = 0.0;
    for (std::size_t a = 0; a < q; ++a)
      for (std::size_t b = 0; b < q; ++b)
        sum += w1[a] * w2[b] * ring_kernel(kernel, x1[a], x2[b], H, phi_rule);
    return 2.0 * pi * sum;
  };
  std::vector<std::vector<double>> cx(static_cast<std::size_t>(n)), cw(cx), ix(cx), iw(cx);
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    points(i * dr, (i + 1) * dr, cx[u], cw[u]);
    // Image annulus of cell i under r -> sqrt(2 R^2 - r^2) (area preserving).
    points(std::sqrt(2.0 * R * R - (i + 1.0) * dr * (i + 1.0) * dr),
           std::sqrt(2.0 * R * R - i * dr * i * dr), ix[u], iw[u]);
  }
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    for (int j = i; j <= std::min(n - 1, i + d.band); ++j) {
      const auto uj = static_cast<std::size_t>(j);
      double v = 0.0;
      if ((j - i - 1) * dr < H)
        v = overlap(cx[ui], cw[ui], cx[uj], cw[uj]);
      if (boundary == DiscBoundary::reflect && ix[uj].front() - cx[ui].back() < H + dr)
        v += 0.5 *
             (overlap(cx[ui], cw[ui], ix[uj], iw[uj]) + overlap(cx[uj], cw[uj], ix[ui], iw[ui]));
      d.s_ref(i, j) = v;
      d.s_ref(j, i) = v;
    }
  }
  return d;
}

double f_rep(const Thermodynamics &th, double rho, double T) {
  return th.free_energy(rho, T) + th.eos().alpha * rho;
}
double mu_rep(const Thermodynamics &th, double rho, double T) {
  return th.chemical_potential(rho, T) + 2.0 * th.eos().alpha * rho;
}
double dmu_rep(const VanDerWaals &e, double rho, double T) {
  const double s = 1.0 - e.beta * rho;
  return e.kB * T / (rho * s * s);
}

// The discrete functional and its derivatives on one disc.
struct Problem {
  const Thermodynamics &th;
  const Disc &d;
  double T, K, M;
  // The dynamics' Korteweg term, K lap rho^H (not a gradient of F).
  bool korteweg_on_long_range = false;

  std::vector<double> conv(const std::vector<double> &rho) const { // (S rho)_i
    std::vector<double> out(rho.size(), 0.0);
    for (int i = 0; i < d.n; ++i) {
      double sum = 0.0;
      for (int j = std::max(0, i - d.band); j <= std::min(d.n - 1, i + d.band); ++j)
        sum += d.s(i, j) * rho[static_cast<std::size_t>(j)];
      out[static_cast<std::size_t>(i)] = sum;
    }
    return out;
  }
  // F_i = (dF/drho_i)/A_i - mu_c.
  std::vector<double> residual(const std::vector<double> &rho, double mu_c) const {
    const double alpha = th.eos().alpha;
    const std::vector<double> Sr = conv(rho);
    std::vector<double> q = rho; // the field under the Laplacian
    if (korteweg_on_long_range)
      for (std::size_t i = 0; i < q.size(); ++i)
        q[i] = Sr[i] / d.A[i];
    std::vector<double> F(rho.size());
    for (int i = 0; i < d.n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      double lap = 0.0;
      if (i > 0)
        lap -= d.c[u - 1] * (q[u] - q[u - 1]);
      if (i + 1 < d.n)
        lap += d.c[u] * (q[u + 1] - q[u]);
      F[u] = mu_rep(th, rho[u], T) - (2.0 * alpha * Sr[u] + K * lap) / d.A[u] - mu_c;
    }
    return F;
  }
  double energy(const std::vector<double> &rho) const {
    const double alpha = th.eos().alpha;
    const std::vector<double> Sr = conv(rho);
    double E = 0.0;
    for (int i = 0; i < d.n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      E += d.A[u] * rho[u] * f_rep(th, rho[u], T) - alpha * rho[u] * Sr[u];
      if (i + 1 < d.n)
        E += 0.5 * K * d.c[u] * (rho[u + 1] - rho[u]) * (rho[u + 1] - rho[u]);
    }
    return E;
  }
  double mass(const std::vector<double> &rho) const {
    double m = 0.0;
    for (int i = 0; i < d.n; ++i)
      m += d.A[static_cast<std::size_t>(i)] * rho[static_cast<std::size_t>(i)];
    return m;
  }
  // The Hessian of the discrete F in rho (symmetric).
  // d(A_i F_i)/d rho_j: the Hessian of the discrete F (symmetric), or with
  // korteweg_on_long_range the Jacobian of that variant, whose Korteweg part is the product
  // -K Lap S / A (Lap the finite-volume operator, A_i lap_i q = sum_k Lap_ik q_k).
  std::vector<Eigen::Triplet<double>> hessian(const std::vector<double> &rho) const {
    const double alpha = th.eos().alpha;
    const int b = d.band + (korteweg_on_long_range ? 1 : 0);
    auto lap_entry = [&](int i, int k) { // Lap_ik
      const auto u = static_cast<std::size_t>(i);
      if (k == i)
        return -((i > 0 ? d.c[u - 1] : 0.0) + (i + 1 < d.n ? d.c[u] : 0.0));
      if (k == i - 1)
        return d.c[u - 1];
      if (k == i + 1)
        return d.c[u];
      return 0.0;
    };
    std::vector<Eigen::Triplet<double>> tr;
    tr.reserve(static_cast<std::size_t>(d.n * (2 * b + 1)));
    for (int i = 0; i < d.n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      for (int j = std::max(0, i - b); j <= std::min(d.n - 1, i + b); ++j) {
        double h = std::abs(j - i) <= d.band ? -2.0 * alpha * d.s(i, j) : 0.0;
        if (j == i)
          h += d.A[u] * dmu_rep(th.eos(), rho[u], T);
        if (!korteweg_on_long_range) {
          h -= K * lap_entry(i, j);
        } else {
          for (int k = std::max(0, i - 1); k <= std::min(d.n - 1, i + 1); ++k)
            if (std::abs(j - k) <= d.band)
              h -= K * lap_entry(i, k) * d.s(k, j) / d.A[static_cast<std::size_t>(k)];
        }
        if (h != 0.0)
          tr.emplace_back(i, j, h);
      }
    }
    return tr;
  }
};

double logit(double x) { return std::log(x) - std::log1p(-x); }

struct NewtonResult {
  bool converged = false;
  int iterations = 0;
  double residual = 0.0; // max |F_i| / (alpha / beta)
};

// Newton on the stationarity equations in u_i = logit(beta rho_i) (densities stay in (0, 1/beta);
// the vapor's mu ~ kB T u is nearly linear in u). With fixed_mu, mu_c is given (grand canonical);
// otherwise it is the unknown that goes with sum A_i rho_i = M. Steps in u are capped at 2 and
// backtracked on the scaled residual norm.
NewtonResult newton(const Problem &P, std::vector<double> &rho, double &mu_c, bool fixed_mu) {
  const VanDerWaals &e = P.th.eos();
  const int n = P.d.n, N = fixed_mu ? n : n + 1;
  const double mu_scale = e.alpha / e.beta, A_box = pi * P.d.R * P.d.R;
  // The scaled residual norm, its largest stationarity residual and the relative mass error.
  auto merit = [&](const std::vector<double> &r, double mu, double &fmax, double &gmass) {
    const std::vector<double> F = P.residual(r, mu);
    double s = 0.0;
    fmax = 0.0;
    for (int i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      s += P.d.A[u] * F[u] * F[u];
      fmax = std::fmax(fmax, std::fabs(F[u]));
    }
    s /= A_box * mu_scale * mu_scale;
    gmass = 0.0;
    if (!fixed_mu) {
      gmass = std::fabs(P.mass(r) - P.M) / P.M;
      const double g = (P.mass(r) - P.M) / A_box * e.beta;
      s += g * g;
    }
    return s;
  };
  NewtonResult res;
  double fmax = 0.0, gmass = 0.0, theta = merit(rho, mu_c, fmax, gmass);
  std::vector<double> u(static_cast<std::size_t>(n)), trial(u.size());
  for (int i = 0; i < n; ++i)
    u[static_cast<std::size_t>(i)] = logit(e.beta * rho[static_cast<std::size_t>(i)]);
  for (; res.iterations < 200 && (fmax > 1e-12 * mu_scale || gmass > 1e-14); ++res.iterations) {
    const std::vector<double> F = P.residual(rho, mu_c);
    std::vector<double> drdu(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const double x = e.beta * rho[static_cast<std::size_t>(i)];
      drdu[static_cast<std::size_t>(i)] = x * (1.0 - x) / e.beta;
    }
    std::vector<Eigen::Triplet<double>> tr;
    for (const auto &t : P.hessian(rho)) {
      const auto i = static_cast<std::size_t>(t.row()), j = static_cast<std::size_t>(t.col());
      tr.emplace_back(t.row(), t.col(), t.value() / P.d.A[i] * drdu[j]);
    }
    Eigen::VectorXd b(N);
    for (int i = 0; i < n; ++i)
      b[i] = -F[static_cast<std::size_t>(i)];
    if (!fixed_mu) {
      for (int i = 0; i < n; ++i) {
        tr.emplace_back(i, n, -1.0);
        tr.emplace_back(
            n, i, P.d.A[static_cast<std::size_t>(i)] * drdu[static_cast<std::size_t>(i)] / A_box);
      }
      b[n] = (P.M - P.mass(rho)) / A_box;
    }
    Eigen::SparseMatrix<double> J(N, N);
    J.setFromTriplets(tr.begin(), tr.end());
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
    lu.compute(J);
    if (lu.info() != Eigen::Success)
      break;
    const Eigen::VectorXd step = lu.solve(b);
    if (!step.allFinite())
      break;
    double lam = std::fmin(1.0, 2.0 / std::fmax(step.head(n).cwiseAbs().maxCoeff(), 1e-300));
    bool accepted = false;
    for (int k = 0; k < 40 && !accepted; ++k, lam *= 0.5) {
      for (int i = 0; i < n; ++i) {
        const auto ui = static_cast<std::size_t>(i);
        trial[ui] = 1.0 / (e.beta * (1.0 + std::exp(-(u[ui] + lam * step[i]))));
      }
      const double mu_trial = fixed_mu ? mu_c : mu_c + lam * step[n];
      double fmax_trial = 0.0, gmass_trial = 0.0;
      const double theta_trial = merit(trial, mu_trial, fmax_trial, gmass_trial);
      // Near the root the merit falls by ~1e-20 per step and round-off decides: accept a step that
      // raises neither the largest residual nor the mass error.
      if (theta_trial < (1.0 - 1e-4 * lam) * theta ||
          (fmax < 1e-8 * mu_scale && gmass < 1e-10 && fmax_trial <= fmax &&
           gmass_trial <= std::fmax(gmass, 1e-15))) {
        accepted = true;
        for (int i = 0; i < n; ++i)
          u[static_cast<std::size_t>(i)] += lam * step[i];
        rho = trial;
        mu_c = mu_trial;
        theta = theta_trial;
        fmax = fmax_trial;
        gmass = gmass_trial;
      }
    }
    if (!accepted)
      break;
  }
  res.residual = fmax / mu_scale;
  res.converged = fmax <= 1e-10 * mu_scale && gmass <= 1e-12;
  return res;
}

// Whether the constrained Hessian (on sum A_i drho_i = 0) is positive definite: by Sylvester's law
// on the bordered matrix, its negative count is neg(H) + [a^T H^-1 a > 0] - 1 (a_i = A_i).
bool constrained_minimum(const Problem &P, const std::vector<double> &rho) {
  const auto tr = P.hessian(rho);
  Eigen::SparseMatrix<double> H(P.d.n, P.d.n);
  H.setFromTriplets(tr.begin(), tr.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H);
  if (ldlt.info() != Eigen::Success)
    return false;
  const Eigen::VectorXd D = ldlt.vectorD();
  int neg = 0;
  for (Eigen::Index i = 0; i < D.size(); ++i) {
    if (D[i] == 0.0)
      return false;
    neg += D[i] < 0.0 ? 1 : 0;
  }
  Eigen::VectorXd a(P.d.n);
  for (int i = 0; i < P.d.n; ++i)
    a[i] = P.d.A[static_cast<std::size_t>(i)];
  const double s = a.dot(ldlt.solve(a));
  return neg + (s > 0.0 ? 1 : 0) - 1 == 0;
}

// rho at r = 0 (or r = R_box) from the two nearest cell centres, the profile being even about
// that point: rho = a + b x^2 through x = dr/2 and 3 dr/2.
double end_value(double nearest, double next) { return (9.0 * nearest - next) / 8.0; }

// The grid's limits: a cell count that fits the band storage's indices, and dr >= H/512, where
// one solve already takes minutes (docs/finite_drop_theory.md, "Grid").
constexpr double kMaxCellsPerH = 512.0, kMaxCells = 1e6;

void check_inputs(double T, double K, double H, double mass, double box_area, double dr) {
  auto bad = [](const char *name, double v, const char *what) {
    throw std::invalid_argument(std::string("vdw::finite_drop: ") + name + " = " + num(v) +
                                " must be " + what);
  };
  if (!(std::isfinite(T) && T > 0.0))
    bad("T", T, "finite and > 0");
  if (!(std::isfinite(K) && K >= 0.0))
    bad("K", K, "finite and >= 0");
  if (!(std::isfinite(H) && H > 0.0))
    bad("H", H, "finite and > 0");
  if (!(std::isfinite(mass) && mass > 0.0))
    bad("mass", mass, "finite and > 0");
  if (!(std::isfinite(box_area) && box_area > 0.0))
    bad("box_area", box_area, "finite and > 0");
  if (!(std::sqrt(box_area / pi) >= 2.0 * H))
    bad("box_area", box_area, "large enough for a disc of radius >= 2 H");
  if (!(std::isfinite(dr) && dr >= H / kMaxCellsPerH && dr <= 0.25 * H))
    bad("dr", dr, "in [H/512, H/4] (0: H/32)");
  if (!(std::sqrt(box_area / pi) / dr <= kMaxCells))
    bad("dr", dr, "at least R_box/1e6: the radial grid holds at most 1e6 cells");
}

} // namespace

double particle_mean(const FiniteDrop &drop, const std::vector<double> &f, double r_lo,
                     double r_hi) {
  if (drop.r.empty() || drop.r.size() != drop.rho.size() || f.size() != drop.rho.size() ||
      !(r_hi > r_lo) || !(drop.dr > 0.0))
    return kNaN;
  double mass = 0.0, weighted = 0.0;
  for (std::size_t i = 0; i < drop.r.size(); ++i) {
    const double inner = std::max(drop.r[i] - 0.5 * drop.dr, r_lo);
    const double outer = std::min(drop.r[i] + 0.5 * drop.dr, r_hi);
    if (outer <= inner)
      continue;
    const double area = std::numbers::pi * (outer * outer - inner * inner);
    mass += drop.rho[i] * area;
    weighted += drop.rho[i] * f[i] * area;
  }
  return mass > 0.0 ? weighted / mass : kNaN;
}

double liquid_disc_mean(const FiniteDrop &drop, double r_liquid) {
  if (!(r_liquid > 0.0))
    return kNaN;
  return particle_mean(drop, drop.rho, 0.0, r_liquid);
}

ParticleEstimates particle_estimates(const Thermodynamics &th, const FiniteDrop &drop,
                                     double r_liquid, double ring_inner, double ring_outer) {
  const VanDerWaals &e = th.eos();
  std::vector<double> p_dyn(drop.rho.size(), kNaN);
  if (drop.rhoH.size() == drop.rho.size())
    for (std::size_t i = 0; i < drop.rho.size(); ++i)
      p_dyn[i] = e.p_repulsive(drop.rho[i], drop.T) - e.alpha * drop.rho[i] * drop.rhoH[i];
  ParticleEstimates est;
  est.rho_l = liquid_disc_mean(drop, r_liquid);
  est.rho_v = particle_mean(drop, drop.rho, ring_inner, ring_outer);
  est.p_l = r_liquid > 0.0 ? particle_mean(drop, p_dyn, 0.0, r_liquid) : kNaN;
  est.p_v = particle_mean(drop, p_dyn, ring_inner, ring_outer);
  est.R_equimolar = std::sqrt((drop.mass - est.rho_v * drop.box_area) /
                              (std::numbers::pi * (est.rho_l - est.rho_v)));
  est.sigma_laplace = est.R_equimolar * (est.p_l - est.p_v);
  return est;
}

double vapor_density_at_mu(const Thermodynamics &th, double T, double mu) {
  const VanDerWaals &e = th.eos();
  double x_hi = 1.0 - 1e-15;
  if (T < e.T_critical()) {
    const SpinodalPoint sp = th.spinodal(T);
    if (!(mu < th.chemical_potential(sp.rho_low, T)))
      return kNaN;
    x_hi = e.beta * sp.rho_low;
  }
  double lo = logit(1e-300), hi = logit(x_hi);
  for (int it = 0; it < 200 && hi - lo > 1e-15 * std::fmax(1.0, std::fabs(lo)); ++it) {
    const double mid = 0.5 * (lo + hi);
    const double rho = 1.0 / (e.beta * (1.0 + std::exp(-mid)));
    (th.chemical_potential(rho, T) < mu ? lo : hi) = mid;
  }
  return 1.0 / (e.beta * (1.0 + std::exp(-0.5 * (lo + hi))));
}

double liquid_density_at_mu(const Thermodynamics &th, double T, double mu) {
  const VanDerWaals &e = th.eos();
  double x_lo = 1e-300;
  if (T < e.T_critical()) {
    const SpinodalPoint sp = th.spinodal(T);
    if (!(mu > th.chemical_potential(sp.rho_high, T)))
      return kNaN;
    x_lo = e.beta * sp.rho_high;
  }
  double lo = logit(x_lo), hi = logit(1.0 - 1e-15);
  for (int it = 0; it < 200 && hi - lo > 1e-15 * std::fmax(1.0, std::fabs(hi)); ++it) {
    const double mid = 0.5 * (lo + hi);
    const double rho = 1.0 / (e.beta * (1.0 + std::exp(-mid)));
    (th.chemical_potential(rho, T) < mu ? lo : hi) = mid;
  }
  return 1.0 / (e.beta * (1.0 + std::exp(-0.5 * (lo + hi))));
}

KelvinShift kelvin_shift(const Thermodynamics &th, double T, double sigma, double R) {
  const CoexistencePoint c = th.binodal(T);
  KelvinShift k;
  k.dmu = sigma / (R * (c.rho_liquid - c.rho_vapor));
  k.drho_v = k.dmu * c.rho_vapor / th.dp_drho(c.rho_vapor, T);
  k.drho_l = k.dmu * c.rho_liquid / th.dp_drho(c.rho_liquid, T);
  k.dp_v = c.rho_vapor * k.dmu;
  return k;
}

FiniteDrop finite_drop(const Thermodynamics &th, double T, double K, double H, double mass,
                       double box_area, const FiniteDropOptions &opt) {
  const double dr_target = opt.dr == 0.0 ? H / 32.0 : opt.dr;
  check_inputs(T, K, H, mass, box_area, dr_target);
  const VanDerWaals &e = th.eos();
  FiniteDrop out;
  out.T = T;
  out.K = K;
  out.H = H;
  out.mass = mass;
  out.box_area = box_area;
  out.R_box = std::sqrt(box_area / pi);
  out.kernel = opt.kernel;
  out.boundary = opt.boundary;
  out.rho_mean = mass / box_area;
  const int n = std::max(8, static_cast<int>(std::lround(out.R_box / dr_target)));
  out.dr = out.R_box / n;
  out.rho_v_flat = out.rho_l_flat = kNaN;
  out.v = FiniteDropValues{};
  auto set_nan = [](FiniteDropValues &v) {
    v.rho_l = v.rho_v = v.rhoH_l = v.rhoH_v = v.mu_c = v.p_l = v.p_v = kNaN;
    v.rho_l_bulk = v.rho_v_bulk = v.p_l_bulk = v.p_v_bulk = kNaN;
    v.R_equimolar = v.sigma_laplace = v.W = v.R_gibbs = v.sigma_equimolar = kNaN;
    v.R_tension = v.sigma_tension = kNaN;
  };
  set_nan(out.v);
  out.F_drop = out.F_uniform = kNaN;
  if (!(out.rho_mean < e.rho_max()))
    throw std::invalid_argument("vdw::finite_drop: mean density mass/box_area = " +
                                num(out.rho_mean) + " must be below 1/beta = " + num(e.rho_max()));
  if (!(T < e.T_critical())) {
    out.no_drop_reason = "T >= T_c: no liquid-vapor coexistence";
    return out;
  }
  const CoexistencePoint c = th.binodal(T);
  out.rho_v_flat = c.rho_vapor;
  out.rho_l_flat = c.rho_liquid;
  if (!(out.rho_mean > c.rho_vapor && out.rho_mean < c.rho_liquid)) {
    out.no_drop_reason = "the mean density lies outside the flat binodal";
    return out;
  }
  out.R_lever = std::sqrt((mass - c.rho_vapor * box_area) / (pi * (c.rho_liquid - c.rho_vapor)));

  const Disc disc = make_disc(out.R_box, n, H, opt.kernel, opt.boundary);
  const Problem P{th, disc, T, K, mass, false};
  out.r = disc.r;

  // Start: tanh at the lever-rule radius of mass M with the square-gradient (K + K_coh) 10-90
  // width, its excess over the vapor scaled to M.
  const double Ktot = K + cohesive_gradient_coefficient(e.alpha, H, opt.kernel);
  const double ell = planar_interface(th, T, Ktot, 2).width_10_90 / (2.0 * std::atanh(0.8));
  const double mu_coex = th.chemical_potential(c.rho_vapor, T);
  auto tanh_guess = [&](double M) {
    const double R0 = std::sqrt((M - c.rho_vapor * box_area) / (pi * (c.rho_liquid - c.rho_vapor)));
    std::vector<double> g(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      g[static_cast<std::size_t>(i)] =
          c.rho_vapor + 0.5 * (c.rho_liquid - c.rho_vapor) *
                            (1.0 - std::tanh((disc.r[static_cast<std::size_t>(i)] - R0) / ell));
    const double m0 = P.mass(g), mv = c.rho_vapor * box_area;
    for (double &x : g)
      x = c.rho_vapor + (x - c.rho_vapor) * (M - mv) / (m0 - mv);
    return g;
  };
  const double amp_min = 0.01 * (c.rho_liquid - c.rho_vapor);
  auto amplitude = [&](const std::vector<double> &g) {
    return end_value(g[0], g[1]) -
           end_value(g[static_cast<std::size_t>(n - 1)], g[static_cast<std::size_t>(n - 2)]);
  };
  auto is_drop = [&](const Problem &Q, const NewtonResult &res, const std::vector<double> &g) {
    return res.converged && amplitude(g) > amp_min && constrained_minimum(Q, g);
  };

  std::vector<double> rho = tanh_guess(mass);
  double mu_c = mu_coex;
  NewtonResult nr = newton(P, rho, mu_c, false);
  if (!is_drop(P, nr, rho)) {
    // Natural continuation in M from a large drop (mean density half-way between the flat
    // phases), the step halved when Newton fails or leaves the branch of minima: either it reaches
    // M, or the branch ends at a fold (saddle-node with the critical nucleus) above M.
    const double M_hi = 0.5 * (c.rho_vapor + c.rho_liquid) * box_area;
    if (mass < M_hi) {
      std::vector<double> g = tanh_guess(M_hi);
      double mu_g = mu_coex;
      NewtonResult ng = newton(Problem{th, disc, T, K, M_hi, false}, g, mu_g, false);
      if (is_drop(Problem{th, disc, T, K, M_hi, false}, ng, g)) {
        double cur = M_hi, step = (M_hi - mass) / 8.0;
        while (step > 1e-6 * mass && cur > mass) {
          const double next = std::fmax(mass, cur - step);
          const Problem Q{th, disc, T, K, next, false};
          std::vector<double> t = g;
          double mu_t = mu_g;
          const NewtonResult nt = newton(Q, t, mu_t, false);
          ++out.continuation_steps;
          if (is_drop(Q, nt, t)) {
            g.swap(t);
            mu_g = mu_t;
            ng = nt;
            cur = next;
            step *= 1.5;
          } else {
            step *= 0.5;
          }
        }
        if (cur == mass) {
          rho.swap(g);
          mu_c = mu_g;
          nr = ng;
        } else {
          out.fold_mass = cur;
        }
      }
    }
  }
  out.converged = nr.converged;
  out.newton_iterations = nr.iterations;
  out.residual = nr.residual;
  FiniteDropValues &v = out.v;
  auto fill_profile = [&](const std::vector<double> &g, double mu) {
    out.rho = g;
    const std::vector<double> Sg = P.conv(g);
    out.rhoH.resize(g.size());
    for (std::size_t i = 0; i < g.size(); ++i)
      out.rhoH[i] = Sg[i] / disc.A[i];
    out.mass_error = (P.mass(g) - mass) / mass;
    v.mu_c = mu;
    v.rho_l = end_value(g[0], g[1]);
    v.rho_v = end_value(g[static_cast<std::size_t>(n - 1)], g[static_cast<std::size_t>(n - 2)]);
    v.rhoH_l = end_value(out.rhoH[0], out.rhoH[1]);
    v.rhoH_v = end_value(out.rhoH[static_cast<std::size_t>(n - 1)],
                         out.rhoH[static_cast<std::size_t>(n - 2)]);
    v.p_l = e.p_repulsive(v.rho_l, T) - e.alpha * v.rho_l * v.rhoH_l;
    v.p_v = e.p_repulsive(v.rho_v, T) - e.alpha * v.rho_v * v.rhoH_v;
    v.R_equimolar = std::sqrt((mass - v.rho_v * box_area) / (pi * (v.rho_l - v.rho_v)));
    v.sigma_laplace = v.R_equimolar * (v.p_l - v.p_v);
    v.rho_l_bulk = liquid_density_at_mu(th, T, mu);
    v.rho_v_bulk = vapor_density_at_mu(th, T, mu);
    v.p_l_bulk = e.pressure(v.rho_l_bulk, T);
    v.p_v_bulk = e.pressure(v.rho_v_bulk, T);
  };
  fill_profile(rho, mu_c);
  out.F_drop = P.energy(rho);
  out.F_uniform = P.energy(std::vector<double>(rho.size(), out.rho_mean));
  if (out.fold_mass > 0.0) {
    out.no_drop_reason = "the drop branch ends at a fold: no drop below M = " + num(out.fold_mass) +
                         " at this T in this box";
    return out;
  }
  if (!out.converged) {
    out.no_drop_reason = "Newton did not converge (residual " + num(nr.residual) + " alpha/beta)";
    return out;
  }
  if (!(amplitude(rho) > amp_min)) {
    out.no_drop_reason = "the iteration collapsed to the uniform state";
    return out;
  }
  out.stable = constrained_minimum(P, rho);
  out.drop_exists = out.stable && out.F_drop < out.F_uniform;
  if (!out.stable)
    out.no_drop_reason = "the solution is a saddle of F (a critical nucleus), not a minimum";
  else if (!out.drop_exists)
    out.no_drop_reason = "a metastable drop: its F lies above the uniform state's";

  // The vapor-filled disc at the same mu_c: it carries the same wall terms as the drop's vapor.
  std::vector<double> vap(rho.size(), v.rho_v_bulk);
  double mu_v = mu_c;
  const NewtonResult nv = newton(P, vap, mu_v, true);
  if (nv.converged && std::isfinite(v.rho_l_bulk)) {
    const double omega_drop = out.F_drop - mu_c * mass;
    const double omega_vap = P.energy(vap) - mu_c * P.mass(vap);
    v.W = omega_drop - omega_vap;
    const double dp = v.p_l_bulk - v.p_v_bulk;
    v.R_gibbs = std::sqrt((mass - P.mass(vap)) / (pi * (v.rho_l_bulk - v.rho_v_bulk)));
    v.sigma_equimolar = (v.W + dp * pi * v.R_gibbs * v.R_gibbs) / (2.0 * pi * v.R_gibbs);
    if (v.W > 0.0 && dp > 0.0) {
      v.sigma_tension = std::sqrt(v.W * dp / pi);
      v.R_tension = std::sqrt(v.W / (pi * dp));
    }
  }
  if (opt.korteweg_on_long_range) {
    // The dynamics' equilibrium, a perturbation of the drop above by K (lap rho^H - lap rho),
    // by Newton with its own Jacobian.
    // Without an F there is no excess grand potential: W and the sigmas from it are NaN.
    const Problem Q{th, disc, T, K, mass, true};
    double mu_q = mu_c;
    const NewtonResult nq = newton(Q, rho, mu_q, false);
    out.converged = nq.converged;
    out.newton_iterations += nq.iterations;
    out.residual = nq.residual;
    fill_profile(rho, mu_q);
    v.W = v.R_gibbs = v.sigma_equimolar = v.R_tension = v.sigma_tension = kNaN;
    if (!out.converged) {
      out.drop_exists = false;
      out.no_drop_reason = "Newton did not converge for the Korteweg term on rho^H (residual " +
                           num(nq.residual) + " alpha/beta)";
    }
  }
  return out;
}

FiniteDropRichardson finite_drop_richardson(const Thermodynamics &th, double T, double K, double H,
                                            double mass, double box_area,
                                            const FiniteDropOptions &opt) {
  const double dr = opt.dr == 0.0 ? H / 32.0 : opt.dr;
  check_inputs(T, K, H, mass, box_area, dr);
  const double R_box = std::sqrt(box_area / pi);
  const long n = std::max(8L, std::lround(R_box / dr));
  if (!(R_box / static_cast<double>(2 * n) >= H / kMaxCellsPerH))
    throw std::invalid_argument("vdw::finite_drop_richardson: dr = " + num(dr) +
                                " must be at least H/256 = " + num(2.0 * H / kMaxCellsPerH) +
                                ": its fine grid, half the rounded R_box/round(R_box/dr), must "
                                "be at least H/512");
  FiniteDropOptions o = opt;
  o.dr = R_box / static_cast<double>(n);
  FiniteDropRichardson out;
  out.coarse = finite_drop(th, T, K, H, mass, box_area, o);
  o.dr = R_box / static_cast<double>(2 * n);
  out.fine = finite_drop(th, T, K, H, mass, box_area, o);
  out.drop_exists = out.coarse.drop_exists && out.fine.drop_exists;
  const FiniteDropValues &a = out.coarse.v, &b = out.fine.v;
  auto x = [&](double FiniteDropValues::*f) {
    out.value.*f = (4.0 * (b.*f) - (a.*f)) / 3.0;
    out.error.*f = std::fabs(out.value.*f - b.*f);
  };
  for (auto f :
       {&FiniteDropValues::rho_l, &FiniteDropValues::rho_v, &FiniteDropValues::rhoH_l,
        &FiniteDropValues::rhoH_v, &FiniteDropValues::mu_c, &FiniteDropValues::p_l,
        &FiniteDropValues::p_v, &FiniteDropValues::rho_l_bulk, &FiniteDropValues::rho_v_bulk,
        &FiniteDropValues::p_l_bulk, &FiniteDropValues::p_v_bulk, &FiniteDropValues::R_equimolar,
        &FiniteDropValues::sigma_laplace, &FiniteDropValues::W, &FiniteDropValues::R_gibbs,
        &FiniteDropValues::sigma_equimolar, &FiniteDropValues::R_tension,
        &FiniteDropValues::sigma_tension})
    x(f);
  return out;
}

} // namespace vdw
