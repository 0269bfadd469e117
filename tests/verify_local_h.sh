#!/usr/bin/env bash
# Reduced resolution study of the local-h settings (docs/resolution_study.md, "The local-h drop
# refined to the strict criterion"): the m = 0.5 drop (at N = 900) hot (T0 = 1.1) and cold
# (T0 = 0.3), each at N = 1,600 and 2,500 with `study resolution --mode local-h` to the strict
# criterion (drift_T 5e-4), beside its finite-drop theory: the N = 1,600 and 2,500 columns of that
# section's tables, to the digit. Asserts that the deviations fall from the coarser level to the
# finer one by more than twice the realization scatter, and that the finer level meets the
# targets it reached when measured: sigma_virial hot (-1.55 %), rho_l, sigma_transmitted and
# sigma_virial cold (+0.01, -4.79, +0.08 %), each more than twice its scatter inside. The others
# are printed as UNMET without failing (these sizes do not reach them: rho_v ring
# +29.3 -> +15.9 % hot, +51.2 -> +34.2 % cold; hot rho_l -0.40 %, sigma_transmitted -18.9 %).
# The scatter: three realizations of N = 1,600 (lattice.jitter 0.01, seeds 2-4) spread, hot, by
# 0.21 points in rho_v ring, 0.79 in the mass count, 0.11 in R and 0.73 in sigma_transmitted; cold
# by 1.81, 2.20 and 0.33 (sigma_transmitted 0.50). The margins are twice the larger spread,
# rounded up: rho_v 4 points, count 5, R 0.7, sigma_transmitted 1.5 (measured falls: hot 13.3,
# 12.5, 3.9 and 5.7; cold 17.0, 15.4 and 1.1). The cold sigma_transmitted is within 5 % at every
# level and does not fall at these sizes (-4.34 -> -4.79 %, within the scatter): not asserted.
# 46 minutes on the 2-core box beside other jobs (the cold drop, 618 s and 2,165 s, is the
# critical path). Usage: verify_local_h.sh VDWSPH SOURCE_DIR OUT_DIR
set -euo pipefail
vdwsph=$1 src=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
export OMP_NUM_THREADS=1
study() { # T0 DIR
  "$vdwsph" study resolution "$src/cases/default_drop.toml" -o "$2" --mode local-h --levels 40,50 \
    --set fluid.mass=0.5 --set fluid.T0="$1" --set kernel.type=wendland-c2 \
    --set time.integrator=cvode-adams --set time.rtol=1e-5 --set time.atol_position=1e-5 \
    --set time.atol_velocity=1e-5 --set time.atol_energy=1e-5 --set time.t_end=1200 \
    --set output.snapshot_every=25 --set lattice.seed=2 >"$2.log" 2>&1
}
# The two drops run side by side, one core each.
study 1.1 "$out/hot" &
hot=$!
if ! study 0.3 "$out/cold"; then
  cat "$out/cold.log"
  pkill -TERM -P "$hot" || true # the hot study's vdwsph checkpoints and stops
  exit 1
fi
wait "$hot" || { cat "$out/hot.log"; exit 1; }
check="$src/tests/check_resolution.py"
status=0
python3 "$check" "$out/hot/resolution.json" "local-h hot" dev_rho_v:0.04 dev_rho_v_count:0.05 \
  dev_R:0.007 dev_sigma_transmitted:0.015 target:dev_sigma_virial || status=1
python3 "$check" "$out/cold/resolution.json" "local-h cold" dev_rho_v:0.04 dev_rho_v_count:0.05 \
  dev_R:0.007 target:dev_rho_l target:dev_sigma_transmitted target:dev_sigma_virial || status=1
[ "$status" = 0 ] && echo "verify_local_h: ok"
exit "$status"
