// SUNDIALS back ends through the same TimeIntegrator interface as Verlet-PC:
//   ErkIntegrator   ARKODE ERKStep, any of the 15 explicit tables, fixed step or adaptive
//   CvodeIntegrator CVODE Adams (fixed-point iteration) or BDF (Newton + matrix-free GMRES)
// Both step one step at a time (ONE_STEP mode with the output time as stop time) so that the
// accepted step sizes are recorded, and both report a failure with the flag's name and the time.
// Tolerances: relative rtol, absolute per state block (positions, velocities, energy).
//
// Checkpoints hold y, the back end's own current time and its next step size. A restore restarts
// the back end there (ERKStepReset / CVodeReInit). Fixed-step ERK then continues bitwise: a fresh
// start evaluates f(y_n) for the first stage, which is what the FSAL reuse of the last stage gives
// (its stage value is y_n+1 bit for bit), and the #311 workaround resets after every step anyway.
// Adaptive ERK loses its error-controller history; CVODE its Nordsieck array and order, which
// the public API cannot set: both restart at the stored step size (CVODE at order 1).
#pragma once

#include "vdwsph/case.hpp"
#include "vdwsph/integrators/integrator.hpp"
#include "vdwsph/integrators/sundials_support.hpp"

#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_nonlinearsolver.h>

#include <exception>
#include <memory>

namespace vdw {

struct SundialsOptions {
  std::string method;    // erk: Butcher table name; cvode: "adams" or "bdf"
  bool adaptive = false; // erk only
  double dt = 0.005;     // fixed step, or the initial step when adaptive
  double rtol = 1e-6;
  double atol_position = 1e-6, atol_velocity = 1e-6, atol_energy = 1e-6;
  long max_steps = 1000000;
  long anderson_depth = 0; // cvode adams: Anderson acceleration of the fixed-point iteration
  VectorWrap wrap;         // empty: serial vectors; src/mpi/: vectors over every rank
};

// Shared plumbing: the N_Vector state, the per-block absolute tolerances, the RHS callback that
// keeps exceptions (PhysicsFault becomes a recoverable failure, so adaptive methods retry).
class SundialsBackend : public TimeIntegrator {
public:
  SundialsBackend(OdeRhs &rhs, std::span<const double> y0, double t0, SundialsOptions options);
  ~SundialsBackend() override;
  double time() const override { return t_; }
  std::span<const double> state() const override {
    return {y_.data(), static_cast<std::size_t>(y_.size())};
  }
  IntegratorStats stats() const override;
  IntegratorCheckpoint checkpoint() const override;
  void restore(const IntegratorCheckpoint &c) override;

  static int rhs_callback(double t, N_Vector y, N_Vector ydot, void *self);

protected:
  OdeRhs &rhs_;
  SundialsContext ctx_;
  SerialVector y_;
  SerialVector abstol_;
  SundialsOptions opt_;
  double t_;
  StepSizes sizes_;
  IntegratorStats stats_;
  std::exception_ptr error_;
  double next_step_ = 0.0; // the step given at our last reset; 0 once the back end has stepped

  template <class OneStep> void step_until(double t_out, OneStep &&one_step);

  // The back end's own current time and next step size, and its restart at (t, y_).
  virtual void internal_time_and_step(double &t, double &h) const = 0;
  virtual void restart_at(double t, double h) = 0;

  // Throws the stored RHS exception or a SundialsError naming the flag and time.
  [[noreturn]] void fail(const char *call, int flag, const char *(*flag_name)(long));
};

class ErkIntegrator final : public SundialsBackend {
public:
  ErkIntegrator(OdeRhs &rhs, std::span<const double> y0, double t0, SundialsOptions options);
  ~ErkIntegrator() override;
  std::string name() const override;
  void advance(double t_out) override;
  IntegratorStats stats() const override;

private:
  void *mem_ = nullptr;
  bool reevaluate_first_stage_ = false;

  void internal_time_and_step(double &t, double &h) const override;
  void restart_at(double t, double h) override;
};

class CvodeIntegrator final : public SundialsBackend {
public:
  CvodeIntegrator(OdeRhs &rhs, std::span<const double> y0, double t0, SundialsOptions options);
  ~CvodeIntegrator() override;
  std::string name() const override {
    return std::string(
        integrator_name(opt_.method == "bdf" ? Integrator::CvodeBdf : Integrator::CvodeAdams));
  }
  void advance(double t_out) override;
  IntegratorStats stats() const override;

private:
  void *mem_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
  SUNNonlinearSolver nls_ = nullptr;

  void internal_time_and_step(double &t, double &h) const override;
  void restart_at(double t, double h) override;
};

// The integrator a case asks for (time.integrator and its keys), starting from y0 at t0.
// `wrap` makes the SUNDIALS back ends' vectors span several ranks (src/mpi/); Verlet-PC, whose
// operations are all entrywise, needs none.
std::unique_ptr<TimeIntegrator> make_integrator(const TimeSpec &spec, OdeRhs &rhs,
                                                std::span<const double> y0, double t0 = 0.0,
                                                const VectorWrap &wrap = {});

} // namespace vdw
