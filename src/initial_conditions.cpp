#include "vdwsph/initial_conditions.hpp"

#include <random>

namespace vdw {

InitialState square_lattice(const Case &c) {
  const auto &lat = c.lattice;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(lat.nx) * lat.ny;
  const StateLayout layout{n, c.model.energy};
  InitialState s;
  s.mass.assign(static_cast<std::size_t>(n), c.mass);
  s.y.assign(static_cast<std::size_t>(layout.size()), 0.0);
  StateView v(s.y.data(), layout);
  std::mt19937_64 rng(lat.seed);
  std::uniform_real_distribution<double> shake(-0.5 * lat.jitter, 0.5 * lat.jitter);
  const double centre = 0.5 * c.model.box.L;
  std::ptrdiff_t k = 0;
  for (int iy = 0; iy < lat.ny; ++iy)
    for (int ix = 0; ix < lat.nx; ++ix, ++k) {
      double dx = 0.0, dy = 0.0;
      if (lat.jitter > 0.0) {
        dx = shake(rng);
        dy = shake(rng);
      }
      v.x[k] = centre + (ix - 0.5 * (lat.nx - 1) + dx) * lat.spacing;
      v.y[k] = centre + (iy - 0.5 * (lat.ny - 1) + dy) * lat.spacing;
    }
  return s;
}

} // namespace vdw
