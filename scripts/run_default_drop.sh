#!/usr/bin/env bash
# The main job: builds vdwsph if needed, runs the paper's default drop (cases/default_drop.toml)
# to t_end = 300 and analyzes it. Extra arguments go to `vdwsph run` (e.g. --set time.t_end=50).
# Output: runs/default_drop-<date-time>/ (snapshots, diagnostics.csv, analysis.json, PNG plots).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh"
out="$root/runs/default_drop-$(date +%Y%m%d-%H%M%S)"
OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}" "$root/build/vdwsph" run "$root/cases/default_drop.toml" -o "$out" "$@"
echo "results in $out (analysis.json, profiles.png, phase_diagram.png, density_field.png)"
