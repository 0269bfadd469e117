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

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  const auto in = vdw::fuzz::split_case_input(reinterpret_cast<const char *>(data), size);
  try {
    const vdw::Case c = vdw::parse_case(in.toml, "fuzz.toml", in.overrides);
    // The echo is what every output file carries: render it too, it must not fail either.
    (void)vdw::to_toml(c);
  } catch (const vdw::CaseError &) {
  }
  return 0;
}
