#include "vdwsph/integrators/sundials_integrators.hpp"

#include "vdwsph/integrators/butcher_tables.hpp"
#include "vdwsph/integrators/verlet_pc.hpp"
#include "vdwsph/interrupt.hpp"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <sunlinsol/sunlinsol_spgmr.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <chrono>
#include <cmath>
#include <sstream>

namespace vdw {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
const char *erk_flag_name(long f) { return ERKStepGetReturnFlagName(f); }
const char *cvode_flag_name(long f) { return CVodeGetReturnFlagName(f); }
} // namespace

SundialsBackend::SundialsBackend(OdeRhs &rhs, std::span<const double> y0, double t0,
                                 SundialsOptions options)
    : rhs_(rhs), y_(static_cast<long>(y0.size()), ctx_, options.wrap),
      abstol_(static_cast<long>(y0.size()), ctx_, options.wrap), opt_(std::move(options)), t_(t0) {
  if (static_cast<std::ptrdiff_t>(y0.size()) != rhs.layout().size())
    throw std::invalid_argument("integrator: state size does not match the scene");
  std::copy(y0.begin(), y0.end(), y_.data());
  StateView tol(abstol_.data(), rhs.layout());
  tol.x.setConstant(opt_.atol_position);
  tol.y.setConstant(opt_.atol_position);
  tol.vx.setConstant(opt_.atol_velocity);
  tol.vy.setConstant(opt_.atol_velocity);
  if (rhs.layout().energy)
    tol.u.setConstant(opt_.atol_energy);
}

SundialsBackend::~SundialsBackend() = default;

int SundialsBackend::rhs_callback(double t, N_Vector y, N_Vector ydot, void *self) {
  auto *b = static_cast<SundialsBackend *>(self);
  const auto start = Clock::now();
  try {
    b->rhs_.evaluate(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    b->stats_.rhs_wall_seconds += seconds_since(start);
    return 0;
  } catch (const PhysicsFault &) {
    b->error_ = std::current_exception();
    return 1; // recoverable: an adaptive method retries with a smaller step
  } catch (...) {
    b->error_ = std::current_exception();
    return -1;
  }
}

void SundialsBackend::fail(const char *call, int flag, const char *(*flag_name)(long)) {
  if (error_) {
    try {
      std::rethrow_exception(error_);
    } catch (const PhysicsFault &e) {
      std::ostringstream m;
      m << "t = " << t_ << ": " << e.what() << " (" << call << ": " << flag_name(flag) << ")";
      throw PhysicsFault(m.str());
    }
  }
  std::ostringstream m;
  m << call << " failed at t = " << t_ << ": " << flag_name(flag) << " (" << flag << ")";
  throw SundialsError(m.str());
}

// One accepted step per call of `one_step` (which advances t_ and returns the step size), with
// the output time as stop time, until t_out; then t_ is t_out exactly. An interrupt request ends
// the loop between steps, t_ then stays the back end's time. The back ends are driven one step at
// a time, so their own step limit (Set*MaxNumSteps, per solver call) never binds: time.max_steps
// is counted here, per call, that is per output interval.
template <class OneStep> void SundialsBackend::step_until(double t_out, OneStep &&one_step) {
  const auto start = Clock::now();
  const auto reached = [&] { return !(t_ < t_out * (1.0 - 1e-14) - 1e-300); };
  long taken = 0;
  while (!reached() && !interrupt_requested()) {
    if (taken >= opt_.max_steps) {
      stats_.wall_seconds += seconds_since(start);
      std::ostringstream m;
      m.precision(10);
      m << "time.max_steps = " << opt_.max_steps
        << " steps taken in the output interval without reaching its end t = " << t_out
        << " (at t = " << t_ << "); raise time.max_steps, or shorten output.diagnostics_every";
      throw SundialsError(m.str());
    }
    sizes_.add(one_step());
    ++taken;
  }
  if (reached())
    t_ = std::max(t_, t_out);
  stats_.wall_seconds += seconds_since(start);
}

IntegratorCheckpoint SundialsBackend::checkpoint() const {
  IntegratorCheckpoint c;
  c.integrator = name();
  c.t = t_;
  c.y.assign(y_.data(), y_.data() + y_.size());
  internal_time_and_step(c.internal_t, c.next_dt);
  return c;
}

void SundialsBackend::restore(const IntegratorCheckpoint &c) {
  if (c.integrator != name())
    throw std::invalid_argument(name() + ": cannot continue from a checkpoint of integrator '" +
                                c.integrator + "'");
  if (c.y.size() != static_cast<std::size_t>(y_.size()))
    throw std::invalid_argument(name() + ": checkpoint has " + std::to_string(c.y.size()) +
                                " state entries; the scene needs " + std::to_string(y_.size()));
  if (!std::isfinite(c.internal_t) || !(c.next_dt > 0.0) || !std::isfinite(c.next_dt))
    throw std::invalid_argument(name() + ": checkpoint has internal time " +
                                std::to_string(c.internal_t) + " and next step " +
                                std::to_string(c.next_dt) + "; need finite values, step > 0");
  std::copy(c.y.begin(), c.y.end(), y_.data());
  t_ = c.t;
  error_ = nullptr;
  restart_at(c.internal_t, c.next_dt);
}

IntegratorStats SundialsBackend::stats() const {
  IntegratorStats s = stats_;
  sizes_.fill(s);
  return s;
}

// ---------------------------------------------------------------------------- ERKStep

ErkIntegrator::ErkIntegrator(OdeRhs &rhs, std::span<const double> y0, double t0,
                             SundialsOptions options)
    : SundialsBackend(rhs, y0, t0, std::move(options)) {
  const auto &table = erk_table(opt_.method);
  if (opt_.adaptive && table.embedding_order == 0)
    throw std::invalid_argument(table.name + " has no embedding: adaptive stepping needs one");
  reevaluate_first_stage_ = table.last_stage_not_fsal;
  mem_ = ERKStepCreate(&SundialsBackend::rhs_callback, t0, y_.get(), ctx_.get());
  if (!mem_)
    throw SundialsError("ERKStepCreate failed");
  auto check = [](int flag, const char *call) { check_sundials(flag, call, erk_flag_name); };
  check(ERKStepSetUserData(mem_, static_cast<SundialsBackend *>(this)), "ERKStepSetUserData");
  check(ERKStepSetTableName(mem_, table.name.c_str()), "ERKStepSetTableName");
  check(ERKStepSetMaxNumSteps(mem_, opt_.max_steps), "ERKStepSetMaxNumSteps");
  if (opt_.adaptive) {
    check(ERKStepSVtolerances(mem_, opt_.rtol, abstol_.get()), "ERKStepSVtolerances");
    check(ERKStepSetInitStep(mem_, opt_.dt), "ERKStepSetInitStep");
  } else {
    check(ERKStepSetFixedStep(mem_, opt_.dt), "ERKStepSetFixedStep");
  }
}

ErkIntegrator::~ErkIntegrator() { ERKStepFree(&mem_); }

std::string ErkIntegrator::name() const {
  return "erk:" + opt_.method + (opt_.adaptive ? " (adaptive)" : " (fixed step)");
}

void ErkIntegrator::advance(double t_out) {
  if (t_out <= t_)
    return;
  check_sundials(ERKStepSetStopTime(mem_, t_out), "ERKStepSetStopTime", erk_flag_name);
  step_until(t_out, [&] {
    const int flag = ERKStepEvolve(mem_, t_out, y_.get(), &t_, ARK_ONE_STEP);
    if (flag < 0)
      fail("ERKStepEvolve", flag, erk_flag_name);
    double h = 0.0;
    ERKStepGetLastStep(mem_, &h);
    next_step_ = 0.0; // ARKODE's own proposal holds, unless reset below
    if (reevaluate_first_stage_) {
      // SUNDIALS 6.4 would start the next step from the last stage's f, which is not f(y_n+1)
      // for this table (issue #311). A reset makes it evaluate f(y_n+1): the textbook method,
      // one RHS evaluation per step more, as the table's stage count says.
      double h_next = opt_.dt;
      ERKStepGetCurrentStep(mem_, &h_next);
      check_sundials(ERKStepReset(mem_, t_, y_.get()), "ERKStepReset", erk_flag_name);
      next_step_ = h_next;
      if (opt_.adaptive)
        check_sundials(ERKStepSetInitStep(mem_, h_next), "ERKStepSetInitStep", erk_flag_name);
      check_sundials(ERKStepSetStopTime(mem_, t_out), "ERKStepSetStopTime", erk_flag_name);
    }
    return h;
  });
}

void ErkIntegrator::internal_time_and_step(double &t, double &h) const {
  check_sundials(ERKStepGetCurrentTime(mem_, &t), "ERKStepGetCurrentTime", erk_flag_name);
  check_sundials(ERKStepGetCurrentStep(mem_, &h), "ERKStepGetCurrentStep", erk_flag_name);
  if (next_step_ > 0.0)
    h = next_step_; // since our last reset ARKODE has not stepped: the step it was given
  if (!(h > 0.0))
    h = opt_.dt; // no step taken yet: the step a fresh start uses
}

void ErkIntegrator::restart_at(double t, double h) {
  check_sundials(ERKStepReset(mem_, t, y_.get()), "ERKStepReset", erk_flag_name);
  next_step_ = h;
  if (opt_.adaptive) // fixed step: ERKStepSetFixedStep survives the reset
    check_sundials(ERKStepSetInitStep(mem_, h), "ERKStepSetInitStep", erk_flag_name);
}

IntegratorStats ErkIntegrator::stats() const {
  IntegratorStats s = SundialsBackend::stats();
  long steps = 0, nfe = 0, fails = 0;
  ERKStepGetNumSteps(mem_, &steps);
  ERKStepGetNumRhsEvals(mem_, &nfe);
  ERKStepGetNumErrTestFails(mem_, &fails);
  s.steps = steps;
  s.rhs_evaluations = nfe;
  s.rejected_steps = fails;
  return s;
}

// ---------------------------------------------------------------------------- CVODE

CvodeIntegrator::CvodeIntegrator(OdeRhs &rhs, std::span<const double> y0, double t0,
                                 SundialsOptions options)
    : SundialsBackend(rhs, y0, t0, std::move(options)) {
  const bool bdf = opt_.method == "bdf";
  if (!bdf && opt_.method != "adams")
    throw std::invalid_argument("cvode: method must be adams or bdf, got '" + opt_.method + "'");
  mem_ = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, ctx_.get());
  if (!mem_)
    throw SundialsError("CVodeCreate failed");
  auto check = [](int flag, const char *call) { check_sundials(flag, call, cvode_flag_name); };
  check(CVodeInit(mem_, &SundialsBackend::rhs_callback, t0, y_.get()), "CVodeInit");
  check(CVodeSetUserData(mem_, static_cast<SundialsBackend *>(this)), "CVodeSetUserData");
  check(CVodeSVtolerances(mem_, opt_.rtol, abstol_.get()), "CVodeSVtolerances");
  check(CVodeSetMaxNumSteps(mem_, opt_.max_steps), "CVodeSetMaxNumSteps");
  check(CVodeSetInitStep(mem_, opt_.dt), "CVodeSetInitStep");
  if (bdf) {
    // Newton iteration with matrix-free GMRES: Jacobian-vector products by difference quotients.
    ls_ = SUNLinSol_SPGMR(y_.get(), SUN_PREC_NONE, 0, ctx_.get());
    if (!ls_)
      throw SundialsError("SUNLinSol_SPGMR failed");
    check(CVodeSetLinearSolver(mem_, ls_, nullptr), "CVodeSetLinearSolver");
  } else {
    // Adams for non-stiff problems: fixed-point iteration, no linear solver. Anderson acceleration
    // (depth m > 0) mixes the last m iterates; on the default drop m = 1 removes the convergence
    // failures that each cut a step by 4 (docs/integrator_studies.md).
    nls_ = SUNNonlinSol_FixedPoint(y_.get(), static_cast<int>(opt_.anderson_depth), ctx_.get());
    if (!nls_)
      throw SundialsError("SUNNonlinSol_FixedPoint failed");
    check(CVodeSetNonlinearSolver(mem_, nls_), "CVodeSetNonlinearSolver");
  }
}

CvodeIntegrator::~CvodeIntegrator() {
  CVodeFree(&mem_);
  if (ls_)
    SUNLinSolFree(ls_);
  if (nls_)
    SUNNonlinSolFree(nls_);
}

void CvodeIntegrator::advance(double t_out) {
  if (t_out <= t_)
    return;
  check_sundials(CVodeSetStopTime(mem_, t_out), "CVodeSetStopTime", cvode_flag_name);
  step_until(t_out, [&] {
    const int flag = CVode(mem_, t_out, y_.get(), &t_, CV_ONE_STEP);
    if (flag < 0)
      fail("CVode", flag, cvode_flag_name);
    next_step_ = 0.0;
    double h = 0.0;
    CVodeGetLastStep(mem_, &h);
    return h;
  });
}

void CvodeIntegrator::internal_time_and_step(double &t, double &h) const {
  check_sundials(CVodeGetCurrentTime(mem_, &t), "CVodeGetCurrentTime", cvode_flag_name);
  check_sundials(CVodeGetCurrentStep(mem_, &h), "CVodeGetCurrentStep", cvode_flag_name);
  if (next_step_ > 0.0)
    h = next_step_; // no step since the restore: the step CVODE was given
  if (!(h > 0.0))
    h = opt_.dt; // no step taken yet: the step a fresh start uses
}

void CvodeIntegrator::restart_at(double t, double h) {
  // The Nordsieck history and the order are lost: CVODE starts again at order 1 with step h.
  check_sundials(CVodeReInit(mem_, t, y_.get()), "CVodeReInit", cvode_flag_name);
  check_sundials(CVodeSetInitStep(mem_, h), "CVodeSetInitStep", cvode_flag_name);
  next_step_ = h;
}

IntegratorStats CvodeIntegrator::stats() const {
  IntegratorStats s = SundialsBackend::stats();
  long steps = 0, nfe = 0, fails = 0, nfe_ls = 0, conv_fails = 0;
  CVodeGetNumSteps(mem_, &steps);
  CVodeGetNumRhsEvals(mem_, &nfe);
  CVodeGetNumErrTestFails(mem_, &fails);
  CVodeGetNumNonlinSolvConvFails(mem_, &conv_fails);
  if (ls_)
    CVodeGetNumLinRhsEvals(mem_, &nfe_ls);
  s.steps = steps;
  s.rhs_evaluations = nfe + nfe_ls;
  s.rejected_steps = fails;
  s.convergence_failures = conv_fails;
  return s;
}

// ---------------------------------------------------------------------------- factory

std::unique_ptr<TimeIntegrator> make_integrator(const TimeSpec &spec, OdeRhs &rhs,
                                                std::span<const double> y0, double t0,
                                                const VectorWrap &wrap) {
  SundialsOptions o;
  o.dt = spec.dt;
  o.rtol = spec.rtol;
  o.atol_position = spec.atol_position;
  o.atol_velocity = spec.atol_velocity;
  o.atol_energy = spec.atol_energy;
  o.max_steps = spec.max_steps;
  o.anderson_depth = spec.anderson_depth;
  o.wrap = wrap;
  switch (spec.integrator) {
  case Integrator::VerletPC:
    return std::make_unique<VerletPC>(rhs, y0, t0, spec.dt);
  case Integrator::Erk:
    o.method = spec.erk_table;
    o.adaptive = spec.adaptive;
    return std::make_unique<ErkIntegrator>(rhs, y0, t0, o);
  case Integrator::CvodeAdams:
  case Integrator::CvodeBdf:
    o.method = spec.integrator == Integrator::CvodeAdams ? "adams" : "bdf";
    return std::make_unique<CvodeIntegrator>(rhs, y0, t0, o);
  }
  throw std::invalid_argument("make_integrator: no back end for time.integrator = '" +
                              std::string(integrator_name(spec.integrator)) + "'");
}

} // namespace vdw
