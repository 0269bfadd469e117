#define BOOST_TEST_MODULE adke
#include <boost/test/unit_test.hpp>

#include "vdwsph/terms/density.hpp"

#include "scene_fixture.hpp"

#include <algorithm>
#include <cmath>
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
    const double expected = std::min(0.9 * std::pow(rho[i] / g, -0.6), AdaptiveKernel::lambda_cap(m));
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
  BOOST_TEST(lambda[3] == cap);      // Eq. 23 alone would give ~900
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
// per-pair means (src/rhs.cpp, density_sums_with). Those constants must be bitwise the per-pair
// expressions, so rho and rho^H must be bitwise the scalar sums with h_ij = (h_i + h_j)/2 and
// H_ij = (H_i + H_j)/2, each row in the list's order (SphRhs::neighbors: partners in state order),
// here with H0 = 1.5 h0, where 1/H_ij is not a multiple of 1/h_ij and is computed on its own. Any
// other constant (1.0/h0 rounded otherwise, a cutoff that drops a pair) changes some bits.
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
