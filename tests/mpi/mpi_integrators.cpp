// The integrators over 1-4 ranks (src/mpi/session.hpp: rank 0 drives, the others serve), against
// the serial integrator on the whole scene: Verlet-PC and fixed-step ERK bitwise (their vector
// operations are entrywise, and f is bitwise), adaptive ERK and CVODE within their error control
// (the global norms are summed in another order, so step sizes may differ in the last bits). A
// checkpoint gathered from the ranks is the serial one, and restoring it (repartitioned from its
// positions) continues the run as the serial integrator does.
#define BOOST_TEST_MODULE mpi_integrators
#include <boost/test/unit_test.hpp>

#include "../scene_fixture.hpp"
#include "mpi/session.hpp"
#include "mpi_fixture.hpp"
#include "vdwsph/integrators/sundials_integrators.hpp"

#include <cmath>
#include <cstring>

using namespace vdw;

namespace {

std::size_t differing(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size())
    return std::max(a.size(), b.size());
  std::size_t d = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    d += std::memcmp(&a[i], &b[i], sizeof(double)) != 0;
  return d;
}

double max_difference(std::span<const double> a, std::span<const double> b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

// Serial and decomposed runs of `integrator` to t1 (checkpoint compared, then restored on the
// ranks) and on to t2 (state compared). bitwise: raw bits; else the difference of the two runs
// is bounded by what each run's error control allows over its steps (see below).
void compare(std::vector<std::string> keys, bool bitwise) {
  keys.insert(keys.end(),
              {"lattice.nx=16", "lattice.ny=16", "box.L=36", "adke.reference_density=1.2"});
  auto s = test::perturbed_scene(keys, 0.1);
  const double t1 = 0.04, t2 = 0.08;
  mpi::Session session(MPI_COMM_WORLD, s.c);
  if (world_rank() != 0) {
    session.serve();
    // Served to the end: this rank's share stepped to t2 with rank 0's.
    BOOST_TEST(session.local().time() >= t2 * (1.0 - 1e-12));
    return;
  }
  auto serial = make_integrator(s.c.time, s.rhs, s.init.y, 0.0);
  serial->advance(t1);
  const IntegratorCheckpoint ck_serial = serial->checkpoint();
  serial->advance(t2);
  const std::vector<double> y_serial(serial->state().begin(), serial->state().end());

  session.create(s.init.mass, s.init.y);
  session.advance(t1);
  IntegratorCheckpoint ck = session.checkpoint();
  BOOST_TEST(ck.integrator == ck_serial.integrator);
  BOOST_TEST(ck.t == ck_serial.t);
  session.restore(ck);
  session.advance(t2);
  const auto y = session.state();
  BOOST_TEST(session.local().time() == serial->time());
  if (bitwise) {
    BOOST_TEST(differing(ck.y, ck_serial.y) == 0u);
    BOOST_TEST(differing(ck.rates, ck_serial.rates) == 0u);
    BOOST_TEST(ck.step_count == ck_serial.step_count);
    BOOST_TEST(ck.next_dt == ck_serial.next_dt);
    BOOST_TEST(differing(y, y_serial) == 0u);
  } else {
    // Each accepted step keeps its local error estimate below rtol |y| + atol per entry, so two
    // runs of the same method whose steps differ (in rounding, and after the restore's loss of
    // the controller history) differ by at most about that much per step: steps (rtol max|y| +
    // atol), the steps counted over both runs.
    const auto st = serial->stats();
    double ymax = 0.0;
    for (double v : y_serial)
      ymax = std::max(ymax, std::abs(v));
    const double bound =
        2.0 * static_cast<double>(st.steps) *
        (s.c.time.rtol * ymax +
         std::max({s.c.time.atol_position, s.c.time.atol_velocity, s.c.time.atol_energy}));
    const double d = max_difference(y, y_serial);
    BOOST_TEST_MESSAGE(ck.integrator << ": max difference " << d << ", bound " << bound);
    BOOST_TEST(d <= bound);
    BOOST_TEST(d < 1e-3); // and small in absolute terms: the runs are the same trajectory
  }
  session.stop();
}

} // namespace

BOOST_AUTO_TEST_CASE(verlet_pc_bitwise) {
  compare({"time.integrator=verlet-pc", "time.dt=0.004"}, true);
}

BOOST_AUTO_TEST_CASE(erk_fixed_step_bitwise) {
  compare({"time.integrator=erk", "time.adaptive=false", "time.dt=0.004"}, true);
}

BOOST_AUTO_TEST_CASE(erk_adaptive_within_tolerance) {
  compare({"time.integrator=erk", "time.adaptive=true", "time.dt=0.004", "time.rtol=1e-6"}, false);
}

BOOST_AUTO_TEST_CASE(cvode_adams_within_tolerance) {
  compare({"time.integrator=cvode-adams", "time.dt=0.004", "time.rtol=1e-6"}, false);
}
