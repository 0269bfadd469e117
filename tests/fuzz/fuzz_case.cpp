// libFuzzer target for the case parser and its validation (vdw::parse_case, src/case.cpp).
//
// Contract under test: for any bytes, parse_case either returns a Case or throws vdw::CaseError.
// Any other exception escapes this function and libFuzzer reports it as a crash ("deadly
// signal" from std::terminate); ASan/UBSan report memory errors and undefined behaviour.
// Input format: tests/fuzz/fuzz_input.hpp (TOML text, NUL, newline-separated --set overrides).
#include "fuzz_input.hpp"

#include "vdwsph/case.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace {
// Active in every build type (assert() is compiled out under NDEBUG).
void fuzz_assert(bool ok, const char *what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_case: property violated: %s\n", what);
    std::abort();
  }
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  const auto in = vdw::fuzz::split_case_input(reinterpret_cast<const char *>(data), size);
  try {
    const vdw::Case c = vdw::parse_case(in.toml, "fuzz.toml", in.overrides);
    // The echo is what every output file carries: an accepted case, written back as TOML and
    // parsed again, is accepted again with the same effective values.
    const vdw::Case back = vdw::parse_case(vdw::to_toml(c), "echo.toml");
    fuzz_assert(back.echo == c.echo, "parse_case(to_toml(c)).echo == c.echo");
  } catch (const vdw::CaseError &) {
  }
  return 0;
}
