// The decomposed right-hand side (src/mpi/distributed_rhs.hpp) on 1-4 ranks (ctest label mpi):
// each rank's owned rows of f, gathered in global id order, are bitwise the serial SphRhs's on
// the whole scene, whatever the rank count, at the first call (halo from a guessed lambda cap,
// redone where the scene's lambda reaches it) and at later calls (measured bound, reused or
// rebuilt local scenes). The drop with vapor needs the redo: the test asserts it happened.
#define BOOST_TEST_MODULE mpi_rhs
#include <boost/test/unit_test.hpp>

#include "../scene_fixture.hpp"
#include "mpi/distributed_rhs.hpp"
#include "mpi/partition.hpp"
#include "mpi_fixture.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>

using namespace vdw;

namespace {

// Every rank's rows of a state-shaped vector, gathered on every rank in global id order.
std::vector<double> all_rows(const mpi::DistributedRhs &d, const std::vector<double> &local) {
  const auto &p = d.partition();
  const std::size_t n = p.owner.size(), nb = static_cast<std::size_t>(d.layout().blocks());
  std::vector<int> counts(static_cast<std::size_t>(p.ranks)), disp(counts.size());
  for (std::size_t r = 0; r < counts.size(); ++r)
    counts[r] = static_cast<int>(p.owned[r].size() * nb);
  std::exclusive_scan(counts.begin(), counts.end(), disp.begin(), 0);
  std::vector<double> buf(n * nb), whole(n * nb);
  MPI_Allgatherv(local.data(), static_cast<int>(local.size()), MPI_DOUBLE, buf.data(),
                 counts.data(), disp.data(), MPI_DOUBLE, MPI_COMM_WORLD);
  for (std::size_t r = 0; r < counts.size(); ++r) {
    const auto &ids = p.owned[r];
    for (std::size_t b = 0; b < nb; ++b)
      for (std::size_t k = 0; k < ids.size(); ++k)
        whole[b * n + static_cast<std::size_t>(ids[k])] =
            buf[static_cast<std::size_t>(disp[r]) + b * ids.size() + k];
  }
  return whole;
}

std::vector<double> owned_rows(const mpi::DistributedRhs &d, const std::vector<double> &whole) {
  const auto &ids = d.owned();
  const std::size_t n = d.partition().owner.size(),
                    nb = static_cast<std::size_t>(d.layout().blocks());
  std::vector<double> local(ids.size() * nb);
  for (std::size_t b = 0; b < nb; ++b)
    for (std::size_t k = 0; k < ids.size(); ++k)
      local[b * ids.size() + k] = whole[b * n + static_cast<std::size_t>(ids[k])];
  return local;
}

// f of the serial SphRhs and of the decomposed one, three calls: the initial state, then the
// particles sheared (x moved by up to h0/2 with y) and jittered, so that the halo sets change.
mpi::DistributedRhs::Traffic check_bitwise(test::PerturbedScene s) {
  const std::size_t n = s.init.mass.size();
  const auto size = static_cast<std::size_t>(s.rhs.layout().size());
  const std::span<const double> x(s.init.y.data(), n), y(s.init.y.data() + n, n);
  const std::vector<double> weight(n, 1.0);
  mpi::DistributedRhs d(MPI_COMM_WORLD, s.c.model, s.init.mass,
                        mpi::bisect(s.c.model.box, x, y, weight, world_size()));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double L = s.c.model.box.L, pi = std::acos(-1.0);
  for (int call = 0; call < 3; ++call) {
    if (call > 0)
      for (std::size_t i = 0; i < n; ++i) {
        s.init.y[i] += 0.5 * s.c.model.h0 * std::sin(2.0 * pi * s.init.y[n + i] / L);
        s.init.y[i] += 0.03 * s.c.lattice.spacing * u(rng);
        s.init.y[n + i] += 0.03 * s.c.lattice.spacing * u(rng);
      }
    std::vector<double> serial(size);
    s.rhs.evaluate(0.0, s.init.y.data(), serial.data());
    const auto mine = owned_rows(d, s.init.y);
    std::vector<double> f(mine.size());
    d.evaluate(0.0, mine.data(), f.data());
    const auto whole = all_rows(d, f);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < size; ++i)
      differ += std::memcmp(&whole[i], &serial[i], sizeof(double)) != 0;
    BOOST_TEST(differ == 0u, "call " << call << ": " << differ << " of " << size
                                     << " entries differ on " << world_size() << " ranks");
  }
  // The redundant work is real: with more than one rank some rank holds halo particles.
  long long halo = d.traffic().halo, most = 0;
  MPI_Allreduce(&halo, &most, 1, MPI_LONG_LONG, MPI_MAX, MPI_COMM_WORLD);
  if (world_size() > 1)
    BOOST_TEST(most > 0);
  return d.traffic();
}

} // namespace

// The slabs are long in x so that the bisection cuts them across into pieces a few supports
// wide: the halo (3 supports and a pilot radius) then holds only part of the scene, and a halo
// shallower than that dependency depth changes bits (checked with 1.5 and 2 supports). Their
// ends are 5 apart across the periodic boundary: the first and last ranks interact through it.
BOOST_AUTO_TEST_CASE(every_term_adke_fixed_reference) {
  check_bitwise(test::perturbed_scene(
      {"lattice.nx=96", "lattice.ny=8", "box.L=80", "adke.reference_density=1.2"}));
}

// The paper's ADKE: g the geometric mean of every particle's pilot density (Eq. 24), summed over
// the ranks' owned particles in global id order. The slab is long enough (150) that no rank's
// local scene holds all of it on 2-4 ranks: the local scene's own mean would change bits.
BOOST_AUTO_TEST_CASE(every_term_adke_geometric_mean) {
  check_bitwise(test::perturbed_scene({"lattice.nx=192", "lattice.ny=6", "box.L=160"}));
}

BOOST_AUTO_TEST_CASE(without_adke) {
  check_bitwise(
      test::perturbed_scene({"lattice.nx=96", "lattice.ny=8", "box.L=80", "adke.enabled=false"}));
}

BOOST_AUTO_TEST_CASE(isothermal_fixed_long_range) {
  check_bitwise(
      test::perturbed_scene({"lattice.nx=90", "lattice.ny=8", "box.L=80", "terms.energy=false",
                             "adke.reference_density=1.0", "adke.scale_long_range=false"}));
}

// A drop with vapor: one particle in eight scattered over the whole box, where its pilot density
// is little more than its own term and lambda (so H) is several times that of the liquid; g is
// the paper's geometric mean, which the vapor lowers.
BOOST_AUTO_TEST_CASE(drop_with_vapor) {
  auto s = test::perturbed_scene({"lattice.nx=24", "lattice.ny=24", "box.L=60"});
  const std::size_t n = s.init.mass.size();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, s.c.model.box.L);
  for (std::size_t i = 0; i < n; i += 8)
    s.init.y[i] = u(rng), s.init.y[n + i] = u(rng);
  s.rhs.set_uniform_temperature(s.init.y.data(), s.c.T0);
  std::vector<double> f(s.init.y.size());
  s.rhs.evaluate(0.0, s.init.y.data(), f.data());
  const auto &lambda = s.rhs.fields().lambda;
  const double lmin = *std::min_element(lambda.begin(), lambda.end());
  const double lmax = *std::max_element(lambda.begin(), lambda.end());
  BOOST_TEST_REQUIRE(lmax > 2.0 * lmin); // the scene has the vapor it is meant to have
  // The vapor's lambda exceeds the first call's cap (2 k): that call is redone with a higher one.
  BOOST_TEST_REQUIRE(lmax > 2.0 * s.c.model.adke.k);
  const auto traffic = check_bitwise(std::move(s));
  BOOST_TEST(traffic.redone > 0);
}

// The bisection: every particle owned once, each rank's ids ascending, counts within one of N/P
// (unit weights, distinct coordinates), the same partition from the same positions.
BOOST_AUTO_TEST_CASE(bisection_balances_counts) {
  auto s = test::perturbed_scene({"lattice.nx=23", "lattice.ny=17", "box.L=40"});
  const std::size_t n = s.init.mass.size();
  const std::span<const double> x(s.init.y.data(), n), y(s.init.y.data() + n, n);
  const std::vector<double> weight(n, 1.0);
  for (int ranks = 1; ranks <= 7; ++ranks) {
    const auto p = mpi::bisect(s.c.model.box, x, y, weight, ranks);
    std::vector<int> seen(n, 0);
    std::size_t least = n, most = 0;
    for (int r = 0; r < ranks; ++r) {
      const auto &ids = p.owned[static_cast<std::size_t>(r)];
      BOOST_TEST(std::is_sorted(ids.begin(), ids.end()));
      for (auto i : ids) {
        ++seen[static_cast<std::size_t>(i)];
        BOOST_TEST(p.owner[static_cast<std::size_t>(i)] == r);
      }
      least = std::min(least, ids.size()), most = std::max(most, ids.size());
    }
    BOOST_TEST(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
    // Each cut splits its cell's count in the ratio of its ranks, rounded up on the left: the
    // shares of P ranks differ by at most one particle per level, ceil(log2 P) levels.
    BOOST_TEST(most - least <= static_cast<std::size_t>(std::ceil(std::log2(ranks))));
    const auto again = mpi::bisect(s.c.model.box, x, y, weight, ranks);
    BOOST_TEST(again.owner == p.owner);
  }
}

// The pair weights balance the work where the density is not uniform: a dense lattice (spacing
// 0.5, ~113 partners within H0 = 3) beside one four times as dilute (~28), cut into 2-4 ranks.
// Each weight is checked against a brute-force count. Unit weights give the rank that gets the
// dense side 1.18x its share of the pairs at 2 ranks (5,120 dense particles against 3,072 dense
// and 2,048 dilute: 578k against 404k pairs); the pair-weighted cut is exact to about one
// particle (~113 pairs of a share of >= 245k, 0.05 %): the bound allows ten.
BOOST_AUTO_TEST_CASE(pair_weights_balance_the_pairs) {
  const PeriodicBox box{64.0};
  const double H0 = 3.0;
  std::vector<double> x, y;
  for (double a = 0.25; a < 32.0; a += 0.5)
    for (double b = 0.25; b < 64.0; b += 0.5)
      x.push_back(a), y.push_back(b);
  for (double a = 32.5; a < 64.0; a += 1.0)
    for (double b = 0.5; b < 64.0; b += 1.0)
      x.push_back(a), y.push_back(b);
  const std::size_t n = x.size();
  const auto w = mpi::pair_weights(box, x, y, H0);
  for (std::size_t i = 0; i < n; i += 97) {
    double count = 1.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double dx = box.min_image(x[i] - x[j]), dy = box.min_image(y[i] - y[j]);
      count += j != i && dx * dx + dy * dy < H0 * H0;
    }
    BOOST_TEST(w[i] == count);
  }
  const double total = std::accumulate(w.begin(), w.end(), 0.0);
  const std::vector<double> unit(n, 1.0);
  for (int ranks = 2; ranks <= 4; ++ranks) {
    auto spread = [&](const std::vector<double> &weight) {
      const auto p = mpi::bisect(box, x, y, weight, ranks);
      double most = 0.0;
      for (const auto &ids : p.owned) {
        double pairs = 0.0;
        for (auto i : ids)
          pairs += w[static_cast<std::size_t>(i)];
        most = std::max(most, pairs);
      }
      return most / (total / ranks);
    };
    BOOST_TEST_MESSAGE("ranks " << ranks << ": pairs of the busiest rank / share, pair weights "
                                << spread(w) << ", unit weights " << spread(unit));
    BOOST_TEST(spread(w) < 1.005);
    BOOST_TEST(spread(unit) > 1.1);
  }
}

// A state the physics refuses fails on every rank with the same message, naming the particle by
// its global id: through the engine's own check (fixed reference density) and through the check
// made before the geometric mean's reduction (the paper's mode).
BOOST_AUTO_TEST_CASE(a_fault_is_thrown_on_every_rank) {
  for (const char *mode : {"adke.reference_density=1.2", "adke.reference_density=0"}) {
    auto s = test::perturbed_scene({"lattice.nx=96", "lattice.ny=8", "box.L=80", mode});
    const std::size_t n = s.init.mass.size(), bad = 437;
    const std::span<const double> x(s.init.y.data(), n), y(s.init.y.data() + n, n);
    const std::vector<double> weight(n, 1.0);
    mpi::DistributedRhs d(MPI_COMM_WORLD, s.c.model, s.init.mass,
                          mpi::bisect(s.c.model.box, x, y, weight, world_size()));
    s.init.y[n + bad] = std::numeric_limits<double>::quiet_NaN();
    const auto mine = owned_rows(d, s.init.y);
    std::vector<double> f(mine.size());
    std::string message;
    try {
      d.evaluate(0.0, mine.data(), f.data());
    } catch (const PhysicsFault &e) {
      message = e.what();
    }
    BOOST_TEST(message.find("particle " + std::to_string(bad) + ": position") == 0u,
               mode << ": '" << message << "'");
  }
}
