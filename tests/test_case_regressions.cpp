#define BOOST_TEST_MODULE case_regressions
#include <boost/test/unit_test.hpp>

// Replays inputs that once crashed or hit undefined behaviour in the case parser
// (tests/fuzz/regressions/, found by tests/fuzz/fuzz_case.cpp) and the fuzzer's seed corpus
// (tests/fuzz/corpus/), in the fuzzer's input format (tests/fuzz/fuzz_input.hpp). Contract:
// parse_case returns or throws vdw::CaseError; any other exception fails the test, and in the
// sanitized build (scripts/sanitize.sh) memory errors and UB abort it.

#include "fuzz/fuzz_input.hpp"

#include "vdwsph/case.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace vdw;

namespace {

const fs::path kFuzzDir = fs::path(VDWSPH_SOURCE_DIR) / "tests" / "fuzz";

std::vector<fs::path> files_in(const fs::path &dir) {
  std::vector<fs::path> out;
  if (fs::is_directory(dir))
    for (const auto &e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename().string().front() != '.')
        out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string read_all(const fs::path &p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

enum class Outcome { parsed, case_error };

// Throws whatever parse_case throws that is not a CaseError, so that BOOST_CHECK_NO_THROW names it.
Outcome replay(const fs::path &p) {
  const std::string bytes = read_all(p);
  const auto in = fuzz::split_case_input(bytes.data(), bytes.size());
  try {
    const Case c = parse_case(in.toml, p.filename().string(), in.overrides);
    (void)to_toml(c);
    return Outcome::parsed;
  } catch (const CaseError &) {
    return Outcome::case_error;
  }
}

// `at_least`: the inputs committed to `dir`, so that a moved folder or a wrong path (no inputs,
// nothing replayed) fails instead of passing vacuously.
void replay_all(const fs::path &dir, std::size_t at_least) {
  const auto files = files_in(dir);
  BOOST_TEST_REQUIRE(files.size() >= at_least, dir << " holds " << files.size() << " inputs");
  for (const auto &p : files) {
    BOOST_TEST_CONTEXT("input " << p) { BOOST_CHECK_NO_THROW(replay(p)); }
  }
}

} // namespace

BOOST_AUTO_TEST_CASE(seed_corpus_parses) {
  // The seeds are copies of cases/*.toml and points of the Fig. 1a grid: valid cases, so each must
  // parse (not merely avoid a crash); a seed that stopped parsing would starve the fuzzer.
  const auto files = files_in(kFuzzDir / "corpus");
  BOOST_TEST(files.size() >= 2u);
  for (const auto &p : files) {
    BOOST_TEST_CONTEXT("seed " << p) {
      Outcome o = Outcome::case_error;
      BOOST_CHECK_NO_THROW(o = replay(p));
      BOOST_TEST((o == Outcome::parsed));
    }
  }
}

BOOST_AUTO_TEST_CASE(fuzzer_regressions_return_or_throw_case_error) {
  replay_all(kFuzzDir / "regressions", 7); // two crash-* and five toml_* inputs
}

namespace {

// The CaseError message for `text`, "" when parse_case accepted it.
std::string error_of(const std::string &text) {
  try {
    parse_case(text, "narrow.toml");
  } catch (const CaseError &e) {
    return e.what();
  }
  return "";
}

} // namespace

// Not a crash but a silent change of the user's value: a TOML int64 cast to the key's type with
// static_cast<T> would wrap instead of being rejected (nx = 2^32 + 1 becoming nx = 1, seed = -1
// becoming 2^64 - 1) and the echo would report the wrapped value as the user's. Reader::get
// range-checks integers (std::in_range) and names the allowed range.
BOOST_AUTO_TEST_CASE(integers_outside_the_keys_type_are_rejected) {
  BOOST_TEST(!error_of("[lattice]\nnx = 4294967297\n").empty());
  BOOST_TEST(!error_of("[lattice]\nseed = -1\n").empty());
  BOOST_TEST(!error_of("[transport]\neta = inf\n").empty());
  BOOST_TEST(!error_of("[lattice]\nnx = 20000\nny = 20000\nspacing = 1e-4\n").empty());
}
