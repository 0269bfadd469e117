// The guards of `vdwsph run` (docs/robustness.md): the output folder's lock and what --force
// clears, the step-count and memory limits, time.max_steps in the SUNDIALS back ends, and the
// SHA-256 the checkpoint's checksum uses. tests/run_cli.sh drives the same guards through the
// command line (exit codes); the energy check of isothermal runs and the refusal of another
// case's checkpoint are in test_health and test_restart.
#define BOOST_TEST_MODULE run_guards
#include <boost/test/unit_test.hpp>

#include "scene_fixture.hpp"
#include "vdwsph/io/checkpoint.hpp"
#include "vdwsph/io/h5part.hpp"
#include "vdwsph/io/sha256.hpp"
#include "vdwsph/output_folder.hpp"
#include "vdwsph/run_limits.hpp"
#include "vdwsph/simulation.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace vdw;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string &name) {
  const fs::path d = fs::temp_directory_path() /
                     ("vdwsph_test_run_guards_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

// The 100-particle drop of the restart tests, without SPLASH dumps, analysis or plots.
Case small_case(std::vector<std::string> sets) {
  sets.insert(sets.begin(), {"lattice.nx=10", "lattice.ny=10", "box.L=24", "output.splash=false",
                             "output.analyze=false", "output.plots=false"});
  return test::default_case(sets);
}

RunOptions options(const fs::path &dir) {
  RunOptions o;
  o.out_dir = dir;
  return o;
}

std::string text_of(const fs::path &f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every file of the folder with its content: the folder's state, to compare before and after.
std::map<std::string, std::string> state_of(const fs::path &dir) {
  std::map<std::string, std::string> s;
  for (const auto &e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file())
      s[fs::relative(e.path(), dir).string()] = text_of(e.path());
  return s;
}

// The CaseError message of f(), empty when it throws none.
template <class F> std::string refusal(F &&f) {
  try {
    f();
  } catch (const CaseError &e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string &text, const std::string &part) {
  return text.find(part) != std::string::npos;
}

} // namespace

// FIPS 180-2, appendix B (and the one-million-'a' example): published digests.
BOOST_AUTO_TEST_CASE(sha256_gives_the_standards_digests) {
  const auto digest = [](const std::string &s) {
    io::Sha256 h;
    h.update(s);
    return h.hex_digest();
  };
  BOOST_TEST(digest("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  BOOST_TEST(digest("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  BOOST_TEST(digest("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
             "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  io::Sha256 million;
  const std::string a(1000, 'a');
  for (int k = 0; k < 1000; ++k)
    million.update(a.data(), 7), million.update(a.data() + 7, a.size() - 7); // uneven pieces
  BOOST_TEST(million.hex_digest() ==
             "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

BOOST_AUTO_TEST_CASE(a_locked_folder_refuses_a_second_writer_naming_the_holder) {
  const fs::path dir = scratch("lock");
  fs::create_directories(dir);
  const std::string me = "process " + std::to_string(getpid());
  {
    const FolderLock lock(dir);
    BOOST_TEST(fs::exists(dir / kFolderLockName));
    BOOST_TEST(contains(folder_lock_holder(dir), me), folder_lock_holder(dir));
    const std::string second = refusal([&] { FolderLock again(dir); });
    BOOST_TEST(contains(second, me), second);
    BOOST_TEST(contains(second, "in use"), second);
    // A run into the locked folder: refused, the folder as it was (the lock file alone).
    const auto before = state_of(dir);
    for (const bool force : {false, true}) {
      RunOptions o = options(dir);
      o.force = force;
      const std::string run = refusal([&] { run_case(small_case({"time.t_end=0.1"}), o); });
      BOOST_TEST(contains(run, me), run);
      BOOST_TEST((state_of(dir) == before));
    }
  }
  // Released: the file is gone and the folder can be locked again.
  BOOST_TEST(!fs::exists(dir / kFolderLockName));
  BOOST_TEST(folder_lock_holder(dir).empty());
  BOOST_CHECK_NO_THROW(FolderLock{dir});
  // A lock file left by a killed holder (no process holds the flock) is no lock.
  std::ofstream(dir / kFolderLockName) << "process 1 on host gone\n";
  BOOST_TEST(folder_lock_holder(dir).empty());
  BOOST_CHECK_NO_THROW(run_case(small_case({"time.t_end=0.1"}), [&] {
    RunOptions o = options(dir);
    o.force = true;
    return o;
  }()));
  BOOST_TEST(!fs::exists(dir / kFolderLockName));
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(run_outputs_are_named_and_force_clears_only_them) {
  for (const char *name :
       {"case.toml", "diagnostics.csv", "run_stats.json", "checkpoint.h5", "checkpoint.h5.tmp",
        "snap_000000.h5part", "snap_123456789.ascii", "snapshots.h5part", "last_good.h5part",
        "failed.h5part", "analysis.json", "profiles.csv", "profiles.png", "particles.gp",
        "density_field.dat", "phase_diagram.gnuplot.log", "equilibrium.csv", "equilibrium.json",
        "sweep_result.json"})
    BOOST_TEST(is_run_output(name), name);
  for (const char *name : {"notes.txt", "snap_.h5part", "snap_12a.h5part", "my_snap_000001.h5part",
                           "case.toml.bak", "particles.svg", ".vdwsph.lock", "run.log"})
    BOOST_TEST(!is_run_output(name), name);

  // A run to t = 2 with snapshots every 0.5, then one to t = 0.5 with --force into its folder.
  const fs::path dir = scratch("force");
  run_case(small_case({"time.t_end=2", "output.snapshot_every=0.5"}), options(dir));
  BOOST_REQUIRE_EQUAL(io::list_snapshots(dir).size(), 5u);
  std::ofstream(dir / "notes.txt") << "mine\n";
  fs::create_directories(dir / "extra");
  std::ofstream(dir / "extra" / "snap_000009.h5part") << "not in the folder itself\n";
  RunOptions o = options(dir);
  o.force = true;
  run_case(small_case({"time.t_end=0.5", "output.snapshot_every=0.5"}), o);
  BOOST_TEST(io::list_snapshots(dir).size() == 2u); // t = 0 and 0.5: none of the earlier run's
  BOOST_TEST(!fs::exists(dir / io::snapshot_file_name(2)));
  BOOST_TEST(io::read_checkpoint(dir / io::kCheckpointName).integrator.t == 0.5);
  BOOST_TEST(text_of(dir / "notes.txt") == "mine\n");
  BOOST_TEST(fs::exists(dir / "extra" / "snap_000009.h5part"));
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(step_counts_beyond_2_to_the_53_are_refused_naming_the_keys) {
  BOOST_CHECK_NO_THROW(check_step_count(small_case({"time.t_end=1e10"}))); // 2e12 steps
  BOOST_CHECK_NO_THROW(check_step_count(small_case({"time.dt=1", "time.t_end=9007199254740992"})));
  for (const auto &sets : std::vector<std::vector<std::string>>{
           {"time.t_end=1e17"},
           {"time.t_end=1e300"},
           {"time.dt=1e-19"},
           {"time.dt=1", "time.t_end=18014398509481984"}}) { // 2^54
    BOOST_TEST_CONTEXT(sets.back()) {
      const fs::path dir = scratch("steps");
      const std::string m = refusal([&] { run_case(small_case(sets), options(dir)); });
      BOOST_TEST(contains(m, "'time.t_end'"), m);
      BOOST_TEST(contains(m, "'time.dt'"), m);
      BOOST_TEST(contains(m, "2^53"), m);
      BOOST_TEST(!fs::exists(dir)); // nothing written, not even the folder
    }
  }
  // On restart the horizon far beyond the checkpoint gets the same refusal, not "not after t".
  const fs::path dir = scratch("steps_restart");
  run_case(small_case({"time.t_end=0.2"}), options(dir));
  const std::string m = refusal([&] { load_restart(dir, {"time.t_end=1e308"}); });
  BOOST_TEST(contains(m, "'time.t_end'"), m);
  BOOST_TEST(contains(m, "2^53"), m);
  BOOST_TEST(!contains(m, "is not after"), m);
  fs::remove_all(dir);
}

// The estimate is a fit to measured peak sizes (docs/robustness.md): 900 particles of the default
// drop measured 24 MB, 40,000 measured 315 MB; the estimate must lie above each, within a factor 2.
BOOST_AUTO_TEST_CASE(memory_estimate_covers_the_measured_runs_and_refuses_1e8_particles) {
  const double small = estimate_memory(test::default_case()).bytes;
  BOOST_TEST(small > 24e6);
  BOOST_TEST(small < 2 * 24e6);
  const auto big =
      estimate_memory(test::default_case({"lattice.nx=200", "lattice.ny=200", "box.L=400"}));
  BOOST_TEST(big.particles == 40000);
  BOOST_TEST(big.bytes > 315e6);
  BOOST_TEST(big.bytes < 2 * 315e6);

  const Case huge = test::default_case({"lattice.nx=10000", "lattice.ny=10000", "box.L=10000"});
  const double need = estimate_memory(huge).bytes;
  BOOST_TEST(need > 5e11); // 1e8 particles x ~9 kB
  if (memory_limit_bytes() > 0.0 && memory_limit_bytes() < need) {
    const fs::path dir = scratch("memory");
    RunOptions o = options(dir);
    const std::string m = refusal([&] { run_case(huge, o); });
    BOOST_TEST(contains(m, "'lattice.nx' = 10000"), m);
    BOOST_TEST(contains(m, "'kernel.H0'"), m);
    BOOST_TEST(!fs::exists(dir));
  } else {
    BOOST_TEST_MESSAGE("this machine's memory exceeds the estimate for 1e8 particles");
  }
}

// The SUNDIALS back ends step one step per call, so their own limit never bound: time.max_steps
// is counted per output interval, and a run that needs more stops, naming the key.
BOOST_AUTO_TEST_CASE(max_steps_binds_every_sundials_back_end) {
  for (const auto &method :
       std::vector<std::vector<std::string>>{{"time.integrator=cvode-bdf"},
                                             {"time.integrator=cvode-adams"},
                                             {"time.integrator=erk", "time.adaptive=true"}}) {
    BOOST_TEST_CONTEXT(method[0]) {
      auto sets = method;
      sets.insert(sets.end(), {"time.t_end=0.5", "time.max_steps=1"});
      const fs::path dir = scratch("max_steps");
      std::string message;
      try {
        run_case(small_case(sets), options(dir));
      } catch (const PhysicsFault &e) {
        message = e.what();
      }
      BOOST_TEST(contains(message, "time.max_steps = 1"), message);
      const auto stats = nlohmann::json::parse(text_of(dir / "run_stats.json"));
      BOOST_TEST(stats["steps"].get<std::int64_t>() == 1);
      fs::remove_all(dir);
      // The default limit does not bind a normal interval (100 steps of dt = 0.005 in 0.5).
      sets.back() = "time.max_steps=1000";
      BOOST_CHECK_NO_THROW(run_case(small_case(sets), options(dir)));
      fs::remove_all(dir);
    }
  }
}

// Fixed-step ERK's steps per interval are known before the run: 0.5 / 0.005 = 100 steps per
// diagnostics interval against time.max_steps = 99 is refused up front, 100 passes.
BOOST_AUTO_TEST_CASE(fixed_step_erk_below_its_interval_steps_is_refused_up_front) {
  const fs::path dir = scratch("erk_max_steps");
  const std::string m = refusal([&] {
    run_case(small_case({"time.integrator=erk", "time.t_end=0.5", "time.max_steps=99"}),
             options(dir));
  });
  BOOST_TEST(contains(m, "'time.max_steps' = 99"), m);
  BOOST_TEST(contains(m, "100 steps per output interval"), m);
  BOOST_TEST(!fs::exists(dir));
  BOOST_CHECK_NO_THROW(check_run_limits(
      small_case({"time.integrator=erk", "time.t_end=0.5", "time.max_steps=100"})));
}
