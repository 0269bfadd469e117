// The Python module vdwsph._vdwsph (pybind11): cases, the initial state, the right-hand side
// f(t, y) on NumPy buffers without copies, the built-in integrators, checkpoints and the exact
// phase diagram. Only the library's public headers are used. python/vdwsph/__init__.py re-exports
// everything and adds the run-folder readers (h5py).
//
// Errors: CaseError (bad input; the command line's exit 2) becomes ValueError with the same
// message the command line prints after "vdwsph: error: "; PhysicsFault becomes
// vdwsph.PhysicsFault (a RuntimeError); other library errors keep pybind11's mapping
// (std::invalid_argument -> ValueError, std::domain_error -> ValueError, std::runtime_error ->
// RuntimeError, std::bad_alloc -> MemoryError).
#include "vdwsph/case.hpp"
#include "vdwsph/initial_conditions.hpp"
#include "vdwsph/io/checkpoint.hpp"
#include "vdwsph/phase_diagram.hpp"
#include "vdwsph/rhs.hpp"
#include "vdwsph/simulation.hpp"
#include "vdwsph/thermo.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace py = pybind11;

namespace {

using Array = py::array_t<double>;

// A NumPy array that takes over `v` (no copy): the capsule frees the vector with the array.
Array to_array(std::vector<double> v) {
  auto *owned = new std::vector<double>(std::move(v));
  py::capsule free_when_done(owned, [](void *p) { delete static_cast<std::vector<double> *>(p); });
  return Array(static_cast<py::ssize_t>(owned->size()), owned->data(), free_when_done);
}

std::string describe(const py::handle &obj) {
  if (py::isinstance<py::array>(obj)) {
    const auto a = py::reinterpret_borrow<py::array>(obj);
    std::string shape;
    for (py::ssize_t d = 0; d < a.ndim(); ++d)
      shape += (d ? ", " : "") + std::to_string(a.shape(d));
    return "an array of dtype " + py::str(a.dtype()).cast<std::string>() + ", shape (" + shape +
           (a.ndim() == 1 ? ",)" : ")") +
           ((a.flags() & py::array::c_style) ? "" : ", not C-contiguous") +
           (a.writeable() ? "" : ", read-only");
  }
  return "a " + py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>();
}

// The buffer of `obj` when it is a float64, C-contiguous, 1-D array of n entries (writable when
// asked): the pointer NumPy holds, so that f reads y and writes ydot where the caller has them.
// Anything else is refused rather than copied, because a copy of `out` would drop the result.
double *buffer_of(const py::handle &obj, std::ptrdiff_t n, const char *name, bool writable) {
  const bool ok_type = py::isinstance<Array>(obj);
  py::array a = ok_type ? py::reinterpret_borrow<py::array>(obj) : py::array();
  if (!ok_type || a.ndim() != 1 || a.shape(0) != n || !(a.flags() & py::array::c_style) ||
      (writable && !a.writeable())) {
    throw py::value_error(std::string(name) + " must be a " + (writable ? "writable " : "") +
                          "C-contiguous 1-D numpy array of float64 with " + std::to_string(n) +
                          " entries (the state layout [x | y | vx | vy | u]); got " +
                          describe(obj) +
                          ". numpy.ascontiguousarray(a, dtype=numpy.float64) gives one");
  }
  return static_cast<double *>(writable ? a.mutable_data() : const_cast<void *>(a.data()));
}

py::dict stats_dict(const vdw::IntegratorStats &s) {
  py::dict d;
  d["steps"] = s.steps;
  d["rhs_evaluations"] = s.rhs_evaluations;
  d["rejected_steps"] = s.rejected_steps;
  d["convergence_failures"] = s.convergence_failures;
  d["dt_min"] = s.dt_min;
  d["dt_max"] = s.dt_max;
  d["dt_mean"] = s.dt_mean;
  d["wall_seconds"] = s.wall_seconds;
  d["rhs_wall_seconds"] = s.rhs_wall_seconds;
  return d;
}

// Reads the keys of `d` into the fields named in `setters`; any other key is an error (a typo
// would otherwise write a default silently).
template <class Setters>
void read_keys(const py::dict &d, const Setters &setters, const std::string &what) {
  for (const auto &[key, value] : d) {
    const std::string k = py::str(key).cast<std::string>();
    const auto it = setters.find(k);
    if (it == setters.end()) {
      std::string allowed;
      for (const auto &[name, unused] : setters)
        allowed += (allowed.empty() ? "" : ", ") + name;
      throw py::value_error(what + ": unknown key '" + k + "'; allowed: " + allowed);
    }
    it->second(value);
  }
}

vdw::IntegratorStats stats_from(const py::dict &d) {
  vdw::IntegratorStats s;
  using Set = std::function<void(const py::handle &)>;
  const std::map<std::string, Set> setters = {
      {"steps", [&](const py::handle &v) { s.steps = v.cast<std::int64_t>(); }},
      {"rhs_evaluations", [&](const py::handle &v) { s.rhs_evaluations = v.cast<std::int64_t>(); }},
      {"rejected_steps", [&](const py::handle &v) { s.rejected_steps = v.cast<std::int64_t>(); }},
      {"convergence_failures",
       [&](const py::handle &v) { s.convergence_failures = v.cast<std::int64_t>(); }},
      {"dt_min", [&](const py::handle &v) { s.dt_min = v.cast<double>(); }},
      {"dt_max", [&](const py::handle &v) { s.dt_max = v.cast<double>(); }},
      {"dt_mean", [&](const py::handle &v) { s.dt_mean = v.cast<double>(); }},
      {"wall_seconds", [&](const py::handle &v) { s.wall_seconds = v.cast<double>(); }},
      {"rhs_wall_seconds", [&](const py::handle &v) { s.rhs_wall_seconds = v.cast<double>(); }},
  };
  read_keys(d, setters, "checkpoint['stats']");
  return s;
}

std::vector<double> doubles_from(const py::handle &v) {
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v)
      .cast<std::vector<double>>();
}

py::dict integrator_checkpoint_dict(const vdw::IntegratorCheckpoint &ic) {
  py::dict d;
  d["name"] = ic.integrator;
  d["t"] = ic.t;
  d["y"] = to_array(ic.y);
  d["internal_t"] = ic.internal_t;
  d["step_count"] = ic.step_count;
  d["next_dt"] = ic.next_dt;
  d["rates"] = to_array(ic.rates);
  return d;
}

vdw::IntegratorCheckpoint integrator_checkpoint_from(const py::dict &d) {
  vdw::IntegratorCheckpoint ic;
  using Set = std::function<void(const py::handle &)>;
  const std::map<std::string, Set> setters = {
      {"name", [&](const py::handle &v) { ic.integrator = v.cast<std::string>(); }},
      {"t", [&](const py::handle &v) { ic.t = v.cast<double>(); }},
      {"y", [&](const py::handle &v) { ic.y = doubles_from(v); }},
      {"internal_t", [&](const py::handle &v) { ic.internal_t = v.cast<double>(); }},
      {"step_count", [&](const py::handle &v) { ic.step_count = v.cast<std::int64_t>(); }},
      {"next_dt", [&](const py::handle &v) { ic.next_dt = v.cast<double>(); }},
      {"rates", [&](const py::handle &v) { ic.rates = doubles_from(v); }},
  };
  read_keys(d, setters, "checkpoint['integrator']");
  if (ic.integrator.empty())
    throw py::value_error("checkpoint['integrator']['name'] is missing or empty: it names the "
                          "integrator (time.integrator) that may continue from it");
  return ic;
}

py::dict checkpoint_dict(const vdw::io::Checkpoint &c) {
  py::dict d;
  d["case_toml"] = c.case_toml;
  d["output_step"] = c.output_step;
  d["snapshots"] = c.snapshots;
  d["diagnostics_rows"] = c.diagnostics_rows;
  d["restarts"] = c.restarts;
  d["interrupted"] = c.interrupted;
  d["wall_seconds"] = c.wall_seconds;
  d["neighbor_list_builds"] = c.neighbor_list_builds;
  d["neighbor_list_builds_grown"] = c.neighbor_list_builds_grown;
  d["stats"] = stats_dict(c.stats);
  d["integrator"] = integrator_checkpoint_dict(c.integrator);
  if (c.snapshot_sha256)
    d["snapshot_sha256"] = *c.snapshot_sha256;
  else
    d["snapshot_sha256"] = py::none();
  return d;
}

vdw::io::Checkpoint checkpoint_from(const py::dict &d) {
  vdw::io::Checkpoint c;
  bool has_integrator = false;
  using Set = std::function<void(const py::handle &)>;
  const std::map<std::string, Set> setters = {
      {"case_toml", [&](const py::handle &v) { c.case_toml = v.cast<std::string>(); }},
      {"output_step", [&](const py::handle &v) { c.output_step = v.cast<std::int64_t>(); }},
      {"snapshots", [&](const py::handle &v) { c.snapshots = v.cast<std::int64_t>(); }},
      {"diagnostics_rows",
       [&](const py::handle &v) { c.diagnostics_rows = v.cast<std::int64_t>(); }},
      {"restarts", [&](const py::handle &v) { c.restarts = v.cast<std::int64_t>(); }},
      {"interrupted", [&](const py::handle &v) { c.interrupted = v.cast<bool>(); }},
      {"wall_seconds", [&](const py::handle &v) { c.wall_seconds = v.cast<double>(); }},
      {"neighbor_list_builds",
       [&](const py::handle &v) { c.neighbor_list_builds = v.cast<std::int64_t>(); }},
      {"neighbor_list_builds_grown",
       [&](const py::handle &v) { c.neighbor_list_builds_grown = v.cast<std::int64_t>(); }},
      {"stats", [&](const py::handle &v) { c.stats = stats_from(v.cast<py::dict>()); }},
      {"snapshot_sha256",
       [&](const py::handle &v) {
         if (v.is_none())
           c.snapshot_sha256.reset();
         else
           c.snapshot_sha256 = v.cast<std::vector<std::string>>();
       }},
      {"integrator",
       [&](const py::handle &v) {
         c.integrator = integrator_checkpoint_from(v.cast<py::dict>());
         has_integrator = true;
       }},
  };
  read_keys(d, setters, "checkpoint");
  if (!has_integrator)
    throw py::value_error("checkpoint['integrator'] is missing: a dict with name, t and y (what "
                          "Simulation.checkpoint() gives)");
  return c;
}

py::dict fields_dict(const vdw::DerivedFields &f) {
  py::dict d;
  const std::pair<const char *, const std::vector<double> *> all[] = {{"rho_pilot", &f.rho_pilot},
                                                                      {"lambda", &f.lambda},
                                                                      {"h", &f.h},
                                                                      {"H", &f.H},
                                                                      {"rho", &f.rho},
                                                                      {"rho_long", &f.rho_long},
                                                                      {"T", &f.T},
                                                                      {"p_rep", &f.p_rep},
                                                                      {"dvx_dx", &f.dvx_dx},
                                                                      {"dvx_dy", &f.dvx_dy},
                                                                      {"dvy_dx", &f.dvy_dx},
                                                                      {"dvy_dy", &f.dvy_dy},
                                                                      {"dT_dx", &f.dT_dx},
                                                                      {"dT_dy", &f.dT_dy},
                                                                      {"drho_dx", &f.drho_dx},
                                                                      {"drho_dy", &f.drho_dy},
                                                                      {"lap_rho", &f.lap_rho},
                                                                      {"sxx", &f.sxx},
                                                                      {"sxy", &f.sxy},
                                                                      {"syy", &f.syy},
                                                                      {"kxx", &f.kxx},
                                                                      {"kxy", &f.kxy},
                                                                      {"kyy", &f.kyy}};
  for (const auto &[name, v] : all)
    d[name] = to_array(*v);
  d["log_geometric_mean"] = f.log_geometric_mean;
  return d;
}

py::dict coexistence_dict(const vdw::CoexistencePoint &p) {
  py::dict d;
  d["T"] = p.T;
  d["rho_vapor"] = p.rho_vapor;
  d["rho_liquid"] = p.rho_liquid;
  d["p_coex"] = p.p_coex;
  return d;
}

py::dict spinodal_dict(const vdw::SpinodalPoint &p) {
  py::dict d;
  d["T"] = p.T;
  d["rho_low"] = p.rho_low;
  d["rho_high"] = p.rho_high;
  d["p_low"] = p.p_low;
  d["p_high"] = p.p_high;
  return d;
}

py::dict binodal_columns(const std::vector<vdw::CoexistencePoint> &curve) {
  std::vector<double> T, rv, rl, p;
  for (const auto &b : curve) {
    T.push_back(b.T);
    rv.push_back(b.rho_vapor);
    rl.push_back(b.rho_liquid);
    p.push_back(b.p_coex);
  }
  py::dict d;
  d["T"] = to_array(std::move(T));
  d["rho_vapor"] = to_array(std::move(rv));
  d["rho_liquid"] = to_array(std::move(rl));
  d["p_coex"] = to_array(std::move(p));
  return d;
}

py::dict spinodal_columns(const std::vector<vdw::SpinodalPoint> &curve) {
  std::vector<double> T, rl, rh, pl, ph;
  for (const auto &s : curve) {
    T.push_back(s.T);
    rl.push_back(s.rho_low);
    rh.push_back(s.rho_high);
    pl.push_back(s.p_low);
    ph.push_back(s.p_high);
  }
  py::dict d;
  d["T"] = to_array(std::move(T));
  d["rho_low"] = to_array(std::move(rl));
  d["rho_high"] = to_array(std::move(rh));
  d["p_low"] = to_array(std::move(pl));
  d["p_high"] = to_array(std::move(ph));
  return d;
}

// The right-hand side of one case's scene, with its masses.
class Rhs {
public:
  explicit Rhs(const vdw::Case &c) : T0_(c.T0) {
    auto init = vdw::square_lattice(c);
    rhs_ = std::make_unique<vdw::SphRhs>(c.model, std::move(init.mass));
  }

  std::ptrdiff_t size() const { return rhs_->layout().size(); }

  Array f(double t, const py::handle &y, const py::handle &out) {
    const double *yp = buffer_of(y, size(), "y", false);
    Array result = out.is_none() ? Array(size()) : py::reinterpret_borrow<Array>(out);
    double *dp = buffer_of(result, size(), "out", true);
    {
      py::gil_scoped_release no_gil;
      rhs_->evaluate(t, yp, dp);
    }
    return result;
  }

  // Seconds of each of `repeats` evaluations in a C++ loop: the cost of f without Python, to set
  // against timing f() from Python on the same object and state.
  Array time_evaluations(double t, const py::handle &y, int repeats) {
    if (repeats < 1)
      throw py::value_error("repeats must be >= 1");
    const double *yp = buffer_of(y, size(), "y", false);
    std::vector<double> ydot(static_cast<std::size_t>(size()));
    std::vector<double> seconds(static_cast<std::size_t>(repeats));
    {
      py::gil_scoped_release no_gil;
      for (double &s : seconds) {
        const auto start = std::chrono::steady_clock::now();
        rhs_->evaluate(t, yp, ydot.data());
        s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      }
    }
    return to_array(std::move(seconds));
  }

  // The initial state of the case (square_lattice with the energy block at T0, as a run starts).
  Array initial_state(const vdw::Case &c) const {
    auto init = vdw::square_lattice(c);
    if (static_cast<std::ptrdiff_t>(init.y.size()) != size())
      throw py::value_error("initial_state: the case has " + std::to_string(init.y.size()) +
                            " state entries, this right-hand side " + std::to_string(size()));
    rhs_->set_uniform_temperature(init.y.data(), c.T0);
    return to_array(std::move(init.y));
  }

  void set_uniform_temperature(const py::handle &y, std::optional<double> T0) {
    rhs_->set_uniform_temperature(buffer_of(y, size(), "y", true), T0.value_or(T0_));
  }

  py::dict fields(const py::handle &y) {
    rhs_->update_fields(buffer_of(y, size(), "y", false));
    return fields_dict(rhs_->fields());
  }

  vdw::SphRhs &rhs() { return *rhs_; }

private:
  double T0_;
  std::unique_ptr<vdw::SphRhs> rhs_;
};

// A case's scene advanced by the integrator the case names (time.integrator), as `vdwsph run`
// advances it, without outputs.
class Simulation {
public:
  explicit Simulation(const vdw::Case &c) : scene_(vdw::build_scene(c)) {}

  void advance(double t_out) {
    py::gil_scoped_release no_gil;
    scene_.integrator->advance(t_out);
  }
  double time() const { return scene_.integrator->time(); }
  Array state() const {
    const auto s = scene_.integrator->state();
    return to_array(std::vector<double>(s.begin(), s.end()));
  }
  std::string name() const { return scene_.integrator->name(); }
  py::dict stats() const { return stats_dict(scene_.integrator->stats()); }
  py::dict checkpoint() const {
    return integrator_checkpoint_dict(scene_.integrator->checkpoint());
  }
  void restore(const py::dict &d) { scene_.integrator->restore(integrator_checkpoint_from(d)); }

private:
  vdw::Scene scene_;
};

py::dict phase_diagram(const std::vector<std::string> &sets, const py::object &T_min, int points) {
  // The command line's checks, with its messages: write_phase_diagram validates before it writes.
  vdw::PhaseDiagramRequest rq;
  rq.sets = sets;
  if (!T_min.is_none())
    rq.T_min = py::str(T_min).cast<std::string>();
  rq.points = points;
  std::ostream discard(nullptr);
  vdw::write_phase_diagram(rq, discard);

  const vdw::Thermodynamics th(vdw::phase_diagram_fluid(sets));
  const double Tc = th.eos().T_critical();
  // The command line's default, the default fluid's 0.2 scaled with T_c (phase_diagram.hpp).
  const double lo =
      T_min.is_none() ? 0.2 * (Tc / vdw::VanDerWaals{}.T_critical()) : std::stod(*rq.T_min);
  py::dict d;
  d["kB"] = th.eos().kB;
  d["alpha"] = th.eos().alpha;
  d["beta"] = th.eos().beta;
  d["critical_point"] = coexistence_dict(th.critical_point());
  d["binodal"] = binodal_columns(th.binodal_curve(lo, Tc, points));
  d["spinodal"] = spinodal_columns(th.spinodal_curve(lo, Tc, points));
  return d;
}

} // namespace

PYBIND11_MODULE(_vdwsph, m) {
  m.doc() = "vdwsph: SPH of a 2D van der Waals drop (C++ core; docs/python.md)";

  static py::exception<vdw::PhysicsFault> physics_fault(m, "PhysicsFault", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p)
        std::rethrow_exception(p);
    } catch (const vdw::CaseError &e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const vdw::PhysicsFault &e) {
      physics_fault(e.what());
    }
  });

  py::class_<vdw::Case>(m, "Case", "A validated case file (cases/README.md lists its keys).")
      .def_property_readonly("file", [](const vdw::Case &c) { return c.file; })
      .def_readonly("name", &vdw::Case::name)
      .def_readonly("description", &vdw::Case::description)
      .def_readonly("mass", &vdw::Case::mass)
      .def_readonly("T0", &vdw::Case::T0)
      .def_property_readonly(
          "n",
          [](const vdw::Case &c) { return static_cast<std::int64_t>(c.lattice.nx) * c.lattice.ny; })
      .def_property_readonly("energy", [](const vdw::Case &c) { return c.model.energy; })
      .def_property_readonly("box_length", [](const vdw::Case &c) { return c.model.box.L; })
      .def_property_readonly("integrator", [](const vdw::Case &c) { return c.time.integrator; })
      .def_property_readonly("dt", [](const vdw::Case &c) { return c.time.dt; })
      .def_property_readonly("t_end", [](const vdw::Case &c) { return c.time.t_end; })
      .def_property_readonly("rtol", [](const vdw::Case &c) { return c.time.rtol; })
      .def_property_readonly("atol",
                             [](const vdw::Case &c) {
                               py::dict d;
                               d["position"] = c.time.atol_position;
                               d["velocity"] = c.time.atol_velocity;
                               d["energy"] = c.time.atol_energy;
                               return d;
                             })
      .def_property_readonly("kB", [](const vdw::Case &c) { return c.model.eos.kB; })
      .def_property_readonly("alpha", [](const vdw::Case &c) { return c.model.eos.alpha; })
      .def_property_readonly("beta", [](const vdw::Case &c) { return c.model.eos.beta; })
      .def_readonly("echo", &vdw::Case::echo, "every key with its effective value (TOML text)")
      .def(
          "to_toml", [](const vdw::Case &c) { return vdw::to_toml(c); },
          "the effective case as TOML text (all keys)")
      .def("__repr__", [](const vdw::Case &c) {
        return "<vdwsph.Case '" + c.name + "' from '" + c.file.string() + "', " +
               std::to_string(c.lattice.nx * c.lattice.ny) + " particles>";
      });

  m.def(
      "load_case",
      [](const std::filesystem::path &file, const std::vector<std::string> &overrides) {
        return vdw::load_case(file, overrides);
      },
      py::arg("file"), py::arg("overrides") = std::vector<std::string>{},
      "Reads a case file with overrides 'section.key=value' (the command line's --set). Raises "
      "ValueError with the command line's message for bad input.");
  m.def(
      "parse_case",
      [](const std::string &text, const std::string &source_name,
         const std::vector<std::string> &overrides) {
        return vdw::parse_case(text, source_name, overrides);
      },
      py::arg("text"), py::arg("source_name") = "<string>",
      py::arg("overrides") = std::vector<std::string>{}, "The same from TOML text.");

  m.def(
      "initial_state",
      [](const vdw::Case &c) {
        Rhs rhs(c);
        return rhs.initial_state(c);
      },
      py::arg("case"),
      "The state a run starts from: the square lattice at rest, the energy block at T0, layout "
      "[x | y | vx | vy | u] (u only when terms.energy is on).");
  m.def(
      "masses", [](const vdw::Case &c) { return to_array(vdw::square_lattice(c).mass); },
      py::arg("case"), "The particle masses of the case.");

  py::class_<Rhs>(m, "Rhs", "The SPH right-hand side f(t, y) of a case's scene (rhs.hpp).")
      .def(py::init<const vdw::Case &>(), py::arg("case"))
      .def_property_readonly("size", &Rhs::size, "entries of y: 5 n (4 n when isothermal)")
      .def_property_readonly("n", [](Rhs &r) { return r.rhs().layout().n; })
      .def_property_readonly("energy", [](Rhs &r) { return r.rhs().layout().energy; })
      .def_property_readonly("mass",
                             [](Rhs &r) {
                               const auto masses = r.rhs().mass();
                               return to_array(std::vector<double>(masses.begin(), masses.end()));
                             })
      .def_property_readonly("evaluations", [](Rhs &r) { return r.rhs().evaluations(); })
      .def_property_readonly("neighbor_builds", [](Rhs &r) { return r.rhs().neighbor_builds(); })
      .def_property(
          "neighbor_skin", [](Rhs &r) { return r.rhs().neighbor_skin(); },
          [](Rhs &r, double s) { r.rhs().set_neighbor_skin(s); })
      .def(
          "set_rebuild_every_call", [](Rhs &r, bool on) { r.rhs().set_rebuild_every_call(on); },
          py::arg("on"))
      .def("f", &Rhs::f, py::arg("t"), py::arg("y"), py::arg("out") = py::none(),
           "ydot = f(t, y) into `out` (a float64 C-contiguous array of `size` entries) or a new "
           "array; y is read in place. Raises vdwsph.PhysicsFault for a state the physics cannot "
           "evaluate.")
      .def(
          "__call__", [](Rhs &r, double t, const py::handle &y) { return r.f(t, y, py::none()); },
          py::arg("t"), py::arg("y"), "f(t, y) as scipy.integrate.solve_ivp calls it")
      .def("time_evaluations", &Rhs::time_evaluations, py::arg("t"), py::arg("y"),
           py::arg("repeats"), "seconds of each of `repeats` evaluations in a C++ loop")
      .def("initial_state", &Rhs::initial_state, py::arg("case"))
      .def("set_uniform_temperature", &Rhs::set_uniform_temperature, py::arg("y"),
           py::arg("T0") = py::none(), "U_i = U(rho^H_i, T0) in place (default: the case's T0)")
      .def("fields", &Rhs::fields, py::arg("y"),
           "the derived fields of state y (densities, h, H, T, gradients, tensors) as arrays");

  py::class_<Simulation>(m, "Simulation",
                         "A case's scene advanced by the case's integrator (time.integrator).")
      .def(py::init<const vdw::Case &>(), py::arg("case"))
      .def("advance", &Simulation::advance, py::arg("t_out"),
           "advances to t_out (fixed-step schemes: the nearest multiple of dt)")
      .def_property_readonly("time", &Simulation::time)
      .def_property_readonly("state", &Simulation::state, "a copy of the state")
      .def_property_readonly("integrator", &Simulation::name)
      .def_property_readonly("stats", &Simulation::stats)
      .def("checkpoint", &Simulation::checkpoint,
           "the integrator's checkpoint (the 'integrator' entry of write_checkpoint's dict)")
      .def("restore", &Simulation::restore, py::arg("checkpoint"));

  m.def(
      "read_checkpoint",
      [](const std::filesystem::path &file) {
        return checkpoint_dict(vdw::io::read_checkpoint(file));
      },
      py::arg("file"), "A checkpoint.h5 as a dict (io/checkpoint.hpp); RuntimeError when damaged.");
  m.def(
      "write_checkpoint",
      [](const std::filesystem::path &file, const py::dict &c) {
        vdw::io::write_checkpoint(file, checkpoint_from(c));
      },
      py::arg("file"), py::arg("checkpoint"),
      "Writes a dict as read_checkpoint gives it (atomically, content_sha256 recomputed).");

  py::class_<vdw::Thermodynamics>(
      m, "Thermodynamics", "Exact thermodynamics of the 2D van der Waals fluid (thermo.hpp).")
      .def(py::init([](double kB, double alpha, double beta) {
             return vdw::Thermodynamics(vdw::VanDerWaals{kB, alpha, beta});
           }),
           py::arg("kB") = 1.0, py::arg("alpha") = 2.0, py::arg("beta") = 0.5)
      .def("pressure", [](const vdw::Thermodynamics &th, double rho,
                          double T) { return th.eos().pressure(rho, T); })
      .def("chemical_potential", &vdw::Thermodynamics::chemical_potential)
      .def("free_energy", &vdw::Thermodynamics::free_energy)
      .def("entropy", &vdw::Thermodynamics::entropy)
      .def("latent_heat", &vdw::Thermodynamics::latent_heat)
      .def("critical_point",
           [](const vdw::Thermodynamics &th) { return coexistence_dict(th.critical_point()); })
      .def("binodal",
           [](const vdw::Thermodynamics &th, double T) { return coexistence_dict(th.binodal(T)); })
      .def("spinodal",
           [](const vdw::Thermodynamics &th, double T) { return spinodal_dict(th.spinodal(T)); })
      .def("binodal_curve", [](const vdw::Thermodynamics &th, double lo, double hi,
                               int n) { return binodal_columns(th.binodal_curve(lo, hi, n)); })
      .def("spinodal_curve", [](const vdw::Thermodynamics &th, double lo, double hi, int n) {
        return spinodal_columns(th.spinodal_curve(lo, hi, n));
      });

  m.def("phase_diagram", &phase_diagram, py::arg("sets") = std::vector<std::string>{},
        py::arg("T_min") = py::none(), py::arg("points") = 60,
        "The binodal and spinodal of `vdwsph phase-diagram --csv` (same options, same checks and "
        "messages) as arrays: {'binodal': {T, rho_vapor, rho_liquid, p_coex}, 'spinodal': {T, "
        "rho_low, rho_high, p_low, p_high}, 'critical_point', 'kB', 'alpha', 'beta'}.");
}
