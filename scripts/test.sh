#!/usr/bin/env bash
# Builds vdwsph and runs the default test suite (ctest label "unit"; slow verification is
# labelled "verification" and runs with: ctest --test-dir build -L verification), then the Python
# module's tests and examples (label "python", python/CMakeLists.txt).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh"
OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}" ctest --test-dir "$root/build" -L unit --output-on-failure -j "$(nproc)"
# --no-tests=error: a build that lost the module (pybind11 or NumPy not found) fails here rather
# than passing without them; configure with -DVDWSPH_PYTHON=OFF to leave them out on purpose.
if ! grep -q '^VDWSPH_PYTHON:BOOL=OFF' "$root/build/CMakeCache.txt"; then
  OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}" ctest --test-dir "$root/build" -L python --no-tests=error \
    --output-on-failure -j "$(nproc)"
fi
