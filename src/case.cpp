#include "vdwsph/case.hpp"

#include "vdwsph/integrators/butcher_tables.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <utility>

namespace vdw {

namespace {

std::string where(const std::string &source, const toml::node *node) {
  std::ostringstream s;
  s << source;
  if (node && node->source().begin.line > 0)
    s << ":" << node->source().begin.line;
  return s.str();
}

// Reads typed keys from the table, remembers which were read, and records the echo.
class Reader {
public:
  Reader(toml::table &root, std::string source, std::map<std::string, const toml::node *> &origin)
      : root_(root), source_(std::move(source)), origin_(origin) {}

  template <class T, class Check>
  void get(const std::string &section, const std::string &key, T &value, Check &&check,
           const char *allowed, std::map<std::string, std::string> &echo) {
    const std::string path = section + "." + key;
    used_.insert(path);
    const toml::node *node = root_.at_path(path).node();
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

  [[noreturn]] void fail(const std::string &path, const toml::node *node, const std::string &given,
                         const std::string &allowed) const {
    auto it = origin_.find(path);
    const std::string src = it != origin_.end() ? "--set" : where(source_, node);
    throw CaseError(src + ": key '" + path + "' = " + given + ": " + allowed);
  }

  void reject_unknown() const {
    for (auto &&[section, node] : root_) {
      const std::string s(section.str());
      if (!node.is_table())
        throw CaseError(where(source_, &node) + ": top-level key '" + s +
                        "' is not a section; allowed sections: " + known_sections());
      for (auto &&[key, sub] : *node.as_table()) {
        const std::string path = s + "." + std::string(key.str());
        if (!used_.count(path))
          throw CaseError((origin_.count(path) ? std::string("--set") : where(source_, &sub)) +
                          ": unknown key '" + path + "'" + suggestion(s));
      }
    }
  }

private:
  toml::table &root_;
  std::string source_;
  std::map<std::string, const toml::node *> &origin_;
  std::set<std::string> used_;

  std::string known_sections() const {
    std::set<std::string> s;
    for (auto &p : used_)
      s.insert(p.substr(0, p.find('.')));
    std::string out;
    for (auto &x : s)
      out += (out.empty() ? "" : ", ") + x;
    return out;
  }
  std::string suggestion(const std::string &section) const {
    std::string keys;
    for (auto &p : used_)
      if (p.rfind(section + ".", 0) == 0)
        keys += (keys.empty() ? "" : ", ") + p.substr(section.size() + 1);
    if (keys.empty())
      return "; allowed sections: " + known_sections();
    return "; allowed keys in [" + section + "]: " + keys;
  }
  static std::string text(const toml::node &n) {
    std::ostringstream s;
    n.visit([&](auto &&v) { s << v; });
    return s.str();
  }
  template <class T> static std::string echo_text(const T &v) {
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
  template <class T> static const char *type_name() {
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

void apply_override(toml::table &root, const std::string &assignment,
                    std::map<std::string, const toml::node *> &origin) {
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
  } catch (const toml::parse_error &) {
    // Digits that TOML cannot hold are a number out of range, not a bare word.
    if (value.find_first_not_of("+-0123456789_") == std::string::npos &&
        value.find_first_of("0123456789") != std::string::npos)
      throw CaseError("--set: key '" + path + "' = " + value +
                      ": integer out of range (a case integer is 64-bit, at most "
                      "9223372036854775807 in magnitude; the key's own range is narrower)");
    parsed = toml::table{{"v", value}}; // a bare word is a string: --set time.integrator=rk4
  }
  // "v = 0.7\nfluid.mass = 0.5" parses, but everything after the value would be dropped silently.
  if (parsed.size() != 1)
    throw CaseError("--set '" + assignment + "': the value of '" + path +
                    "' must be a single TOML value (one --set per key)");
  if (!root.contains(section))
    root.insert(section, toml::table{});
  auto *tbl = root[section].as_table();
  if (!tbl)
    throw CaseError("--set '" + assignment + "': '" + section + "' is not a section");
  tbl->insert_or_assign(key, *parsed.get("v"));
  origin[path] = nullptr;
}

std::string erk_table_names() {
  std::string s = "allowed (vdwsph integrators lists them): ";
  for (const auto &t : erk_tables())
    s += t.name + (&t == &erk_tables().back() ? "" : ", ");
  return s;
}

template <class T> auto positive = [](const T &v) { return v > T{0}; };

// case.name becomes a folder name (runs/<name>) and an HDF5 attribute: a single path component.
constexpr std::size_t kMaxNameBytes = 255; // NAME_MAX of Linux file systems
bool safe_name(const std::string &s) {
  if (s.empty() || s.size() > kMaxNameBytes || s.front() == '.' || s.front() == '-')
    return false;
  for (const unsigned char ch : s)
    if (!(std::isalnum(ch) || ch == '.' || ch == '_' || ch == '+' || ch == '-'))
      return false;
  return true;
}
// case.description is echoed as an HDF5 string attribute (at most 64 KiB, cut at a NUL).
constexpr std::size_t kMaxDescriptionBytes = 4096;
bool safe_description(const std::string &s) {
  if (s.size() > kMaxDescriptionBytes)
    return false;
  for (const unsigned char ch : s)
    if ((ch < 0x20 && ch != '\n' && ch != '\t') || ch == 0x7f)
      return false;
  return true;
}
auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
auto any_bool = [](bool) { return true; };
auto finite_positive = [](double v) { return std::isfinite(v) && v > 0.0; };

// A number for messages: 6 significant digits, never hundreds of digits.
std::string num6(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

} // namespace

Case parse_case(const std::string &toml_text, const std::string &source_name,
                const std::vector<std::string> &overrides) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error &e) {
    std::ostringstream s;
    s << source_name << ":" << e.source().begin.line << ": TOML syntax error: " << e.description();
    throw CaseError(s.str());
  }
  std::map<std::string, const toml::node *> origin;
  for (auto &o : overrides)
    apply_override(root, o, origin);

  Case c;
  c.file = source_name;
  auto &m = c.model;
  auto &e = c.echo;
  Reader r(root, source_name, origin);
  r.get("case", "name", c.name, safe_name,
        "must be 1 to 255 characters from A-Z a-z 0-9 . _ + -, not starting with '.' or '-' "
        "(it names the output folder runs/<name>)",
        e);
  r.get("case", "description", c.description, safe_description,
        "must be at most 4096 bytes, without control characters other than newline and tab", e);

  r.get("box", "L", m.box.L, finite_positive, "must be a finite number > 0", e);

  r.get("lattice", "nx", c.lattice.nx, positive<int>, "must be an integer >= 1", e);
  r.get("lattice", "ny", c.lattice.ny, positive<int>, "must be an integer >= 1", e);
  r.get("lattice", "spacing", c.lattice.spacing, finite_positive, "must be > 0", e);
  r.get(
      "lattice", "jitter", c.lattice.jitter, [](double v) { return v >= 0.0 && v < 1.0; },
      "must be in [0, 1) (fraction of the spacing)", e);
  r.get(
      "lattice", "seed", c.lattice.seed, [](std::uint64_t) { return true; }, "", e);

  r.get("fluid", "mass", c.mass, finite_positive, "must be > 0", e);
  r.get("fluid", "kB", m.eos.kB, finite_positive, "must be > 0", e);
  r.get("fluid", "alpha", m.eos.alpha, finite_positive,
        "must be a finite number > 0: the attraction sets the critical point T_c = 8 alpha / "
        "(27 beta kB) that the analysis and the health check refer to, and alpha = 0 has none "
        "(terms.cohesion = false switches the attraction off in the dynamics)",
        e);
  r.get("fluid", "beta", m.eos.beta, finite_positive, "must be > 0", e);
  r.get("fluid", "T0", c.T0, finite_positive, "must be > 0", e);

  r.get("transport", "eta", m.eta, non_negative, "must be >= 0", e);
  r.get("transport", "zeta", m.zeta, non_negative, "must be >= 0", e);
  r.get("transport", "kappa", m.kappa, non_negative, "must be >= 0", e);
  std::string conduction_form = m.conduction_form == ConductionForm::flux ? "flux" : "pairwise";
  r.get(
      "transport", "conduction_form", conduction_form,
      [](const std::string &s) { return s == "flux" || s == "pairwise"; },
      "allowed: flux (Eq. 12 as printed), pairwise (heat from hot to cold at any density, "
      "docs/deviations.md section 12)",
      e);
  m.conduction_form = conduction_form == "flux" ? ConductionForm::flux : ConductionForm::pairwise;
  r.get("korteweg", "K", m.K, non_negative, "must be >= 0", e);
  r.get("artificial_viscosity", "alpha", m.artificial_viscosity.alpha, non_negative, "must be >= 0",
        e);
  r.get("artificial_viscosity", "beta", m.artificial_viscosity.beta, non_negative, "must be >= 0",
        e);

  std::string kernel_type{kernel_name(m.kernel)};
  r.get(
      "kernel", "type", kernel_type,
      [](const std::string &s) { return s == "lucy" || s == "wendland-c2"; },
      "allowed: lucy (the paper's), wendland-c2", e);
  m.kernel = kernel_type == "lucy" ? KernelType::lucy : KernelType::wendland_c2;
  r.get("kernel", "h0", m.h0, finite_positive, "must be > 0", e);
  r.get("kernel", "H0", m.H0, finite_positive, "must be > 0", e);
  r.get("kernel", "renormalize_pressure", m.renormalize_pressure, any_bool, "", e);

  r.get("adke", "enabled", m.adke.enabled, any_bool, "", e);
  r.get("adke", "k", m.adke.k, finite_positive, "must be > 0", e);
  r.get(
      "adke", "epsilon", m.adke.epsilon, [](double v) { return v >= 0.0 && v <= 1.0; },
      "must be in [0, 1]", e);
  r.get("adke", "lambda_min", m.adke.lambda_min, non_negative, "must be >= 0", e);
  r.get(
      "adke", "lambda_max", m.adke.lambda_max, [](double v) { return v > 0.0; },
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
  r.get("terms", "artificial_viscosity", m.artificial_viscosity.enabled, any_bool, "", e);

  std::string integrator(integrator_name(c.time.integrator));
  const std::string integrators_allowed = "allowed: " + integrator_names();
  r.get(
      "time", "integrator", integrator,
      [](const std::string &s) { return find_integrator(s).has_value(); },
      integrators_allowed.c_str(), e);
  c.time.integrator = *find_integrator(integrator);
  r.get(
      "time", "erk_table", c.time.erk_table,
      [](const std::string &s) {
        for (const auto &t : erk_tables())
          if (t.name == s)
            return true;
        return false;
      },
      erk_table_names().c_str(), e);
  r.get("time", "adaptive", c.time.adaptive, any_bool, "", e);
  // A relative tolerance of 1 or more bounds no error: the step control would accept any step.
  r.get(
      "time", "rtol", c.time.rtol, [](double v) { return v > 0.0 && v < 1.0; },
      "must be in (0, 1): a relative tolerance of 1 or more controls no error", e);
  r.get("time", "atol_position", c.time.atol_position, finite_positive, "must be > 0", e);
  r.get("time", "atol_velocity", c.time.atol_velocity, finite_positive, "must be > 0", e);
  r.get("time", "atol_energy", c.time.atol_energy, finite_positive, "must be > 0", e);
  r.get(
      "time", "max_steps", c.time.max_steps, [](long v) { return v > 0; },
      "must be an integer >= 1", e);
  r.get(
      "time", "anderson_depth", c.time.anderson_depth, [](long v) { return v >= 0 && v <= 16; },
      "must be an integer in [0, 16]", e);
  r.get("time", "dt", c.time.dt, finite_positive, "must be > 0", e);
  r.get("time", "t_end", c.time.t_end, finite_positive, "must be > 0", e);

  r.get("output", "snapshot_every", c.output.snapshot_every, finite_positive, "must be > 0", e);
  r.get("output", "diagnostics_every", c.output.diagnostics_every, finite_positive, "must be > 0",
        e);
  r.get("output", "splash", c.output.splash, any_bool, "", e);
  r.get("output", "analyze", c.output.analyze, any_bool, "", e);
  r.get("output", "plots", c.output.plots, any_bool, "", e);

  auto &eq = c.equilibrium;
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
  r.get(
      "health", "pair_floor", c.health.pair_floor,
      [](double v) { return std::isfinite(v) && v >= 0.0 && v < 1.0; },
      "must be in [0, 1): a fraction of lattice.spacing (0: the pair distance is not checked)", e);
  r.get(
      "health", "pair_dwell", c.health.pair_dwell,
      [](double v) { return std::isfinite(v) && v >= 0.0; },
      "must be >= 0: the simulated time a pair may stay below health.pair_floor (0: none)", e);
  r.reject_unknown();

  // Checks that relate several keys.
  auto node = [&](const char *path) { return root.at_path(path).node(); };
  auto fail = [&](const char *path, const std::string &given, const std::string &allowed) {
    r.fail(path, node(path), given, allowed);
  };
  m.T_isothermal = c.T0;
  // A check of several keys names the one given with --set (the last listed wins), else `first`:
  // --set box.L=1 is the cause of "kernel.H0 exceeds half the box", not the file's kernel.H0.
  auto set_key = [&](const char *first, std::initializer_list<const char *> keys) {
    const char *k = first;
    for (const char *key : keys)
      if (origin.count(key))
        k = key;
    return k;
  };
  {
    // Every analysis works in units of the critical point: it must be a normal number.
    const double Tc = m.eos.T_critical(), rho_c = m.eos.rho_critical(), p_c = m.eos.p_critical();
    auto normal = [](double v) { return std::isnormal(v) && v > 0.0; };
    const char *blame = "fluid.alpha"; // the key the user gave, when only one of them
    for (const char *k : {"fluid.kB", "fluid.beta", "fluid.alpha"})
      if (node(k) || origin.count(k))
        blame = k;
    if (!normal(Tc) || !normal(rho_c) || !normal(p_c))
      fail(blame, e[blame],
           "with fluid.kB = " + e["fluid.kB"] + ", fluid.alpha = " + e["fluid.alpha"] +
               ", fluid.beta = " + e["fluid.beta"] +
               " the critical point T_c = 8 alpha/(27 beta kB) = " + num6(Tc) +
               ", rho_c = 1/(3 beta) = " + num6(rho_c) + ", p_c = alpha/(27 beta^2) = " +
               num6(p_c) + " must be finite numbers > 0 (between 1e-308 and 1e308)");
  }
  if (m.energy && m.cohesion) {
    // The run recovers kB T = U + alpha rho from U = kB T - alpha rho: a thermal energy below
    // round-off of the cohesive one comes back as T = 0 at t = 0.
    const double ratio = m.eos.kB * c.T0 / (m.eos.alpha * c.initial_density());
    if (!(ratio >= 1e-9)) {
      const char *blame =
          set_key(node("fluid.kB") ? "fluid.kB" : "fluid.T0",
                  {"lattice.spacing", "fluid.mass", "fluid.alpha", "fluid.kB", "fluid.T0"});
      fail(blame, e[blame],
           "the thermal energy fluid.kB * fluid.T0 = " + num6(m.eos.kB * c.T0) + " is " +
               num6(ratio) + " of the cohesive energy fluid.alpha * rho0 = " +
               num6(m.eos.alpha * c.initial_density()) +
               " (rho0 = fluid.mass / lattice.spacing^2)" +
               "; below 1e-9 the temperature cannot be recovered from the internal energy");
    }
  }
  if (m.H0 < m.h0)
    fail("kernel.H0", e["kernel.H0"], "must be >= kernel.h0 = " + e["kernel.h0"]);
  const double support = m.needs_long_range() ? m.H0 : m.h0;
  if (support > m.box.max_cutoff()) {
    const char *range = m.needs_long_range() ? "kernel.H0" : "kernel.h0";
    const char *k = set_key(range, {"box.L", range});
    fail(k, e[k],
         std::string("the kernel support ") + range + " = " + e[range] +
             " must not exceed half the box, box.L / 2 = " + num6(m.box.L / 2));
  }
  if (m.pilot_h() > m.box.max_cutoff())
    fail("adke.pilot_h", e["adke.pilot_h"],
         "the pilot smoothing length must not exceed half the box, box.L / 2 = " +
             num6(m.box.L / 2));
  if (m.adke.lambda_min > m.adke.lambda_max)
    fail("adke.lambda_min", e["adke.lambda_min"],
         "must be <= adke.lambda_max = " + e["adke.lambda_max"]);
  if (c.initial_density() >= m.eos.rho_max()) {
    const char *k = set_key("fluid.mass", {"lattice.spacing", "fluid.beta", "fluid.mass"});
    fail(k, e[k],
         "the initial density fluid.mass / lattice.spacing^2 = " + num6(c.initial_density()) +
             " must be below close packing 1 / fluid.beta = " + num6(m.eos.rho_max()));
  }
  constexpr std::int64_t kMaxParticles = 100'000'000; // 1e8: ~10 GB of state and fields
  if (static_cast<std::int64_t>(c.lattice.nx) * c.lattice.ny > kMaxParticles)
    fail("lattice.nx", e["lattice.nx"],
         "nx * ny = " + std::to_string(static_cast<std::int64_t>(c.lattice.nx) * c.lattice.ny) +
             " particles exceeds the limit of 1e8");
  // The drop analysis (and so the equilibrium check) needs a liquid circle of at least
  // AnalysisOptions::min_liquid_particles = 10 particles.
  const std::int64_t n_particles = static_cast<std::int64_t>(c.lattice.nx) * c.lattice.ny;
  if (n_particles < 10 && (c.output.analyze || c.equilibrium.enabled)) {
    const char *k = set_key("lattice.nx", {"lattice.ny", "lattice.nx"});
    fail(k, e[k],
         "nx * ny = " + std::to_string(n_particles) +
             " particles; the drop analysis needs at least 10 (or output.analyze = false and "
             "equilibrium.enabled = false)");
  }
  const double side_x = c.lattice.nx * c.lattice.spacing, side_y = c.lattice.ny * c.lattice.spacing;
  if (side_x > m.box.L || side_y > m.box.L) {
    const char *k = set_key("lattice.nx", {"box.L", "lattice.spacing", "lattice.ny", "lattice.nx"});
    fail(k, e[k],
         "the lattice (lattice.nx * lattice.spacing = " + num6(side_x) +
             " by lattice.ny * lattice.spacing = " + num6(side_y) +
             ") must fit in the box box.L = " + e["box.L"]);
  }
  // Positions in [0, L) carry an absolute round-off of L * 2^-52; it must stay a tiny fraction
  // of the spacing, or neighbours merge and the density at t = 0 is wrong.
  constexpr double kMaxBoxOverSpacing = 1e9;
  if (m.box.L / c.lattice.spacing > kMaxBoxOverSpacing)
    fail("box.L", e["box.L"],
         "box.L / lattice.spacing = " + num6(m.box.L / c.lattice.spacing) +
             " exceeds 1e9: positions in a box that large cannot resolve the spacing " +
             num6(c.lattice.spacing) + " (round-off L * 2.2e-16 = " + num6(m.box.L * 0x1p-52) +
             ")");
  // The analysis bins the box's radius L/2 in shells of AnalysisOptions::shell_width = 0.5, with
  // several profiles per shell (about 750 bytes a shell measured): a box of side 1e6 already
  // takes 0.7 GB and 6 s after the run. Refused before the run rather than failing after it.
  constexpr double kMaxAnalyzedBox = 2e5;
  if ((c.output.analyze || c.equilibrium.enabled) && m.box.L > kMaxAnalyzedBox)
    fail("box.L", e["box.L"],
         "exceeds 2e5 with output.analyze or equilibrium.enabled = true: the drop analysis bins "
         "the box's radius in shells of 0.5 (" + num6(m.box.L) +
             " shells); set output.analyze = false and equilibrium.enabled = false for a larger "
             "box");
  if (c.time.anderson_depth != 0 && c.time.integrator != Integrator::CvodeAdams)
    fail("time.anderson_depth", e["time.anderson_depth"],
         "must be 0 unless time.integrator = '" +
             std::string(integrator_name(Integrator::CvodeAdams)) +
             "' (the only fixed-point iteration; time.integrator is " + e["time.integrator"] + ")");
  // Keys of another integrator are refused, not ignored: a sweep over integrators that sets them
  // in [set] would otherwise run its other points silently without them.
  if (c.time.integrator != Integrator::Erk && c.time.erk_table != TimeSpec{}.erk_table)
    fail("time.erk_table", e["time.erk_table"],
         "applies to time.integrator = '" + std::string(integrator_name(Integrator::Erk)) +
             "' only (time.integrator is " + e["time.integrator"] + "); leave it out");
  if (c.time.integrator == Integrator::VerletPC && c.time.adaptive)
    fail("time.adaptive", e["time.adaptive"],
         "applies to time.integrator = '" + std::string(integrator_name(Integrator::Erk)) +
             "' only: '" + std::string(integrator_name(Integrator::VerletPC)) +
             "' takes fixed steps time.dt (CVODE is always adaptive)");
  if (c.time.integrator == Integrator::Erk && c.time.adaptive &&
      erk_table(c.time.erk_table).embedding_order == 0)
    fail("time.erk_table", e["time.erk_table"],
         "has no embedded error estimate: use it with time.adaptive = false");
  // Another key in a message: its value and where it came from (line, --set or default).
  auto other = [&](const char *path) {
    const toml::node *n = node(path);
    const std::string src = origin.count(path) ? std::string("--set")
                            : n                ? where(source_name, n)
                                               : std::string("default");
    std::string given = e[path];
    if (const auto *d = n ? n->as_floating_point() : nullptr) {
      char buf[32]; // the shortest text that reads back as the value, not the 17-digit echo
      given.assign(buf, std::to_chars(buf, buf + sizeof buf, d->get()).ptr);
    }
    return std::string(path) + " = " + given + " (" + src + ")";
  };
  // The equilibrium keys matter only when the criterion is checked.
  if (eq.enabled) {
    if (eq.window < eq.check_every)
      fail("equilibrium.window", e["equilibrium.window"],
           "must be >= " + other("equilibrium.check_every"));
    const double ratio = eq.check_every / c.output.diagnostics_every;
    if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
      fail("equilibrium.check_every", e["equilibrium.check_every"],
           "must be a multiple of " + other("output.diagnostics_every") +
               " while equilibrium.enabled = true");
  }
  if (c.time.dt > c.time.t_end)
    fail("time.dt", e["time.dt"], "must not exceed " + other("time.t_end"));
  {
    // The run advances on the grid k * dt (every back end); t_end off it would be overshot.
    const double steps = c.time.t_end / c.time.dt;
    if (std::abs(steps - std::round(steps)) > 1e-9 * steps)
      fail("time.t_end", e["time.t_end"],
           "must be a whole number of steps of " + other("time.dt") + "; t_end / dt = " +
               num6(steps) + " (e.g. t_end = " + num6(std::round(steps) * c.time.dt) + ")");
  }
  return c;
}

std::string read_input_file(const std::filesystem::path &file, const std::string &what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);
  if (ec || !fs::exists(st))
    throw CaseError(file.string() + ": cannot open the " + what + ": " +
                    (ec ? ec.message() : std::string("No such file or directory")));
  if (fs::is_directory(st))
    throw CaseError(file.string() + ": the " + what + " is a directory");
  if (!fs::is_regular_file(st))
    throw CaseError(file.string() + ": the " + what +
                    " is not a regular file (a device, pipe or socket)");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (!ec && size > kMaxInputFileBytes)
    throw CaseError(file.string() + ": the " + what + " has " + std::to_string(size) +
                    " bytes; at most " + std::to_string(kMaxInputFileBytes) + " (1 MiB) allowed");
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw CaseError(file.string() + ": cannot open the " + what + ": " + std::strerror(errno));
  // One byte past the size: a file that grew after the size check beyond the limit is refused.
  std::string text(static_cast<std::size_t>(std::min<std::uintmax_t>(ec ? kMaxInputFileBytes : size,
                                                                     kMaxInputFileBytes)) +
                       1,
                   '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad())
    throw CaseError(file.string() + ": cannot read the " + what + ": " + std::strerror(errno));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxInputFileBytes)
    throw CaseError(file.string() + ": the " + what + " has more than " +
                    std::to_string(kMaxInputFileBytes) + " bytes (1 MiB) allowed");
  if (!ec && text.size() > size)
    throw CaseError(file.string() + ": the " + what + " grew while it was read");
  return text;
}

Case load_case(const std::filesystem::path &file, const std::vector<std::string> &overrides) {
  Case c = parse_case(read_input_file(file, "case file"), file.string(), overrides);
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

bool same_physical_case(const std::string &stored, const std::string &expected) {
  if (same_effective_case(stored, expected))
    return true;
  try {
    auto a = parse_case(stored, "case.toml").echo;
    auto b = parse_case(expected, "case.toml").echo;
    for (auto *echo : {&a, &b}) {
      echo->erase("case.name");
      echo->erase("case.description");
    }
    return a == b;
  } catch (const CaseError &) {
    return false;
  }
}

std::string to_toml(const Case &c) { return to_toml(c.echo); }

std::string to_toml(const std::map<std::string, std::string> &echo) {
  std::ostringstream s;
  std::string section;
  for (auto &[path, value] : echo) {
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
