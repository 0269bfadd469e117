// The fuzz input format shared by the fuzzer (tests/fuzz/fuzz_case.cpp) and the regression test
// (tests/test_case_regressions.cpp): TOML text, optionally followed by a NUL byte and a
// newline-separated list of `--set` overrides, so that overrides are fuzzed along with the file.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace vdw::fuzz {

struct CaseInput {
  std::string toml;
  std::vector<std::string> overrides;
};

inline CaseInput split_case_input(const char *data, std::size_t size) {
  const std::string all(data, size);
  const auto nul = all.find('\0');
  CaseInput in{all.substr(0, nul), {}};
  if (nul == std::string::npos)
    return in;
  std::string rest = all.substr(nul + 1);
  std::size_t start = 0;
  while (start <= rest.size()) {
    const auto nl = rest.find('\n', start);
    const auto end = nl == std::string::npos ? rest.size() : nl;
    // An empty line is no override: the driver never passes an empty --set either.
    if (end > start)
      in.overrides.push_back(rest.substr(start, end - start));
    if (nl == std::string::npos)
      break;
    start = nl + 1;
  }
  return in;
}

} // namespace vdw::fuzz
