// The integrator table (include/vdwsph/integrators/integrator_names.hpp) is the only list of
// time.integrator values: every row parses from a case, survives to_toml, builds its back end,
// and an unknown name is refused with exactly the table's names.
#define BOOST_TEST_MODULE integrator_names
#include <boost/test/unit_test.hpp>

#include "vdwsph/case.hpp"
#include "vdwsph/initial_conditions.hpp"
#include "vdwsph/integrators/integrator_names.hpp"
#include "vdwsph/integrators/sundials_integrators.hpp"
#include "vdwsph/rhs.hpp"

#include <set>
#include <string>
#include <vector>

using namespace vdw;

namespace {

std::string time_section(std::string_view name) {
  return "[time]\nintegrator = \"" + std::string(name) + "\"\n";
}

// "a, b, c" -> {"a", "b", "c"}
std::vector<std::string> split_list(const std::string &s) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  while (begin <= s.size()) {
    const std::size_t end = std::min(s.find(", ", begin), s.size());
    out.push_back(s.substr(begin, end - begin));
    begin = end + 2;
  }
  return out;
}

} // namespace

BOOST_AUTO_TEST_CASE(every_enumerator_has_one_row_and_one_name) {
  std::set<Integrator> ids;
  std::set<std::string_view> names;
  for (const auto &i : kIntegrators) {
    ids.insert(i.id);
    names.insert(i.name);
    BOOST_TEST(!i.description.empty());
    BOOST_TEST(&integrator_info(i.id) == &i);
    BOOST_TEST(integrator_name(i.id) == i.name);
    BOOST_TEST((find_integrator(i.name) == i.id));
  }
  BOOST_TEST(ids.size() == kIntegrators.size());
  BOOST_TEST(names.size() == kIntegrators.size());
  BOOST_TEST(!find_integrator("").has_value());
  BOOST_TEST(!find_integrator("Verlet-PC").has_value()); // names are exact, case included
}

BOOST_AUTO_TEST_CASE(every_name_parses_and_round_trips_through_to_toml) {
  for (const auto &i : kIntegrators) {
    BOOST_TEST_CONTEXT("time.integrator = " << i.name) {
      const Case c = parse_case(time_section(i.name), "names.toml");
      BOOST_TEST((c.time.integrator == i.id));
      const std::string text = to_toml(c);
      const auto line = text.find("\nintegrator = ");
      BOOST_REQUIRE(line != std::string::npos);
      BOOST_TEST(text.substr(line + 14, i.name.size() + 2) == "'" + std::string(i.name) + "'");
      const Case again = parse_case(text, "case.toml");
      BOOST_TEST((again.time.integrator == i.id));
      BOOST_TEST(to_toml(again) == text);
      // The same through --set, as a bare word.
      const Case set = parse_case("", "names.toml", {"time.integrator=" + std::string(i.name)});
      BOOST_TEST((set.time.integrator == i.id));
    }
  }
}

BOOST_AUTO_TEST_CASE(an_unknown_name_lists_exactly_the_tables_names) {
  std::string message;
  try {
    parse_case(time_section("euler"), "bad.toml");
  } catch (const CaseError &e) {
    message = e.what();
  }
  BOOST_TEST_INFO("message: " << message);
  BOOST_TEST(message.find("bad.toml:2: key 'time.integrator' = 'euler'") != std::string::npos);
  const std::string tag = "allowed: ";
  const auto at = message.rfind(tag);
  BOOST_REQUIRE(at != std::string::npos);
  std::vector<std::string> expected;
  for (const auto &i : kIntegrators)
    expected.emplace_back(i.name);
  const std::vector<std::string> listed = split_list(message.substr(at + tag.size()));
  BOOST_TEST(listed == expected, boost::test_tools::per_element());
}

// make_integrator builds each row's own back end: the integrator reports the row's name (ERK
// appends its table), which is also what a checkpoint records.
BOOST_AUTO_TEST_CASE(every_name_builds_its_back_end) {
  for (const auto &i : kIntegrators) {
    BOOST_TEST_CONTEXT("time.integrator = " << i.name) {
      const Case c = parse_case(time_section(i.name) + "[lattice]\nnx = 6\nny = 6\n[box]\nL = 14\n",
                                "names.toml");
      auto init = square_lattice(c);
      SphRhs rhs(c.model, init.mass);
      rhs.set_uniform_temperature(init.y.data(), c.T0);
      const auto integ = make_integrator(c.time, rhs, init.y, 0.0);
      BOOST_TEST(integ->name().rfind(std::string(i.name), 0) == 0u);
    }
  }
}

BOOST_AUTO_TEST_CASE(fixed_step_follows_the_step_control_column) {
  BOOST_TEST(fixed_step(Integrator::VerletPC, true));
  BOOST_TEST(fixed_step(Integrator::Erk, false));
  BOOST_TEST(!fixed_step(Integrator::Erk, true));
  BOOST_TEST(!fixed_step(Integrator::CvodeAdams, false));
  BOOST_TEST(!fixed_step(Integrator::CvodeBdf, false));
}
