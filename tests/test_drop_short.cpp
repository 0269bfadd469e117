#define BOOST_TEST_MODULE drop_short
#include <boost/test/unit_test.hpp>

#include "scene_fixture.hpp"
#include "vdwsph/integrators/verlet_pc.hpp"
#include "vdwsph/thermo.hpp"

#include <cmath>

using namespace vdw;

// The paper's default drop (m = 0.8, T0 = 0.5) for its first 10 time units (2000 Verlet-PC steps):
// the square is inside the spinodal (c_T^2 < 0 at rho0 = 1.315, T0 = 0.5), so it must separate:
// particles evaporate (the smallest density falls far below rho0), the liquid compresses towards
// the binodal branch (largest density rises above rho0 and stays below close packing), the
// temperature rises (paper Sec. IV: drops with T0 < 0.6 end hotter), momentum stays zero, the
// centre of mass stays at the box centre, and the energy error stays small.
BOOST_AUTO_TEST_CASE(default_drop_separates_in_its_first_ten_time_units) {
  const Case c = test::default_case();
  auto init = square_lattice(c);
  SphRhs rhs(c.model, init.mass);
  rhs.set_uniform_temperature(init.y.data(), c.T0);
  BOOST_TEST(c.model.eos.c_isothermal_sq(c.initial_density(), c.T0) < 0.0); // inside the spinodal

  auto energy = [&](std::span<const double> y) {
    const ConstStateView s(y.data(), rhs.layout());
    double e = 0;
    for (Eigen::Index i = 0; i < s.x.size(); ++i)
      e += init.mass[i] * (0.5 * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]) + s.u[i]);
    return e;
  };
  VerletPC vp(rhs, init.y, 0.0, c.time.dt);
  const double e0 = energy(vp.state());
  vp.advance(10.0);
  BOOST_TEST(vp.step_count() == 2000);
  const auto y = vp.state();
  rhs.update_fields(y.data());
  const auto &f = rhs.fields();
  const ConstStateView s(y.data(), rhs.layout());

  const double rho_min = *std::min_element(f.rho.begin(), f.rho.end());
  const double rho_max = *std::max_element(f.rho.begin(), f.rho.end());
  const double rho0 = c.initial_density();
  BOOST_TEST_MESSAGE("rho in [" << rho_min << ", " << rho_max << "], rho0 = " << rho0);
  BOOST_TEST(rho_min < 0.25 * rho0); // vapor has formed
  BOOST_TEST(rho_max > 1.1 * rho0);  // liquid compressed towards the binodal
  BOOST_TEST(rho_max < c.model.eos.rho_max());

  double T_mean = 0, px = 0, py = 0, mx = 0, my = 0, m = 0;
  for (Eigen::Index i = 0; i < s.x.size(); ++i) {
    T_mean += f.T[static_cast<std::size_t>(i)] / static_cast<double>(s.x.size());
    px += init.mass[i] * s.vx[i];
    py += init.mass[i] * s.vy[i];
    mx += init.mass[i] * s.x[i];
    my += init.mass[i] * s.y[i];
    m += init.mass[i];
  }
  BOOST_TEST_MESSAGE("T_mean = " << T_mean << ", P = (" << px << ", " << py << ")");
  BOOST_TEST(T_mean > c.T0);
  BOOST_TEST(T_mean < c.model.eos.T_critical());
  // Momentum: round-off of 2000 steps of sums with |m a| ~ 1e2 at most: far below 1e-9.
  BOOST_TEST(std::abs(px) < 1e-9);
  BOOST_TEST(std::abs(py) < 1e-9);
  // Centre of mass moves with the (zero) momentum: stays at L/2 (unwrapped coordinates).
  BOOST_TEST(std::abs(mx / m - 30.0) < 1e-9);
  BOOST_TEST(std::abs(my / m - 30.0) < 1e-9);
  // Energy: Eq. 12 omits the Korteweg work and Verlet-PC has an O(dt^2) error; over 10 time units
  // the drift must stay a small fraction of the kinetic energy released (~30, the peak).
  const double drift = energy(y) - e0;
  BOOST_TEST_MESSAGE("energy drift " << drift << " of |E0| = " << std::abs(e0));
  BOOST_TEST(std::abs(drift) < 1.0);
}
