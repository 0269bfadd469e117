// The short kernel's pressure factor and the renormalized pressure force
// (vdwsph/terms/pressure_factor.hpp, kernel.renormalize_pressure), on square lattices.
//
// With uniform density and an exactly linear pressure p = c T, T = T0 + t x, the stress force
// dv_i/dt = -sum_j m_j (p_i/rho^2 + p_j/rho^2) grad_i W_ij of a particle whose support does not
// reach the periodic seam (where T jumps) is
//
//   -(m/rho^2) sum_j (p_j - p_i) grad_i W_ij = (m/rho^2) sum_j (x_ij (x) grad_i W_ij) . grad p
//                                            = -(S/rho) grad p,
//
// because sum_j grad_i W_ij = 0 on the lattice and the lattice's square symmetry makes the moment
// isotropic, sum_j m x_ij (x) grad_i W_ij = (1/2) sum_j m r W' I = -rho S I. The paper's force
// thus carries S of the gradient, the renormalized one (p / S) all of it. Both hold to rounding.
#define BOOST_TEST_MODULE pressure_factor
#include <boost/test/data/test_case.hpp>
#include <boost/test/unit_test.hpp>

#include "vdwsph/kernel.hpp"
#include "vdwsph/rhs.hpp"
#include "vdwsph/state.hpp"
#include "vdwsph/terms/pressure_factor.hpp"

#include <cmath>
#include <string>
#include <vector>

using namespace vdw;
namespace bdata = boost::unit_test::data;

namespace {

constexpr double dx = 0.5, rho0 = 1.0, T0 = 1.0, dT_dx = 0.01;
constexpr int side = 20;

Model lattice_model(KernelType kernel, double h_over_dx, bool renormalize) {
  Model m;
  m.box.L = side * dx;
  m.kernel = kernel;
  m.h0 = h_over_dx * dx;
  m.H0 = m.h0;
  m.adke.enabled = false;
  m.viscosity = m.conduction = m.korteweg = m.cohesion = false;
  m.artificial_viscosity.enabled = false;
  m.energy = true;
  m.renormalize_pressure = renormalize;
  return m;
}

// S of the lattice by a plain sum over the offsets within h: -(1/(2 rho)) sum m r W'(r, h), with
// rho the lattice's own density sum.
double lattice_S(KernelType kernel, double h) {
  const double m = rho0 * dx * dx;
  double rho = 0.0, virial = 0.0;
  const int reach = static_cast<int>(std::ceil(h / dx));
  for (int a = -reach; a <= reach; ++a)
    for (int b = -reach; b <= reach; ++b) {
      const double r = std::hypot(a * dx, b * dx);
      if (r < h) {
        rho += m * kernel_w(kernel, r, h);
        virial += m * r * kernel_dw_dr(kernel, r, h);
      }
    }
  return -virial / (2.0 * rho);
}

struct Run {
  std::vector<double> ydot;
  DerivedFields fields;
  std::size_t n = 0;
};

Run run(const Model &model) {
  const std::size_t n = side * side;
  std::vector<double> mass(n, rho0 * dx * dx);
  SphRhs rhs(model, mass);
  std::vector<double> y(static_cast<std::size_t>(rhs.layout().size()), 0.0);
  StateView s(y.data(), rhs.layout());
  for (int a = 0; a < side; ++a)
    for (int b = 0; b < side; ++b) {
      const auto k = static_cast<Eigen::Index>(a * side + b);
      s.x[k] = (a + 0.5) * dx, s.y[k] = (b + 0.5) * dx;
      s.u[k] = model.eos.kB * (T0 + dT_dx * s.x[k]); // U = kB T without cohesion
    }
  Run r;
  r.n = n;
  r.ydot.assign(y.size(), 0.0);
  rhs.evaluate(0.0, y.data(), r.ydot.data());
  r.fields = rhs.fields();
  return r;
}

} // namespace

BOOST_DATA_TEST_CASE(the_renormalized_force_carries_the_whole_pressure_gradient,
                     bdata::make({"lucy", "wendland-c2"}) * bdata::make({2.5, 3.39}), kernel_type,
                     h_over_dx) {
  const KernelType kernel =
      std::string(kernel_type) == "lucy" ? KernelType::lucy : KernelType::wendland_c2;
  const double S = lattice_S(kernel, h_over_dx * dx);
  // The test tells the two forces apart only where S is not 1: it is 0.98-0.999 here.
  BOOST_TEST_REQUIRE(std::abs(S - 1.0) > 5e-4);
  const Run paper = run(lattice_model(kernel, h_over_dx, false));
  const Run renorm = run(lattice_model(kernel, h_over_dx, true));
  const std::size_t n = paper.n;
  const double h = h_over_dx * dx;
  std::size_t checked = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = (static_cast<double>(i / side) + 0.5) * dx;
    if (x - h <= 0.0 || x + h >= side * dx)
      continue; // the support reaches the seam, where T jumps
    ++checked;
    const double rho = paper.fields.rho[i];
    const double grad_p = Model{}.eos.p_repulsive(rho, 1.0) * dT_dx; // p_rep linear in T (Eq. 7)
    // The sums cancel p ~ c T0 down to the gradient's h grad p, a factor T0 / (dT_dx h) ~ 100,
    // over ~40 partners: rounding ~1e-12 relative to grad p / rho; the bound is 100 times that.
    const double tol = 1e-10 * grad_p / rho;
    BOOST_TEST(std::abs(paper.ydot[2 * n + i] - (-S * grad_p / rho)) <= tol);
    BOOST_TEST(std::abs(renorm.ydot[2 * n + i] - (-grad_p / rho)) <= tol);
    BOOST_TEST(std::abs(paper.ydot[3 * n + i]) <= tol);
    BOOST_TEST(std::abs(renorm.ydot[3 * n + i]) <= tol);
    // The engine's S_i is the lattice's.
    BOOST_TEST(std::abs(-renorm.fields.pressure_factor_sum[i] / (2.0 * rho) - S) <= 1e-13);
    // Without the renormalization its sum is not computed at all.
    BOOST_TEST(paper.fields.pressure_factor_sum[i] == 0.0);
  }
  BOOST_TEST(checked >= static_cast<std::size_t>(side));
  BOOST_TEST_MESSAGE(kernel_name(kernel) << ", h/dx " << h_over_dx << ": S = " << S);
}

// Where a particle has almost no partners within h (S_i below 1/2, a sparse vapor), the divisor
// is held at 1/2: p_rep / S_i would grow without bound as the last partner leaves the support.
BOOST_AUTO_TEST_CASE(the_divisor_is_bounded_below) {
  BOOST_TEST(PressureFactor::divisor(0.991) == 0.991);
  BOOST_TEST(PressureFactor::divisor(0.2) == PressureFactor::floor);
  BOOST_TEST(PressureFactor::divisor(0.0) == PressureFactor::floor);
  BOOST_TEST(PressureFactor::from_sum(-4.0, 2.0) == 1.0);
}
