#define BOOST_TEST_MODULE sweep
#include <boost/test/unit_test.hpp>

#include "vdwsph/case.hpp"
#include "vdwsph/sweep/sweep.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sched.h>
#include <string>
#include <unistd.h>

using namespace vdw;
namespace fs = std::filesystem;

namespace {

const fs::path kCases = fs::path(VDWSPH_SOURCE_DIR) / "cases";

// A sweep file in a fresh scratch folder whose template is the default drop.
fs::path write_sweep(const std::string &name, const std::string &body) {
  const fs::path dir =
      fs::temp_directory_path() / ("vdwsph_test_sweep_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "s.toml") << "[sweep]\nname = \"" << name << "\"\ntemplate = \""
                                << (kCases / "default_drop.toml").string() << "\"\n"
                                << body;
  return dir / "s.toml";
}

std::string error_of(const std::string &name, const std::string &body) {
  try {
    load_sweep(write_sweep(name, body));
  } catch (const CaseError &e) {
    return e.what();
  }
  return "";
}

bool has(const std::string &s, const std::string &part) {
  return s.find(part) != std::string::npos;
}

} // namespace

BOOST_AUTO_TEST_CASE(grid_is_the_cartesian_product_plus_extra_runs) {
  const auto sw = load_sweep(write_sweep("grid", R"(
[set]
"time.t_end" = 20.0
[grid]
"fluid.mass" = [0.5, 0.8]
"fluid.T0" = [0.3, 0.5, 0.7]
[[runs]]
"korteweg.K" = 1.0
"fluid.mass" = 0.8
"fluid.T0" = 0.5
)"));
  BOOST_TEST(sw.points.size() == 2u * 3u + 1u);
  BOOST_TEST(sw.name == "grid");
  // Keys of a table come in sorted order ("fluid.T0" < "fluid.mass"); the last axis runs fastest.
  BOOST_TEST(sw.points[0].name == "T0_0.3-mass_0.5");
  BOOST_TEST(sw.points[1].name == "T0_0.3-mass_0.8");
  BOOST_TEST(sw.points[5].name == "T0_0.7-mass_0.8");
  BOOST_TEST(sw.points[6].name == "T0_0.5-mass_0.8-K_1");
  BOOST_TEST(
      (sw.parameter_keys == std::vector<std::string>{"fluid.T0", "fluid.mass", "korteweg.K"}));
  // Overrides: [set] first, then the point's keys, then the case name; the generated case has them.
  const auto &p = sw.points[4]; // T0 0.7, mass 0.5
  BOOST_TEST(p.overrides.front() == "time.t_end=20.0");
  BOOST_TEST(p.parameters.at("fluid.mass") == "0.5");
  const Case c = load_case(sw.template_file, p.overrides);
  BOOST_TEST(c.mass == 0.5);
  BOOST_TEST(c.T0 == 0.7);
  BOOST_TEST(c.time.t_end == 20.0);
  BOOST_TEST(c.name == "grid_T0_0.7-mass_0.5");
  const Case k1 = load_case(sw.template_file, sw.points[6].overrides);
  BOOST_TEST(k1.model.K == 1.0);
}

BOOST_AUTO_TEST_CASE(bad_sweeps_name_file_key_and_value) {
  BOOST_TEST(has(error_of("sec", "[grids]\n\"fluid.mass\" = [1.0]\n"), "unknown section 'grids'"));
  BOOST_TEST(has(error_of("empty", "[grid]\n\"fluid.mass\" = []\n"), "non-empty array"));
  BOOST_TEST(has(error_of("nokey", "[grid]\nmass = [0.5]\n"), "expected a case key"));
  BOOST_TEST(
      has(error_of("casekey", "[set]\n\"case.name\" = \"x\"\n[grid]\n\"fluid.T0\" = [0.5]\n"),
          "set by the sweep"));
  BOOST_TEST(has(error_of("nopoint", ""), "has no point"));
  BOOST_TEST(has(error_of("jobs", "jobs = -1\n[grid]\n\"fluid.T0\" = [0.5]\n"), "sweep.jobs"));
  // A value the case validation refuses: the message names the point and the case key.
  const auto e = error_of("dense", "[grid]\n\"fluid.mass\" = [0.8, 1.5]\n");
  BOOST_TEST(has(e, "point 'mass_1.5'"));
  BOOST_TEST(has(e, "fluid.mass"));
  BOOST_TEST(has(e, "close packing"));
  BOOST_TEST(has(e, "s.toml"));
  BOOST_TEST(has(error_of("dup", "[grid]\n\"fluid.T0\" = [0.5, 0.5]\n"), "same folder name"));
  // Two names, one drop: kernel.h0 = 3.12 is the template's own value (cases/default_drop.toml).
  const auto twin = error_of("twin", "[[runs]]\n\"fluid.T0\" = 0.5\n[[runs]]\n\"fluid.T0\" = "
                                     "0.5\n\"kernel.h0\" = 3.12\n");
  BOOST_TEST(has(twin, "points 'T0_0.5' and 'T0_0.5-h0_3.12' are the same drop"));
  BOOST_TEST(has(error_of("unknown", "[grid]\n\"fluid.colour\" = [1]\n"), "colour"));
}

BOOST_AUTO_TEST_CASE(the_papers_sweep_file_parses) {
  const auto sw = load_sweep(kCases / "sweeps" / "fig1a.toml");
  BOOST_TEST(sw.points.size() == 25u + 10u);
  for (const auto &p : sw.points) {
    const Case c = load_case(sw.template_file, p.overrides);
    BOOST_TEST(c.equilibrium.enabled);
  }
}

namespace {

// A sweep of n points (fluid.T0 = 0.30, 0.31, ...) in a scratch folder.
Sweep sweep_of(const std::string &name, int n) {
  std::string grid = "[grid]\n\"fluid.T0\" = [";
  for (int k = 0; k < n; ++k)
    grid += (k ? ", " : "") + std::to_string(0.3 + 0.01 * k);
  return load_sweep(write_sweep(name, grid + "]\n"));
}

std::string message_of(const std::function<void()> &f) {
  try {
    f();
  } catch (const CaseError &e) {
    return e.what();
  }
  return "";
}

} // namespace

BOOST_AUTO_TEST_CASE(points_by_index_or_name_and_shards_partition_them) {
  const auto sw = sweep_of("select", 7);
  for (std::size_t k = 0; k < sw.points.size(); ++k) {
    BOOST_TEST(find_sweep_point(sw, std::to_string(k)) == k);
    BOOST_TEST(find_sweep_point(sw, sw.points[k].name) == k);
  }
  // Every shard count splits the points into disjoint shards that together hold each once, each
  // shard in index order, round-robin (k % N == I).
  for (std::size_t n = 1; n <= sw.points.size(); ++n) {
    std::vector<int> seen(sw.points.size(), 0);
    for (std::size_t i = 0; i < n; ++i) {
      const auto shard = sweep_shard(sw, std::to_string(i) + "/" + std::to_string(n));
      BOOST_TEST(!shard.empty());
      BOOST_TEST(std::is_sorted(shard.begin(), shard.end()));
      for (const std::size_t k : shard) {
        BOOST_TEST(k % n == i);
        ++seen.at(k);
      }
    }
    BOOST_TEST(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
  }
  BOOST_TEST(has(message_of([&] { find_sweep_point(sw, "7"); }), "--point 7"));
  BOOST_TEST(has(message_of([&] { find_sweep_point(sw, "7"); }), "0 to 6"));
  BOOST_TEST(has(message_of([&] { find_sweep_point(sw, " 1"); }), "index or name"));
  for (const char *bad : {"3/2", "x", "1/", "/2", "0/0", "0/8", "-1/2", "1/2/3", "1.0/2"}) {
    const auto e = message_of([&] { sweep_shard(sw, bad); });
    BOOST_TEST(has(e, "--shard"), bad);
    BOOST_TEST(has(e, "1 <= N <= 7"), bad);
  }
}

BOOST_AUTO_TEST_CASE(threads_per_run_from_omp_then_slurm) {
  BOOST_TEST(sweep_threads(nullptr, nullptr).threads == 1);
  BOOST_TEST(sweep_threads(nullptr, "4").threads == 4);
  BOOST_TEST(sweep_threads(nullptr, "4").source == "SLURM_CPUS_PER_TASK");
  // The caller's OMP_NUM_THREADS is the explicit choice; SLURM's count is what the task has.
  BOOST_TEST(sweep_threads("2", "4").threads == 2);
  BOOST_TEST(sweep_threads("2", "4").source == "OMP_NUM_THREADS");
  BOOST_TEST(sweep_threads("4,2", nullptr).threads == 1);
  for (const char *bad : {"", "0", "-1", "x", "2x", "4097", "99999999999999999999"}) {
    const auto e = message_of([&] { sweep_threads(nullptr, bad); });
    BOOST_TEST(has(e, "SLURM_CPUS_PER_TASK"), bad);
    BOOST_TEST(has(e, "[1, 4096]"), bad);
  }
  // OMP_NUM_THREADS that OpenMP would not read (libgomp warns and uses every core) is refused.
  for (const char *bad : {"", "0", "abc", "100000"}) {
    const auto e = message_of([&] { sweep_threads(bad, nullptr); });
    BOOST_TEST(has(e, "OMP_NUM_THREADS"), bad);
    BOOST_TEST(has(e, "[1, 4096]"), bad);
  }
}

// Under a one-CPU affinity mask (`taskset -c 0`) the sweep runs one point at a time, and each
// child gets SLURM_CPUS_PER_TASK threads. The children are a stand-in for vdwsph that records
// how many of them run at once and the OMP_NUM_THREADS it got.
BOOST_AUTO_TEST_CASE(jobs_follow_the_affinity_mask_threads_slurm) {
  cpu_set_t saved;
  BOOST_REQUIRE(sched_getaffinity(0, sizeof saved, &saved) == 0);
  int first = 0;
  while (!CPU_ISSET(first, &saved))
    ++first;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  BOOST_REQUIRE(sched_setaffinity(0, sizeof one, &one) == 0);
  BOOST_TEST(affinity_cpus() == 1);

  const auto sw = sweep_of("affinity", 3);
  const fs::path dir = sw.file.parent_path();
  const fs::path fake = dir / "fake_vdwsph";
  std::ofstream(fake) << "#!/bin/sh\n"
                         "while [ $# -gt 0 ]; do [ \"$1\" = -o ] && out=$2; shift; done\n"
                         "a=\"$(dirname \"$0\")/active\"\n"
                         "mkdir -p \"$out\" \"$a\"; touch \"$a/$$\"\n"
                         "ls \"$a\" | wc -l >\"$out/concurrent\"; sleep 0.3\n"
                         "ls \"$a\" | wc -l >>\"$out/concurrent\"; rm \"$a/$$\"\n"
                         "echo \"$OMP_NUM_THREADS\" >\"$out/threads\"\n";
  fs::permissions(fake, fs::perms::owner_all);
  const char *omp = std::getenv("OMP_NUM_THREADS");
  const std::string omp_saved = omp ? omp : "";
  unsetenv("OMP_NUM_THREADS");
  setenv("SLURM_CPUS_PER_TASK", "3", 1);
  SweepOptions opt;
  opt.out_dir = dir / "out";
  opt.executable = fake;
  opt.jobs = 0;
  const auto sum = run_sweep(sw, opt);
  unsetenv("SLURM_CPUS_PER_TASK");
  if (omp)
    setenv("OMP_NUM_THREADS", omp_saved.c_str(), 1);
  sched_setaffinity(0, sizeof saved, &saved);

  BOOST_TEST(sum.ran == 3);
  for (const auto &p : sw.points) {
    std::ifstream c(opt.out_dir / p.name / "concurrent"), t(opt.out_dir / p.name / "threads");
    int at_start = 0, at_end = 0, threads = 0;
    c >> at_start >> at_end;
    t >> threads;
    BOOST_TEST(at_start == 1, p.name);
    BOOST_TEST(at_end == 1, p.name);
    BOOST_TEST(threads == 3, p.name);
  }
}
