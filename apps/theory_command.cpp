// `vdwsph theory finite-drop`: for each kernel, particle mass m and temperature T, the non-local
// theory of N particles of mass m in the disc of area L^2 (finite_drop_richardson), beside the
// flat binodal. The table of docs/finite_drop_theory.md is this command's output.
#include "theory_command.hpp"

#include "vdwsph/analysis/finite_drop_theory.hpp"
#include "vdwsph/case.hpp"
#include "vdwsph/thermo.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>

void add_theory_command(CLI::App &app, TheoryCommand &cmd) {
  cmd.sub = app.add_subcommand("theory", "exact theory tables");
  auto *fd = cmd.sub->add_subcommand(
      "finite-drop", "non-local mean-field drop of N particles in a disc of area L^2");
  cmd.sub->require_subcommand(1);
  fd->add_option("--N", cmd.N, "number of particles")->check(CLI::PositiveNumber);
  fd->add_option("--L", cmd.L, "side of the periodic square")->check(CLI::PositiveNumber);
  fd->add_option("--K", cmd.K, "gradient coefficient")->check(CLI::NonNegativeNumber);
  fd->add_option("--H", cmd.H, "cohesive range (kernel support)")->check(CLI::PositiveNumber);
  fd->add_option("--dr", cmd.dr, "coarse radial spacing of the Richardson pair (0: H/32)")
      ->check(CLI::NonNegativeNumber);
  fd->add_option("--masses", cmd.masses, "particle masses")->check(CLI::PositiveNumber);
  fd->add_option("--T", cmd.temperatures, "temperatures")->check(CLI::PositiveNumber);
  fd->add_option("--kernel", cmd.kernels, "kernels")->check(CLI::IsMember({"lucy", "wendland-c2"}));
  fd->add_flag(
      "--korteweg-on-rhoH", cmd.korteweg_on_long_range,
      "Korteweg term on rho^H as the dynamics evaluates it (no sigma_s: not a free energy)");
  fd->add_option("--set", cmd.sets, "fluid.kB / fluid.alpha / fluid.beta overrides");
}

int TheoryCommand::run() const {
  const vdw::Case c = vdw::parse_case("", "theory", sets);
  const vdw::Thermodynamics th(c.model.eos);
  const double A = L * L;
  if (dr > 0.25 * H)
    throw vdw::CaseError("--dr = " + std::to_string(dr) +
                         " must be at most H/4 = " + std::to_string(0.25 * H) + " (0: H/32)");
  if (!(std::sqrt(A / 3.141592653589793) >= 2.0 * H))
    throw vdw::CaseError("--L = " + std::to_string(L) +
                         " is too small: the disc of area L^2 must "
                         "have a radius of at least 2 H = " +
                         std::to_string(2.0 * H));
  std::printf("N = %g, L = %g (R_box = %.4f), K = %g%s, H = %g, kB = %g, alpha = %g, beta = %g\n\n",
              N, L, std::sqrt(A / 3.141592653589793), K,
              korteweg_on_long_range ? " (on rho^H)" : "", H, c.model.eos.kB, c.model.eos.alpha,
              c.model.eos.beta);
  std::printf("| kernel | m | T | drop | rho_l | rho_l flat | rho_v | rho_v flat | rho_v/flat - 1 "
              "| p_v | p_coex | R_e | sigma_s | sigma_laplace | note |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string &k : kernels) {
    vdw::FiniteDropOptions o;
    o.kernel = k == "lucy" ? vdw::KernelType::lucy : vdw::KernelType::wendland_c2;
    o.dr = dr;
    o.korteweg_on_long_range = korteweg_on_long_range;
    for (double m : masses)
      for (double T : temperatures) {
        const double M = N * m;
        if (!(M / A < c.model.eos.rho_max())) {
          std::printf("| %s | %g | %g | no | | | | | | | | | | | mean density >= 1/beta |\n",
                      k.c_str(), m, T);
          continue;
        }
        const vdw::FiniteDropRichardson r = vdw::finite_drop_richardson(th, T, K, H, M, A, o);
        const vdw::FiniteDrop &f = r.fine;
        const bool tc = T < c.model.eos.T_critical();
        const double p_coex = tc ? th.binodal(T).p_coex : NAN;
        if (r.drop_exists) {
          const vdw::FiniteDropValues &v = r.value;
          std::printf("| %s | %g | %g | yes | %.5f | %.5f | %.6g | %.6g | %+.1f %% | %.6g | %.6g "
                      "| %.3f | %.4f | %.4f | Richardson error sigma %.1e |\n",
                      k.c_str(), m, T, v.rho_l, f.rho_l_flat, v.rho_v_bulk, f.rho_v_flat,
                      100.0 * (v.rho_v_bulk / f.rho_v_flat - 1.0), v.p_v_bulk, p_coex,
                      v.R_equimolar, v.sigma_tension, v.sigma_laplace,
                      std::isnan(v.sigma_tension) ? r.error.sigma_laplace : r.error.sigma_tension);
        } else {
          std::string why = !r.fine.drop_exists ? f.no_drop_reason : r.coarse.no_drop_reason;
          if (f.converged && f.stable && std::isfinite(f.v.R_equimolar))
            why += " (R_e = " + std::to_string(f.v.R_equimolar).substr(0, 5) + ")";
          std::printf("| %s | %g | %g | no | | %s | | %s | | | %s | | | | %s |\n", k.c_str(), m, T,
                      tc ? std::to_string(f.rho_l_flat).c_str() : "",
                      tc ? std::to_string(f.rho_v_flat).c_str() : "",
                      tc ? std::to_string(p_coex).c_str() : "", why.c_str());
        }
        std::fflush(stdout);
      }
  }
  return 0;
}
