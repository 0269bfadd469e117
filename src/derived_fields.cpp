#include "vdwsph/derived_fields.hpp"

namespace vdw {

void DerivedFields::resize(std::size_t n) {
  for (auto *f :
       {&rho_pilot, &lambda, &h,      &H,      &rho,   &rho_long, &T,       &p_rep,
        &dvx_dx,    &dvx_dy, &dvy_dx, &dvy_dy, &dT_dx, &dT_dy,    &drho_dx, &drho_dy,
        &lap_rho,   &sxx,    &sxy,    &syy,    &kxx,   &kxy,      &kyy,     &pressure_factor_sum})
    f->assign(n, 0.0);
}

} // namespace vdw
