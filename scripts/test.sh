#!/usr/bin/env bash
# Builds vdwsph and runs the default test suite (ctest label "unit"; slow verification is
# labelled "verification" and runs with: ctest --test-dir build -L verification), then the Python
# module's tests and examples (label "python", python/CMakeLists.txt), and (unless VDWSPH_TEST_MPI=0)
# the MPI build (build-mpi/, -DVDWSPH_MPI=ON) and its tests (label "mpi", docs/mpi.md).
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
if [[ ${VDWSPH_TEST_MPI:-1} == 1 ]]; then
  cmake -S "$root" -B "$root/build-mpi" -DCMAKE_BUILD_TYPE=Release -DVDWSPH_WERROR=ON -DVDWSPH_MPI=ON \
    -DVDWSPH_PYTHON=OFF -DVDWSPH_BUILD_BENCH=OFF ${VDWSPH_CMAKE_ARGS:-} >/dev/null
  cmake --build "$root/build-mpi" -j "$(nproc)" --target vdwsph mpi_rhs mpi_integrators
  OMP_NUM_THREADS=1 ctest --test-dir "$root/build-mpi" -L mpi --output-on-failure
fi
