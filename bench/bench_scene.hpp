// The benchmark scene: the default drop (cases/default_drop.toml) scaled at fixed lattice spacing,
// nx = ny = 30 s and L = 60 s, so the liquid fraction of the box and every smoothing length are
// those of the default case; N = 900 s^2. Perturbed as tests/scene_fixture.hpp does (jitter 0.3 of
// the spacing, velocities uniform in +-0.3, U +- 20% of kB T0) so that every term does real work.
//
// Fill::box instead sets L = nx spacing, so that the lattice fills the periodic box (the seam's
// gap is one spacing too): a scene without an edge, whose pairs per particle do not depend on N.
// It separates the code's scaling from the drop's, whose edge holds a share of the particles that
// falls with N (docs/performance.md, "The drop against a box without an edge").
#pragma once

#include "vdwsph/case.hpp"
#include "vdwsph/initial_conditions.hpp"
#include "vdwsph/rhs.hpp"

#include <cstdio>
#include <memory>
#include <random>
#include <string>

namespace vdw::bench {

struct Scene {
  Case c;
  InitialState init;
  std::unique_ptr<SphRhs> rhs;
};

enum class Fill { drop, box };

inline Scene make_scene(int scale, const std::string &kernel = "lucy", Fill fill = Fill::drop) {
  const std::string path = std::string(VDWSPH_SOURCE_DIR) + "/cases/default_drop.toml";
  const Case base = load_case(path);
  const int nx = base.lattice.nx * scale;
  // The lattice's side is computed in case.cpp as nx * spacing; 17 digits give L that product.
  const double L = fill == Fill::box ? nx * base.lattice.spacing : base.model.box.L * scale;
  char box_l[40];
  std::snprintf(box_l, sizeof box_l, "box.L=%.17g", L);
  Scene s;
  s.c = load_case(path, {"lattice.nx=" + std::to_string(nx),
                         "lattice.ny=" + std::to_string(base.lattice.ny * scale), box_l,
                         "lattice.jitter=0.3", "kernel.type=" + kernel});
  s.init = square_lattice(s.c);
  s.rhs = std::make_unique<SphRhs>(s.c.model, s.init.mass);
  s.rhs->set_uniform_temperature(s.init.y.data(), s.c.T0);
  StateView v(s.init.y.data(), s.rhs->layout());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Eigen::Index i = 0; i < v.x.size(); ++i) {
    v.vx[i] = 0.3 * u(rng);
    v.vy[i] = 0.3 * u(rng);
    v.u[i] += 0.2 * s.c.T0 * s.c.model.eos.kB * u(rng);
  }
  return s;
}

} // namespace vdw::bench
