// SphRhs forwards to its engine: one call through a pointer per member, the only cost of keeping
// the engine's types out of the installed header (measured in docs/performance.md).
#include "engine/rhs_engine.hpp"
#include "vdwsph/rhs.hpp"

#include <utility>

namespace vdw {

SphRhs::SphRhs(Model model, std::vector<double> mass)
    : engine_(std::make_unique<RhsEngine>(std::move(model), std::move(mass))) {}
SphRhs::SphRhs(SphRhs &&) noexcept = default;
SphRhs &SphRhs::operator=(SphRhs &&) noexcept = default;
SphRhs::~SphRhs() = default;

const Model &SphRhs::model() const { return engine_->model(); }
const StateLayout &SphRhs::layout() const { return engine_->layout(); }
std::span<const double> SphRhs::mass() const { return engine_->mass(); }
void SphRhs::evaluate(double t, const double *y, double *ydot) { engine_->evaluate(t, y, ydot); }
void SphRhs::update_fields(const double *y) { engine_->update_fields(y); }
void SphRhs::set_uniform_temperature(double *y, double T0) {
  engine_->set_uniform_temperature(y, T0);
}
const DerivedFields &SphRhs::fields() const { return engine_->fields(); }
const NeighborList &SphRhs::neighbors() const { return engine_->neighbors(); }
std::int64_t SphRhs::evaluations() const { return engine_->evaluations(); }
void SphRhs::set_neighbor_skin(double skin) { engine_->set_neighbor_skin(skin); }
double SphRhs::neighbor_skin() const { return engine_->neighbor_skin(); }
void SphRhs::set_rebuild_every_call(bool on) { engine_->set_rebuild_every_call(on); }
const SphRhs::ListBuilds &SphRhs::neighbor_list_builds() const {
  return engine_->neighbor_list_builds();
}
std::int64_t SphRhs::neighbor_builds() const { return engine_->neighbor_builds(); }
std::int64_t SphRhs::interacting_pairs() const { return engine_->interacting_pairs(); }

RhsEngine &engine_of(SphRhs &rhs) { return *rhs.engine_; }
const RhsEngine &engine_of(const SphRhs &rhs) { return *rhs.engine_; }

} // namespace vdw
