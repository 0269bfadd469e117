// The periodic square [0, L)^2. Periodic images are handled here and only here: the pair loop asks
// the box for minimum-image displacements; cell binning asks it to wrap a coordinate.
//
// Design note for domain decomposition: a rank will own a sub-rectangle plus a halo of width
// max(H_i); `min_image` then becomes the identity for halo copies that already carry the shifted
// coordinates, and nothing above the pair loop changes.
#pragma once

#include <cmath>

namespace vdw {

struct PeriodicBox {
  double L = 60.0;

  double min_image(double d) const { return d - L * std::nearbyint(d / L); }
  // The same for |d| < L (both points wrapped into the box): one compare, no rounding.
  double min_image_near(double d) const {
    const double half = 0.5 * L;
    return d > half ? d - L : (d < -half ? d + L : d);
  }
  double wrap(double x) const {
    if (x >= 0.0 && x < L) // fmod(x, L) = x exactly there (also for -0); fmod is a slow libm call
      return x;
    double w = std::fmod(x, L);
    if (w < 0.0)
      w += L;
    return w >= L ? 0.0 : w; // fmod of a tiny negative number can round up to L
  }
  // Largest pair cutoff for which the minimum image is the only image inside the cutoff.
  double max_cutoff() const { return 0.5 * L; }
};

} // namespace vdw
