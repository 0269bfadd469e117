// All time-integration back ends agree on a short drop to within their expected error.
//
// Problem (as in `vdwsph study convergence --quick`): 100 particles, start at t_a = 2 (Verlet-PC,
// dt = 0.005), horizon T_h = 1; error per block e_B = max_i |y_i - y_ref,i| against
// ARKODE_FEHLBERG_13_7_8 at dt = 0.01 (its halving estimate is ~4e-10, far below every bound).
//
// Expected errors:
//  - fixed step, e_B ~ C_B dt^p, with C_B measured by the convergence study on this problem at a
//    different step (Verlet-PC at dt = 0.0125, DORMAND_PRINCE at dt = 0.05) and predicted here at
//    another (0.005, 0.04). The observed orders there are within 0.05 (Verlet-PC) and 0.6
//    (DORMAND_PRINCE, 5.3-5.6 in this range) of nominal, which moves the prediction by < 20%:
//    the check is e_B within a factor 2 of C_B dt^p, both ways (a back end that silently changed
//    its step would miss it).
//  - adaptive (ERK DORMAND_PRINCE, CVODE Adams, CVODE BDF) at rtol = 1e-6, atol = rtol on every
//    block: e_B <= A rtol. The amplification A = max_B e_B / rtol measured on this problem over
//    rtol = 1e-4 .. 1e-8 lies between 2 and 45 (DOPRI 2-11, Adams 6-17, BDF 10-45; at 1e-6:
//    11, 15, 17); the bound uses A = 100. Adams with Anderson acceleration (m = 1) is held to the
//    same bound: it changes how the corrector equation is solved, not the error control.
#define BOOST_TEST_MODULE backend_agreement
#include <boost/test/unit_test.hpp>

#include "../tools/src/studies/study_common.hpp"

#include <cmath>
#include <string>

using namespace vdw;
using namespace vdw::studies;

namespace {

struct Fixture {
  StartState start;
  Reference ref;
  Fixture() {
    auto q = quick_problem(std::filesystem::path(VDWSPH_SOURCE_DIR) / "cases" / "default_drop.toml",
                           0.01);
    start = std::move(q.start);
    ref = std::move(q.ref);
  }
};

const Fixture &fixture() {
  static const Fixture f;
  return f;
}

BlockErrors run(const Method &m) {
  const auto &f = fixture();
  const ShortRun r = run_short(f.start, m.spec, 1.0);
  BOOST_TEST_REQUIRE(r.ok, m.label << " failed: " << r.failure);
  const BlockErrors e = block_errors(r.y, f.ref.y, static_cast<std::ptrdiff_t>(f.start.mass.size()),
                                     f.start.c.model.energy);
  BOOST_TEST_MESSAGE(m.label << ": " << r.rhs_evaluations << " RHS evaluations, err x " << e.x
                             << " v " << e.v << " u " << e.u);
  return e;
}

void check_fixed(const BlockErrors &e, const BlockErrors &expected) {
  for (auto [got, want] : {std::pair{e.x, expected.x}, {e.v, expected.v}, {e.u, expected.u}}) {
    BOOST_TEST(got <= 2.0 * want);
    BOOST_TEST(got >= 0.5 * want);
  }
}

} // namespace

BOOST_AUTO_TEST_CASE(reference_is_far_below_every_bound) {
  BOOST_TEST(fixture().ref.self_error.max() < 1e-9); // the smallest bound below is ~1e-8
}

BOOST_AUTO_TEST_CASE(verlet_pc_fixed_step) {
  // C_B = e_B(0.0125) / 0.0125^2 from the convergence data: 3.497e-5, 1.746e-4, 2.491e-5.
  const double dt = 0.005, s = (dt / 0.0125) * (dt / 0.0125);
  check_fixed(run(verlet_method(dt)), {3.497e-5 * s, 1.746e-4 * s, 2.491e-5 * s});
}

BOOST_AUTO_TEST_CASE(erk_fixed_step) {
  // C_B = e_B(0.05) / 0.05^5 from the convergence data: 1.830e-8, 9.765e-8, 9.217e-8.
  const double dt = 0.04, s = std::pow(dt / 0.05, 5);
  check_fixed(run(erk_fixed_method("ARKODE_DORMAND_PRINCE_7_4_5", dt)),
              {1.830e-8 * s, 9.765e-8 * s, 9.217e-8 * s});
}

BOOST_AUTO_TEST_CASE(adaptive_back_ends_meet_their_tolerance) {
  const double rtol = 1e-6, amplification = 100.0;
  for (const Method &m : {erk_adaptive_method("ARKODE_DORMAND_PRINCE_7_4_5", rtol, 1.0),
                          cvode_method("adams", rtol, 1.0), cvode_method("adams", rtol, 1.0, 1),
                          cvode_method("bdf", rtol, 1.0)}) {
    const BlockErrors e = run(m);
    BOOST_TEST(e.max() <= amplification * rtol, m.label << ": " << e.max());
  }
}

// The depth reaches SUNDIALS' fixed-point solver: the accelerated iterates, hence the solution,
// differ from the plain ones (both meet the error bound above). A key that was parsed but not
// passed on would give the plain run bit for bit.
BOOST_AUTO_TEST_CASE(anderson_depth_changes_the_fixed_point_iterates) {
  const auto &f = fixture();
  const double rtol = 1e-6;
  const ShortRun plain = run_short(f.start, cvode_method("adams", rtol, 1.0).spec, 1.0);
  const ShortRun accelerated = run_short(f.start, cvode_method("adams", rtol, 1.0, 1).spec, 1.0);
  BOOST_TEST_REQUIRE(plain.ok);
  BOOST_TEST_REQUIRE(accelerated.ok);
  const BlockErrors d =
      block_errors(accelerated.y, plain.y, static_cast<std::ptrdiff_t>(f.start.mass.size()),
                   f.start.c.model.energy);
  BOOST_TEST(d.max() > 0.0);
}

// The error control is two-sided: the error must follow the tolerance, not only stay below it (a
// back end that ignored rtol and stepped finely would pass the bound above). Over rtol = 1e-4 ..
// 1e-8 the amplification A = e / rtol of each back end lies in [2, 45] (header), so from rtol =
// 1e-5 to 1e-7 the error falls by 100 A(1e-5) / A(1e-7), between 100 * 2/45 = 4.4 and
// 100 * 45/2 = 2250; a back end that ignores rtol gives 1.
BOOST_AUTO_TEST_CASE(adaptive_error_falls_with_the_tolerance) {
  for (const std::string which : {"erk", "adams", "bdf"}) {
    auto method = [&](double rtol) {
      return which == "erk" ? erk_adaptive_method("ARKODE_DORMAND_PRINCE_7_4_5", rtol, 1.0)
                            : cvode_method(which, rtol, 1.0);
    };
    const double loose = run(method(1e-5)).max(), tight = run(method(1e-7)).max();
    BOOST_TEST_MESSAGE(which << ": error ratio " << loose / tight);
    BOOST_TEST(loose / tight >= 100.0 * 2.0 / 45.0, which << ": " << loose << " / " << tight);
    BOOST_TEST(loose / tight <= 100.0 * 45.0 / 2.0, which << ": " << loose << " / " << tight);
  }
}
