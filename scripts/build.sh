#!/usr/bin/env bash
# Configures and builds vdwsph (Release) into build/, installing dependencies first if needed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install_deps.sh"
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release -DVDWSPH_WERROR=ON ${VDWSPH_CMAKE_ARGS:-} >/dev/null
cmake --build "$root/build" -j "$(nproc)"
