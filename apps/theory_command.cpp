// `vdwsph theory finite-drop`: for each kernel, particle mass m and temperature T, the non-local
// theory of N particles of mass m in the disc of area L^2 (finite_drop_richardson), beside the
// flat binodal. The table of docs/finite_drop_theory.md is this command's output.
#include "theory_command.hpp"

#include "vdwsph/analysis/finite_drop_theory.hpp"
#include "vdwsph/analysis/virial_tension.hpp"
#include "vdwsph/case.hpp"
#include "vdwsph/thermo.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

namespace {

// CLI::PositiveNumber lets nan and inf through; the theory needs finite inputs.
CLI::Validator finite_at_least(double lo, bool inclusive, const std::string &what) {
  return CLI::Validator(
      [=](std::string &s) -> std::string {
        double v = 0.0;
        try {
          std::size_t used = 0;
          v = std::stod(s, &used);
          if (used != s.size())
            return "'" + s + "' is not a number";
        } catch (const std::exception &) {
          return "'" + s + "' is not a number";
        }
        if (!std::isfinite(v) || v < lo || (!inclusive && v == lo))
          return "'" + s + "' must be " + what;
        return std::string();
      },
      what);
}

// The keys the theory reads from a case: the equation of state's constants. Every other key
// (kernel, K, mass, lattice) has its own option or does not enter the theory.
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

bool is_eos_key(const std::string &set) {
  const std::string key = set.substr(0, set.find('='));
  return key == "fluid.kB" || key == "fluid.alpha" || key == "fluid.beta";
}

} // namespace

void add_theory_command(CLI::App &app, TheoryCommand &cmd) {
  cmd.sub = app.add_subcommand("theory", "exact theory tables");
  auto *fd = cmd.sub->add_subcommand(
      "finite-drop", "non-local mean-field drop of N particles in a disc of area L^2");
  cmd.sub->require_subcommand(1);
  const CLI::Validator positive = finite_at_least(0.0, false, "finite and > 0");
  fd->add_option("--N", cmd.N, "number of particles (a whole number, 1 to 1e12)")
      ->check(finite_at_least(1.0, true, "a whole number from 1 to 1e12"));
  fd->add_option("--L", cmd.L, "side of the periodic square")->check(positive);
  fd->add_option("--K", cmd.K, "gradient coefficient")
      ->check(finite_at_least(0.0, true, "finite and >= 0"));
  fd->add_option("--H", cmd.H, "cohesive range (kernel support)")->check(positive);
  fd->add_option("--dr", cmd.dr,
                 "coarse radial spacing of the Richardson pair, in [H/256, H/4] (0: H/32)")
      ->check(finite_at_least(0.0, true, "finite and >= 0"));
  fd->add_option("--masses", cmd.masses, "particle masses")->check(positive);
  fd->add_option("--T", cmd.temperatures, "temperatures")->check(positive);
  fd->add_option("--kernel", cmd.kernels, "kernels")->check(CLI::IsMember({"lucy", "wendland-c2"}));
  fd->add_flag(
      "--korteweg-on-rhoH", cmd.korteweg_on_long_range,
      "Korteweg term on rho^H as the dynamics evaluates it (no sigma_s: not a free energy)");
  fd->add_flag("--virial", cmd.virial,
               "append the virial route: D, its Korteweg (K |grad rho|^2) and cohesion parts, "
               "D/(2 pi R_e)");
  fd->add_option("--set", cmd.sets, "fluid.kB / fluid.alpha / fluid.beta overrides");
}

int TheoryCommand::run() const {
  for (const std::string &s : sets)
    if (!is_eos_key(s))
      throw vdw::CaseError("--set '" + s +
                           "': the theory reads only fluid.kB, fluid.alpha and fluid.beta from a "
                           "case; K, H, the masses and the kernel are its own options");
  if (!(N <= 1e12 && N == std::floor(N)))
    throw vdw::CaseError("--N = " + num(N) + " must be a whole number from 1 to 1e12");
  const vdw::Case c = vdw::parse_case("", "theory", sets);
  const vdw::Thermodynamics th(c.model.eos);
  const double A = L * L;
  const double R_box = std::sqrt(A / 3.141592653589793);
  // The library's bound, on the grid it rounds to: dr/2 = R_box/(2 round(R_box/dr)) >= H/512.
  const auto fine_ok = [&] {
    return R_box / (2.0 * std::max(8.0, std::round(R_box / dr))) >= H / 512.0;
  };
  if (dr != 0.0 && !(dr >= H / 256.0 && dr <= 0.25 * H && fine_ok()))
    throw vdw::CaseError("--dr = " + num(dr) + " must be in [H/256, H/4] = [" + num(H / 256.0) +
                         ", " + num(0.25 * H) + "] (0: H/32; H/128 takes minutes)");
  if (!(R_box / (dr == 0.0 ? H / 32.0 : dr) <= 5e5))
    throw vdw::CaseError("--L = " + num(L) +
                         " is too large for the radial grid: R_box/dr (the fine grid twice that) "
                         "must be at most 5e5");
  if (!(R_box >= 2.0 * H))
    throw vdw::CaseError("--L = " + std::to_string(L) +
                         " is too small: the disc of area L^2 must "
                         "have a radius of at least 2 H = " +
                         std::to_string(2.0 * H));
  std::printf("N = %g, L = %g (R_box = %.4f), K = %g%s, H = %g, kB = %g, alpha = %g, beta = %g\n\n",
              N, L, R_box, K, korteweg_on_long_range ? " (on rho^H)" : "", H, c.model.eos.kB,
              c.model.eos.alpha, c.model.eos.beta);
  std::printf("| kernel | m | T | drop | rho_l | rho_l flat | rho_v | rho_v flat | rho_v/flat - 1 "
              "| p_v | p_coex | R_e | sigma_s | sigma_laplace | note |%s\n",
              virial ? " D | D_korteweg | D_cohesion | D/(2 pi R_e) |" : "");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|%s\n",
              virial ? "---|---|---|---|" : "");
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
                      "| %.3f | %.4f | %.4f | Richardson error sigma %.1e |",
                      k.c_str(), m, T, v.rho_l, f.rho_l_flat, v.rho_v_bulk, f.rho_v_flat,
                      100.0 * (v.rho_v_bulk / f.rho_v_flat - 1.0), v.p_v_bulk, p_coex,
                      v.R_equimolar, v.sigma_tension, v.sigma_laplace,
                      std::isnan(v.sigma_tension) ? r.error.sigma_laplace : r.error.sigma_tension);
          if (virial) {
            // Richardson on the pair of grids, as the analysis' finite_drop_theory does.
            const vdw::TheoryAnisotropy a = vdw::theory_anisotropy(r, c.model.eos.alpha);
            std::printf(" %.4f | %.4f | %.4f | %.4f |", a.total, a.korteweg, a.cohesion,
                        a.total / (2.0 * 3.141592653589793 * v.R_equimolar));
          }
          std::printf("\n");
        } else {
          std::string why = !r.fine.drop_exists ? f.no_drop_reason : r.coarse.no_drop_reason;
          if (f.converged && f.stable && std::isfinite(f.v.R_equimolar))
            why += " (R_e = " + std::to_string(f.v.R_equimolar).substr(0, 5) + ")";
          std::printf("| %s | %g | %g | no | | %s | | %s | | | %s | | | | %s |%s\n", k.c_str(), m,
                      T, tc ? std::to_string(f.rho_l_flat).c_str() : "",
                      tc ? std::to_string(f.rho_v_flat).c_str() : "",
                      tc ? std::to_string(p_coex).c_str() : "", why.c_str(),
                      virial ? " | | | |" : "");
        }
        std::fflush(stdout);
      }
  }
  return 0;
}
