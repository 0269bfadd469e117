// vdwsph study resolution: one physical drop at several lattice spacings, each run to equilibrium
// through the sweep runner and set beside the finite-drop theory of that drop
// (docs/resolution_study.md).
#include "vdwsph/studies/studies.hpp"

#include "vdwsph/analysis/report.hpp"
#include "vdwsph/case.hpp"
#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/sweep/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <ostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace vdw {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Ten significant digits: the level's values as the sweep file and the folder names carry them.
std::string g10(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  std::string s = buf;
  // A TOML float needs a '.' or an exponent.
  if (s.find_first_of(".eEn") == std::string::npos)
    s += ".0";
  return s;
}

std::string toml_string(const std::string &v) {
  std::string quoted = "\"";
  for (char ch : v)
    quoted += (ch == '"' || ch == '\\') ? std::string("\\") + ch : std::string(1, ch);
  return quoted + "\"";
}

// A --set value as TOML: numbers, booleans, strings and arrays as given; a bare word as a string
// (the rule of --set on the command line).
std::string toml_value(const std::string &v) {
  if (v == "true" || v == "false" || v.empty() || v.front() == '"' || v.front() == '\'' ||
      v.front() == '[')
    return v.empty() ? "\"\"" : v;
  char *end = nullptr;
  std::strtod(v.c_str(), &end);
  return *end == '\0' ? v : toml_string(v);
}

struct Level {
  int nx = 0;
  double dx = 0.0;
  std::map<std::string, std::string> keys; // the level's overrides, TOML text
};

std::vector<Level> make_levels(const Case &base, const ResolutionStudyOptions &o) {
  if (base.lattice.nx != base.lattice.ny)
    throw CaseError("study resolution: the case's lattice must be square (lattice.nx = " +
                    std::to_string(base.lattice.nx) +
                    ", lattice.ny = " + std::to_string(base.lattice.ny) + ")");
  std::vector<int> nxs = o.levels;
  std::ostringstream given;
  for (std::size_t k = 0; k < o.levels.size(); ++k)
    given << (k ? "," : "") << o.levels[k];
  std::sort(nxs.begin(), nxs.end());
  const auto twice = std::adjacent_find(nxs.begin(), nxs.end());
  std::string why;
  if (nxs.size() < 2)
    why = "fewer than two levels";
  else if (nxs.front() < 2)
    why = "lattice size " + std::to_string(nxs.front()) + " is below 2";
  else if (twice != nxs.end())
    why = "lattice size " + std::to_string(*twice) + " appears twice";
  if (!why.empty())
    throw CaseError("study resolution: --levels '" + given.str() + "': " + why +
                    "; allowed: at least two different lattice sizes nx >= 2, comma-separated");
  const double nx0 = base.lattice.nx, dx0 = base.lattice.spacing, m0 = base.mass,
               h00 = base.model.h0, H0 = base.model.H0;
  std::vector<Level> out;
  for (int nx : nxs) {
    const double s = nx0 / nx;
    Level l;
    l.nx = nx;
    l.dx = std::stod(g10(dx0 * s));
    l.keys["lattice.nx"] = std::to_string(nx);
    l.keys["lattice.ny"] = std::to_string(nx);
    l.keys["lattice.spacing"] = g10(dx0 * s);
    l.keys["fluid.mass"] = g10(m0 * s * s);
    l.keys["kernel.h0"] = g10(h00 * s);
    if (o.mode != ResolutionMode::paper)
      l.keys["adke.lambda_max"] = g10(H0 / std::stod(g10(h00 * s)));
    out.push_back(l);
  }
  return out;
}

// The keys every level shares: the study's own, then --set, then the mode's where --set did not
// choose otherwise (TOML text).
std::map<std::string, std::string> common_keys(const Case &base, const ResolutionStudyOptions &o) {
  std::map<std::string, std::string> common = {
      {"equilibrium.enabled", "true"}, {"output.splash", "false"}, {"output.plots", "false"}};
  for (const auto &s : o.sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw CaseError("study resolution: --set '" + s + "': expected section.key=value");
    if (s.rfind("case.", 0) == 0)
      throw CaseError("study resolution: --set '" + s +
                      "': case.* keys are set by the study (each level is named from its keys); "
                      "allowed: any other case key");
    common[s.substr(0, eq)] = toml_value(s.substr(eq + 1));
  }
  if (o.mode != ResolutionMode::paper) {
    common.try_emplace("adke.scale_long_range", "false");
    common.try_emplace("adke.reference_density",
                       g10(base.mass / (base.lattice.spacing * base.lattice.spacing)));
    common.try_emplace("transport.conduction_form", "\"pairwise\"");
  }
  if (o.mode == ResolutionMode::local_h) {
    // h = 3.6 dx in every phase below the cap H0 (docs/resolution_study.md, "h tied to the local
    // spacing"); the jitter breaks the perfect lattice's symmetric collapse and the dwell lets
    // the close pairs that part again within a few time units pass (docs/pairing.md); the drops
    // relax with tau ~ 90-180 after the default criterion stops them ("The drops are still
    // relaxing when the detector stops them").
    common.try_emplace("adke.epsilon", "0.5");
    common.try_emplace("adke.pilot_h", g10(base.model.H0));
    common.try_emplace("lattice.jitter", "0.01");
    common.try_emplace("health.pair_dwell", "10");
    common.try_emplace("equilibrium.drift_T", "0.0005");
  }
  return common;
}

std::string sweep_text(const fs::path &case_file, const std::map<std::string, std::string> &common,
                       const std::vector<Level> &levels) {
  std::ostringstream s;
  // A sweep file gives each key in one place: a key that a level sets (fluid.mass, scaled from
  // the --set base value) goes to every level, the level's own value first.
  std::set<std::string> level_keys;
  for (const auto &l : levels)
    for (const auto &[k, v] : l.keys)
      level_keys.insert(k);
  s << "[sweep]\nname = \"resolution\"\ntemplate = "
    << toml_string(fs::absolute(case_file).string()) << "\njobs = 1\n\n[set]\n";
  for (const auto &[k, v] : common)
    if (!level_keys.count(k))
      s << '"' << k << "\" = " << v << "\n";
  for (const auto &l : levels) {
    std::map<std::string, std::string> keys = l.keys;
    for (const auto &[k, v] : common)
      if (level_keys.count(k))
        keys.try_emplace(k, v);
    s << "\n[[runs]]\n";
    for (const auto &[k, v] : keys)
      s << '"' << k << "\" = " << v << "\n";
  }
  return s.str();
}

// Each level's case loads (a level whose scaled h0 exceeds H0, or whose lattice is too large):
// bad input, refused naming the level before anything is written.
void check_level_cases(const ResolutionStudyOptions &o,
                       const std::map<std::string, std::string> &common,
                       const std::vector<Level> &levels) {
  for (const auto &l : levels) {
    std::vector<std::string> overrides;
    for (const auto &[k, v] : common)
      overrides.push_back(k + "=" + v);
    for (const auto &[k, v] : l.keys)
      overrides.push_back(k + "=" + v);
    try {
      (void)load_case(o.case_file, overrides);
    } catch (const CaseError &e) {
      std::string keys;
      for (const auto &[k, v] : l.keys)
        keys += (keys.empty() ? "" : ", ") + k + " = " + v;
      throw CaseError("study resolution: level nx = " + std::to_string(l.nx) + " of --levels (" +
                      keys + ") gives an invalid case: " + e.what());
    }
  }
}

double number(const nlohmann::json &j, const char *key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : kNaN;
}

// e = e_inf + C dx^p through the three finest levels: {p, e_inf}, NaN where no p in [1/2, 8]
// fits (a deviation not monotone in dx, or whose steps grow as dx falls, has no asymptotic order
// yet).
std::pair<double, double> observed_order(const std::vector<double> &dx,
                                         const std::vector<double> &e) {
  const std::pair<double, double> none{kNaN, kNaN};
  const std::size_t n = dx.size();
  if (n < 3)
    return none;
  const double d1 = dx[n - 3], d2 = dx[n - 2], d3 = dx[n - 1];
  const double e1 = e[n - 3], e2 = e[n - 2], e3 = e[n - 1];
  if (!std::isfinite(e1) || !std::isfinite(e2) || !std::isfinite(e3) || e2 == e3 ||
      (e1 - e2) * (e2 - e3) <= 0.0)
    return none;
  const double target = (e1 - e2) / (e2 - e3);
  auto gap = [&](double q) {
    return (std::pow(d1, q) - std::pow(d2, q)) / (std::pow(d2, q) - std::pow(d3, q)) - target;
  };
  double lo = 0.5, hi = 8.0;
  if (gap(lo) * gap(hi) > 0.0)
    return none;
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (gap(lo) * gap(mid) <= 0.0 ? hi : lo) = mid;
  }
  const double q = 0.5 * (lo + hi);
  const double C = (e2 - e3) / (std::pow(d2, q) - std::pow(d3, q));
  return {q, e3 - C * std::pow(d3, q)};
}

std::string fmt(double v, const char *f) {
  if (!std::isfinite(v))
    return "—";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

struct Observable {
  const char *key, *label, *column, *target_note;
  double target;
  const char *plot_style = ""; // gnuplot style after the default line type (colour, dashes)
};
// The deviations from the finite-drop theory, with the targets of issue 26 (0: no target).
const Observable kDeviations[] = {
    {"dev_rho_l", "ρ_l", "dev ρ_l", "0.3 %", 0.003},
    {"dev_rho_v", "ρ_v (ring mean)", "dev ρ_v", "5 %", 0.05},
    {"dev_rho_v_count", "ρ_v (mass count)", "dev ρ_v count", "5 %", 0.05},
    {"dev_R", "R", "dev R", "", 0.0},
    {"dev_sigma_transmitted", "σ (Young–Laplace, transmitted p)", "dev σ_trans", "10 %", 0.10},
    // Not a target: the EOS pressure at the particles carries the SPH liquid's pressure-factor
    // bias at every resolution (transmitted_pressure.hpp).
    {"dev_sigma", "σ (Young–Laplace, EOS p)", "dev σ_dyn", "", 0.0},
    {"dev_sigma_virial", "σ (virial)", "dev σ_virial", "10 %", 0.10},
    // Not targets: the vapor's excess in two parts, the transmitted pressure's, which refinement
    // brings in, and the density the vapor's pressure factor alone implies at the theory's p_v,
    // which it does not while ADKE holds that factor fixed (vapor_density_transmitting).
    {"dev_p_v_transmitted", "p_v (transmitted)", "dev p_v trans.", "", 0.0},
    {"dev_rho_v_floor", "ρ_v floor at S_v", "dev ρ_v floor", "", 0.0, " lc rgb '#a0522d' dt 4"},
};

// A JSON file of a level's folder, or null when it is absent or does not parse.
nlohmann::json read_json_file(const fs::path &p) {
  std::ifstream in(p);
  if (!in)
    return nullptr;
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  return j.is_discarded() ? nlohmann::json() : j;
}

} // namespace

const char *resolution_mode_name(ResolutionMode mode) {
  switch (mode) {
  case ResolutionMode::converging:
    return "converging";
  case ResolutionMode::local_h:
    return "local-h";
  case ResolutionMode::paper:
    break;
  }
  return "paper";
}

nlohmann::json resolution_study(const ResolutionStudyOptions &o) {
  std::ostream *log = o.log;
  const Case base = load_case(o.case_file, o.sets);
  const std::vector<Level> levels = make_levels(base, o);
  // The output folder, before anything is written: not a file, and for --report-only one that
  // exists (there is nothing to tabulate otherwise).
  std::error_code ec;
  const fs::file_status out_status = fs::status(o.out_dir, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw CaseError("study resolution: -o '" + o.out_dir.string() + "': " + ec.message());
  if (fs::exists(out_status) && !fs::is_directory(out_status))
    throw CaseError("study resolution: -o '" + o.out_dir.string() +
                    "' is not a folder; allowed: a folder, or a path to create");
  if (o.report_only && !fs::is_directory(out_status))
    throw CaseError("study resolution: --report-only: -o '" + o.out_dir.string() +
                    "' does not exist: nothing to tabulate (-o names the folder the study ran in)");
  const auto common = common_keys(base, o);
  check_level_cases(o, common, levels);
  const std::string text = sweep_text(o.case_file, common, levels);
  const fs::path runs = o.out_dir / "runs";
  const fs::path sweep_file = o.out_dir / "resolution.toml";
  // Parsed before it is written there: nothing goes under -o before the levels are known good.
  const Sweep sweep = parse_sweep(text, sweep_file);
  {
    // Every level folder must hold this study's case: a table over levels of another case file,
    // --set or --mode would mix two drops (the runner refuses such a folder too).
    const Sweep &planned = sweep;
    check_point_folders(planned, runs, "study resolution");
    if (o.report_only &&
        std::none_of(planned.points.begin(), planned.points.end(), [&](const SweepPoint &p) {
          return fs::exists(runs / p.name / kSweepResultName, ec);
        }))
      throw CaseError("study resolution: --report-only: no level of --levels has a result under '" +
                      runs.string() +
                      "' (a level's folder name holds its keys: give the study's --levels, "
                      "--mode and --set); nothing was written");
    if (!o.report_only)
      for (const auto &p : planned.points) {
        const fs::path d = runs / p.name;
        if (!fs::is_directory(d, ec) || fs::is_empty(d, ec))
          continue;
        if (!fs::exists(d / "case.toml") ||
            !same_physical_case(read_folder_file(d / "case.toml"), p.case_toml))
          throw CaseError("study resolution: folder '" + d.string() +
                          "' holds another case than this level's (another case file, --set or "
                          "--mode); nothing was run. Remove it, or use another -o");
      }
  }
  fs::create_directories(o.out_dir);
  io::write_text_atomically(sweep_file, text);
  int failed = 0; // levels whose run failed in this invocation
  if (!o.report_only) {
    SweepOptions so;
    so.out_dir = runs;
    so.executable = o.executable;
    so.jobs = 1;
    so.log = log;
    const SweepSummary s = run_sweep(sweep, so);
    failed = s.failed;
    // Each failed level with its cause: the last line its run printed (a run that fails says why).
    for (std::size_t k = 0; k < levels.size() && k < sweep.points.size() && log; ++k) {
      const nlohmann::json rec = read_json_file(runs / sweep.points[k].name / kSweepResultName);
      if (!rec.is_object() || rec.value("status", "") == "ok" || !rec.contains("log") ||
          !rec["log"].is_string())
        continue;
      std::ifstream in(rec["log"].get<std::string>());
      std::string line, cause;
      while (std::getline(in, line))
        if (!line.empty())
          cause = line;
      *log << "study resolution: level nx = " << levels[k].nx << " " << rec.value("status", "")
           << ": "
           << (cause.empty() ? "its log " + rec["log"].get<std::string>() + " is empty" : cause)
           << "\n";
    }
    if (s.failed && log)
      *log << "study resolution: " << s.failed
           << " level(s) failed: in the table as (failed), out of the fits\n";
  }

  nlohmann::json rows = nlohmann::json::array();
  nlohmann::json left_out = nlohmann::json::array(); // levels not tabulated, and why
  for (std::size_t k = 0; k < levels.size() && k < sweep.points.size(); ++k) {
    const fs::path d = runs / sweep.points[k].name;
    auto leave_out = [&](const std::string &why) {
      left_out.push_back({{"nx", levels[k].nx}, {"folder", d.string()}, {"reason", why}});
    };
    if (!fs::exists(d / kSweepResultName)) {
      leave_out(fs::is_directory(d, ec) ? "unfinished: no " + std::string(kSweepResultName)
                                        : "missing: no folder");
      continue;
    }
    const nlohmann::json res = read_json_file(d / kSweepResultName);
    if (!res.is_object()) {
      leave_out(std::string(kSweepResultName) + " does not read as a JSON object");
      continue;
    }
    nlohmann::json eq = nlohmann::json::object();
    if (fs::exists(d / "equilibrium.json")) {
      eq = read_json_file(d / "equilibrium.json");
      if (!eq.is_object()) {
        leave_out("equilibrium.json does not read as a JSON object");
        continue;
      }
    }
    // The level's cost is its run's wall time summed over restarts (run_stats.json); the
    // sweep's record holds the last call's alone.
    nlohmann::json stats = nlohmann::json::object();
    if (fs::exists(d / "run_stats.json"))
      if (const nlohmann::json s = read_json_file(d / "run_stats.json"); s.is_object())
        stats = s;
    ReportOptions ro;
    ro.theory = true;
    ro.plots = false;
    nlohmann::json a;
    try {
      a = analyze_path(d, ro, nullptr);
    } catch (const std::exception &e) {
      leave_out(std::string("not analyzed: ") + e.what());
      continue;
    }
    if (const std::string stale = stale_analysis_note(d, a); !stale.empty()) {
      leave_out(stale);
      continue;
    }
    const nlohmann::json th = a.value("finite_drop_theory", nlohmann::json::object());
    nlohmann::json r = {
        {"nx", levels[k].nx},
        {"N", levels[k].nx * levels[k].nx},
        {"dx", levels[k].dx},
        {"status", res.contains("status") && res["status"].is_string()
                       ? res["status"].get<std::string>()
                       : std::string("unknown")},
        {"equilibrium",
         eq.contains("reached") && eq["reached"].is_boolean() && eq["reached"].get<bool>()},
        {"t", number(a, "time")},
        {"wall_s", number(stats.contains("wall_seconds") ? stats : res, "wall_seconds")},
        {"T_l", number(a, "T_liquid")},
        {"rho_l", number(a, "rho_liquid")},
        {"rho_v", number(a, "rho_vapor")},
        {"rho_v_count", number(a, "rho_vapor_count")},
        {"R", number(a, "R_equimolar")},
        {"sigma_dynamic", number(a, "sigma_dynamic")},
        {"sigma_transmitted", number(a, "sigma_transmitted")},
        {"sigma_virial", number(a, "sigma_virial")},
        {"theory_drop", th.value("drop_exists", false)},
        {"theory_note", th.value("note", nlohmann::json("")).is_string()
                            ? th.value("note", std::string())
                            : std::string()},
        {"theory_rho_l", number(th, "rho_liquid")},
        {"theory_rho_v", number(th, "rho_vapor")},
        {"theory_R", number(th, "R_equimolar")},
        {"theory_sigma_laplace", number(th, "sigma_laplace")},
        {"theory_sigma_virial", number(th, "sigma_virial")},
        {"dev_rho_l", number(th, "rel_dev_rho_liquid")},
        {"dev_rho_v", number(th, "rel_dev_rho_vapor")},
        {"dev_rho_v_count", number(th, "rel_dev_rho_vapor_count")},
        {"dev_R", number(th, "rel_dev_R")},
        {"dev_sigma_transmitted", number(th, "rel_dev_sigma_transmitted")},
        {"dev_sigma", number(th, "rel_dev_sigma_dynamic")},
        {"dev_sigma_virial", number(th, "rel_dev_sigma_virial")},
        {"dev_p_v_transmitted", number(th, "rel_dev_p_vapor_transmitted")},
        {"dev_rho_v_floor", number(th, "rel_dev_rho_vapor_pressure_factor")}};
    rows.push_back(r);
  }
  // The fits, the targets and the plot read the levels whose run ended (status ok) in equilibrium
  // beside a theory drop; the table lists every level.
  nlohmann::json settled = nlohmann::json::array();
  for (const auto &r : rows)
    if (r["status"] == "ok" && r["equilibrium"].get<bool>() && r["theory_drop"].get<bool>())
      settled.push_back(r);
  auto col = [&](const char *key) {
    std::vector<double> v;
    for (const auto &r : settled)
      v.push_back(r[key].is_number() ? r[key].get<double>() : kNaN);
    return v;
  };

  std::ostringstream md;
  md << "# Resolution study\n\ncase `" << o.case_file.string() << "`, mode `"
     << resolution_mode_name(o.mode) << "`, overrides";
  for (const auto &s : o.sets)
    md << " `" << s << "`";
  md << "\n\n| N | Δx | eq. | t | wall s | T_l | ρ_l (theory) | ρ_v ring (theory) | ρ_v count | "
        "R (theory) | σ_trans | σ_dyn (theory σ_L) | σ_virial (theory) |";
  for (const auto &d : kDeviations)
    md << " " << d.column << " |";
  md << "\n|---|---|---|---|---|---|---|---|---|---|---|---|---|";
  for (std::size_t c = 0; c < std::size(kDeviations); ++c)
    md << "---|";
  md << "\n";
  auto num = [](const nlohmann::json &r, const char *k) {
    return r[k].is_number() ? r[k].get<double>() : kNaN;
  };
  for (const auto &r : rows) {
    md << "| " << r["N"].get<int>() << " | " << fmt(num(r, "dx"), "%.4g") << " | "
       << (r["equilibrium"].get<bool>() ? "yes" : "no")
       << (r["status"] == "ok" ? "" : " (" + r["status"].get<std::string>() + ")") << " | "
       << fmt(num(r, "t"), "%g") << " | " << fmt(num(r, "wall_s"), "%.0f") << " | "
       << fmt(num(r, "T_l"), "%.4f") << " | " << fmt(num(r, "rho_l"), "%.4f") << " ("
       << fmt(num(r, "theory_rho_l"), "%.4f") << ") | " << fmt(num(r, "rho_v"), "%.4f") << " ("
       << fmt(num(r, "theory_rho_v"), "%.4f") << ") | " << fmt(num(r, "rho_v_count"), "%.4f")
       << " | " << fmt(num(r, "R"), "%.2f") << " (" << fmt(num(r, "theory_R"), "%.2f") << ") | "
       << fmt(num(r, "sigma_transmitted"), "%.3f") << " | " << fmt(num(r, "sigma_dynamic"), "%.3f")
       << " (" << fmt(num(r, "theory_sigma_laplace"), "%.3f") << ") | "
       << fmt(num(r, "sigma_virial"), "%.3f") << " (" << fmt(num(r, "theory_sigma_virial"), "%.3f")
       << ")";
    for (const auto &d : kDeviations)
      md << " | " << fmt(100.0 * num(r, d.key), "%+.2f %%");
    md << " |\n";
    if (!r["theory_drop"].get<bool>()) {
      md << "|  | theory: no drop (" << r["theory_note"].get<std::string>() << ") |";
      for (std::size_t c = 0; c < 11 + std::size(kDeviations); ++c)
        md << " |";
      md << "\n";
    }
  }
  if (!left_out.empty()) {
    md << "\nLevels not tabulated:\n\n";
    for (const auto &l : left_out) {
      md << "- nx = " << l["nx"].get<int>() << " (" << l["folder"].get<std::string>()
         << "): " << l["reason"].get<std::string>() << "\n";
      if (log)
        *log << "study resolution: level nx = " << l["nx"].get<int>() << ": "
             << l["reason"].get<std::string>() << "\n";
    }
  }
  nlohmann::json fits = nlohmann::json::object();
  if (settled.size() >= 3) {
    md << "\nEach deviation fitted as e_inf + C Δx^p through the three finest levels in "
          "equilibrium: the "
          "observed order p and the limit e_inf (— where the deviation is not monotone in Δx "
          "or no order in [1/2, 8] fits, so that none can be read off yet):\n\n"
          "| deviation | order p | limit e_inf |\n"
          "|---|---|---|\n";
    for (const auto &d : kDeviations) {
      const auto [p, lim] = observed_order(col("dx"), col(d.key));
      md << "| " << d.key << " | " << fmt(p, "%.2f") << " | " << fmt(100.0 * lim, "%+.2f %%")
         << " |\n";
      fits[d.key] = {{"order", std::isfinite(p) ? nlohmann::json(p) : nlohmann::json()},
                     {"limit", std::isfinite(lim) ? nlohmann::json(lim) : nlohmann::json()}};
    }
  }
  if (!settled.empty()) {
    md << "\nAt the finest level in equilibrium (N = " << settled.back()["N"].get<int>()
       << "), against the targets:\n\n";
    for (const auto &d : kDeviations) {
      if (d.target == 0.0)
        continue;
      const double e = num(settled.back(), d.key);
      md << "- " << d.label << ": " << fmt(100.0 * e, "%+.2f %%") << " — "
         << (std::abs(e) < d.target ? "met" : "not met") << " (target " << d.target_note << ")\n";
    }
  }
  io::write_text_atomically(o.out_dir / "resolution.md", md.str());
  const nlohmann::json summary = {
      {"levels", rows}, {"left_out", left_out}, {"fits", fits}, {"failed_levels", failed}};
  io::write_text_atomically(o.out_dir / "resolution.json", summary.dump(1) + "\n");

  std::ostringstream dat;
  dat << "# dx";
  for (const auto &d : kDeviations)
    dat << " |" << d.key << "|";
  dat << "\n";
  for (const auto &r : settled) {
    dat << fmt(num(r, "dx"), "%.8g");
    for (const auto &d : kDeviations)
      dat << " " << (std::isfinite(num(r, d.key)) ? fmt(std::abs(num(r, d.key)), "%.8g") : "nan");
    dat << "\n";
  }
  io::write_text_atomically(o.out_dir / "resolution.dat", dat.str());
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,760 font ',12'\nset output '"
     << (o.out_dir / "resolution.png").string() << "'\nset logscale xy\n"
     << "set xlabel 'lattice spacing Δx'\nset ylabel '|measured / finite-drop theory − 1|'\n"
     << "set title 'Resolution study: deviation from the finite-drop theory'\n"
     << "set key outside below maxrows 4 width -4\nset grid\n";
  // Within one decade a log axis has no labelled tics: label the levels' spacings instead.
  if (!settled.empty()) {
    gp << "set xrange [" << 0.8 * num(settled.back(), "dx") << ":"
       << 1.25 * num(settled.front(), "dx") << "]\nset xtics (";
    for (std::size_t k = 0; k < settled.size(); ++k)
      gp << (k ? ", " : "") << fmt(num(settled[k], "dx"), "%.3g");
    gp << ")\n";
  }
  gp << "plot ";
  int column = 2;
  for (const auto &d : kDeviations) {
    std::string source("''");
    if (column == 2)
      source.assign("'").append((o.out_dir / "resolution.dat").string()).append("'");
    gp << source << " u 1:" << column << " w lp pt " << 2 * column + 1 << d.plot_style << " t '"
       << d.label << "', ";
    ++column;
  }
  // Each target in the colour of its first observable (gnuplot's line types 1, 2 and 5).
  gp << "0.003 w l dt 2 lt 1 t 'target ρ_l (0.3 %)', 0.05 w l dt 2 lt 2 t 'target ρ_v (5 %)', "
        "0.1 w l dt 2 lt 5 t 'target σ (10 %)'\n";
  io::write_text_atomically(o.out_dir / "resolution.gp", gp.str());
  if (settled.size() >= 2) {
    const std::string cmd = "gnuplot '" + (o.out_dir / "resolution.gp").string() + "' 2>/dev/null";
    if (std::system(cmd.c_str()) != 0 && log)
      *log << "study resolution: gnuplot failed; resolution.gp kept\n";
  }
  if (log)
    *log << md.str();
  return summary;
}

} // namespace vdw
