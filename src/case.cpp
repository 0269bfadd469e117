#include "vdwsph/case.hpp"

#include "vdwsph/integrators/butcher_tables.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

namespace vdw {

namespace {

std::string where(const std::string& source, const toml::node* node) {
  std::ostringstream s;
  s << source;
  if (node && node->source().begin.line > 0)
    s << ":" << node->source().begin.line;
  return s.str();
}

// Reads typed keys from the table, remembers which were read, and records the echo.
class Reader {
public:
  Reader(toml::table& root, std::string source, std::map<std::string, const toml::node*>& origin)
      : root_(root), source_(std::move(source)), origin_(origin) {}

  template <class T, class Check>
  void get(const std::string& section, const std::string& key, T& value, Check&& check,
           const char* allowed, std::map<std::string, std::string>& echo) {
    const std::string path = section + "." + key;
    used_.insert(path);
    const toml::node* node = root_.at_path(path).node();
    if (node) {
      std::optional<T> v;
      if constexpr (std::is_same_v<T, double>) {
        if (node->is_integer())
          v = static_cast<double>(node->as_integer()->get());
        else
          v = node->value<double>();
      } else if constexpr (std::is_same_v<T, bool>) {
        if (node->is_boolean())
          v = node->as_boolean()->get();
      } else if constexpr (std::is_integral_v<T>) {
        if (node->is_integer()) {
          const std::int64_t i = node->as_integer()->get();
          if (!std::in_range<T>(i))
            fail(path, node, text(*node),
                 "must be an integer in [" + std::to_string(std::numeric_limits<T>::min()) + ", " +
                     std::to_string(std::numeric_limits<T>::max()) + "]");
          v = static_cast<T>(i);
        }
      } else {
        v = node->value<T>();
      }
      if (!v)
        fail(path, node, text(*node), std::string("must be ") + type_name<T>());
      value = *v;
    }
    if (!check(value))
      fail(path, node, node ? text(*node) : echo_text(value) + " (default)", allowed);
    echo[path] = echo_text(value);
  }

  [[noreturn]] void fail(const std::string& path, const toml::node* node, const std::string& given,
                         const std::string& allowed) const {
    auto it = origin_.find(path);
    const std::string src = it != origin_.end() ? "--set" : where(source_, node);
    throw CaseError(src + ": key '" + path + "' = " + given + ": " + allowed);
  }

  void reject_unknown() const {
    for (auto&& [section, node] : root_) {
      const std::string s(section.str());
      if (!node.is_table())
        throw CaseError(where(source_, &node) + ": top-level key '" + s +
                        "' is not a section; allowed sections: " + known_sections());
      for (auto&& [key, sub] : *node.as_table()) {
        const std::string path = s + "." + std::string(key.str());
        if (!used_.count(path))
          throw CaseError((origin_.count(path) ? std::string("--set") : where(source_, &sub)) +
                          ": unknown key '" + path + "'" + suggestion(s));
      }
    }
  }

private:
  toml::table& root_;
  std::string source_;
  std::map<std::string, const toml::node*>& origin_;
  std::set<std::string> used_;

  std::string known_sections() const {
    std::set<std::string> s;
    for (auto& p : used_)
      s.insert(p.substr(0, p.find('.')));
    std::string out;
    for (auto& x : s)
      out += (out.empty() ? "" : ", ") + x;
    return out;
  }
  std::string suggestion(const std::string& section) const {
    std::string keys;
    for (auto& p : used_)
      if (p.rfind(section + ".", 0) == 0)
        keys += (keys.empty() ? "" : ", ") + p.substr(section.size() + 1);
    if (keys.empty())
      return "; allowed sections: " + known_sections();
    return "; allowed keys in [" + section + "]: " + keys;
  }
  static std::string text(const toml::node& n) {
    std::ostringstream s;
    n.visit([&](auto&& v) { s << v; });
    return s.str();
  }
  template <class T> static std::string echo_text(const T& v) {
    std::ostringstream s;
    if constexpr (std::is_same_v<T, bool>)
      s << (v ? "true" : "false");
    else if constexpr (std::is_same_v<T, std::string>)
      s << toml::value<std::string>(v);
    else if constexpr (std::is_same_v<T, double>)
      s << toml::value<double>(v);
    else
      s << v;
    return s.str();
  }
  template <class T> static const char* type_name() {
    if constexpr (std::is_same_v<T, bool>)
      return "a boolean (true or false)";
    else if constexpr (std::is_same_v<T, double>)
      return "a number";
    else if constexpr (std::is_integral_v<T>)
      return "an integer";
    else
      return "a string";
  }
};

void apply_override(toml::table& root, const std::string& assignment,
                    std::map<std::string, const toml::node*>& origin) {
  const auto eq = assignment.find('=');
  const std::string path = eq == std::string::npos ? "" : assignment.substr(0, eq);
  const auto dot = path.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot == 0 || dot + 1 == path.size())
    throw CaseError("--set '" + assignment + "': expected section.key=value");
  const std::string section = path.substr(0, dot), key = path.substr(dot + 1);
  const std::string value = assignment.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    parsed = toml::table{{"v", value}}; // a bare word is a string: --set time.integrator=rk4
  }
  if (!root.contains(section))
    root.insert(section, toml::table{});
  auto* tbl = root[section].as_table();
  if (!tbl)
    throw CaseError("--set '" + assignment + "': '" + section + "' is not a section");
  tbl->insert_or_assign(key, *parsed.get("v"));
  origin[path] = nullptr;
}

std::string erk_table_names() {
  std::string s = "allowed (vdwsph integrators lists them): ";
  for (const auto& t : erk_tables())
    s += t.name + (&t == &erk_tables().back() ? "" : ", ");
  return s;
}

template <class T> auto positive = [](const T& v) { return v > T{0}; };
auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
auto any_bool = [](bool) { return true; };
auto finite_positive = [](double v) { return std::isfinite(v) && v > 0.0; };

} // namespace

Case parse_case(const std::string& toml_text, const std::string& source_name,
                const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << source_name << ":" << e.source().begin.line << ": TOML syntax error: " << e.description();
    throw CaseError(s.str());
  }
  std::map<std::string, const toml::node*> origin;
  for (auto& o : overrides)
    apply_override(root, o, origin);

  Case c;
  c.file = source_name;
  auto& m = c.model;
  auto& e = c.echo;
  Reader r(root, source_name, origin);
  auto any_string = [](const std::string&) { return true; };
  r.get("case", "name", c.name, [](const std::string& s) { return !s.empty(); }, "must be a non-empty string", e);
  r.get("case", "description", c.description, any_string, "", e);

  r.get("box", "L", m.box.L, finite_positive, "must be a finite number > 0", e);

  r.get("lattice", "nx", c.lattice.nx, positive<int>, "must be an integer >= 1", e);
  r.get("lattice", "ny", c.lattice.ny, positive<int>, "must be an integer >= 1", e);
  r.get("lattice", "spacing", c.lattice.spacing, finite_positive, "must be > 0", e);
  r.get("lattice", "jitter", c.lattice.jitter, [](double v) { return v >= 0.0 && v < 1.0; },
        "must be in [0, 1) (fraction of the spacing)", e);
  r.get("lattice", "seed", c.lattice.seed, [](std::uint64_t) { return true; }, "", e);

  r.get("fluid", "mass", c.mass, finite_positive, "must be > 0", e);
  r.get("fluid", "kB", m.eos.kB, finite_positive, "must be > 0", e);
  r.get("fluid", "alpha", m.eos.alpha, non_negative, "must be >= 0", e);
  r.get("fluid", "beta", m.eos.beta, finite_positive, "must be > 0", e);
  r.get("fluid", "T0", c.T0, finite_positive, "must be > 0", e);

  r.get("transport", "eta", m.eta, non_negative, "must be >= 0", e);
  r.get("transport", "zeta", m.zeta, non_negative, "must be >= 0", e);
  r.get("transport", "kappa", m.kappa, non_negative, "must be >= 0", e);
  r.get("korteweg", "K", m.K, non_negative, "must be >= 0", e);

  std::string kernel_type{kernel_name(m.kernel)};
  r.get(
      "kernel", "type", kernel_type,
      [](const std::string &s) { return s == "lucy" || s == "wendland-c2"; },
      "allowed: lucy (the paper's), wendland-c2", e);
  m.kernel = kernel_type == "lucy" ? KernelType::lucy : KernelType::wendland_c2;
  r.get("kernel", "h0", m.h0, finite_positive, "must be > 0", e);
  r.get("kernel", "H0", m.H0, finite_positive, "must be > 0", e);

  r.get("adke", "enabled", m.adke.enabled, any_bool, "", e);
  r.get("adke", "k", m.adke.k, finite_positive, "must be > 0", e);
  r.get("adke", "epsilon", m.adke.epsilon, [](double v) { return v >= 0.0 && v <= 1.0; },
        "must be in [0, 1]", e);
  r.get("adke", "lambda_min", m.adke.lambda_min, non_negative, "must be >= 0", e);
  r.get("adke", "lambda_max", m.adke.lambda_max, [](double v) { return v > 0.0; },
        "must be > 0 (inf: only the box cap L/(2 H0) applies)", e);
  r.get("adke", "reference_density", m.adke.reference_density, non_negative,
        "must be >= 0 (0: the geometric mean of Eq. 24)", e);
  r.get("adke", "pilot_h", m.adke.pilot_h, non_negative, "must be >= 0 (0: kernel.h0)", e);
  r.get("adke", "scale_long_range", m.adke.scale_long_range, any_bool, "", e);

  r.get("terms", "viscosity", m.viscosity, any_bool, "", e);
  r.get("terms", "conduction", m.conduction, any_bool, "", e);
  r.get("terms", "korteweg", m.korteweg, any_bool, "", e);
  r.get("terms", "cohesion", m.cohesion, any_bool, "", e);
  r.get("terms", "energy", m.energy, any_bool, "", e);

  r.get("time", "integrator", c.time.integrator,
        [](const std::string& s) {
          return s == "verlet-pc" || s == "erk" || s == "cvode-adams" || s == "cvode-bdf";
        },
        "allowed: verlet-pc, erk, cvode-adams, cvode-bdf", e);
  r.get("time", "erk_table", c.time.erk_table,
        [](const std::string& s) {
          for (const auto& t : erk_tables())
            if (t.name == s)
              return true;
          return false;
        },
        erk_table_names().c_str(), e);
  r.get("time", "adaptive", c.time.adaptive, any_bool, "", e);
  r.get("time", "rtol", c.time.rtol, finite_positive, "must be > 0", e);
  r.get("time", "atol_position", c.time.atol_position, finite_positive, "must be > 0", e);
  r.get("time", "atol_velocity", c.time.atol_velocity, finite_positive, "must be > 0", e);
  r.get("time", "atol_energy", c.time.atol_energy, finite_positive, "must be > 0", e);
  r.get("time", "max_steps", c.time.max_steps, [](long v) { return v > 0; },
        "must be an integer >= 1", e);
  r.get(
      "time", "anderson_depth", c.time.anderson_depth, [](long v) { return v >= 0 && v <= 16; },
      "must be an integer in [0, 16]", e);
  r.get("time", "dt", c.time.dt, finite_positive, "must be > 0", e);
  r.get("time", "t_end", c.time.t_end, finite_positive, "must be > 0", e);

  r.get("output", "snapshot_every", c.output.snapshot_every, finite_positive, "must be > 0", e);
  r.get("output", "diagnostics_every", c.output.diagnostics_every, finite_positive,
        "must be > 0", e);
  r.get("output", "splash", c.output.splash, any_bool, "", e);
  r.get("output", "analyze", c.output.analyze, any_bool, "", e);
  r.get("output", "plots", c.output.plots, any_bool, "", e);

  auto& eq = c.equilibrium;
  auto fraction = [](double v) { return std::isfinite(v) && v > 0.0 && v < 1.0; };
  r.get("equilibrium", "enabled", eq.enabled, any_bool, "", e);
  r.get("equilibrium", "stop", eq.stop, any_bool, "", e);
  r.get("equilibrium", "check_every", eq.check_every, finite_positive, "must be > 0", e);
  r.get("equilibrium", "window", eq.window, finite_positive, "must be > 0", e);
  r.get("equilibrium", "kinetic_tol", eq.kinetic_tol, fraction, "must be in (0, 1)", e);
  r.get("equilibrium", "temperature_tol", eq.temperature_tol, fraction, "must be in (0, 1)", e);
  r.get("equilibrium", "drift_T", eq.drift_T, fraction, "must be in (0, 1)", e);
  r.get("equilibrium", "drift_rho", eq.drift_rho, fraction, "must be in (0, 1)", e);
  r.get("equilibrium", "drift_R", eq.drift_R, fraction, "must be in (0, 1)", e);
  r.get("equilibrium", "drift_rho_vapor", eq.drift_rho_vapor, fraction, "must be in (0, 1)", e);
  r.reject_unknown();

  // Checks that relate several keys.
  auto node = [&](const char* path) { return root.at_path(path).node(); };
  auto fail = [&](const char* path, const std::string& given, const std::string& allowed) {
    r.fail(path, node(path), given, allowed);
  };
  m.T_isothermal = c.T0;
  if (m.H0 < m.h0)
    fail("kernel.H0", e["kernel.H0"], "must be >= kernel.h0 = " + e["kernel.h0"]);
  const double support = m.needs_long_range() ? m.H0 : m.h0;
  if (support > m.box.max_cutoff())
    fail(m.needs_long_range() ? "kernel.H0" : "kernel.h0", e[m.needs_long_range() ? "kernel.H0" : "kernel.h0"],
         "the kernel support must not exceed half the box, L/2 = " + std::to_string(m.box.L / 2));
  if (m.pilot_h() > m.box.max_cutoff())
    fail("adke.pilot_h", e["adke.pilot_h"],
         "the pilot smoothing length must not exceed half the box, L/2 = " +
             std::to_string(m.box.L / 2));
  if (m.adke.lambda_min > m.adke.lambda_max)
    fail("adke.lambda_min", e["adke.lambda_min"], "must be <= adke.lambda_max = " + e["adke.lambda_max"]);
  if (c.initial_density() >= m.eos.rho_max())
    fail("fluid.mass", e["fluid.mass"],
         "the initial density mass/spacing^2 = " + std::to_string(c.initial_density()) +
             " must be below close packing 1/beta = " + std::to_string(m.eos.rho_max()));
  constexpr std::int64_t kMaxParticles = 100'000'000; // 1e8: ~10 GB of state and fields
  if (static_cast<std::int64_t>(c.lattice.nx) * c.lattice.ny > kMaxParticles)
    fail("lattice.nx", e["lattice.nx"],
         "nx * ny = " + std::to_string(static_cast<std::int64_t>(c.lattice.nx) * c.lattice.ny) +
             " particles exceeds the limit of 1e8");
  const double side_x = c.lattice.nx * c.lattice.spacing, side_y = c.lattice.ny * c.lattice.spacing;
  if (side_x > m.box.L || side_y > m.box.L)
    fail("lattice.nx", e["lattice.nx"],
         "the lattice (" + std::to_string(side_x) + " x " + std::to_string(side_y) +
             ") must fit in the box L = " + e["box.L"]);
  if (c.time.anderson_depth != 0 && c.time.integrator != "cvode-adams")
    fail("time.anderson_depth", e["time.anderson_depth"],
         "must be 0 unless time.integrator = 'cvode-adams' (the only fixed-point iteration; "
         "time.integrator is " +
             e["time.integrator"] + ")");
  if (c.time.integrator == "erk" && c.time.adaptive && erk_table(c.time.erk_table).embedding_order == 0)
    fail("time.erk_table", e["time.erk_table"],
         "has no embedded error estimate: use it with time.adaptive = false");
  if (eq.window < eq.check_every)
    fail("equilibrium.window", e["equilibrium.window"],
         "must be >= equilibrium.check_every = " + e["equilibrium.check_every"]);
  {
    const double ratio = eq.check_every / c.output.diagnostics_every;
    if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
      fail("equilibrium.check_every", e["equilibrium.check_every"],
           "must be a multiple of output.diagnostics_every = " + e["output.diagnostics_every"]);
  }
  if (c.time.dt > c.time.t_end)
    fail("time.dt", e["time.dt"], "must not exceed time.t_end = " + e["time.t_end"]);
  return c;
}

Case load_case(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw CaseError(file.string() + ": cannot open the case file");
  std::ostringstream text;
  text << in.rdbuf();
  Case c = parse_case(text.str(), file.string(), overrides);
  c.file = file;
  return c;
}

bool same_effective_case(const std::string &stored, const std::string &expected) {
  if (stored == expected)
    return true;
  try {
    return to_toml(parse_case(stored, "case.toml")) == expected;
  } catch (const CaseError &) {
    return false;
  }
}

std::string to_toml(const Case& c) {
  std::ostringstream s;
  std::string section;
  for (auto& [path, value] : c.echo) {
    const auto dot = path.find('.');
    const std::string sec = path.substr(0, dot);
    if (sec != section) {
      s << (section.empty() ? "" : "\n") << "[" << sec << "]\n";
      section = sec;
    }
    s << path.substr(dot + 1) << " = " << value << "\n";
  }
  return s.str();
}

} // namespace vdw
