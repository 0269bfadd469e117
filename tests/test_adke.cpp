#define BOOST_TEST_MODULE adke
#include <boost/test/unit_test.hpp>

#include "vdwsph/terms/density.hpp"

#include "scene_fixture.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <span>
#include <vector>

using namespace vdw;

// Eq. 23-24 on given pilot densities: g is the geometric mean and lambda_i = k (rho_i/g)^-eps,
// to round-off (a log, an exp and a pow of O(1) numbers: a few ulps; 1e-14 relative).
BOOST_AUTO_TEST_CASE(bandwidth_factors_follow_eqs_23_24) {
  Model m;
  m.adke.k = 0.9;
  m.adke.epsilon = 0.6;
  const std::vector<double> rho{1.6, 1.2, 0.8, 0.05};
  std::vector<double> lambda(rho.size());
  const double log_g = AdaptiveKernel::bandwidth_factors(m, rho, lambda);
  const double g = std::pow(1.6 * 1.2 * 0.8 * 0.05, 0.25);
  BOOST_TEST(std::exp(log_g) == g, boost::test_tools::tolerance(1e-14));
  for (std::size_t i = 0; i < rho.size(); ++i) {
    const double expected =
        std::min(0.9 * std::pow(rho[i] / g, -0.6), AdaptiveKernel::lambda_cap(m));
    BOOST_TEST(lambda[i] == expected, boost::test_tools::tolerance(1e-14));
  }
  BOOST_TEST(lambda[3] > lambda[0]); // sparse particles get the wider kernels
}

// The bound of docs/deviations.md section 6: in a very sparse vapor lambda H0 would exceed half
// the box; lambda is clipped to L/(2 H0) (slightly below), so every support stays below L/2.
BOOST_AUTO_TEST_CASE(lambda_is_capped_so_supports_stay_below_half_the_box) {
  Model m; // L = 60, h0 = 3.12, H0 = 6.24: cap 30/6.24 = 4.81
  const std::vector<double> rho{1.6, 1.6, 1.6, 1e-6};
  std::vector<double> lambda(rho.size());
  AdaptiveKernel::bandwidth_factors(m, rho, lambda);
  const double cap = AdaptiveKernel::lambda_cap(m);
  BOOST_TEST(cap == 30.0 / 6.24, boost::test_tools::tolerance(1e-11));
  BOOST_TEST(lambda[3] == cap); // Eq. 23 alone would give ~900
  BOOST_TEST(lambda[3] * m.H0 < m.box.max_cutoff());
  // Without the long range the cap follows h0, and a user cap below the box cap wins.
  m.korteweg = m.cohesion = false;
  BOOST_TEST(AdaptiveKernel::lambda_cap(m) == 30.0 / 3.12, boost::test_tools::tolerance(1e-11));
  m.adke.lambda_max = 2.0;
  BOOST_TEST(AdaptiveKernel::lambda_cap(m) == 2.0);
  m.adke.lambda_min = 1.5;
  AdaptiveKernel::bandwidth_factors(m, rho, lambda);
  for (double l : lambda)
    BOOST_TEST_REQUIRE((l >= 1.5 && l <= 2.0));
}

// Without ADKE the RHS does not sum the pilot density a second time: it reports rho, which is
// then the same sum (Eq. 10 with h_ij = h0, in the same row order). It must equal the pilot sum
// that the ADKE run makes: the two differ only where a pair sits at r = h0 to rounding, where the
// kernel is 0 to ~1e-45, so 1e-14 relative (the sums' own rounding is not involved: same terms,
// same order).
BOOST_AUTO_TEST_CASE(pilot_density_without_adke_is_the_pilot_sum) {
  auto with = test::perturbed_scene();
  auto without = test::perturbed_scene({"adke.enabled=false"});
  std::vector<double> ydot(with.init.y.size());
  with.rhs.evaluate(0.0, with.init.y.data(), ydot.data());
  without.rhs.evaluate(0.0, without.init.y.data(), ydot.data());
  const auto &a = with.rhs.fields(), &b = without.rhs.fields();
  BOOST_TEST(a.rho_pilot.size() == b.rho_pilot.size());
  double spread = 0.0;
  for (std::size_t i = 0; i < a.rho_pilot.size(); ++i) {
    BOOST_TEST(b.rho_pilot[i] == a.rho_pilot[i], boost::test_tools::tolerance(1e-14));
    BOOST_TEST(b.rho[i] == b.rho_pilot[i]);
    BOOST_TEST(b.h[i] == without.c.model.h0);
    spread = std::max(spread, std::abs(a.lambda[i] - 1.0));
  }
  BOOST_TEST(spread > 0.05); // the ADKE run did adapt: its pilot density is not its rho
}

// Without ADKE the density sweep takes 1/h_ij, 1/H_ij and the cutoff as constants instead of
// per-pair means (src/engine/density_stage.hpp, density_sums). Those constants must be bitwise the
// per-pair expressions, so rho and rho^H must be bitwise the scalar sums with h_ij = (h_i + h_j)/2
// and H_ij = (H_i + H_j)/2, each row in the list's order (SphRhs::neighbors: partners in state
// order), here with H0 = 1.5 h0, where 1/H_ij is not a multiple of 1/h_ij and is computed on its
// own. Any other constant (1.0/h0 rounded otherwise, a cutoff that drops a pair) changes some bits.
BOOST_AUTO_TEST_CASE(constant_smoothing_lengths_give_the_per_pair_sums_bitwise) {
  auto s = test::perturbed_scene({"adke.enabled=false", "kernel.H0=4.68"});
  std::vector<double> ydot(s.init.y.size());
  s.rhs.evaluate(0.0, s.init.y.data(), ydot.data());
  const auto &f = s.rhs.fields();
  const auto &pairs = s.rhs.neighbors();
  std::size_t mismatches = 0, short_pairs = 0;
  for (std::size_t i = 0; i + 1 < pairs.offsets.size(); ++i) {
    double rho = 0.0, rho_long = 0.0;
    for (auto k = pairs.offsets[i]; k < pairs.offsets[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const auto j = static_cast<std::size_t>(pairs.j[uk]);
      const double r = pairs.r[uk], m_j = s.init.mass[j];
      const double inv_h = 2.0 / (f.h[i] + f.h[j]), inv_H = 2.0 / (f.H[i] + f.H[j]);
      if (r * inv_h < 1.0) {
        rho += DensitySum::term<LucyKernel>(m_j, r, inv_h);
        ++short_pairs;
      }
      if (r * inv_H < 1.0)
        rho_long += DensitySum::term<LucyKernel>(m_j, r, inv_H);
    }
    mismatches += rho != f.rho[i] || rho_long != f.rho_long[i];
  }
  BOOST_TEST(mismatches == 0u);
  BOOST_TEST(short_pairs < pairs.j.size()); // H > h: some listed pairs are long-range only
}

// A fixed reference density replaces Eq. 24's geometric mean: lambda_i = k (rho_i/rho_ref)^-eps,
// whatever the other particles (to the same few ulps as above: 1e-14 relative).
BOOST_AUTO_TEST_CASE(a_fixed_reference_density_replaces_the_geometric_mean) {
  Model m;
  m.adke.reference_density = 0.7;
  const std::vector<double> rho{1.6, 1.2, 0.8, 0.05};
  std::vector<double> lambda(rho.size()), lambda_alone(1);
  BOOST_TEST(AdaptiveKernel::bandwidth_factors(m, rho, lambda) == std::log(0.7));
  for (std::size_t i = 0; i < rho.size(); ++i) {
    const double expected =
        std::min(0.9 * std::pow(rho[i] / 0.7, -0.6), AdaptiveKernel::lambda_cap(m));
    BOOST_TEST(lambda[i] == expected, boost::test_tools::tolerance(1e-14));
    // With a fixed reference the vapor fraction does not matter: the same particle alone gets the
    // same factor.
    AdaptiveKernel::bandwidth_factors(m, std::span<const double>(&rho[i], 1), lambda_alone);
    BOOST_TEST(lambda_alone[0] == lambda[i]);
  }
}

// With a fixed long range only h0 is scaled, so the box cap follows h0 even with cohesion on.
BOOST_AUTO_TEST_CASE(a_fixed_long_range_caps_lambda_by_h0) {
  Model m; // L = 60, h0 = 3.12
  m.adke.scale_long_range = false;
  BOOST_TEST(AdaptiveKernel::lambda_cap(m) == 30.0 / 3.12, boost::test_tools::tolerance(1e-11));
}

namespace {

// A liquid square with a sparse vapor: 150 of the 900 particles moved to random places outside
// the square, so that the pilot densities, lambda and h span both phases (and the cap is hit).
test::PerturbedScene two_phase_scene(std::vector<std::string> overrides) {
  auto s = test::perturbed_scene(std::move(overrides));
  StateView v(s.init.y.data(), s.rhs.layout());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, s.c.model.box.L);
  const double lo = 0.5 * (s.c.model.box.L - 23.4) - 2.0, hi = lo + 27.4;
  for (Eigen::Index i = 0; i < v.x.size(); i += 6) {
    double x, y;
    do {
      x = u(rng), y = u(rng);
    } while (x > lo && x < hi && y > lo && y < hi);
    v.x[i] = x, v.y[i] = y;
  }
  return s;
}

// |x_i - x_j| by the minimum image: the plain all-pairs sums' distance.
double pair_distance(const Model &model, const ConstStateView &v, std::size_t i, std::size_t j) {
  const auto a = static_cast<Eigen::Index>(i), b = static_cast<Eigen::Index>(j);
  return std::hypot(model.box.min_image(v.x[a] - v.x[b]), model.box.min_image(v.y[a] - v.y[b]));
}

} // namespace

// The RHS's pilot sum, lambda, h, H, rho and rho^H against plain sums over all pairs (minimum
// image), in a two-phase scene with a pilot length of its own, a fixed reference and a fixed
// long range. Sums of ~100 positive terms in another order: 1e-13 relative.
BOOST_AUTO_TEST_CASE(pilot_length_reference_and_fixed_long_range_match_plain_sums) {
  auto s =
      two_phase_scene({"kernel.type=wendland-c2", "adke.pilot_h=5.0", "adke.reference_density=0.9",
                       "adke.scale_long_range=false", "adke.lambda_max=2.5"});
  std::vector<double> ydot(s.init.y.size());
  s.rhs.evaluate(0.0, s.init.y.data(), ydot.data());
  const auto &f = s.rhs.fields();
  const auto &model = s.c.model;
  const ConstStateView v(s.init.y.data(), s.rhs.layout());
  const auto n = static_cast<std::size_t>(v.x.size());
  auto r_of = [&](std::size_t i, std::size_t j) { return pair_distance(model, v, i, j); };
  auto W = [](double r, double h) { return WendlandC2Kernel::w(r, h); };
  std::vector<double> lambda(n);
  std::size_t capped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double pilot = 0.0;
    for (std::size_t j = 0; j < n; ++j)
      pilot += s.init.mass[j] * W(r_of(i, j), 5.0);
    BOOST_TEST(f.rho_pilot[i] == pilot, boost::test_tools::tolerance(1e-13));
    lambda[i] = std::min(0.9 * std::pow(pilot / 0.9, -0.6), 2.5);
    capped += lambda[i] == 2.5;
    BOOST_TEST(f.lambda[i] == lambda[i], boost::test_tools::tolerance(1e-13));
    BOOST_TEST(f.h[i] == lambda[i] * model.h0, boost::test_tools::tolerance(1e-13));
    BOOST_TEST(f.H[i] == model.H0);
  }
  for (std::size_t i = 0; i < n; ++i) {
    double rho = 0.0, rho_long = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      rho += s.init.mass[j] * W(r_of(i, j), 0.5 * model.h0 * (lambda[i] + lambda[j]));
      rho_long += s.init.mass[j] * W(r_of(i, j), model.H0);
    }
    BOOST_TEST(f.rho[i] == rho, boost::test_tools::tolerance(1e-13));
    BOOST_TEST(f.rho_long[i] == rho_long, boost::test_tools::tolerance(1e-13));
  }
  BOOST_TEST(capped >
             10u); // the vapor hits the cap: h = 2.5 h0 > H0 would pair (docs/deviations.md)
  BOOST_TEST(*std::min_element(lambda.begin(), lambda.end()) < 1.0); // and the liquid shrinks
}

// The same with the paper's settings (Lucy's kernel, pilot h0, Eq. 24's geometric mean over all
// particles, H_i = lambda_i H0) and a cap that the vapor reaches (adke.lambda_max = 2.5; the box
// cap L / (2 H0) = 4.8 is not reached): pilot, g, lambda, h, H, rho and rho^H with h_ij and H_ij
// varying across the interface, against plain sums over all pairs. Sums of ~100 positive terms in
// another order, and a mean of 900 logarithms: 1e-13 relative.
BOOST_AUTO_TEST_CASE(default_settings_match_plain_sums_across_the_interface) {
  auto s = two_phase_scene({"adke.lambda_max=2.5"});
  std::vector<double> ydot(s.init.y.size());
  s.rhs.evaluate(0.0, s.init.y.data(), ydot.data());
  const auto &f = s.rhs.fields();
  const auto &model = s.c.model;
  BOOST_TEST_REQUIRE(model.adke.reference_density == 0.0);
  BOOST_TEST_REQUIRE(model.long_range_adapts());
  const ConstStateView v(s.init.y.data(), s.rhs.layout());
  const auto n = static_cast<std::size_t>(v.x.size());
  auto r_of = [&](std::size_t i, std::size_t j) { return pair_distance(model, v, i, j); };
  auto W = [](double r, double h) { return LucyKernel::w(r, h); };
  std::vector<double> pilot(n, 0.0), lambda(n);
  double log_g = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j)
      pilot[i] += s.init.mass[j] * W(r_of(i, j), model.h0);
    BOOST_TEST(f.rho_pilot[i] == pilot[i], boost::test_tools::tolerance(1e-13));
    log_g += std::log(pilot[i]) / static_cast<double>(n);
  }
  BOOST_TEST(f.log_geometric_mean == log_g, boost::test_tools::tolerance(1e-13));
  std::size_t capped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    lambda[i] = std::min(0.9 * std::pow(pilot[i] / std::exp(log_g), -0.6), 2.5);
    capped += lambda[i] == 2.5;
    BOOST_TEST(f.lambda[i] == lambda[i], boost::test_tools::tolerance(1e-13));
    BOOST_TEST(f.h[i] == lambda[i] * model.h0, boost::test_tools::tolerance(1e-13));
    BOOST_TEST(f.H[i] == lambda[i] * model.H0, boost::test_tools::tolerance(1e-13));
  }
  double h_min = 1e300, h_max = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double rho = 0.0, rho_long = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double r = r_of(i, j);
      rho += s.init.mass[j] * W(r, 0.5 * model.h0 * (lambda[i] + lambda[j]));
      rho_long += s.init.mass[j] * W(r, 0.5 * model.H0 * (lambda[i] + lambda[j]));
    }
    BOOST_TEST(f.rho[i] == rho, boost::test_tools::tolerance(1e-13));
    BOOST_TEST(f.rho_long[i] == rho_long, boost::test_tools::tolerance(1e-13));
    h_min = std::min(h_min, f.h[i]), h_max = std::max(h_max, f.h[i]);
  }
  BOOST_TEST(capped > 10u);        // the vapor reaches the cap
  BOOST_TEST(h_max > 2.0 * h_min); // h_ij varies by more than a factor 2 across the interface
}

// The gradient sweep's sums with per-pair smoothing lengths across the interface (paper Eq. 14
// and the Korteweg operators, gradient.hpp, laplacian.hpp), against plain sums over all pairs in
// the two-phase scene with the paper's settings and the cap reached:
//   grad v, grad T: V_ij = m_j / rho_ij, rho_ij = (rho_i + rho_j)/2, W'(r, h_ij)
//   grad rho^H, lap rho^H: V_j = m_j / rho^H_j, W'(r, H_ij)
// with h, H, rho, rho^H and T taken from the fields (checked above). Each field is a sum of ~100
// to 400 terms of both signs in another order, each term a few ulp from the RHS's (which computes
// W' from 1/h_ij): the tolerance is 1e-13 of the sum of the terms' magnitudes.
BOOST_AUTO_TEST_CASE(gradients_with_pair_smoothing_lengths_match_plain_sums) {
  auto s = two_phase_scene({"adke.lambda_max=2.5"});
  std::vector<double> ydot(s.init.y.size());
  s.rhs.evaluate(0.0, s.init.y.data(), ydot.data());
  const auto &f = s.rhs.fields();
  const auto &model = s.c.model;
  const ConstStateView v(s.init.y.data(), s.rhs.layout());
  const auto n = static_cast<std::size_t>(v.x.size());
  auto at = [](const auto &vec, std::size_t i) { return vec[static_cast<Eigen::Index>(i)]; };
  std::size_t checked = 0;
  double h_ratio = 0; // largest h_i / h_j over the pairs with a term
  for (std::size_t i = 0; i < n; ++i) {
    // sums and the sums of their terms' magnitudes: vxx vxy vyx vyy Tx Ty rx ry lap
    std::array<double, 9> sum{}, mag{};
    auto add = [&](std::size_t k, double t) { sum[k] += t, mag[k] += std::abs(t); };
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i)
        continue;
      const double dx = model.box.min_image(at(v.x, i) - at(v.x, j));
      const double dy = model.box.min_image(at(v.y, i) - at(v.y, j));
      const double r = std::hypot(dx, dy);
      const double w = LucyKernel::dw_dr_over_r(r, 0.5 * (f.h[i] + f.h[j]));
      if (w != 0.0) {
        h_ratio = std::max(h_ratio, f.h[i] / f.h[j]);
        const double V = s.init.mass[j] / (0.5 * (f.rho[i] + f.rho[j]));
        const double dvx = at(v.vx, j) - at(v.vx, i), dvy = at(v.vy, j) - at(v.vy, i);
        const double dT = f.T[j] - f.T[i];
        add(0, V * dvx * w * dx), add(1, V * dvx * w * dy);
        add(2, V * dvy * w * dx), add(3, V * dvy * w * dy);
        add(4, V * dT * w * dx), add(5, V * dT * w * dy);
      }
      const double wH = LucyKernel::dw_dr_over_r(r, 0.5 * (f.H[i] + f.H[j]));
      if (wH != 0.0) {
        const double VH = s.init.mass[j] / f.rho_long[j], drho = f.rho_long[j] - f.rho_long[i];
        add(6, VH * drho * wH * dx), add(7, VH * drho * wH * dy);
        add(8, -2.0 * VH * drho * wH);
      }
    }
    const std::array<double, 9> got{f.dvx_dx[i],  f.dvx_dy[i],  f.dvy_dx[i],
                                    f.dvy_dy[i],  f.dT_dx[i],   f.dT_dy[i],
                                    f.drho_dx[i], f.drho_dy[i], f.lap_rho[i]};
    for (std::size_t k = 0; k < 9; ++k) {
      BOOST_TEST_REQUIRE(std::abs(got[k] - sum[k]) <= 1e-13 * mag[k] + 1e-300,
                         "particle " << i << " field " << k << ": " << got[k] << " vs " << sum[k]);
      ++checked;
    }
  }
  BOOST_TEST(checked == 9 * n);
  BOOST_TEST(h_ratio > 2.0); // pairs whose two smoothing lengths differ by more than a factor 2
}
