// Running a sweep: one child `vdwsph run` process per point, at most `jobs` at once.
//
// Why processes and not threads: each run owns its HDF5 files (Debian's serial HDF5 is not
// thread-safe), a run that crashes or is killed cannot take the others down, and each child's
// log is its own file. Children get OMP_NUM_THREADS=1 unless the caller set it.
//
// A point is skipped when its folder holds sweep_result.json with status ok or failed and a
// case.toml equal to the case the sweep generates now; it is continued with --restart when an
// interrupted run left checkpoint.h5, and when the sweep now asks only for a later time.t_end or
// other equilibrium.* keys than the folder's run had (a finished run is extended from its last
// checkpoint: a stricter criterion does not rerun the drops from t = 0); a folder holding another
// case is refused unless --force.
#include "vdwsph/case.hpp"
#include "vdwsph/interrupt.hpp"
#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/sweep/sweep.hpp"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <iomanip>
#include <map>
#include <optional>
#include <ostream>
#include <sched.h>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

extern char **environ;

namespace vdw {

namespace fs = std::filesystem;

namespace {

// Record: the run finished but its record is missing (the sweep was killed after the child
// exited); the record is written from the run's own files, nothing runs.
enum class Action { Skip, Fresh, Restart, Record };

struct Plan {
  const SweepPoint *point;
  fs::path dir;
  Action action;
  std::string note;
  std::vector<std::string> restart_overrides; // --set of a run continued under new keys
};

// The --set list that continues the folder's run as the sweep's case, when the two differ only
// in a later time.t_end and in equilibrium.* keys; nullopt when anything else differs (or the
// echoes do not parse), and for an earlier or equal t_end.
std::optional<std::vector<std::string>> continuation_overrides(const std::string &stored,
                                                               const std::string &expected) {
  std::map<std::string, std::string> a, b;
  try {
    a = parse_case(stored, "case.toml").echo;
    b = parse_case(expected, "case.toml").echo;
  } catch (const CaseError &) {
    return std::nullopt;
  }
  std::vector<std::string> sets;
  for (const auto &[key, value] : b) {
    if (key == "case.name" || key == "case.description")
      continue;
    const auto it = a.find(key);
    if (it != a.end() && it->second == value)
      continue;
    if (it == a.end())
      return std::nullopt;
    if (key == "time.t_end") {
      if (!(std::stod(value) > std::stod(it->second)))
        return std::nullopt;
    } else if (key.rfind("equilibrium.", 0) != 0) {
      return std::nullopt;
    }
    sets.push_back(key + "=" + value);
  }
  for (const auto &[key, value] : a)
    if (!b.contains(key))
      return std::nullopt;
  if (sets.empty())
    return std::nullopt;
  return sets;
}

// A run that ended normally: run_stats.json neither interrupted nor stopped (simulation.cpp
// writes those for a stop request and a physical failure), and the analysis that follows it.
bool finished_run(const fs::path &dir) {
  const nlohmann::json stats = read_json(dir / "run_stats.json");
  return stats.is_object() && stats.contains("interrupted") && stats["interrupted"] == false &&
         !stats.contains("stopped") && fs::exists(dir / "analysis.json");
}

Plan plan_point(const Sweep &sw, const SweepPoint &p, const fs::path &out, bool force) {
  Plan plan{&p, out / p.name, Action::Fresh, "", {}};
  const std::string expected =
      !p.case_toml.empty() ? p.case_toml : to_toml(load_case(sw.template_file, p.overrides));
  const fs::path case_file = plan.dir / "case.toml";
  // Non-throwing: a folder name too long for the system is the user's input, not an exception.
  std::error_code ec;
  const bool exists = fs::exists(plan.dir, ec);
  if (ec)
    throw CaseError("sweep point '" + p.name + "': folder '" + plan.dir.string() +
                    "': " + ec.message() + "; nothing was run");
  if (!exists || fs::is_empty(plan.dir))
    return plan;
  // Only this sweep's record: the point's run was refused before it wrote anything (exit 2 on
  // its input, named in its log). The folder is this sweep's own, not another case's.
  const fs::path result = plan.dir / kSweepResultName;
  if (!fs::exists(case_file) && fs::exists(result) &&
      std::distance(fs::directory_iterator(plan.dir), fs::directory_iterator()) == 1) {
    plan.note = "re-run: refused before it wrote anything (see its log)";
    return plan;
  }
  // Compared as cases, not as text: a folder written before a key was added is still this point,
  // and one whose case.name or case.description differ holds the same drop.
  const bool same_case =
      fs::exists(case_file) && same_physical_case(read_folder_file(case_file), expected);
  if (!same_case && fs::exists(case_file) && fs::exists(plan.dir / "checkpoint.h5")) {
    if (auto sets = continuation_overrides(read_folder_file(case_file), expected)) {
      plan.action = Action::Restart;
      plan.note = "continued from its checkpoint with";
      for (const auto &set : *sets)
        plan.note += " " + set;
      plan.restart_overrides = std::move(*sets);
      return plan;
    }
  }
  if (!same_case) {
    if (!force)
      throw CaseError("sweep point '" + p.name + "': folder '" + plan.dir.string() + "' " +
                      (fs::exists(case_file)
                           ? "holds a case.toml that differs from the one the sweep now generates"
                           : "is not empty but holds no case.toml") +
                      "; nothing was run. Use --force to re-run it, "
                      "or another output folder");
    plan.note = "re-run: the folder held another case";
    return plan;
  }
  if (fs::exists(result)) {
    try {
      const auto j = nlohmann::json::parse(read_folder_file(result));
      const std::string status = j.value("status", "");
      if (status == "ok" || status == "failed") {
        plan.action = Action::Skip;
        plan.note = "result exists (" + status + ")";
        return plan;
      }
    } catch (const nlohmann::json::exception &) {
      // An unreadable record is no result: run again.
    }
  }
  if (finished_run(plan.dir)) {
    plan.action = Action::Record;
    plan.note = "finished, without its record: recorded from run_stats.json";
    return plan;
  }
  if (fs::exists(plan.dir / "checkpoint.h5")) {
    plan.action = Action::Restart;
    plan.note = "continued from its checkpoint";
  } else {
    plan.note = "re-run: the earlier run did not finish";
  }
  return plan;
}

// argv for the child.
std::vector<std::string> child_args(const SweepOptions &opt, const Sweep &sw, const Plan &plan) {
  std::vector<std::string> a = {opt.executable.string(), "run"};
  if (plan.action == Action::Restart) {
    a.insert(a.end(), {"--restart", (plan.dir / "checkpoint.h5").string()});
    for (const auto &o : plan.restart_overrides)
      a.insert(a.end(), {"--set", o});
  } else {
    a.insert(a.end(), {sw.template_file.string(), "-o", plan.dir.string(), "--force"});
    for (const auto &o : plan.point->overrides)
      a.insert(a.end(), {"--set", o});
  }
  a.push_back("-q");
  return a;
}

// Starts the child with this process's environment, OMP_NUM_THREADS=threads added when absent.
pid_t spawn(const std::vector<std::string> &args, const fs::path &log_file, int threads) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log_file.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char *> argv;
  for (const auto &s : args)
    argv.push_back(const_cast<char *>(s.c_str()));
  argv.push_back(nullptr);
  std::vector<std::string> env_store;
  bool has_omp = false;
  for (char **e = environ; *e; ++e) {
    env_store.emplace_back(*e);
    has_omp = has_omp || env_store.back().rfind("OMP_NUM_THREADS=", 0) == 0;
  }
  if (!has_omp)
    env_store.emplace_back("OMP_NUM_THREADS=" + std::to_string(threads));
  std::vector<char *> envp;
  for (auto &s : env_store)
    envp.push_back(s.data());
  envp.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0)
    throw std::runtime_error("cannot start '" + args[0] + "': " + std::strerror(rc));
  return pid;
}

std::string status_of_exit(int wstatus, int *code) {
  if (WIFEXITED(wstatus)) {
    *code = WEXITSTATUS(wstatus);
    if (*code == 0)
      return "ok";
    if (*code == 130 || *code == 143)
      return "interrupted";
    return "failed";
  }
  *code = 128 + WTERMSIG(wstatus);
  return "killed";
}

std::string fmt_seconds(double s) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(0) << s << " s";
  return o.str();
}

// A positive integer of at most `max` (digits only), or 0.
int positive_count(const char *text, int max) {
  if (!text || !*text)
    return 0;
  long v = 0;
  for (const char *c = text; *c; ++c) {
    if (*c < '0' || *c > '9')
      return 0;
    v = v * 10 + (*c - '0');
    if (v > max)
      return 0;
  }
  return static_cast<int>(v);
}

} // namespace

int affinity_cpus() {
  // The mask can be larger than cpu_set_t's 1024 CPUs: grow it until the call accepts it.
  for (int n = 1024; n <= (1 << 20); n *= 2) {
    cpu_set_t *set = CPU_ALLOC(n);
    if (!set)
      break;
    const std::size_t size = CPU_ALLOC_SIZE(n);
    CPU_ZERO_S(size, set);
    const int rc = sched_getaffinity(0, size, set);
    const int count = rc == 0 ? CPU_COUNT_S(size, set) : 0;
    CPU_FREE(set);
    if (rc == 0)
      return std::max(1, count);
    if (errno != EINVAL)
      break;
  }
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

SweepThreads sweep_threads(const char *omp, const char *slurm) {
  constexpr int kMaxThreads = 4096;
  if (slurm) {
    const int n = positive_count(slurm, kMaxThreads);
    if (n == 0)
      throw CaseError("environment variable SLURM_CPUS_PER_TASK = '" + std::string(slurm) +
                      "': expected an integer in [1, " + std::to_string(kMaxThreads) +
                      "] (the CPUs of each task: the threads of each run); nothing was run");
    if (!omp)
      return {n, "SLURM_CPUS_PER_TASK"};
  }
  if (omp) {
    // The caller's choice goes to the children unchanged; a nesting list ("4,2") counts as one
    // thread for the job count. A value that is neither would make each child's OpenMP runtime
    // warn and take every core, so it is refused here.
    const int n = positive_count(omp, kMaxThreads);
    if (n == 0 && std::string(omp).find(',') == std::string::npos)
      throw CaseError("environment variable OMP_NUM_THREADS = '" + std::string(omp) +
                      "': expected an integer in [1, " + std::to_string(kMaxThreads) +
                      "] (the threads of each run) or a nesting list such as 4,2; nothing was run");
    return {std::max(1, n), "OMP_NUM_THREADS"};
  }
  return {1, "default"};
}

SweepSummary run_sweep(const Sweep &sw, const SweepOptions &opt) {
  using Clock = std::chrono::steady_clock;
  const fs::path out = opt.out_dir.empty() ? fs::path("runs") / sw.name : opt.out_dir;
  const SweepThreads threads =
      sweep_threads(std::getenv("OMP_NUM_THREADS"), std::getenv("SLURM_CPUS_PER_TASK"));
  int jobs = opt.jobs >= 0 ? opt.jobs : sw.jobs;
  const bool auto_jobs = jobs == 0;
  if (auto_jobs)
    jobs = std::max(1, affinity_cpus() / threads.threads);

  check_not_a_run_folder(out, "sweep " + sw.file.string());
  {
    std::error_code ec;
    if (fs::exists(out, ec) && !fs::is_directory(out, ec))
      throw CaseError("sweep " + sw.file.string() + ": -o '" + out.string() +
                      "' is not a folder (allowed: a folder of the sweep's own, or one to "
                      "create); nothing was run");
  }
  // Every decision before anything runs, so that a refused folder leaves all untouched. A
  // selection plans its own points only: the others may be running elsewhere at this moment.
  std::vector<Plan> plans;
  if (opt.only)
    for (const std::size_t k : *opt.only)
      plans.push_back(plan_point(sw, sw.points.at(k), out, opt.force));
  else
    for (const auto &p : sw.points)
      plans.push_back(plan_point(sw, p, out, opt.force));
  if (static_cast<int>(plans.size()) < jobs)
    jobs = std::max(1, static_cast<int>(plans.size()));
  SweepSummary sum;
  sum.total = static_cast<int>(plans.size());
  std::vector<const Plan *> todo;
  for (const auto &pl : plans) {
    if (pl.action == Action::Skip || pl.action == Action::Record)
      ++sum.skipped;
    else
      todo.push_back(&pl);
    if (opt.log && (opt.dry_run || pl.action == Action::Skip || !pl.note.empty()))
      *opt.log << "  " << std::left << std::setw(28) << pl.point->name << " "
               << (pl.action == Action::Skip || pl.action == Action::Record ? "skip"
                   : pl.action == Action::Restart                           ? "restart"
                                                                            : "run")
               << (pl.note.empty() ? "" : " (" + pl.note + ")") << "\n";
  }
  if (opt.log)
    *opt.log << "sweep '" << sw.name << "': " << sum.total
             << (opt.only ? " of " + std::to_string(sw.points.size()) + " points selected"
                          : std::string(" points"))
             << ", " << sum.skipped << " with results, " << todo.size() << " to run, " << jobs
             << " at a time"
             << (auto_jobs ? " (CPU affinity: " + std::to_string(affinity_cpus()) + ")" : "")
             << ", " << threads.threads << " thread(s) each (" << threads.source << ") -> "
             << out.string() << std::endl;
  if (opt.dry_run)
    return sum;
  {
    std::error_code ec;
    fs::create_directories(out / "logs", ec);
    if (ec)
      throw CaseError("sweep " + sw.file.string() + ": -o '" + out.string() +
                      "': cannot create its logs/ folder (" + ec.message() + "); nothing was run");
  }
  for (const auto &pl : plans)
    if (pl.action == Action::Record) {
      const nlohmann::json stats = read_json(pl.dir / "run_stats.json");
      const nlohmann::json rec = {{"status", "ok"},
                                  {"exit_code", 0},
                                  {"wall_seconds", stats.value("wall_seconds", 0.0)},
                                  {"log", (out / "logs" / (pl.point->name + ".log")).string()},
                                  {"parameters", pl.point->parameters},
                                  {"continued_from_checkpoint", stats.value("restarts", 0) > 0},
                                  {"recorded_from", "run_stats.json"}};
      io::write_text_atomically(pl.dir / kSweepResultName, rec.dump(2) + "\n");
    }

  const auto start = Clock::now();
  struct Running {
    const Plan *plan;
    Clock::time_point started;
  };
  std::map<pid_t, Running> running;
  std::size_t next = 0;
  int finished = 0;
  double finished_wall = 0.0;
  bool forwarded = false;
  // After an interrupt no point starts: the loop ends when the running ones have checkpointed.
  while (!running.empty() || (next < todo.size() && !interrupt_requested())) {
    while (!interrupt_requested() && next < todo.size() &&
           static_cast<int>(running.size()) < jobs) {
      const Plan *pl = todo[next++];
      fs::create_directories(pl->dir);
      // The finished run's record no longer describes the folder once its run goes on.
      if (!pl->restart_overrides.empty())
        fs::remove(pl->dir / kSweepResultName);
      const fs::path log_file = out / "logs" / (pl->point->name + ".log");
      const pid_t pid = spawn(child_args(opt, sw, *pl), log_file, threads.threads);
      running[pid] = {pl, Clock::now()};
    }
    if (interrupt_requested() && !forwarded) {
      // A `kill` of this process alone reaches only us, so pass the stop on, as SIGUSR1: a signal
      // to the process group (Ctrl-C, a scheduler's SIGTERM to the job) reached the children
      // already, and a second SIGINT or SIGTERM would end them mid-checkpoint (interrupt.hpp).
      // Each child checkpoints and exits 143.
      for (auto &[pid, r] : running)
        kill(pid, SIGUSR1);
      forwarded = true;
      if (opt.log)
        *opt.log << "sweep interrupted: waiting for " << running.size()
                 << " running point(s) to write their checkpoints" << std::endl;
    }
    int wstatus = 0;
    const pid_t pid = waitpid(-1, &wstatus, WNOHANG);
    if (pid <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      continue;
    }
    auto it = running.find(pid);
    if (it == running.end())
      continue;
    const Plan &pl = *it->second.plan;
    const double wall = std::chrono::duration<double>(Clock::now() - it->second.started).count();
    running.erase(it);
    int code = 0;
    const std::string status = status_of_exit(wstatus, &code);
    nlohmann::json rec = {{"status", status},
                          {"exit_code", code},
                          {"wall_seconds", wall},
                          {"log", (out / "logs" / (pl.point->name + ".log")).string()},
                          {"parameters", pl.point->parameters},
                          {"continued_from_checkpoint", pl.action == Action::Restart}};
    io::write_text_atomically(pl.dir / kSweepResultName, rec.dump(2) + "\n");
    ++finished;
    finished_wall += wall;
    if (status == "ok")
      ++sum.ran;
    else if (status == "interrupted")
      ++sum.interrupted;
    else
      ++sum.failed;
    if (opt.log) {
      const std::size_t left = todo.size() - static_cast<std::size_t>(finished);
      const double eta = finished_wall / finished * static_cast<double>(left) / jobs;
      *opt.log << "[" << finished << "/" << todo.size() << "] " << pl.point->name << ": " << status
               << (status == "ok" ? "" : " (exit " + std::to_string(code) + ", see log)") << ", "
               << fmt_seconds(wall) << "; " << running.size() << " running, ETA "
               << (interrupt_requested() ? std::string("-") : fmt_seconds(eta)) << std::endl;
    }
  }
  if (next < todo.size() && opt.log)
    *opt.log << "sweep interrupted: " << todo.size() - next << " point(s) not started" << std::endl;
  sum.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (!opt.only)
    write_sweep_results(sw, out, collect_sweep_results(sw, out));
  if (opt.log)
    *opt.log << "sweep '" << sw.name << "' done in " << fmt_seconds(sum.wall_seconds) << ": "
             << sum.ran << " ran, " << sum.skipped << " skipped, " << sum.failed << " failed, "
             << sum.interrupted << " interrupted; "
             << (opt.only ? "gather the table with --report-only"
                          : "results: " + (out / "results.csv").string())
             << std::endl;
  return sum;
}

} // namespace vdw
