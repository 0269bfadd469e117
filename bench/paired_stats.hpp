// What the paired measurement tools (scaling_ratio, cache_penalty) share: quantiles of their
// per-block ratios, and their positive integer arguments.
#pragma once

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace vdw::bench {

// The f-quantile of v (nearest rank); v not empty.
inline double quantile(std::vector<double> v, double f) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(f * static_cast<double>(v.size() - 1) + 0.5)];
}

// arg as a positive integer, else std::invalid_argument naming the tool and the argument.
inline int positive_argument(const char *tool, const char *arg, const char *what) {
  const int v = std::atoi(arg);
  if (v < 1)
    throw std::invalid_argument(std::string(tool) + ": " + what +
                                " must be a positive integer, got '" + arg + "'");
  return v;
}

} // namespace vdw::bench
