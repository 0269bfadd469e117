// What a term of each stage declares, so that the RHS engine's sweeps can fold a list of them
// (src/engine/term_list.hpp; docs/engine.md, "Adding a term"). A term of the force stage
// (ForceTerms) is a struct of
//
//   range      Range::h (the short range: h_ij, the short list) or Range::H (the long range)
//   adds       which rates it adds to: dv/dt (ax, ay) and dU/dt (du)
//   optional   true for a term that is off by default: the engine compiles it out (and its record
//              fields) unless it is on, so that it costs the paper's model nothing
//   fields     how many per-particle values it reads of a partner (and of the row itself); it
//              names them with an enum, 0 ... fields - 1
//   on(model)  whether the model has it
//   Params     its constants (a struct, empty if none), and params(model) that makes them once
//              per sweep
//   Acc<V>     its accumulator, V double or the engine's lane vector, zero when constructed
//   record(p)  its per-particle values, an std::array<V, fields>, from p.field(&DerivedFields::x)
//              (a derived field of the particle, read only), p.model and p.sqrt
//   add(acc, p, params) one pair: p.own<k>() and p.partner<k>() its field k of the row i and of the
//              partner j; p.m_j, p.dx, p.dy (x_i - x_j), p.dvx, p.dvy (v_j - v_i), p.w ((dW/dr)/r
//              of the term's range), p.g (grad_i W_ij), p.energy (the model has the energy
//              equation), p.model
//
// The rates of the terms are summed in list order, each from its accumulator's ax, ay and du.
//
// A term of the gradient stage (GradientTerms) declares range, optional, on(model), Acc<V>, Params
// and params(model) as above (an optional gradient term may read no field), and
//
//   reads      the per-particle fields it reads of the row and of the partner, from the shared
//              table GradientField: terms that read the same field share its record slot and load
//   add(acc, p, params) one pair: p.own<f>() and p.partner<f>() field f of the row and of the
//              partner, p.m_j, p.dx, p.dy, p.w and p.g as above
//   store(out, acc) its sums into the derived fields: out.put(&DerivedFields::x, value)
//
// A term of the density stage (DensityTerms) is a kernel sum over its range, always on (every
// later stage reads it). It declares range, Acc<V> and store(out, acc) as above (no flags, no
// constants), and
//
//   add(acc, p) one pair: p.m_j, and p.w = W(r_ij, s_ij) of its range (0 out of it; the self
//              term included)
//
// A term of the tensor stage (TensorTerms) is per particle, after the gradients: it declares
// on(model), Params and params(model) as above, and
//
//   evaluate(p, params) from p.field(&DerivedFields::x) (lane_count particles at a time, or one)
//              into p.put(&DerivedFields::y, value)
#pragma once

#include <cstddef>

namespace vdw {

enum class Range { h, H };

// The per-particle fields the gradient stage's terms read, one table for all of them. The record
// holds x, y and then the fields some term reads, in this order: those of the long range first, so
// that with x and y they make the first quad, the one the sweeps read for the positions.
enum class GradientField : std::size_t { vol_long, rho_long, vx, vy, rho, T, count };

// The rates a term adds to.
struct Rates {
  bool ax = false, ay = false, du = false;
};

} // namespace vdw
