#!/usr/bin/env bash
# Builds vdwsph and runs the default test suite (ctest label "unit"; slow verification is
# labelled "verification" and runs with: ctest --test-dir build -L verification).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh"
OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}" ctest --test-dir "$root/build" -L unit --output-on-failure -j "$(nproc)"
