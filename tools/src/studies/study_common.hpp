// Shared machinery of the integrator studies (private to tools/src/studies/ and the tests):
//   - the short-horizon trajectory problem: the drop's state at t_a (Verlet-PC from the square),
//     integrated to t_a + T_h by any integrator;
//   - the error norm per state block, e_B = max_i |y_i - y_ref,i|, with |.| the Euclidean length
//     of the particle's 2-vector for positions and velocities and the absolute value for U;
//   - the observed order: least-squares slope of log e against log dt;
//   - small output helpers (CSV numbers, gnuplot).
#pragma once

#include "vdwsph/case.hpp"
#include "vdwsph/integrators/integrator.hpp"
#include "vdwsph/studies/studies.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace vdw::studies {

// The drop a study runs: options.case_file with, under --quick, the small drop below first and
// the user's --set overrides after (so the user has the last word).
Case load_study_case(const StudyOptions &options);

// 100 particles in a 24 x 24 box (H0 = 6.24 <= L/2 = 12): small, still inside the spinodal, so
// it separates like the default drop.
const std::vector<std::string> &quick_case_overrides();

// The starting point of the short-horizon problem.
struct StartState {
  Case c;
  std::vector<double> mass;
  std::vector<double> y;
  double t = 0.0;
  std::int64_t rhs_evaluations = 0; // spent to get there
};

// The square (temperature T0) advanced by Verlet-PC with step dt_prepare to t_a.
StartState prepare_start(const Case &c, double t_a, double dt_prepare);

// An integrator of the study: a TimeSpec (integrator and its keys) and a label.
struct Method {
  std::string label; // "verlet-pc", a table name, "cvode-bdf", ...
  TimeSpec spec;     // integrator, dt / rtol ...
  int nominal_order; // 0 for variable-order methods
};

Method verlet_method(double dt);
Method erk_fixed_method(const std::string &table, double dt);
Method erk_adaptive_method(const std::string &table, double rtol, double atol_scale);
// which: adams | bdf; anderson_depth > 0 (adams only) labels it "cvode-adams-aa<m>".
Method cvode_method(const std::string &which, double rtol, double atol_scale,
                    long anderson_depth = 0);

struct BlockErrors {
  double x = 0.0, v = 0.0, u = 0.0; // NaN when the run failed
  double max() const;
};

struct ShortRun {
  bool ok = false;
  std::string failure; // what stopped it (PhysicsFault, SUNDIALS flag, non-finite state)
  std::vector<double> y;
  std::int64_t rhs_evaluations = 0;
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
};

// Integrates the start state to start.t + horizon with `m`. Failures are caught and reported.
ShortRun run_short(const StartState &start, const TimeSpec &spec, double horizon);

// e_B as in the header comment; all NaN when either state has a non-finite entry.
BlockErrors block_errors(const std::vector<double> &y, const std::vector<double> &y_ref,
                         std::ptrdiff_t n, bool energy);

// The reference trajectory end point and its own error estimate (the same method at twice the
// step, compared with it).
struct Reference {
  std::string table;
  double dt = 0.0;
  std::vector<double> y;
  BlockErrors self_error; // |y(dt) - y(2 dt)|: an upper estimate of the error of y(dt)
  std::int64_t rhs_evaluations = 0;
  double wall_seconds = 0.0;
};
Reference make_reference(const StartState &start, double horizon, const std::string &table,
                         double dt);

// The short-horizon problem of the tests and of `--quick`: the 100-particle drop of case_file at
// t_a = 2 (Verlet-PC, dt = 0.005) and its FEHLBERG_13_7_8 reference over T_h = 1 at step ref_dt.
struct QuickProblem {
  StartState start;
  Reference ref;
};
QuickProblem quick_problem(const std::filesystem::path &case_file, double ref_dt);

// Least-squares slope of log(err) on log(dt) over the points with finite err > floor.
// Returns NaN with fewer than two such points.
double observed_order(const std::vector<double> &dt, const std::vector<double> &err, double floor);

// "%.6g"-style text, "nan" for non-finite values.
std::string num(double v, int digits = 6);

// Writes NAME.gp into dir and runs gnuplot there; returns false (after writing the script) when
// gnuplot fails or is missing.
bool run_gnuplot(const std::filesystem::path &dir, const std::string &name,
                 const std::string &script);

// Writes text to dir/name atomically.
void write_file(const std::filesystem::path &dir, const std::string &name, const std::string &text);

// File-name-safe short name of a method label (letters, digits, '_', '-').
std::string slug(const std::string &label);

// Short table name: "ARKODE_DORMAND_PRINCE_7_4_5" -> "DORMAND_PRINCE_7_4_5".
std::string short_table(const std::string &table);

} // namespace vdw::studies
