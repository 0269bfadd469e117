#include "vdwsph/rhs.hpp"

#include "vdwsph/pair_loop.hpp"
#include "vdwsph/terms/cohesion.hpp"
#include "vdwsph/terms/density.hpp"
#include "vdwsph/terms/gradient.hpp"
#include "vdwsph/terms/heat_conduction.hpp"
#include "vdwsph/terms/korteweg.hpp"
#include "vdwsph/terms/laplacian.hpp"
#include "vdwsph/terms/stress_force.hpp"
#include "vdwsph/terms/viscous_stress.hpp"

#include <cmath>
#include <sstream>

namespace vdw {

namespace {

[[noreturn]] void fault(std::size_t i, const char* quantity, double value, const char* allowed) {
  std::ostringstream msg;
  msg << "particle " << i << ": " << quantity << " = " << value << " (" << allowed << ")";
  throw PhysicsFault(msg.str());
}

} // namespace

SphRhs::SphRhs(Model model, std::vector<double> mass)
    : model_(std::move(model)), layout_{static_cast<std::ptrdiff_t>(mass.size()), model_.energy},
      mass_(std::move(mass)) {
  fields_.resize(mass_.size());
  radius_.resize(mass_.size());
  x_wrapped_.resize(mass_.size());
  y_wrapped_.resize(mass_.size());
}

void SphRhs::find_neighbors_and_density(const ConstStateView& s) {
  const std::size_t n = mass_.size();
  auto& f = fields_;
  // The state keeps continuous (unwrapped) trajectories; the neighbor search works on copies
  // wrapped into the box.
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    x_wrapped_[i] = model_.box.wrap(s.x[k]);
    y_wrapped_[i] = model_.box.wrap(s.y[k]);
  }
  const std::span<const double> x = x_wrapped_, y = y_wrapped_;

  // Pilot density with h0 (Eq. 10), then the bandwidth factors (Eqs. 23-24).
  grid_.build(model_.box, x, y, model_.h0);
  std::fill(radius_.begin(), radius_.end(), model_.h0);
  grid_.set_radii(radius_);
  build_neighbor_list(model_.box, grid_, x, y, radius_, pilot_pairs_);
  const double h0 = model_.h0;
  gather_pairs<double>(
      pilot_pairs_, [&](double& acc, const Pair& p) { acc += DensitySum::pair(p, mass_[p.j], h0, h0); },
      [&](std::size_t i, double acc) { f.rho_pilot[i] = acc; });

  if (model_.adke.enabled) {
    f.log_geometric_mean = AdaptiveKernel::bandwidth_factors(model_, f.rho_pilot, f.lambda);
  } else {
    std::fill(f.lambda.begin(), f.lambda.end(), 1.0);
    f.log_geometric_mean = 0.0;
  }
  const bool long_range = model_.needs_long_range();
  for (std::size_t i = 0; i < n; ++i) {
    f.h[i] = f.lambda[i] * model_.h0;
    f.H[i] = f.lambda[i] * model_.H0;
    radius_[i] = long_range ? std::max(f.h[i], f.H[i]) : f.h[i];
  }

  // Final pairs reach max(h_ij, H_ij); the short-range terms skip pairs beyond h_ij.
  grid_.set_radii(radius_);
  build_neighbor_list(model_.box, grid_, x, y, radius_, pairs_);
  struct Rho {
    double rho = 0.0, rho_long = 0.0;
  };
  gather_pairs<Rho>(
      pairs_,
      [&](Rho& acc, const Pair& p) {
        acc.rho += DensitySum::pair(p, mass_[p.j], f.h[p.i], f.h[p.j]);
        if (long_range)
          acc.rho_long += DensitySum::pair(p, mass_[p.j], f.H[p.i], f.H[p.j]);
      },
      [&](std::size_t i, const Rho& acc) {
        f.rho[i] = acc.rho;
        f.rho_long[i] = long_range ? acc.rho_long : acc.rho;
      });
}

void SphRhs::evaluate_eos(const ConstStateView& s) {
  const auto& eos = model_.eos;
  auto& f = fields_;
  for (std::size_t i = 0; i < mass_.size(); ++i) {
    const double rho = f.rho[i];
    if (!(rho < eos.rho_max()))
      fault(i, "density", rho, "must stay below close packing 1/beta");
    // The cohesive energy per unit mass is -alpha rho^H (cohesion.hpp), so kB T = U + alpha rho^H.
    double T = model_.T_isothermal;
    if (model_.energy) {
      const double u = s.u[static_cast<Eigen::Index>(i)];
      T = model_.cohesion ? eos.temperature(f.rho_long[i], u) : u / eos.kB;
    }
    if (!std::isfinite(T))
      fault(i, "temperature", T, "must be finite");
    f.T[i] = T;
    f.p_rep[i] = eos.p_repulsive(rho, T);
  }
}

void SphRhs::evaluate_gradients(const ConstStateView& s) {
  auto& f = fields_;
  const bool need_grad_v = model_.viscosity;
  const bool need_grad_T = model_.conduction && model_.energy;
  if (need_grad_v || need_grad_T) {
    struct Acc {
      VectorGradient gv;
      ScalarGradient gT;
    };
    gather_pairs<Acc>(
        pairs_,
        [&](Acc& acc, const Pair& p) {
          const double hij = 0.5 * (f.h[p.i] + f.h[p.j]);
          if (p.r >= hij || p.r == 0.0)
            return;
          const auto g = p.grad_w(hij);
          const double vol = mass_[p.j] / (0.5 * (f.rho[p.i] + f.rho[p.j])); // Eq. 14: m_j/rho_ij
          const auto ii = static_cast<Eigen::Index>(p.i), jj = static_cast<Eigen::Index>(p.j);
          if (need_grad_v)
            acc.gv.add(g, vol, s.vx[jj] - s.vx[ii], s.vy[jj] - s.vy[ii]);
          if (need_grad_T)
            acc.gT.add(g, vol, f.T[p.j] - f.T[p.i]);
        },
        [&](std::size_t i, const Acc& acc) {
          f.dvx_dx[i] = acc.gv.xx;
          f.dvx_dy[i] = acc.gv.xy;
          f.dvy_dx[i] = acc.gv.yx;
          f.dvy_dy[i] = acc.gv.yy;
          f.dT_dx[i] = acc.gT.x;
          f.dT_dy[i] = acc.gT.y;
        });
  }
  if (model_.korteweg) {
    struct Acc {
      ScalarGradient g;
      HessianSum hess;
    };
    gather_pairs<Acc>(
        pairs_,
        [&](Acc& acc, const Pair& p) {
          const double Hij = 0.5 * (f.H[p.i] + f.H[p.j]);
          if (p.r >= Hij || p.r == 0.0)
            return;
          const double vol = mass_[p.j] / f.rho_long[p.j];
          const double drho = f.rho_long[p.j] - f.rho_long[p.i];
          acc.g.add(p.grad_w(Hij), vol, drho);
          acc.hess.add(p, Hij, vol, drho);
        },
        [&](std::size_t i, const Acc& acc) {
          f.drho_dx[i] = acc.g.x;
          f.drho_dy[i] = acc.g.y;
          f.lap_rho[i] = acc.hess.lap;
        });
  }
  const ViscousStress visc{model_.viscosity ? model_.eta : 0.0, model_.viscosity ? model_.zeta : 0.0};
  const KortewegTensor kort{model_.K};
  for (std::size_t i = 0; i < mass_.size(); ++i) {
    const auto st = visc(f.p_rep[i], f.dvx_dx[i], f.dvx_dy[i], f.dvy_dx[i], f.dvy_dy[i]);
    f.sxx[i] = st.xx;
    f.sxy[i] = st.xy;
    f.syy[i] = st.yy;
    if (model_.korteweg) {
      const auto k = kort(f.rho_long[i], f.drho_dx[i], f.drho_dy[i], f.lap_rho[i]);
      f.kxx[i] = k.xx;
      f.kxy[i] = k.xy;
      f.kyy[i] = k.yy;
    }
  }
}

void SphRhs::evaluate_forces(const ConstStateView& s, StateView& d) const {
  const auto& f = fields_;
  const bool energy = model_.energy;
  const bool conduction = model_.conduction && energy;
  const bool cohesion = model_.cohesion;
  const bool korteweg = model_.korteweg;
  const double alpha = model_.eos.alpha;
  const double kappa = model_.kappa;
  auto over_rho2 = [](double sxx, double sxy, double syy, double rho) {
    const double r2 = rho * rho;
    return SymmetricTensor{sxx / r2, sxy / r2, syy / r2};
  };
  struct Acc {
    StressDivergence stress, capillary;
    CohesiveForce cohesive;
    HeatConduction heat;
  };
  gather_pairs<Acc>(
      pairs_,
      [&](Acc& acc, const Pair& p) {
        if (p.r == 0.0)
          return;
        const auto ii = static_cast<Eigen::Index>(p.i), jj = static_cast<Eigen::Index>(p.j);
        const double dvx = s.vx[jj] - s.vx[ii], dvy = s.vy[jj] - s.vy[ii];
        const double m_j = mass_[p.j];
        const double hij = 0.5 * (f.h[p.i] + f.h[p.j]);
        if (p.r < hij) {
          const auto g = p.grad_w(hij);
          acc.stress.add(g, m_j, over_rho2(f.sxx[p.i], f.sxy[p.i], f.syy[p.i], f.rho[p.i]),
                         over_rho2(f.sxx[p.j], f.sxy[p.j], f.syy[p.j], f.rho[p.j]), dvx, dvy,
                         energy);
          if (conduction) {
            const double ri2 = f.rho[p.i] * f.rho[p.i], rj2 = f.rho[p.j] * f.rho[p.j];
            acc.heat.add(g, m_j, -kappa * f.dT_dx[p.i] / ri2, -kappa * f.dT_dy[p.i] / ri2,
                         -kappa * f.dT_dx[p.j] / rj2, -kappa * f.dT_dy[p.j] / rj2);
          }
        }
        if (cohesion || korteweg) {
          const double Hij = 0.5 * (f.H[p.i] + f.H[p.j]);
          if (p.r < Hij) {
            const auto g = p.grad_w(Hij);
            if (cohesion)
              acc.cohesive.add(g, alpha, m_j, dvx, dvy, energy);
            if (korteweg)
              acc.capillary.add(g, m_j,
                                over_rho2(f.kxx[p.i], f.kxy[p.i], f.kyy[p.i], f.rho_long[p.i]),
                                over_rho2(f.kxx[p.j], f.kxy[p.j], f.kyy[p.j], f.rho_long[p.j]),
                                dvx, dvy, false); // Eq. 12 has no Korteweg work term
          }
        }
      },
      [&](std::size_t i, const Acc& acc) {
        const auto ii = static_cast<Eigen::Index>(i);
        d.vx[ii] = acc.stress.ax + acc.cohesive.ax + acc.capillary.ax;
        d.vy[ii] = acc.stress.ay + acc.cohesive.ay + acc.capillary.ay;
        if (energy)
          d.u[ii] = acc.stress.du + acc.cohesive.du + acc.heat.du;
      });
}

void SphRhs::update_fields(const double* y) {
  const ConstStateView s(y, layout_);
  find_neighbors_and_density(s);
  evaluate_eos(s);
  evaluate_gradients(s);
}

void SphRhs::evaluate(double /*t*/, const double* y, double* ydot) {
  ++evaluations_;
  const ConstStateView s(y, layout_);
  StateView d(ydot, layout_);
  update_fields(y);
  d.x = s.vx;
  d.y = s.vy;
  evaluate_forces(s, d);
}

void SphRhs::set_uniform_temperature(double* y, double T0) {
  if (!model_.energy)
    return;
  StateView s(y, layout_);
  find_neighbors_and_density(ConstStateView(y, layout_));
  for (std::size_t i = 0; i < mass_.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    s.u[ii] = model_.cohesion ? model_.eos.internal_energy(fields_.rho_long[i], T0)
                              : model_.eos.kB * T0;
  }
}

} // namespace vdw
