// The results table of a sweep: one row per point from the files its run left (docs/sweeps.md).
// Observables come from the equilibrium window (equilibrium.json: means and standard deviations
// of the samples) when the run checked equilibrium, else from the final snapshot's analysis.
#include "vdwsph/analysis/interface_theory.hpp"
#include "vdwsph/case.hpp"
#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/io/h5part.hpp"
#include "vdwsph/io/sha256.hpp"
#include "vdwsph/output_folder.hpp"
#include "vdwsph/sweep/sweep.hpp"
#include "vdwsph/thermo.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>

namespace vdw {

namespace fs = std::filesystem;

nlohmann::json read_json(const fs::path &p) {
  std::ifstream in(p);
  if (!in)
    return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception &) {
    return nullptr;
  }
}

namespace {

constexpr double nan_v = std::numeric_limits<double>::quiet_NaN();

double number(const nlohmann::json &j, const char *key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number())
    return nan_v;
  return j[key].get<double>();
}

nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

// Columns after the parameters, in order.
const std::vector<std::string> &value_columns() {
  static const std::vector<std::string> c = {"T_liquid",
                                             "T_liquid_sd",
                                             "T_vapor",
                                             "rho_liquid",
                                             "rho_liquid_sd",
                                             "rho_vapor",
                                             "p_liquid",
                                             "p_vapor",
                                             "R",
                                             "R_sd",
                                             "sigma",
                                             "sigma_sd",
                                             "rho_liquid_binodal",
                                             "rho_vapor_binodal",
                                             "p_coex",
                                             "dev_rho_liquid",
                                             "dev_rho_vapor",
                                             "t_equilibrium",
                                             "t_end",
                                             "wall_seconds",
                                             "mass",
                                             "rho0",
                                             "T0",
                                             "K",
                                             "H_interface",
                                             "sigma_sg_K",
                                             "sigma_sg_K_total",
                                             "sigma_nonlocal",
                                             "rho_vapor_count",
                                             "sigma_dynamic"};
  return c;
}

// Mean long-range smoothing length H of the particles in the interface of the last snapshot
// (density between 1/4 and 3/4 of the way from rho_v to rho_l): the H that sets the cohesive
// gradient coefficient K_coh = 5 alpha H^2 / 56 of the square-gradient comparison.
double interface_long_range(const fs::path &dir, double rho_v, double rho_l) {
  const auto snaps = io::list_snapshots(dir);
  if (snaps.empty())
    return nan_v;
  const Snapshot s = io::read_h5part(snaps.back());
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double theta = (s.rho[i] - rho_v) / (rho_l - rho_v);
    if (theta >= 0.25 && theta <= 0.75) {
      sum += s.H[i];
      ++n;
    }
  }
  return n ? sum / n : nan_v;
}

// The results object of a sweep: its identity and the rows.
nlohmann::json results_table(const Sweep &sw, nlohmann::json rows) {
  return {{"sweep", sw.name},
          {"sweep_file", sw.file.string()},
          {"template", sw.template_file.string()},
          {"parameter_keys", sw.parameter_keys},
          {"rows", std::move(rows)}};
}

} // namespace

std::string read_folder_file(const fs::path &file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string expected_case_toml(const Sweep &sw, const SweepPoint &p) {
  return !p.case_toml.empty() ? p.case_toml : to_toml(load_case(sw.template_file, p.overrides));
}

std::string point_case_digest(const Sweep &sw, const SweepPoint &p) {
  // The physical case, as same_physical_case compares it: its name and description left out.
  auto echo = parse_case(expected_case_toml(sw, p), "case.toml").echo;
  echo.erase("case.name");
  echo.erase("case.description");
  io::Sha256 h;
  h.update(to_toml(echo));
  return h.hex_digest();
}

bool holds_a_point_folder(const Sweep &sw, const fs::path &out) {
  std::error_code ec;
  for (const auto &p : sw.points)
    if (fs::is_directory(out / p.name, ec))
      return true;
  return false;
}

void check_not_a_run_folder(const fs::path &out, const std::string &what) {
  std::error_code ec;
  for (const char *name : {"case.toml", "run_stats.json", kFolderLockName})
    if (fs::exists(out / name, ec))
      throw CaseError(what + ": -o '" + out.string() + "' is a run's folder (it holds " + name +
                      "); a sweep writes its points' folders and its table into a folder of its "
                      "own: give another -o. Nothing was written");
}

void check_point_folders(const Sweep &sw, const fs::path &out, const std::string &what) {
  for (const auto &p : sw.points) {
    const fs::path dir = out / p.name;
    std::error_code ec;
    if (!fs::exists(dir / kSweepResultName, ec))
      continue;
    const fs::path case_file = dir / "case.toml";
    const bool in = fs::is_regular_file(case_file, ec);
    // A run that stopped before writing its case left nothing to tabulate (its row is empty).
    if (!in && io::list_snapshots(dir).empty())
      continue;
    const std::string expected = expected_case_toml(sw, p);
    if (in && same_physical_case(read_folder_file(case_file), expected))
      continue;
    throw CaseError(
        what + ": point '" + p.name + "': folder '" + dir.string() + "' holds a result " +
        (in ? "of another case: its case.toml differs from the one '" + sw.file.string() +
                  "' generates now (another template, [set] key or value)"
            : "but no readable case.toml") +
        "; nothing was written. Remove the folder, or gather into another -o");
  }
}

std::string stale_analysis_note(const fs::path &dir, const nlohmann::json &analysis) {
  const auto stats = read_json(dir / "run_stats.json");
  if (!stats.is_object() || !stats.contains("last_snapshot") ||
      !stats["last_snapshot"].is_string() || !analysis.contains("snapshot") ||
      !analysis["snapshot"].is_string())
    return "";
  const fs::path last = stats["last_snapshot"].get<std::string>(),
                 used = analysis["snapshot"].get<std::string>();
  if (last.filename() == used.filename())
    return "";
  return "its last snapshot " + last.filename().string() + " cannot be read (" +
         used.filename().string() +
         " is the newest readable one), so the values would not be "
         "of the state its record describes";
}

nlohmann::json collect_sweep_results(const Sweep &sw, const fs::path &out) {
  check_point_folders(sw, out, "sweep " + sw.file.string());
  nlohmann::json rows = nlohmann::json::array();
  for (const auto &p : sw.points) {
    const fs::path dir = out / p.name;
    nlohmann::json row = {{"name", p.name}, {"parameters", p.parameters}, {"folder", dir.string()}};
    const auto rec = read_json(dir / kSweepResultName);
    // Without a record: "missing" when the point has no folder (not run here, or its folder
    // is elsewhere), "unfinished" when it has one (running now, or killed before the record).
    std::error_code ec;
    row["status"] = rec.is_object()             ? rec.value("status", "unknown")
                    : fs::is_directory(dir, ec) ? "unfinished"
                                                : "missing";
    const auto stats = read_json(dir / "run_stats.json");
    const auto eq = read_json(dir / "equilibrium.json");
    const auto an = read_json(dir / "analysis.json");
    std::map<std::string, double> v;
    for (const auto &c : value_columns())
      v[c] = nan_v;
    v["t_end"] = number(stats, "t_end");
    // The run's own wall time, summed over its restarts (run_stats.json); the record's is the
    // last sweep call's alone, which for a point continued from its checkpoint is one segment.
    v["wall_seconds"] = stats.is_object() && stats.contains("wall_seconds")
                            ? number(stats, "wall_seconds")
                        : rec.is_object() ? number(rec, "wall_seconds")
                                          : nan_v;
    std::string source = "none";
    if (eq.is_object() && eq.contains("window_statistics")) {
      const auto &w = eq["window_statistics"];
      auto mean = [&](const char *k) { return w.contains(k) ? number(w[k], "mean") : nan_v; };
      auto sd = [&](const char *k) { return w.contains(k) ? number(w[k], "stddev") : nan_v; };
      v["T_liquid"] = mean("T_liquid");
      v["T_liquid_sd"] = sd("T_liquid");
      v["T_vapor"] = mean("T_vapor");
      v["rho_liquid"] = mean("rho_liquid");
      v["rho_liquid_sd"] = sd("rho_liquid");
      v["rho_vapor"] = mean("rho_vapor");
      v["p_liquid"] = mean("p_liquid");
      v["p_vapor"] = mean("p_vapor");
      v["R"] = mean("R");
      v["R_sd"] = sd("R");
      v["sigma"] = mean("sigma");
      v["sigma_sd"] = sd("sigma");
      v["rho_vapor_count"] = mean("rho_vapor_count");
      v["sigma_dynamic"] = mean("sigma_dynamic");
      v["t_equilibrium"] = number(eq, "t_reached");
      row["equilibrium"] = eq.value("reached", false) ? "reached" : "not reached";
      row["unmet"] = eq.value("unmet_at_last_sample", "");
      source = "equilibrium window";
    } else if (an.is_object()) {
      for (auto [col, key] : std::initializer_list<std::pair<const char *, const char *>>{
               {"T_liquid", "T_liquid"},
               {"T_vapor", "T_vapor"},
               {"rho_liquid", "rho_liquid"},
               {"rho_vapor", "rho_vapor"},
               {"p_liquid", "p_liquid"},
               {"p_vapor", "p_vapor"},
               {"R", "R_equimolar"},
               {"sigma", "sigma"},
               {"rho_vapor_count", "rho_vapor_count"},
               {"sigma_dynamic", "sigma_dynamic"}})
        v[col] = number(an, key);
      row["equilibrium"] = "not checked";
      source = "final snapshot";
    }
    row["source"] = source;
    // The initial state, and the exact references at the measured liquid temperature, from the
    // constants the run used.
    if (fs::exists(dir / "case.toml")) {
      try {
        const Case c = load_case(dir / "case.toml");
        v["mass"] = c.mass;
        v["rho0"] = c.initial_density();
        v["T0"] = c.T0;
        v["K"] = c.model.korteweg ? c.model.K : 0.0;
        const Thermodynamics th(c.model.eos);
        const double T = v["T_liquid"];
        if (std::isfinite(T) && T < th.critical_point().T) {
          const auto b = th.binodal(T);
          v["rho_liquid_binodal"] = b.rho_liquid;
          v["rho_vapor_binodal"] = b.rho_vapor;
          v["p_coex"] = b.p_coex;
          v["dev_rho_liquid"] = (v["rho_liquid"] - b.rho_liquid) / b.rho_liquid;
          v["dev_rho_vapor"] = (v["rho_vapor"] - b.rho_vapor) / b.rho_vapor;
          v["H_interface"] = interface_long_range(dir, b.rho_vapor, b.rho_liquid);
          if (c.model.korteweg && c.model.K > 0.0)
            v["sigma_sg_K"] = square_gradient_sigma(th, T, c.model.K);
          const double K_coh = c.model.cohesion && std::isfinite(v["H_interface"])
                                   ? cohesive_gradient_coefficient(c.model.eos.alpha,
                                                                   v["H_interface"], c.model.kernel)
                                   : 0.0;
          const double K_tot = (c.model.korteweg ? c.model.K : 0.0) + K_coh;
          if (K_tot > 0.0)
            v["sigma_sg_K_total"] = square_gradient_sigma(th, T, K_tot);
          if (c.model.cohesion && c.model.korteweg && c.model.K > 0.0 &&
              std::isfinite(v["H_interface"]))
            v["sigma_nonlocal"] =
                planar_interface_nonlocal(th, T, c.model.K, v["H_interface"], 0.0, c.model.kernel)
                    .sigma;
        }
      } catch (const std::exception &) {
        // No reference for this row (its case.toml or snapshot no longer reads): columns empty.
      }
    }
    for (const auto &c : value_columns())
      row[c] = jnum(v[c]);
    rows.push_back(row);
  }
  return results_table(sw, std::move(rows));
}

nlohmann::json read_sweep_results_csv(const Sweep &sw, const fs::path &csv_file,
                                      const fs::path &out) {
  std::istringstream in(read_input_file(csv_file, "results table"));
  auto split = [](const std::string &line) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ','))
      f.push_back(x);
    if (!line.empty() && line.back() == ',')
      f.emplace_back();
    return f;
  };
  std::string line;
  std::getline(in, line);
  const auto header = split(line);
  auto column = [&](const std::string &name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw CaseError(csv_file.string() + ":1: no column '" + name +
                      "' (expected a results.csv that vdwsph sweep wrote)");
    return static_cast<std::size_t>(it - header.begin());
  };
  for (const char *c : {"name", "status", "equilibrium", "unmet", "source"})
    column(c);
  // Tables written before these observables existed lack them: they read as empty.
  auto optional = [](const std::string &c) {
    return c == "rho_vapor_count" || c == "sigma_dynamic";
  };
  if (std::find(header.begin(), header.end(), "case_sha256") == header.end())
    std::cerr << "warning: " << csv_file.string()
              << " has no case_sha256 column (a table of an earlier vdwsph): its rows cannot be "
                 "checked against the cases of "
              << sw.file.string() << "\n";
  auto has = [&](const std::string &c) {
    return std::find(header.begin(), header.end(), c) != header.end();
  };
  for (const auto &c : value_columns())
    if (!optional(c) || has(c))
      column(c);
  nlohmann::json rows = nlohmann::json::array();
  std::set<std::string> seen;
  for (int lineno = 2; std::getline(in, line); ++lineno) {
    if (line.empty())
      continue;
    const auto f = split(line);
    if (f.size() != header.size())
      throw CaseError(csv_file.string() + ":" + std::to_string(lineno) + ": " +
                      std::to_string(f.size()) + " fields; the header has " +
                      std::to_string(header.size()));
    const std::string name = f[column("name")];
    // The rows must be this sweep's points, once each: a table of another sweep, or one edited
    // by hand, is not the report of this sweep file.
    const auto point = std::find_if(sw.points.begin(), sw.points.end(),
                                    [&](const SweepPoint &p) { return p.name == name; });
    if (point == sw.points.end())
      throw CaseError(csv_file.string() + ":" + std::to_string(lineno) + ": point '" + name +
                      "' is not a point of " + sw.file.string() +
                      " (allowed: the names `vdwsph sweep " + sw.file.string() +
                      " --list` prints)");
    if (!seen.insert(name).second)
      throw CaseError(csv_file.string() + ":" + std::to_string(lineno) + ": point '" + name +
                      "' appears twice (allowed: each point once)");
    const std::string &status = f[column("status")];
    if (status != "ok" && status != "failed" && status != "interrupted" && status != "killed" &&
        status != "unknown" && status != "missing" && status != "unfinished")
      throw CaseError(csv_file.string() + ":" + std::to_string(lineno) + ": column 'status' = '" +
                      status +
                      "' (allowed: ok, failed, interrupted, killed, unknown, missing, unfinished)");
    const std::string &equilibrium = f[column("equilibrium")];
    if (equilibrium != "reached" && equilibrium != "not reached" && equilibrium != "not checked" &&
        !equilibrium.empty())
      throw CaseError(csv_file.string() + ":" + std::to_string(lineno) +
                      ": column 'equilibrium' = '" + equilibrium +
                      "' (allowed: reached, not reached, not checked, or empty)");
    // The table must be of this sweep's cases: a table of another sweep with the same point
    // names (another [set], template or value) carries other digests.
    if (has("case_sha256") && f[column("case_sha256")] != point_case_digest(sw, *point))
      throw CaseError(csv_file.string() + ":" + std::to_string(lineno) + ": point '" + name +
                      "': column 'case_sha256' is not the digest of the case " + sw.file.string() +
                      " generates for it: the table is another sweep's (another template, [set] "
                      "key or value). Nothing was written");
    nlohmann::json row = {{"name", name}, {"folder", (out / name).string()}};
    nlohmann::json params = nlohmann::json::object();
    for (const auto &k : sw.parameter_keys)
      if (std::find(header.begin(), header.end(), k) != header.end())
        params[k] = f[column(k)];
    row["parameters"] = params;
    for (const char *c : {"status", "equilibrium", "unmet", "source"})
      row[c] = f[column(c)];
    for (const auto &c : value_columns()) {
      if (!has(c)) {
        row[c] = nlohmann::json();
        continue;
      }
      const std::string &v = f[column(c)];
      char *end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (!v.empty() && *end != '\0')
        throw CaseError(csv_file.string() + ":" + std::to_string(lineno) + ": column '" + c +
                        "' = '" + v + "' is not a number");
      row[c] = v.empty() ? nlohmann::json() : nlohmann::json(d);
    }
    rows.push_back(row);
  }
  return results_table(sw, std::move(rows));
}

void write_sweep_results(const Sweep &sw, const fs::path &out, const nlohmann::json &results) {
  std::ostringstream csv;
  csv << "name";
  for (const auto &k : sw.parameter_keys)
    csv << "," << k;
  csv << ",status,equilibrium,unmet,source";
  for (const auto &c : value_columns())
    csv << "," << c;
  csv << ",case_sha256\n";
  char buf[64];
  for (const auto &row : results["rows"]) {
    csv << row["name"].get<std::string>();
    for (const auto &k : sw.parameter_keys)
      csv << "," << row["parameters"].value(k, "");
    csv << "," << row.value("status", "") << "," << row.value("equilibrium", "") << ","
        << row.value("unmet", "") << "," << row.value("source", "");
    for (const auto &c : value_columns()) {
      csv << ",";
      if (row[c].is_number()) {
        std::snprintf(buf, sizeof buf, "%.10g", row[c].get<double>());
        csv << buf;
      }
    }
    const auto point = std::find_if(sw.points.begin(), sw.points.end(), [&](const SweepPoint &p) {
      return p.name == row["name"].get<std::string>();
    });
    csv << "," << (point != sw.points.end() ? point_case_digest(sw, *point) : std::string());
    csv << "\n";
  }
  io::write_text_atomically(out / "results.csv", csv.str());
  io::write_text_atomically(out / "results.json", results.dump(2) + "\n");
}

} // namespace vdw
