// Analysis of one snapshot of an equilibrating drop (paper Sec. IV): center, radial profiles,
// bulk liquid and vapor states, equimolar radius, Young-Laplace surface tension, and the vdW
// coexistence values the measured states should be compared with.
//
//   Equimolar radius, 2D (Eq. 27):   R^2 = -1/(rho_l - rho_v) ∫_0^∞ r^2 (drho/dr) dr
//     evaluated by parts on the shell profile (boundary term dropped, see docs/analysis.md):
//                                    R^2 = 1/(rho_l - rho_v) Σ_i (r_{i+1}^2 - r_i^2)(rho_i - rho_v)
//     cross-check by mass counting:  pi R^2 (rho_l - rho_v) = M(r < r_max) - rho_v pi r_max^2
//   Young-Laplace (Eq. 26):          the paper prints p_l - p_v = 2 sigma / R, the 3D form; a
//     circle has one curvature 1/R, so in 2D p_l - p_v = sigma / R. Both are reported:
//                                    sigma = R (p_l - p_v),  sigma_paper_eq26 = R (p_l - p_v) / 2.
//   Liquid at the Laplace pressure:  rho_l(p_l, T_l) on the liquid branch of the isotherm, and its
//     linearisation about coexistence rho_l,b (1 + kappa_T (p_l - p_coex)),
//     kappa_T = (1/rho)(drho/dp)_T.
#pragma once

#include "vdwsph/snapshot.hpp"
#include "vdwsph/thermo.hpp"

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace vdw {

struct AnalysisOptions {
  double shell_width = 0.5; // dr of the concentric shells
  // Outer edge of the profile; default L/2, the largest radius whose circle does not wrap.
  std::optional<double> r_max;
  // Radius of the central circle that defines the liquid state. Default: the larger of
  // liquid_radius_fraction * R_equimolar and the radius that holds min_liquid_particles.
  std::optional<double> r_liquid;
  double liquid_radius_fraction = 0.35;
  int min_liquid_particles = 10;
  // Far ring that defines the vapor state. Default [L/2 - 3, L/2 - 1]: inside L/2, so it does not
  // wrap onto itself through the periodic boundary.
  std::optional<double> vapor_r_inner;
  std::optional<double> vapor_r_outer;
  int min_vapor_particles = 5; // fewer in the ring: vapor reported absent
  // Inner radius of the vapor counted by mass, rho_v = M(r >= r_c) / (L^2 - pi r_c^2). Default:
  // R_equimolar plus the mean long range H of the vapor ring's particles (the interface's
  // non-local tail has decayed over about one range), at most vapor_r_inner.
  std::optional<double> vapor_count_r_inner;
};

// One concentric shell [r_mid - dr/2, r_mid + dr/2); means are over the particles in it (NaN when
// count == 0).
struct ProfileRow {
  double r_mid;
  std::size_t count;
  double rho, p, T;
};

// Particle averages over a region with the standard errors of the means (sample standard deviation
// / sqrt(n); NaN for n < 2).
struct PhaseAverage {
  std::size_t count = 0;
  double rho = 0.0, rho_err = 0.0;
  double p = 0.0, p_err = 0.0;
  double T = 0.0, T_err = 0.0;
};

struct DropAnalysis {
  double time = 0.0;
  double box_length = 0.0;
  std::size_t n_particles = 0;

  // Center of mass of the liquid, in [0, L).
  double center_x = 0.0, center_y = 0.0;
  // Particles with rho above this (midway between the largest and smallest particle density)
  // count as liquid for the center refinement.
  double rho_liquid_threshold = 0.0;

  double shell_width = 0.0;
  std::vector<ProfileRow> profile;

  double r_liquid = 0.0; // radius of the central circle used
  PhaseAverage liquid;
  double vapor_r_inner = 0.0, vapor_r_outer = 0.0;
  bool vapor_present = false;
  PhaseAverage vapor; // all NaN (count kept) when !vapor_present

  // Eq. 27 from the profile, and from counting particle masses. With no vapor, rho_v = 0 is used.
  double R_equimolar = 0.0;
  double R_equimolar_mass = 0.0;
  // r_max^2 (rho(r_max) - rho_v)/(rho_l - rho_v): the by-parts boundary term left out of
  // R_equimolar^2 (rho(r_max) from the outermost non-empty shell); should be ~0.
  double R2_boundary_term = 0.0;

  double delta_p = 0.0;          // p_l - p_v (NaN without vapor)
  double sigma = 0.0;            // R (p_l - p_v), 2D Young-Laplace
  double sigma_err = 0.0;        // from the standard errors of p_l and p_v (R held fixed)
  double sigma_paper_eq26 = 0.0; // R (p_l - p_v) / 2, Eq. 26 as printed

  // The vapor by mass count (no kernel sum): particles at r >= r_c over the box area outside
  // the circle r_c. NaN when r_c is not in (0, L/2].
  double vapor_count_r_inner = 0.0;
  double rho_vapor_count = 0.0;
  // Young-Laplace with the pressure the momentum equation uses: the repulsive pressure at rho and
  // the cohesion through the long-range density, p_dyn = p_rep(rho, T) - alpha rho rho^H
  // (= the snapshot's p + alpha rho (rho - rho^H)); in a bulk phase rho^H = rho and p_dyn = p.
  double p_liquid_dynamic = 0.0, p_vapor_dynamic = 0.0;
  double sigma_dynamic = 0.0; // R (p_l,dyn - p_v,dyn)

  // vdW reference at T_l = liquid.T. All NaN when !subcritical or when a lookup failed
  // (reference_note then says why).
  double T_critical = 0.0;
  bool subcritical = false;
  std::string reference_note;
  double binodal_rho_liquid = 0.0, binodal_rho_vapor = 0.0, binodal_p = 0.0;
  double rel_dev_rho_liquid = 0.0;                  // (rho_l - rho_l,b) / rho_l,b
  double rel_dev_rho_vapor = 0.0;                   // (rho_v - rho_v,b) / rho_v,b
  double rho_liquid_laplace_expected = 0.0;         // rho_liquid_at(p_l, T_l)
  double rho_liquid_compressibility_expected = 0.0; // rho_l,b (1 + kappa_T (p_l - p_coex))
  double kappa_T_liquid = 0.0;                      // at (rho_l,b, T_l)
  double spinodal_rho_low = 0.0, spinodal_rho_high = 0.0;
};

// Throws std::invalid_argument for inconsistent snapshot arrays or out-of-range options.
DropAnalysis analyze_drop(const Snapshot &snap, const Thermodynamics &thermo,
                          const AnalysisOptions &options = {});

// Flat object with the scalar results (NaN -> null) and "profile" as an array of row objects.
nlohmann::json to_json(const DropAnalysis &a);

// Multi-line summary for the terminal.
std::string format_report(const DropAnalysis &a);

// Columns r_mid,count,rho,p,T; empty shells have "nan" means. Throws std::runtime_error when the
// file cannot be written.
void write_profiles_csv(const std::filesystem::path &path, const DropAnalysis &a);

} // namespace vdw
