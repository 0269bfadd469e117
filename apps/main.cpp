// vdwsph: the command-line driver. It parses arguments and calls the library; no physics here.
//
//   vdwsph run CASE [-o DIR] [--force] [--set section.key=value ...]
//   vdwsph analyze DIR|SNAPSHOT [--json] [--no-plots]
//   vdwsph phase-diagram [--csv] [--T-min T] [-n N] [--set fluid.alpha=...]
//
// Exit status: 0 success, 2 bad input (nothing written), 1 a run or analysis that failed.
#include "vdwsph/analysis/report.hpp"
#include "vdwsph/case.hpp"
#include "vdwsph/integrators/butcher_tables.hpp"
#include "vdwsph/rhs.hpp"
#include "vdwsph/simulation.hpp"
#include "vdwsph/studies/studies.hpp"
#include "vdwsph/thermo.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

namespace {

int run_command(const std::string& case_file, std::string out_dir,
                const std::vector<std::string>& sets, bool force, bool quiet, bool json) {
  const vdw::Case c = vdw::load_case(case_file, sets);
  if (out_dir.empty())
    out_dir = "runs/" + c.name;
  vdw::RunOptions opt;
  opt.out_dir = out_dir;
  opt.force = force;
  opt.log = quiet ? nullptr : &std::cerr;
  std::cerr << "vdwsph run: case '" << c.name << "' (" << case_file << ") -> " << out_dir << "\n";
  const auto summary = vdw::run_case(c, opt);
  const auto& st = summary.stats;
  std::cerr << "finished (" << summary.integrator << "): t = " << summary.t_end << ", "
            << st.steps << " steps (" << st.rejected_steps << " rejected), "
            << st.rhs_evaluations << " RHS evaluations, dt min/mean/max " << st.dt_min << " / "
            << st.dt_mean << " / " << st.dt_max << ", wall " << summary.wall_seconds
            << " s (RHS " << st.rhs_wall_seconds << " s)\n";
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

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"vdwsph: SPH of van der Waals liquid drops with a Korteweg capillary stress"};
  app.require_subcommand(1);

  auto* run = app.add_subcommand("run", "run a case file (TOML)");
  std::string case_file, out_dir;
  std::vector<std::string> sets;
  bool force = false, quiet = false;
  run->add_option("case", case_file, "case file")->required();
  run->add_option("-o,--output", out_dir, "output folder (default runs/<case.name>)");
  run->add_option("--set", sets, "override a case key: section.key=value (repeatable)");
  run->add_flag("--force", force, "write into an existing non-empty output folder");
  run->add_flag("-q,--quiet", quiet, "no progress lines");
  bool run_json = false;
  run->add_flag("--json", run_json, "print run statistics and analysis as JSON on stdout");

  auto* study = app.add_subcommand("study", "integrator studies: convergence, work-precision, stability");
  std::string study_name, study_case = std::string(VDWSPH_SOURCE_DIR) + "/cases/default_drop.toml";
  std::string study_out;
  std::vector<std::string> study_sets;
  bool study_quick = false;
  study->add_option("name", study_name, "convergence | work-precision | stability")
      ->required()
      ->check(CLI::IsMember({"convergence", "work-precision", "stability"}));
  study->add_option("--case", study_case, "case file of the drop");
  study->add_option("-o,--output", study_out, "output folder (default studies/<name>)");
  study->add_option("--set", study_sets, "case key overrides");
  study->add_flag("--quick", study_quick, "reduced study (small drop, short horizon)");

  auto* integrators = app.add_subcommand("integrators", "list the time integrators and ERK tables");

  auto* analyze = app.add_subcommand("analyze", "analyze a run folder (last snapshot) or a snapshot");
  std::string target;
  bool json = false, no_plots = false;
  analyze->add_option("target", target, "run folder or snap_*.h5part")->required();
  analyze->add_flag("--json", json, "print the analysis as JSON on stdout");
  analyze->add_flag("--no-plots", no_plots, "do not write PNG plots");

  auto* phase = app.add_subcommand("phase-diagram", "binodal and spinodal of the vdW fluid");
  bool csv = false;
  double T_min = 0.2;
  int points = 60;
  std::vector<std::string> phase_sets;
  phase->add_flag("--csv", csv, "CSV on stdout (binodal, blank line, spinodal)");
  phase->add_option("--T-min", T_min, "lowest temperature")->check(CLI::PositiveNumber);
  phase->add_option("-n,--points", points, "points per curve")->check(CLI::Range(2, 100000));
  phase->add_option("--set", phase_sets, "fluid.kB / fluid.alpha / fluid.beta overrides");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  try {
    if (*run)
      return run_command(case_file, out_dir, sets, force, quiet, run_json);
    if (*study) {
      vdw::StudyOptions so;
      so.case_file = study_case;
      so.sets = study_sets;
      so.out_dir = study_out.empty() ? "studies/" + study_name : study_out;
      so.quick = study_quick;
      so.log = &std::cerr;
      if (study_name == "convergence")
        vdw::convergence_study(so);
      else if (study_name == "work-precision")
        vdw::work_precision_study(so);
      else
        vdw::stability_study(so);
      return 0;
    }
    if (*integrators) {
      std::cout << "time.integrator = \"verlet-pc\"    velocity Verlet predictor-corrector, order 2, "
                   "fixed step (the paper's)\n"
                   "time.integrator = \"erk\"          ARKODE ERKStep; time.erk_table one of:\n";
      for (const auto& t : vdw::erk_tables())
        std::printf("    %-32s stages %2d  order %d  embedding %s\n", t.name.c_str(), t.stages,
                    t.order, t.embedding_order ? std::to_string(t.embedding_order).c_str()
                                               : "none (fixed step only)");
      std::cout << "  fixed step dt (time.adaptive = false) or adaptive (time.adaptive = true, "
                   "time.rtol, time.atol_*)\n"
                   "time.integrator = \"cvode-adams\"  CVODE Adams-Moulton, fixed-point iteration, "
                   "adaptive\n"
                   "time.integrator = \"cvode-bdf\"    CVODE BDF, Newton + matrix-free GMRES, "
                   "adaptive\n";
      return 0;
    }
    if (*analyze) {
      vdw::ReportOptions ro;
      ro.plots = !no_plots;
      const auto j = vdw::analyze_path(target, ro, json ? nullptr : &std::cout);
      if (json)
        std::cout << j.dump(2) << "\n";
      return 0;
    }
    if (*phase) {
      const vdw::Case c = vdw::parse_case("", "phase-diagram", phase_sets);
      const vdw::Thermodynamics th(c.model.eos);
      if (csv) {
        vdw::write_phase_diagram_csv(std::cout, th, T_min, points);
      } else {
        const auto cp = th.critical_point();
        std::cout << "critical point: T_c = " << cp.T << ", rho_c = " << cp.rho_liquid
                  << ", p_c = " << cp.p_coex << "\n";
        std::cout << "      T   rho_vapor  rho_liquid      p_coex\n";
        for (const auto& b : th.binodal_curve(T_min, 0.999 * cp.T, 12))
          std::printf("%7.4f  %10.6f  %10.6f  %10.6f\n", b.T, b.rho_vapor, b.rho_liquid, b.p_coex);
      }
      return 0;
    }
  } catch (const vdw::CaseError& e) {
    std::cerr << "vdwsph: error: " << e.what() << "\n";
    return 2;
  } catch (const vdw::PhysicsFault& e) {
    std::cerr << "vdwsph: the run stopped: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "vdwsph: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
