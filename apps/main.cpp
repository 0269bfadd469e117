// vdwsph: the command-line driver. It parses arguments and calls the library; no physics here.
//
//   vdwsph run CASE [-o DIR] [--force] [--set section.key=value ...] [-q] [--json]
//   vdwsph run --restart DIR/checkpoint.h5 [--set time.t_end=... | output.*=...] [-q] [--json]
//   vdwsph sweep SWEEP.toml [-o DIR] [-j JOBS] [--force] [--dry-run]
//                [--report-only [--results CSV]] [--theory]
//   vdwsph sweep SWEEP.toml --list [--json]
//   vdwsph sweep SWEEP.toml --point K|NAME|--shard I/N [-o DIR] [-j JOBS] [--force] [--dry-run]
//   vdwsph study NAME [--case C] [-o DIR] [--set k=v ...] [--quick] [--reanalyze]
//   vdwsph study resolution [CASE] [-o DIR] [--levels 30,40,60] [--mode converging|local-h|paper]
//                           [--set k=v ...] [--report-only]
//   vdwsph analyze DIR|SNAPSHOT [--json] [--no-plots] [--theory] [-o OUT]
//   vdwsph phase-diagram [--csv] [--T-min T] [-n N] [--set fluid.alpha=...]
//   vdwsph theory finite-drop [--N N] [--L L] [--masses m ...] [--T T ...] [--kernel K ...]
//
// Exit status: 0 success, 2 bad input (nothing written), 1 a run or analysis that failed,
// 128 + signal for a run stopped by SIGINT (130) or SIGTERM (143) after writing its checkpoint,
// the shell's convention for a process ended by that signal.
#include "data_files.hpp"
#include "theory_command.hpp"
#include "vdwsph/analysis/report.hpp"
#include "vdwsph/case.hpp"
#include "vdwsph/integrators/butcher_tables.hpp"
#include "vdwsph/integrators/integrator_names.hpp"
#include "vdwsph/interrupt.hpp"
#include "vdwsph/output_folder.hpp"
#include "vdwsph/phase_diagram.hpp"
#include "vdwsph/rhs.hpp"
#include "vdwsph/simulation.hpp"
#include "vdwsph/studies/studies.hpp"
#include "vdwsph/sweep/sweep.hpp"
#include "vdwsph/thermo.hpp"
#ifdef VDWSPH_MPI
#include "mpi/mpi_run.hpp" // -DVDWSPH_MPI=ON: run and --restart over MPI ranks (docs/mpi.md)
#endif

#include <CLI/CLI.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <new>
#include <string>

namespace {

void print_finished(const vdw::RunSummary &summary) {
  const auto &st = summary.stats;
  std::cerr << "finished (" << summary.integrator << "): t = " << summary.t_end << ", " << st.steps
            << " steps (" << st.rejected_steps << " rejected"
            << (st.convergence_failures > 0
                    ? ", " + std::to_string(st.convergence_failures) + " convergence failures"
                    : std::string())
            << "), " << st.rhs_evaluations << " RHS evaluations, dt min/mean/max " << st.dt_min
            << " / " << st.dt_mean << " / " << st.dt_max << ", wall " << summary.wall_seconds
            << " s (RHS " << st.rhs_wall_seconds << " s)\n";
}

// The run's statistics and, when the case asks for it, the analysis of its last snapshot.
int report(const vdw::Case &c, const vdw::RunSummary &summary, const std::string &out_dir,
           bool json) {
  print_finished(summary);
  nlohmann::json out{{"run", vdw::to_json(summary)}};
  if (c.output.analyze) {
    vdw::ReportOptions ro;
    ro.plots = c.output.plots;
    out["analysis"] = vdw::analyze_path(out_dir, ro, json ? &std::cerr : &std::cout);
  }
  if (json)
    std::cout << out.dump(2) << "\n";
  return 0;
}

// A stop request cannot end several ranks at the same step (each polls its own flag): over MPI
// ranks a signal ends the job, and the run continues from its last checkpoint.
void install_signal_handlers() {
#ifdef VDWSPH_MPI
  if (vdw::mpi::world_size() > 1)
    return;
#endif
  vdw::install_signal_handlers();
}

int run_command(const std::string &case_file, std::string out_dir,
                const std::vector<std::string> &sets, bool force, bool quiet, bool json) {
  const vdw::Case c = vdw::load_case(case_file, sets);
  if (out_dir.empty())
    out_dir = "runs/" + c.name;
  // "a/../b" where a does not exist: the system cannot resolve it, and creating it would leave a
  // stray a/ behind. The existing prefix resolved, the rest normalized, is the folder meant.
  const std::filesystem::path requested(out_dir);
  if (std::any_of(requested.begin(), requested.end(), [](const auto &p) { return p == ".."; })) {
    std::error_code ec;
    const auto resolved = std::filesystem::weakly_canonical(requested, ec);
    if (!ec)
      out_dir = resolved.string();
  }
  vdw::RunOptions opt;
  opt.out_dir = out_dir;
  opt.force = force;
  opt.log = quiet ? nullptr : &std::cerr;
  const auto body = [&] {
    std::cerr << "vdwsph run: case '" << c.name << "' (" << case_file << ") -> " << out_dir << "\n";
    install_signal_handlers();
    return report(c, vdw::run_case(c, opt), out_dir, json);
  };
#ifdef VDWSPH_MPI
  return vdw::mpi::run_distributed(c, body);
#else
  return body();
#endif
}

int restart_command(const std::string &checkpoint, const std::vector<std::string> &sets, bool quiet,
                    bool json) {
  const vdw::Restart r = vdw::load_restart(checkpoint, sets);
  vdw::RunOptions opt;
  opt.log = quiet ? nullptr : &std::cerr;
  const std::string dir = r.file.has_parent_path() ? r.file.parent_path().string() : ".";
  const auto body = [&] {
    std::cerr << "vdwsph run: case '" << r.c.name << "' continued from " << r.file.string()
              << " -> " << dir << "\n";
    install_signal_handlers();
    return report(r.c, vdw::resume_case(r, opt), dir, json);
  };
#ifdef VDWSPH_MPI
  return vdw::mpi::run_distributed(r.c, body);
#else
  return body();
#endif
}

int sweep_exit_status(const vdw::SweepSummary &sum) {
  if (sum.interrupted > 0 || vdw::interrupt_requested())
    return 128 + (vdw::interrupt_signal() ? vdw::interrupt_signal() : 2);
  return sum.failed > 0 ? 1 : 0;
}

} // namespace

int main(int argc, char **argv) {
#ifdef VDWSPH_MPI
  vdw::mpi::Environment mpi(&argc, &argv);
#endif
  CLI::App app{"vdwsph: SPH of van der Waals liquid drops with a Korteweg capillary stress"};
  app.require_subcommand(1);

  auto *run = app.add_subcommand("run", "run a case file (TOML)");
  std::string case_file, out_dir;
  std::vector<std::string> sets;
  bool force = false, quiet = false;
  std::string restart;
  auto *case_opt = run->add_option("case", case_file, "case file (not with --restart)");
  auto *restart_opt = run->add_option(
      "--restart", restart, "continue the run of a checkpoint (DIR/checkpoint.h5, or DIR)");
  case_opt->excludes(restart_opt);
  auto *run_out =
      run->add_option("-o,--output", out_dir, "output folder (default runs/<case.name>)");
  run->add_option("--set", sets, "override a case key: section.key=value (repeatable)");
  run->add_flag("--force", force, "write into an existing non-empty output folder");
  run->add_flag("-q,--quiet", quiet, "no progress lines");
  bool run_json = false;
  run->add_flag("--json", run_json, "print run statistics and analysis as JSON on stdout");

  auto *study =
      app.add_subcommand("study", "integrator studies: convergence, work-precision, stability");
  std::string study_name, study_case = default_case_file().string();
  std::string study_out;
  std::vector<std::string> study_sets;
  bool study_quick = false;
  study->add_option("name", study_name, "convergence | work-precision | stability | resolution")
      ->required()
      ->check(CLI::IsMember({"convergence", "work-precision", "stability", "resolution"}));
  std::string study_case_positional;
  auto *study_case_pos =
      study->add_option("case", study_case_positional, "case file of the drop (as --case)");
  auto *study_case_opt =
      study->add_option("--case", study_case, "case file of the drop")->capture_default_str();
  study_case_pos->excludes(study_case_opt);
  std::vector<int> study_levels{30, 40, 60};
  std::string study_mode = "converging";
  std::map<std::string, vdw::ResolutionMode> study_modes;
  for (auto m :
       {vdw::ResolutionMode::converging, vdw::ResolutionMode::local_h, vdw::ResolutionMode::paper})
    study_modes.emplace(vdw::resolution_mode_name(m), m);
  bool study_report_only = false;
  study->add_option("--levels", study_levels, "resolution: lattice sizes nx (nx^2 particles)")
      ->delimiter(',')
      ->capture_default_str();
  study->add_option("--mode", study_mode, "resolution: converging | local-h | paper")
      ->check(CLI::IsMember(study_modes))
      ->capture_default_str();
  study->add_flag("--report-only", study_report_only,
                  "resolution: tabulate the levels that exist, run nothing");
  auto *study_out_opt =
      study->add_option("-o,--output", study_out, "output folder (default studies/<name>)");
  study->add_option("--set", study_sets, "case key overrides");
  study->add_flag("--quick", study_quick, "reduced study (small drop, short horizon)");
  bool study_reanalyze = false;
  study->add_flag("--reanalyze", study_reanalyze,
                  "work-precision: recompute part (b)'s winners from the -o folder, run nothing");

  auto *sweep = app.add_subcommand(
      "sweep",
      "run a sweep file (template + grid): many drops, results.csv and the paper's figures");
  std::string sweep_file, sweep_out;
  int sweep_jobs = -1;
  bool sweep_force = false, sweep_dry = false, sweep_report_only = false;
  sweep->add_option("file", sweep_file, "sweep file (TOML, docs/sweeps.md)")->required();
  auto *sweep_out_opt =
      sweep->add_option("-o,--output", sweep_out, "output folder (default runs/<sweep.name>)");
  sweep->add_option("-j,--jobs", sweep_jobs, "concurrent runs (0: one per core)")
      ->check(CLI::Range(0, 1024));
  sweep->add_flag("--force", sweep_force, "re-run points whose folder holds another case");
  sweep->add_flag("--dry-run", sweep_dry, "list what would run, run nothing");
  sweep->add_flag("--report-only", sweep_report_only,
                  "run nothing: the results table and report from the folders as they are");
  std::string sweep_results;
  sweep->add_option("--results", sweep_results,
                    "with --report-only: the report from this results.csv, not from the folders");
  bool sweep_theory = false;
  sweep->add_flag("--theory", sweep_theory,
                  "also each drop against its finite-drop theory: coexistence.md, .json, .png");
  bool sweep_list = false, sweep_list_json = false;
  std::string sweep_point, sweep_shard;
  sweep->add_flag("--list", sweep_list, "print the points (INDEX<TAB>NAME), run nothing");
  sweep->add_flag("--json", sweep_list_json, "with --list: the points as JSON");
  sweep->add_option("--point", sweep_point,
                    "run this point only (index of --list or name); no results.csv");
  sweep->add_option("--shard", sweep_shard,
                    "run the points with index % N == I only (I/N); no results.csv");

  auto *integrators = app.add_subcommand("integrators", "list the time integrators and ERK tables");

  auto *analyze =
      app.add_subcommand("analyze", "analyze a run folder (last snapshot) or a snapshot");
  std::string target;
  bool json = false, no_plots = false, analyze_theory = false;
  analyze->add_option("target", target, "run folder or snap_*.h5part")->required();
  analyze->add_flag(
      "--theory", analyze_theory,
      "add the finite-drop theory of this drop at its T_l (docs/finite_drop_theory.md)");
  analyze->add_flag("--json", json, "print the analysis as JSON on stdout");
  analyze->add_flag("--no-plots", no_plots, "do not write PNG plots");
  std::string analyze_out;
  analyze->add_option("-o,--output", analyze_out,
                      "write analysis.json, profiles.csv and the plots here (default: the "
                      "snapshot's folder); for the earlier snapshots of a run");

  auto *phase = app.add_subcommand("phase-diagram", "binodal and spinodal of the vdW fluid");
  vdw::PhaseDiagramRequest phase_rq;
  std::string T_min;
  phase->add_flag("--csv", phase_rq.csv, "CSV on stdout (binodal, blank line, spinodal)");
  auto *T_min_opt = phase->add_option(
      "--T-min", T_min, "lowest temperature, in [0.01 T_c, 0.99 T_c] (default 0.2 T_c/(32/27))");
  phase->add_option("-n,--points", phase_rq.points, "points per curve")
      ->check(CLI::Range(2, 100000));
  phase->add_option("--set", phase_rq.sets, "fluid.kB / fluid.alpha / fluid.beta overrides");

  TheoryCommand theory;
  add_theory_command(app, theory);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError &e) {
    // CLI11 reports a mistyped command (or an option before any command) as "A subcommand is
    // required"; name the word instead.
    if (dynamic_cast<const CLI::RequiredError *>(&e) && app.get_subcommands().empty() && argc > 1) {
      std::cerr << "vdwsph: unknown " << (argv[1][0] == '-' ? "option" : "command") << " '"
                << argv[1] << "'; the commands are:";
      for (const auto *sub : app.get_subcommands({}))
        std::cerr << " " << sub->get_name();
      std::cerr << "\nRun with --help for more information.\n";
      return 2;
    }
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  // `-o ''` would otherwise read as "not given" and write into the default folder.
  for (const auto *o : {run_out, study_out_opt, sweep_out_opt})
    if (o->count() > 0 && o->as<std::string>().empty()) {
      std::cerr << "vdwsph: error: -o '': an empty name is not a folder\n";
      return 2;
    }

  try {
#ifdef VDWSPH_MPI
    if (!*run && vdw::mpi::world_size() > 1)
      throw vdw::CaseError("under mpirun only `vdwsph run` (a case or --restart) runs; run the "
                           "other commands without mpirun (docs/mpi.md)");
#endif
    if (*run) {
      if (!restart.empty()) {
        if (!out_dir.empty() || force)
          throw vdw::CaseError("--restart continues in the checkpoint's folder: -o and --force "
                               "do not apply");
        return restart_command(restart, sets, quiet, run_json);
      }
      if (case_file.empty())
        throw vdw::CaseError("run needs a case file, or --restart CHECKPOINT");
      return run_command(case_file, out_dir, sets, force, quiet, run_json);
    }
    if (*study) {
      if (!study_case_positional.empty())
        study_case = study_case_positional;
      if (study_name == "resolution") {
        if (study_quick || study_reanalyze)
          throw vdw::CaseError("--quick and --reanalyze do not apply to the resolution study");
        vdw::ResolutionStudyOptions ro;
        ro.case_file = study_case;
        ro.sets = study_sets;
        ro.out_dir = study_out.empty() ? "studies/resolution" : study_out;
        ro.executable = std::filesystem::read_symlink("/proc/self/exe");
        ro.levels = study_levels;
        ro.mode = study_modes.at(study_mode);
        ro.report_only = study_report_only;
        ro.log = &std::cerr;
        // A level that failed in this call makes the exit status 1, as a failed point does a
        // sweep's; the table is written either way.
        return vdw::resolution_study(ro).value("failed_levels", 0) > 0 ? 1 : 0;
      }
      if (study->count("--levels") || study->count("--mode") || study_report_only)
        throw vdw::CaseError("--levels, --mode and --report-only apply to the resolution study");
      vdw::StudyOptions so;
      so.case_file = study_case;
      so.sets = study_sets;
      so.out_dir = study_out.empty() ? "studies/" + study_name : study_out;
      so.quick = study_quick;
      so.log = &std::cerr;
      if (study_reanalyze) {
        if (study_name != "work-precision")
          throw vdw::CaseError("--reanalyze applies to the work-precision study only");
        vdw::work_precision_reanalyze(so.out_dir, &std::cerr);
        return 0;
      }
      if (study_name == "convergence")
        vdw::convergence_study(so);
      else if (study_name == "work-precision")
        vdw::work_precision_study(so);
      else
        vdw::stability_study(so);
      return 0;
    }
    if (*sweep) {
      if (!sweep_results.empty() && !sweep_report_only)
        throw vdw::CaseError("--results applies with --report-only only");
      const bool point = sweep->count("--point") > 0, shard = sweep->count("--shard") > 0;
      if (point && shard)
        throw vdw::CaseError("--point " + sweep_point + " and --shard " + sweep_shard +
                             ": give one of them (a point, or a share of the points)");
      if ((point || shard) && sweep_report_only)
        throw vdw::CaseError(std::string(point ? "--point" : "--shard") +
                             " runs points and --report-only runs none: give one of them");
      if (sweep_report_only && sweep_dry)
        throw vdw::CaseError("--dry-run writes nothing and --report-only writes the report: give "
                             "one of them");
      if (sweep_list_json && !sweep_list)
        throw vdw::CaseError("--json applies with --list only");
      if (sweep_theory && (point || shard || sweep_dry))
        throw vdw::CaseError("--theory analyzes the gathered points: it does not apply with "
                             "--point, --shard or --dry-run");
      if (sweep_list && (point || shard || sweep_report_only || sweep_dry || sweep_force ||
                         sweep_theory || sweep_jobs >= 0 || !sweep_out.empty()))
        throw vdw::CaseError("--list prints the points and runs nothing: it takes the sweep "
                             "file and --json only");
      const vdw::Sweep sw = vdw::load_sweep(sweep_file);
      if (sweep_list) {
        vdw::write_sweep_list(sw, std::cout, sweep_list_json);
        return 0;
      }
      vdw::SweepOptions so;
      if (point)
        so.only = std::vector<std::size_t>{vdw::find_sweep_point(sw, sweep_point)};
      if (shard)
        so.only = vdw::sweep_shard(sw, sweep_shard);
      so.out_dir = sweep_out.empty() ? "runs/" + sw.name : sweep_out;
      so.executable = std::filesystem::read_symlink("/proc/self/exe");
      so.jobs = sweep_jobs;
      so.force = sweep_force;
      so.dry_run = sweep_dry;
      so.log = &std::cerr;
      vdw::SweepSummary sum;
      if (!sweep_report_only) {
        vdw::install_signal_handlers();
        sum = vdw::run_sweep(sw, so);
        if (sweep_dry)
          return 0;
        // A selection writes its points' folders only: the table is --report-only's.
        if (so.only)
          return sweep_exit_status(sum);
      } else if (std::filesystem::exists(so.out_dir) &&
                 !std::filesystem::is_directory(so.out_dir)) {
        throw vdw::CaseError("-o '" + so.out_dir.string() +
                             "' is not a folder (allowed: the folder the sweep ran in, or with "
                             "--results a folder to create)");
      } else if (sweep_results.empty() && !std::filesystem::is_directory(so.out_dir)) {
        throw vdw::CaseError("--report-only: output folder '" + so.out_dir.string() +
                             "' does not exist: nothing to gather (-o names the folder the "
                             "sweep or its points ran in)");
      }
      vdw::check_not_a_run_folder(so.out_dir, "sweep --report-only");
      if (sweep_results.empty() && !vdw::holds_a_point_folder(sw, so.out_dir))
        throw vdw::CaseError("--report-only: '" + so.out_dir.string() +
                             "' holds none of the folders of sweep '" + sw.name +
                             "'s points: nothing to gather (-o names the folder the sweep or its "
                             "points ran in). Nothing was written");
      // --theory reads the point folders even beside --results: refuse theirs before writing.
      if (sweep_theory)
        vdw::check_point_folders(sw, so.out_dir, "sweep --theory");
      const auto results = sweep_results.empty()
                               ? vdw::collect_sweep_results(sw, so.out_dir)
                               : vdw::read_sweep_results_csv(sw, sweep_results, so.out_dir);
      if (sweep_results.empty())
        vdw::write_sweep_results(sw, so.out_dir, results);
      else
        std::filesystem::create_directories(so.out_dir);
      vdw::write_sweep_report(sw, so.out_dir, results, &std::cerr);
      if (sweep_theory)
        vdw::write_coexistence_report(sw, so.out_dir, &std::cerr);
      return sweep_exit_status(sum);
    }
    if (*integrators) {
      for (const auto &i : vdw::kIntegrators) {
        const std::string quoted = "\"" + std::string(i.name) + "\"";
        std::printf("time.integrator = %-14s %.*s\n", quoted.c_str(),
                    static_cast<int>(i.description.size()), i.description.data());
        switch (i.steps) {
        case vdw::StepControl::Fixed:
          std::cout << "  fixed step time.dt\n";
          break;
        case vdw::StepControl::FixedOrAdaptive:
          std::cout << "  fixed step time.dt (time.adaptive = false) or adaptive "
                       "(time.adaptive = true, time.rtol, time.atol_*)\n";
          break;
        case vdw::StepControl::Adaptive:
          std::cout << "  adaptive (time.rtol, time.atol_*; time.dt is the first step)\n";
          break;
        }
        if (i.id == vdw::Integrator::Erk) {
          std::cout << "  time.erk_table one of:\n";
          for (const auto &t : vdw::erk_tables())
            std::printf("    %-32s stages %2d  order %d  embedding %s\n", t.name.c_str(), t.stages,
                        t.order,
                        t.embedding_order ? std::to_string(t.embedding_order).c_str()
                                          : "none (fixed step only)");
        }
      }
      return 0;
    }
    if (*analyze) {
      vdw::ReportOptions ro;
      ro.plots = !no_plots;
      ro.theory = analyze_theory;
      ro.out_dir = analyze_out;
      if (!analyze_out.empty()) {
        std::error_code ec;
        if (std::filesystem::exists(analyze_out, ec) &&
            !std::filesystem::is_directory(analyze_out, ec))
          throw vdw::CaseError("analyze -o '" + analyze_out +
                               "': not a folder (allowed: a folder, or one to create); nothing "
                               "was written");
      }
      {
        std::error_code ec;
        const std::filesystem::path t(target);
        const std::filesystem::path dir =
            std::filesystem::is_directory(t, ec) ? t : t.parent_path();
        // analysis.json and the plots go into the run's folder: not while a run writes there.
        if (analyze_out.empty())
          vdw::refuse_if_locked(dir);
        // A run that stopped on a physical failure left snapshots up to it: say so beside them.
        std::ifstream stats_file(dir / "run_stats.json");
        const auto stats = nlohmann::json::parse(stats_file, nullptr, false);
        if (stats.is_object() && stats.contains("stopped") && stats["stopped"].is_string())
          std::cerr << "warning: the run in '" << dir.string()
                    << "' did not finish: " << stats["stopped"].get<std::string>() << "\n";
      }
      const auto j = vdw::analyze_path(target, ro, json ? nullptr : &std::cout);
      if (json)
        std::cout << j.dump(2) << "\n";
      return 0;
    }
    if (*theory.sub)
      return theory.run();
    if (*phase) {
      if (T_min_opt->count() > 0)
        phase_rq.T_min = T_min;
      vdw::write_phase_diagram(phase_rq, std::cout);
      return 0;
    }
  } catch (const vdw::RunInterrupted &e) {
    const std::string file = e.summary().checkpoint.string();
    std::cerr << "vdwsph: " << e.what() << "; continue with: vdwsph run --restart " << file << "\n";
    return 128 + e.signal();
  } catch (const vdw::CaseError &e) {
    std::cerr << "vdwsph: error: " << e.what() << "\n";
    return 2;
  } catch (const vdw::PhysicsFault &e) {
    std::cerr << "vdwsph: the run stopped: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc &) {
    std::cerr << "vdwsph: error: out of memory: the run needed more memory than the system "
                 "gave it (docs/robustness.md, \"Limits of a run\")\n";
    return 1;
  } catch (const std::exception &e) {
    std::cerr << "vdwsph: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
