// Heat conduction, the two forms of include/vdwsph/terms/heat_conduction.hpp, on scenes built
// from plain sums (density Eq. 10 with h_ij, the Eq. 14 temperature gradient) over a brute-force
// neighbor list with Wendland's kernel:
//
//   flux form (Eq. 12 as printed)  dU_i/dt = -sum_j m_j (q_i/rho_i^2 + q_j/rho_j^2) . grad_i W_ij
//   pairwise form                  dU_i/dt =  sum_j 2 kappa m_j (T_i - T_j) w_ij / (rho_i rho_j)
//
// The two-phase scene is the geometry in which the cold drop of the resolution study fails
// (docs/deviations.md, "Heat conduction"): a vapor particle of density ~0.03 at the edge of a
// liquid of density ~1.3, its support (h = 6.24) reaching only the liquid's first rows, with the
// vapor's temperature rising away from the liquid.
#define BOOST_TEST_MODULE conduction
#include <boost/test/unit_test.hpp>

#include "vdwsph/box.hpp"
#include "vdwsph/kernel.hpp"
#include "vdwsph/neighbors.hpp"
#include "vdwsph/pair_loop.hpp"
#include "vdwsph/terms/gradient.hpp"
#include "vdwsph/terms/heat_conduction.hpp"
#include "vdwsph/terms/laplacian.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace {

using vdw::Pair;
using Kernel = vdw::WendlandC2Kernel;

constexpr double kappa = 5.0; // the paper's
constexpr double mass = 0.45; // the resolution study's N = 1600 level

struct Scene {
  vdw::PeriodicBox box;
  std::vector<double> x, y, h, T;
  std::vector<double> rho, qx, qy; // q/rho^2
  std::vector<double> du_flux, du_pairwise;
  vdw::NeighborList list;

  double h_ij(const Pair &p) const { return 0.5 * (h[p.i] + h[p.j]); }

  // Densities, temperature gradients, and both conduction rates.
  void evaluate() {
    const auto n = x.size();
    vdw::build_neighbor_list_brute_force(box, x, y, h, list);
    rho.assign(n, 0.0);
    vdw::gather_pairs<double>(
        list, [&](double &acc, const Pair &p) { acc += mass * Kernel::w(p.r, h_ij(p)); },
        [&](std::size_t i, double acc) { rho[i] = acc; });
    qx.assign(n, 0.0);
    qy.assign(n, 0.0);
    vdw::gather_pairs<vdw::ScalarGradient>(
        list,
        [&](vdw::ScalarGradient &acc, const Pair &p) {
          acc.add(p.grad_w<Kernel>(h_ij(p)), mass / (0.5 * (rho[p.i] + rho[p.j])), T[p.j] - T[p.i]);
        },
        [&](std::size_t i, const vdw::ScalarGradient &g) {
          qx[i] = -kappa * g.x / (rho[i] * rho[i]);
          qy[i] = -kappa * g.y / (rho[i] * rho[i]);
        });
    du_flux.assign(n, 0.0);
    du_pairwise.assign(n, 0.0);
    vdw::gather_pairs<vdw::HeatConduction>(
        list,
        [&](vdw::HeatConduction &acc, const Pair &p) {
          acc.add(p.grad_w<Kernel>(h_ij(p)), mass, qx[p.i], qy[p.i], qx[p.j], qy[p.j]);
        },
        [&](std::size_t i, const vdw::HeatConduction &acc) { du_flux[i] = acc.du; });
    vdw::gather_pairs<vdw::HeatConduction>(
        list,
        [&](vdw::HeatConduction &acc, const Pair &p) {
          acc.add_pairwise(Kernel::dw_dr_over_r(p.r, h_ij(p)), mass, T[p.i], T[p.j], 1.0 / rho[p.i],
                           1.0 / rho[p.j], 2.0 * kappa);
        },
        [&](std::size_t i, const vdw::HeatConduction &acc) { du_pairwise[i] = acc.du; });
  }
};

// A liquid slab (spacing 0.585, h = 3.2 as at the drop's surface, T = 0.3) and a sparse vapor
// (columns 4 apart, h = 6.24) beside it at T = 0.3 + slope (x - x_probe). The probe is the vapor
// particle at the middle of the first column, 3.4 from the slab, set to T = 0.25: colder than
// every particle it interacts with. Returns the probe's index.
std::size_t slab_and_vapor(Scene &s, double slope) {
  const double dxl = 0.585;
  const int rows = 72, liquid_columns = 30, vapor_columns = 5, vapor_rows = 10;
  s.box.L = rows * dxl;
  const double gap = 3.4, vapor_spacing = 4.0, x_slab = 0.5 * s.box.L;
  auto add = [&](double px, double py, double ph, double pT) {
    s.x.push_back(s.box.wrap(px));
    s.y.push_back(s.box.wrap(py));
    s.h.push_back(ph);
    s.T.push_back(pT);
  };
  for (int c = 0; c < liquid_columns; ++c)
    for (int r = 0; r < rows; ++r)
      add(x_slab - c * dxl, r * dxl, 3.2, 0.3);
  const double dy_v = s.box.L / vapor_rows;
  std::size_t probe = 0;
  for (int c = 0; c < vapor_columns; ++c)
    for (int r = 0; r < vapor_rows; ++r) {
      if (c == 0 && r == vapor_rows / 2)
        probe = s.x.size();
      add(x_slab + gap + c * vapor_spacing, (r + 0.5) * dy_v, 6.24,
          0.3 + slope * c * vapor_spacing);
    }
  s.T[probe] = 0.25;
  return probe;
}

// The coldest temperature among the particles the probe interacts with (r < h_ij), itself excluded.
double coldest_partner(const Scene &s, std::size_t i) {
  double t_min = std::numeric_limits<double>::infinity();
  for (auto k = s.list.offsets[i]; k < s.list.offsets[i + 1]; ++k) {
    const auto j = static_cast<std::size_t>(s.list.j[static_cast<std::size_t>(k)]);
    if (j != i)
      t_min = std::min(t_min, s.T[j]);
  }
  return t_min;
}

} // namespace

// The pairwise form is (kappa/rho_i) times the project's Laplacian (laplacian.hpp, tested to
// converge to lap f in test_operators.cpp) with V_j = m_j/rho_j: the same number for every particle
// up to the reassociation of one product, i.e. to a few ulps of the sum of |terms|.
BOOST_AUTO_TEST_CASE(pairwise_form_is_kappa_over_rho_times_the_laplacian) {
  Scene s;
  slab_and_vapor(s, 0.2);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.2, 2.0);
  for (auto &t : s.T)
    t = u(rng);
  s.evaluate();
  std::vector<double> lap(s.x.size(), 0.0), scale(s.x.size(), 0.0);
  vdw::gather_pairs<vdw::LaplacianSum>(
      s.list,
      [&](vdw::LaplacianSum &acc, const Pair &p) {
        acc.add(Kernel::dw_dr_over_r(p.r, s.h_ij(p)), mass / s.rho[p.j], s.T[p.j] - s.T[p.i]);
      },
      [&](std::size_t i, const vdw::LaplacianSum &acc) { lap[i] = acc.lap; });
  vdw::gather_pairs<double>(
      s.list,
      [&](double &acc, const Pair &p) {
        acc += std::abs(mass / s.rho[p.j] * (s.T[p.j] - s.T[p.i]) *
                        Kernel::dw_dr_over_r(p.r, s.h_ij(p)));
      },
      [&](std::size_t i, double acc) { scale[i] = 2.0 * kappa / s.rho[i] * acc; });
  const double eps = std::numeric_limits<double>::epsilon();
  for (std::size_t i = 0; i < s.x.size(); ++i)
    BOOST_TEST(std::abs(s.du_pairwise[i] - kappa / s.rho[i] * lap[i]) <= 8.0 * eps * scale[i]);
}

// Both forms conserve sum m U (pairwise antisymmetric); only the pairwise one produces entropy,
// sum m (dU/dt)/T >= 0, and it does for any temperatures and densities because each pair moves heat
// from the hotter particle to the colder. Random temperatures on the two-phase scene.
BOOST_AUTO_TEST_CASE(pairwise_form_conserves_energy_and_produces_entropy) {
  Scene s;
  slab_and_vapor(s, 0.2);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.2, 2.0);
  for (auto &t : s.T)
    t = u(rng);
  s.evaluate();
  double e_flux = 0.0, e_pair = 0.0, abs_flux = 0.0, abs_pair = 0.0, entropy = 0.0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    e_flux += mass * s.du_flux[i];
    e_pair += mass * s.du_pairwise[i];
    abs_flux += std::abs(mass * s.du_flux[i]);
    abs_pair += std::abs(mass * s.du_pairwise[i]);
    entropy += mass * s.du_pairwise[i] / s.T[i];
  }
  // Round-off of a sum of N terms, each itself a sum of row terms: N eps against the sum of |m dU|.
  const double tol = static_cast<double>(s.x.size()) * std::numeric_limits<double>::epsilon();
  BOOST_TEST(std::abs(e_flux) <= tol * abs_flux);
  BOOST_TEST(std::abs(e_pair) <= tol * abs_pair);
  BOOST_TEST(entropy > 0.0);
  // The hottest particle cools and the coldest warms, whatever their neighbours' densities.
  const auto hot = std::max_element(s.T.begin(), s.T.end()) - s.T.begin();
  const auto cold = std::min_element(s.T.begin(), s.T.end()) - s.T.begin();
  BOOST_TEST(s.du_pairwise[static_cast<std::size_t>(hot)] < 0.0);
  BOOST_TEST(s.du_pairwise[static_cast<std::size_t>(cold)] > 0.0);
}

// The flux form of Eq. 12 cools a vapor particle that is colder than every particle it interacts
// with: its own term -(q_i/rho_i^2) . sum_j m_j grad_i W_ij couples its temperature gradient (set
// by the vapor, whose volumes m/rho_ij are ~20 times the liquid's) to the liquid's density gradient
// and divides by rho_i^2 ~ 1e-3. The pairwise form heats the probe, as every particle colder than
// all its partners.
BOOST_AUTO_TEST_CASE(printed_eq12_cools_a_vapor_particle_colder_than_its_neighbours) {
  for (const double slope : {0.1, 0.2}) {
    Scene s;
    const auto probe = slab_and_vapor(s, slope);
    s.evaluate();
    BOOST_TEST_MESSAGE("slope " << slope << ": rho_probe " << s.rho[probe] << ", T " << s.T[probe]
                                << ", coldest partner " << coldest_partner(s, probe)
                                << ", dU/dt flux " << s.du_flux[probe] << ", pairwise "
                                << s.du_pairwise[probe]);
    BOOST_TEST(s.rho[probe] < 0.05); // a vapor particle
    BOOST_TEST(s.T[probe] < coldest_partner(s, probe));
    BOOST_TEST(s.du_flux[probe] < 0.0);
    BOOST_TEST(s.du_pairwise[probe] > 0.0);
  }
}
