#define BOOST_TEST_MODULE conservation
#include <boost/test/unit_test.hpp>

#include "neighbor_rows.hpp"
#include "scene_fixture.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace vdw;
using vdw::test::max_row;
using vdw::test::perturbed_scene;
using vdw::test::rhs_of;

namespace {

constexpr double eps = std::numeric_limits<double>::epsilon();

// sum m a (x and y) and sum m (|a_x| + |a_y|), the scale of its rounding.
struct Rate {
  double x = 0, y = 0, scale = 0;
};
Rate momentum_rate(const std::vector<double> &mass, const std::vector<double> &ydot,
                   const StateLayout &layout) {
  const ConstStateView d(ydot.data(), layout);
  Rate r;
  for (Eigen::Index i = 0; i < d.vx.size(); ++i) {
    const double m = mass[static_cast<std::size_t>(i)];
    r.x += m * d.vx[i];
    r.y += m * d.vy[i];
    r.scale += m * (std::abs(d.vx[i]) + std::abs(d.vy[i]));
  }
  return r;
}
// dE/dt = sum m (v . a + du/dt) in r.x, and its scale.
Rate energy_rate(const std::vector<double> &mass, const std::vector<double> &y_,
                 const std::vector<double> &ydot, const StateLayout &layout) {
  const ConstStateView y(y_.data(), layout), d(ydot.data(), layout);
  Rate r;
  for (Eigen::Index i = 0; i < y.x.size(); ++i) {
    const double m = mass[static_cast<std::size_t>(i)];
    const double kin = y.vx[i] * d.vx[i] + y.vy[i] * d.vy[i];
    r.x += m * (kin + d.u[i]);
    r.scale += m * (std::abs(kin) + std::abs(d.u[i]));
  }
  return r;
}

} // namespace

// Every pair force is exactly antisymmetric (same operands from both sides), so the total
// momentum rate is a sum of +-terms that cancel up to the rounding of the row sums.
BOOST_AUTO_TEST_CASE(total_momentum_rate_is_zero_to_roundoff) {
  auto s = perturbed_scene();
  const Rate p = momentum_rate(s.init.mass, rhs_of(s.rhs, s.init.y), s.rhs.layout());
  const double tol = max_row(s.rhs.neighbors()) * eps * p.scale;
  BOOST_TEST_MESSAGE("sum m a = (" << p.x << ", " << p.y << "), scale " << p.scale << ", tol "
                                   << tol);
  BOOST_TEST(std::abs(p.x) < tol);
  BOOST_TEST(std::abs(p.y) < tol);
  BOOST_TEST(p.scale > 1.0); // the forces are not trivially zero
}

// With the Korteweg stress off (its work is not in Eq. 12), the RHS conserves
// E = sum m (v^2/2 + U) exactly: the heating terms return what the forces take.
BOOST_AUTO_TEST_CASE(energy_rate_is_zero_without_korteweg) {
  auto s = perturbed_scene({"terms.korteweg=false"});
  const Rate e = energy_rate(s.init.mass, s.init.y, rhs_of(s.rhs, s.init.y), s.rhs.layout());
  const double tol = max_row(s.rhs.neighbors()) * eps * e.scale;
  BOOST_TEST_MESSAGE("dE/dt = " << e.x << " against scale " << e.scale);
  BOOST_TEST(std::abs(e.x) < tol);
  BOOST_TEST(e.scale > 1.0);
}

// Unequal masses: the later sweeps then gather each partner's mass instead of using one constant
// (rhs.hpp). The pair terms stay antisymmetric (m_i m_j appears symmetrically in sum m_i a_i), so
// momentum (every term on) and energy (Korteweg off) are conserved to the same rounding bound.
// A sweep that used its own mass, or the first particle's, for m_j fails both by far: the masses
// differ by up to 20 %, and the rates' sums are then O(0.1) of their scale. H0 = 3 h0 takes the
// density sweep's general path, 1/H_ij from both H (not a multiple of 1/h_ij): a wrong partner
// there breaks the pair symmetry too.
BOOST_AUTO_TEST_CASE(conservation_holds_with_unequal_masses_and_a_general_long_range) {
  struct Setting {
    const char *override;
    bool energy_conserved;
  };
  for (const Setting set :
       {Setting{"terms.korteweg=true", false}, Setting{"terms.korteweg=false", true},
        Setting{"kernel.H0=9.36", false}}) {
    auto s = perturbed_scene({set.override});
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> mass = s.init.mass;
    for (auto &m : mass)
      m *= 1.0 + 0.2 * u(rng);
    SphRhs rhs(s.c.model, mass);
    const auto ydot = rhs_of(rhs, s.init.y);
    BOOST_TEST(ydot != rhs_of(s.rhs, s.init.y)); // the masses matter
    const double bound = max_row(rhs.neighbors()) * eps;
    const Rate p = momentum_rate(mass, ydot, rhs.layout());
    BOOST_TEST_MESSAGE("unequal masses, " << set.override << ": sum m a = (" << p.x << ", " << p.y
                                          << "), scale " << p.scale);
    BOOST_TEST(std::abs(p.x) < bound * p.scale);
    BOOST_TEST(std::abs(p.y) < bound * p.scale);
    BOOST_TEST(p.scale > 1.0);
    if (set.energy_conserved) {
      const Rate e = energy_rate(mass, s.init.y, ydot, rhs.layout());
      BOOST_TEST_MESSAGE("unequal masses: dE/dt = " << e.x << ", scale " << e.scale);
      BOOST_TEST(std::abs(e.x) < bound * e.scale);
      BOOST_TEST(e.scale > 1.0);
    }
  }
}

// With the Korteweg stress on, Eq. 12 leaves its work out: dE/dt = sum m v . a_K != 0.
// Measured and reported (docs/deviations.md); the test asserts it is the Korteweg power exactly.
BOOST_AUTO_TEST_CASE(energy_rate_with_korteweg_is_the_korteweg_power) {
  auto on = perturbed_scene();
  auto off = perturbed_scene({"terms.korteweg=false"});
  const auto d_on = rhs_of(on.rhs, on.init.y);
  const auto d_off = rhs_of(off.rhs, off.init.y);
  const ConstStateView y(on.init.y.data(), on.rhs.layout());
  const ConstStateView a(d_on.data(), on.rhs.layout()), b(d_off.data(), off.rhs.layout());
  double dE = 0, power = 0, scale = 0;
  for (Eigen::Index i = 0; i < y.x.size(); ++i) {
    const double m = on.init.mass[i];
    dE += m * (y.vx[i] * a.vx[i] + y.vy[i] * a.vy[i] + a.u[i]);
    power += m * (y.vx[i] * (a.vx[i] - b.vx[i]) + y.vy[i] * (a.vy[i] - b.vy[i]));
    scale += m * (std::abs(y.vx[i] * a.vx[i]) + std::abs(y.vy[i] * a.vy[i]) + std::abs(a.u[i]));
  }
  BOOST_TEST_MESSAGE("Korteweg on: dE/dt = " << dE << ", Korteweg power " << power << ", |terms| "
                                             << scale);
  BOOST_TEST(std::abs(power) > 1e3 * max_row(on.rhs.neighbors()) * eps * scale); // really missing
  BOOST_TEST(std::abs(dE - power) < 2 * max_row(on.rhs.neighbors()) * eps * scale);
}

// Shifting every particle by the same vector, through the periodic boundary, changes nothing but
// the rounding of positions (|x| <= L, so eps L ~ 1e-14): the RHS agrees to 1e-9 relative, a
// margin of 1e4 over that rounding amplified by the kernel's slope h |W''|/|W'| ~ 10.
BOOST_AUTO_TEST_CASE(rhs_invariant_under_periodic_shift) {
  auto s = perturbed_scene();
  auto y2 = s.init.y;
  StateView v(y2.data(), s.rhs.layout());
  v.x.array() += 37.3;
  v.y.array() -= 41.9;
  const auto a = rhs_of(s.rhs, s.init.y);
  const auto b = rhs_of(s.rhs, y2);
  double diff = 0, scale = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    diff = std::max(diff, std::abs(a[k] - b[k]));
    scale = std::max(scale, std::abs(a[k]));
  }
  BOOST_TEST(diff < 1e-9 * scale);
}

// A Galilean boost adds a constant to every velocity: accelerations and heating depend only on
// velocity differences, so they are unchanged; dx/dt changes by the boost.
BOOST_AUTO_TEST_CASE(rhs_invariant_under_galilean_boost) {
  auto s = perturbed_scene();
  auto y2 = s.init.y;
  StateView v(y2.data(), s.rhs.layout());
  v.vx.array() += 0.7;
  v.vy.array() -= 0.4;
  const auto a = rhs_of(s.rhs, s.init.y);
  const auto b = rhs_of(s.rhs, y2);
  const ConstStateView da(a.data(), s.rhs.layout()), db(b.data(), s.rhs.layout());
  double scale = std::max(da.vx.cwiseAbs().maxCoeff(), da.u.cwiseAbs().maxCoeff());
  // Velocity differences are rounded at |v| ~ 1: eps relative, amplified by the row sums.
  const double tol = 1e-12 * max_row(s.rhs.neighbors()) * scale;
  BOOST_TEST((da.vx - db.vx).cwiseAbs().maxCoeff() < tol);
  BOOST_TEST((da.vy - db.vy).cwiseAbs().maxCoeff() < tol);
  BOOST_TEST((da.u - db.u).cwiseAbs().maxCoeff() < tol);
  BOOST_TEST(((db.x - da.x).array() - 0.7).abs().maxCoeff() < 4 * eps);
}

// The RHS is a pure function of (t, y): evaluating twice, with another state in between,
// gives bitwise the same derivative.
BOOST_AUTO_TEST_CASE(rhs_is_a_pure_function_of_the_state) {
  auto s = perturbed_scene();
  auto other = s.init.y;
  StateView v(other.data(), s.rhs.layout());
  v.x.array() += 0.05;
  const auto a = rhs_of(s.rhs, s.init.y);
  rhs_of(s.rhs, other);
  const auto b = rhs_of(s.rhs, s.init.y);
  BOOST_TEST((a == b));
}

// A state the RHS cannot take (a NaN position; U = NaN, so T = NaN) is refused with the smallest
// state index among the bad particles, whatever the thread count and wherever the particles fall
// in the per-particle loops' lane blocks or their scalar remainder: with one bad particle, and
// with all but the first three (bad lanes in every block).
BOOST_AUTO_TEST_CASE(a_bad_state_is_named_by_its_smallest_particle_index) {
  auto s = perturbed_scene();
  auto message = [&](const std::vector<double> &y) {
    try {
      rhs_of(s.rhs, y);
    } catch (const PhysicsFault &e) {
      return std::string(e.what());
    }
    return std::string("no fault");
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto one = s.init.y, most = s.init.y, one_x = s.init.y, most_y = s.init.y;
  StateView(one.data(), s.rhs.layout()).u[700] = nan;
  StateView(one_x.data(), s.rhs.layout()).x[700] = nan;
  StateView many(most.data(), s.rhs.layout()), many_y(most_y.data(), s.rhs.layout());
  for (Eigen::Index i = 3; i < many.u.size(); ++i)
    many.u[i] = many_y.y[i] = nan;
#ifdef _OPENMP
  const int saved = omp_get_max_threads();
#endif
  for (int threads : {1, 3}) {
#ifdef _OPENMP
    omp_set_num_threads(threads);
#endif
    BOOST_TEST(message(one).rfind("particle 700: temperature = nan", 0) == 0, message(one));
    BOOST_TEST(message(most).rfind("particle 3: temperature = nan", 0) == 0, message(most));
    BOOST_TEST(message(one_x).rfind("particle 700: position = nan", 0) == 0, message(one_x));
    BOOST_TEST(message(most_y).rfind("particle 3: position = nan", 0) == 0, message(most_y));
  }
#ifdef _OPENMP
  omp_set_num_threads(saved);
#endif
}

// An isothermal scene carries no energy block, every temperature is T0, and at a uniform T0 its
// accelerations are the full model's: the energy equation adds the du/dt block and changes nothing
// else. The full model's T_i = (U_i + alpha rho^H_i)/kB with U_i = kB T0 - alpha rho^H_i (from
// set_uniform_temperature) is T0 up to the rounding of that round trip: two products, two sums and
// a division, |dT|/T0 <= 4 eps (1 + alpha rho^H / (kB T0)). Only p_rep reads T, so each
// acceleration differs by at most that relative error times its pressure pair sum
// P_i = sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) |dW/dr(r_ij, h_ij)|.
BOOST_AUTO_TEST_CASE(isothermal_accelerations_equal_the_full_models_at_uniform_temperature) {
  auto iso = perturbed_scene({"terms.energy=false"});
  BOOST_TEST(iso.rhs.layout().blocks() == 4);
  BOOST_TEST(iso.init.y.size() == 4u * 900u);
  // The full model on the same positions and velocities ([x | y | vx | vy] is the full state's
  // prefix), with U for T0.
  Case full_c = iso.c;
  full_c.model.energy = true;
  SphRhs full(full_c.model, iso.init.mass);
  std::vector<double> y(static_cast<std::size_t>(full.layout().size()), 0.0);
  std::copy(iso.init.y.begin(), iso.init.y.end(), y.begin());
  full.set_uniform_temperature(y.data(), full_c.T0);
  const auto d_iso = rhs_of(iso.rhs, iso.init.y), d_full = rhs_of(full, y);
  for (double T : iso.rhs.fields().T)
    BOOST_TEST_REQUIRE(T == iso.c.T0);
  const auto &f = full.fields();
  const auto &nl = full.neighbors();
  const auto &eos = full_c.model.eos;
  double rho_h_max = 0;
  for (double r : f.rho_long)
    rho_h_max = std::max(rho_h_max, r);
  const double rel = 4.0 * eps * (1.0 + eos.alpha * rho_h_max / (eos.kB * full_c.T0));
  const auto n = static_cast<std::size_t>(full.layout().n);
  double worst = 0; // largest |a_iso - a_full| / (rel P_i)
  for (std::size_t i = 0; i < n; ++i) {
    double P = 0;
    for (auto e = nl.offsets[i]; e < nl.offsets[i + 1]; ++e) {
      const auto j = static_cast<std::size_t>(nl.j[static_cast<std::size_t>(e)]);
      const double h = 0.5 * (f.h[i] + f.h[j]);
      P += full.mass()[j] *
           (f.p_rep[i] / (f.rho[i] * f.rho[i]) + f.p_rep[j] / (f.rho[j] * f.rho[j])) *
           std::abs(LucyKernel::dw_dr(nl.r[static_cast<std::size_t>(e)], h));
    }
    for (std::size_t block : {2u, 3u}) {
      const std::size_t k = block * n + i;
      BOOST_TEST_REQUIRE(d_iso[k] != 0.0);
      worst = std::max(worst, std::abs(d_iso[k] - d_full[k]) / (rel * P));
    }
  }
  BOOST_TEST_MESSAGE("isothermal - full acceleration: " << worst << " of the rounding bound");
  BOOST_TEST(worst <= 1.0);
  // The positions' rates are the velocities in both.
  for (std::size_t k = 0; k < 2 * n; ++k)
    BOOST_TEST_REQUIRE(d_iso[k] == d_full[k]);
}

// Every density holds the particle's own term m_i W(0, h_i) (rho^H: W(0, H_i)) plus the
// non-negative terms of its partners (Lucy's W >= 0), so it is at least that self term; a liquid
// particle (the 30 x 30 lattice at 1.315) has ~50 partners and sits far above it.
BOOST_AUTO_TEST_CASE(densities_hold_their_self_term) {
  auto s = perturbed_scene();
  s.rhs.update_fields(s.init.y.data());
  const auto &f = s.rhs.fields();
  double largest_ratio = 0;
  for (std::size_t i = 0; i < f.rho.size(); ++i) {
    const double m = s.rhs.mass()[i];
    // The sums' rounding: ~100 terms, relative 100 eps at most.
    BOOST_TEST_REQUIRE(f.rho[i] >= m * LucyKernel::w0(f.h[i]) * (1.0 - 100.0 * eps));
    BOOST_TEST_REQUIRE(f.rho_long[i] >= m * LucyKernel::w0(f.H[i]) * (1.0 - 100.0 * eps));
    largest_ratio = std::max(largest_ratio, f.rho[i] / (m * LucyKernel::w0(f.h[i])));
  }
  BOOST_TEST(largest_ratio > 5.0);
}

#ifdef _OPENMP
// Rows of the gather loops and blocks of the neighbor build are summed in the same order whatever
// the number of threads, so the derivative is bitwise the same with 1 and with 3 threads.
BOOST_AUTO_TEST_CASE(rhs_independent_of_thread_count) {
  auto s = perturbed_scene();
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto a = rhs_of(s.rhs, s.init.y);
  omp_set_num_threads(3);
  const auto b = rhs_of(s.rhs, s.init.y);
  omp_set_num_threads(saved);
  BOOST_TEST((a == b));
}
#endif

// kernel.type = "wendland-c2" goes through the same pair loops: momentum and energy are conserved
// exactly as above, and the densities are Eq. 10 with Wendland's kernel, checked against a
// brute-force sum over all pairs (minimum image). Round-off: one row sum of at most N terms of
// size <= W(0) m (N eps relative to rho).
BOOST_AUTO_TEST_CASE(wendland_kernel_conserves_and_sums_its_own_density) {
  auto s = perturbed_scene({"kernel.type=wendland-c2"});
  const auto ydot = rhs_of(s.rhs, s.init.y);
  const ConstStateView y(s.init.y.data(), s.rhs.layout()), d(ydot.data(), s.rhs.layout());
  double px = 0, scale_p = 0;
  for (Eigen::Index i = 0; i < d.vx.size(); ++i) {
    px += s.init.mass[i] * d.vx[i];
    scale_p += s.init.mass[i] * std::abs(d.vx[i]);
  }
  BOOST_TEST(std::abs(px) < max_row(s.rhs.neighbors()) * eps * scale_p);
  BOOST_TEST(scale_p > 1.0);

  const auto &f = s.rhs.fields();
  const auto n = static_cast<std::size_t>(y.x.size());
  const PeriodicBox &box = s.c.model.box;
  double worst = 0.0;
  for (std::size_t i = 0; i < n; i += 37) {
    double rho = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const auto ii = static_cast<Eigen::Index>(i), jj = static_cast<Eigen::Index>(j);
      const double r =
          std::hypot(box.min_image(y.x[ii] - y.x[jj]), box.min_image(y.y[ii] - y.y[jj]));
      rho += s.init.mass[jj] * WendlandC2Kernel::w(r, 0.5 * (f.h[i] + f.h[j]));
    }
    worst = std::max(worst, std::abs(f.rho[i] - rho) / rho);
  }
  BOOST_TEST(worst < static_cast<double>(n) * eps, "worst relative density error " << worst);
  // The kernel matters: Lucy's density of the same state differs by far more than round-off.
  auto lucy = perturbed_scene();
  rhs_of(lucy.rhs, lucy.init.y);
  BOOST_TEST(std::abs(lucy.rhs.fields().rho[0] - f.rho[0]) > 1e-3 * f.rho[0]);
}
