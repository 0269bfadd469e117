// The ranking of the work-precision study's part (b), from its table (`--reanalyze`): the chaos
// floor is the largest deviation of the equally accurate Verlet-PC dt = 0.005 runs, only the
// observables whose floor is below a bound rank at it, and speed factors are taken against the
// median CPU time of those runs (docs/integrator_studies.md, "The chaos floor").
//
// The tables are small hand-made ones whose winners follow from the rule by inspection; the
// numbers are chosen so that each clause of the rule changes the answer if it is dropped.
#define BOOST_TEST_MODULE work_precision_winners
#include <boost/test/unit_test.hpp>

#include "vdwsph/studies/studies.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

const std::string kHeader =
    "# work-precision (b): a hand-made table\n"
    "part,method,mode,parameter,rhs_evals,steps,rejected,d_rho_l,d_rho_v,d_T_l,d_R,d_sigma,d_max,"
    "wall_s,cpu_s,failure\n";

// Rows: reference; Verlet-PC dt = 0.005 and one perturbed twin (the layout with one twin);
// a fast run within 1 % on rho_l, T_l, R (A), an accurate one (B), and a faster one 2 % off in
// rho_l (C), which a rule that ignored rho_l would pick.
const std::string kOlderRows =
    "b,reference verlet-pc,fixed,0.0025,120001,120000,0,0,0,0,0,0,0,100,100,\"\"\n"
    "b,verlet-pc,fixed,0.005,60001,60000,0,4e-4,2.4e-2,8e-4,7e-4,0.12,0.12,60,60,\"\"\n"
    "b,verlet-pc perturbed 1e-9,fixed,0.005,60001,60000,0,2e-4,3.0e-2,5e-4,1.7e-3,0.02,0.03,50,50,"
    "\"\"\n"
    "b,verlet-pc,fixed,0.1,3001,3000,0,1.5e-3,3.2e-2,2.3e-3,1.3e-3,0.12,0.12,3,3,\"\"\n"
    "b,cvode-adams,adaptive,1e-05,4452,2475,5,1e-5,4e-3,3e-4,9e-4,0.02,0.02,5,5,\"\"\n"
    "b,DORMAND_PRINCE_7_4_5,adaptive,0.001,4384,687,40,2e-2,8e-3,9e-3,3e-3,0.1,0.1,1,1,\"\"\n";

nlohmann::json winners(const std::string &name, const std::string &rows) {
  const fs::path dir =
      fs::temp_directory_path() / ("vdwsph_test_wp_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "work_precision_b.csv") << kHeader << rows;
  const auto w = vdw::work_precision_reanalyze(dir, nullptr);
  fs::remove_all(dir);
  return w;
}

} // namespace

BOOST_AUTO_TEST_CASE(an_older_table_with_one_twin_is_still_ranked) {
  const auto w = winners("older", kOlderRows);
  BOOST_TEST(w["floor"]["rho_l"].get<double>() == 4e-4); // the unperturbed run's
  BOOST_TEST(w["floor"]["R"].get<double>() == 1.7e-3);   // the twin's
  BOOST_TEST(w["floor"]["rho_v"].get<double>() == 3.0e-2);
  BOOST_TEST(w["floor_runs"].get<int>() == 2);

  const auto &one = w["0.01"];
  BOOST_TEST(one["observables_below_floor"].size() == 2U); // rho_v, sigma
  BOOST_TEST(one["winner"]["method"].get<std::string>() == "verlet-pc");
  BOOST_TEST(one["winner"]["parameter"].get<double>() == 0.1);
  // Against the median of the two equally costly runs, (60 + 50) / 2, not the first one's 60.
  BOOST_TEST(one["winner"]["speedup_cpu_over_verlet_dt_0.005"].get<double>() == 55.0 / 3.0);
  BOOST_TEST(one["winner"]["rhs_ratio_over_verlet_dt_0.005"].get<double>() == 60001.0 / 3001.0);

  // At 0.1 % only rho_l (4e-4) and T_l (8e-4) rank; A is 1.5e-3 off in rho_l, B is within.
  const auto &tenth = w["0.001"];
  BOOST_TEST(tenth["winner"]["method"].get<std::string>() == "cvode-adams");
}

BOOST_AUTO_TEST_CASE(every_finished_twin_sets_the_floor_and_a_failed_one_does_not) {
  const std::string rows =
      kOlderRows +
      "b,verlet-pc perturbed 1e-9 #2,fixed,0.005,60001,60000,0,9e-4,2e-2,1.3e-4,1.9e-3,0.156,0.156,"
      "48,48,\"\"\n"
      "b,verlet-pc perturbed 1e-9 #3,fixed,0.005,0,0,0,nan,nan,nan,nan,nan,nan,0,0.01,\"failed\"\n";
  const auto w = winners("twins", rows);
  BOOST_TEST(w["floor"]["rho_l"].get<double>() == 9e-4); // twin #2 raises it
  BOOST_TEST(w["floor"]["sigma"].get<double>() == 0.156);
  BOOST_TEST(w["floor_runs"].get<int>() == 3); // the failed twin #3 is left out
  const auto &one = w["0.01"];
  BOOST_TEST(one["winner"]["method"].get<std::string>() == "verlet-pc");
  // The median of 60, 50 and 48; with the failed twin's 0.01 s it would be 49.
  BOOST_TEST(one["winner"]["speedup_cpu_over_verlet_dt_0.005"].get<double>() == 50.0 / 3.0);
  // rho_l's floor 9e-4 still ranks at 0.1 %, R's 1.9e-3 does not.
  BOOST_TEST(w["0.001"]["winner"]["method"].get<std::string>() == "cvode-adams");
}
