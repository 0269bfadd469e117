#include "vdwsph/integrators/integrator_names.hpp"

#include <stdexcept>

namespace vdw {

const IntegratorInfo &integrator_info(Integrator id) {
  for (const auto &i : kIntegrators)
    if (i.id == id)
      return i;
  throw std::invalid_argument("integrator_info: an Integrator value outside kIntegrators");
}

std::string_view integrator_name(Integrator id) { return integrator_info(id).name; }

std::optional<Integrator> find_integrator(std::string_view name) {
  for (const auto &i : kIntegrators)
    if (i.name == name)
      return i.id;
  return std::nullopt;
}

std::string integrator_names() {
  std::string s;
  for (const auto &i : kIntegrators)
    s += (s.empty() ? "" : ", ") + std::string(i.name);
  return s;
}

bool fixed_step(Integrator id, bool adaptive) {
  const StepControl c = integrator_info(id).steps;
  return c == StepControl::Fixed || (c == StepControl::FixedOrAdaptive && !adaptive);
}

} // namespace vdw
