#!/usr/bin/env bash
# Reduced resolution study (docs/resolution_study.md): the hot drop (m = 0.5 at N = 900, T0 = 0.9,
# converging settings, pairwise conduction) at N = 2,500 and 3,600, each beside its finite-drop
# theory. Asserts that the deviations of rho_v (ring and mass count), R and the Young-Laplace sigma
# of the transmitted pressure fall from the coarser level to the finer one by more than the
# realization scatter, and requires at N = 3,600 the targets it met when measured (rho_l within
# 0.3 %, sigma within 10 % by both routes: +0.03, -8.77 and +1.99 %; the closest, sigma
# transmitted, 1.23 points inside, 2.7 times its scatter); the vapor's are printed without failing, these sizes do not reach them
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
python3 "$src/tests/check_resolution.py" "$out/resolution.json" verify_resolution \
  dev_rho_v:0.01 dev_rho_v_count:0.01 dev_R:0.01 dev_sigma_transmitted:0.01 \
  target:dev_rho_l target:dev_sigma_transmitted target:dev_sigma_virial
echo "verify_resolution: ok"
