// What the interface and finite-drop theories share, private to the analysis sources: the
// n-point Gauss-Legendre rule and the number format of their messages.
#pragma once

#include <cmath>
#include <cstddef>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace vdw::detail {

struct GaussLegendreRule {
  std::vector<double> x, w;
};

// n-point rule on [-1, 1]: Newton on P_n from Tricomi's starts, to ~1e-16 in the nodes.
inline GaussLegendreRule gauss_legendre(int n) {
  GaussLegendreRule g;
  g.x.resize(static_cast<std::size_t>(n));
  g.w.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5)), dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / dp;
      x -= dx;
      if (std::fabs(dx) < 1e-16)
        break;
    }
    const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(n - 1 - i);
    g.x[a] = -x;
    g.x[b] = x;
    g.w[a] = g.w[b] = 2.0 / ((1.0 - x * x) * dp * dp);
  }
  return g;
}

// A double with all 17 significant digits, so that a message shows the value that failed.
inline std::string full_precision(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

} // namespace vdw::detail
