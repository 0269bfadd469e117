// What a case asks of the machine, checked before a run writes anything (docs/robustness.md,
// "Limits of a run"): its step count and its memory. Both refusals are CaseErrors (exit 2) that
// name the case file, the keys, their values and what is allowed.
#pragma once

#include "vdwsph/case.hpp"

#include <cstdint>

namespace vdw {

// The most steps t_end / dt a run may take: 2^53, beyond which consecutive step indices are no
// longer distinct doubles, so that t = n dt could not address each step (and (t_end / dt) no
// longer fits the int64 step counter well before 2^63).
inline constexpr double kMaxRunSteps = 9007199254740992.0;

// Throws CaseError naming time.t_end and time.dt when t_end / dt exceeds kMaxRunSteps.
void check_step_count(const Case &c);

// The peak memory of a run of `c`, in bytes: a fit to the peak resident size of runs of 900 to
// 40,000 particles with 60 to 840 neighbours (docs/robustness.md gives the measurements), rounded
// up: 32 MiB + N (4 KiB + 24 B x pairs per particle), pairs per particle being the particles of
// the initial lattice inside the list radius (kernel.H0, or kernel.h0 without the long-range
// terms, plus the skin 0.1 h0), at most N.
struct MemoryEstimate {
  double bytes = 0.0;
  std::int64_t particles = 0;
  double pairs_per_particle = 0.0;
};
MemoryEstimate estimate_memory(const Case &c);

// 80 % of the physical memory (sysconf), or of the address-space limit (ulimit -v) when lower;
// 0 when neither is known (no limit is then applied).
double memory_limit_bytes();

// check_step_count; for fixed-step erk, time.max_steps against its steps per output interval;
// then the memory estimate against memory_limit_bytes(). Throws CaseError.
void check_run_limits(const Case &c);

} // namespace vdw
