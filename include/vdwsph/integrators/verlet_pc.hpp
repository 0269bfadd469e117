// The paper's integrator: velocity Verlet coupled to a predictor-corrector, constant dt (Sec. III).
// The scheme as implemented (docs/integrators.md) for y = (x, v, U), a = dv/dt, e = dU/dt:
//
//   half kick + drift     v*     = v^n + dt/2 a^n
//                         x^n+1  = x^n + dt v*
//   predictor             v~     = v^n + dt a^n,        U~ = U^n + dt e^n
//   evaluation            (a, e)^n+1 = f(x^n+1, v~, U~)
//   corrector             v^n+1  = v* + dt/2 a^n+1,     U^n+1 = U^n + dt/2 (e^n + e^n+1)
//
// One right-hand-side evaluation per step (the end-of-step derivative is reused as a^n), second
// order. The rates a^n, e^n are part of the integrator's state: a restart needs them.
#pragma once

#include "vdwsph/integrators/integrator.hpp"
#include "vdwsph/integrators/integrator_names.hpp"
#include "vdwsph/integrators/sundials_support.hpp"

#include <vector>

namespace vdw {

class VerletPC final : public TimeIntegrator {
public:
  VerletPC(OdeRhs &rhs, std::span<const double> y0, double t0, double dt);

  std::string name() const override { return std::string(integrator_name(Integrator::VerletPC)); }
  void advance(double t_out) override;
  double time() const override { return t0_ + static_cast<double>(step_count_) * dt_; }
  std::span<const double> state() const override {
    return {y_.data(), static_cast<std::size_t>(y_.size())};
  }
  IntegratorStats stats() const override { return stats_; }
  // Bitwise continuation: y, t0, step_count and the rates a^n, e^n are the whole state.
  IntegratorCheckpoint checkpoint() const override;
  void restore(const IntegratorCheckpoint &c) override;

  void step();
  double dt() const { return dt_; }
  std::int64_t step_count() const { return step_count_; }

private:
  OdeRhs &rhs_;
  SundialsContext ctx_;
  SerialVector y_;
  std::vector<double> rate_, next_rate_, trial_; // f at t^n, f at t^n+1, predicted state
  double t0_, dt_;
  std::int64_t step_count_ = 0;
  IntegratorStats stats_;

  void eval(const double *y, double *ydot);
};

} // namespace vdw
