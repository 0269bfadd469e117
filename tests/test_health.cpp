#define BOOST_TEST_MODULE health
#include <boost/test/unit_test.hpp>

#include "scene_fixture.hpp"
#include "vdwsph/health.hpp"
#include "vdwsph/io/h5part.hpp"
#include "vdwsph/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <unistd.h>

using namespace vdw;
namespace fs = std::filesystem;

namespace {

// Four particles on a 2x2 patch of the default lattice (spacing 0.78) in the liquid state
// (rho = 1.3, T = 0.5): healthy by every item of the criterion.
Snapshot patch() {
  Snapshot s;
  s.time = 3.5;
  s.box_length = 60.0;
  s.x = {30.0, 30.78, 30.0, 30.78};
  s.y = {30.0, 30.0, 30.78, 30.78};
  const std::size_t n = s.x.size();
  s.vx.assign(n, 0.1);
  s.vy.assign(n, -0.1);
  s.rho.assign(n, 1.3);
  s.rho_long.assign(n, 1.3);
  s.T.assign(n, 0.5);
  s.mass.assign(n, 0.8);
  s.h.assign(n, 3.12);
  s.H.assign(n, 6.24);
  s.p.assign(n, 0.0);
  s.u.resize(n);
  const VanDerWaals eos;
  for (std::size_t i = 0; i < n; ++i)
    s.u[i] = eos.internal_energy(s.rho[i], s.T[i]);
  return s;
}

HealthCheck checker() { return HealthCheck(HealthLimits{}, VanDerWaals{}, 0.78); }

bool contains(const std::string &text, const std::string &part) {
  return text.find(part) != std::string::npos;
}

fs::path scratch(const std::string &name) {
  const fs::path d =
      fs::temp_directory_path() / ("vdwsph_test_health_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

// A 100-particle drop in a 24-box (the quick study's drop): cheap enough for a unit test.
Case small_drop(std::vector<std::string> sets) {
  sets.insert(sets.begin(), {"lattice.nx=10", "lattice.ny=10", "box.L=24", "output.splash=false",
                             "output.snapshot_every=1", "output.diagnostics_every=0.5"});
  return test::default_case(sets);
}

} // namespace

BOOST_AUTO_TEST_CASE(healthy_patch_passes) {
  auto h = checker();
  const auto r = h.check(patch());
  BOOST_TEST(r.ok, r.describe());
  BOOST_TEST(h.has_reference());
}

BOOST_AUTO_TEST_CASE(nan_velocity_is_named) {
  auto s = patch();
  s.vy[2] = std::numeric_limits<double>::quiet_NaN();
  const auto r = checker().check(s);
  BOOST_TEST(!r.ok);
  BOOST_TEST(r.particle == 2);
  BOOST_TEST(r.quantity == "vy");
  const auto m = r.describe();
  BOOST_TEST(contains(m, "t = 3.5"), m);
  BOOST_TEST(contains(m, "particle 2"), m);
  BOOST_TEST(contains(m, "vy = nan"), m);
}

BOOST_AUTO_TEST_CASE(close_packing_is_named) {
  auto s = patch();
  s.rho[1] = 2.0; // exactly 1/beta: the repulsive pressure (Eq. 7) is infinite there
  const auto r = checker().check(s);
  BOOST_TEST(!r.ok);
  BOOST_TEST(r.particle == 1);
  BOOST_TEST(r.quantity == "density");
  BOOST_TEST(r.value == 2.0);
  BOOST_TEST(contains(r.describe(), "particle 1: density = 2 ("), r.describe());

  auto z = patch();
  z.rho_long[3] = -1e-3;
  const auto rz = checker().check(z);
  BOOST_TEST(!rz.ok);
  BOOST_TEST(rz.particle == 3);
  BOOST_TEST(rz.quantity == "long-range density");
}

BOOST_AUTO_TEST_CASE(negative_temperature_is_named) {
  auto s = patch();
  s.T[0] = -0.01;
  s.T[3] = -0.2; // the coldest is reported
  const auto r = checker().check(s);
  BOOST_TEST(!r.ok);
  BOOST_TEST(r.particle == 3);
  BOOST_TEST(r.quantity == "temperature");
  BOOST_TEST(contains(r.describe(), "t = 3.5: particle 3: temperature = -0.2"), r.describe());
}

BOOST_AUTO_TEST_CASE(pairing_is_named_with_both_particles) {
  auto h = checker();
  BOOST_TEST(h.check(patch()).ok); // the reference state: spacing 0.78, floor 0.078
  auto s = patch();
  s.x[3] = s.x[2] + 0.05; // 0.05 < 0.1 x 0.78
  s.y[3] = s.y[2];
  const auto r = h.check(s);
  BOOST_TEST(!r.ok);
  BOOST_TEST(r.quantity == "pair distance");
  BOOST_TEST(r.particle == 2);
  BOOST_TEST(r.partner == 3);
  // Round-off of 30.0 + 0.05 - 30.0: a few ulps of 30, ~1e-14.
  BOOST_TEST(std::abs(r.value - 0.05) < 1e-12);
  BOOST_TEST(contains(r.describe(), "particles 2 and 3: pair distance"), r.describe());
}

// health.pair_floor = 0 turns check 4 off: the same close pair passes, and a coincident one.
BOOST_AUTO_TEST_CASE(a_zero_pair_floor_does_not_check_pairs) {
  HealthLimits off;
  off.pair_floor = 0.0;
  HealthCheck h(off, VanDerWaals{}, 0.78);
  BOOST_TEST(h.check(patch()).ok);
  auto s = patch();
  s.x[3] = s.x[2];
  s.y[3] = s.y[2];
  const auto r = h.check(s);
  BOOST_TEST(r.ok, r.describe());
  BOOST_TEST(h.pair_episodes() == 0);
  BOOST_TEST(std::isnan(h.closest_pair_distance()));
}

// With pair_dwell = 2 a pair fails only once it has stayed below the floor for 2 time units; a
// pair that parts again and comes back starts afresh, and only the pair below it longest counts.
BOOST_AUTO_TEST_CASE(a_pair_fails_once_it_stays_below_the_floor_for_pair_dwell) {
  HealthLimits dwell;
  dwell.pair_dwell = 2.0;
  HealthCheck h(dwell, VanDerWaals{}, 0.78);
  BOOST_TEST(h.check(patch()).ok); // t = 3.5, the reference state
  auto at = [](double t, bool close_23, bool close_01) {
    auto s = patch();
    s.time = t;
    if (close_23) {
      s.x[3] = s.x[2] + 0.05;
      s.y[3] = s.y[2];
    }
    if (close_01) {
      s.x[1] = s.x[0] + 0.04;
      s.y[1] = s.y[0];
    }
    return s;
  };
  BOOST_TEST(h.check(at(4.0, true, false)).ok); // below since 4.0
  BOOST_TEST(h.check(at(5.0, true, true)).ok);  // 2-3 for 1.0, 0-1 (closer) just arrived
  BOOST_TEST(h.check(at(5.5, false, true)).ok); // 2-3 parted
  BOOST_TEST(h.check(at(6.5, true, true)).ok);  // 2-3 back: afresh; 0-1 for 1.5
  const auto r = h.check(at(7.0, true, true));  // 0-1 for 2.0: fails; 2-3 only for 0.5
  BOOST_TEST(!r.ok);
  BOOST_TEST(r.particle == 0);
  BOOST_TEST(r.partner == 1);
  BOOST_TEST(contains(r.describe(), "below it since t = 5, pair_dwell = 2"), r.describe());
  // The record: 2-3 from 4.0, 0-1 from 5.0, 2-3 again from 6.5; 0-1's 2.0 the longest stay.
  BOOST_TEST(h.pair_episodes() == 3);
  BOOST_TEST(h.longest_pair_episode() == 2.0);
  BOOST_TEST(std::abs(h.closest_pair_distance() - 0.04) < 1e-12);
}

BOOST_AUTO_TEST_CASE(pairs_within_lists_every_close_pair) {
  auto s = patch();
  s.x[1] = s.x[0] + 0.04;
  s.y[1] = s.y[0];
  s.x[3] = s.x[2] + 0.05;
  s.y[3] = s.y[2];
  auto pairs = pairs_within(s, 0.078);
  BOOST_TEST_REQUIRE(pairs.size() == 2u);
  std::sort(pairs.begin(), pairs.end(),
            [](const ClosestPair &a, const ClosestPair &b) { return a.i < b.i; });
  BOOST_TEST(pairs[0].i == 0);
  BOOST_TEST(pairs[0].j == 1);
  BOOST_TEST(pairs[1].i == 2);
  BOOST_TEST(pairs[1].j == 3);
  BOOST_TEST(pairs_within(patch(), 0.77).empty());
}

BOOST_AUTO_TEST_CASE(pairing_across_the_periodic_boundary) {
  auto s = patch();
  s.x[0] = 0.01;
  s.x[1] = 59.98; // 0.03 apart through the boundary x = 0 = L
  s.y[1] = s.y[0];
  const auto p = closest_pair_within(s, 0.078);
  BOOST_REQUIRE(p.has_value());
  BOOST_TEST(std::abs(p->distance - 0.03) < 1e-12); // round-off of 59.98 - 60: ~1e-14
  BOOST_TEST(p->i == 0);
  BOOST_TEST(p->j == 1);
  BOOST_TEST(!closest_pair_within(patch(), 0.77).has_value()); // lattice: all pairs >= 0.78
}

BOOST_AUTO_TEST_CASE(energy_jump_is_detected_and_small_drift_is_not) {
  auto h = checker();
  const auto s0 = patch();
  BOOST_TEST(h.check(s0).ok);
  // E_scale = sum m (v^2/2 + kB T + alpha rho^H) = 4 x 0.8 x (0.01 + 0.5 + 2.6) = 9.952, exactly
  // the gross energy content of the patch (round-off ~1e-15).
  BOOST_TEST(std::abs(h.energy_scale() - 9.952) < 1e-12);
  // A 0.5 % drift passes (limit 1 %), a 1.5 % one fails.
  auto shifted = [&](double fraction) {
    auto s = s0;
    s.time = 7.0;
    for (auto &u : s.u)
      u += fraction * h.energy_scale() / (4 * 0.8);
    return s;
  };
  BOOST_TEST(h.check(shifted(0.005)).ok);
  const auto r = h.check(shifted(0.015));
  BOOST_TEST(!r.ok);
  BOOST_TEST(r.particle == -1);
  BOOST_TEST(contains(r.quantity, "energy drift"));
  BOOST_TEST(std::abs(r.value - 0.015) < 1e-12); // round-off of sums of 4 terms ~1: ~1e-15
  BOOST_TEST(contains(r.describe(), "t = 7: energy drift"), r.describe());
}

// With the Korteweg stress the balance is E + E_K (health.hpp): a rise of U that the gradient
// energy gives back is no drift, the same rise without it is; the drift without E_K is recorded.
BOOST_AUTO_TEST_CASE(gradient_energy_counts_in_the_energy_balance) {
  auto h = checker();
  const auto s0 = patch();
  const double EK0 = 0.2 * 9.952; // any value: only its change matters
  BOOST_TEST(h.check(s0, EK0).ok);
  auto s = s0;
  s.time = 3.0;
  for (auto &u : s.u)
    u += 0.015 * h.energy_scale() / (4 * 0.8);               // +1.5 % in U ...
  const auto r = h.check(s, EK0 - 0.015 * h.energy_scale()); // ... taken from E_K
  BOOST_TEST(r.ok, r.describe());
  BOOST_TEST(h.max_energy_drift() < 1e-12); // sums of 4 terms ~1: round-off ~1e-15
  BOOST_TEST(std::abs(h.max_energy_drift_without_gradient_energy() - 0.015) < 1e-12);
  const auto bad = h.check(s, EK0); // E_K unchanged: the 1.5 % is a drift
  BOOST_TEST(!bad.ok);
  BOOST_TEST(contains(bad.limit, "Korteweg gradient energy"), bad.limit);
}

// The isothermal model (terms.energy = false) does not conserve E (health.hpp): a 1.5 % change
// passes, and is still recorded.
BOOST_AUTO_TEST_CASE(energy_is_not_checked_for_a_model_that_does_not_conserve_it) {
  HealthLimits l;
  l.check_energy = false;
  HealthCheck h(l, VanDerWaals{}, 0.78);
  const auto s0 = patch();
  BOOST_TEST(h.check(s0).ok);
  auto s = s0;
  for (auto &u : s.u)
    u += 0.015 * h.energy_scale() / (4 * 0.8);
  const auto r = h.check(s);
  BOOST_TEST(r.ok, r.describe());
  BOOST_TEST(std::abs(h.max_energy_drift() - 0.015) < 1e-12); // sums of 4 terms ~1: ~1e-15
}

// P_scale of the patch: M sqrt(kB T_mean) = 3.2 sqrt(0.5) = 2.263 (above sum m |v| = 0.453). A
// velocity change dv of one particle moves P by 0.8 dv: 1e-10 gives a drift 3.5e-11 (passes,
// limit 1e-9), 1e-8 gives 3.5e-9 (fails). The energy changes by ~1e-10 of E_scale: no drift.
BOOST_AUTO_TEST_CASE(momentum_drift_is_detected_and_round_off_is_not) {
  auto h = checker();
  const auto s0 = patch();
  BOOST_TEST(h.check(s0).ok);
  auto kicked = [&](double dv) {
    auto s = s0;
    s.time = 5.0;
    s.vx[2] += dv;
    return s;
  };
  BOOST_TEST(h.check(kicked(1e-10)).ok);
  BOOST_TEST(std::abs(h.max_momentum_drift() - 0.8e-10 / (3.2 * std::sqrt(0.5))) < 1e-15);
  const auto r = h.check(kicked(1e-8));
  BOOST_TEST(!r.ok);
  BOOST_TEST(contains(r.quantity, "momentum drift"), r.quantity);
  BOOST_TEST(contains(r.describe(), "t = 5: momentum drift"), r.describe());
}

// The reproduction: the default drop without the energy equation stopped at t = 1 on an
// energy drift of 1.28 % (limit 1 %). Now it runs; run_stats.json says the check did not apply.
BOOST_AUTO_TEST_CASE(an_isothermal_run_is_not_stopped_by_the_energy_check) {
  const Case c = test::default_case(
      {"terms.energy=false", "time.t_end=2", "output.splash=false", "output.analyze=false"});
  RunOptions opt;
  opt.out_dir = scratch("isothermal");
  BOOST_CHECK_NO_THROW(run_case(c, opt));
  std::ifstream in(opt.out_dir / "run_stats.json");
  const auto stats = nlohmann::json::parse(in);
  BOOST_TEST(stats["energy_balance"]["checked"].get<bool>() == false);
  BOOST_TEST(stats["energy_balance"]["max_drift"].get<double>() > 0.01); // would fail the check
  BOOST_TEST(stats["momentum_balance"]["max_drift"].get<double>() <= 1e-9);
  fs::remove_all(opt.out_dir);
}

BOOST_AUTO_TEST_CASE(disabled_check_passes_everything) {
  auto s = patch();
  s.T[0] = -1.0;
  HealthLimits off;
  off.enabled = false;
  BOOST_TEST(HealthCheck(off, VanDerWaals{}, 0.78).check(s).ok);
}

// dt = 2 is ~20 times the explicit limit of the small drop (sound crossing of a lattice cell,
// 0.78 / c_s ~ 0.3 at t = 0, less once the liquid compresses): the run must fail in the first
// time units, through the check or through the RHS refusing close packing.
BOOST_AUTO_TEST_CASE(a_run_that_blows_up_stops_with_a_last_good_snapshot) {
  const Case c = small_drop({"time.dt=2.0", "time.t_end=40"});
  RunOptions opt;
  opt.out_dir = scratch("blowup");
  std::string message;
  try {
    run_case(c, opt);
  } catch (const PhysicsFault &e) {
    message = e.what();
  }
  BOOST_TEST_MESSAGE("message: " << message);
  BOOST_REQUIRE(!message.empty());
  BOOST_TEST(contains(message, "t = "));
  BOOST_TEST(contains(message, "last good snapshot: "));
  BOOST_TEST(contains(message, "last_good.h5part"));
  const fs::path good = opt.out_dir / kLastGoodSnapshotName;
  BOOST_REQUIRE(fs::exists(good));
  BOOST_TEST(fs::exists(opt.out_dir / kFailedSnapshotName));
  const Snapshot g = io::read_h5part(good);
  BOOST_TEST(g.size() == 100u);
  bool finite = true;
  for (const auto *v : {&g.x, &g.y, &g.vx, &g.vy, &g.u, &g.rho, &g.T})
    for (double x : *v)
      finite = finite && std::isfinite(x);
  BOOST_TEST(finite);
  BOOST_TEST(HealthCheck(HealthLimits{}, c.model.eos, c.lattice.spacing).check(g).ok);
  // The extra files are not snapshots for the analysis.
  for (const auto &p : io::list_snapshots(opt.out_dir))
    BOOST_TEST(p.filename().string().rfind("snap_", 0) == 0);
  // The failing row is in diagnostics.csv: header + one row per output up to the failure.
  std::ifstream csv(opt.out_dir / "diagnostics.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);)
    ++lines;
  BOOST_TEST(lines >= 3); // header, t = 0, the failing output
  fs::remove_all(opt.out_dir);
}

BOOST_AUTO_TEST_CASE(an_erk_run_that_blows_up_stops_the_same_way) {
  const Case c = small_drop({"time.integrator=erk", "time.erk_table=ARKODE_HEUN_EULER_2_1_2",
                             "time.dt=2.0", "time.t_end=40"});
  RunOptions opt;
  opt.out_dir = scratch("blowup_erk");
  BOOST_CHECK_THROW(run_case(c, opt), PhysicsFault);
  BOOST_TEST(fs::exists(opt.out_dir / kFailedSnapshotName));
  fs::remove_all(opt.out_dir);
}

// The small drop at the paper's dt = 0.005 over its first 2 time units: no false alarm.
BOOST_AUTO_TEST_CASE(a_stable_short_run_passes) {
  const Case c = small_drop({"time.t_end=2"});
  RunOptions opt;
  opt.out_dir = scratch("stable");
  BOOST_CHECK_NO_THROW(run_case(c, opt));
  BOOST_TEST(!fs::exists(opt.out_dir / kLastGoodSnapshotName));
  BOOST_TEST(fs::exists(opt.out_dir / io::snapshot_file_name(2)));
  fs::remove_all(opt.out_dir);
}
