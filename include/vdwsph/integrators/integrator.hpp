// One interface for every time integrator: the state lives in a SUNDIALS serial N_Vector owned by
// the integrator (over MPI ranks: each rank's share, wrapped so that norms span the ranks,
// src/mpi/); `advance` moves it to a target time; statistics are what a numerical analyst
// expects. Back ends differ only in how they step. They advance any OdeRhs (ode_rhs.hpp).
#pragma once

#include "vdwsph/rhs.hpp"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace vdw {

struct IntegratorStats {
  std::int64_t steps = 0;
  std::int64_t rhs_evaluations = 0;
  std::int64_t rejected_steps = 0;       // error-test failures
  std::int64_t convergence_failures = 0; // CVODE: nonlinear iterations that did not converge
  double dt_min = 0.0, dt_max = 0.0, dt_mean = 0.0;
  double wall_seconds = 0.0;     // inside advance()
  double rhs_wall_seconds = 0.0; // inside f(t, y)
};

// Running min / mean / max of the accepted step sizes.
struct StepSizes {
  double min = 0.0, max = 0.0, sum = 0.0;
  std::int64_t n = 0;
  void add(double dt) {
    min = n ? std::min(min, dt) : dt;
    max = n ? std::max(max, dt) : dt;
    sum += dt;
    ++n;
  }
  void fill(IntegratorStats &s) const {
    s.dt_min = min;
    s.dt_max = max;
    s.dt_mean = n ? sum / static_cast<double>(n) : 0.0;
  }
};

// Totals of two stretches of one run (before and after a restart): counts and times add, the
// step-size extrema combine, the mean is weighted by the steps.
inline IntegratorStats combine(const IntegratorStats &a, const IntegratorStats &b) {
  IntegratorStats s = b.steps > 0 ? b : a; // step sizes of a stretch without steps carry no weight
  if (a.steps > 0 && b.steps > 0) {
    s.dt_min = std::min(a.dt_min, b.dt_min);
    s.dt_max = std::max(a.dt_max, b.dt_max);
    s.dt_mean =
        (a.dt_mean * static_cast<double>(a.steps) + b.dt_mean * static_cast<double>(b.steps)) /
        static_cast<double>(a.steps + b.steps);
  }
  s.steps = a.steps + b.steps;
  s.rhs_evaluations = a.rhs_evaluations + b.rhs_evaluations;
  s.rejected_steps = a.rejected_steps + b.rejected_steps;
  s.convergence_failures = a.convergence_failures + b.convergence_failures;
  s.wall_seconds = a.wall_seconds + b.wall_seconds;
  s.rhs_wall_seconds = a.rhs_wall_seconds + b.rhs_wall_seconds;
  return s;
}

// Everything an integrator holds that the continuation of a run depends on, so that a restored
// integrator takes the same steps as the one that wrote it (docs/robustness.md, "Checkpoints and
// restart", says what is restored per back end and what is then bitwise).
struct IntegratorCheckpoint {
  std::string integrator; // name(); restore() refuses another integrator's checkpoint
  double t = 0.0;         // time()
  std::vector<double> y;  // state(), bitwise
  // SUNDIALS: the back end's own current time, which can differ from time() in the last bits at
  // an output time. verlet-pc: the time of step 0 (time() = t0 + step_count dt).
  double internal_t = 0.0;
  std::int64_t step_count = 0; // verlet-pc: steps since internal_t
  double next_dt = 0.0;        // SUNDIALS: the step size the back end would attempt next
  // verlet-pc: the rates (a^n, e^n) the next step starts from. They are f at the predicted state
  // of the previous step, not f(y^n), so they cannot be recomputed from y.
  std::vector<double> rates;
};

class TimeIntegrator {
public:
  virtual ~TimeIntegrator() = default;
  virtual std::string name() const = 0;
  // Advances the state to t_out (fixed-step schemes: to the nearest multiple of dt). Returns early,
  // between two steps, once interrupt_requested() (interrupt.hpp): then time() < t_out.
  virtual void advance(double t_out) = 0;
  virtual double time() const = 0;
  virtual std::span<const double> state() const = 0;
  // Since construction, restore() included (run_case adds the totals of earlier runs).
  virtual IntegratorStats stats() const = 0;

  virtual IntegratorCheckpoint checkpoint() const = 0;
  // Continues from `c` as written by checkpoint() of the same integrator on the same scene.
  // Throws std::invalid_argument naming the mismatch (integrator, state size).
  virtual void restore(const IntegratorCheckpoint &c) = 0;
};

} // namespace vdw
