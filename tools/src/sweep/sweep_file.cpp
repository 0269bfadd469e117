// Parsing and validation of sweep files (format in tools/include/vdwsph/sweep/sweep.hpp).
#include "vdwsph/case.hpp"
#include "vdwsph/sweep/sweep.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <map>
#include <ostream>
#include <set>
#include <sstream>

namespace vdw {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path &file, const toml::node *where, const std::string &what) {
  std::ostringstream s;
  s << file.string();
  if (where && where->source().begin.line)
    s << ":" << where->source().begin.line;
  s << ": " << what;
  throw CaseError(s.str());
}

// A scalar as TOML text for `--set` (floats in their shortest exact form, always with a '.' or an
// exponent so that they stay floats) and as the plain text used in folder names.
struct ValueText {
  std::string toml, plain;
};

ValueText value_text(const fs::path &file, const std::string &key, const toml::node &n) {
  if (auto d = n.as_floating_point()) {
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, d->get());
    std::string s(buf, r.ptr);
    if (s.find_first_of(".eEn") == std::string::npos)
      s += ".0";
    return {s, std::string(buf, r.ptr)};
  }
  if (auto i = n.as_integer())
    return {std::to_string(i->get()), std::to_string(i->get())};
  if (auto b = n.as_boolean())
    return {b->get() ? "true" : "false", b->get() ? "true" : "false"};
  if (auto str = n.as_string()) {
    const std::string &v = str->get();
    if (v.find_first_of("\"\\\n") != std::string::npos)
      fail(file, &n, "'" + key + "': strings with quotes, backslashes or newlines are not allowed");
    return {"\"" + v + "\"", v};
  }
  fail(file, &n, "'" + key + "': expected a number, a boolean or a string");
}

// "fluid.mass" -> "mass"; other characters than [A-Za-z0-9._+-] become '_'.
std::string name_part(const std::string &key, const std::string &value) {
  const auto dot = key.rfind('.');
  std::string s = (dot == std::string::npos ? key : key.substr(dot + 1)) + "_" + value;
  for (char &ch : s)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '_' || ch == '+' ||
          ch == '-'))
      ch = '_';
  return s;
}

constexpr std::size_t kMaxFileNameBytes = 255; // NAME_MAX

// The sweep name names a folder and starts every case name ("<sweep>_<point>", at most 255).
bool safe_sweep_name(const std::string &s) {
  if (s.empty() || s.size() > 200 || s.front() == '.' || s.front() == '-')
    return false;
  for (const unsigned char ch : s)
    if (!(std::isalnum(ch) || ch == '.' || ch == '_' || ch == '+' || ch == '-'))
      return false;
  return true;
}

void check_key(const fs::path &file, const toml::node *where, const std::string &key) {
  const auto dot = key.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == key.size())
    fail(file, where, "'" + key + "': expected a case key \"section.key\" (quoted)");
  if (key.rfind("case.", 0) == 0)
    fail(file, where, "'" + key + "': case.* keys are set by the sweep (name from the point)");
}

} // namespace

Sweep load_sweep(const fs::path &file) {
  return parse_sweep(read_input_file(file, "sweep file"), file);
}

Sweep parse_sweep(const std::string &text, const fs::path &file) {
  toml::table root;
  try {
    root = toml::parse(text, file.string());
  } catch (const toml::parse_error &e) {
    std::ostringstream s;
    s << file.string() << ":" << e.source().begin.line
      << ": TOML syntax error: " << e.description();
    throw CaseError(s.str());
  }
  for (auto &&[k, v] : root)
    if (k.str() != "sweep" && k.str() != "set" && k.str() != "grid" && k.str() != "runs")
      fail(file, &v,
           "unknown section '" + std::string(k.str()) + "' (allowed: sweep, set, grid, runs)");

  Sweep sw;
  sw.file = file;
  const toml::table *head = root["sweep"].as_table();
  if (!head)
    fail(file, nullptr, "missing section [sweep] (with name and template)");
  for (auto &&[k, v] : *head) {
    const std::string key(k.str());
    if (key == "name") {
      auto s = v.as_string();
      if (!s || !safe_sweep_name(s->get()))
        fail(file, &v,
             "sweep.name must be 1 to 200 characters from A-Z a-z 0-9 . _ + -, not starting with "
             "'.' or '-' (it names the output folder runs/<name> and prefixes the case names)");
      sw.name = s->get();
    } else if (key == "template") {
      auto s = v.as_string();
      if (!s)
        fail(file, &v, "sweep.template must be a string (a case file, relative to the sweep file)");
      sw.template_file =
          fs::path(s->get()).is_absolute() ? fs::path(s->get()) : file.parent_path() / s->get();
    } else if (key == "jobs") {
      auto i = v.as_integer();
      if (!i || i->get() < 0 || i->get() > 1024)
        fail(file, &v,
             "sweep.jobs must be an integer in [0, 1024] (0: the CPUs this process may use)");
      sw.jobs = static_cast<int>(i->get());
    } else {
      fail(file, &v, "unknown key sweep." + key + " (allowed: name, template, jobs)");
    }
  }
  if (sw.name.empty())
    fail(file, head, "sweep.name is required");
  if (sw.template_file.empty())
    fail(file, head, "sweep.template is required");
  try {
    sw.template_text = read_input_file(sw.template_file, "sweep template");
  } catch (const CaseError &e) {
    fail(file, root["sweep"]["template"].node(), std::string("sweep.template: ") + e.what());
  }

  std::vector<std::string> common;
  std::set<std::string> set_keys;
  if (auto set = root["set"].as_table())
    for (auto &&[k, v] : *set) {
      const std::string key(k.str());
      check_key(file, &v, key);
      set_keys.insert(key);
      common.push_back(key + "=" + value_text(file, key, v).toml);
    }

  // The grid: keys in the file's (sorted) order; each a non-empty array of scalars.
  struct Axis {
    std::string key;
    std::vector<ValueText> values;
  };
  std::vector<Axis> axes;
  if (auto grid = root["grid"].as_table())
    for (auto &&[k, v] : *grid) {
      Axis a{std::string(k.str()), {}};
      check_key(file, &v, a.key);
      if (set_keys.count(a.key))
        fail(file, &v,
             "grid '" + a.key + "' is also set in [set]: give each key in one place only");
      auto arr = v.as_array();
      if (!arr || arr->empty())
        fail(file, &v, "grid '" + a.key + "' must be a non-empty array of values");
      for (auto &e : *arr)
        a.values.push_back(value_text(file, a.key, e));
      axes.push_back(std::move(a));
      sw.parameter_keys.push_back(axes.back().key);
    }

  // The number of points, before any is generated (each is validated, which takes time).
  std::size_t n_points = axes.empty() ? 0 : 1;
  bool too_many = false;
  for (const auto &a : axes) {
    too_many = too_many || n_points > kMaxSweepPoints / a.values.size();
    n_points = too_many ? kMaxSweepPoints : n_points * a.values.size();
  }
  if (auto runs = root["runs"].as_array())
    n_points += runs->size();
  if (too_many || n_points > kMaxSweepPoints)
    fail(
        file, root["grid"].node(),
        "the sweep has " +
            (too_many ? "more than " + std::to_string(kMaxSweepPoints) : std::to_string(n_points)) +
            " points; at most " + std::to_string(kMaxSweepPoints) +
            " allowed (docs/sweeps.md; split it into several sweeps)");

  std::set<std::string> names;
  std::map<std::string, std::string> drops; // effective case without its name -> point name
  auto add_point = [&](SweepPoint p, const toml::node *where) {
    if (p.name.empty())
      p.name = "base";
    // The point's folder DIR/<name> and its log DIR/logs/<name>.log are file names.
    if (p.name.size() + 4 > kMaxFileNameBytes)
      fail(
          file, where,
          "point folder name '" + p.name.substr(0, 40) + "...' has " +
              std::to_string(p.name.size()) + " bytes; at most " +
              std::to_string(kMaxFileNameBytes - 4) +
              " allowed (255, the file-name limit, less '.log'): use shorter values or fewer keys");
    if (!names.insert(p.name).second)
      fail(file, where,
           "two points of the sweep have the same folder name '" + p.name +
               "' (a name is built from the last part of each key and its value: keys such as "
               "fluid.alpha and artificial_viscosity.alpha give the same name; put them in "
               "separate sweeps, or vary only one of them)");
    p.overrides.insert(p.overrides.begin(), common.begin(), common.end());
    p.overrides.push_back("case.name=\"" + sw.name + "_" + p.name + "\"");
    // The template's description names the template's drop, not this point's.
    p.overrides.push_back("case.description=\"point '" + p.name + "' of sweep '" + sw.name + "'\"");
    std::map<std::string, std::string> echo;
    try {
      echo = parse_case(sw.template_text, sw.template_file.string(), p.overrides).echo;
    } catch (const CaseError &e) {
      fail(file, where, "point '" + p.name + "' gives an invalid case: " + e.what());
    }
    p.case_toml = to_toml(echo);
    // A key given at the value it has anyway (the template's own) names a second folder for one
    // drop.
    echo.erase("case.name");
    echo.erase("case.description");
    const auto [twin, fresh] = drops.emplace(to_toml(echo), p.name);
    if (!fresh)
      fail(file, where,
           "points '" + twin->second + "' and '" + p.name +
               "' are the same drop (their effective cases differ only in case.name): give each "
               "drop once");
    sw.points.push_back(std::move(p));
  };

  // Cartesian product, the last axis fastest.
  if (!axes.empty()) {
    std::vector<std::size_t> idx(axes.size(), 0);
    for (;;) {
      SweepPoint p;
      for (std::size_t a = 0; a < axes.size(); ++a) {
        const auto &v = axes[a].values[idx[a]];
        p.overrides.push_back(axes[a].key + "=" + v.toml);
        p.parameters[axes[a].key] = v.plain;
        p.name += (p.name.empty() ? "" : "-") + name_part(axes[a].key, v.plain);
      }
      add_point(std::move(p), root["grid"].node());
      std::size_t a = axes.size();
      while (a > 0 && ++idx[a - 1] == axes[a - 1].values.size())
        idx[--a] = 0;
      if (a == 0)
        break;
    }
  }
  if (auto runs = root["runs"].node()) {
    auto arr = runs->as_array();
    if (!arr)
      fail(file, runs, "'runs' must be an array of tables: [[runs]]");
    for (auto &e : *arr) {
      auto t = e.as_table();
      if (!t || t->empty())
        fail(file, &e, "each [[runs]] entry must be a non-empty table of case keys");
      SweepPoint p;
      for (auto &&[k, v] : *t) {
        const std::string key(k.str());
        check_key(file, &v, key);
        if (set_keys.count(key))
          fail(file, &v,
               "[[runs]] key '" + key + "' is also set in [set]: give each key in one place only");
        const auto vt = value_text(file, key, v);
        p.overrides.push_back(key + "=" + vt.toml);
        p.parameters[key] = vt.plain;
        p.name += (p.name.empty() ? "" : "-") + name_part(key, vt.plain);
        if (std::find(sw.parameter_keys.begin(), sw.parameter_keys.end(), key) ==
            sw.parameter_keys.end())
          sw.parameter_keys.push_back(key);
      }
      add_point(std::move(p), &e);
    }
  }
  if (sw.points.empty())
    fail(file, nullptr, "the sweep has no point: give [grid] lists or [[runs]] tables");
  return sw;
}

namespace {

// A non-negative decimal integer (digits only, no sign, no spaces) into `v`; false otherwise.
bool index_text(const std::string &s, std::size_t &v) {
  if (s.empty() || s.size() > 9 ||
      !std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); }))
    return false;
  v = static_cast<std::size_t>(std::stoul(s));
  return true;
}

} // namespace

std::size_t find_sweep_point(const Sweep &sw, const std::string &key, const std::string &option) {
  const std::size_t n = sw.points.size();
  const std::string allowed = "allowed: an index 0 to " + std::to_string(n - 1) +
                              " or a point name (vdwsph sweep " + sw.file.string() + " --list)";
  if (std::size_t k = 0; index_text(key, k)) {
    if (k < n)
      return k;
    throw CaseError(option + " " + key + ": the sweep " + sw.file.string() + " has " +
                    std::to_string(n) + " points; " + allowed);
  }
  for (std::size_t k = 0; k < n; ++k)
    if (sw.points[k].name == key)
      return k;
  throw CaseError(option + " '" + key + "': no point of the sweep " + sw.file.string() +
                  " has this index or name; " + allowed);
}

std::vector<std::size_t> sweep_shard(const Sweep &sw, const std::string &shard,
                                     const std::string &option) {
  const std::size_t n = sw.points.size();
  const auto slash = shard.find('/');
  std::size_t i = 0, count = 0;
  const bool parsed = slash != std::string::npos && index_text(shard.substr(0, slash), i) &&
                      index_text(shard.substr(slash + 1), count);
  const std::string allowed =
      "allowed: I/N with 1 <= N <= " + std::to_string(n) + " (the sweep's points) and 0 <= I < N";
  if (!parsed)
    throw CaseError(option + " '" + shard + "': expected I/N, two integers (e.g. 0/4); " + allowed);
  if (count < 1 || count > n || i >= count)
    throw CaseError(option + " " + shard + ": " +
                    (count < 1 || count > n ? "N = " + std::to_string(count) + " shards of " +
                                                  std::to_string(n) + " points"
                                            : "shard I = " + std::to_string(i) + " of N = " +
                                                  std::to_string(count) + " (I counts from 0)") +
                    "; " + allowed);
  std::vector<std::size_t> points;
  for (std::size_t k = i; k < n; k += count)
    points.push_back(k);
  return points;
}

void write_sweep_list(const Sweep &sw, std::ostream &out, bool json) {
  if (!json) {
    for (std::size_t k = 0; k < sw.points.size(); ++k)
      out << k << "\t" << sw.points[k].name << "\n";
    return;
  }
  nlohmann::json points = nlohmann::json::array();
  for (std::size_t k = 0; k < sw.points.size(); ++k)
    points.push_back(
        {{"index", k}, {"name", sw.points[k].name}, {"parameters", sw.points[k].parameters}});
  out << nlohmann::json{{"sweep", sw.name},
                        {"sweep_file", sw.file.string()},
                        {"parameter_keys", sw.parameter_keys},
                        {"points", std::move(points)}}
             .dump(2)
      << "\n";
}

} // namespace vdw
