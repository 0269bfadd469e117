// Running a sweep: one child `vdwsph run` process per point, at most `jobs` at once.
//
// Why processes and not threads: each run owns its HDF5 files (Debian's serial HDF5 is not
// thread-safe), a run that crashes or is killed cannot take the others down, and each child's
// log is its own file. Children get OMP_NUM_THREADS=1 unless the caller set it.
//
// A point is skipped when its folder holds sweep_result.json with status ok or failed and a
// case.toml equal to the case the sweep generates now; it is continued with --restart when an
// interrupted run left checkpoint.h5; a folder holding another case is refused unless --force.
#include "vdwsph/case.hpp"
#include "vdwsph/interrupt.hpp"
#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/sweep/sweep.hpp"

#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <iomanip>
#include <map>
#include <ostream>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

extern char **environ;

namespace vdw {

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path &p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

enum class Action { Skip, Fresh, Restart };

struct Plan {
  const SweepPoint *point;
  fs::path dir;
  Action action;
  std::string note;
};

Plan plan_point(const Sweep &sw, const SweepPoint &p, const fs::path &out, bool force) {
  Plan plan{&p, out / p.name, Action::Fresh, ""};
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
  // Compared as cases, not as text: a folder written before a key was added is still this point.
  const bool same_case =
      fs::exists(case_file) && same_effective_case(read_text(case_file), expected);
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
  const fs::path result = plan.dir / kSweepResultName;
  if (fs::exists(result)) {
    try {
      const auto j = nlohmann::json::parse(read_text(result));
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
  if (fs::exists(plan.dir / "checkpoint.h5")) {
    plan.action = Action::Restart;
    plan.note = "continued from its checkpoint";
  } else {
    plan.note = "re-run: the earlier run did not finish";
  }
  return plan;
}

// argv for the child, and its environment (OMP_NUM_THREADS=1 added when absent).
std::vector<std::string> child_args(const SweepOptions &opt, const Sweep &sw, const Plan &plan) {
  std::vector<std::string> a = {opt.executable.string(), "run"};
  if (plan.action == Action::Restart) {
    a.insert(a.end(), {"--restart", (plan.dir / "checkpoint.h5").string()});
  } else {
    a.insert(a.end(), {sw.template_file.string(), "-o", plan.dir.string(), "--force"});
    for (const auto &o : plan.point->overrides)
      a.insert(a.end(), {"--set", o});
  }
  a.push_back("-q");
  return a;
}

pid_t spawn(const std::vector<std::string> &args, const fs::path &log_file) {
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
    env_store.emplace_back("OMP_NUM_THREADS=1");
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

} // namespace

SweepSummary run_sweep(const Sweep &sw, const SweepOptions &opt) {
  using Clock = std::chrono::steady_clock;
  const fs::path out = opt.out_dir.empty() ? fs::path("runs") / sw.name : opt.out_dir;
  int jobs = opt.jobs >= 0 ? opt.jobs : sw.jobs;
  if (jobs == 0)
    jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  // Every decision before anything runs, so that a refused folder leaves all untouched.
  std::vector<Plan> plans;
  for (const auto &p : sw.points)
    plans.push_back(plan_point(sw, p, out, opt.force));
  SweepSummary sum;
  sum.total = static_cast<int>(plans.size());
  std::vector<const Plan *> todo;
  for (const auto &pl : plans) {
    if (pl.action == Action::Skip)
      ++sum.skipped;
    else
      todo.push_back(&pl);
    if (opt.log && (opt.dry_run || pl.action == Action::Skip || !pl.note.empty()))
      *opt.log << "  " << std::left << std::setw(28) << pl.point->name << " "
               << (pl.action == Action::Skip ? "skip" : pl.action == Action::Restart ? "restart" : "run")
               << (pl.note.empty() ? "" : " (" + pl.note + ")") << "\n";
  }
  if (opt.log)
    *opt.log << "sweep '" << sw.name << "': " << sum.total << " points, " << sum.skipped
             << " with results, " << todo.size() << " to run, " << jobs
             << " at a time -> " << out.string() << std::endl;
  if (opt.dry_run)
    return sum;
  fs::create_directories(out / "logs");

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
  while (next < todo.size() || !running.empty()) {
    while (!interrupt_requested() && next < todo.size() &&
           static_cast<int>(running.size()) < jobs) {
      const Plan *pl = todo[next++];
      fs::create_directories(pl->dir);
      const fs::path log_file = out / "logs" / (pl->point->name + ".log");
      const pid_t pid = spawn(child_args(opt, sw, *pl), log_file);
      running[pid] = {pl, Clock::now()};
    }
    if (interrupt_requested() && !forwarded) {
      // The children of a terminal's Ctrl-C got the signal themselves; a `kill` of this process
      // alone reaches only us, so pass it on. Each child checkpoints and exits.
      for (auto &[pid, r] : running)
        kill(pid, interrupt_signal());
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
               << (status == "ok" ? "" : " (exit " + std::to_string(code) + ", see log)")
               << ", " << fmt_seconds(wall) << "; " << running.size() << " running, ETA "
               << (interrupt_requested() ? std::string("-") : fmt_seconds(eta)) << std::endl;
    }
  }
  sum.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  write_sweep_results(sw, out, collect_sweep_results(sw, out));
  if (opt.log)
    *opt.log << "sweep '" << sw.name << "' done in " << fmt_seconds(sum.wall_seconds) << ": "
             << sum.ran << " ran, " << sum.skipped << " skipped, " << sum.failed << " failed, "
             << sum.interrupted << " interrupted; results: " << (out / "results.csv").string()
             << std::endl;
  return sum;
}

} // namespace vdw
