// One right-hand side evaluation through the installed headers and library: a case from text,
// the paper's initial square, f(0, y). Exits 0 only when ydot is finite, the square's edges
// accelerate, and the total momentum rate vanishes to round-off.
#include "vdwsph/case.hpp"
#include "vdwsph/initial_conditions.hpp"
#include "vdwsph/rhs.hpp"

#include <cmath>
#include <cstdio>
#include <vector>

int main() {
  const char *text = R"(
[case]
name = "package_consumer"
[lattice]
nx = 12
ny = 12
spacing = 0.78
[box]
L = 30.0
)";
  const vdw::Case c = vdw::parse_case(text, "package_consumer.toml");
  const vdw::InitialState init = vdw::square_lattice(c);
  vdw::SphRhs rhs(c.model, init.mass);
  std::vector<double> y = init.y;
  if (c.model.energy)
    rhs.set_uniform_temperature(y.data(), c.T0);
  std::vector<double> ydot(y.size());
  rhs.evaluate(0.0, y.data(), ydot.data());

  for (double v : ydot)
    if (!std::isfinite(v)) {
      std::printf("FAIL: ydot has a non-finite entry\n");
      return 1;
    }
  // Every pair force is antisymmetric (Newton's third law), so sum_i m_i a_i cancels up to
  // rounding. A broken law leaves an imbalance of the order of sum_i m_i |a_i| itself (57 here);
  // the rounding of the N per-particle sums and of each a_i's sum over its ~200 neighbours
  // within H = 8 spacings stays near eps times that (2e-15 measured). The tolerance,
  // 256 N eps sum_i m_i |a_i| (256 >= the neighbour count), lies orders of magnitude from both.
  const vdw::StateLayout &s = rhs.layout();
  double px = 0.0, py = 0.0, scale = 0.0;
  for (std::ptrdiff_t i = 0; i < s.n; ++i) {
    const double m = init.mass[static_cast<std::size_t>(i)];
    const double ax = ydot[static_cast<std::size_t>(s.offset_vx() + i)];
    const double ay = ydot[static_cast<std::size_t>(s.offset_vy() + i)];
    px += m * ax;
    py += m * ay;
    scale += m * (std::abs(ax) + std::abs(ay));
  }
  const double tol = 256.0 * static_cast<double>(s.n) * 0x1p-52 * scale;
  std::printf("N = %td, sum m|a| = %.6g, sum m a = (%.3g, %.3g), tolerance %.3g\n", s.n, scale, px,
              py, tol);
  if (!(scale > 0.0)) {
    std::printf("FAIL: the square's edges do not accelerate\n");
    return 1;
  }
  if (std::abs(px) > tol || std::abs(py) > tol) {
    std::printf("FAIL: total momentum rate is not zero to round-off\n");
    return 1;
  }
  std::printf("OK\n");
  return 0;
}
