// What a time integrator advances: y' = f(t, y) over a state of layout(). SphRhs is one (the whole
// scene); a rank's share of a decomposed scene is another (src/mpi/, -DVDWSPH_MPI=ON), whose state
// holds only the particles that rank owns.
#pragma once

#include "vdwsph/state.hpp"

namespace vdw {

class OdeRhs {
public:
  virtual ~OdeRhs() = default;
  virtual const StateLayout &layout() const = 0;
  // ydot = f(t, y); both buffers have layout().size() entries.
  virtual void evaluate(double t, const double *y, double *ydot) = 0;
};

} // namespace vdw
