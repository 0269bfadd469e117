// Time-step convergence study (docs/integrator_studies.md).
//
// Problem: the drop's state at t_a (Verlet-PC, dt = 0.005, from the square) integrated to
// t_a + T_h by each method in fixed-step mode over a range of dt. Error per state block
//   e_B(dt) = max_i |y_i(dt) - y_ref,i|      (Euclidean length per particle for x and v)
// against a reference from ARKODE_FEHLBERG_13_7_8 at a much smaller step, whose own error is
// estimated by halving (|y_ref(dt_ref) - y_ref(2 dt_ref)|). Observed order p_B: least-squares
// slope of log e_B on log dt over the points with finite e_B > 100 x the reference error.
// A perturbation of the start state (all positions shifted by 1e-9) shows how much an error made
// early is amplified over T_h: the horizon is short enough that the growth stays bounded.
#include "study_common.hpp"

#include "vdwsph/integrators/butcher_tables.hpp"
#include "vdwsph/simulation.hpp"
#include "vdwsph/studies/studies.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <iomanip>
#include <ostream>
#include <random>
#include <sstream>

namespace vdw {

namespace {

using namespace studies;

struct Point {
  double dt;
  ShortRun run;
  BlockErrors err;
};

struct MethodResult {
  Method method;
  std::vector<Point> points;
  double p_x = 0, p_v = 0, p_u = 0;
};

std::vector<double> dt_range(int order, bool quick) {
  // Low orders reach round-off-free asymptotics at moderate dt; high orders need larger dt to
  // stay above the reference error (~1e-11) and the ~1e-10 floor where the RHS' limited
  // smoothness shows (docs/integrator_studies.md).
  if (quick) {
    if (order <= 2)
      return {0.1, 0.05, 0.025, 0.0125};
    if (order <= 4)
      return {0.2, 0.1, 0.05, 0.025};
    return {0.2, 0.1, 0.05};
  }
  if (order <= 3)
    return {0.1, 0.05, 0.025, 0.0125, 0.00625};
  return {0.2, 0.1, 0.05, 0.025, 0.0125};
}

} // namespace

void convergence_study(const StudyOptions &options) {
  std::ostream *log = options.log;
  const Case c = load_study_case(options);
  prepare_output_folder(options.out_dir, false); // after the case: bad input writes nothing
  const double t_a = 2.0, T_h = 1.0, dt_prepare = 0.005;
  const double dt_ref = options.quick ? 0.01 : 0.005;
  const std::string ref_table = "ARKODE_FEHLBERG_13_7_8";
  const auto n = static_cast<std::ptrdiff_t>(c.lattice.nx) * c.lattice.ny;

  if (log)
    *log << "convergence: " << n << " particles, start t_a = " << t_a << ", horizon T_h = " << T_h
         << "\n";
  const StartState start = prepare_start(c, t_a, dt_prepare);
  const Reference ref = make_reference(start, T_h, ref_table, dt_ref);
  if (log)
    *log << "reference " << ref_table << " dt = " << dt_ref << ": self error x "
         << num(ref.self_error.x, 3) << ", v " << num(ref.self_error.v, 3) << ", u "
         << num(ref.self_error.u, 3) << "\n";

  // Amplification of an early error over the horizon: random displacements of at most delta
  // per coordinate (a uniform shift would be a symmetry of the periodic box and not grow).
  StartState perturbed = start;
  const double delta = 1e-9;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (std::ptrdiff_t i = 0; i < 2 * n; ++i)
    perturbed.y[static_cast<std::size_t>(i)] += delta * unit(rng);
  const ShortRun pert = run_short(perturbed, erk_fixed_method(ref_table, dt_ref).spec, T_h);
  const BlockErrors grown = block_errors(pert.y, ref.y, n, c.model.energy);
  const double amplification = grown.x / (std::sqrt(2.0) * delta);

  std::vector<Method> methods = {verlet_method(0.0)};
  for (const auto &t : erk_tables()) {
    if (options.quick && t.name != "ARKODE_HEUN_EULER_2_1_2" &&
        t.name != "ARKODE_BOGACKI_SHAMPINE_4_2_3" && t.name != "ARKODE_ZONNEVELD_5_3_4" &&
        t.name != "ARKODE_DORMAND_PRINCE_7_4_5" && t.name != "ARKODE_VERNER_8_5_6")
      continue;
    methods.push_back(erk_fixed_method(t.name, 0.0));
  }

  std::vector<MethodResult> results;
  std::ostringstream csv, dat;
  csv << "# convergence study: fixed-step error at t_a + T_h = " << t_a + T_h
      << " against reference " << ref_table << " dt = " << dt_ref << "\n"
      << "# err_B = max over particles of |y - y_ref| (Euclidean length per particle for x, v; "
         "absolute for u); nan: run failed\n"
      << "method,nominal_order,dt,rhs_evals,err_x,err_v,err_u,wall_s\n";
  for (const auto &m0 : methods) {
    MethodResult mr{m0, {}, 0, 0, 0};
    std::vector<double> dts, ex, ev, eu;
    for (double dt : dt_range(m0.nominal_order, options.quick)) {
      Method m = m0;
      m.spec.dt = dt;
      Point p{dt, run_short(start, m.spec, T_h), {}};
      p.err =
          p.run.ok ? block_errors(p.run.y, ref.y, n, c.model.energy) : BlockErrors{NAN, NAN, NAN};
      csv << m.label << "," << m.nominal_order << "," << num(dt) << "," << p.run.rhs_evaluations
          << "," << num(p.err.x, 4) << "," << num(p.err.v, 4) << "," << num(p.err.u, 4) << ","
          << num(p.run.wall_seconds, 4) << "\n";
      dts.push_back(dt);
      ex.push_back(p.err.x);
      ev.push_back(p.err.v);
      eu.push_back(p.err.u);
      mr.points.push_back(std::move(p));
    }
    // Points within 100x of the reference error measure the reference, not the method.
    mr.p_x = observed_order(dts, ex, 100.0 * ref.self_error.x);
    mr.p_v = observed_order(dts, ev, 100.0 * ref.self_error.v);
    mr.p_u = observed_order(dts, eu, 100.0 * ref.self_error.u);
    if (log)
      *log << std::left << std::setw(28) << m0.label << " nominal " << m0.nominal_order
           << "  observed x " << num(mr.p_x, 3) << "  v " << num(mr.p_v, 3) << "  u "
           << num(mr.p_u, 3) << "\n";
    dat << "# " << m0.label << "\n";
    for (const auto &p : mr.points)
      dat << num(p.dt) << " " << num(p.err.max(), 6) << "\n";
    dat << "\n\n";
    results.push_back(std::move(mr));
  }

  std::ostringstream orders;
  orders << "# observed order: least-squares slope of log err_B vs log dt over points with "
            "err_B > 100 x reference error\n"
         << "method,nominal,observed_x,observed_v,observed_u\n";
  nlohmann::json j;
  j["study"] = "convergence";
  j["quick"] = options.quick;
  j["particles"] = n;
  j["t_a"] = t_a;
  j["horizon"] = T_h;
  j["start_integrator"] = "verlet-pc dt = " + num(dt_prepare);
  j["norm"] = "err_B = max_i |y_i - y_ref,i| per block (x, v: Euclidean per particle; u: abs)";
  j["reference"] = {
      {"table", ref_table},
      {"dt", dt_ref},
      {"self_error", {{"x", ref.self_error.x}, {"v", ref.self_error.v}, {"u", ref.self_error.u}}},
      {"self_error_definition", "|y(dt_ref) - y(2 dt_ref)|"}};
  j["perturbation"] = {{"delta_each_coordinate", delta},
                       {"position_error_after_horizon", grown.x},
                       {"amplification", amplification}};
  j["case_overrides"] = options.sets;
  for (const auto &r : results) {
    orders << r.method.label << "," << r.method.nominal_order << "," << num(r.p_x, 4) << ","
           << num(r.p_v, 4) << "," << num(r.p_u, 4) << "\n";
    nlohmann::json pts = nlohmann::json::array();
    for (const auto &p : r.points)
      pts.push_back({{"dt", p.dt},
                     {"rhs_evals", p.run.rhs_evaluations},
                     {"err_x", std::isfinite(p.err.x) ? nlohmann::json(p.err.x) : nullptr},
                     {"err_v", std::isfinite(p.err.v) ? nlohmann::json(p.err.v) : nullptr},
                     {"err_u", std::isfinite(p.err.u) ? nlohmann::json(p.err.u) : nullptr},
                     {"failure", p.run.failure}});
    auto jn = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    j["methods"].push_back({{"method", r.method.label},
                            {"nominal_order", r.method.nominal_order},
                            {"observed_x", jn(r.p_x)},
                            {"observed_v", jn(r.p_v)},
                            {"observed_u", jn(r.p_u)},
                            {"points", pts}});
  }
  write_file(options.out_dir, "convergence.csv", csv.str());
  write_file(options.out_dir, "orders.csv", orders.str());
  write_file(options.out_dir, "convergence.dat", dat.str());
  write_file(options.out_dir, "convergence.json", j.dump(2) + "\n");

  std::ostringstream gp;
  gp << "# Re-plot with: gnuplot convergence.gp\n"
     << "set terminal pngcairo noenhanced size 1100,800\nset output 'convergence.png'\n"
     << "set logscale xy\nset format y '%.0e'\nset grid\nset key outside right\n"
     << "set xlabel 'dt'\nset ylabel 'max(err_x, err_v, err_u) at t_a + T_h'\n"
     << "set title 'fixed-step convergence, " << n << " particles, reference " << ref_table
     << " dt = " << dt_ref << "'\n"
     << "plot ";
  for (std::size_t k = 0; k < results.size(); ++k)
    gp << (k ? ", \\\n     " : "") << "'convergence.dat' index " << k
       << " using 1:2 with linespoints lw 2 title '" << results[k].method.label << " ("
       << results[k].method.nominal_order << ")'";
  gp << ", \\\n     " << 100.0 * ref.self_error.max()
     << " with lines dt 2 lc rgb 'black' title '100 x reference error'\n";
  if (!run_gnuplot(options.out_dir, "convergence", gp.str()) && log)
    *log << "warning: gnuplot failed; convergence.dat and convergence.gp are written\n";
  if (log)
    *log << "perturbation of 1e-9 grows by " << num(amplification, 3) << " over T_h\n"
         << "wrote " << options.out_dir.string() << "/{convergence.csv,orders.csv,convergence.png,"
         << "convergence.json}\n";
}

} // namespace vdw
