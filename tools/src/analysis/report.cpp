#include "vdwsph/analysis/report.hpp"

#include "vdwsph/analysis/drop_analysis.hpp"
#include "vdwsph/analysis/finite_drop_theory.hpp"
#include "vdwsph/analysis/plots.hpp"
#include "vdwsph/analysis/profile_remap.hpp"
#include "vdwsph/analysis/transmitted_pressure.hpp"
#include "vdwsph/analysis/virial_tension.hpp"
#include "vdwsph/case.hpp"
#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/io/h5part.hpp"
#include "vdwsph/simulation.hpp"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numbers>
#include <ostream>

namespace vdw {

namespace fs = std::filesystem;

namespace {

// The equation of state is taken from the case echoed into the snapshot, so that a snapshot is
// analyzed with the constants it was run with.
VanDerWaals eos_of(const Snapshot &s, const fs::path &file) {
  VanDerWaals eos;
  auto get = [&](const char *key, double &v) {
    auto it = s.case_echo.find(key);
    if (it == s.case_echo.end())
      return;
    char *end = nullptr;
    v = std::strtod(it->second.c_str(), &end);
    if (it->second.empty() || *end != '\0' || !std::isfinite(v) || !(v > 0.0))
      throw CaseError("'" + file.string() + "': its case echo has " + key + " = '" + it->second +
                      "', not a finite number > 0: not a snapshot vdwsph can analyze");
  };
  get("fluid.kB", eos.kB);
  get("fluid.alpha", eos.alpha);
  get("fluid.beta", eos.beta);
  return eos;
}

// The kernel likewise (echoed as a TOML string; absent before kernel.type existed: Lucy's).
KernelType kernel_of(const Snapshot &s) {
  auto it = s.case_echo.find("kernel.type");
  return it != s.case_echo.end() && it->second.find("wendland-c2") != std::string::npos
             ? KernelType::wendland_c2
             : KernelType::lucy;
}

double echo_number(const Snapshot &s, const char *key, double fallback) {
  auto it = s.case_echo.find(key);
  if (it == s.case_echo.end())
    return fallback;
  char *end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  return it->second.empty() || *end != '\0' ? fallback : v;
}

// A boolean key of the case echo (absent: false).
bool echo_true(const Snapshot &s, const char *key) {
  auto it = s.case_echo.find(key);
  return it != s.case_echo.end() && it->second == "true";
}

// A boolean key of the case echo that is off (absent: not off, for keys whose default is true).
bool echo_false(const Snapshot &s, const char *key) {
  auto it = s.case_echo.find(key);
  return it != s.case_echo.end() && it->second == "false";
}

nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

// sigma_virial, D and its three pair parts.
void put_virial_parts(const VirialTension &v, nlohmann::json &j) {
  j["sigma_virial"] = jnum(v.sigma_equimolar);
  j["virial_anisotropy"] = jnum(v.anisotropy);
  j["virial_anisotropy_stress"] = jnum(v.anisotropy_stress);
  j["virial_anisotropy_korteweg"] = jnum(v.anisotropy_korteweg);
  j["virial_anisotropy_cohesion"] = jnum(v.anisotropy_cohesion);
}

// The virial route (virial_tension.hpp) with the model of the snapshot's own case and the
// dynamics' pressure difference. A snapshot whose case echo does not rebuild its densities gets
// no virial values and a note saying why; the rest of its analysis stands on the snapshot alone.
nlohmann::json virial_comparison(const Snapshot &snap, const DropAnalysis &a) {
  nlohmann::json j;
  try {
    const Case c = parse_case(to_toml(snap.case_echo), "the snapshot's case echo");
    const VirialTension v = virial_tension(c.model, snap, a.center_x, a.center_y, a.R_equimolar,
                                           a.p_liquid_dynamic - a.p_vapor_dynamic);
    put_virial_parts(v, j);
    j["sigma_virial_tension"] = jnum(v.sigma_tension);
    j["R_virial_tension"] = jnum(v.R_tension);
    j["virial_anisotropy_kinetic"] = jnum(v.anisotropy_kinetic);
  } catch (const std::exception &e) {
    j["sigma_virial"] = j["sigma_virial_tension"] = j["R_virial_tension"] = nullptr;
    j["virial_note"] = e.what();
  }
  return j;
}

// The virial estimator of the particles applied to the theory's profile (profile_remap.hpp): the
// drop's own particles, model and resolution moved onto the theory's rho(r) at its T. Beside the
// theory's own D it is the like-with-like reference: the stress and Korteweg parts that the SPH
// operators give at this h and H on the theory's density. A profile the box cannot hold this way
// gets a note instead.
nlohmann::json virial_on_profile(const Snapshot &snap, const DropAnalysis &a,
                                 const FiniteDrop &drop, double R_e) {
  nlohmann::json j;
  try {
    const Case c = parse_case(to_toml(snap.case_echo), "the snapshot's case echo");
    const ProfileRemap m = remap_to_profile(c, snap, a.center_x, a.center_y, drop);
    const VirialTension v =
        virial_tension(c.model, m.snapshot, a.center_x, a.center_y, R_e, drop.v.p_l - drop.v.p_v);
    put_virial_parts(v, j);
    j["max_shift"] = jnum(m.max_shift);
    j["edge_mismatch"] = jnum(m.edge_mismatch);
  } catch (const std::exception &e) {
    j["sigma_virial"] = nullptr;
    j["note"] = e.what();
  }
  return j;
}

// Young-Laplace with the pressure the pair force transmits (transmitted_pressure.hpp), over the
// analysis' liquid circle and vapor ring. A snapshot without h, rho_long or vapor, or whose h does
// not rebuild its rho, gets null values and a note saying why.
nlohmann::json transmitted_comparison(const Snapshot &snap, const Thermodynamics &thermo,
                                      const DropAnalysis &a) {
  nlohmann::json j = {{"sigma_transmitted", nullptr},
                      {"p_liquid_transmitted", nullptr},
                      {"p_vapor_transmitted", nullptr},
                      {"pressure_factor_liquid", nullptr},
                      {"pressure_factor_vapor", nullptr}};
  if (!a.vapor_present) {
    j["transmitted_note"] = "no vapor ring";
    return j;
  }
  try {
    const TransmittedPressure t =
        transmitted_pressure(snap, kernel_of(snap), thermo.eos().alpha, a.center_x, a.center_y,
                             a.r_liquid, a.vapor_r_inner, a.vapor_r_outer, a.R_equimolar,
                             echo_true(snap, "kernel.renormalize_pressure"));
    j["sigma_transmitted"] = jnum(t.sigma);
    j["p_liquid_transmitted"] = jnum(t.p_liquid);
    j["p_vapor_transmitted"] = jnum(t.p_vapor);
    j["pressure_factor_liquid"] = jnum(t.S_liquid);
    j["pressure_factor_vapor"] = jnum(t.S_vapor);
  } catch (const std::exception &e) {
    j["transmitted_note"] = e.what();
  }
  return j;
}

// The non-local mean-field drop of the same N, total mass, box area, K, H0 and kernel at the
// measured T_l, beside the measured values: the same estimators (the particle means over the
// analysis' liquid circle and vapor ring, the equimolar radius and Young-Laplace with the dynamics'
// pressure from those; the vapor also as bulk at the drop's chemical potential).
nlohmann::json finite_drop_comparison(const Snapshot &snap, const Thermodynamics &thermo,
                                      const DropAnalysis &a, const nlohmann::json &virial,
                                      const nlohmann::json &transmitted) {
  // The theory of the model that ran: without the Korteweg term its K is 0; without cohesion
  // (alpha = 0 in the dynamics) there is no drop to compare with.
  const bool korteweg = !echo_false(snap, "terms.korteweg");
  const double K = korteweg ? echo_number(snap, "korteweg.K", 0.1) : 0.0,
               H = echo_number(snap, "kernel.H0", 6.24);
  double M = 0.0;
  for (double m : snap.mass)
    M += m;
  nlohmann::json j = {{"T", jnum(a.liquid.T)}, {"K", K}, {"H", H}, {"mass_total", M}};
  if (echo_false(snap, "terms.cohesion")) {
    j["drop_exists"] = false;
    j["note"] = "the run has no cohesion (terms.cohesion = false): the theory's drop is the "
                "cohesive model's";
    return j;
  }
  if (!a.subcritical) {
    j["drop_exists"] = false;
    j["note"] = "T_liquid is not below T_c";
    return j;
  }
  FiniteDropOptions o;
  o.kernel = kernel_of(snap);
  const FiniteDropRichardson t =
      finite_drop_richardson(thermo, a.liquid.T, K, H, M, snap.box_length * snap.box_length, o);
  j["drop_exists"] = t.drop_exists;
  j["note"] = t.fine.no_drop_reason;
  if (!t.drop_exists)
    return j;
  const FiniteDropValues &v = t.value;
  // The analysis' own estimators on the theory's profile (liquid circle, vapor ring, equimolar
  // radius from those, Young-Laplace with the dynamics' pressure), extrapolated like the other
  // values; the centre and edge values beside them.
  const ParticleEstimates fine = particle_estimates(thermo, t.fine, a.r_liquid, a.vapor_r_inner,
                                                    a.vapor_r_outer),
                          coarse = particle_estimates(thermo, t.coarse, a.r_liquid, a.vapor_r_inner,
                                                      a.vapor_r_outer);
  auto richardson = [&](double ParticleEstimates::*f) {
    return (4.0 * (fine.*f) - (coarse.*f)) / 3.0;
  };
  const double rho_l_disc = richardson(&ParticleEstimates::rho_l);
  const double R_e = richardson(&ParticleEstimates::R_equimolar);
  const double sigma_laplace = richardson(&ParticleEstimates::sigma_laplace);
  j["rho_liquid"] = jnum(rho_l_disc);
  j["rho_liquid_centre"] = jnum(v.rho_l);
  j["rho_vapor"] = jnum(v.rho_v_bulk);
  j["rho_vapor_ring"] = jnum(richardson(&ParticleEstimates::rho_v));
  j["rho_vapor_edge"] = jnum(v.rho_v);
  j["p_liquid"] = jnum(v.p_l);
  j["p_vapor"] = jnum(v.p_v);
  j["p_liquid_mean"] = jnum(richardson(&ParticleEstimates::p_l));
  j["p_vapor_ring"] = jnum(richardson(&ParticleEstimates::p_v));
  j["R_equimolar"] = jnum(R_e);
  j["R_equimolar_centre"] = jnum(v.R_equimolar);
  j["sigma_laplace"] = jnum(sigma_laplace);
  j["sigma_laplace_centre"] = jnum(v.sigma_laplace);
  j["sigma_tension"] = jnum(v.sigma_tension);
  j["sigma_equimolar"] = jnum(v.sigma_equimolar);
  j["richardson_error_sigma_laplace"] = jnum((fine.sigma_laplace - coarse.sigma_laplace) / 3.0);
  auto dev = [](double measured, double theory) { return jnum(measured / theory - 1.0); };
  j["rel_dev_rho_liquid"] = dev(a.liquid.rho, rho_l_disc);
  j["rel_dev_rho_liquid_centre"] = dev(a.liquid.rho, v.rho_l);
  j["rel_dev_rho_vapor"] = dev(a.vapor.rho, v.rho_v_bulk);
  j["rel_dev_rho_vapor_count"] = dev(a.rho_vapor_count, v.rho_v_bulk);
  j["rel_dev_R"] = dev(a.R_equimolar, R_e);
  j["rel_dev_sigma_dynamic"] = dev(a.sigma_dynamic, sigma_laplace);
  j["rel_dev_sigma_dynamic_centre"] = dev(a.sigma_dynamic, v.sigma_laplace);
  if (transmitted["sigma_transmitted"].is_number())
    j["rel_dev_sigma_transmitted"] =
        dev(transmitted["sigma_transmitted"].get<double>(), sigma_laplace);
  // The vapor's excess in two parts: its transmitted pressure against the theory's p_v, which
  // refinement brings in, and the density a vapor at the theory's p_v has at the ring's pressure
  // factor S_v, which it does not while ADKE holds S_v fixed ("Two vapor pressures" in
  // docs/resolution_study.md).
  if (transmitted["p_vapor_transmitted"].is_number() &&
      transmitted["pressure_factor_vapor"].is_number()) {
    j["rel_dev_p_vapor_transmitted"] = dev(transmitted["p_vapor_transmitted"].get<double>(), v.p_v);
    const double rho_S = vapor_density_transmitting(
        thermo.eos(), transmitted["pressure_factor_vapor"].get<double>(), a.vapor.T, v.p_v);
    j["rho_vapor_pressure_factor"] = jnum(rho_S);
    j["rel_dev_rho_vapor_pressure_factor"] = dev(rho_S, v.rho_v_bulk);
  }
  // The virial estimator on the theory's profile, extrapolated like the other values; beside it
  // D / 2W, which the stationary profile makes 1 (virial_tension.hpp).
  const double alpha = thermo.eos().alpha;
  const TheoryAnisotropy parts = theory_anisotropy(t, alpha);
  const double D = parts.total;
  const double sigma_virial = D / (2.0 * std::numbers::pi * R_e);
  j["sigma_virial"] = jnum(sigma_virial);
  j["virial_anisotropy"] = jnum(D);
  j["virial_anisotropy_korteweg"] = jnum(parts.korteweg);
  j["virial_anisotropy_cohesion"] = jnum(parts.cohesion);
  j["virial_over_2W"] = jnum(D / (2.0 * v.W));
  if (virial.contains("sigma_virial") && virial["sigma_virial"].is_number())
    j["rel_dev_sigma_virial"] = dev(virial["sigma_virial"].get<double>(), sigma_virial);
  if (virial.contains("sigma_virial_tension") && virial["sigma_virial_tension"].is_number())
    j["rel_dev_sigma_virial_tension"] =
        dev(virial["sigma_virial_tension"].get<double>(), v.sigma_tension);
  // The same estimator on the fine grid's profile with the drop's particles (like with like).
  const nlohmann::json on_profile = virial_on_profile(snap, a, t.fine, R_e);
  j["virial_on_profile"] = on_profile;
  if (virial.contains("sigma_virial") && virial["sigma_virial"].is_number() &&
      on_profile["sigma_virial"].is_number())
    j["rel_dev_sigma_virial_on_profile"] =
        dev(virial["sigma_virial"].get<double>(), on_profile["sigma_virial"].get<double>());
  return j;
}

// A snapshot analyzed as a run folder's result must be of that folder's run: the trajectory keys
// of its case echo are those of the folder's case.toml (case.name and case.description change no
// result, restart_may_override's keys may differ after a restart). A snapshot copied in from
// another run would otherwise be reported as this folder's drop. A folder without case.toml
// (snapshots gathered by hand) has nothing to check against; a case.toml that is there but cannot
// be read (a dangling or looping link, a folder) is not the absence of one.
void check_snapshot_belongs_to_folder(const fs::path &file, const Snapshot &snap) {
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  const fs::path case_file = dir / "case.toml";
  std::string refused = "'";
  refused += file.string() + "' is not analyzed as the run in '" + dir.string() + "'";
  auto refusal = [&](const std::string &why) {
    return CaseError(refused + ": " + why + "; nothing was written");
  };
  // The link itself, not its target: a link that names nothing is a case.toml that cannot be read.
  std::error_code ec;
  const fs::file_status entry = fs::symlink_status(case_file, ec);
  if (entry.type() == fs::file_type::not_found)
    return;
  if (ec)
    throw refusal("'" + case_file.string() + "': " + ec.message());
  auto echo_of = [&](const std::string &text, const std::string &source) {
    try {
      auto echo = parse_case(text, source).echo;
      echo.erase("case.name");
      echo.erase("case.description");
      return echo;
    } catch (const CaseError &e) {
      throw refusal(e.what());
    }
  };
  std::string text;
  try {
    text = read_input_file(case_file, "case file");
  } catch (const CaseError &e) {
    throw refusal(e.what());
  }
  const auto folder = echo_of(text, case_file.string());
  const auto own = echo_of(to_toml(snap.case_echo), file.string() + " (case echo)");
  const std::string differs = trajectory_differences(own, folder, "snapshot", "case.toml");
  if (!differs.empty())
    throw CaseError(refused + ": it is not of that run, its case differs from '" +
                    case_file.string() + "' in " + differs + "; nothing was written");
}

} // namespace

nlohmann::json analyze_path(const fs::path &target, const ReportOptions &options,
                            std::ostream *log) {
  // Input that cannot be analyzed is a CaseError (exit 2): a missing target, a folder without a
  // readable snapshot, a file that is not one. A folder whose newest snapshot is damaged (a run
  // killed while writing it, a full disk) falls back to the newest readable one.
  fs::path file = target;
  Snapshot snap;
  // The non-throwing status: a name too long or a folder without search permission is bad input
  // to report with the path, not a std::filesystem exception.
  std::error_code status_error;
  const fs::file_status status = fs::status(target, status_error);
  if (status_error && status_error != std::errc::no_such_file_or_directory)
    throw CaseError("'" + target.string() + "': " + status_error.message());
  if (fs::is_directory(status)) {
    const auto snaps = io::list_snapshots(target);
    if (snaps.empty())
      throw CaseError("'" + target.string() + "' holds no snapshot (snap_*.h5part)");
    std::string damaged;
    for (const auto &odd : io::list_irregular_snapshots(target)) {
      std::cerr << "warning: " << odd.string() << " is not a regular file; it is not analyzed\n";
      damaged += (damaged.empty() ? "" : ", ") + odd.filename().string();
    }
    bool found = false;
    for (auto it = snaps.rbegin(); it != snaps.rend() && !found; ++it) {
      try {
        snap = io::read_h5part(*it);
        file = *it;
        found = true;
      } catch (const std::exception &e) {
        std::cerr << "warning: " << e.what() << "; trying the snapshot before it\n";
        damaged += (damaged.empty() ? "" : ", ") + it->filename().string();
      }
    }
    if (!found)
      throw CaseError("'" + target.string() + "' holds no readable snapshot (damaged: " + damaged +
                      ")");
    if (!damaged.empty())
      std::cerr << "warning: analyzing " << file.string() << ", the newest readable snapshot ("
                << damaged << " cannot be read)\n";
    check_snapshot_belongs_to_folder(file, snap);
  } else if (!fs::exists(status)) {
    throw CaseError("'" + target.string() + "': no such file or folder");
  } else {
    try {
      snap = io::read_h5part(file);
    } catch (const std::exception &e) {
      throw CaseError(std::string(e.what()) + ": not a readable snapshot");
    }
    // Its results go into its own folder unless the caller names another: there they must be
    // that run's.
    if (options.out_dir.empty())
      check_snapshot_belongs_to_folder(file, snap);
  }
  const Thermodynamics thermo(eos_of(snap, file));
  const DropAnalysis a = analyze_drop(snap, thermo);
  // A bare file name has an empty parent: its folder is the current one.
  fs::path out = options.out_dir.empty() ? file.parent_path() : options.out_dir;
  if (out.empty())
    out = ".";
  fs::create_directories(out);
  nlohmann::json j = to_json(a);
  j["snapshot"] = file.string();
  const nlohmann::json virial = virial_comparison(snap, a);
  j.update(virial);
  const nlohmann::json transmitted = transmitted_comparison(snap, thermo, a);
  j.update(transmitted);
  if (options.theory)
    j["finite_drop_theory"] = finite_drop_comparison(snap, thermo, a, virial, transmitted);
  io::write_text_atomically(out / "analysis.json", j.dump(2) + "\n");
  write_profiles_csv(out / "profiles.csv", a);
  if (options.plots) {
    if (!gnuplot_available()) {
      if (log)
        *log << "warning: gnuplot not found on PATH; no PNG plots written\n";
    } else {
      plot_particles(snap, out);
      plot_density_field(snap, out, "density_field", 200, kernel_of(snap));
      plot_profiles(a, out);
      plot_phase_diagram(a, thermo, out);
    }
  }
  if (log)
    *log << format_report(a);
  return j;
}

} // namespace vdw
