#include "vdwsph/terms/density.hpp"

#include <algorithm>
#include <cmath>

namespace vdw {

double AdaptiveKernel::lambda_cap(const Model& model) {
  const double support0 = model.needs_long_range() ? std::max(model.H0, model.h0) : model.h0;
  // A hair below L/2 so that r < h_ij never reaches a second periodic image.
  const double box_cap = model.box.max_cutoff() / support0 * (1.0 - 1e-12);
  return std::min(model.adke.lambda_max, box_cap);
}

double AdaptiveKernel::bandwidth_factors(const Model& model, std::span<const double> rho_pilot,
                                         std::span<double> lambda) {
  const std::size_t n = rho_pilot.size();
  double sum_log = 0.0;
  for (double r : rho_pilot)
    sum_log += std::log(r);
  const double log_g = n ? sum_log / static_cast<double>(n) : 0.0;
  const double cap = lambda_cap(model);
  const auto& a = model.adke;
  for (std::size_t i = 0; i < n; ++i) {
    const double l = a.k * std::exp(-a.epsilon * (std::log(rho_pilot[i]) - log_g));
    lambda[i] = std::clamp(l, a.lambda_min, cap);
  }
  return log_g;
}

} // namespace vdw
