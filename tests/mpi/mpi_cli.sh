#!/usr/bin/env bash
# `mpirun -np N vdwsph run` (docs/mpi.md):
#   1. the same case on 1, 2, 3 and 4 ranks: every snapshot (h5diff: every dataset and attribute),
#      diagnostics.csv (cmp) and the checkpoint's integrator state (h5diff /integrator) the same;
#   2. a run of 2 ranks stopped at half the horizon, continued from its checkpoint on 3 ranks:
#      its final snapshot and diagnostics.csv are those of the uninterrupted run;
#   3. a command other than run under mpirun on 2 ranks: exit status 2, nothing written.
# The case is the default drop's physics (ADKE with Eq. 24's geometric mean) on a smaller lattice.
# Usage: mpi_cli.sh VDWSPH_BINARY SOURCE_DIR MPIEXEC [MPIEXEC FLAGS...]
set -euo pipefail
vdwsph=$1
src=$2
shift 2
mpiexec=("$@")
work=$(mktemp -d "${TMPDIR:-/tmp}/vdwsph_mpi_cli.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() {
  echo "mpi_cli: FAIL: $*" >&2
  exit 1
}
export OMP_NUM_THREADS=1

sets=(--set lattice.nx=16 --set lattice.ny=16 --set box.L=36 --set lattice.jitter=0.2
  --set output.splash=false --set output.analyze=false
  --set output.snapshot_every=0.1 --set output.diagnostics_every=0.05 --set time.dt=0.005)

# 1. Rank counts.
for np in 1 2 3 4; do
  "${mpiexec[@]}" -np $np "$vdwsph" run "$src/cases/default_drop.toml" -o "$work/np$np" \
    "${sets[@]}" --set time.t_end=0.2 -q 2>"$work/np$np.log" ||
    { cat "$work/np$np.log" >&2; fail "the run on $np ranks failed"; }
done
ref_snaps=("$work/np1"/snap_*.h5part)
[[ ${#ref_snaps[@]} -eq 3 ]] || fail "expected 3 snapshots, found ${#ref_snaps[@]}"
for np in 2 3 4; do
  for snap in "${ref_snaps[@]}"; do
    name=$(basename "$snap")
    h5diff "$snap" "$work/np$np/$name" || fail "$name differs between 1 and $np ranks"
  done
  cmp "$work/np1/diagnostics.csv" "$work/np$np/diagnostics.csv" ||
    fail "diagnostics.csv differs between 1 and $np ranks"
  h5diff "$work/np1/checkpoint.h5" "$work/np$np/checkpoint.h5" /integrator /integrator ||
    fail "the checkpoint's integrator state differs between 1 and $np ranks"
done

# 2. A checkpoint of 2 ranks continued on 3.
"${mpiexec[@]}" -np 2 "$vdwsph" run "$src/cases/default_drop.toml" -o "$work/half" "${sets[@]}" \
  --set time.t_end=0.1 -q 2>"$work/half.log" || { cat "$work/half.log" >&2; fail "half run"; }
"${mpiexec[@]}" -np 3 "$vdwsph" run --restart "$work/half/checkpoint.h5" --set time.t_end=0.2 \
  -q 2>"$work/rest.log" || { cat "$work/rest.log" >&2; fail "the restart on 3 ranks failed"; }
last=$(basename "${ref_snaps[-1]}")
h5diff "$work/np1/$last" "$work/half/$last" || fail "$last of the 2 -> 3 rank restart differs"
cmp "$work/np1/diagnostics.csv" "$work/half/diagnostics.csv" ||
  fail "diagnostics.csv of the 2 -> 3 rank restart differs"

# 3. The refused command.
set +e
"${mpiexec[@]}" -np 2 "$vdwsph" study convergence -o "$work/refused" >/dev/null 2>"$work/refused.log"
code=$?
set -e
[[ $code -eq 2 ]] || { cat "$work/refused.log" >&2; fail "exit status $code, expected 2"; }
grep -q "only \`vdwsph run\`" "$work/refused.log" || fail "the message does not say what runs"
[[ ! -e $work/refused ]] || fail "the refused command created its folder"
echo "mpi_cli: ok"
