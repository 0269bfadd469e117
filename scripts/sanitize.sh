#!/usr/bin/env bash
# Builds the library, the driver and the unit tests with AddressSanitizer + UndefinedBehavior-
# Sanitizer (CMake option VDWSPH_SANITIZE) into build-asan/ and runs `ctest -L unit` there.
# Any sanitizer report aborts the test that hit it (halt_on_error, -fno-sanitize-recover), so a
# clean run means no finding. Extra arguments go to ctest (e.g. -R test_case).
# Environment: VDWSPH_ASAN_BUILD (build folder, default build-asan), OMP_NUM_THREADS (default 1).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VDWSPH_ASAN_BUILD:-$root/build-asan}"
"$root/scripts/install_deps.sh"

# -O1: keeps the SPH tests fast enough under ASan (~2-3x slowdown) while frames stay readable.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DVDWSPH_SANITIZE=ON ${VDWSPH_CMAKE_ARGS:-} >/dev/null
cmake --build "$build" -j "$(nproc)"

# detect_leaks: LeakSanitizer works in this container (ptrace allowed); set
# ASAN_OPTIONS=detect_leaks=0 from outside where it does not. One OpenMP thread: libgomp's pool
# threads are kept alive to exit and are not leaks, and races are ThreadSanitizer's job.
export ASAN_OPTIONS="${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}"
ctest --test-dir "$build" -L unit --output-on-failure -j "$(nproc)" "$@"
