#define BOOST_TEST_MODULE sweep_report
#include <boost/test/unit_test.hpp>

// The sweep report's figures plot what their legends say: every gnuplot clause
// `'F.dat' index N ... title 'X'` reads the data block of X (an index off by the theory's blocks
// would plot the binodal and spinodal under the drops' titles in Figs. 1a and 1b). The report is
// written from a synthetic results table, so each series' rows are known; gnuplot is not needed
// (the .dat and .gp files are written before it runs).

#include "vdwsph/case.hpp"
#include "vdwsph/sweep/sweep.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

using namespace vdw;
namespace fs = std::filesystem;

namespace {

const fs::path kCases = fs::path(VDWSPH_SOURCE_DIR) / "cases";

std::string read_all(const fs::path &p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// gnuplot's data blocks: separated by two blank lines.
std::vector<std::string> blocks_of(const std::string &dat) {
  std::vector<std::string> out;
  std::size_t p = 0;
  while (p < dat.size()) {
    const auto e = dat.find("\n\n\n", p);
    out.push_back(dat.substr(p, e == std::string::npos ? std::string::npos : e + 1 - p));
    if (e == std::string::npos)
      break;
    p = e + 3;
  }
  return out;
}

std::string header_of(const std::string &block) { return block.substr(0, block.find('\n')); }

std::vector<std::vector<double>> rows_of(const std::string &block) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(block);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#')
      continue;
    std::istringstream ls(line);
    std::vector<double> r;
    std::string x;
    while (ls >> x)
      r.push_back(x == "NaN" ? std::nan("") : std::stod(x));
    rows.push_back(r);
  }
  return rows;
}

struct Clause {
  std::string file;
  int index;
  std::string using_, title;
  bool titled;
};

// Every `'F.dat' index N using U with ... (title 'X' | notitle)` of a script, on one line.
std::vector<Clause> clauses_of(const std::string &gp) {
  static const std::regex re(
      R"('([A-Za-z0-9_.]+\.dat)' index (\d+) using (\S+) with [^\n]*?(title '([^']*)'|notitle))");
  std::vector<Clause> out;
  for (auto it = std::sregex_iterator(gp.begin(), gp.end(), re); it != std::sregex_iterator();
       ++it) {
    const auto &m = *it;
    out.push_back({m[1], std::stoi(m[2]), m[3], m[5], m[4].str() != "notitle"});
  }
  return out;
}

struct Series {
  double mass, K;
  bool equilibrium;
};

} // namespace

BOOST_AUTO_TEST_CASE(every_plotted_series_reads_the_block_of_its_legend) {
  const fs::path dir =
      fs::temp_directory_path() / ("vdwsph_test_sweep_report_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "s.toml") << "[sweep]\nname = \"rep\"\ntemplate = \""
                                << (kCases / "default_drop.toml").string() << "\"\n"
                                << "[grid]\n\"fluid.mass\" = [0.4, 0.5, 0.8]\n"
                                << "\"fluid.T0\" = [0.3, 0.5]\n"
                                << "[[runs]]\n\"korteweg.K\" = 1.0\n\"fluid.mass\" = 0.5\n"
                                << "\"fluid.T0\" = 0.5\n";
  const Sweep sw = load_sweep(dir / "s.toml");
  // The m = 0.8 drops do not reach equilibrium: the coexistence figures (1b, 5, 6) then have one
  // series fewer than Figs. 1a and 7, which moves the theory blocks after the series.
  const std::map<std::pair<double, double>, Series> series = {{{0.4, 0.1}, {0.4, 0.1, true}},
                                                              {{0.5, 0.1}, {0.5, 0.1, true}},
                                                              {{0.5, 1.0}, {0.5, 1.0, true}},
                                                              {{0.8, 0.1}, {0.8, 0.1, false}}};
  nlohmann::json rows = nlohmann::json::array();
  int k = 0;
  for (const auto &p : sw.points) {
    const double mass = std::stod(p.parameters.at("fluid.mass"));
    const double T0 = std::stod(p.parameters.at("fluid.T0"));
    const double K = p.parameters.count("korteweg.K") ? 1.0 : 0.1;
    const bool eq = series.at({mass, K}).equilibrium;
    ++k;
    fs::create_directories(dir / "out" / p.name); // a point folder without snapshots
    rows.push_back({{"name", p.name},
                    {"folder", (dir / "out" / p.name).string()},
                    {"status", "ok"},
                    {"equilibrium", eq ? "reached" : "not reached"},
                    {"mass", mass},
                    {"K", K},
                    {"rho0", mass / (0.78 * 0.78)},
                    {"T0", T0},
                    {"T_liquid", 0.6 + 0.01 * k},
                    {"T_vapor", 0.6 + 0.01 * k},
                    // rho_l carries the mass, so a block can be told by its values.
                    {"rho_liquid", 1.0 + mass},
                    {"rho_vapor", 0.01 * mass},
                    {"p_vapor", 0.01 + 0.001 * k},
                    {"R", 5.0 + k},
                    {"R_sd", 0.1},
                    {"sigma", 1.0 + 0.1 * k},
                    {"sigma_sd", 0.01}});
  }
  const nlohmann::json results = {{"rows", rows}};
  const fs::path out = dir / "out";
  fs::create_directories(out);
  write_sweep_report(sw, out, results, nullptr);

  const std::set<std::string> coexistence = {"fig1b", "fig5", "fig6"};
  int checked = 0;
  const std::vector<std::string> figs = {"fig1a", "fig1b", "fig5", "fig6", "fig7", "fig8"};
  for (const auto &fig : figs) {
    BOOST_TEST_CONTEXT(fig) {
      const std::string gp = read_all(out / "figures" / (fig + ".gp"));
      const auto blocks = blocks_of(read_all(out / "figures" / (fig + ".dat")));
      const auto clauses = clauses_of(gp);
      BOOST_TEST(!clauses.empty());
      std::set<int> titled_index;
      std::set<std::string> titles;
      for (const auto &c : clauses) {
        BOOST_TEST(c.file == fig + ".dat");
        BOOST_TEST_REQUIRE(c.index < static_cast<int>(blocks.size()));
        if (c.titled) {
          titled_index.insert(c.index);
          titles.insert(c.title);
        }
      }
      for (const auto &c : clauses) {
        BOOST_TEST_CONTEXT("clause index " << c.index << " title '" << c.title << "'") {
          const std::string &block = blocks[static_cast<std::size_t>(c.index)];
          const std::string header = header_of(block);
          static const std::regex series_re(R"(m = (\S+), K = (\S+))");
          std::smatch m;
          if (!c.titled) {
            // A second branch or the vapor points of a titled series: the same block.
            BOOST_TEST(titled_index.count(c.index) == 1u);
          } else if (std::regex_match(c.title, m, series_re)) {
            BOOST_TEST(header == "# " + c.title);
            if (header != "# " + c.title)
              continue; // another block: its rows say nothing more
            const double mass = std::stod(m[1]), K = std::stod(m[2]);
            const auto &s = series.at({mass, K});
            const auto data = rows_of(block);
            std::size_t expected = 0;
            for (const auto &r : rows)
              if (r["mass"] == mass && r["K"] == K &&
                  (!coexistence.count(fig) || r["equilibrium"] == "reached"))
                ++expected;
            BOOST_TEST(data.size() == expected);
            for (const auto &d : data) {
              // Printed with 8 significant digits (sweep_report.cpp's g(v, 8)).
              if (fig == "fig1a")
                BOOST_TEST(d.at(0) == s.mass / (0.78 * 0.78), boost::test_tools::tolerance(1e-7));
              if (fig == "fig1b") {
                BOOST_TEST(d.at(0) == 1.0 + s.mass, boost::test_tools::tolerance(1e-7));
                BOOST_TEST(d.at(2) == 0.01 * s.mass, boost::test_tools::tolerance(1e-7));
              }
            }
            ++checked;
          } else if (c.title == "binodal" || c.title == "spinodal") {
            BOOST_TEST(header.rfind("# " + c.title, 0) == 0u);
          } else {
            BOOST_TEST(
                (header.rfind("# theory", 0) == 0u || header.rfind("# exact binodal", 0) == 0u));
          }
        }
      }
      // Every series has its legend entry (none dropped, none read from another block).
      for (const auto &[key, s] : series)
        if (s.equilibrium || !coexistence.count(fig)) {
          std::ostringstream t;
          t << "m = " << s.mass << ", K = " << s.K;
          BOOST_TEST(titles.count(t.str()) == 1u, fig << ": no series '" << t.str() << "'");
        }
    }
  }
  BOOST_TEST(checked == 4 * 3 + 3 * 3); // figs 1a, 7, 8: four series; 1b, 5, 6: three

  // The binodal is drawn as a smooth curve: near the critical point its points are close
  // together in rho as well as in T. Bound: no chord longer than 1 % of (rho_c, T_c), about
  // 5 px on the 1000 px figure whose axes span 3 rho_c and 1.05 T_c.
  const auto bin = rows_of(blocks_of(read_all(out / "figures" / "fig1a.dat")).at(0));
  const double rho_c = 2.0 / 3.0, Tc = 32.0 / 27.0;
  BOOST_TEST(bin.size() >= 100u);
  double worst = 0.0;
  for (std::size_t i = 1; i < bin.size(); ++i)
    for (int side = 0; side < 2; ++side) {
      const double dr = (bin[i][side] - bin[i - 1][side]) / rho_c;
      const double dT = (bin[i][2] - bin[i - 1][2]) / Tc;
      worst = std::max(worst, std::hypot(dr, dT));
    }
  BOOST_TEST(worst < 0.01);
  BOOST_TEST(bin.back()[2] == Tc, boost::test_tools::tolerance(1e-9));
  fs::remove_all(dir);
}

// The report from a results table alone (--report-only --results) reads the table back exactly:
// written again by write_sweep_results, every column of the table is the same text, row by row
// (columns the table predates are written empty). The table is written here in the format of
// docs/sweeps.md, as a table of an earlier version (without rho_vapor_count and sigma_dynamic):
// a drop in equilibrium, one with K = 1 that did not reach it, and a failed run without values.
BOOST_AUTO_TEST_CASE(a_results_table_reads_back_as_written) {
  const fs::path root(VDWSPH_SOURCE_DIR);
  const Sweep sw = load_sweep(root / "cases" / "sweeps" / "fig1a.toml");
  const fs::path out =
      fs::temp_directory_path() / ("vdwsph_test_results_csv_" + std::to_string(::getpid()));
  fs::remove_all(out);
  fs::create_directories(out);
  // Values as write_sweep_results prints them (%.10g), so that the text can read back unchanged.
  const fs::path csv = out / "earlier_results.csv";
  std::ofstream(csv)
      << "name,fluid.T0,fluid.mass,korteweg.K,status,equilibrium,unmet,source,T_liquid,"
         "T_liquid_sd,T_vapor,rho_liquid,rho_liquid_sd,rho_vapor,p_liquid,p_vapor,R,R_sd,sigma,"
         "sigma_sd,rho_liquid_binodal,rho_vapor_binodal,p_coex,dev_rho_liquid,dev_rho_vapor,"
         "t_equilibrium,t_end,wall_seconds,mass,rho0,T0,K,H_interface,sigma_sg_K,"
         "sigma_sg_K_total,sigma_nonlocal\n"
      << "T0_0.3-mass_0.4,0.3,0.4,,ok,reached,,equilibrium window,0.7396933991,0.0012,"
         "0.7398593804,1.532195563,1.5e-05,0.039,0.1505458375,0.0264,7.034148227,0.0177,"
         "0.8732554965,0.0141,1.515224827,0.0487,0.0322,0.0112,-0.1992972377,285,285,34.5,0.4,"
         "0.6574621959,0.3,0.1,4.04,0.229,1.11,1.06\n"
      << "T0_0.3-mass_0.8-K_1,0.3,0.8,1,ok,not reached,E_kin,last window,0.5761,2e-05,0.5759,"
         "1.66,3.1e-05,0.02,0.01,0.0041,11.5,0.03,1.25,0.002,1.65,0.0185,0.0049,0.006,0.08,,600,"
         "61.25,0.8,1.314924392,0.3,1,5.1,1.01,2.7,2.6\n"
      << "T0_1.1-mass_0.4,1.1,0.4,,failed,not checked,,none,,,,,,,,,,,,,,,,,,,12.5,3.5,0.4,"
         "0.6574621959,1.1,0.1,,,,\n";
  const auto results = read_sweep_results_csv(sw, csv, out);
  BOOST_TEST(results["rows"].size() == 3u);
  write_sweep_results(sw, out, results);
  auto table = [](const std::string &text) {
    std::vector<std::map<std::string, std::string>> rows;
    std::istringstream in(text);
    std::string line;
    std::vector<std::string> header;
    for (bool first = true; std::getline(in, line); first = false) {
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string x; std::getline(ss, x, ',');)
        f.push_back(x);
      if (!line.empty() && line.back() == ',')
        f.emplace_back();
      if (first) {
        header = f;
        continue;
      }
      std::map<std::string, std::string> row;
      for (std::size_t k = 0; k < f.size() && k < header.size(); ++k)
        row[header[k]] = f[k];
      rows.push_back(row);
    }
    return rows;
  };
  const auto written = table(read_all(out / "results.csv")), given = table(read_all(csv));
  BOOST_TEST_REQUIRE(written.size() == given.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < given.size(); ++i)
    for (const auto &[key, value] : given[i])
      differing += !written[i].contains(key) || written[i].at(key) != value;
  BOOST_TEST(differing == 0u);
  BOOST_TEST(written.front().at("rho_vapor_count").empty());
  BOOST_TEST(written.front().at("sigma_dynamic").empty());
  // The parameters come from the table's own columns, the folders from -o.
  BOOST_TEST(results["rows"][1]["parameters"]["korteweg.K"] == "1");
  BOOST_TEST(results["rows"][2]["folder"] == (out / "T0_1.1-mass_0.4").string());
  std::ofstream(out / "bad.csv") << "name,status\nx,ok\n";
  BOOST_CHECK_THROW(read_sweep_results_csv(sw, out / "bad.csv", out), CaseError);
  fs::remove_all(out);
}
