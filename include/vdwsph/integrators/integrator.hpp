// One interface for every time integrator: the state lives in a SUNDIALS serial N_Vector owned by
// the integrator; `advance` moves it to a target time; statistics are what a numerical analyst
// expects. Back ends differ only in how they step.
#pragma once

#include "vdwsph/rhs.hpp"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace vdw {

struct IntegratorStats {
  std::int64_t steps = 0;
  std::int64_t rhs_evaluations = 0;
  std::int64_t rejected_steps = 0;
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
  void fill(IntegratorStats& s) const {
    s.dt_min = min;
    s.dt_max = max;
    s.dt_mean = n ? sum / static_cast<double>(n) : 0.0;
  }
};

class TimeIntegrator {
public:
  virtual ~TimeIntegrator() = default;
  virtual std::string name() const = 0;
  // Advances the state to t_out (fixed-step schemes: to the nearest multiple of dt).
  virtual void advance(double t_out) = 0;
  virtual double time() const = 0;
  virtual std::span<const double> state() const = 0;
  virtual IntegratorStats stats() const = 0;
};

} // namespace vdw
