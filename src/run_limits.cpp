#include "vdwsph/run_limits.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <sstream>

namespace vdw {

namespace {

// The shortest text that reads back as v (the echo's TOML text carries 17 digits).
std::string shortest(double v) {
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), r.ptr);
}

std::string gigabytes(double bytes) {
  std::ostringstream s;
  s.precision(3);
  s << bytes / 1e9 << " GB";
  return s.str();
}

} // namespace

void check_step_count(const Case &c) {
  const double steps = c.time.t_end / c.time.dt;
  if (steps <= kMaxRunSteps)
    return;
  std::ostringstream m;
  m.precision(4);
  m << c.file.string() << ": key 'time.t_end' = " << shortest(c.time.t_end)
    << " with 'time.dt' = " << shortest(c.time.dt) << " asks for t_end / dt = " << steps
    << " steps; allowed: at most 2^53 = " << kMaxRunSteps
    << " steps (the largest count whose step times n dt are all distinct): lower time.t_end or "
       "raise time.dt; nothing was written";
  throw CaseError(m.str());
}

MemoryEstimate estimate_memory(const Case &c) {
  MemoryEstimate e;
  e.particles = static_cast<std::int64_t>(c.lattice.nx) * c.lattice.ny;
  const auto &m = c.model;
  const double radius = (m.needs_long_range() ? std::max(m.H0, m.h0) : m.h0) + 0.1 * m.h0;
  const double n = static_cast<double>(e.particles);
  e.pairs_per_particle = std::clamp(
      std::numbers::pi * radius * radius / (c.lattice.spacing * c.lattice.spacing), 1.0, n);
  e.bytes = 32.0 * 1024 * 1024 + n * (4096.0 + 24.0 * e.pairs_per_particle);
  return e;
}

double memory_limit_bytes() {
  double limit = 0.0;
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0)
    limit = static_cast<double>(pages) * static_cast<double>(page);
  rlimit as{};
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) {
    const double address_space = static_cast<double>(as.rlim_cur);
    limit = limit > 0.0 ? std::min(limit, address_space) : address_space;
  }
  return 0.8 * limit;
}

void check_run_limits(const Case &c) {
  check_step_count(c);
  // Fixed-step ERK's steps per output interval are known now: a time.max_steps below them would
  // stop the run at its first interval, after those steps were computed.
  if (c.time.integrator == Integrator::Erk && !c.time.adaptive) {
    const double run = std::max(1.0, std::round(c.time.t_end / c.time.dt));
    const double per_interval =
        std::max(1.0, std::round(std::min(c.output.diagnostics_every / c.time.dt, run)));
    if (per_interval > static_cast<double>(c.time.max_steps)) {
      std::ostringstream m;
      m << c.file.string() << ": key 'time.max_steps' = " << c.time.max_steps
        << ": fixed-step erk takes output.diagnostics_every / time.dt = " << per_interval
        << " steps per output interval; allowed: at least that many (raise time.max_steps or "
           "shorten output.diagnostics_every); nothing was written";
      throw CaseError(m.str());
    }
  }
  const MemoryEstimate e = estimate_memory(c);
  const double limit = memory_limit_bytes();
  if (!(limit > 0.0) || e.bytes <= limit)
    return;
  const char *range = c.model.needs_long_range() ? "kernel.H0" : "kernel.h0";
  std::ostringstream m;
  m.precision(4);
  m << c.file.string() << ": key 'lattice.nx' = " << c.lattice.nx
    << " with 'lattice.ny' = " << c.lattice.ny << " (" << e.particles << " particles), each with ~"
    << std::lround(e.pairs_per_particle) << " neighbours within '" << range
    << "' = " << shortest(c.model.needs_long_range() ? c.model.H0 : c.model.h0)
    << " at 'lattice.spacing' = " << shortest(c.lattice.spacing) << ", needs about "
    << gigabytes(e.bytes) << " of memory; allowed: at most " << gigabytes(limit)
    << " (80 % of this machine's memory or of ulimit -v): use fewer particles or a shorter "
    << range << "; nothing was written";
  throw CaseError(m.str());
}

} // namespace vdw
