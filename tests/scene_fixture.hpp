// Shared test scenes: the paper's default drop, perturbed so that no symmetry hides an error
// (jittered lattice, random velocities, non-uniform internal energy).
#pragma once

#include "vdwsph/case.hpp"
#include "vdwsph/initial_conditions.hpp"
#include "vdwsph/rhs.hpp"

#include <random>
#include <string>
#include <vector>

namespace vdw::test {

inline Case default_case(const std::vector<std::string> &overrides = {}) {
  return load_case(std::string(VDWSPH_SOURCE_DIR) + "/cases/default_drop.toml", overrides);
}

struct PerturbedScene {
  Case c;
  InitialState init;
  SphRhs rhs;
};

// A drop on a jittered lattice with random velocities (amplitude v_amp) and temperatures
// T0 (1 +- 0.2): every term of the RHS is active and non-trivial.
inline PerturbedScene perturbed_scene(std::vector<std::string> overrides = {}, double v_amp = 0.3,
                                      std::uint64_t seed = 7) {
  overrides.push_back("lattice.jitter=0.3");
  Case c = default_case(overrides);
  InitialState init = square_lattice(c);
  PerturbedScene s{c, init, SphRhs(c.model, init.mass)};
  s.rhs.set_uniform_temperature(s.init.y.data(), c.T0);
  StateView v(s.init.y.data(), s.rhs.layout());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Eigen::Index i = 0; i < v.x.size(); ++i) {
    v.vx[i] = v_amp * u(rng);
    v.vy[i] = v_amp * u(rng);
    if (v.u.size())
      v.u[i] += 0.2 * c.T0 * c.model.eos.kB * u(rng);
  }
  return s;
}

// ydot = f(0, y) of `rhs`, as a new vector.
inline std::vector<double> rhs_of(SphRhs &rhs, const std::vector<double> &y) {
  std::vector<double> ydot(y.size());
  rhs.evaluate(0.0, y.data(), ydot.data());
  return ydot;
}

} // namespace vdw::test
