#!/usr/bin/env bash
# Cluster sweeps (issue 29): `vdwsph sweep FILE --list`, `--point K|NAME`, `--shard I/N` and the
# `--report-only` gather. A tiny sweep (5 points of 100 particles to t = 1) run three ways -- one
# local sweep, point by point, and in two shards -- gives the same results.csv once gathered:
# identical text except the column wall_seconds (each run's own wall time). Then the rules a
# point shares with the sweep (skip, continue after SIGTERM, refuse another case), the gather of a partial sweep (its
# missing points listed), bad --point/--shard values and SLURM_CPUS_PER_TASK (exit 2, nothing
# written), the job count from the CPU affinity (`taskset -c 0`: one run at a time), and every
# sweep file the repository ships: each of its points' cases loads (--dry-run validates them).
# Usage: sweep_cli.sh VDWSPH_BINARY SOURCE_DIR
set -euo pipefail
vdwsph=$1
src=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/vdwsph_sweep_cli.XXXXXX")
trap 'rm -rf "$work"' EXIT
cli_name=sweep_cli
. "$(dirname "$0")/cli_expect.sh"
export OMP_NUM_THREADS=1
unset SLURM_CPUS_PER_TASK
cd "$work"
cat >s.toml <<EOF
[sweep]
name = "tiny"
template = "$src/cases/default_drop.toml"
[set]
"lattice.nx" = 10
"lattice.ny" = 10
"box.L" = 24.0
"time.t_end" = 1.0
"output.splash" = false
"output.plots" = false
[grid]
"fluid.T0" = [0.5, 0.7]
"fluid.mass" = [0.5, 0.8]
[[runs]]
"korteweg.K" = 1.0
"fluid.T0" = 0.5
"fluid.mass" = 0.8
EOF

# The last command's figures all rendered (no drop here checks equilibrium: the figures of
# drops in equilibrium have no points, and gnuplot refuses an empty plot clause).
figures_rendered() {
  if grep -qF "gnuplot failed" "$work/out.log"; then
    cat "$work/out.log" >&2
    fail "a figure did not render"
  fi
}
# Every file under $1 with its checksum (a folder's state, to compare before and after).
state() { (cd "$1" && find . -type f -print0 | sort -z | xargs -0 -r md5sum); }
# results.csv without the column wall_seconds, the one field that differs between two runs.
table() {
  python3 - "$1" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
i = rows[0].index("wall_seconds")
for r in rows:
    print(",".join(r[:i] + r[i + 1:]))
PY
}

# --list: the grid in the file's order (keys sorted, the last fastest), then [[runs]].
"$vdwsph" sweep s.toml --list >list.txt
printf '0\tT0_0.5-mass_0.5\n1\tT0_0.5-mass_0.8\n2\tT0_0.7-mass_0.5\n3\tT0_0.7-mass_0.8\n4\tT0_0.5-mass_0.8-K_1\n' |
  diff - list.txt || fail "--list"
"$vdwsph" sweep s.toml --list --json >list.json
python3 - list.json <<'PY' || fail "--list --json"
import json, sys
j = json.load(open(sys.argv[1]))
assert [p["index"] for p in j["points"]] == list(range(5)), j
assert j["points"][4]["parameters"] == {"korteweg.K": "1", "fluid.T0": "0.5", "fluid.mass": "0.8"}
PY
[[ ! -e runs ]] || fail "--list wrote runs/"

# 1. One local sweep.
expect 0 "5 ran" -- "$vdwsph" sweep s.toml -o A -j 2

# 2. Point by point, by index and by name, in another order: no sweep-level file.
expect 0 "1 of 5 points selected" "1 ran" -- "$vdwsph" sweep s.toml -o B --point 3
expect 0 "1 ran" -- "$vdwsph" sweep s.toml -o B --point T0_0.5-mass_0.5
expect 0 "1 ran" -- "$vdwsph" sweep s.toml -o B --point 4
for f in results.csv results.json report.md report.json; do
  [[ ! -e B/$f ]] || fail "--point wrote B/$f"
done
# Each point's description names the point, not the template's drop.
grep -q "^description = \"point 'T0_0.5-mass_0.5' of sweep 'tiny'\"" B/T0_0.5-mass_0.5/case.toml ||
  fail "point 0's case.description does not name the point"
# A point with its result is skipped, its folder untouched; also when its case.name and
# case.description differ (a folder of the same drop from a sweep of another name).
sed -i -e "s/^name = .*/name = 'elsewhere'/" -e "s/^description = .*/description = 'other'/" \
  B/T0_0.5-mass_0.5/case.toml
before=$(state B)
expect 0 "skip (result exists (ok))" "0 ran, 1 skipped" -- "$vdwsph" sweep s.toml -o B --point 0
[[ $(state B) == "$before" ]] || fail "a skipped --point changed B"
# The gather of 3 of 5 points: every point a row, the two absent ones listed as missing.
expect 0 "2 of 5 points missing (no folder): T0_0.5-mass_0.8 T0_0.7-mass_0.5" -- \
  "$vdwsph" sweep s.toml -o B --report-only
python3 - B <<'PY' || fail "the partial gather"
import csv, json, sys
rows = {r["name"]: r["status"] for r in csv.DictReader(open(sys.argv[1] + "/results.csv"))}
assert rows == {"T0_0.5-mass_0.5": "ok", "T0_0.5-mass_0.8": "missing", "T0_0.7-mass_0.5": "missing",
                "T0_0.7-mass_0.8": "ok", "T0_0.5-mass_0.8-K_1": "ok"}, rows
rep = json.load(open(sys.argv[1] + "/report.json"))
assert rep["missing"] == ["T0_0.5-mass_0.8", "T0_0.7-mass_0.5"], rep["missing"]
PY
figures_rendered
grep -qF "Points without a result (2 of 5)" B/report.md || fail "report.md lacks the missing points"
expect 0 "1 ran" -- "$vdwsph" sweep s.toml -o B --point 1
expect 0 "1 ran" -- "$vdwsph" sweep s.toml -o B --point 2
expect 0 "" -- "$vdwsph" sweep s.toml -o B --report-only
# Every drop beside its finite-drop theory: one row per point, none counted towards the targets
# (no drop of t = 1 is in equilibrium), so no temperature sequence is fitted.
expect 0 "5 of 5 points analyzed" "Per-drop targets met: 0 of 0" -- \
  "$vdwsph" sweep s.toml -o B --report-only --theory
python3 - B/coexistence.json <<'PY' || fail "coexistence.json"
import json, sys
c = json.load(open(sys.argv[1]))
assert sorted(d["point"] for d in c["drops"]) == sorted(
    ["T0_0.5-mass_0.5", "T0_0.7-mass_0.5", "T0_0.5-mass_0.8", "T0_0.7-mass_0.8",
     "T0_0.5-mass_0.8-K_1"]), c["drops"]
assert all(not d["equilibrium"] for d in c["drops"]) and c["sequences"] == [], c
PY

# 3. Two shards: 0/2 takes the points 0, 2, 4 and 1/2 the points 1, 3.
expect 0 "3 of 5 points selected" "3 ran" -- "$vdwsph" sweep s.toml -o C --shard 0/2
[[ -d C/T0_0.5-mass_0.5 && -d C/T0_0.7-mass_0.5 && -d C/T0_0.5-mass_0.8-K_1 &&
  ! -e C/T0_0.5-mass_0.8 && ! -e C/T0_0.7-mass_0.8 && ! -e C/results.csv ]] ||
  fail "shard 0/2 wrote $(ls C)"
expect 0 "2 of 5 points selected" "2 ran" -- "$vdwsph" sweep s.toml -o C --shard 1/2
[[ ! -e C/results.csv ]] || fail "a shard wrote results.csv"
expect 0 "fig6 left out: no drop reached equilibrium" -- "$vdwsph" sweep s.toml -o C --report-only
figures_rendered

# The three tables: every point ran (so the comparison is of values), and they are the same.
python3 - A/results.csv <<'PY' || fail "the local sweep's table"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 5 and all(r["status"] == "ok" and r["T_liquid"] and r["R"] for r in rows), rows
PY
table A/results.csv >A.txt
table B/results.csv >B.txt
table C/results.csv >C.txt
diff A.txt B.txt || fail "point-by-point results.csv differs from the local sweep's"
diff A.txt C.txt || fail "sharded results.csv differs from the local sweep's"
# --list does not depend on what has run.
"$vdwsph" sweep s.toml --list | diff - list.txt || fail "--list changed after the runs"

# 4. A point whose folder holds another case is refused, as by the sweep; nothing changes.
sed -i 's/^t_end = .*/t_end = 2.0/' B/T0_0.7-mass_0.8/case.toml
grep -q '^t_end = 2.0' B/T0_0.7-mass_0.8/case.toml || fail "the case.toml edit did not apply"
before=$(state B)
expect 2 "sweep point 'T0_0.7-mass_0.8'" "differs" "--force" -- \
  "$vdwsph" sweep s.toml -o B --point 3
[[ $(state B) == "$before" ]] || fail "a refused --point changed B"

# 5. A point interrupted (SIGTERM, as SLURM sends before the time limit) is continued from its
# checkpoint by the next --point and ends as the uninterrupted run: the same final snapshot
# (h5diff: every dataset and attribute) and diagnostics.csv.
sed 's/"time.t_end" = 1.0/"time.t_end" = 40.0/; s/^"fluid.mass" = \[.*/"fluid.mass" = [0.8]/' s.toml |
  sed '/^\[\[runs\]\]/,$d' >long.toml
expect 0 "1 ran" -- "$vdwsph" sweep long.toml -o ref --point 1
pt=T0_0.7-mass_0.8
"$vdwsph" sweep long.toml -o int --point $pt >int.log 2>&1 &
sweep_pid=$!
for _ in $(seq 1 600); do
  [[ -e int/$pt/snap_000000.h5part ]] && break
  sleep 0.05
done
sleep 0.2
kill -TERM $sweep_pid
set +e
wait $sweep_pid
code=$?
set -e
[[ $code -eq 143 ]] || { cat int.log >&2; fail "the interrupted --point exited $code, not 143"; }
grep -q '"status": "interrupted"' int/$pt/sweep_result.json || fail "no interrupted record"
expect 0 "restart (continued from its checkpoint)" "1 ran" -- \
  "$vdwsph" sweep long.toml -o int --point 1
last=$(cd ref/$pt && ls snap_*.h5part | tail -1)
h5diff ref/$pt/$last int/$pt/$last || fail "the continued point's $last differs"
cmp ref/$pt/diagnostics.csv int/$pt/diagnostics.csv || fail "the continued diagnostics.csv differs"

# 6. A finished point whose sweep now asks for a later t_end and another equilibrium key is
# extended from its checkpoint, not rerun: it ends at the new t_end with the earlier rows kept,
# its case.toml and record are the continued run's, and the gather takes it. An earlier t_end
# than the folder's run is another case (refused, nothing changed).
sed 's/"time.t_end" = 40.0/"time.t_end" = 41.0\n"equilibrium.window" = 20.0/' long.toml >longer.toml
grep -q '"equilibrium.window" = 20.0' longer.toml || fail "the longer.toml edit did not apply"
rows_before=$(wc -l <ref/$pt/diagnostics.csv)
expect 0 "restart (continued from its checkpoint with equilibrium.window=20.0 time.t_end=41.0)" \
  "1 ran" -- "$vdwsph" sweep longer.toml -o ref --point 1
python3 - ref/$pt "$rows_before" <<'PY' || fail "the extended point"
import csv, json, sys
d, before = sys.argv[1], int(sys.argv[2])
rows = list(csv.DictReader(open(d + "/diagnostics.csv")))
assert float(rows[-1]["t"]) == 41.0 and len(rows) + 1 > before, (rows[-1]["t"], len(rows), before)
rec = json.load(open(d + "/sweep_result.json"))
assert rec["status"] == "ok" and rec["continued_from_checkpoint"] is True, rec
case = open(d + "/case.toml").read()
assert "t_end = 41.0" in case and "window = 20.0" in case, case
PY
expect 0 "1 of 2 points missing (no folder): T0_0.5-mass_0.8" -- \
  "$vdwsph" sweep longer.toml -o ref --report-only
# Its wall time is the run's own, summed over both segments (run_stats.json), not the last call's.
python3 - ref/results.csv ref/$pt <<'PY' || fail "the gather lacks the extended point"
import csv, json, sys
rows = {r["name"]: r for r in csv.DictReader(open(sys.argv[1]))}
assert {k: r["status"] for k, r in rows.items()} == {"T0_0.5-mass_0.8": "missing",
                                                   "T0_0.7-mass_0.8": "ok"}, rows
wall = float(rows["T0_0.7-mass_0.8"]["wall_seconds"])
run = json.load(open(sys.argv[2] + "/run_stats.json"))["wall_seconds"]
assert run > 0 and abs(wall - run) <= 1e-6 * run, (wall, run)
assert json.load(open(sys.argv[2] + "/run_stats.json"))["restarts"] >= 1
PY
before=$(state ref)
expect 2 "sweep point '$pt'" "differs" "--force" -- "$vdwsph" sweep long.toml -o ref --point 1
[[ $(state ref) == "$before" ]] || fail "a refused shorter t_end changed ref"

# An interrupted sweep of several points stops once its running point has checkpointed: it
# starts none of the others and exits 143.
"$vdwsph" sweep long.toml -o multi -j 1 >multi.log 2>&1 &
sweep_pid=$!
for _ in $(seq 1 600); do
  compgen -G "multi/*/snap_000000.h5part" >/dev/null && break
  sleep 0.05
done
sleep 0.2
kill -TERM $sweep_pid
for _ in $(seq 1 600); do
  kill -0 $sweep_pid 2>/dev/null || break
  sleep 0.1
done
kill -0 $sweep_pid 2>/dev/null && { kill -KILL $sweep_pid; fail "the interrupted sweep still runs 60 s after SIGTERM"; }
set +e
wait $sweep_pid
code=$?
set -e
[[ $code -eq 143 ]] || { cat multi.log >&2; fail "the interrupted sweep exited $code, not 143"; }
grep -q "point(s) not started" multi.log || { cat multi.log >&2; fail "no 'not started' line"; }
[[ $(compgen -G "multi/*/sweep_result.json" | wc -l) -eq 1 ]] ||
  fail "an interrupted sweep started more points: $(ls multi)"

# 6. Bad values: exit 2, the option, the value and what is allowed; nothing written.
mkdir empty
cd empty
expect 2 "--point 99" "5 points" "0 to 4" -- "$vdwsph" sweep ../s.toml --point 99
expect 2 "--point 'T0_9'" "index or name" -- "$vdwsph" sweep ../s.toml --point T0_9
expect 2 "--shard 3/2" "0 <= I < N" -- "$vdwsph" sweep ../s.toml --shard 3/2
expect 2 "--shard 'x'" "I/N" -- "$vdwsph" sweep ../s.toml --shard x
expect 2 "--shard 0/6" "1 <= N <= 5" -- "$vdwsph" sweep ../s.toml --shard 0/6
expect 2 "--point 1 and --shard 0/2" -- "$vdwsph" sweep ../s.toml --point 1 --shard 0/2
expect 2 "--report-only" -- "$vdwsph" sweep ../s.toml --shard 0/2 --report-only
expect 2 "--list" -- "$vdwsph" sweep ../s.toml --list --point 1
expect 2 "--theory" "--point" -- "$vdwsph" sweep ../s.toml --point 1 --theory
expect 2 "--report-only" "does not exist" -- "$vdwsph" sweep ../s.toml --report-only -o nowhere
expect 2 "SLURM_CPUS_PER_TASK" "'four'" "[1, 4096]" -- \
  env -u OMP_NUM_THREADS SLURM_CPUS_PER_TASK=four "$vdwsph" sweep ../s.toml --point 0
[[ -z $(ls -A .) ]] || fail "a refused command wrote $(ls -A .)"
cd ..

# 7. Threads from SLURM_CPUS_PER_TASK (the caller's OMP_NUM_THREADS first), jobs from the
# affinity mask divided by the threads.
expect 0 "2 thread(s) each (SLURM_CPUS_PER_TASK)" -- \
  env -u OMP_NUM_THREADS SLURM_CPUS_PER_TASK=2 "$vdwsph" sweep s.toml -o D --dry-run
expect 0 "1 thread(s) each (OMP_NUM_THREADS)" -- \
  env SLURM_CPUS_PER_TASK=2 "$vdwsph" sweep s.toml -o D --dry-run
if command -v taskset >/dev/null && taskset -c 0 true 2>/dev/null; then
  expect 0 "1 at a time (CPU affinity: 1)" -- taskset -c 0 "$vdwsph" sweep s.toml -o D --dry-run
fi
for f in "$src"/cases/sweeps/*.toml; do
  "$vdwsph" sweep "$f" -o "$work/shipped" --dry-run >"$work/shipped.log" 2>&1 ||
    { cat "$work/shipped.log" >&2; fail "shipped sweep file $f does not load"; }
done
[[ ! -e $work/shipped ]] || fail "--dry-run created its -o folder"
echo "sweep_cli: ok"
