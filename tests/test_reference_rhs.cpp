// SphRhs::evaluate against the scalar reference of reference_rhs.hpp (plain loops over all pairs)
// on random periodic scenes, for every combination of the terms on and off, the three ways of
// choosing the smoothing lengths and both kernels.
//
// Tolerance: the reference carries, for every number it computes, a first-order bound e on its
// rounding error that holds for either evaluation (reference_rhs.hpp): each sum of n terms t_k
// adds gamma_{n-1} sum |t_k| (Higham) to the errors of its terms, and the terms' errors are
// propagated through the chain of phases (pilot sum -> lambda -> h_ij -> rho, rho^H -> T, p_rep
// -> gradients -> tensors -> rates), so the chain's factor is computed, not guessed: a difference
// T_j - T_i, for example, carries the errors of both temperatures, each of them that of its
// U + alpha rho^H. The two evaluations then differ by at most 2 e per component.
// Written as e = c n eps S (n terms, S = sum |t_k| of the final sum), the chain makes c about 2-6
// for rho without ADKE, up to about 120 with it (lambda's error enters every h_ij), up to a few
// thousand for the gradients (f_j - f_i is small beside the errors of f_j and f_i) and for the
// rates. The bound is a worst case: the measured |fast - ref| stays below 1/100 of 2 e.
#define BOOST_TEST_MODULE reference_rhs
#include <boost/test/data/test_case.hpp>
#include <boost/test/unit_test.hpp>

#include "reference_rhs.hpp"

#include "vdwsph/rhs.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace vdw;
namespace bdata = boost::unit_test::data;

namespace {

constexpr std::size_t side = 12; // particles per side: 144 in all
constexpr double spacing = 1.0;  // lattice spacing
constexpr double rho0 = 0.8;     // mean density, so that the densest region stays below 1/beta
constexpr double L = side * spacing;

// The smoothing lengths: h0 = 2.75 spacings (about 24 neighbours), H0 = 2 h0 (the paper's ratio)
// = 5.5 < L/2, so that the long range reaches across most of the box and every pair near an edge
// wraps. The ADKE box cap is then L/(2 H0) = 1.09: the sparse region's lambda hits it.
Model base_model(const std::string &kernel, const std::string &adke) {
  Model m;
  m.box.L = L;
  m.h0 = 2.75 * spacing;
  m.H0 = 2.0 * m.h0;
  m.kernel = kernel == "lucy" ? KernelType::lucy : KernelType::wendland_c2;
  m.T_isothermal = 1.0;
  m.K = 0.1;
  m.adke = AdkeParameters{};
  if (adke == "off") {
    m.adke.enabled = false;
  } else if (adke == "fixed") {
    // A fixed reference density, a fixed long range and a longer pilot, with the user's bounds
    // on lambda close enough to bite on both sides.
    m.adke.reference_density = 0.7;
    m.adke.scale_long_range = false;
    m.adke.pilot_h = 1.3 * m.h0;
    m.adke.lambda_min = 0.8;
    m.adke.lambda_max = 1.0;
  }
  return m;
}

// Term flags of one combination, bit b of `mask` for terms[b].
constexpr std::array<const char *, 7> term_names{"viscosity",
                                                 "conduction",
                                                 "korteweg",
                                                 "cohesion",
                                                 "energy",
                                                 "artificial viscosity",
                                                 "renormalized pressure"};
constexpr unsigned combinations = 1u << term_names.size();
void set_terms(Model &m, unsigned mask) {
  m.viscosity = mask & 1u;
  m.conduction = mask & 2u;
  m.korteweg = mask & 4u;
  m.cohesion = mask & 8u;
  m.energy = mask & 16u;
  m.artificial_viscosity.enabled = mask & 32u;
  m.renormalize_pressure = mask & 64u;
}
std::string describe(unsigned mask) {
  std::string s;
  for (std::size_t b = 0; b < term_names.size(); ++b)
    s += std::string(s.empty() ? "" : " ") + ((mask >> b) & 1u ? "+" : "-") + term_names[b];
  return s;
}

// A jittered lattice compressed along x and y by a displacement wave, every particle wrapped
// into [0, L): densities from 0.6 to 1.6 of rho0 (1.8 with varied masses and ADKE), a dense and
// a sparse region for ADKE to tell apart. Random velocities (|v| <= 0.3) and temperatures
// T = 0.8 ... 1.2 (near T_c = 1.19); masses equal or spread over 0.75 ... 1.25 of rho0 spacing^2.
struct Scene {
  std::vector<double> mass, y; // y without U
  std::vector<double> T, rho_long;

  // The state of a model: U = kB T - alpha rho^H (Eq. 8 with rho^H, deviations.md section 5),
  // rho^H that of the plain model, so that the temperatures stay near the drawn ones; U = kB T
  // without cohesion, which then has no cohesive energy.
  std::vector<double> state(const Model &model) const {
    std::vector<double> s = y;
    if (model.energy)
      for (std::size_t i = 0; i < mass.size(); ++i)
        s.push_back(model.cohesion ? model.eos.internal_energy(rho_long[i], T[i])
                                   : model.eos.kB * T[i]);
    return s;
  }
};
Scene make_scene(bool uniform_mass, std::uint64_t seed) {
  const std::size_t n = side * side;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Scene s;
  s.mass.assign(n, rho0 * spacing * spacing);
  s.y.assign(4 * n, 0.0);
  s.T.assign(n, 0.0);
  const double k = 2.0 * std::numbers::pi / L;
  const PeriodicBox box{L};
  for (std::size_t a = 0; a < side; ++a)
    for (std::size_t b = 0; b < side; ++b) {
      const std::size_t i = a * side + b;
      const double X = (static_cast<double>(a) + 0.5) * spacing;
      const double Y = (static_cast<double>(b) + 0.5) * spacing;
      s.y[i] = box.wrap(X + 0.3 / k * std::sin(k * X) + 0.2 * spacing * unit(rng));
      s.y[n + i] = box.wrap(Y + 0.15 / k * std::sin(k * Y) + 0.2 * spacing * unit(rng));
      s.y[2 * n + i] = 0.3 * unit(rng);
      s.y[3 * n + i] = 0.3 * unit(rng);
      s.T[i] = 1.0 + 0.2 * unit(rng);
      if (!uniform_mass)
        s.mass[i] *= 1.0 + 0.25 * unit(rng);
    }
  Model plain = base_model("lucy", "off");
  plain.energy = false;
  const auto ref = reference::evaluate(plain, s.mass, s.y);
  for (const auto &r : ref.rho_long)
    s.rho_long.push_back(r.v);
  return s;
}

// The worst component of a block: the largest |fast - ref| / (2 e), and for the report the
// largest |fast - ref| and the largest 2 e relative to the block's largest |ref|.
struct Comparison {
  double worst = 0.0, max_diff = 0.0, max_ref = 0.0, max_tol = 0.0;
  std::size_t at = 0;
  double fast = 0.0, ref = 0.0, tol = 0.0;
  double relative() const { return max_ref > 0.0 ? max_diff / max_ref : max_diff; }
  double relative_tolerance() const { return max_ref > 0.0 ? max_tol / max_ref : max_tol; }
};
Comparison compare(const double *fast, const reference::Bounded *ref, std::size_t n) {
  Comparison c;
  for (std::size_t i = 0; i < n; ++i) {
    const double diff = std::abs(fast[i] - ref[i].v), tol = 2.0 * ref[i].e;
    const double ratio = diff == 0.0 ? 0.0 : diff / tol; // tol = 0 only for exact components
    c.max_diff = std::max(c.max_diff, diff);
    c.max_ref = std::max(c.max_ref, std::abs(ref[i].v));
    c.max_tol = std::max(c.max_tol, tol);
    if (ratio > c.worst || !(ratio == ratio)) {
      c.worst = ratio;
      c.at = i, c.fast = fast[i], c.ref = ref[i].v, c.tol = tol;
    }
  }
  return c;
}
void check(const std::string &what, const Comparison &c) {
  BOOST_CHECK_MESSAGE(c.worst <= 1.0, what << ": |fast - ref| / (2 e) = " << c.worst
                                           << " at particle " << c.at << " (fast " << c.fast
                                           << ", ref " << c.ref << ", 2 e " << c.tol
                                           << "); max relative error " << c.relative());
}

const char *block_names[] = {"dx/dt", "dy/dt", "dvx/dt", "dvy/dt", "dU/dt"};

struct Outcome {
  std::vector<double> fast;                 // ydot of SphRhs
  std::vector<reference::Bounded> ref;      // ydot of the reference
  double worst = 0.0, worst_relative = 0.0; // over the blocks
  double relative_tolerance = 0.0;
};

} // namespace

BOOST_DATA_TEST_CASE(fast_rhs_matches_the_reference_for_every_combination_of_terms,
                     bdata::make({"lucy", "wendland-c2"}) * bdata::make({"off", "paper", "fixed"}) *
                         bdata::make({"equal masses", "varied masses"}) *
                         bdata::make({"flux", "pairwise"}),
                     kernel, adke, masses, conduction_form) {
  const auto start = std::chrono::steady_clock::now();
  const Scene scene = make_scene(std::string(masses) == "equal masses", 2026);
  const std::size_t n = scene.mass.size();
  std::array<Outcome, combinations> runs;
  for (unsigned mask = 0; mask < combinations; ++mask) {
    BOOST_TEST_CONTEXT(kernel << ", ADKE " << adke << ", " << masses << ", " << conduction_form
                              << " conduction: " << describe(mask)) {
      Model model = base_model(kernel, adke);
      model.conduction_form = std::string(conduction_form) == "pairwise" ? ConductionForm::pairwise
                                                                         : ConductionForm::flux;
      set_terms(model, mask);
      SphRhs rhs(model, scene.mass);
      const auto size = static_cast<std::size_t>(rhs.layout().size());
      const std::vector<double> y = scene.state(model);
      Outcome &run = runs[mask];
      run.fast.assign(size, 0.0);
      rhs.evaluate(0.0, y.data(), run.fast.data());
      const reference::Result ref = reference::evaluate(model, scene.mass, y);
      run.ref = ref.ydot;

      for (std::size_t b = 0; b < size / n; ++b) {
        const Comparison c = compare(run.fast.data() + b * n, ref.ydot.data() + b * n, n);
        check(block_names[b], c);
        run.worst = std::max(run.worst, c.worst);
        run.worst_relative = std::max(run.worst_relative, c.relative());
        run.relative_tolerance = std::max(run.relative_tolerance, c.relative_tolerance());
        // Nothing is trivially zero: every block of ydot moves somewhere.
        BOOST_CHECK_MESSAGE(c.max_ref > 0.0, block_names[b] << " is zero everywhere");
      }

      // The fields on the way, where the model computes them: a failure above is located here.
      const DerivedFields &f = rhs.fields();
      const bool long_range = model.cohesion || model.korteweg;
      auto field = [&](const char *name, const std::vector<double> &fast,
                       const std::vector<reference::Bounded> &r) {
        check(name, compare(fast.data(), r.data(), n));
      };
      if (model.adke.enabled) {
        field("rho_pilot", f.rho_pilot, ref.rho_pilot);
        field("lambda", f.lambda, ref.lambda);
        field("h", f.h, ref.h);
      }
      field("rho", f.rho, ref.rho);
      if (long_range) {
        field("H", f.H, ref.H);
        field("rho^H", f.rho_long, ref.rho_long);
      }
      field("T", f.T, ref.T);
      field("p_rep", f.p_rep, ref.p_rep);
      if (model.viscosity) {
        field("dvx/dx", f.dvx_dx, ref.dvx_dx);
        field("dvx/dy", f.dvx_dy, ref.dvx_dy);
        field("dvy/dx", f.dvy_dx, ref.dvy_dx);
        field("dvy/dy", f.dvy_dy, ref.dvy_dy);
      }
      if (model.conduction && model.energy) {
        field("dT/dx", f.dT_dx, ref.dT_dx);
        field("dT/dy", f.dT_dy, ref.dT_dy);
      }
      if (model.korteweg) {
        field("drho^H/dx", f.drho_dx, ref.drho_dx);
        field("drho^H/dy", f.drho_dy, ref.drho_dy);
        field("lap rho^H", f.lap_rho, ref.lap_rho);
        field("K_xx", f.kxx, ref.kxx);
        field("K_xy", f.kxy, ref.kxy);
        field("K_yy", f.kyy, ref.kyy);
      }
      if (model.renormalize_pressure)
        field("sum m r W'", f.pressure_factor_sum, ref.pressure_factor_sum);
      field("S_xx", f.sxx, ref.sxx);
      field("S_xy", f.sxy, ref.sxy);
      field("S_yy", f.syy, ref.syy);

      // The scene exercises the bounds on lambda that it claims to.
      if (std::string(adke) != "off") {
        const double lo = model.adke.lambda_min;
        const double hi = std::string(adke) == "paper" && long_range
                              ? 0.5 * L / model.H0 * (1.0 - 1e-12) // the box cap
                              : model.adke.lambda_max;
        std::size_t at_lo = 0, at_hi = 0, inside = 0;
        for (const auto &l : ref.lambda)
          (l.v == lo ? at_lo : l.v == hi ? at_hi : inside) += 1;
        if (std::string(adke) == "fixed")
          BOOST_TEST(at_lo > 0);
        if (std::string(adke) == "fixed" || long_range)
          BOOST_TEST(at_hi > 0);
        BOOST_TEST(inside > n / 4);
      }
    }
  }

  // No term is invisible to the comparison: switching a term on moves the blocks it feeds by far
  // more than the tolerance (1000 times 2 e at some particle), so that an error of a part in a
  // thousand of that term's contribution would fail the comparison. Conduction needs the energy
  // equation; every term feeds dv/dt (conduction through T), and dU/dt where there is one.
  for (unsigned mask = 0; mask < combinations; ++mask)
    for (unsigned b = 0; b < term_names.size(); ++b) {
      const unsigned bit = 1u << b, without = mask & ~bit;
      if (!(mask & bit) || (bit == 2u && !(mask & 16u)) || bit == 16u)
        continue;
      BOOST_TEST_CONTEXT(kernel << ", ADKE " << adke << ", " << masses << ": " << describe(mask)
                                << " against -" << term_names[b]) {
        const auto &on = runs[mask].ref, &off = runs[without].ref;
        for (std::size_t block = 2; block < on.size() / n; ++block) {
          if (bit == 2u && block < 4)
            continue; // conduction moves dv/dt only from the next step on (through U)
          if (bit == 4u && block == 4)
            continue; // no Korteweg work in Eq. 12
          double most = 0.0;
          for (std::size_t i = block * n; i < (block + 1) * n; ++i)
            most = std::max(most, std::abs(on[i].v - off[i].v) / (2.0 * on[i].e));
          BOOST_CHECK_MESSAGE(most > 1000.0,
                              block_names[block] << " moves only " << most << " times 2 e");
        }
      }
    }
  // The isothermal and the energy runs differ in T, so in dv/dt.
  for (unsigned mask = 0; mask < combinations; ++mask) {
    if (!(mask & 16u))
      continue;
    double most = 0.0;
    for (std::size_t i = 2 * n; i < 4 * n; ++i)
      most = std::max(most, std::abs(runs[mask].ref[i].v - runs[mask - 16].ref[i].v) /
                                (2.0 * runs[mask].ref[i].e));
    BOOST_CHECK_MESSAGE(most > 1000.0, describe(mask) << ": energy moves dv/dt only " << most);
  }
  // The Korteweg stress does no work in Eq. 12 (deviations.md section 4): with the long range on
  // either way (cohesion on), switching it changes dU/dt only to round-off.
  for (unsigned mask = 0; mask < combinations; ++mask) {
    if (!((mask & 4u) && (mask & 8u) && (mask & 16u)))
      continue;
    const auto &on = runs[mask], &off = runs[mask & ~4u];
    for (std::size_t i = 4 * n; i < 5 * n; ++i)
      BOOST_CHECK_MESSAGE(std::abs(on.fast[i] - off.fast[i]) <= 2.0 * (on.ref[i].e + off.ref[i].e),
                          describe(mask) << ": the Korteweg term heats particle " << i - 4 * n);
  }

  double worst = 0.0, worst_relative = 0.0, relative_tolerance = 0.0;
  for (const auto &r : runs) {
    worst = std::max(worst, r.worst), worst_relative = std::max(worst_relative, r.worst_relative);
    relative_tolerance = std::max(relative_tolerance, r.relative_tolerance);
  }
  const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
  BOOST_TEST_MESSAGE(kernel << ", ADKE " << adke << ", " << masses << ": " << combinations
                            << " combinations, worst "
                            << "|fast - ref| / (2 e) = " << worst << ", worst relative error "
                            << worst_relative << " (largest 2 e " << relative_tolerance << "), "
                            << took.count() << " s");
}
