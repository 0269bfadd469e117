#include "vdwsph/terms/density.hpp"

#include "vdwsph/parallel.hpp"

#include <algorithm>
#include <cmath>

namespace vdw {

namespace {
thread_local const AdaptiveKernel::GeometricMean *geometric_mean = nullptr;
} // namespace

AdaptiveKernel::ScopedGeometricMean::ScopedGeometricMean(const GeometricMean &mean)
    : previous_(geometric_mean) {
  geometric_mean = &mean;
}
AdaptiveKernel::ScopedGeometricMean::~ScopedGeometricMean() { geometric_mean = previous_; }

double AdaptiveKernel::lambda_cap(const Model &model) {
  // lambda scales h0 always, and H0 only when the long range adapts (a fixed H0 <= L/2 is checked
  // by the case).
  const double support0 = model.needs_long_range() && model.long_range_adapts()
                              ? std::max(model.H0, model.h0)
                              : model.h0;
  // A hair below L/2 so that r < h_ij never reaches a second periodic image.
  const double box_cap = model.box.max_cutoff() / support0 * (1.0 - 1e-12);
  return std::min(model.adke.lambda_max, box_cap);
}

double AdaptiveKernel::bandwidth_factors(const Model &model, std::span<const double> rho_pilot,
                                         std::span<double> lambda) {
  // The logarithms and the factors in parallel (lambda holds the logarithms meanwhile); the sum
  // in index order, so that the result does not depend on the thread count.
  const auto n = static_cast<std::ptrdiff_t>(rho_pilot.size());
  parallel_for(n, [&](std::ptrdiff_t i) {
    lambda[static_cast<std::size_t>(i)] = std::log(rho_pilot[static_cast<std::size_t>(i)]);
  });
  double log_g = 0.0;
  if (model.adke.reference_density > 0.0) {
    log_g = std::log(model.adke.reference_density);
  } else if (geometric_mean) {
    log_g = (*geometric_mean)(std::span<const double>(lambda.data(), lambda.size()));
  } else if (n) {
    double sum_log = 0.0;
    for (std::ptrdiff_t i = 0; i < n; ++i)
      sum_log += lambda[static_cast<std::size_t>(i)];
    log_g = sum_log / static_cast<double>(n);
  }
  const double cap = lambda_cap(model);
  const auto &a = model.adke;
  parallel_for(n, [&](std::ptrdiff_t i) {
    auto &l = lambda[static_cast<std::size_t>(i)];
    l = std::clamp(a.k * std::exp(-a.epsilon * (l - log_g)), a.lambda_min, cap);
  });
  return log_g;
}

} // namespace vdw
