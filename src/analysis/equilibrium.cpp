#include "vdwsph/analysis/equilibrium.hpp"

#include "vdwsph/analysis/drop_analysis.hpp"
#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/snapshot.hpp"
#include "vdwsph/thermo.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace vdw {

EquilibriumSample equilibrium_sample(const DropAnalysis &a, double E_kinetic, double mass_total,
                                     double T_mean, const VanDerWaals &eos) {
  const double kB = eos.kB;
  const double rho_c = Thermodynamics(eos).critical_point().rho_liquid; // = rho_vapor at T_c
  EquilibriumSample s;
  s.t = a.time;
  s.kinetic_ratio = E_kinetic / (mass_total * kB * T_mean);
  s.T_liquid = a.liquid.T;
  s.T_vapor = a.vapor.T;
  s.rho_liquid = a.liquid.rho;
  s.R = a.R_equimolar;
  s.rho_vapor = a.vapor.rho;
  s.p_liquid = a.liquid.p;
  s.p_vapor = a.vapor.p;
  s.sigma = a.sigma;
  s.rho_vapor_count = a.rho_vapor_count;
  s.sigma_dynamic = a.sigma_dynamic;
  // A drop is a liquid (denser than the critical density) inside the box, in a vapor (less
  // dense): a box that has evaporated has a "liquid" core at vapor density and R beyond L/2.
  s.drop = a.vapor_present && std::isfinite(s.R) && s.R > 0.0 && s.R < 0.5 * a.box_length &&
           std::isfinite(s.T_liquid) && std::isfinite(s.T_vapor) && s.rho_liquid > rho_c &&
           s.rho_vapor < rho_c;
  return s;
}

EquilibriumMonitor::EquilibriumMonitor(EquilibriumSpec spec) : spec_(spec) {}

namespace {

// (max - min) / mean of one field over samples [first, last].
template <class Field>
double drift(const std::vector<EquilibriumSample> &v, std::size_t first, Field field) {
  double lo = field(v[first]), hi = lo, sum = 0.0;
  for (std::size_t k = first; k < v.size(); ++k) {
    const double x = field(v[k]);
    lo = std::min(lo, x);
    hi = std::max(hi, x);
    sum += x;
  }
  return (hi - lo) / std::abs(sum / static_cast<double>(v.size() - first));
}

} // namespace

bool EquilibriumMonitor::add(const EquilibriumSample &s) {
  if (!samples_.empty() && !(s.t > samples_.back().t))
    throw std::invalid_argument("EquilibriumMonitor: sample times must increase");
  samples_.push_back(s);
  EquilibriumStatus st = status_;
  st.unmet.clear();
  // Times are multiples of the check interval; the slack absorbs their round-off.
  const double slack = 1e-9 * std::max(1.0, std::abs(s.t));
  const double t_start = s.t - spec_.window;
  if (samples_.front().t > t_start + slack) {
    st.unmet = "window";
    status_ = st;
    return false;
  }
  std::size_t first = samples_.size() - 1;
  while (first > 0 && samples_[first - 1].t >= t_start - slack)
    --first;
  st.window_first = first;
  st.kinetic_max = st.temperature_gap_max = 0.0;
  bool drop = true;
  for (std::size_t k = first; k < samples_.size(); ++k) {
    const auto &q = samples_[k];
    drop = drop && q.drop;
    st.kinetic_max = std::max(st.kinetic_max, q.kinetic_ratio);
    st.temperature_gap_max =
        std::max(st.temperature_gap_max, std::abs(q.T_liquid - q.T_vapor) / q.T_liquid);
  }
  if (!drop) {
    st.unmet = "drop";
    st.drift_T = st.drift_rho = st.drift_R = st.drift_rho_vapor = NAN;
    status_ = st;
    return false;
  }
  st.drift_T = drift(samples_, first, [](const EquilibriumSample &q) { return q.T_liquid; });
  st.drift_rho = drift(samples_, first, [](const EquilibriumSample &q) { return q.rho_liquid; });
  st.drift_R = drift(samples_, first, [](const EquilibriumSample &q) { return q.R; });
  st.drift_rho_vapor =
      drift(samples_, first, [](const EquilibriumSample &q) { return q.rho_vapor; });
  if (!(st.kinetic_max <= spec_.kinetic_tol))
    st.unmet = "flow";
  else if (!(st.temperature_gap_max <= spec_.temperature_tol))
    st.unmet = "thermal";
  else if (!(st.drift_T <= spec_.drift_T))
    st.unmet = "drift_T";
  else if (!(st.drift_rho <= spec_.drift_rho))
    st.unmet = "drift_rho";
  else if (!(st.drift_R <= spec_.drift_R))
    st.unmet = "drift_R";
  else if (!(st.drift_rho_vapor <= spec_.drift_rho_vapor))
    st.unmet = "drift_rho_vapor";
  const bool holds = st.unmet.empty();
  if (holds && !st.reached) {
    st.reached = true;
    st.t_reached = s.t;
    reached_first_ = first;
    reached_end_ = samples_.size();
  }
  status_ = st;
  return holds;
}

const char *WindowStatistics::name(int field) {
  static const char *names[kFields] = {
      "T_liquid", "T_vapor", "rho_liquid",    "rho_vapor",       "p_liquid",     "p_vapor",
      "R",        "sigma",   "kinetic_ratio", "rho_vapor_count", "sigma_dynamic"};
  return names[field];
}

WindowStatistics window_statistics(const std::vector<EquilibriumSample> &samples, std::size_t first,
                                   std::size_t end) {
  WindowStatistics w;
  end = std::min(end, samples.size());
  if (first >= end)
    return w;
  w.n = end - first;
  w.t_first = samples[first].t;
  w.t_last = samples[end - 1].t;
  for (int f = 0; f < WindowStatistics::kFields; ++f) {
    auto field = [f](const EquilibriumSample &q) {
      const double v[WindowStatistics::kFields] = {
          q.T_liquid, q.T_vapor, q.rho_liquid,    q.rho_vapor,       q.p_liquid,     q.p_vapor,
          q.R,        q.sigma,   q.kinetic_ratio, q.rho_vapor_count, q.sigma_dynamic};
      return v[f];
    };
    double sum = 0.0;
    for (std::size_t k = first; k < end; ++k)
      sum += field(samples[k]);
    const double mean = sum / static_cast<double>(w.n);
    double ss = 0.0;
    for (std::size_t k = first; k < end; ++k)
      ss += (field(samples[k]) - mean) * (field(samples[k]) - mean);
    w.mean[f] = mean;
    w.stddev[f] = w.n > 1 ? std::sqrt(ss / static_cast<double>(w.n - 1)) : NAN;
  }
  return w;
}

nlohmann::json to_json(const EquilibriumMonitor &m) {
  const auto &s = m.status();
  const auto &spec = m.spec();
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  const auto [first, end] = m.equilibrium_window();
  const WindowStatistics w = window_statistics(m.samples(), first, end);
  nlohmann::json jw = {{"samples", w.n}, {"t_first", w.t_first}, {"t_last", w.t_last}};
  for (int f = 0; f < WindowStatistics::kFields; ++f)
    jw[WindowStatistics::name(f)] = {{"mean", num(w.mean[f])}, {"stddev", num(w.stddev[f])}};
  return {{"reached", s.reached},
          {"window_statistics", jw},
          {"t_reached", s.reached ? nlohmann::json(s.t_reached) : nlohmann::json()},
          {"unmet_at_last_sample", s.unmet},
          {"last_window",
           {{"kinetic_max", num(s.kinetic_max)},
            {"temperature_gap_max", num(s.temperature_gap_max)},
            {"drift_T", num(s.drift_T)},
            {"drift_rho", num(s.drift_rho)},
            {"drift_R", num(s.drift_R)},
            {"drift_rho_vapor", num(s.drift_rho_vapor)}}},
          {"criterion",
           {{"check_every", spec.check_every},
            {"window", spec.window},
            {"kinetic_tol", spec.kinetic_tol},
            {"temperature_tol", spec.temperature_tol},
            {"drift_T", spec.drift_T},
            {"drift_rho", spec.drift_rho},
            {"drift_R", spec.drift_R},
            {"drift_rho_vapor", spec.drift_rho_vapor}}}};
}

void write_equilibrium_csv(const std::filesystem::path &file,
                           const std::vector<EquilibriumSample> &samples) {
  std::ostringstream out;
  out << "t,kinetic_ratio,T_liquid,T_vapor,rho_liquid,rho_vapor,p_liquid,p_vapor,R,sigma,drop,"
         "rho_vapor_count,sigma_dynamic\n";
  char line[320];
  for (const auto &s : samples) {
    std::snprintf(line, sizeof line,
                  "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%d,%.10g,%.10g\n",
                  s.t, s.kinetic_ratio, s.T_liquid, s.T_vapor, s.rho_liquid, s.rho_vapor,
                  s.p_liquid, s.p_vapor, s.R, s.sigma, s.drop ? 1 : 0, s.rho_vapor_count,
                  s.sigma_dynamic);
    out << line;
  }
  io::write_text_atomically(file, out.str());
}

std::vector<EquilibriumSample> read_equilibrium_csv(const std::filesystem::path &file) {
  std::vector<EquilibriumSample> out;
  std::ifstream in(file);
  std::string line;
  std::getline(in, line); // header
  while (std::getline(in, line)) {
    EquilibriumSample s;
    int drop = 0;
    if (std::sscanf(line.c_str(), "%lg,%lg,%lg,%lg,%lg,%lg,%lg,%lg,%lg,%lg,%d,%lg,%lg", &s.t,
                    &s.kinetic_ratio, &s.T_liquid, &s.T_vapor, &s.rho_liquid, &s.rho_vapor,
                    &s.p_liquid, &s.p_vapor, &s.R, &s.sigma, &drop, &s.rho_vapor_count,
                    &s.sigma_dynamic) == 13) {
      s.drop = drop != 0;
      out.push_back(s);
    }
  }
  return out;
}

EquilibriumRecorder::EquilibriumRecorder(const Case &c, std::filesystem::path dir, double t_restart)
    : spec_(c.equilibrium), eos_(c.model.eos), dir_(std::move(dir)), monitor_(spec_) {
  if (!spec_.enabled || t_restart < 0.0)
    return;
  const double slack = 1e-9 * std::max(1.0, t_restart);
  for (const auto &s : read_equilibrium_csv(dir_ / "equilibrium.csv"))
    if (s.t <= t_restart + slack)
      monitor_.add(s);
}

bool EquilibriumRecorder::observe(const Snapshot &snap, double E_kinetic, double T_mean) {
  if (!spec_.enabled)
    return false;
  const double k = std::round(snap.time / spec_.check_every);
  if (std::abs(k * spec_.check_every - snap.time) > 1e-9 * std::max(1.0, snap.time))
    return false; // not a check time
  const DropAnalysis a = analyze_drop(snap, Thermodynamics(eos_));
  const double M = std::accumulate(snap.mass.begin(), snap.mass.end(), 0.0);
  const bool holds = monitor_.add(equilibrium_sample(a, E_kinetic, M, T_mean, eos_));
  write_equilibrium_csv(dir_ / "equilibrium.csv", monitor_.samples());
  io::write_text_atomically(dir_ / "equilibrium.json", to_json(monitor_).dump(2) + "\n");
  return holds && spec_.stop;
}

} // namespace vdw
