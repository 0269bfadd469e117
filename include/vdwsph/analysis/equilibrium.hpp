// When is a drop in equilibrium? A criterion from the physics, checked on samples of the run
// (docs/equilibrium.md). At a sample time t_k the drop is in equilibrium when, for every sample
// in the window [t_k - W, t_k] (which must lie inside the run):
//   drop     a drop with a vapor ring exists (R, rho_l, T_l, T_v finite);
//   flow     E_kinetic / (M kB T_mean) <= kinetic_tol: SPH particles carry no thermal motion,
//            so all kinetic energy is collective flow left from the separation, measured against
//            the thermal energy it is dissipated into;
//   thermal  |T_l - T_v| / T_l <= temperature_tol: liquid and vapor at one temperature;
// and over the window the liquid temperature, liquid density, equimolar radius and vapor density
// are stationary: (max - min) / mean <= drift_T, drift_rho, drift_R, drift_rho_vapor.
// The first t_k where all hold is the time to equilibrium. Runs that never meet it (the paper's
// near-critical drops) are reported with the criterion that failed.
#pragma once

#include "vdwsph/case.hpp"
#include "vdwsph/eos.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace vdw {

struct DropAnalysis;
struct Snapshot;

struct EquilibriumSample {
  double t = 0.0;
  double kinetic_ratio = 0.0; // E_kinetic / (M kB T_mean)
  double T_liquid = 0.0, T_vapor = 0.0, rho_liquid = 0.0, R = 0.0;
  bool drop = false; // a drop (rho_l > rho_c > rho_v, R < L/2) with a vapor ring was found
  // Not part of the criterion; averaged over the window for the results. sigma = R (p_l - p_v)
  // follows T_l with a gain of (R/sigma) dp/dT (~66 for the default drop), so it is the slowest
  // observable to settle: its window spread is reported beside its mean.
  double rho_vapor = 0.0, p_liquid = 0.0, p_vapor = 0.0, sigma = 0.0;
  // The vapor by mass count and the Young-Laplace sigma with the momentum equation's pressure
  // (DropAnalysis::rho_vapor_count, sigma_dynamic).
  double rho_vapor_count = 0.0, sigma_dynamic = 0.0;
};

// The sample of an analyzed state: E_kinetic, total mass M and T_mean from the diagnostics.
EquilibriumSample equilibrium_sample(const DropAnalysis &a, double E_kinetic, double mass_total,
                                     double T_mean, const VanDerWaals &eos);

struct EquilibriumStatus {
  bool reached = false;
  double t_reached = 0.0; // first sample time where the criterion held
  // At the latest sample: the window's worst values and the first criterion that failed ("" when
  // all hold; "window" while the run is shorter than the window).
  std::string unmet = "window";
  double kinetic_max = 0.0, temperature_gap_max = 0.0;
  double drift_T = 0.0, drift_rho = 0.0, drift_R = 0.0, drift_rho_vapor = 0.0;
  std::size_t window_first = 0; // index of the first sample of the latest window
};

// Mean and sample standard deviation of every sampled observable over samples [first, end).
struct WindowStatistics {
  std::size_t n = 0;
  double t_first = 0.0, t_last = 0.0;
  // Order: T_liquid, T_vapor, rho_liquid, rho_vapor, p_liquid, p_vapor, R, sigma, kinetic_ratio,
  // rho_vapor_count, sigma_dynamic.
  static constexpr int kFields = 11;
  static const char *name(int field);
  double mean[kFields] = {}, stddev[kFields] = {};
};
WindowStatistics window_statistics(const std::vector<EquilibriumSample> &samples, std::size_t first,
                                   std::size_t end);

class EquilibriumMonitor {
public:
  explicit EquilibriumMonitor(EquilibriumSpec spec);

  // Adds the sample (times must increase) and evaluates the criterion at it; true when it holds.
  bool add(const EquilibriumSample &s);

  const EquilibriumStatus &status() const { return status_; }
  const std::vector<EquilibriumSample> &samples() const { return samples_; }
  const EquilibriumSpec &spec() const { return spec_; }
  // Sample range [first, end) of the window that first met the criterion (when reached), else of
  // the latest window.
  std::pair<std::size_t, std::size_t> equilibrium_window() const {
    if (status_.reached)
      return {reached_first_, reached_end_};
    return {status_.window_first, samples_.size()};
  }

private:
  EquilibriumSpec spec_;
  std::vector<EquilibriumSample> samples_;
  EquilibriumStatus status_;
  std::size_t reached_first_ = 0, reached_end_ = 0; // that window when the criterion first held
};

// The status, the criterion and the statistics of the equilibrium window (the window that first
// met the criterion when reached, else the latest one).
nlohmann::json to_json(const EquilibriumMonitor &m);

// `<dir>/equilibrium.csv`: one row per sample, all fields (written atomically), and back.
void write_equilibrium_csv(const std::filesystem::path &file,
                           const std::vector<EquilibriumSample> &samples);
std::vector<EquilibriumSample> read_equilibrium_csv(const std::filesystem::path &file);

// The run's side: at every check time it analyzes the output snapshot, feeds the monitor and
// keeps equilibrium.csv and equilibrium.json of the run folder current. A continued run
// (t_restart >= 0) takes back the samples up to t_restart from the folder's equilibrium.csv.
class EquilibriumRecorder {
public:
  EquilibriumRecorder(const Case &c, std::filesystem::path dir, double t_restart = -1.0);
  bool enabled() const { return spec_.enabled; }
  // After an output at time snap.time with its diagnostics E_kinetic and T_mean. True when the
  // run should end here (criterion met, equilibrium.stop).
  bool observe(const Snapshot &snap, double E_kinetic, double T_mean);
  nlohmann::json json() const { return to_json(monitor_); }

private:
  EquilibriumSpec spec_;
  VanDerWaals eos_;
  std::filesystem::path dir_;
  EquilibriumMonitor monitor_;
};

} // namespace vdw
