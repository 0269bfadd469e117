// SHA-256 digests of ydot and of the derived fields for fixed scenes, to check that a change to the
// RHS engine keeps every bit: build it on two commits and compare the lines (docs/performance.md).
//
//   ydot_digest [SCALE]   (N = 900 SCALE^2 for the perturbed scenes; default 1)
//
// Each scene is evaluated twice: at its state, and at the state moved by 0.02 v (the candidate
// list is then reused, as in a run), and both ydot are digested; the fields of the second call too.
// Only the public API is used, so that the same source builds on any commit.
#include "vdwsph/case.hpp"
#include "vdwsph/initial_conditions.hpp"
#include "vdwsph/io/sha256.hpp"
#include "vdwsph/rhs.hpp"

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <random>
#include <string>
#include <vector>

namespace {

struct Scene {
  std::string name;
  std::vector<std::string> overrides;
  bool perturbed = true;
  bool varied_mass = false;
};

std::string digest(const std::vector<double> &v) {
  vdw::io::Sha256 h;
  h.update(v.data(), v.size() * sizeof(double));
  return h.hex_digest();
}

std::string fields_digest(const vdw::DerivedFields &f) {
  vdw::io::Sha256 h;
  for (const auto *v : {&f.rho_pilot, &f.lambda, &f.h,       &f.H,       &f.rho,     &f.rho_long,
                        &f.T,         &f.p_rep,  &f.dvx_dx,  &f.dvx_dy,  &f.dvy_dx,  &f.dvy_dy,
                        &f.dT_dx,     &f.dT_dy,  &f.drho_dx, &f.drho_dy, &f.lap_rho, &f.sxx,
                        &f.sxy,       &f.syy,    &f.kxx,     &f.kxy,     &f.kyy})
    h.update(v->data(), v->size() * sizeof(double));
  h.update(&f.log_geometric_mean, sizeof f.log_geometric_mean);
  return h.hex_digest();
}

void run(const Scene &sc, int scale) {
  std::vector<std::string> o = sc.overrides;
  if (sc.perturbed) {
    o.push_back("lattice.jitter=0.3");
    o.push_back("lattice.nx=" + std::to_string(30 * scale));
    o.push_back("lattice.ny=" + std::to_string(30 * scale));
    o.push_back("box.L=" + std::to_string(60 * scale));
  }
  const vdw::Case c =
      vdw::load_case(std::string(VDWSPH_SOURCE_DIR) + "/cases/default_drop.toml", o);
  vdw::InitialState init = vdw::square_lattice(c);
  if (sc.varied_mass)
    for (std::size_t i = 0; i < init.mass.size(); ++i)
      init.mass[i] *= 1.0 + 0.1 * static_cast<double>(i % 7) / 7.0;
  vdw::SphRhs rhs(c.model, init.mass);
  rhs.set_uniform_temperature(init.y.data(), c.T0);
  vdw::StateView v(init.y.data(), rhs.layout());
  if (sc.perturbed) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (Eigen::Index i = 0; i < v.x.size(); ++i) {
      v.vx[i] = 0.3 * u(rng);
      v.vy[i] = 0.3 * u(rng);
      if (v.u.size())
        v.u[i] += 0.2 * c.T0 * c.model.eos.kB * u(rng);
    }
  }
  std::vector<double> ydot(init.y.size());
  rhs.evaluate(0.0, init.y.data(), ydot.data());
  const std::string first = digest(ydot);
  for (Eigen::Index i = 0; i < v.x.size(); ++i) {
    v.x[i] += 0.02 * v.vx[i];
    v.y[i] += 0.02 * v.vy[i];
  }
  rhs.evaluate(0.02, init.y.data(), ydot.data());
  std::printf("%-16s N %6td  ydot %s  ydot2 %s  fields %s  builds %lld\n", sc.name.c_str(),
              rhs.layout().n, first.c_str(), digest(ydot).c_str(),
              fields_digest(rhs.fields()).c_str(), static_cast<long long>(rhs.neighbor_builds()));
}

} // namespace

int main(int argc, char **argv) {
  int scale = 1;
  if (argc > 1) {
    char *end = nullptr;
    const long v = std::strtol(argv[1], &end, 10);
    if (argc > 2 || *end != '\0' || v < 1 || v > 64) {
      std::cerr
          << "usage: ydot_digest [SCALE]   SCALE: an integer in [1, 64] (lattice side x SCALE), "
             "got '"
          << argv[1] << "'\n";
      return 2;
    }
    scale = static_cast<int>(v);
  }
  const std::vector<Scene> scenes{
      {"default_drop", {}, false},
      {"all_terms_adke", {}},
      {"fixed_H", {"adke.scale_long_range=false", "adke.lambda_max=2"}},
      {"no_adke", {"adke.enabled=false"}},
      {"no_adke_H0_h0", {"adke.enabled=false", "kernel.H0=3.12"}},
      {"wendland", {"kernel.type=wendland-c2"}},
      {"isothermal", {"terms.energy=false", "terms.korteweg=false"}},
      {"no_conduction", {"terms.conduction=false", "terms.viscosity=false"}},
      {"short_only", {"terms.cohesion=false", "terms.korteweg=false"}},
      {"no_gradients", {"terms.viscosity=false", "terms.conduction=false", "terms.korteweg=false"}},
      {"varied_mass", {}, true, true},
  };
  for (const auto &sc : scenes)
    run(sc, scale);
  return 0;
}
