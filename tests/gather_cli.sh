#!/usr/bin/env bash
# Tables made from run folders (`vdwsph study resolution`, `vdwsph sweep --report-only`,
# `--theory`, `--results`) tabulate the folders' own cases or nothing. Bad --levels and -o values,
# a level folder or point folder holding another case (copied from another study, or the study's
# --set / --mode changed since), --report-only where no level ran, and a results.csv that is not
# this sweep's are exit 2 with the value named, and write nothing. A level whose record does not
# parse, or whose last snapshot is damaged (an older one would be analyzed), is listed as not
# tabulated instead of becoming a row; a level that fails makes the study exit 1 with its
# cause; analyze --theory takes the model that ran (no Korteweg term: K = 0; no cohesion: no
# theory drop). Tiny drops (100 and 144 particles to t = 1).
# Usage: gather_cli.sh VDWSPH_BINARY
set -euo pipefail
vdwsph=$1
work=$(mktemp -d "${TMPDIR:-/tmp}/vdwsph_gather_cli.XXXXXX")
trap 'rm -rf "$work"' EXIT
cli_name=gather_cli
. "$(dirname "$0")/cli_expect.sh"
export OMP_NUM_THREADS=1
cd "$work"
# Level nx has spacing 23.4/nx and h0 62.4/nx, so nx = 10 has h0 = H0 and nx < 10 is invalid.
cat >tiny.toml <<EOF
[case]
name = "tiny"
[lattice]
nx = 10
ny = 10
spacing = 2.34
[fluid]
mass = 7.2
[kernel]
h0 = 6.24
H0 = 6.24
[time]
t_end = 1.0
[output]
snapshot_every = 0.5
splash = false
plots = false
EOF

# The folder's files and their contents, to show that a refusal changed nothing.
state() { find "$1" -type f -print0 | sort -z | xargs -0 sha256sum; }
# The study of the levels 10 and 12 (unless --levels is given).
study() {
  local levels=(--levels 10,12)
  [[ " $* " == *" --levels "* ]] && levels=()
  "$vdwsph" study resolution tiny.toml "${levels[@]}" "$@"
}

# Bad --levels and -o: exit 2 naming the value, no folder created.
expect 2 "--levels '10,10,12'" "10 appears twice" -- study -o r1 --levels 10,10,12
expect 2 "--levels '12'" "fewer than two levels" -- study -o r1 --levels 12
expect 2 "--levels '0,12'" "below 2" -- study -o r1 --levels 0,12
expect 2 "level nx = 8" "kernel.h0" -- study -o r1 --levels 8,10
touch afile
expect 2 "-o 'afile' is not a folder" -- study -o afile
expect 2 "-o 'afile/x'" -- study -o afile/x
expect 2 "--set 'case.name=x'" "case.* keys are set by the study" -- study -o r1 --set case.name=x
expect 2 "--report-only" "'r1' does not exist" -- study -o r1 --report-only
[[ ! -e r1 ]] || fail "a refused study created its -o folder"

study -o S >S.log 2>&1 || { cat S.log >&2; fail "the tiny study did not run"; }
study -o B --set fluid.T0=0.7 >B.log 2>&1 || { cat B.log >&2; fail "the T0 = 0.7 study"; }
# --mode local-h: converging's keys, h tied to the local spacing (epsilon 0.5, pilot sum over H0),
# the strict liquid-temperature criterion; a --set of one of them takes precedence.
study -o L --mode local-h --set health.pair_dwell=5 >L.log 2>&1 ||
  { cat L.log >&2; fail "the local-h study did not run"; }
for key in '"adke.epsilon" = 0.5' '"adke.pilot_h" = 6.24' '"adke.scale_long_range" = false' \
  '"equilibrium.drift_T" = 0.0005' '"lattice.jitter" = 0.01' '"health.pair_dwell" = 5' \
  '"adke.lambda_max" = 1'; do
  grep -qF "$key" L/resolution.toml || fail "local-h: resolution.toml lacks $key"
done
grep -q 'mode `local-h`' L/resolution.md || fail "local-h: resolution.md does not name its mode"
before=$(state S)
# The study's --set or --mode changed since it ran: its folders hold another case, or none.
expect 2 "holds a result of another case" -- study -o S --report-only --set fluid.T0=0.9
expect 2 "no level of --levels has a result" -- study -o S --report-only --mode paper
[[ $(state S) == "$before" ]] || fail "a refused --report-only changed the study's folder"
# A level folder copied from another study (T0 = 0.7) under this level's name.
level=$(basename "$(ls -d S/runs/*nx_12*)")
cp -r S M && rm -r "M/runs/$level" && cp -r "B/runs/$level" M/runs/
before=$(state M)
expect 2 "holds a result of another case" "$level" -- study -o M --report-only
expect 2 "holds a result of another case" -- study -o M
[[ $(state M) == "$before" ]] || fail "a refused study over a mixed folder changed it"
# The same drop under another case.name and description (copied from a sweep of another name):
# tabulated.
cp -r S N && sed -i -e "s/^name = .*/name = 'copied_from_elsewhere'/" \
  -e "s/^description = .*/description = 'another sweep'/" "N/runs/$level/case.toml"
grep -q "copied_from_elsewhere" "N/runs/$level/case.toml" || fail "the test did not rename the case"
expect 0 -- study -o N --report-only
rows=$(grep -c '^| 1[04][04] |' N/resolution.md || true)
[[ $rows -eq 2 ]] || fail "N/resolution.md has $rows rows, expected both levels"
# A record that does not parse, a damaged last snapshot: the level is listed, not tabulated.
cp -r S C && echo '{"status": "ok",' >"C/runs/$level/sweep_result.json"
expect 0 "level nx = 12: sweep_result.json does not read" -- study -o C --report-only
cp -r S D && last=$(ls "D/runs/$level"/snap_*.h5part | tail -n 1) && head -c 2000 "$last" >x &&
  mv x "$last"
expect 0 "level nx = 12: its last snapshot $(basename "$last") cannot be read" -- \
  study -o D --report-only
for d in C D; do
  grep -q "Levels not tabulated" "$d/resolution.md" || fail "$d/resolution.md lists no left-out level"
  rows=$(grep -c '^| 1[04][04] |' "$d/resolution.md" || true)
  [[ $rows -eq 1 ]] || fail "$d/resolution.md has $rows rows, expected the nx = 10 level only"
done

# A level whose run fails: exit 1 with each level's cause, the level a row marked (failed).
expect 1 "level nx = 10 failed: vdwsph: the run stopped" "time.max_steps = 1" "2 level(s) failed" \
  -- study -o FL --set time.integrator=cvode-adams --set time.max_steps=1
grep -q "| no (failed) |" FL/resolution.md || fail "FL/resolution.md does not mark the failed levels"

# The sweep's gather: a point folder of another case is refused, with and without --theory.
cat >s.toml <<EOF
[sweep]
name = "s"
template = "$work/tiny.toml"
[grid]
"fluid.T0" = [0.5, 0.7]
EOF
"$vdwsph" sweep s.toml -o W >W.log 2>&1 || { cat W.log >&2; fail "the tiny sweep did not run"; }
cp -r W X && rm -r X/T0_0.5 && cp -r X/T0_0.7 X/T0_0.5
before=$(state X)
expect 2 "point 'T0_0.5'" "holds a result of another case" -- "$vdwsph" sweep s.toml -o X --report-only
expect 2 "point 'T0_0.5'" "holds a result of another case" -- \
  "$vdwsph" sweep s.toml -o X --report-only --theory
expect 2 "point 'T0_0.5'" -- "$vdwsph" sweep s.toml -o X --report-only --results W/results.csv \
  --theory
[[ $(state X) == "$before" ]] || fail "a refused gather changed the sweep's folder"
# A results.csv that is not this sweep's table: a row of no point, a point twice, a bad status.
sed '2s/^T0_0.5/T0_9.9/' W/results.csv >unknown.csv
expect 2 "unknown.csv:2" "'T0_9.9' is not a point" -- \
  "$vdwsph" sweep s.toml --report-only --results unknown.csv -o R
{ cat W/results.csv; sed -n 2p W/results.csv; } >twice.csv
expect 2 "twice.csv:4" "appears twice" -- "$vdwsph" sweep s.toml --report-only --results twice.csv -o R
sed '2s/,ok,/,great,/' W/results.csv >status.csv
expect 2 "status.csv:2" "'status' = 'great'" -- \
  "$vdwsph" sweep s.toml --report-only --results status.csv -o R
expect 2 "-o 'afile' is not a folder" -- \
  "$vdwsph" sweep s.toml --report-only --results W/results.csv -o afile
[[ ! -e R ]] || fail "a refused --results created its -o folder"
# Another sweep's table with the same point names (another [set]): its case digests differ.
sed 's/^\[grid\]/[set]\n"fluid.mass" = 7.0\n[grid]/' s.toml >s_other.toml
expect 2 "results.csv:2" "case_sha256" "another sweep" -- \
  "$vdwsph" sweep s_other.toml --report-only --results W/results.csv -o R
[[ ! -e R ]] || fail "a refused --results created its -o folder"
# A key in both [set] and [grid] is refused, not resolved by the grid silently.
sed 's/^\[grid\]/[set]\n"fluid.T0" = 0.6\n[grid]/' s.toml >s_twice.toml
expect 2 "s_twice.toml" "fluid.T0" "also set in [set]" -- "$vdwsph" sweep s_twice.toml -o R
# --dry-run writes nothing, --report-only writes the report: not both.
expect 2 "--dry-run" "--report-only" -- "$vdwsph" sweep s.toml -o W --report-only --dry-run
# A sweep's -o is its own: a run's folder is refused, to run or to gather; so is a folder that
# holds none of the sweep's points, to gather.
"$vdwsph" run tiny.toml -o arun -q >arun.log 2>&1 || { cat arun.log >&2; fail "the tiny run"; }
before=$(state arun)
expect 2 "'arun' is a run's folder" -- "$vdwsph" sweep s.toml -o arun
expect 2 "'arun' is a run's folder" -- "$vdwsph" sweep s.toml -o arun --report-only
[[ $(state arun) == "$before" ]] || fail "a refused sweep changed a run's folder"
expect 2 "-o 'afile' is not a folder" -- "$vdwsph" sweep s.toml -o afile
expect 2 "work_precision_b.csv" -- "$vdwsph" study work-precision --reanalyze -o empty_out
mkdir empty_out
expect 2 "holds none of the folders" -- "$vdwsph" sweep s.toml -o empty_out --report-only
[[ -z $(ls -A empty_out) ]] || fail "a refused --report-only wrote into an empty folder"
# A finished point whose record is missing (the sweep killed after its child exited) is
# recorded from its run_stats.json, not continued from its finished checkpoint.
cp -r W Wr && rm Wr/T0_0.5/sweep_result.json
"$vdwsph" sweep s.toml -o Wr >Wr.log 2>&1 || { cat Wr.log >&2; fail "the sweep over a point without its record"; }
grep -q "recorded from run_stats.json" Wr.log || { cat Wr.log >&2; fail "the finished point was not recorded"; }
grep -q '"status": "ok"' Wr/T0_0.5/sweep_result.json || fail "the rebuilt record is not ok"
grep -q "^T0_0.5,0.5,ok," Wr/results.csv || { cat Wr/results.csv >&2; fail "the point's row is not ok"; }
# A point whose run is refused as input leaves only the sweep's record in its folder: the sweep
# fails it (exit 1), and a second invocation runs it again instead of calling its folder foreign.
sed 's/"fluid.T0" = \[0.5, 0.7\]/"kernel.h0" = [6.24, 0.5]/' s.toml >s_bad.toml
for i in 1 2; do
  set +e
  "$vdwsph" sweep s_bad.toml -o B >B$i.log 2>&1
  rc=$?
  set -e
  [[ $rc -eq 1 ]] || { cat B$i.log >&2; fail "sweep with a refused point, invocation $i: exit $rc, expected 1"; }
done
grep -q "refused before it wrote anything" B2.log || { cat B2.log >&2; fail "the refused point was not re-run"; }
# analyze writes into the run's folder: not while a run holds its lock.
flock arun/.vdwsph.lock sleep 30 &
locker=$!
sleep 0.5
expect 2 "arun" "lock" -- "$vdwsph" analyze arun --no-plots
kill "$locker" 2>/dev/null || true
wait "$locker" 2>/dev/null || true
rm -f arun/.vdwsph.lock
# analyze --theory compares with the model that ran: K = 0 without the Korteweg term, and no
# theory drop for a run without cohesion (the theory's drop is the cohesive model's).
for t in korteweg cohesion; do
  "$vdwsph" run tiny.toml -o "no_$t" -q --set "terms.$t=false" >"no_$t.log" 2>&1 ||
    { cat "no_$t.log" >&2; fail "the run without $t"; }
  "$vdwsph" analyze "no_$t" --theory --json --no-plots >"no_$t.json" 2>"no_$t.err" ||
    { cat "no_$t.err" >&2; fail "analyze --theory of the run without $t"; }
done
python3 - no_korteweg.json no_cohesion.json <<'PY' || fail "analyze --theory of a model without a term"
import json, sys
k = json.load(open(sys.argv[1]))["finite_drop_theory"]
c = json.load(open(sys.argv[2]))["finite_drop_theory"]
assert k["K"] == 0.0, f"terms.korteweg = false: the theory has K = {k['K']}"
assert c["drop_exists"] is False and "terms.cohesion = false" in c["note"], c
PY
echo "gather_cli: ok"
