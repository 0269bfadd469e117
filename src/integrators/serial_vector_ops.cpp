#include "vdwsph/integrators/serial_vector_ops.hpp"

#include "vdwsph/parallel.hpp"

#include <cmath>
#include <cstddef>
#include <span>

namespace vdw {
namespace {

// Aliasing between arguments is allowed by the N_Vector API (z may be x or y), so the spans are
// not restrict-qualified; the compiler checks the overlap once per loop.
std::span<double> elements(N_Vector v) {
  return {NV_DATA_S(v), static_cast<std::size_t>(NV_LENGTH_S(v))};
}

double root_or_zero(double s) { return s <= 0.0 ? 0.0 : std::sqrt(s); }

// Elementwise loops over long vectors are split among the OpenMP threads. Each element is the
// same expression whichever thread computes it, so the results do not depend on the thread
// count. Below parallel_length a region's fork and join (3-4 µs with 2 threads on the
// development box) would cost more than the loop it splits.
constexpr std::size_t parallel_length = std::size_t{1} << 15;

template <class F> void each_element(std::size_t n, F &&f) {
  if (n >= parallel_length) {
    parallel_for(static_cast<std::ptrdiff_t>(n),
                 [&](std::ptrdiff_t i) { f(static_cast<std::size_t>(i)); });
    return;
  }
  for (std::size_t i = 0; i < n; ++i)
    f(i);
}

void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const auto xs = elements(x), ys = elements(y), zs = elements(z);
  const std::size_t n = zs.size();
  // SUNDIALS' own branches for a or b = +-1 compute a x + b y up to IEEE identities that hold
  // bit for bit (1 x = x, y - x = y + (-x), commutativity), so only a = b and a = -b with
  // |a| != 1 need their own loops; with |a| = 1 they would differ in the sign of exact zeros.
  const bool unit = a == 1.0 || a == -1.0;
  if (a == b && !unit)
    each_element(n, [&](std::size_t i) { zs[i] = a * (xs[i] + ys[i]); });
  else if (a == -b && !unit)
    each_element(n, [&](std::size_t i) { zs[i] = a * (xs[i] - ys[i]); });
  else
    each_element(n, [&](std::size_t i) { zs[i] = a * xs[i] + b * ys[i]; });
}

void set_const(double c, N_Vector z) {
  const auto zs = elements(z);
  each_element(zs.size(), [&](std::size_t i) { zs[i] = c; });
}

void prod(N_Vector x, N_Vector y, N_Vector z) {
  const auto xs = elements(x), ys = elements(y), zs = elements(z);
  each_element(zs.size(), [&](std::size_t i) { zs[i] = xs[i] * ys[i]; });
}

void divide(N_Vector x, N_Vector y, N_Vector z) {
  const auto xs = elements(x), ys = elements(y), zs = elements(z);
  each_element(zs.size(), [&](std::size_t i) { zs[i] = xs[i] / ys[i]; });
}

void scale(double c, N_Vector x, N_Vector z) {
  const auto xs = elements(x), zs = elements(z);
  each_element(zs.size(), [&](std::size_t i) { zs[i] = c * xs[i]; });
}

void absolute(N_Vector x, N_Vector z) {
  const auto xs = elements(x), zs = elements(z);
  each_element(zs.size(), [&](std::size_t i) { zs[i] = std::fabs(xs[i]); });
}

void reciprocal(N_Vector x, N_Vector z) {
  const auto xs = elements(x), zs = elements(z);
  each_element(zs.size(), [&](std::size_t i) { zs[i] = 1.0 / xs[i]; });
}

void add_const(N_Vector x, double b, N_Vector z) {
  const auto xs = elements(x), zs = elements(z);
  each_element(zs.size(), [&](std::size_t i) { zs[i] = xs[i] + b; });
}

double dot(N_Vector x, N_Vector y) {
  const auto xs = elements(x), ys = elements(y);
  double sum = 0.0;
  for (std::size_t i = 0; i < xs.size(); ++i)
    sum += xs[i] * ys[i];
  return sum;
}

double max_norm(N_Vector x) {
  double m = 0.0;
  for (const double e : elements(x))
    m = std::fabs(e) > m ? std::fabs(e) : m;
  return m;
}

double min_element(N_Vector x) {
  const auto xs = elements(x);
  if (xs.empty())
    return 0.0;
  double m = xs[0];
  for (const double e : xs)
    m = e < m ? e : m;
  return m;
}

double l1_norm(N_Vector x) {
  double sum = 0.0;
  for (const double e : elements(x))
    sum += std::fabs(e);
  return sum;
}

double weighted_square_sum(N_Vector x, N_Vector w) {
  const auto xs = elements(x), ws = elements(w);
  double sum = 0.0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double p = xs[i] * ws[i];
    sum += p * p;
  }
  return sum;
}

double wrms_norm(N_Vector x, N_Vector w) {
  return root_or_zero(weighted_square_sum(x, w) / static_cast<double>(NV_LENGTH_S(x)));
}

double wl2_norm(N_Vector x, N_Vector w) { return root_or_zero(weighted_square_sum(x, w)); }

} // namespace

void use_compiled_serial_ops(N_Vector v) {
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linear_sum;
  ops->nvconst = set_const;
  ops->nvprod = prod;
  ops->nvdiv = divide;
  ops->nvscale = scale;
  ops->nvabs = absolute;
  ops->nvinv = reciprocal;
  ops->nvaddconst = add_const;
  ops->nvdotprod = dot;
  ops->nvmaxnorm = max_norm;
  ops->nvwrmsnorm = wrms_norm;
  ops->nvmin = min_element;
  ops->nvwl2norm = wl2_norm;
  ops->nvl1norm = l1_norm;
  ops->nvdotprodlocal = dot;
  ops->nvmaxnormlocal = max_norm;
  ops->nvminlocal = min_element;
  ops->nvl1normlocal = l1_norm;
  ops->nvwsqrsumlocal = weighted_square_sum;
}

} // namespace vdw
