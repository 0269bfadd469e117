#include "vdwsph/integrators/verlet_pc.hpp"

#include "vdwsph/interrupt.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace vdw {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
} // namespace

VerletPC::VerletPC(OdeRhs &rhs, std::span<const double> y0, double t0, double dt)
    : rhs_(rhs), y_(static_cast<long>(y0.size()), ctx_), rate_(y0.size()), next_rate_(y0.size()),
      trial_(y0.size()), t0_(t0), dt_(dt) {
  if (!(dt > 0.0))
    throw std::invalid_argument("verlet-pc: dt must be > 0");
  if (static_cast<std::ptrdiff_t>(y0.size()) != rhs.layout().size())
    throw std::invalid_argument("verlet-pc: state size does not match the scene");
  std::copy(y0.begin(), y0.end(), y_.data());
  eval(y_.data(), rate_.data());
  stats_.dt_min = stats_.dt_max = stats_.dt_mean = dt;
}

void VerletPC::eval(const double *y, double *ydot) {
  const auto t = Clock::now();
  rhs_.evaluate(time(), y, ydot);
  stats_.rhs_wall_seconds += seconds_since(t);
  ++stats_.rhs_evaluations;
}

void VerletPC::step() {
  const auto &L = rhs_.layout();
  StateView y(y_.data(), L);
  StateView trial(trial_.data(), L);
  const ConstStateView a(rate_.data(), L); // a.vx = dvx/dt, a.u = dU/dt at t^n
  const double dt = dt_, half = 0.5 * dt;

  // Half kick and drift; positions are final for this step.
  trial.vx = y.vx + half * a.vx;
  trial.vy = y.vy + half * a.vy;
  y.x += dt * trial.vx;
  y.y += dt * trial.vy;
  trial.x = y.x;
  trial.y = y.y;
  // Predictor for the velocity-dependent (viscous) and energy terms at t^n+1.
  y.vx = trial.vx; // y.v now holds v*
  y.vy = trial.vy;
  trial.vx = y.vx + half * a.vx;
  trial.vy = y.vy + half * a.vy;
  if (L.energy)
    trial.u = y.u + dt * a.u;

  eval(trial_.data(), next_rate_.data());
  const ConstStateView b(next_rate_.data(), L);

  // Corrector.
  y.vx += half * b.vx;
  y.vy += half * b.vy;
  if (L.energy)
    y.u += half * (a.u + b.u);
  rate_.swap(next_rate_);
  ++step_count_;
  ++stats_.steps;
}

void VerletPC::advance(double t_out) {
  const auto t = Clock::now();
  const auto target = static_cast<std::int64_t>(std::llround((t_out - t0_) / dt_));
  while (step_count_ < target && !interrupt_requested())
    step();
  stats_.wall_seconds += seconds_since(t);
}

IntegratorCheckpoint VerletPC::checkpoint() const {
  IntegratorCheckpoint c;
  c.integrator = name();
  c.t = time();
  c.y.assign(y_.data(), y_.data() + y_.size());
  c.internal_t = t0_;
  c.step_count = step_count_;
  c.rates = rate_;
  return c;
}

void VerletPC::restore(const IntegratorCheckpoint &c) {
  if (c.integrator != name())
    throw std::invalid_argument("verlet-pc: cannot continue from a checkpoint of integrator '" +
                                c.integrator + "'");
  const auto n = static_cast<std::size_t>(y_.size());
  if (c.y.size() != n || c.rates.size() != n)
    throw std::invalid_argument("verlet-pc: checkpoint has " + std::to_string(c.y.size()) +
                                " state and " + std::to_string(c.rates.size()) +
                                " rate entries; the scene needs " + std::to_string(n));
  if (c.step_count < 0)
    throw std::invalid_argument("verlet-pc: checkpoint step count " + std::to_string(c.step_count) +
                                " is negative");
  std::copy(c.y.begin(), c.y.end(), y_.data());
  rate_ = c.rates;
  t0_ = c.internal_t;
  step_count_ = c.step_count;
}

} // namespace vdw
