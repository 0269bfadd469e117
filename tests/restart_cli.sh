#!/usr/bin/env bash
# The command-line restart (docs/robustness.md, "Checkpoints and restart"):
#   1. `vdwsph run` in the background, SIGINT once it has written its second snapshot (so that the
#      signal lands mid-run whatever the machine's speed): exit status 130, checkpoint.h5, and the
#      message that names it;
#   2. `vdwsph run --restart` to a later horizon: exit status 0;
#   3. an uninterrupted run to that horizon: its final snapshot is identical (h5diff: every dataset
#      and attribute) and so is diagnostics.csv (cmp), Verlet-PC being bitwise;
#   4. input errors exit 2: CASE together with --restart, a forbidden override, a missing checkpoint;
#   5. SIGUSR1 (a scheduler's warning, what `vdwsph sweep` forwards) stops the run as SIGTERM does,
#      exit status 143 and a checkpoint, also right after a SIGTERM: the signal a process group
#      gets and the sweep's forward of it must not kill a run that is writing its checkpoint.
# Usage: restart_cli.sh VDWSPH_BINARY SOURCE_DIR
set -euo pipefail
vdwsph=$1
src=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/vdwsph_restart_cli.XXXXXX")
pid=
cleanup() {
  if [[ -n $pid ]] && kill -0 "$pid" 2>/dev/null; then kill -KILL "$pid"; fi
  rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "restart_cli: FAIL: $*" >&2
  exit 1
}

sets=(--set lattice.nx=10 --set lattice.ny=10 --set box.L=24 --set lattice.jitter=0.2
  --set output.splash=false --set output.analyze=false --set output.snapshot_every=0.5
  --set output.diagnostics_every=0.1 --set time.t_end=200)
export OMP_NUM_THREADS=1

# Runs the drop into folder $1 in the background, sends the signals $2 (space separated) once its
# second snapshot exists, and sets rc to its exit status.
run_and_signal() {
  local d=$1
  "$vdwsph" run "$src/cases/default_drop.toml" -o "$d" "${sets[@]}" 2>"$d.log" &
  pid=$!
  for _ in $(seq 1 1200); do
    [[ -e $d/snap_000001.h5part ]] && break
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  [[ -e $d/snap_000001.h5part ]] || fail "no second snapshot after 120 s ($2)"
  for sig in $2; do kill -"$sig" "$pid"; done
  set +e
  wait "$pid"
  rc=$?
  set -e
  pid=
}

# 1. Interrupted run.
run_and_signal "$work/a" INT
[[ $rc -eq 130 ]] || { cat "$work/a.log" >&2; fail "exit status $rc after SIGINT, expected 130"; }
[[ -f $work/a/checkpoint.h5 ]] || fail "no checkpoint.h5 after SIGINT"
grep -q "continue with: vdwsph run --restart $work/a/checkpoint.h5" "$work/a.log" ||
  { cat "$work/a.log" >&2; fail "the message does not name the checkpoint"; }
grep -q '"interrupted": true' "$work/a/run_stats.json" || fail "run_stats.json lacks interrupted"
t_stop=$(sed -n 's/.*interrupted at t = \([0-9.e+-]*\);.*/\1/p' "$work/a.log")
[[ -n $t_stop ]] || fail "no 'interrupted at t = ...' in the message"
# A horizon on the snapshot cadence, at least one snapshot interval after the stop.
t_end=$(awk -v t="$t_stop" 'BEGIN { printf "%.1f", (int(t / 0.5) + 2) * 0.5 }')
echo "restart_cli: stopped at t = $t_stop; continuing to t = $t_end"

# 5. (run here, beside the first) SIGUSR1 alone, and SIGTERM followed at once by SIGUSR1, each
# sent once the run has written its second snapshot.
for signals in "USR1" "TERM USR1 USR1"; do
  d=$work/sig_${signals// /_}
  run_and_signal "$d" "$signals"
  [[ $rc -eq 143 ]] || { cat "$d.log" >&2; fail "exit status $rc after $signals, expected 143"; }
  [[ -f $d/checkpoint.h5 ]] || fail "no checkpoint.h5 after $signals"
  grep -q "interrupted at t = " "$d.log" || { cat "$d.log" >&2; fail "no interrupt message after $signals"; }
done

# 2. Continued run.
"$vdwsph" run --restart "$work/a/checkpoint.h5" --set "time.t_end=$t_end" -q 2>"$work/b.log" ||
  { cat "$work/b.log" >&2; fail "the restart failed"; }

# 3. Uninterrupted run to the same horizon.
"$vdwsph" run "$src/cases/default_drop.toml" -o "$work/ref" "${sets[@]}" --set "time.t_end=$t_end" \
  -q 2>"$work/ref.log" || { cat "$work/ref.log" >&2; fail "the reference run failed"; }
ref_snaps=("$work/ref"/snap_*.h5part) # globs sort by name: the zero-padded index
a_snaps=("$work/a"/snap_*.h5part)
last=$(basename "${ref_snaps[-1]}")
[[ -f $work/a/$last ]] || fail "the continued run has no $last"
h5diff "$work/a/$last" "$work/ref/$last" || fail "$last differs from the uninterrupted run's"
cmp "$work/a/diagnostics.csv" "$work/ref/diagnostics.csv" || fail "diagnostics.csv differs"
[[ ${#a_snaps[@]} -eq ${#ref_snaps[@]} ]] || fail "the snapshot count differs"

# 4. Input errors: exit status 2, nothing written.
expect2() {
  set +e
  "$@" >/dev/null 2>"$work/err.log"
  local code=$?
  set -e
  [[ $code -eq 2 ]] || { cat "$work/err.log" >&2; fail "exit status $code, expected 2: $*"; }
}
expect2 "$vdwsph" run "$src/cases/default_drop.toml" --restart "$work/a/checkpoint.h5"
expect2 "$vdwsph" run --restart "$work/a/checkpoint.h5" --set time.dt=0.001 --set time.t_end=99
expect2 "$vdwsph" run --restart "$work/a/checkpoint.h5" # t_end already reached
expect2 "$vdwsph" run --restart "$work/none/checkpoint.h5" --set time.t_end=99
echo "restart_cli: ok"
