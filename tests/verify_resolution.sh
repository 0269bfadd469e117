#!/usr/bin/env bash
# Reduced resolution study (docs/resolution_study.md): the hot drop (m = 0.5 at N = 900, T0 = 0.9,
# converging settings, pairwise conduction) at N = 2,500 and 3,600, each beside its finite-drop
# theory. Asserts that the deviations of rho_v (ring and mass count), R and the Young-Laplace sigma
# of the transmitted pressure fall from the coarser level to the finer one by more than the
# realization scatter, and reports the targets (rho_v within 5 %, sigma within 10 % by both
# routes, rho_l within 0.3 %) without failing on them: they are not all met at these sizes
# (measured: rho_v +21.8 -> +12.6 %, count +20.8 -> +12.0 %, sigma_transmitted -15.5 -> -8.8 %,
# R -5.7 -> -3.3 %, rho_l -0.09 -> +0.03 %). The Young-Laplace sigma of the EOS pressure
# (dev_sigma, +11.8 -> +20.0 %) is printed, not asserted: it carries the liquid's pressure-factor
# bias, which does not fall with dx (docs/resolution_study.md). The scatter, measured with the flux
# conduction (which lands within 0.8 points of these): four realizations at N = 2,500
# (lattice.jitter 0.01, seeds 2-4, and the study's own run) spread by 0.24 points in rho_v, 0.46
# in sigma_transmitted and 0.27 in R; a fall must exceed 1 point.
# About 20 minutes on 2 cores. Usage: verify_resolution.sh VDWSPH SOURCE_DIR OUT_DIR
set -euo pipefail
vdwsph=$1 src=$2 out=$3
rm -rf "$out"
export OMP_NUM_THREADS=1
"$vdwsph" study resolution "$src/cases/default_drop.toml" -o "$out" --levels 50,60 \
  --set fluid.mass=0.5 --set fluid.T0=0.9 --set kernel.type=wendland-c2 \
  --set time.integrator=cvode-adams --set time.rtol=1e-5 --set time.atol_position=1e-5 \
  --set time.atol_velocity=1e-5 --set time.atol_energy=1e-5 --set time.t_end=800 \
  --set output.snapshot_every=25
python3 - "$out/resolution.json" <<'PY'
import json, sys
rows = json.load(open(sys.argv[1]))["levels"]
assert len(rows) == 2, f"{len(rows)} levels analyzed, expected 2"
coarse, fine = rows
bad = []
for r in rows:
    if not (r["equilibrium"] and r["theory_drop"]):
        bad.append(f"N = {r['N']}: equilibrium {r['equilibrium']}, theory drop {r['theory_drop']}")
for k in ("dev_rho_v", "dev_rho_v_count", "dev_R", "dev_sigma_transmitted"):
    a, b = abs(coarse[k]), abs(fine[k])
    ok = a - b > 0.01
    print(("PASS  " if ok else "FAIL  ") + f"|{k}| falls from {100 * a:.2f} % to {100 * b:.2f} %")
    if not ok:
        bad.append(k)
for k, target in (("dev_rho_l", 0.003), ("dev_rho_v", 0.05), ("dev_sigma_transmitted", 0.10),
                  ("dev_sigma_virial", 0.10)):
    met = abs(fine[k]) < target
    print(("MET   " if met else "UNMET ") + f"{k} = {100 * fine[k]:+.2f} % (target {100 * target:g} %)")
print(f"INFO  dev_sigma (EOS pressure) = {100 * coarse['dev_sigma']:+.2f} -> {100 * fine['dev_sigma']:+.2f} %")
if bad:
    sys.exit("verify_resolution: " + "; ".join(bad))
PY
echo "verify_resolution: ok"
