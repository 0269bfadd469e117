// The ODE state: one contiguous buffer y = [x | y | vx | vy | (u)], N entries per block.
// The internal-energy block exists only when the scene evolves the energy equation (Eq. 12).
// Views are Eigen maps over the caller's buffer (a SUNDIALS N_Vector's data): no copies.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <type_traits>

namespace vdw {

struct StateLayout {
  std::ptrdiff_t n = 0;
  bool energy = true;

  std::ptrdiff_t blocks() const { return energy ? 5 : 4; }
  std::ptrdiff_t size() const { return blocks() * n; }
  std::ptrdiff_t offset_x() const { return 0; }
  std::ptrdiff_t offset_y() const { return n; }
  std::ptrdiff_t offset_vx() const { return 2 * n; }
  std::ptrdiff_t offset_vy() const { return 3 * n; }
  std::ptrdiff_t offset_u() const { return 4 * n; }
};

template <class Scalar> struct StateViewT {
  using Vector = Eigen::Matrix<std::remove_const_t<Scalar>, Eigen::Dynamic, 1>;
  using Map = Eigen::Map<std::conditional_t<std::is_const_v<Scalar>, const Vector, Vector>>;
  Map x, y, vx, vy, u; // u has size 0 for an isothermal scene

  StateViewT(Scalar *data, const StateLayout &s)
      : x(data + s.offset_x(), s.n), y(data + s.offset_y(), s.n), vx(data + s.offset_vx(), s.n),
        vy(data + s.offset_vy(), s.n), u(data + (s.energy ? s.offset_u() : 0), s.energy ? s.n : 0) {
  }
};

using StateView = StateViewT<double>;
using ConstStateView = StateViewT<const double>;

} // namespace vdw
