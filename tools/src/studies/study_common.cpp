// Shared machinery of the integrator studies (see study_common.hpp for the norms and the problem).
#include "study_common.hpp"

#include "vdwsph/initial_conditions.hpp"
#include "vdwsph/integrators/butcher_tables.hpp"
#include "vdwsph/integrators/sundials_integrators.hpp"
#include "vdwsph/integrators/verlet_pc.hpp"
#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/rhs.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace vdw::studies {

namespace fs = std::filesystem;
constexpr double nan_v = std::numeric_limits<double>::quiet_NaN();

const std::vector<std::string> &quick_case_overrides() {
  static const std::vector<std::string> o = {"lattice.nx=10", "lattice.ny=10", "box.L=24"};
  return o;
}

Case load_study_case(const StudyOptions &options) {
  std::vector<std::string> sets;
  if (options.quick)
    sets = quick_case_overrides();
  sets.insert(sets.end(), options.sets.begin(), options.sets.end());
  if (options.case_file.empty())
    throw std::invalid_argument("load_study_case: StudyOptions::case_file is empty");
  return load_case(options.case_file, sets);
}

StartState prepare_start(const Case &c, double t_a, double dt_prepare) {
  if (!(t_a >= 0.0) || !(dt_prepare > 0.0))
    throw std::invalid_argument("prepare_start: need t_a >= 0 and dt_prepare > 0");
  auto init = square_lattice(c);
  SphRhs rhs(c.model, init.mass);
  rhs.set_uniform_temperature(init.y.data(), c.T0);
  StartState s{c, init.mass, init.y, 0.0, 0};
  if (t_a > 0.0) {
    VerletPC vp(rhs, init.y, 0.0, dt_prepare);
    vp.advance(t_a);
    s.y.assign(vp.state().begin(), vp.state().end());
    s.t = vp.time();
    s.rhs_evaluations = vp.stats().rhs_evaluations;
  }
  return s;
}

Method verlet_method(double dt) {
  Method m{std::string(integrator_name(Integrator::VerletPC)), {}, 2};
  m.spec.integrator = Integrator::VerletPC;
  m.spec.dt = dt;
  return m;
}

Method erk_fixed_method(const std::string &table, double dt) {
  Method m{short_table(table), {}, erk_table(table).order};
  m.spec.integrator = Integrator::Erk;
  m.spec.erk_table = table;
  m.spec.adaptive = false;
  m.spec.dt = dt;
  return m;
}

namespace {
void set_tolerances(TimeSpec &s, double rtol, double atol_scale) {
  s.rtol = rtol;
  s.atol_position = s.atol_velocity = s.atol_energy = rtol * atol_scale;
  s.dt = 1e-3; // first trial step; the controllers adapt it at once
  s.max_steps = 10000000;
}
} // namespace

Method erk_adaptive_method(const std::string &table, double rtol, double atol_scale) {
  Method m{short_table(table), {}, erk_table(table).order};
  m.spec.integrator = Integrator::Erk;
  m.spec.erk_table = table;
  m.spec.adaptive = true;
  set_tolerances(m.spec, rtol, atol_scale);
  return m;
}

Method cvode_method(const std::string &which, double rtol, double atol_scale, long anderson_depth) {
  if (which != "adams" && which != "bdf")
    throw std::invalid_argument("cvode_method: '" + which + "' is not adams or bdf");
  if (anderson_depth != 0 && which != "adams")
    throw std::invalid_argument("cvode_method: Anderson acceleration needs adams, not " + which);
  const Integrator id = which == "adams" ? Integrator::CvodeAdams : Integrator::CvodeBdf;
  const std::string suffix = anderson_depth > 0 ? "-aa" + std::to_string(anderson_depth) : "";
  Method m{std::string(integrator_name(id)) + suffix, {}, 0};
  m.spec.integrator = id;
  m.spec.anderson_depth = anderson_depth;
  set_tolerances(m.spec, rtol, atol_scale);
  return m;
}

double BlockErrors::max() const {
  if (!std::isfinite(x) || !std::isfinite(v) || !std::isfinite(u))
    return nan_v;
  return std::max({x, v, u});
}

ShortRun run_short(const StartState &start, const TimeSpec &spec, double horizon) {
  using Clock = std::chrono::steady_clock;
  ShortRun r;
  SphRhs rhs(start.c.model, start.mass);
  const auto t0 = Clock::now();
  try {
    auto integ = make_integrator(spec, rhs, start.y, start.t);
    integ->advance(start.t + horizon);
    const auto st = integ->stats();
    r.rhs_evaluations = st.rhs_evaluations;
    r.steps = st.steps;
    r.y.assign(integ->state().begin(), integ->state().end());
    r.ok = std::all_of(r.y.begin(), r.y.end(), [](double v) { return std::isfinite(v); });
    if (!r.ok)
      r.failure = "non-finite state";
  } catch (const std::exception &e) {
    r.ok = false;
    r.failure = e.what();
    r.rhs_evaluations = rhs.evaluations();
  }
  r.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

BlockErrors block_errors(const std::vector<double> &y, const std::vector<double> &y_ref,
                         std::ptrdiff_t n, bool energy) {
  const StateLayout L{n, energy};
  if (static_cast<std::ptrdiff_t>(y.size()) != L.size() ||
      static_cast<std::ptrdiff_t>(y_ref.size()) != L.size())
    return {nan_v, nan_v, nan_v};
  const ConstStateView a(y.data(), L), b(y_ref.data(), L);
  BlockErrors e;
  bool finite = true;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double ex = std::hypot(a.x[i] - b.x[i], a.y[i] - b.y[i]);
    const double ev = std::hypot(a.vx[i] - b.vx[i], a.vy[i] - b.vy[i]);
    const double eu = energy ? std::abs(a.u[i] - b.u[i]) : 0.0;
    finite = finite && std::isfinite(ex) && std::isfinite(ev) && std::isfinite(eu);
    e.x = std::max(e.x, ex);
    e.v = std::max(e.v, ev);
    e.u = std::max(e.u, eu);
  }
  if (!finite)
    return {nan_v, nan_v, nan_v};
  return e;
}

Reference make_reference(const StartState &start, double horizon, const std::string &table,
                         double dt) {
  Reference ref;
  ref.table = table;
  ref.dt = dt;
  const Method fine = erk_fixed_method(table, dt), coarse = erk_fixed_method(table, 2.0 * dt);
  const ShortRun a = run_short(start, fine.spec, horizon);
  if (!a.ok)
    throw std::runtime_error("reference " + table + " dt = " + num(dt) + " failed: " + a.failure);
  const ShortRun b = run_short(start, coarse.spec, horizon);
  ref.y = a.y;
  ref.rhs_evaluations = a.rhs_evaluations;
  ref.wall_seconds = a.wall_seconds;
  ref.self_error = b.ok ? block_errors(b.y, a.y, static_cast<std::ptrdiff_t>(start.mass.size()),
                                       start.c.model.energy)
                        : BlockErrors{nan_v, nan_v, nan_v};
  return ref;
}

double observed_order(const std::vector<double> &dt, const std::vector<double> &err, double floor) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t k = 0; k < dt.size() && k < err.size(); ++k) {
    if (!std::isfinite(err[k]) || !(err[k] > floor) || !(dt[k] > 0))
      continue;
    const double lx = std::log(dt[k]), ly = std::log(err[k]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
    ++n;
  }
  if (n < 2)
    return nan_v;
  const double den = n * sxx - sx * sx;
  return den > 0 ? (n * sxy - sx * sy) / den : nan_v;
}

std::string num(double v, int digits) {
  if (!std::isfinite(v))
    return "nan";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

namespace {
std::string shell_quote(const std::string &s) {
  std::string q = "'";
  for (char c : s)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
} // namespace

void write_file(const fs::path &dir, const std::string &name, const std::string &text) {
  io::write_text_atomically(dir / name, text);
}

bool run_gnuplot(const fs::path &dir, const std::string &name, const std::string &script) {
  write_file(dir, name + ".gp", script);
  const std::string cmd =
      "cd " + shell_quote(dir.string()) + " && gnuplot " + name + ".gp > /dev/null 2>&1";
  return std::system(cmd.c_str()) == 0 && fs::exists(dir / (name + ".png"));
}

std::string slug(const std::string &label) {
  std::string s;
  for (char c : label)
    s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return s;
}

std::string short_table(const std::string &table) {
  const std::string p = "ARKODE_";
  return table.rfind(p, 0) == 0 ? table.substr(p.size()) : table;
}

QuickProblem quick_problem(const fs::path &case_file, double ref_dt) {
  StudyOptions o;
  o.case_file = case_file;
  o.quick = true;
  QuickProblem q;
  q.start = prepare_start(load_study_case(o), 2.0, 0.005);
  q.ref = make_reference(q.start, 1.0, "ARKODE_FEHLBERG_13_7_8", ref_dt);
  return q;
}

} // namespace vdw::studies
