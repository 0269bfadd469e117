// Checkpoints and restart (docs/robustness.md, "Checkpoints and restart").
//
// The contract: a run to t1 continued with `--restart` to t2 ends in the state of an uninterrupted
// run to t2 -- bit for bit for Verlet-PC and fixed-step ERK (their whole state is in the
// checkpoint), to a tolerance derived from the error control for the adaptive SUNDIALS back ends
// (which restart without their step-size or Nordsieck history). Also: a stop request finishes the
// step, writes the checkpoint and run_stats.json; the continued folder (diagnostics.csv, snapshots)
// is the uninterrupted run's; damaged checkpoints and forbidden overrides are refused before
// anything is written.
//
// Scene: the quick studies' drop, 100 particles (10 x 10, box 24), with a lattice jitter so that
// no symmetry makes values exactly zero; horizons of 0.4-1 time units keep the file at ~20 s.
#define BOOST_TEST_MODULE restart
#include <boost/test/unit_test.hpp>

#include "scene_fixture.hpp"
#include "vdwsph/interrupt.hpp"
#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/io/checkpoint.hpp"
#include "vdwsph/io/diagnostics_csv.hpp"
#include "vdwsph/io/h5part.hpp"
#include "vdwsph/simulation.hpp"

#include <hdf5.h>

#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <streambuf>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

using namespace vdw;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> small_drop(std::vector<std::string> sets) {
  sets.insert(sets.begin(), {"lattice.nx=10", "lattice.ny=10", "box.L=24", "lattice.jitter=0.2",
                             "output.splash=false", "output.analyze=false",
                             "output.snapshot_every=0.2", "output.diagnostics_every=0.1"});
  return sets;
}

Case small_case(const std::vector<std::string> &sets) {
  return test::default_case(small_drop(sets));
}

std::vector<fs::path> &scratch_folders() {
  static std::vector<fs::path> folders;
  return folders;
}

fs::path scratch(const std::string &name) {
  const fs::path d = fs::temp_directory_path() /
                     ("vdwsph_test_restart_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  scratch_folders().push_back(d);
  return d;
}

// Removes the scratch folders once every test has run.
struct RemoveScratch {
  ~RemoveScratch() {
    std::error_code ec;
    for (const auto &d : scratch_folders())
      fs::remove_all(d, ec);
  }
};

RunOptions options(const fs::path &dir) {
  RunOptions o;
  o.out_dir = dir;
  return o;
}

std::string file_text(const fs::path &f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool same_bits(const std::vector<double> &a, const std::vector<double> &b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

io::Checkpoint checkpoint_of(const fs::path &dir) {
  return io::read_checkpoint(dir / io::kCheckpointName);
}

// The uninterrupted run of `sets` (memoized: several tests compare against the same one).
const fs::path &reference(const std::vector<std::string> &sets) {
  static std::map<std::vector<std::string>, fs::path> done;
  auto it = done.find(sets);
  if (it == done.end()) {
    const fs::path dir = scratch("reference_" + std::to_string(done.size()));
    run_case(small_case(sets), options(dir));
    it = done.emplace(sets, dir).first;
  }
  return it->second;
}

std::vector<std::string> with_t_end(std::vector<std::string> sets, double t_end) {
  sets.push_back("time.t_end=" + std::to_string(t_end));
  return sets;
}

// The run of `sets` stopped at t1 by its horizon (a copy of that reference), continued to t2.
fs::path run_in_two_parts(const std::string &name, const std::vector<std::string> &sets, double t1,
                          double t2) {
  const fs::path dir = scratch(name);
  fs::copy(reference(with_t_end(sets, t1)), dir);
  const Restart r = load_restart(dir / io::kCheckpointName, {"time.t_end=" + std::to_string(t2)});
  const RunSummary s = resume_case(r, RunOptions{});
  BOOST_TEST(s.restarts == 1);
  BOOST_TEST(s.t_end == t2, boost::test_tools::tolerance(1e-12)); // t2 = k dt up to round-off
  return dir;
}

// The folder of a continued run is the uninterrupted run's: final state and integrator state,
// every snapshot's arrays, diagnostics.csv byte for byte, step totals.
void check_bitwise(const fs::path &continued, const fs::path &uninterrupted) {
  const auto a = checkpoint_of(continued), b = checkpoint_of(uninterrupted);
  BOOST_TEST(a.integrator.t == b.integrator.t);
  BOOST_TEST(same_bits(a.integrator.y, b.integrator.y), "final state y differs");
  BOOST_TEST(same_bits(a.integrator.rates, b.integrator.rates), "verlet-pc rates differ");
  BOOST_TEST(a.integrator.step_count == b.integrator.step_count);
  BOOST_TEST(a.snapshots == b.snapshots);
  BOOST_TEST(a.stats.steps == b.stats.steps);
  const auto sa = io::list_snapshots(continued), sb = io::list_snapshots(uninterrupted);
  BOOST_REQUIRE_EQUAL(sa.size(), sb.size());
  for (std::size_t k = 0; k < sa.size(); ++k) {
    const Snapshot x = io::read_h5part(sa[k]), y = io::read_h5part(sb[k]);
    BOOST_TEST(x.time == y.time);
    for (auto f : {&Snapshot::x, &Snapshot::y, &Snapshot::vx, &Snapshot::vy, &Snapshot::u,
                   &Snapshot::rho, &Snapshot::T, &Snapshot::p, &Snapshot::h, &Snapshot::H})
      BOOST_TEST(same_bits(x.*f, y.*f), "snapshot " << sa[k].filename() << " differs");
  }
  BOOST_TEST(file_text(continued / "diagnostics.csv") ==
             file_text(uninterrupted / "diagnostics.csv"));
}

// Writes `text` over the first bytes of a dataset's stored data (its only chunk).
void damage_dataset(const fs::path &file, const char *path) {
  haddr_t address = HADDR_UNDEF;
  {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
    hsize_t offset[1] = {0};
    unsigned mask = 0;
    hsize_t size = 0;
    H5Dget_chunk_info_by_coord(d, offset, &mask, &address, &size);
    H5Dclose(d);
    H5Fclose(f);
  }
  BOOST_REQUIRE(address != HADDR_UNDEF);
  std::fstream io(file, std::ios::in | std::ios::out | std::ios::binary);
  io.seekp(static_cast<std::streamoff>(address) + 16);
  io.put('\x5a');
}

// A log stream that calls `hook` at every line run_case writes (progress, messages).
class HookBuf : public std::streambuf {
public:
  explicit HookBuf(std::function<void()> hook) : hook_(std::move(hook)) {}

protected:
  int overflow(int c) override {
    if (c == '\n')
      hook_();
    return c;
  }

private:
  std::function<void()> hook_;
};

} // namespace

BOOST_TEST_GLOBAL_FIXTURE(RemoveScratch);

BOOST_AUTO_TEST_CASE(verlet_pc_continues_bitwise) {
  const fs::path two = run_in_two_parts("verlet", {}, 0.6, 1.0);
  check_bitwise(two, reference(with_t_end({}, 1.0)));
  // run_stats.json totals are both parts': 200 steps; one RHS evaluation per step, plus the
  // starting one of each part (Verlet-PC evaluates f(y0) when it is built).
  const auto st = nlohmann::json::parse(file_text(two / "run_stats.json"));
  BOOST_TEST(st["steps"].get<std::int64_t>() == 200);
  BOOST_TEST(st["rhs_evaluations"].get<std::int64_t>() == 202);
  BOOST_TEST(st["restarts"].get<std::int64_t>() == 1);
  BOOST_TEST(st["interrupted"].get<bool>() == false);
}

// An isothermal run (terms.energy = false: no energy block in the state, T = T0 everywhere)
// continues bitwise too: the checkpoint holds the four-block state and the restart rebuilds the
// isothermal model from the stored case.
BOOST_AUTO_TEST_CASE(an_isothermal_run_continues_bitwise) {
  const std::vector<std::string> iso{"terms.energy=false"};
  const fs::path two = run_in_two_parts("isothermal", iso, 0.6, 1.0);
  check_bitwise(two, reference(with_t_end(iso, 1.0)));
  const auto c = checkpoint_of(two);
  BOOST_TEST(c.integrator.y.size() == 4u * 100u);
  const auto snaps = io::list_snapshots(two);
  BOOST_REQUIRE(!snaps.empty());
  const Snapshot last = io::read_h5part(snaps.back());
  BOOST_TEST(last.time == 1.0, boost::test_tools::tolerance(1e-12));
  for (double T : last.T)
    BOOST_TEST_REQUIRE(T == 0.5); // the default drop's T0
}

// A checkpoint older than the folder's newest files (a run killed after it, or the one above
// continued again from an earlier copy): later rows and snapshots are replaced, same result.
BOOST_AUTO_TEST_CASE(restart_from_an_earlier_checkpoint_replaces_later_outputs) {
  const fs::path dir = scratch("earlier");
  fs::copy(reference(with_t_end({}, 0.4)), dir);
  fs::copy_file(dir / io::kCheckpointName, dir / "at_0.4.h5");
  resume_case(load_restart(dir, {"time.t_end=1"}), RunOptions{});
  BOOST_REQUIRE(fs::exists(dir / io::snapshot_file_name(5)));
  // Leftovers of the abandoned continuation that the new one must not keep.
  io::write_text_atomically(dir / kFailedSnapshotName, "stale\n");
  resume_case(load_restart(dir / "at_0.4.h5", {"time.t_end=0.8"}), RunOptions{});
  BOOST_TEST(!fs::exists(dir / io::snapshot_file_name(5)));
  BOOST_TEST(!fs::exists(dir / kFailedSnapshotName));
  fs::remove(dir / "at_0.4.h5");
  check_bitwise(dir, reference(with_t_end({}, 0.8)));
}

// DOPRI is FSAL (its last stage is y_n+1, reused as the next first stage); HEUN_EULER has c_s = 1
// without being FSAL, and ErkIntegrator resets after each of its steps (SUNDIALS #311).
BOOST_AUTO_TEST_CASE(fixed_step_erk_continues_bitwise) {
  for (const char *table : {"ARKODE_DORMAND_PRINCE_7_4_5", "ARKODE_HEUN_EULER_2_1_2"}) {
    BOOST_TEST_CONTEXT(table) {
      const std::vector<std::string> sets = {
          "time.integrator=erk", std::string("time.erk_table=") + table, "time.dt=0.01"};
      check_bitwise(run_in_two_parts(std::string("erk_") + table, sets, 0.4, 0.6),
                    reference(with_t_end(sets, 0.6)));
    }
  }
}

// Adaptive back ends restart at the stored step size but without their history (the error
// controller's past estimates; CVODE's Nordsieck array and order), so the continued run takes
// other steps. Both runs keep every accepted step's local error estimate <= 1 in the weighted RMS
// norm ||e||_w = sqrt(mean((e_i / (rtol |y_i| + atol_i))^2)); without error growth over this
// short horizon (0.25 time units, ~1/10 of the drop's sound crossing time) each deviates from the
// exact flow from the shared state at t1 by at most the sum of its local errors, so
//   ||y_continued - y_uninterrupted||_w <= N_continued + N_uninterrupted (steps after t1).
// A restart that lost state (wrong y, t or step) misses this by orders of magnitude.
BOOST_AUTO_TEST_CASE(adaptive_runs_continue_within_their_error_control) {
  const std::vector<std::vector<std::string>> methods = {
      {"time.integrator=erk", "time.adaptive=true", "time.rtol=1e-8"},
      {"time.integrator=cvode-adams", "time.rtol=1e-8"}};
  for (auto sets : methods) {
    // One output interval per part, so that the steps are not cut at output times.
    sets.insert(sets.end(), {"output.diagnostics_every=0.25", "output.snapshot_every=0.25"});
    BOOST_TEST_CONTEXT(sets[0]) {
      const double t1 = 0.25, t2 = 0.5;
      const auto full = with_t_end(sets, t2);
      const auto ref_half = checkpoint_of(reference(with_t_end(sets, t1)));
      const auto ref_full = checkpoint_of(reference(full));
      const fs::path two =
          run_in_two_parts(std::string("adaptive_") + sets[0].substr(16), sets, t1, t2);
      const auto got = checkpoint_of(two);
      BOOST_TEST(got.integrator.t == ref_full.integrator.t);
      const Case c = small_case(full);
      const auto n = got.integrator.y.size() / (c.model.energy ? 5 : 4);
      double sum = 0.0;
      for (std::size_t i = 0; i < got.integrator.y.size(); ++i) {
        const std::size_t block = i / n;
        const double atol = block < 2   ? c.time.atol_position
                            : block < 4 ? c.time.atol_velocity
                                        : c.time.atol_energy;
        const double w = c.time.rtol * std::abs(ref_full.integrator.y[i]) + atol;
        const double e = (got.integrator.y[i] - ref_full.integrator.y[i]) / w;
        sum += e * e;
      }
      const double wrms = std::sqrt(sum / static_cast<double>(got.integrator.y.size()));
      const auto steps_ref = ref_full.stats.steps - ref_half.stats.steps;
      const auto steps_new = got.stats.steps - ref_half.stats.steps;
      BOOST_TEST_MESSAGE(sets[0] << ": ||difference||_w = " << wrms << " after " << steps_ref
                                 << " / " << steps_new << " steps (uninterrupted / continued)");
      BOOST_TEST(steps_new > 0);
      BOOST_TEST(wrms <= static_cast<double>(steps_ref + steps_new));
    }
  }
}

// A stop request at an output (deterministic) and one during an advance (from another thread,
// wherever it lands): both leave a checkpoint and "interrupted": true, and the continued run is
// bitwise the uninterrupted one.
BOOST_AUTO_TEST_CASE(a_stop_request_writes_a_checkpoint_and_the_run_continues_bitwise) {
  const auto sets = with_t_end({}, 1.0);
  for (const bool during_advance : {false, true}) {
    BOOST_TEST_CONTEXT("during advance: " << during_advance) {
      clear_interrupt();
      const fs::path dir = scratch(during_advance ? "stop_async" : "stop_sync");
      int lines = 0;
      std::thread requester;
      HookBuf buf([&] {
        if (++lines != 3)
          return;
        if (during_advance)
          requester = std::thread([] { request_interrupt(SIGTERM); }); // usually mid-advance
        else
          request_interrupt(SIGINT);
      });
      std::ostream log(&buf);
      RunOptions opt = options(dir);
      opt.log = &log;
      opt.progress_interval_seconds = 0.0; // a line at every output
      bool stopped = false;
      try {
        run_case(small_case(sets), opt);
      } catch (const RunInterrupted &e) {
        stopped = true;
        BOOST_TEST(e.signal() == (during_advance ? SIGTERM : SIGINT));
        BOOST_TEST(e.summary().interrupted);
        BOOST_TEST(e.summary().checkpoint == dir / io::kCheckpointName);
        BOOST_TEST(std::string(e.what()).find("interrupted at t = ") == 0);
      }
      if (requester.joinable())
        requester.join();
      BOOST_REQUIRE(stopped);
      clear_interrupt();
      const auto ck = checkpoint_of(dir);
      BOOST_TEST(ck.interrupted);
      BOOST_TEST(ck.integrator.t < 1.0);
      BOOST_TEST_MESSAGE("stopped at t = " << ck.integrator.t << " (step "
                                           << ck.integrator.step_count << "), last output step "
                                           << ck.output_step);
      if (!during_advance)
        BOOST_TEST(ck.integrator.step_count == 60); // the third line follows the output at 0.3
      const auto st = nlohmann::json::parse(file_text(dir / "run_stats.json"));
      BOOST_TEST(st["interrupted"].get<bool>());
      resume_case(load_restart(dir / io::kCheckpointName), RunOptions{});
      check_bitwise(dir, reference(sets));
    }
  }
}

BOOST_AUTO_TEST_CASE(damaged_or_missing_checkpoints_are_refused) {
  const fs::path dir = scratch("damaged");
  BOOST_CHECK_THROW(load_restart(dir / io::kCheckpointName), CaseError); // no such file
  run_case(small_case({"time.t_end=0.2"}), options(dir));
  const fs::path good = dir / io::kCheckpointName;
  const fs::path copy = dir / "copy.h5";
  auto refused = [&](const std::string &part) {
    try {
      load_restart(copy, {"time.t_end=1"});
    } catch (const CaseError &e) {
      BOOST_TEST_MESSAGE(e.what());
      return std::string(e.what()).find(part) != std::string::npos;
    }
    return false;
  };
  // A bit flip in the state: the Fletcher-32 checksum catches it.
  fs::copy_file(good, copy);
  damage_dataset(copy, "/integrator/y");
  BOOST_TEST(refused("dataset 'y'"));
  // A truncated file.
  fs::remove(copy);
  fs::copy_file(good, copy);
  fs::resize_file(copy, fs::file_size(copy) / 2);
  BOOST_TEST(refused("copy.h5"));
  // Not a checkpoint at all.
  fs::remove(copy);
  io::write_h5part(copy, io::read_h5part(dir / io::snapshot_file_name(0)), 0);
  BOOST_TEST(refused("format"));
  fs::remove(copy);
  // A folder whose diagnostics.csv lost rows: refused before anything is written.
  const std::string case_before = file_text(dir / "case.toml");
  io::write_text_atomically(dir / "diagnostics.csv", io::diagnostics_csv_header() + "\n");
  BOOST_CHECK_THROW(resume_case(load_restart(good, {"time.t_end=1"}), RunOptions{}), CaseError);
  BOOST_TEST(file_text(dir / "case.toml") == case_before);
  BOOST_TEST(io::list_snapshots(dir).size() == 2u);
}

BOOST_AUTO_TEST_CASE(a_restart_changes_only_the_horizon_and_the_outputs) {
  const fs::path dir = scratch("overrides");
  run_case(small_case({"time.t_end=0.2"}), options(dir));
  auto message = [&](const std::vector<std::string> &sets) {
    try {
      load_restart(dir, sets);
    } catch (const CaseError &e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string dt = message({"time.t_end=1", "time.dt=0.001"});
  BOOST_TEST(dt.find("'time.dt'") != std::string::npos, dt);
  BOOST_TEST(dt.find("time.t_end") != std::string::npos, dt);
  BOOST_TEST(message({"fluid.T0=0.7"}).find("'fluid.T0'") != std::string::npos);
  // The run reached its horizon: continuing needs a later one.
  const std::string same = message({});
  BOOST_TEST(same.find("time.t_end = 0.2") != std::string::npos, same);
  BOOST_TEST(message({"time.t_end=0.1"}).find("is not after") != std::string::npos);
  BOOST_TEST(
      message({"time.t_end=0.4", "output.snapshot_every=0.1", "output.splash=true"}).empty());
  BOOST_TEST(restart_may_override("output.diagnostics_every"));
  BOOST_TEST(!restart_may_override("time.integrator"));
  // The health limits decide when a run stops, not its trajectory.
  BOOST_TEST(message({"time.t_end=0.4", "health.pair_floor=0"}).empty());
}

// The snapshots before the checkpoint must be the run's own. One of another run (the same drop
// with another jitter seed) is refused before anything is written; a missing one is reported and
// the run goes on; a version-2 checkpoint (no snapshot digests) still continues.
BOOST_AUTO_TEST_CASE(a_restart_refuses_another_runs_snapshots_and_reports_a_missing_one) {
  const fs::path dir = scratch("mixed");
  fs::copy(reference(with_t_end({}, 0.4)), dir);
  const io::Checkpoint ck = checkpoint_of(dir);
  BOOST_TEST_REQUIRE(ck.snapshots == 3); // t = 0, 0.2, 0.4
  BOOST_TEST_REQUIRE(ck.snapshot_sha256.has_value());
  for (std::int64_t k = 0; k < ck.snapshots; ++k)
    BOOST_TEST((*ck.snapshot_sha256)[k] == io::file_sha256(dir / io::snapshot_file_name(k)));

  const fs::path other = scratch("mixed_other");
  run_case(small_case({"time.t_end=0.4", "lattice.seed=7"}), options(other));
  const fs::path snap1 = dir / io::snapshot_file_name(1);
  for (const fs::path &f : {snap1, io::snapshot_checksum_path(snap1)})
    fs::copy_file(other / f.filename(), f, fs::copy_options::overwrite_existing);
  const std::string rows_before = file_text(dir / "diagnostics.csv");
  std::string refusal;
  try {
    resume_case(load_restart(dir, {"time.t_end=0.8"}), RunOptions{});
  } catch (const CaseError &e) {
    refusal = e.what();
  }
  BOOST_TEST(refusal.find("snap_000001.h5part' is not the snapshot this run wrote") !=
                 std::string::npos,
             refusal);
  BOOST_TEST(file_text(dir / "diagnostics.csv") == rows_before);
  BOOST_TEST(!fs::exists(dir / io::snapshot_file_name(3)));

  fs::remove(snap1);
  fs::remove(io::snapshot_checksum_path(snap1));
  std::ostringstream log;
  RunOptions opt;
  opt.log = &log;
  resume_case(load_restart(dir, {"time.t_end=0.6"}), opt);
  BOOST_TEST(log.str().find("warning: 1 of the 3 snapshots before the checkpoint are missing "
                            "(snap_000001.h5part)") != std::string::npos,
             log.str());
  BOOST_TEST(checkpoint_of(dir).snapshot_sha256->size() == 4u);

  io::Checkpoint v2 = checkpoint_of(dir);
  v2.snapshot_sha256.reset();
  io::write_checkpoint(dir / io::kCheckpointName, v2);
  BOOST_TEST(!checkpoint_of(dir).snapshot_sha256.has_value());
  resume_case(load_restart(dir, {"time.t_end=0.8"}), RunOptions{});
  BOOST_TEST(checkpoint_of(dir).snapshots == 5);
  BOOST_TEST(!checkpoint_of(dir).snapshot_sha256.has_value()); // it stays version 2
}

// List builds add up over a restart: the continued run reports the first part's builds (kept in
// the checkpoint) plus its own, of which there is at least one (its RHS starts without a list).
BOOST_AUTO_TEST_CASE(list_builds_add_up_over_a_restart) {
  const fs::path first = reference(with_t_end({}, 0.6));
  const auto builds = [](const fs::path &dir) {
    return nlohmann::json::parse(file_text(dir / "run_stats.json"))["neighbor_list_builds"]
        .get<std::int64_t>();
  };
  const std::int64_t n1 = builds(first);
  BOOST_TEST(checkpoint_of(first).neighbor_list_builds == n1);
  BOOST_TEST_REQUIRE(n1 >= 2); // else the check below could not tell a sum from the second part
  const fs::path two = run_in_two_parts("builds", {}, 0.6, 0.61);
  BOOST_TEST_MESSAGE("builds: first part " << n1 << ", both parts " << builds(two));
  BOOST_TEST(builds(two) >= n1 + 1); // the second part alone made 3 (its own count before this)
}

// CVODE's convergence failures travel with the checkpoint; a checkpoint without the attribute is
// refused (every attribute is in the content checksum).
BOOST_AUTO_TEST_CASE(convergence_failures_round_trip_and_a_missing_attribute_is_refused) {
  const fs::path dir = scratch("conv_fails");
  run_case(small_case({"time.t_end=0.2"}), options(dir));
  io::Checkpoint ck = checkpoint_of(dir);
  ck.stats.convergence_failures = 7;
  const fs::path copy = dir / "copy.h5";
  io::write_checkpoint(copy, ck);
  BOOST_TEST(io::read_checkpoint(copy).stats.convergence_failures == 7);
  {
    const hid_t f = H5Fopen(copy.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t g = H5Gopen2(f, "stats", H5P_DEFAULT);
    BOOST_TEST(H5Adelete(g, "convergence_failures") >= 0);
    H5Gclose(g);
    H5Fclose(f);
  }
  BOOST_CHECK_THROW(io::read_checkpoint(copy), std::runtime_error);
}

namespace {

// Rewrites the string dataset /case_toml of `file` with `edit` applied (the same length, so that
// the fixed-length string type still holds it).
void edit_case_toml(const fs::path &file, const std::function<void(std::string &)> &edit) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, "case_toml", H5P_DEFAULT);
  const hid_t type = H5Dget_type(d);
  std::string text(H5Tget_size(type), '\0');
  BOOST_REQUIRE(H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()) >= 0);
  const std::size_t size = text.size();
  edit(text);
  BOOST_REQUIRE_EQUAL(text.size(), size);
  BOOST_REQUIRE(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()) >= 0);
  H5Tclose(type);
  H5Dclose(d);
  H5Fclose(f);
}

} // namespace

// The reproductions: kappa edited inside checkpoint.h5 continued with the new physics; a
// state written back through HDF5 passes Fletcher-32 (HDF5 recomputes it). Both are refused by
// the content checksum before anything is written.
BOOST_AUTO_TEST_CASE(a_checkpoint_changed_after_it_was_written_is_refused) {
  const fs::path dir = scratch("edited");
  run_case(small_case({"time.t_end=0.2"}), options(dir));
  const fs::path file = dir / io::kCheckpointName;
  const fs::path pristine = dir / "pristine.h5";
  fs::copy_file(file, pristine);
  const auto before = file_text(dir / "diagnostics.csv");
  auto refusal = [&] {
    try {
      resume_case(load_restart(dir, {"time.t_end=1"}), RunOptions{});
    } catch (const CaseError &e) {
      return std::string(e.what());
    }
    return std::string();
  };
  edit_case_toml(file, [](std::string &t) {
    const auto at = t.find("kappa = 5.0");
    BOOST_REQUIRE(at != std::string::npos);
    t[at + 8] = '9';
  });
  std::string m = refusal();
  BOOST_TEST(m.find("content_sha256") != std::string::npos, m);
  BOOST_TEST(m.find(file.string()) != std::string::npos, m);
  fs::copy_file(pristine, file, fs::copy_options::overwrite_existing);
  {
    io::Checkpoint ck = checkpoint_of(dir);
    ck.integrator.y[0] += 1e-3;
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t d = H5Dopen2(f, "/integrator/y", H5P_DEFAULT);
    BOOST_REQUIRE(
        H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, ck.integrator.y.data()) >= 0);
    H5Dclose(d);
    H5Fclose(f);
  }
  m = refusal();
  BOOST_TEST(m.find("content_sha256") != std::string::npos, m);
  BOOST_TEST(file_text(dir / "diagnostics.csv") == before);
  BOOST_TEST(io::list_snapshots(dir).size() == 2u);
}

// A checkpoint of the 100-particle drop copied into the folder of a 400-particle one: refused,
// naming the checkpoint, the particle counts and the keys that differ; the folder unchanged.
BOOST_AUTO_TEST_CASE(a_checkpoint_of_another_case_is_refused_in_a_folder) {
  const fs::path hundred = scratch("foreign_100"), four_hundred = scratch("foreign_400");
  run_case(small_case({"time.t_end=0.2"}), options(hundred));
  run_case(small_case({"time.t_end=0.2", "lattice.nx=20", "lattice.ny=20", "box.L=32"}),
           options(four_hundred));
  const fs::path file = four_hundred / io::kCheckpointName;
  fs::copy_file(hundred / io::kCheckpointName, file, fs::copy_options::overwrite_existing);
  const auto case_before = file_text(four_hundred / "case.toml");
  const auto csv_before = file_text(four_hundred / "diagnostics.csv");
  std::string m;
  try {
    resume_case(load_restart(file, {"time.t_end=1"}), RunOptions{});
  } catch (const CaseError &e) {
    m = e.what();
  }
  BOOST_TEST(m.find(file.string()) != std::string::npos, m);
  BOOST_TEST(m.find("particles: checkpoint 100, case.toml 400") != std::string::npos, m);
  BOOST_TEST(m.find("lattice.nx (checkpoint 10, case.toml 20)") != std::string::npos, m);
  BOOST_TEST(m.find("box.L") != std::string::npos, m);
  BOOST_TEST(file_text(four_hundred / "case.toml") == case_before);
  BOOST_TEST(file_text(four_hundred / "diagnostics.csv") == csv_before);
  BOOST_TEST(io::list_snapshots(four_hundred).size() == 2u);
  BOOST_TEST(!fs::exists(four_hundred / ".vdwsph.lock"));
  // Without case.toml the checkpoint is not known to belong to the folder either.
  fs::remove(hundred / "case.toml");
  BOOST_CHECK_THROW(resume_case(load_restart(hundred, {"time.t_end=1"}), RunOptions{}), CaseError);
}

BOOST_AUTO_TEST_CASE(stats_of_two_stretches_combine) {
  IntegratorStats a, b;
  a.steps = 3;
  a.dt_min = 0.1;
  a.dt_max = 0.3;
  a.dt_mean = 0.2;
  a.rhs_evaluations = 10;
  a.rejected_steps = 2;
  a.convergence_failures = 28;
  b.steps = 1;
  b.rejected_steps = 1;
  b.convergence_failures = 3;
  b.dt_min = b.dt_max = b.dt_mean = 0.6;
  b.rhs_evaluations = 4;
  const auto s = combine(a, b);
  BOOST_TEST(s.steps == 4);
  BOOST_TEST(s.rhs_evaluations == 14);
  BOOST_TEST(s.rejected_steps == 3);
  BOOST_TEST(s.convergence_failures == 31);
  BOOST_TEST(s.dt_min == 0.1);
  BOOST_TEST(s.dt_max == 0.6);
  BOOST_TEST(s.dt_mean == (3 * 0.2 + 1 * 0.6) / 4, boost::test_tools::tolerance(1e-15)); // 2 ulp
  const auto empty = combine(IntegratorStats{}, a);
  BOOST_TEST(empty.dt_min == 0.1);
  BOOST_TEST(empty.dt_mean == 0.2);
}
