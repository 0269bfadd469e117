#!/usr/bin/env bash
# `vdwsph run`'s guards: each reproduction's exit status, the key or cause its message names, and
# that a refused command leaves the folder as it was.
#   1. isothermal runs are not held to energy conservation (exit 0; the energy check recorded as
#      not applied, the momentum one applied);
#   2. --force clears the earlier run's files (and only those): analysis and snapshots.h5part
#      describe the new run alone;
#   3. a second writer into a folder in use is refused (exit 2, the holder's pid), also a restart;
#      a SIGKILLed holder's lock file is no lock; of two runs started at once exactly one runs;
#   4. step counts beyond 2^53 are refused (exit 2, time.t_end / time.dt), also on restart;
#   5. time.max_steps binds the SUNDIALS back ends (exit 1 after max_steps steps, named);
#   6. a checkpoint of another case copied into a run folder is refused (exit 2, lattice.nx);
#   7. a case needing more memory than the machine has is refused (exit 2, lattice.nx); a huge
#      box does not allocate (L/h0)^2 cells;
#   8. health.pair_dwell: a drop whose close pairs part again stops without it (exit 1, the pair
#      named) and runs on with it (exit 0).
# Usage: run_cli.sh VDWSPH_BINARY SOURCE_DIR
set -euo pipefail
vdwsph=$1
src=$2
case_file=$src/cases/default_drop.toml
work=$(mktemp -d "${TMPDIR:-/tmp}/vdwsph_run_cli.XXXXXX")
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "run_cli: FAIL: $*" >&2
  exit 1
}
export OMP_NUM_THREADS=1
small=(--set lattice.nx=10 --set lattice.ny=10 --set box.L=24 --set output.splash=false
  --set output.plots=false -q)

# Runs "$@", expects exit status $1 and the text $2 in its stderr.
expect() {
  local want=$1 text=$2
  shift 2
  set +e
  "$@" >"$work/out.log" 2>"$work/err.log"
  local code=$?
  set -e
  [[ $code -eq $want ]] ||
    { cat "$work/err.log" >&2; fail "exit status $code, expected $want: $*"; }
  grep -qF -- "$text" "$work/err.log" ||
    { cat "$work/err.log" >&2; fail "the message lacks '$text': $*"; }
}
# Every file under $1 with its checksum (the folder's state, to compare before and after).
state() { (cd "$1" && find . -type f -print0 | sort -z | xargs -0 -r md5sum); }

# 1. The issue's command: it stopped at t = 1 on "energy drift 0.0128 > 0.01".
expect 0 "t = 2" "$vdwsph" run "$case_file" -o "$work/iso" --set terms.energy=false \
  --set time.t_end=2 --set output.analyze=false -q
python3 - "$work/iso/run_stats.json" <<'PY' || fail "isothermal run_stats.json"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["energy_balance"]["checked"] is False, s["energy_balance"]
assert s["momentum_balance"]["max_drift"] <= s["momentum_balance"]["limit"], s["momentum_balance"]
PY

# 2. A run to t = 4 with snapshots every 0.5, then --force to t = 1 into the same folder.
expect 0 "" "$vdwsph" run "$case_file" -o "$work/f" "${small[@]}" --set time.t_end=4 \
  --set output.snapshot_every=0.5
echo "mine" >"$work/f/notes.txt"
expect 0 "" "$vdwsph" run "$case_file" -o "$work/f" "${small[@]}" --set time.t_end=1 \
  --set output.snapshot_every=0.5 --force
[[ $(cat "$work/f/notes.txt") == mine ]] || fail "--force removed a file vdwsph does not write"
snaps=("$work/f"/snap_*.h5part)
[[ ${#snaps[@]} -eq 3 ]] || fail "--force left ${#snaps[@]} snapshots, expected 3 (t = 0, 0.5, 1)"
python3 - "$work/f/analysis.json" <<'PY' || fail "analysis.json after --force"
import json, sys
a = json.load(open(sys.argv[1]))
assert a["time"] == 1.0, a["time"]
PY
[[ $(h5ls "$work/f/snapshots.h5part" | grep -c '^Step#') -eq 3 ]] ||
  fail "snapshots.h5part does not list exactly the 3 snapshots of the new run"

# 3. A folder in use: the holder stopped (SIGSTOP) so that the folder holds still meanwhile.
"$vdwsph" run "$case_file" -o "$work/l" "${small[@]}" --set time.t_end=1000 >/dev/null 2>&1 &
holder=$!
pids+=("$holder")
for _ in $(seq 1 300); do
  [[ -e $work/l/checkpoint.h5 ]] && break
  sleep 0.1
done
[[ -e $work/l/checkpoint.h5 ]] || fail "the holder wrote no checkpoint in 30 s"
kill -STOP "$holder"
before=$(state "$work/l")
expect 2 "process $holder" "$vdwsph" run "$case_file" -o "$work/l" "${small[@]}"
expect 2 "process $holder" "$vdwsph" run "$case_file" -o "$work/l" "${small[@]}" --force
expect 2 "process $holder" "$vdwsph" run --restart "$work/l" --set time.t_end=2000
[[ $(state "$work/l") == "$before" ]] || fail "a refused writer changed the folder in use"
kill -KILL "$holder"
wait "$holder" 2>/dev/null || true
[[ -e $work/l/.vdwsph.lock ]] || fail "the SIGKILLed holder left no lock file (test premise)"
expect 0 "" "$vdwsph" run "$case_file" -o "$work/l" "${small[@]}" --set time.t_end=0.2 --force
[[ ! -e $work/l/.vdwsph.lock ]] || fail "a finished run left its lock file"
# Two runs started at once (T0 0.5 and 0.6), five times: one runs, the other is refused.
race=(--set time.t_end=0.5 --set output.diagnostics_every=0.05)
for trial in 1 2 3 4 5; do
  d=$work/race$trial
  "$vdwsph" run "$case_file" -o "$d" "${small[@]}" "${race[@]}" --set fluid.T0=0.5 \
    >/dev/null 2>"$work/race_a.log" &
  a=$!
  "$vdwsph" run "$case_file" -o "$d" "${small[@]}" "${race[@]}" --set fluid.T0=0.6 \
    >/dev/null 2>"$work/race_b.log" &
  b=$!
  set +e
  wait "$a"
  ra=$?
  wait "$b"
  rb=$?
  set -e
  [[ $((ra + rb)) -eq 2 && $((ra * rb)) -eq 0 ]] ||
    { cat "$work/race_a.log" "$work/race_b.log" >&2; fail "race $trial: exit statuses $ra, $rb"; }
  t0=$(sed -n 's/^T0 = //p' "$d/case.toml")
  rows=$(($(wc -l <"$d/diagnostics.csv") - 1))
  [[ $rows -eq 11 ]] || fail "race $trial: $rows diagnostics rows, expected 11 (one run's)"
  want=$([[ $ra -eq 0 ]] && echo 0.5 || echo 0.6)
  awk -v a="$t0" -v b="$want" 'BEGIN { exit !(a + 0 == b + 0) }' ||
    fail "race $trial: case.toml has T0 = $t0, the run that ran $want"
done

# 4. Step counts: refused before anything is written, the keys named.
for s in time.t_end=1e17 time.t_end=1e300 time.dt=1e-19; do
  expect 2 "'time.t_end'" "$vdwsph" run "$case_file" -o "$work/steps" --set "$s"
  grep -qF "'time.dt'" "$work/err.log" || fail "$s: the message does not name time.dt"
  [[ ! -e $work/steps ]] || fail "$s: the refused run created its folder"
done
before=$(state "$work/f")
expect 2 "2^53" "$vdwsph" run --restart "$work/f" --set time.t_end=1e308
grep -qF "'time.t_end'" "$work/err.log" || fail "restart to 1e308: time.t_end not named"
[[ $(state "$work/f") == "$before" ]] || fail "the refused restart changed the folder"

# 5. time.max_steps = 1: one step, then the run stops naming the key.
for integ in "time.integrator=cvode-bdf" "time.integrator=cvode-adams" \
  "time.integrator=erk --set time.adaptive=true"; do
  rm -rf "$work/m"
  # shellcheck disable=SC2086
  expect 1 "time.max_steps = 1" "$vdwsph" run "$case_file" -o "$work/m" --set $integ \
    --set time.max_steps=1 --set time.t_end=1 --set output.analyze=false -q
  python3 -c "import json,sys; s=json.load(open(sys.argv[1])); assert s['steps']==1, s['steps']" \
    "$work/m/run_stats.json" || fail "$integ: max_steps = 1 did not stop after 1 step"
done

# 6. A checkpoint of a 100-particle run copied into a 400-particle run's folder.
expect 0 "" "$vdwsph" run "$case_file" -o "$work/c400" "${small[@]}" --set lattice.nx=20 \
  --set lattice.ny=20 --set box.L=32 --set time.t_end=0.2 --set output.analyze=false
expect 0 "" "$vdwsph" run "$case_file" -o "$work/c100" "${small[@]}" --set time.t_end=0.2 \
  --set output.analyze=false
cp "$work/c100/checkpoint.h5" "$work/c400/checkpoint.h5"
before=$(state "$work/c400")
expect 2 "lattice.nx" "$vdwsph" run --restart "$work/c400" --set time.t_end=0.4
grep -qF "$work/c400/checkpoint.h5" "$work/err.log" || fail "the checkpoint is not named"
grep -qF "particles: checkpoint 100, case.toml 400" "$work/err.log" ||
  fail "the particle counts are not named"
[[ $(state "$work/c400") == "$before" ]] || fail "the refused restart changed the folder"

# 7. Memory: 10^8 particles need ~1 TB; a box of side 1e5 runs (the cell grid does not grow with
#    it).
expect 2 "'lattice.nx' = 10000" "$vdwsph" run "$case_file" -o "$work/mem" \
  --set lattice.nx=10000 --set lattice.ny=10000 --set box.L=10000
[[ ! -e $work/mem ]] || fail "the refused run created its folder"
expect 0 "" "$vdwsph" run "$case_file" -o "$work/wide" "${small[@]}" --set box.L=100000 \
  --set time.t_end=0.05 --set output.analyze=false
# The finite-drop theory beside a run's analysis (analyze --theory): the theory of the same N,
# mass, box, K, H0 and kernel at the measured T_l; each deviation is measured / theory - 1 of the
# fields printed beside it (exact: the same doubles), and the theory's sigma_laplace is its own
# R_e (p_l - p_v) with the analysis' estimators (particle means over the liquid circle and the
# vapor ring), sigma_laplace_centre the same with the centre and edge values, each up to the
# Richardson extrapolation of each scalar on its own (O(dr^2)).
# The scene: 256 particles of mass 0.8 in a box of 24.
expect 0 "" "$vdwsph" run "$case_file" -o "$work/th" "${small[@]}" --set lattice.nx=16 \
  --set lattice.ny=16 --set fluid.T0=0.3 --set time.t_end=1 --set output.analyze=false
"$vdwsph" analyze "$work/th" --json --no-plots --theory >"$work/theory.json" 2>"$work/err.log" ||
  fail "analyze --theory failed: $(cat "$work/err.log")"
python3 - "$work/theory.json" <<'PY' || fail "analyze --theory"
import json, sys
a = json.load(open(sys.argv[1]))
t = a["finite_drop_theory"]
assert t["drop_exists"], t
assert abs(t["mass_total"] - 256 * 0.8) < 1e-12 and t["H"] == 6.24 and t["K"] == 0.1, t
assert abs(t["T"] - a["T_liquid"]) == 0.0
assert t["rel_dev_rho_liquid"] == a["rho_liquid"] / t["rho_liquid"] - 1.0
if a["sigma_dynamic"] is None:  # no vapor ring yet at t = 1: no measured sigma, no deviation
    assert t["rel_dev_sigma_dynamic"] is None
else:
    assert t["rel_dev_sigma_dynamic"] == a["sigma_dynamic"] / t["sigma_laplace"] - 1.0
if a["sigma_transmitted"] is None:
    assert "rel_dev_sigma_transmitted" not in t
else:
    assert t["rel_dev_sigma_transmitted"] == a["sigma_transmitted"] / t["sigma_laplace"] - 1.0
assert abs(t["sigma_laplace"] - t["R_equimolar"] * (t["p_liquid_mean"] - t["p_vapor_ring"])) < 1e-3 * t["sigma_laplace"]  # Richardson per scalar
assert abs(t["sigma_laplace_centre"] - t["R_equimolar_centre"] * (t["p_liquid"] - t["p_vapor"])) < 1e-3 * t["sigma_laplace_centre"]
assert t["rho_vapor"] < t["rho_liquid"] and t["sigma_laplace"] > 0.0
# The virial D is the sum of its parts (the particles' four, the theory's two, each Richardson-
# extrapolated on its own: a linear combination, so the sum holds to rounding).
parts = sum(a["virial_anisotropy_" + k] for k in ("stress", "korteweg", "cohesion", "kinetic"))
assert abs(parts - a["virial_anisotropy"]) <= 1e-12 * abs(a["virial_anisotropy"]), a
tparts = t["virial_anisotropy_korteweg"] + t["virial_anisotropy_cohesion"]
assert abs(tparts - t["virial_anisotropy"]) <= 1e-12 * abs(t["virial_anisotropy"]), t
# The estimator on the theory's profile: its parts sum to its D, or (this box of 24 holds no flat
# vapor one H inside its half-width) a note says why and there is no deviation.
p = t["virial_on_profile"]
if p["sigma_virial"] is None:
    assert "too small" in p["note"] and "rel_dev_sigma_virial_on_profile" not in t, p
else:
    pparts = sum(p["virial_anisotropy_" + k] for k in ("stress", "korteweg", "cohesion"))
    assert abs(pparts - p["virial_anisotropy"]) <= 1e-12 * abs(p["virial_anisotropy"]), p
    assert t["rel_dev_sigma_virial_on_profile"] == a["sigma_virial"] / p["sigma_virial"] - 1.0
PY
# theory finite-drop --virial prints the same theory's D and parts (4 decimals), and with K = 0
# a Korteweg part of zero.
read -r T_l D DK DC < <(python3 -c "import json,sys; t=json.load(open(sys.argv[1]))['finite_drop_theory']; print(repr(t['T']), t['virial_anisotropy'], t['virial_anisotropy_korteweg'], t['virial_anisotropy_cohesion'])" "$work/theory.json")
for K in 0.1 0; do
  "$vdwsph" theory finite-drop --N 256 --L 24 --K "$K" --masses 0.8 --T "$T_l" --kernel lucy \
    --virial >"$work/theory_$K.md" || fail "theory finite-drop --virial --K $K"
done
python3 - "$work/theory_0.1.md" "$work/theory_0.md" "$D" "$DK" "$DC" <<'PY' || fail "theory --virial"
import sys
def row(path):
    cells = [c.strip() for c in open(path).read().strip().splitlines()[-1].split("|")[1:-1]]
    assert len(cells) == 19 and cells[3] == "yes", cells
    return [float(c) for c in cells[15:19]]
D, DK, DC = (float(v) for v in sys.argv[3:6])
k01, k0 = row(sys.argv[1]), row(sys.argv[2])
assert all(abs(x - y) <= 5e-5 for x, y in zip(k01[:3], (D, DK, DC))), (k01, D, DK, DC)
assert k0[1] == 0.0 and k0[0] == k0[2] and k0[0] > 0.0, k0
PY
# analyze -o: an earlier snapshot's analysis goes into the named folder, the run's own is left as
# it was (the same analysis as in the run's folder: the same JSON but for "snapshot"); an -o that
# is a file is refused with exit 2, nothing written.
first=$(cd "$work/th" && ls snap_*.h5part | head -1)
before=$(md5sum "$work/th/analysis.json")
"$vdwsph" analyze "$work/th/$first" --json --no-plots --theory -o "$work/th_first" \
  >"$work/first.json" || fail "analyze -o"
[[ -f "$work/th_first/analysis.json" && -f "$work/th_first/profiles.csv" ]] ||
  fail "analyze -o wrote no analysis.json/profiles.csv there"
[[ $(md5sum "$work/th/analysis.json") == "$before" ]] || fail "analyze -o changed the run's analysis"
python3 - "$work/first.json" "$work/th_first/analysis.json" <<'PY' || fail "analyze -o's JSON"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert a == b and a["snapshot"].endswith("snap_000000.h5part") and a["time"] == 0.0, a["snapshot"]
PY
# scripts/relaxation_series.py: one row per snapshot, the deviations those of analyze -o (the
# last row's rho_l is the run's own analysis' deviation, to the 2 printed decimals), and the run's
# folder unchanged.
# The script needs h5py and SciPy: the first python3 on PATH that imports them, as the Python
# module's build picks its interpreter (python/CMakeLists.txt); a pyenv python3 first on PATH
# usually has neither.
py=""
IFS=: read -ra path_dirs <<<"$PATH"
for d in "${path_dirs[@]}"; do
  if [[ -x $d/python3 ]] && "$d/python3" -c "import h5py, scipy" 2>/dev/null; then
    py=$d/python3
    break
  fi
done
[[ -n $py ]] || fail "no python3 on PATH imports h5py and scipy (Debian: python3-h5py python3-scipy)"
state_before=$(cd "$work/th" && find . -type f -print0 | sort -z | xargs -0 md5sum)
"$py" "$src/scripts/relaxation_series.py" "$work/th" --vdwsph "$vdwsph" --json \
  >"$work/series.json" || fail "relaxation_series.py"
[[ $(cd "$work/th" && find . -type f -print0 | sort -z | xargs -0 md5sum) == "$state_before" ]] ||
  fail "relaxation_series.py changed the run's folder"
python3 - "$work/series.json" "$work/theory.json" "$work/th" <<'PY' || fail "relaxation_series.py rows"
import glob, json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
assert len(rows) == len(glob.glob(sys.argv[3] + "/snap_*.h5part")) >= 2, rows
assert [r["t"] for r in rows] == sorted(r["t"] for r in rows), rows
a = json.load(open(sys.argv[2]))
assert rows[-1]["t"] == a["time"], (rows[-1], a["time"])
assert rows[-1]["rho_l"] == 100.0 * a["finite_drop_theory"]["rel_dev_rho_liquid"], rows[-1]
PY
# Its --fit recovers the limit and time constant of an exact exponential (rounding: 1e-6), and
# leaves out a column with fewer than four values and one without a limit in its rows (a ramp).
"$py" - "$src/scripts" <<'PY' || fail "relaxation_series.py --fit"
import math, sys
sys.path.insert(0, sys.argv[1])
import relaxation_series as rs
rows = [{"t": t, "T_l": 0.73 + 0.01 * math.exp(-t / 80.0)} for t in (250, 275, 300, 325, 350)]
for r in rows:
    r.update({n: None for n, _ in rs.COLUMNS})
    r["ring"] = 3.0 - 4.0 * math.exp(-r["t"] / 80.0) * math.exp(250 / 80.0)
    r["count"] = 0.01 * r["t"]  # a ramp: no limit in the rows, left out
rows[0]["R_e"] = 1.0
f = rs.fit_limits(rows)
assert set(f) == {"T_l", "ring"}, f
assert abs(f["T_l"]["limit"] - 0.73) < 1e-6 and abs(f["T_l"]["tau"] - 80.0) < 1e-3, f
assert abs(f["ring"]["limit"] - 3.0) < 1e-6 and abs(f["ring"]["tau"] - 80.0) < 1e-3, f
PY
touch "$work/not_a_folder"
expect 2 "not a folder" "$vdwsph" analyze "$work/th/$first" -o "$work/not_a_folder"
# equilibrium.stop = false: the run goes on past the criterion, and its log says when the criterion
# was met (from the record), not that it never was.
"$vdwsph" run "$case_file" -o "$work/eq_go_on" --set equilibrium.enabled=true \
  --set equilibrium.stop=false --set time.integrator=cvode-adams --set time.anderson_depth=1 \
  --set time.t_end=240 >"$work/eq.log" 2>&1 || fail "equilibrium.stop=false run: $(tail -3 "$work/eq.log")"
grep -Eq "equilibrium reached at t = [0-9.]+; the run went on to t = 240" "$work/eq.log" ||
  fail "equilibrium.stop=false: log says $(grep -i equilibrium "$work/eq.log" | tail -1)"
python3 -c "import json,sys; e=json.load(open(sys.argv[1]))['equilibrium']; assert e['reached'] and e['t_reached'] < 240, e" \
  "$work/eq_go_on/run_stats.json" || fail "equilibrium.stop=false: run_stats"
# 8. The paper's kernel on m = 0.5, T0 = 0.3 stops for pairing at t = 9.5. Its close pairs (mirror
# pairs of the symmetric collapse) part again within 2 time units (docs/pairing.md, "Pairs that
# part again"), so with pair_dwell = 5 the same drop runs past all of them, to t = 20.
lucy=(--set fluid.mass=0.5 --set fluid.T0=0.3 --set kernel.type=lucy
  --set time.integrator=cvode-adams --set time.rtol=1e-5 --set time.atol_position=1e-5
  --set time.atol_velocity=1e-5 --set time.atol_energy=1e-5 --set output.splash=false
  --set output.plots=false --set output.analyze=false --set time.t_end=20 -q)
expect 1 "t = 9.5: particles 764 and 765: pair distance" "$vdwsph" run "$case_file" \
  -o "$work/pairs_stop" "${lucy[@]}"
expect 0 "" "$vdwsph" run "$case_file" -o "$work/pairs_dwell" "${lucy[@]}" --set health.pair_dwell=5
grep -q '^20,' "$work/pairs_dwell/diagnostics.csv" || fail "pair_dwell = 5: no row at t = 20"
# run_stats.json records the pairs it went on past: below 0.078 (0.1 x 0.78), each for < 5.
python3 - "$work/pairs_dwell/run_stats.json" <<'PY' || fail "pair_dwell = 5: run_stats pair_check"
import json, sys
p = json.load(open(sys.argv[1]))["pair_check"]
assert p["dwell"] == 5 and abs(p["floor"] - 0.078) < 1e-12, p
assert p["episodes"] >= 1 and 0.0 < p["longest_episode"] < 5.0 and p["closest"] < 0.078, p
PY
echo "run_cli: ok"
