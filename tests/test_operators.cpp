// The SPH differential operators on analytic fields:
//
//   ScalarGradient   (grad f)_i   = sum_j V_j (f_j - f_i) grad_i W_ij                (Eq. 14 form)
//   VectorGradient   (grad v)_i   = sum_j V_j (v_j - v_i) (x) grad_i W_ij            (Eq. 14)
//   HessianSum       (lap f)_i    = -2 sum_j V_j (f_j - f_i) w_ij                   (Eq. 18, corr.)
//                    (f_,kl)_i    =    sum_j V_j (f_j - f_i) w_ij (d^kl - 4 n^k n^l) (Eqs. 17, 19)
//   KortewegTensor   K = K_g (rho lap rho + |grad rho|^2/2) I - K_g grad rho (x) grad rho  (Eq. 6)
//   ViscousStress    T' = -p I + eta (grad v + grad v^t) + (zeta - eta) div v I      (Eq. 4, d = 2)
//
// with x_ij = x_i - x_j, w_ij = W'(r)/r, n = x_ij/r, V_j = m_j/rho_j = dx^2. For a field that is at
// most quadratic the Taylor expansion f_j - f_i = -f_,a x^a + (1/2) f_,ab x^a x^b is exact, so each
// SPH sum is EXACTLY a contraction of the derivatives at x_i with discrete lattice moments of
// particle i's row:
//
//   m1^a = sum V x^a w,   M^ab = sum V x^a x^b w  (= sum V x^a (grad_i W)^b),
//   T^abk = sum V x^a x^b x^k w,   Q3^akl = sum V x^a n^k n^l w,
//   Q4^abkl = sum V x^a x^b n^k n^l w.
//
// Continuum values (2D, normalized radial W): m1 = T = Q3 = 0, M = -I,
// Q4 = -(d^ab d^kl + d^ak d^bl + d^al d^bk)/4. Each test computes the moments of the actual rows,
// checks the SPH result against "exact + (moment deviation) . (derivatives)" to round-off, and
// against the exact derivative with the tolerance |derivatives| * ||moment deviation|| (Cauchy-
// Schwarz) plus round-off. On the jittered lattice the odd moments no longer vanish; they are also
// bounded a priori by the Taylor-remainder sums sum V |x|^p |kernel factor|.
//
// Lattices: 40 x 40 particles filling the periodic box (dx = 25/32 ~ 0.78, the paper's), regular or
// with every coordinate displaced by a uniform deviate in [-0.1 dx, 0.1 dx] (fixed seed). Only
// particles whose lattice site is at least H + 0.1 dx from the box edges are tested; their fields
// are evaluated at x_i - dx_ij (the neighbor list's minimum-image displacement), so the periodic
// wrap never enters the field. Smoothing lengths: h = 4 dx and H = 8 dx, and 2, 4, 8 dx for the
// convergence studies.
#define BOOST_TEST_MODULE operators
#include <boost/test/unit_test.hpp>

#include "vdwsph/box.hpp"
#include "vdwsph/kernel.hpp"
#include "vdwsph/neighbors.hpp"
#include "vdwsph/pair_loop.hpp"
#include "vdwsph/terms/gradient.hpp"
#include "vdwsph/terms/korteweg.hpp"
#include "vdwsph/terms/laplacian.hpp"
#include "vdwsph/terms/viscous_stress.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using vdw::HessianSum;
using vdw::LucyKernel;
using vdw::NeighborList;
using vdw::Pair;
using vdw::PeriodicBox;
using vdw::ScalarGradient;
using vdw::VectorGradient;

constexpr double eps = std::numeric_limits<double>::epsilon();
// The paper's spacing 0.78 rounded to the binary fraction 25/32: regular-lattice positions, their
// differences and minimum images are then exact, so the odd moments cancel pair by pair.
constexpr double dx0 = 0.78125;
constexpr int n_side = 40;
constexpr double jitter_fraction = 0.1;
constexpr double mass = 0.37;
const double rho_uniform = mass / (dx0 * dx0); // V_j = m / rho = dx^2
const double volume = mass / rho_uniform;
constexpr double h_short = 4.0 * dx0, H_long = 8.0 * dx0;
constexpr double K_g = 0.1; // gradient energy coefficient (paper's K)

double d(int a, int b) { return a == b ? 1.0 : 0.0; }
double q4_continuum(int a, int b, int k, int l) {
  return -(d(a, b) * d(k, l) + d(a, k) * d(b, l) + d(a, l) * d(b, k)) / 4.0;
}

struct Lattice {
  std::string name;
  bool jittered = false;
  PeriodicBox box;
  std::vector<double> x, y;
  std::vector<std::size_t> tested; // sites at least H + jitter from the box edges
  double cx = 0.0, cy = 0.0;       // origin of the analytic fields (box center)
};

Lattice make_lattice(bool jittered) {
  Lattice lat;
  lat.name = jittered ? "jittered lattice" : "regular lattice";
  lat.jittered = jittered;
  lat.box.L = n_side * dx0;
  lat.cx = lat.cy = 0.5 * lat.box.L;
  std::mt19937_64 gen(20140701);
  // Uniform in [-1, 1) from the raw 64-bit stream: portable, unlike std::uniform_real_distribution.
  auto uniform = [&gen] { return 2.0 * static_cast<double>(gen() >> 11) * 0x1.0p-53 - 1.0; };
  const double margin = H_long + jitter_fraction * dx0;
  for (int b = 0; b < n_side; ++b)
    for (int a = 0; a < n_side; ++a) {
      const double sx = (a + 0.5) * dx0, sy = (b + 0.5) * dx0;
      double px = sx, py = sy;
      if (jittered) {
        px += jitter_fraction * dx0 * uniform();
        py += jitter_fraction * dx0 * uniform();
      }
      if (sx >= margin && sx <= lat.box.L - margin && sy >= margin && sy <= lat.box.L - margin)
        lat.tested.push_back(lat.x.size());
      lat.x.push_back(lat.box.wrap(px));
      lat.y.push_back(lat.box.wrap(py));
    }
  return lat;
}

const Lattice &regular() {
  static const Lattice lat = make_lattice(false);
  return lat;
}
const Lattice &jittered() {
  static const Lattice lat = make_lattice(true);
  return lat;
}

// f = c0 + b.x + (1/2) x.H.x about the box center.
struct Field {
  std::string name;
  double c0, bx, by, hxx, hxy, hyy;

  double operator()(double x, double y) const {
    return c0 + bx * x + by * y + 0.5 * (hxx * x * x + 2.0 * hxy * x * y + hyy * y * y);
  }
  // Sum of the absolute values of the monomials: the scale of f's evaluation round-off.
  double magnitude(double x, double y) const {
    return std::fabs(c0) + std::fabs(bx * x) + std::fabs(by * y) +
           0.5 * (std::fabs(hxx) * x * x + 2.0 * std::fabs(hxy * x * y) + std::fabs(hyy) * y * y);
  }
  std::array<double, 2> grad(double x, double y) const {
    return {bx + hxx * x + hxy * y, by + hxy * x + hyy * y};
  }
  double H(int a, int b) const { return a == 0 ? (b == 0 ? hxx : hxy) : (b == 0 ? hxy : hyy); }
  double hessian_norm() const { return std::sqrt(hxx * hxx + 2.0 * hxy * hxy + hyy * hyy); }
};

const Field linear_field{"a + b.x", 1.3, 0.7, -0.4, 0.0, 0.0, 0.0};
const std::vector<Field> quadratic_fields{
    {"x^2", 0.0, 0.0, 0.0, 2.0, 0.0, 0.0},
    {"y^2", 0.0, 0.0, 0.0, 0.0, 0.0, 2.0},
    {"x^2 + y^2", 0.0, 0.0, 0.0, 2.0, 0.0, 2.0},
    {"xy", 0.0, 0.0, 0.0, 0.0, 1.0, 0.0},
    {"general quadratic", 0.4, -0.3, 0.5, 0.8, -0.35, 0.25},
};

// Discrete moments of one row (pairs with 0 < r < s, the pairs the operators use), and the absolute
// sums that bound round-off and the a-priori Taylor remainders.
struct Moments {
  int n = 0;
  double m1[2] = {}, M[2][2] = {}, T[2][2][2] = {}, Q3[2][2][2] = {}, Q4[2][2][2][2] = {};
  double g_abs[3] = {}; // sum V |W'| r^p, p = 0, 1, 2
  double w_abs[3] = {}; // sum V |w| r^p
  double D(int a, int b) const { return M[a][b] + d(a, b); }
  double D_norm() const { // ||M + I||_F
    double s = 0.0;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        s += D(a, b) * D(a, b);
    return std::sqrt(s);
  }
  double Q4d(int a, int b, int k, int l) const { return Q4[a][b][k][l] - q4_continuum(a, b, k, l); }
  double Q4d_norm() const {
    double s = 0.0;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int k = 0; k < 2; ++k)
          for (int l = 0; l < 2; ++l)
            s += Q4d(a, b, k, l) * Q4d(a, b, k, l);
    return std::sqrt(s);
  }
  double m1_norm() const { return std::hypot(m1[0], m1[1]); }
  double T_norm(int k) const { // ||T^{..k}||_F
    double s = 0.0;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        s += T[a][b][k] * T[a][b][k];
    return std::sqrt(s);
  }
  double Q3_norm() const {
    double s = 0.0;
    for (int a = 0; a < 2; ++a)
      for (int k = 0; k < 2; ++k)
        for (int l = 0; l < 2; ++l)
          s += Q3[a][k][l] * Q3[a][k][l];
    return std::sqrt(s);
  }
};

struct Geometry {
  const Lattice *lattice;
  double s;
  NeighborList list;
  std::vector<Moments> moments; // per particle (filled for the tested ones)
};

Geometry make_geometry(const Lattice &lat, double s) {
  Geometry g{&lat, s, {}, {}};
  vdw::CellGrid grid;
  grid.build(lat.box, lat.x, lat.y, s);
  const std::vector<double> radius(lat.x.size(), s);
  grid.set_radii(radius);
  vdw::build_neighbor_list(lat.box, grid, lat.x, lat.y, radius, g.list);
  g.moments.resize(lat.x.size());
  for (std::size_t i : lat.tested) {
    Moments &m = g.moments[i];
    for (auto k = g.list.offsets[i]; k < g.list.offsets[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const double r = g.list.r[uk];
      if (r <= 0.0 || r >= s)
        continue;
      const double xv[2] = {g.list.dx[uk], g.list.dy[uk]};
      const double nv[2] = {xv[0] / r, xv[1] / r};
      const double w = LucyKernel::dw_dr_over_r(r, s);
      const double vw = volume * w;
      ++m.n;
      for (int p = 0; p < 3; ++p) {
        m.g_abs[p] += volume * std::fabs(w) * r * std::pow(r, p);
        m.w_abs[p] += volume * std::fabs(w) * std::pow(r, p);
      }
      for (int a = 0; a < 2; ++a) {
        m.m1[a] += vw * xv[a];
        for (int b = 0; b < 2; ++b) {
          m.M[a][b] += vw * xv[a] * xv[b];
          for (int c = 0; c < 2; ++c) {
            m.T[a][b][c] += vw * xv[a] * xv[b] * xv[c];
            m.Q3[a][b][c] += vw * xv[a] * nv[b] * nv[c];
            for (int e = 0; e < 2; ++e)
              m.Q4[a][b][c][e] += vw * xv[a] * xv[b] * nv[c] * nv[e];
          }
        }
      }
    }
  }
  return g;
}

// The library's operators on field f over the geometry, through the real pair loop.
struct Ops {
  ScalarGradient grad;
  HessianSum hess;
  double scale_g = 0.0; // sum V |W'| (|f_i| + |f_j|): round-off scale of the gradient sums
  double scale_w = 0.0; // sum V |w| (|f_i| + |f_j|): the same for the Hessian sums
};

std::vector<Ops> apply(const Geometry &g, const Field &f) {
  const Lattice &lat = *g.lattice;
  std::vector<Ops> out(lat.x.size());
  const double s = g.s;
  vdw::gather_pairs<Ops>(
      g.list,
      [&](Ops &acc, const Pair &p) {
        if (p.r >= s || p.r == 0.0) // as in rhs.cpp
          return;
        const double xi = lat.x[p.i] - lat.cx, yi = lat.y[p.i] - lat.cy;
        const double xj = xi - p.dx, yj = yi - p.dy;
        const double df = f(xj, yj) - f(xi, yi);
        acc.grad.add(p.grad_w(s), volume, df);
        acc.hess.add(p, s, volume, df);
        const double mag = f.magnitude(xi, yi) + f.magnitude(xj, yj);
        acc.scale_g += volume * std::fabs(LucyKernel::dw_dr(p.r, s)) * mag;
        acc.scale_w += volume * std::fabs(LucyKernel::dw_dr_over_r(p.r, s)) * mag;
      },
      [&](std::size_t i, const Ops &acc) { out[i] = acc; });
  return out;
}

// Round-off of a sum of n terms: at most (n + 10) eps times the sum of the terms' magnitudes (the
// 10 covers the roundings inside each term), doubled for the predicted value computed from the
// moments, whose terms have the magnitudes |grad f| sum V|K| r + ||H|| sum V|K| r^2.
double roundoff(int n, double field_scale, double grad_mag, double hess_mag,
                const double *abs_sums) {
  return 2.0 * (n + 10) * eps * (field_scale + grad_mag * abs_sums[1] + hess_mag * abs_sums[2]);
}

struct Errors { // per-component results for one particle: value, exact, prediction, bounds
  double value, exact, predicted, bound, apriori, tol;
};

void check(const Errors &e, const std::string &what) {
  BOOST_TEST_CONTEXT(what) {
    // Exact discrete identity: the operator is the stated contraction of the lattice moments.
    BOOST_TEST(std::fabs(e.value - (e.exact + e.predicted)) <= e.tol);
    // Derived tolerance against the exact derivative.
    BOOST_TEST(std::fabs(e.value - e.exact) <= e.bound + e.tol);
    // A-priori Taylor-remainder bound (odd moments bounded by absolute sums).
    BOOST_TEST(std::fabs(e.value - e.exact) <= e.apriori + e.tol);
  }
}

// Gradient of f at particle i: value, exact, predicted error, bounds.
std::array<Errors, 2> gradient_errors(const Geometry &g, const Ops &op, const Field &f,
                                      std::size_t i) {
  const Lattice &lat = *g.lattice;
  const Moments &m = g.moments[i];
  const double xi = lat.x[i] - lat.cx, yi = lat.y[i] - lat.cy;
  const auto gf = f.grad(xi, yi);
  const double gnorm = std::hypot(gf[0], gf[1]);
  const double tol =
      roundoff(m.n, op.scale_g, std::fabs(gf[0]) + std::fabs(gf[1]), f.hessian_norm(), m.g_abs);
  const double value[2] = {op.grad.x, op.grad.y};
  std::array<Errors, 2> out{};
  for (int k = 0; k < 2; ++k) {
    double pred = 0.0;
    for (int a = 0; a < 2; ++a) {
      pred -= gf[static_cast<std::size_t>(a)] * m.D(a, k);
      for (int b = 0; b < 2; ++b)
        pred += 0.5 * f.H(a, b) * m.T[a][b][k];
    }
    const double even = gnorm * m.D_norm();
    out[static_cast<std::size_t>(k)] = {value[k],
                                        gf[static_cast<std::size_t>(k)],
                                        pred,
                                        even + 0.5 * f.hessian_norm() * m.T_norm(k),
                                        even + 0.5 * f.hessian_norm() * m.g_abs[2],
                                        tol};
  }
  return out;
}

// lap, xx, xy, yy of f at particle i.
std::array<Errors, 4> hessian_errors(const Geometry &g, const Ops &op, const Field &f,
                                     std::size_t i) {
  const Lattice &lat = *g.lattice;
  const Moments &m = g.moments[i];
  const double xi = lat.x[i] - lat.cx, yi = lat.y[i] - lat.cy;
  const auto gf = f.grad(xi, yi);
  const double gnorm = std::hypot(gf[0], gf[1]), hnorm = f.hessian_norm();
  // The Hessian terms carry factors up to 4 (|1 - 4 n n| <= 3, the 4 of Q3/Q4, the 2 of lap).
  const double tol =
      4.0 * roundoff(m.n, op.scale_w, std::fabs(gf[0]) + std::fabs(gf[1]), hnorm, m.w_abs);
  double g_m1 = 0.0, H_D = 0.0;
  for (int a = 0; a < 2; ++a) {
    g_m1 += gf[static_cast<std::size_t>(a)] * m.m1[a];
    for (int b = 0; b < 2; ++b)
      H_D += f.H(a, b) * m.D(a, b);
  }
  std::array<Errors, 4> out{};
  out[0] = {op.hess.lap,
            f.hxx + f.hyy,
            2.0 * g_m1 - H_D,
            2.0 * gnorm * m.m1_norm() + hnorm * m.D_norm(),
            2.0 * gnorm * m.w_abs[1] + hnorm * m.D_norm(),
            tol};
  const double value[2][2] = {{op.hess.xx, op.hess.xy}, {op.hess.xy, op.hess.yy}};
  const int comps[3][2] = {{0, 0}, {0, 1}, {1, 1}};
  for (int c = 0; c < 3; ++c) {
    const int k = comps[c][0], l = comps[c][1];
    double pred = d(k, l) * (-g_m1 + 0.5 * H_D);
    for (int a = 0; a < 2; ++a) {
      pred += 4.0 * gf[static_cast<std::size_t>(a)] * m.Q3[a][k][l];
      for (int b = 0; b < 2; ++b)
        pred -= 2.0 * f.H(a, b) * m.Q4d(a, b, k, l);
    }
    const double even = d(k, l) * 0.5 * hnorm * m.D_norm() + 2.0 * hnorm * m.Q4d_norm();
    out[static_cast<std::size_t>(c) + 1] = {
        value[k][l],
        f.H(k, l),
        pred,
        even + d(k, l) * gnorm * m.m1_norm() + 4.0 * gnorm * m.Q3_norm(),
        even + d(k, l) * gnorm * m.w_abs[1] + 4.0 * gnorm * m.w_abs[1],
        tol};
  }
  return out;
}

const char *const hessian_names[4] = {"lap", "xx", "xy", "yy"};

std::vector<const Lattice *> lattices() { return {&regular(), &jittered()}; }

// Largest |value - exact| over the tested particles, per component.
template <std::size_t N, class F> std::array<double, N> worst(const Geometry &g, F &&errors_of) {
  std::array<double, N> w{};
  for (std::size_t i : g.lattice->tested) {
    const auto e = errors_of(i);
    for (std::size_t c = 0; c < N; ++c)
      w[c] = std::max(w[c], std::fabs(e[c].value - e[c].exact));
  }
  return w;
}

} // namespace

BOOST_AUTO_TEST_CASE(lattices_are_as_described) {
  for (const Lattice *lat : lattices()) {
    BOOST_TEST(lat->x.size() == static_cast<std::size_t>(n_side * n_side));
    BOOST_TEST(!lat->tested.empty());
    // The supports of the tested particles stay inside the patch: no periodic image is needed.
    for (std::size_t i : lat->tested) {
      BOOST_TEST(lat->x[i] - H_long >= 0.0);
      BOOST_TEST(lat->x[i] + H_long <= lat->box.L);
      BOOST_TEST(lat->y[i] - H_long >= 0.0);
      BOOST_TEST(lat->y[i] + H_long <= lat->box.L);
    }
  }
}

// On the regular lattice particle i sits on a symmetry centre: every odd moment cancels pair by
// pair (the displacements are exact binary fractions, so only the summation rounds), and M = mu I
// by the 90-degree symmetry.
BOOST_AUTO_TEST_CASE(regular_lattice_moments_are_symmetric) {
  for (double s : {h_short, H_long}) {
    const Geometry g = make_geometry(regular(), s);
    for (std::size_t i : regular().tested) {
      const Moments &m = g.moments[i];
      const double tol1 = (m.n + 10) * eps * m.w_abs[1], tol3 = (m.n + 10) * eps * m.w_abs[2];
      BOOST_TEST(m.m1_norm() <= tol1);
      BOOST_TEST(m.Q3_norm() <= tol1 * 2.0);
      BOOST_TEST(m.T_norm(0) <= 2.0 * tol3 * s);
      BOOST_TEST(m.T_norm(1) <= 2.0 * tol3 * s);
      BOOST_TEST(std::fabs(m.M[0][1]) <= tol3);
      BOOST_TEST(std::fabs(m.M[0][0] - m.M[1][1]) <= tol3);
    }
  }
}

// grad (a + b.x) = b; error exactly -b.(M + I), bounded by |b| ||M + I||.
BOOST_AUTO_TEST_CASE(scalar_gradient_of_linear_field) {
  for (const Lattice *lat : lattices())
    for (double s : {h_short, H_long}) {
      const Geometry g = make_geometry(*lat, s);
      const auto ops = apply(g, linear_field);
      double worst_err = 0.0, worst_bound = 0.0;
      for (std::size_t i : lat->tested) {
        const auto e = gradient_errors(g, ops[i], linear_field, i);
        for (int k = 0; k < 2; ++k) {
          check(e[static_cast<std::size_t>(k)], lat->name + ", s = " + std::to_string(s / dx0) +
                                                    " dx, particle " + std::to_string(i) +
                                                    (k ? ", d/dy" : ", d/dx"));
          worst_err = std::max(worst_err, std::fabs(e[static_cast<std::size_t>(k)].value -
                                                    e[static_cast<std::size_t>(k)].exact));
          worst_bound = std::max(worst_bound, e[static_cast<std::size_t>(k)].bound);
        }
      }
      BOOST_TEST_MESSAGE("grad(linear), " << lat->name << ", s/dx = " << s / dx0 << ": max error "
                                          << worst_err << ", max bound " << worst_bound);
    }
}

// Quadratic fields: error -grad f.(M + I) + (1/2) H:T (T = 0 on the regular lattice).
BOOST_AUTO_TEST_CASE(scalar_gradient_of_quadratic_fields) {
  for (const Lattice *lat : lattices())
    for (double s : {h_short, H_long}) {
      const Geometry g = make_geometry(*lat, s);
      for (const Field &f : quadratic_fields) {
        const auto ops = apply(g, f);
        for (std::size_t i : lat->tested) {
          const auto e = gradient_errors(g, ops[i], f, i);
          for (int k = 0; k < 2; ++k)
            check(e[static_cast<std::size_t>(k)],
                  lat->name + ", " + f.name + ", s = " + std::to_string(s / dx0) +
                      " dx, particle " + std::to_string(i) + (k ? ", d/dy" : ", d/dx"));
        }
      }
    }
}

// v = v0 + A x: (grad v)^ab = A^ab; error exactly -(A (M + I))^ab, bounded by ||A||_F ||M + I||_F.
BOOST_AUTO_TEST_CASE(velocity_gradient_of_linear_field) {
  const double A[2][2] = {{0.3, -0.7}, {1.1, 0.2}};
  const double v0[2] = {0.5, -0.25};
  const double A_norm = std::sqrt(0.3 * 0.3 + 0.7 * 0.7 + 1.1 * 1.1 + 0.2 * 0.2);
  auto v = [&](int a, double x, double y) { return v0[a] + A[a][0] * x + A[a][1] * y; };
  for (const Lattice *lat : lattices())
    for (double s : {h_short, H_long}) {
      const Geometry g = make_geometry(*lat, s);
      struct Acc {
        VectorGradient gv;
        double scale = 0.0;
      };
      std::vector<Acc> out(lat->x.size());
      vdw::gather_pairs<Acc>(
          g.list,
          [&](Acc &acc, const Pair &p) {
            if (p.r >= s || p.r == 0.0)
              return;
            const double xi = lat->x[p.i] - lat->cx, yi = lat->y[p.i] - lat->cy;
            const double xj = xi - p.dx, yj = yi - p.dy;
            acc.gv.add(p.grad_w(s), volume, v(0, xj, yj) - v(0, xi, yi),
                       v(1, xj, yj) - v(1, xi, yi));
            const double mag = 2.0 * (std::fabs(v0[0]) + std::fabs(v0[1])) +
                               (A_norm * 2.0) * (std::hypot(xi, yi) + std::hypot(xj, yj));
            acc.scale += volume * std::fabs(LucyKernel::dw_dr(p.r, s)) * mag;
          },
          [&](std::size_t i, const Acc &acc) { out[i] = acc; });
      for (std::size_t i : lat->tested) {
        const Moments &m = g.moments[i];
        const double value[2][2] = {{out[i].gv.xx, out[i].gv.xy}, {out[i].gv.yx, out[i].gv.yy}};
        const double tol = 2.0 * (m.n + 10) * eps * (out[i].scale + 2.0 * A_norm * m.g_abs[1]);
        for (int a = 0; a < 2; ++a)
          for (int b = 0; b < 2; ++b) {
            double pred = 0.0;
            for (int c = 0; c < 2; ++c)
              pred -= A[a][c] * m.D(c, b);
            const Errors e{value[a][b],         A[a][b], pred, A_norm * m.D_norm(),
                           A_norm * m.D_norm(), tol};
            check(e, lat->name + ", s = " + std::to_string(s / dx0) + " dx, particle " +
                         std::to_string(i) + ", component " + std::to_string(a) +
                         std::to_string(b));
          }
        // Reduced stress (Eq. 4, d = 2) on the SPH gradient: T' = -p I + eta (G + G^t) + (zeta -
        // eta) tr G I. Its error propagates |dG^ab| <= ||A|| ||M + I|| + tol linearly; and its mean
        // normal stress is exactly -p + zeta div v (the shear part is traceless only for 2/d = 1).
        const double eta = 1.0, zeta = 0.1, p_rep = 0.8; // the paper's eta, zeta
        const vdw::ViscousStress visc{eta, zeta};
        const auto st = visc(p_rep, value[0][0], value[0][1], value[1][0], value[1][1]);
        const double trA = A[0][0] + A[1][1];
        const double exact[3] = {-p_rep + 2.0 * eta * A[0][0] + (zeta - eta) * trA,
                                 eta * (A[0][1] + A[1][0]),
                                 -p_rep + 2.0 * eta * A[1][1] + (zeta - eta) * trA};
        const double dG = A_norm * m.D_norm() + tol;
        const double ro = 8.0 * eps * (p_rep + (2.0 * eta + 2.0 * std::fabs(zeta - eta)) * A_norm);
        const double dT_diag = 2.0 * eta * dG + 2.0 * std::fabs(zeta - eta) * dG + ro;
        BOOST_TEST_CONTEXT(lat->name << ", s/dx = " << s / dx0 << ", particle " << i) {
          BOOST_TEST(std::fabs(st.xx - exact[0]) <= dT_diag);
          BOOST_TEST(std::fabs(st.xy - exact[1]) <= 2.0 * eta * dG + ro);
          BOOST_TEST(std::fabs(st.yy - exact[2]) <= dT_diag);
          const double div = value[0][0] + value[1][1];
          BOOST_TEST(std::fabs(0.5 * (st.xx + st.yy) - (-p_rep + zeta * div)) <= ro);
        }
      }
    }
}

// lap(a + b.x) = 2 b.m1 exactly: round-off on the regular lattice, |2 b.m1| <= 2|b| |m1| jittered.
BOOST_AUTO_TEST_CASE(laplacian_of_linear_field_vanishes) {
  for (const Lattice *lat : lattices())
    for (double s : {h_short, H_long}) {
      const Geometry g = make_geometry(*lat, s);
      const auto ops = apply(g, linear_field);
      double worst_lap = 0.0;
      for (std::size_t i : lat->tested) {
        const auto e = hessian_errors(g, ops[i], linear_field, i);
        BOOST_TEST(e[0].exact == 0.0);
        check(e[0], lat->name + ", s = " + std::to_string(s / dx0) + " dx, particle " +
                        std::to_string(i) + ", lap");
        if (!lat->jittered) // odd moments are round-off: so is the Laplacian
          BOOST_TEST(std::fabs(e[0].value) <= e[0].tol);
        worst_lap = std::max(worst_lap, std::fabs(e[0].value));
      }
      BOOST_TEST_MESSAGE("lap(linear), " << lat->name << ", s/dx = " << s / dx0 << ": max |lap| "
                                         << worst_lap);
    }
}

// Laplacian and full Hessian of x^2, y^2, x^2 + y^2, xy and a general quadratic.
BOOST_AUTO_TEST_CASE(hessian_of_quadratic_fields) {
  for (const Lattice *lat : lattices())
    for (double s : {h_short, H_long}) {
      const Geometry g = make_geometry(*lat, s);
      for (const Field &f : quadratic_fields) {
        const auto ops = apply(g, f);
        for (std::size_t i : lat->tested) {
          const auto e = hessian_errors(g, ops[i], f, i);
          for (std::size_t c = 0; c < 4; ++c)
            check(e[c], lat->name + ", " + f.name + ", s = " + std::to_string(s / dx0) +
                            " dx, particle " + std::to_string(i) + ", " + hessian_names[c]);
        }
        const auto w = worst<4>(g, [&](std::size_t i) { return hessian_errors(g, ops[i], f, i); });
        BOOST_TEST_MESSAGE("hessian(" << f.name << "), " << lat->name << ", s/dx = " << s / dx0
                                      << ": max error lap " << w[0] << ", xx " << w[1] << ", xy "
                                      << w[2] << ", yy " << w[3]);
      }
    }
}

// On the regular lattice the operator errors are pure lattice-quadrature errors of the moments
// (M + I, Q4 - Q4_continuum), which vanish as the support covers more particles: they fall as
// s/dx goes 2 -> 4 -> 8. Only components whose error is not zero by the lattice symmetry are
// compared (e.g. lap(xy) = -2 (M + I)^xy = 0 exactly on a square lattice).
BOOST_AUTO_TEST_CASE(regular_lattice_errors_fall_with_resolution) {
  struct Series {
    std::string name;
    std::vector<double> err;
  };
  std::vector<Series> series;
  auto record = [&series](const std::string &name, std::size_t step, double err) {
    if (step == 0)
      series.push_back({name, {}});
    for (auto &s : series)
      if (s.name == name)
        s.err.push_back(err);
  };
  const int significant[][2] = {// (field index, Hessian component) pairs with nonzero error
                                {0, 0}, {0, 1}, {0, 3}, {1, 0}, {1, 1}, {1, 3}, {2, 0},
                                {2, 1}, {2, 3}, {3, 2}, {4, 0}, {4, 1}, {4, 2}, {4, 3}};
  const double ratios[3] = {2.0, 4.0, 8.0};
  for (std::size_t step = 0; step < 3; ++step) {
    const Geometry g = make_geometry(regular(), ratios[step] * dx0);
    double d_norm = 0.0, q4_norm = 0.0;
    for (std::size_t i : regular().tested) {
      d_norm = std::max(d_norm, g.moments[i].D_norm());
      q4_norm = std::max(q4_norm, g.moments[i].Q4d_norm());
    }
    record("||M + I||", step, d_norm);
    record("||Q4 - Q4c||", step, q4_norm);
    const auto lin = apply(g, linear_field);
    const auto wl =
        worst<2>(g, [&](std::size_t i) { return gradient_errors(g, lin[i], linear_field, i); });
    record("grad(linear) x", step, wl[0]);
    record("grad(linear) y", step, wl[1]);
    for (const auto &fc : significant) {
      const Field &f = quadratic_fields[static_cast<std::size_t>(fc[0])];
      const auto ops = apply(g, f);
      const auto w = worst<4>(g, [&](std::size_t i) { return hessian_errors(g, ops[i], f, i); });
      record("hessian " + std::string(hessian_names[fc[1]]) + " of " + f.name, step,
             w[static_cast<std::size_t>(fc[1])]);
      if (fc[1] == 0) {
        const auto wg =
            worst<2>(g, [&](std::size_t i) { return gradient_errors(g, ops[i], f, i); });
        record("grad(" + f.name + ") |.|", step, std::max(wg[0], wg[1]));
      }
    }
  }
  for (const auto &s : series) {
    BOOST_TEST_MESSAGE(s.name << ": s/dx = 2, 4, 8 -> " << s.err[0] << ", " << s.err[1] << ", "
                              << s.err[2]);
    BOOST_TEST_CONTEXT(s.name) {
      BOOST_TEST(s.err[1] < s.err[0]);
      BOOST_TEST(s.err[2] < s.err[1]);
    }
  }
}

// The paper prints, with x_ij = x_i - x_j and V_j = m_j/rho_j,
//   Eq. 17: f_,kl = sum V df (4 n^k n^l - d^kl) (x_ij.grad_i W)/r^2   (the integral, as a sum)
//   Eq. 18: lap f = +2 sum V df (x_ij.grad_i W)/r^2
//   Eq. 19: f_,xy = +4 sum V df (x_ij y_ij/r^2) (x_ij.grad_i W)/r^2
// Since x_ij.grad_i W = r W', (x_ij.grad_i W)/r^2 = w and each printed sum is exactly minus the
// corresponding HessianSum component: they converge to -lap f and -f_,kl, with the same derived
// tolerance as the corrected forms. (They are right for x_ij.grad_i W read as x_ji.grad_i W.)
BOOST_AUTO_TEST_CASE(printed_eqs_17_to_19_have_the_wrong_sign) {
  struct Printed {
    double lap = 0.0, xx = 0.0, xy = 0.0, yy = 0.0;
  };
  for (const Lattice *lat : lattices())
    for (double s : {h_short, H_long}) {
      const Geometry g = make_geometry(*lat, s);
      for (const Field &f : quadratic_fields) {
        std::vector<Printed> printed(lat->x.size());
        vdw::gather_pairs<Printed>(
            g.list,
            [&](Printed &acc, const Pair &p) {
              if (p.r >= s || p.r == 0.0)
                return;
              const double xi = lat->x[p.i] - lat->cx, yi = lat->y[p.i] - lat->cy;
              const auto gw = p.grad_w(s);
              const double df = f(xi - p.dx, yi - p.dy) - f(xi, yi);
              const double r2 = p.r * p.r;
              const double c = volume * df * (p.dx * gw.x + p.dy * gw.y) / r2;
              acc.lap += 2.0 * c;
              acc.xx += c * (4.0 * p.dx * p.dx / r2 - 1.0);
              acc.xy += 4.0 * c * (p.dx * p.dy / r2);
              acc.yy += c * (4.0 * p.dy * p.dy / r2 - 1.0);
            },
            [&](std::size_t i, const Printed &acc) { printed[i] = acc; });
        const auto ops = apply(g, f);
        for (std::size_t i : lat->tested) {
          const auto e = hessian_errors(g, ops[i], f, i);
          const double pv[4] = {printed[i].lap, printed[i].xx, printed[i].xy, printed[i].yy};
          for (std::size_t c = 0; c < 4; ++c)
            BOOST_TEST_CONTEXT(lat->name << ", " << f.name << ", s/dx = " << s / dx0
                                         << ", particle " << i << ", " << hessian_names[c]) {
              BOOST_TEST(std::fabs(pv[c] + e[c].value) <= e[c].tol); // = -corrected
              BOOST_TEST(std::fabs(pv[c] + e[c].exact) <= e[c].bound + 2 * e[c].tol); // -> -exact
              if (e[c].exact != 0.0 && e[c].bound < std::fabs(e[c].exact))
                BOOST_TEST(std::fabs(pv[c] - e[c].exact) > std::fabs(e[c].exact)); // not +exact
            }
        }
      }
    }
}

namespace {

// Linear density rho = rho0 + g.x about the box center; positive over the box (|g| L/sqrt(2) <
// rho0).
const Field linear_density{"linear rho", 0.6, 0.012, -0.008, 0.0, 0.0, 0.0};

// Printed parts of Eqs. 20-22 for a linear density (df = -g.x exactly), V_j = m_j/rho_j:
//   grad-grad xx (Eq. 20): -K sum V df^2/r^2 x_ij dW/dx_i       = -K g_a g_b Q4^{ab xx}
//   grad-grad yy (Eq. 21): -K sum V df^2/r^2 y_ij dW/dy_i       = -K g_a g_b Q4^{ab yy}
//   grad-grad xy (Eq. 22): -2K sum V df^2/r^2 (x y/r^2) x_ij.grad_i W = -2K g_a g_b Q4^{ab xy}
//   isotropic  (Eqs. 20, 21): (K/2) sum m_j (rho_j + 2 rho_i - 3 rho_i^2/rho_j)/r^2 x_ij.grad_i W
//              = (K/2) sum V (df^2 + 4 rho_i df) w = (K/2) (g.M.g - 4 rho_i g.m1)
// Continuum limits (M = -I, m1 = 0, Q4 = Q4c): grad-grad xx -> +K (|g|^2 + 2 g_x^2)/4 (exact:
// -K g_x^2), xy -> +K g_x g_y (exact: -K g_x g_y), isotropic -> -K |g|^2/2 (exact: +K |g|^2/2).
struct PrintedKorteweg {
  double gg_xx = 0.0, gg_yy = 0.0, gg_xy = 0.0, iso = 0.0;
};

} // namespace

BOOST_AUTO_TEST_CASE(printed_eq20_to_22_do_not_converge) {
  const Field &f = linear_density;
  const double gx = f.bx, gy = f.by, g2 = gx * gx + gy * gy;
  // Limits of the printed sums and the exact values of the same parts of K (lap rho = 0).
  const double limit_xx = K_g * (g2 + 2.0 * gx * gx) / 4.0, exact_xx = -K_g * gx * gx;
  const double limit_yy = K_g * (g2 + 2.0 * gy * gy) / 4.0, exact_yy = -K_g * gy * gy;
  const double limit_xy = K_g * gx * gy, exact_xy = -K_g * gx * gy;
  const double limit_iso = -0.5 * K_g * g2, exact_iso = 0.5 * K_g * g2;
  const Lattice &lat = regular();
  std::vector<double> dist_xx, dist_xy, dist_iso;
  for (double ratio : {2.0, 4.0, 8.0}) {
    const double s = ratio * dx0;
    const Geometry g = make_geometry(lat, s);
    std::vector<PrintedKorteweg> printed(lat.x.size());
    vdw::gather_pairs<PrintedKorteweg>(
        g.list,
        [&](PrintedKorteweg &acc, const Pair &p) {
          if (p.r >= s || p.r == 0.0)
            return;
          const double xi = lat.x[p.i] - lat.cx, yi = lat.y[p.i] - lat.cy;
          const double rho_i = f(xi, yi), rho_j = f(xi - p.dx, yi - p.dy);
          const double df = rho_j - rho_i, r2 = p.r * p.r;
          const auto gw = p.grad_w(s);
          const double m_j = volume * rho_j; // V_j = m_j / rho_j
          acc.gg_xx += -K_g * (m_j / rho_j) * df * df / r2 * p.dx * gw.x;
          acc.gg_yy += -K_g * (m_j / rho_j) * df * df / r2 * p.dy * gw.y;
          acc.gg_xy += -2.0 * K_g * (m_j / rho_j) * df * df / r2 * (p.dx * p.dy / r2) *
                       (p.dx * gw.x + p.dy * gw.y);
          acc.iso += 0.5 * K_g * m_j * (rho_j + 2.0 * rho_i - 3.0 * rho_i * rho_i / rho_j) / r2 *
                     (p.dx * gw.x + p.dy * gw.y);
        },
        [&](std::size_t i, const PrintedKorteweg &acc) { printed[i] = acc; });
    double wxx = 0.0, wxy = 0.0, wiso = 0.0;
    for (std::size_t i : lat.tested) {
      const Moments &m = g.moments[i];
      const double gv[2] = {gx, gy};
      double q_xx = 0.0, q_yy = 0.0, q_xy = 0.0, gMg = 0.0, gm1 = gx * m.m1[0] + gy * m.m1[1];
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) {
          q_xx += gv[a] * gv[b] * m.Q4[a][b][0][0];
          q_yy += gv[a] * gv[b] * m.Q4[a][b][1][1];
          q_xy += gv[a] * gv[b] * m.Q4[a][b][0][1];
          gMg += gv[a] * gv[b] * m.M[a][b];
        }
      const double xi = lat.x[i] - lat.cx, yi = lat.y[i] - lat.cy, rho_i = f(xi, yi);
      // Round-off: terms of size K V |w| (r^2 |g|^2 + 4 rho |g| r + 3 rho^2 ...): bound them by
      // K (|g|^2 sum V|w| r^2 + 8 (rho + |g| s)^2 sum V|w|), times 2(n + 10) eps.
      const double rho_max = rho_i + std::sqrt(g2) * s;
      const double tol = 2.0 * (m.n + 10) * eps * K_g *
                         (g2 * m.w_abs[2] * 4.0 + 8.0 * rho_max * rho_max * m.w_abs[0]);
      const double bound_gg = K_g * g2 * m.Q4d_norm();
      const double bound_iso =
          0.5 * K_g * g2 * m.D_norm() + 2.0 * K_g * rho_i * std::sqrt(g2) * m.m1_norm();
      const PrintedKorteweg &pk = printed[i];
      BOOST_TEST_CONTEXT("s/dx = " << ratio << ", particle " << i) {
        // The printed sums are exactly these moment contractions ...
        BOOST_TEST(std::fabs(pk.gg_xx + K_g * q_xx) <= tol);
        BOOST_TEST(std::fabs(pk.gg_yy + K_g * q_yy) <= tol);
        BOOST_TEST(std::fabs(pk.gg_xy + 2.0 * K_g * q_xy) <= tol);
        BOOST_TEST(std::fabs(pk.iso - 0.5 * K_g * (gMg - 4.0 * rho_i * gm1)) <= tol);
        // ... hence within the moment deviations of the continuum limits ...
        BOOST_TEST(std::fabs(pk.gg_xx - limit_xx) <= bound_gg + tol);
        BOOST_TEST(std::fabs(pk.gg_yy - limit_yy) <= bound_gg + tol);
        BOOST_TEST(std::fabs(pk.gg_xy - limit_xy) <= 2.0 * bound_gg + tol);
        BOOST_TEST(std::fabs(pk.iso - limit_iso) <= bound_iso + tol);
        // ... which are not the exact values: the distance to them does not shrink below the
        // limit's offset minus the (shrinking) moment deviation.
        BOOST_TEST(std::fabs(pk.gg_xx - exact_xx) >=
                   std::fabs(limit_xx - exact_xx) - bound_gg - tol);
        BOOST_TEST(std::fabs(pk.gg_yy - exact_yy) >=
                   std::fabs(limit_yy - exact_yy) - bound_gg - tol);
        BOOST_TEST(std::fabs(pk.gg_xy - exact_xy) >=
                   std::fabs(limit_xy - exact_xy) - 2.0 * bound_gg - tol);
        BOOST_TEST(std::fabs(pk.iso - exact_iso) >=
                   std::fabs(limit_iso - exact_iso) - bound_iso - tol);
        // Summed as printed, K^xx = iso + grad-grad xx -> K (g_x^2 - g_y^2)/4 = -1/2 of the exact
        // K_g (|g|^2/2 - g_x^2).
        const double exact_total = K_g * (0.5 * g2 - gx * gx);
        BOOST_TEST(std::fabs(pk.iso + pk.gg_xx + 0.5 * exact_total) <=
                   bound_iso + bound_gg + 2 * tol);
      }
      wxx = std::max(wxx, std::fabs(pk.gg_xx - limit_xx));
      wxy = std::max(wxy, std::fabs(pk.gg_xy - limit_xy));
      wiso = std::max(wiso, std::fabs(pk.iso - limit_iso));
    }
    dist_xx.push_back(wxx);
    dist_xy.push_back(wxy);
    dist_iso.push_back(wiso);
    BOOST_TEST_MESSAGE("printed Eq. 20-22, s/dx = "
                       << ratio << ": |gg_xx - limit| = " << wxx << ", |gg_xy - limit| = " << wxy
                       << ", |iso - limit| = " << wiso << "; limit - exact: xx "
                       << limit_xx - exact_xx << ", xy " << limit_xy - exact_xy << ", iso "
                       << limit_iso - exact_iso);
  }
  // They converge, to the wrong limits.
  for (const auto *dist : {&dist_xx, &dist_xy}) {
    BOOST_TEST((*dist)[1] < (*dist)[0]);
    BOOST_TEST((*dist)[2] < (*dist)[1]);
  }
  BOOST_TEST(dist_iso[1] < dist_iso[0]);
  BOOST_TEST(dist_iso[2] < dist_iso[1]);
}

// KortewegTensor on the SPH gradient and Laplacian of rho^H-like fields; the tolerance propagates
// the operator bounds dG (vector) and dL through K = K_g (rho L + |G|^2/2) I - K_g G (x) G:
//   |d iso| <= K_g (|rho| dL + |g| |dG| + |dG|^2/2),  |dK^kl| <= |d iso| d^kl + K_g (|g^k| + |g^l|)
//   |dG| + K_g |dG|^2.
BOOST_AUTO_TEST_CASE(korteweg_tensor_on_sph_derivatives) {
  const Field quadratic_density{"quadratic rho", 0.6, 0.004, -0.003, 0.002, 0.0005, 0.001};
  const vdw::KortewegTensor kort{K_g};
  for (const Lattice *lat : lattices())
    for (double s : {h_short, H_long}) {
      const Geometry g = make_geometry(*lat, s);
      for (const Field *f : {&linear_density, &quadratic_density}) {
        const auto ops = apply(g, *f);
        double worst_rel = 0.0;
        for (std::size_t i : lat->tested) {
          const double xi = lat->x[i] - lat->cx, yi = lat->y[i] - lat->cy;
          const double rho = (*f)(xi, yi);
          BOOST_TEST(rho > 0.0);
          const auto gr = f->grad(xi, yi);
          const double lap = f->hxx + f->hyy;
          const auto ge = gradient_errors(g, ops[i], *f, i);
          const auto he = hessian_errors(g, ops[i], *f, i);
          const double dG = std::hypot(ge[0].bound + ge[0].tol, ge[1].bound + ge[1].tol);
          const double dL = he[0].bound + he[0].tol;
          const auto k = kort(rho, ops[i].grad.x, ops[i].grad.y, ops[i].hess.lap);
          // Exact Eq. 6 at x_i.
          const double iso = K_g * (rho * lap + 0.5 * (gr[0] * gr[0] + gr[1] * gr[1]));
          const double exact[3] = {iso - K_g * gr[0] * gr[0], -K_g * gr[0] * gr[1],
                                   iso - K_g * gr[1] * gr[1]};
          const double value[3] = {k.xx, k.xy, k.yy};
          const double gn = std::hypot(gr[0], gr[1]);
          const double d_iso = K_g * (std::fabs(rho) * dL + gn * dG + 0.5 * dG * dG);
          // Round-off of the tensor algebra on values of size K_g (|rho L| + |G|^2): 8 eps.
          const double scale = K_g * (std::fabs(rho * lap) + gn * gn);
          const double ro = 8.0 * eps * (scale + d_iso);
          const double bound[3] = {d_iso + 2.0 * K_g * std::fabs(gr[0]) * dG + K_g * dG * dG + ro,
                                   K_g * (std::fabs(gr[0]) + std::fabs(gr[1])) * dG +
                                       K_g * dG * dG + ro,
                                   d_iso + 2.0 * K_g * std::fabs(gr[1]) * dG + K_g * dG * dG + ro};
          for (int c = 0; c < 3; ++c) {
            BOOST_TEST(std::fabs(value[c] - exact[c]) <= bound[c],
                       lat->name << ", " << f->name << ", s/dx = " << s / dx0 << ", particle " << i
                                 << ", component " << c);
            worst_rel = std::max(worst_rel, std::fabs(value[c] - exact[c]) / scale);
          }
        }
        BOOST_TEST_MESSAGE("Korteweg("
                           << f->name << "), " << lat->name << ", s/dx = " << s / dx0
                           << ": max error / K_g (|rho lap| + |grad rho|^2) = " << worst_rel);
      }
    }
}
