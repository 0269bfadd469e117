// The worked example of docs/engine.md ("Adding a term"): Monaghan's artificial viscosity
// (terms/artificial_viscosity.hpp), added as one term of the force stage's list. It conserves
// momentum and energy to round-off, turns kinetic energy into heat where the flow converges, and
// with alpha = beta = 0 leaves every other term's bits as they are.
#define BOOST_TEST_MODULE artificial_viscosity
#include <boost/test/unit_test.hpp>

#include "neighbor_rows.hpp"
#include "scene_fixture.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace vdw;
using vdw::test::max_row;
using vdw::test::perturbed_scene;
using vdw::test::rhs_of;

namespace {

constexpr double eps = std::numeric_limits<double>::epsilon();

const std::vector<std::string> on{"terms.artificial_viscosity=true"};

} // namespace

BOOST_AUTO_TEST_CASE(off_by_default) {
  BOOST_TEST(!vdw::test::default_case().model.artificial_viscosity.enabled);
}

// With alpha = beta = 0 the term adds Pi = 0 to every pair: x - 0 = x, so ydot is bitwise that of
// the model without it, though the sweeps then run the list with the optional term (its record
// layout of four quads, the general rather than the all-terms-on compilation).
BOOST_AUTO_TEST_CASE(zero_coefficients_leave_every_other_bit) {
  auto off = perturbed_scene();
  auto zero =
      perturbed_scene({on[0], "artificial_viscosity.alpha=0", "artificial_viscosity.beta=0"});
  BOOST_TEST(rhs_of(zero.rhs, zero.init.y) == rhs_of(off.rhs, off.init.y));
}

// Pi_ij is symmetric and grad_i W_ij antisymmetric: sum m a = 0 up to the rounding of the row sums;
// with the Korteweg stress off (whose work Eq. 12 omits) E = sum m (v^2/2 + U) is conserved to the
// same bound, the heating returning what the force takes.
BOOST_AUTO_TEST_CASE(momentum_and_energy_are_conserved_to_roundoff) {
  for (const char *korteweg : {"terms.korteweg=true", "terms.korteweg=false"}) {
    auto s = perturbed_scene({on[0], korteweg});
    auto plain = perturbed_scene({korteweg});
    const auto d = rhs_of(s.rhs, s.init.y);
    BOOST_TEST(d != rhs_of(plain.rhs, plain.init.y)); // the term acts
    const ConstStateView y(s.init.y.data(), s.rhs.layout()), a(d.data(), s.rhs.layout());
    double px = 0, py = 0, p_scale = 0, dE = 0, e_scale = 0;
    for (Eigen::Index i = 0; i < a.vx.size(); ++i) {
      const double m = s.init.mass[static_cast<std::size_t>(i)];
      px += m * a.vx[i], py += m * a.vy[i];
      p_scale += m * (std::abs(a.vx[i]) + std::abs(a.vy[i]));
      const double kin = y.vx[i] * a.vx[i] + y.vy[i] * a.vy[i];
      dE += m * (kin + a.u[i]);
      e_scale += m * (std::abs(kin) + std::abs(a.u[i]));
    }
    const double bound = max_row(s.rhs.neighbors()) * eps;
    BOOST_TEST_MESSAGE(korteweg << ": sum m a = (" << px << ", " << py << "), scale " << p_scale
                                << "; dE/dt = " << dE << ", scale " << e_scale);
    BOOST_TEST(std::abs(px) < bound * p_scale);
    BOOST_TEST(std::abs(py) < bound * p_scale);
    BOOST_TEST(p_scale > 1.0);
    if (std::string(korteweg) == "terms.korteweg=false")
      BOOST_TEST(std::abs(dE) < bound * e_scale);
  }
}

// A uniformly converging flow, v = -s (x - x_c), every pair approaching except across the periodic
// edges: the term's power sum m v . (a_on - a_off) is negative (it removes kinetic energy), its
// heating sum m (du_on - du_off) is positive and the two cancel to round-off. Its coefficients
// scale it: doubling alpha and beta doubles both (Pi is linear in them).
BOOST_AUTO_TEST_CASE(it_dissipates_the_kinetic_energy_of_a_converging_flow) {
  struct Balance {
    double power = 0, heating = 0, scale = 0, max_row = 0;
  };
  auto balance = [](const std::vector<std::string> &av) {
    std::vector<std::string> with = av;
    with.push_back(on[0]);
    auto s = perturbed_scene(with, 0.0);
    auto plain = perturbed_scene({}, 0.0);
    const double L = s.c.model.box.L;
    for (auto *scene : {&s, &plain}) {
      StateView v(scene->init.y.data(), scene->rhs.layout());
      for (Eigen::Index i = 0; i < v.x.size(); ++i) {
        v.vx[i] = -0.05 * (v.x[i] - 0.5 * L);
        v.vy[i] = -0.05 * (v.y[i] - 0.5 * L);
      }
    }
    const auto a = rhs_of(s.rhs, s.init.y), b = rhs_of(plain.rhs, plain.init.y);
    const ConstStateView y(s.init.y.data(), s.rhs.layout());
    const ConstStateView da(a.data(), s.rhs.layout()), db(b.data(), s.rhs.layout());
    Balance r;
    r.max_row = max_row(s.rhs.neighbors());
    for (Eigen::Index i = 0; i < y.vx.size(); ++i) {
      const double m = s.init.mass[static_cast<std::size_t>(i)];
      const double p = m * (y.vx[i] * (da.vx[i] - db.vx[i]) + y.vy[i] * (da.vy[i] - db.vy[i]));
      const double q = m * (da.u[i] - db.u[i]);
      r.power += p, r.heating += q;
      r.scale += std::abs(m * (y.vx[i] * da.vx[i] + y.vy[i] * da.vy[i])) + std::abs(m * da.u[i]);
    }
    return r;
  };
  const Balance one = balance({}),
                two = balance({"artificial_viscosity.alpha=2", "artificial_viscosity.beta=4"});
  BOOST_TEST_MESSAGE("power " << one.power << ", heating " << one.heating << ", scale "
                              << one.scale);
  // The differences of two rates carry the rounding of both: twice the conservation bound.
  const double bound = 2.0 * one.max_row * eps * one.scale;
  BOOST_TEST(one.power < -1e3 * bound); // far from round-off
  BOOST_TEST(std::abs(one.power + one.heating) < bound);
  // Pi doubles exactly with both coefficients (a factor 2 is exact in every product): the power
  // doubles up to the rounding of the three rates' sums with the other terms.
  BOOST_TEST(std::abs(two.power - 2.0 * one.power) < 3.0 * bound);
}

BOOST_AUTO_TEST_CASE(a_negative_coefficient_is_refused_with_its_key) {
  for (const char *bad : {"artificial_viscosity.alpha=-1", "artificial_viscosity.beta=-0.5"}) {
    std::string message;
    try {
      vdw::test::default_case({bad});
    } catch (const CaseError &e) {
      message = e.what();
    }
    BOOST_TEST_MESSAGE(bad << ": " << message);
    BOOST_TEST(message.find(std::string(bad).substr(0, std::string(bad).find('='))) !=
               std::string::npos);
    BOOST_TEST(message.find("must be >= 0") != std::string::npos);
  }
}
