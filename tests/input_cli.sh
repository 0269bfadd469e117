#!/usr/bin/env bash
# Bad input at the command line: each command must exit with the status
# given, print a message naming the key or option (and the value or allowed range where there is
# one), and write nothing: the working folder, where every command runs, stays as it was (no
# runs/ or -o folder created). Then the analyze fallback from a damaged last snapshot.
# Usage: input_cli.sh VDWSPH_BINARY SOURCE_DIR
set -euo pipefail
vdwsph=$1
src=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/vdwsph_input_cli.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() {
  echo "input_cli: FAIL: $*" >&2
  exit 1
}
export OMP_NUM_THREADS=1
case=$src/cases/default_drop.toml
cwd=$work/cwd
mkdir -p "$cwd"
cd "$cwd"
# Fixtures, outside the folder that must stay untouched.
fix=$work/fixtures
mkdir -p "$fix/dir.toml" "$fix/tmpl_dir"
head -c 1100000 /dev/zero | tr '\0' '#' >"$fix/big.toml"
printf '[sweep]\nname = "s"\ntemplate = "tmpl_dir"\n[grid]\n"fluid.T0" = [0.5]\n' >"$fix/tmpl.toml"
big_grid=$(seq -s, 1 101 | sed 's/[0-9]*/0.&/g')
printf '[sweep]\nname = "s"\ntemplate = "%s"\n[grid]\n"fluid.T0" = [%s]\n"fluid.mass" = [%s]\n' \
  "$case" "$big_grid" "$big_grid" >"$fix/many.toml"
long=$(printf 'x%.0s' $(seq 1 300))
printf '[sweep]\nname = "s"\ntemplate = "%s"\n[grid]\n"case.description" = ["a"]\n' "$case" \
  >"$fix/casekey.toml"
printf '[sweep]\nname = "s"\ntemplate = "%s"\n[grid]\n"time.integrator" = ["%s"]\n' "$case" \
  "$long" >"$fix/longname.toml"

# expect CODE PATTERN... -- COMMAND...: exit status CODE, every PATTERN (grep -E) in stderr+stdout,
# and the working folder still empty.
n=0
expect() {
  local code=$1
  shift
  local patterns=()
  while [[ $1 != -- ]]; do
    patterns+=("$1")
    shift
  done
  shift
  set +e
  "$@" >"$work/out.log" 2>&1
  local rc=$?
  set -e
  [[ $rc -eq $code ]] || { cat "$work/out.log" >&2; fail "exit status $rc, expected $code: $*"; }
  for p in "${patterns[@]}"; do
    grep -qE -- "$p" "$work/out.log" || { cat "$work/out.log" >&2; fail "no '$p' in the message of: $*"; }
  done
  # No bare exception text (std::bad_alloc, stoi, Brent) reaches the user.
  if grep -qE 'bad_alloc|stoi|stod|Brent|vdw::Thermodynamics' "$work/out.log"; then
    cat "$work/out.log" >&2
    fail "an internal message reached the user: $*"
  fi
  [[ -z $(ls -A "$cwd") ]] || { ls -lA "$cwd" >&2; fail "something was written by: $*"; }
  n=$((n + 1))
}
run() { "$vdwsph" run "$case" -o out "$@"; }

# 8. fluid.alpha = 0: no critical point; refused before the run.
expect 2 "fluid.alpha" "= 0" "> 0" -- run --set fluid.alpha=0
expect 2 "fluid.alpha" -- run --set fluid.alpha=0 --set terms.cohesion=false
expect 2 "fluid.alpha" "> 0" -- "$vdwsph" phase-diagram --set fluid.alpha=0
# 9. Case and sweep files that are not regular files, or too large.
expect 2 "dir.toml" "is a directory" -- "$vdwsph" run "$fix/dir.toml" -o out
expect 2 "/dev/zero" "not a regular file" -- "$vdwsph" run /dev/zero -o out
expect 2 "big.toml" "1048576" -- "$vdwsph" run "$fix/big.toml" -o out
expect 2 "tmpl_dir" "is a directory" -- "$vdwsph" sweep "$fix/tmpl.toml" -o out --dry-run
expect 2 "dir.toml" "is a directory" -- "$vdwsph" sweep "$fix/dir.toml" -o out
# 10. case.name and case.description: length and characters at input time.
expect 2 "case.description" "4096" -- run --set "case.description=\"$(head -c 70000 /dev/zero | tr '\0' d)\""
expect 2 "case.name" "255" -- run --set "case.name=\"$(head -c 300 /dev/zero | tr '\0' n)\""
# 11. phase-diagram: option or key, value and the allowed range in readable numbers.
for t in 2 1.185 nan 1e-300 -1 abc; do
  expect 2 "--T-min = $t" "\[0\.0118519, 1\.17333\]" -- "$vdwsph" phase-diagram --T-min "$t"
done
expect 2 "fluid.beta" "rho_c" -- "$vdwsph" phase-diagram --set fluid.beta=1e308
expect 2 "lattice.nx=5" "only fluid.kB, fluid.alpha and fluid.beta" -- \
  "$vdwsph" phase-diagram --set lattice.nx=5
expect 2 "fluid.kB" "finite number > 0" -- "$vdwsph" phase-diagram --set fluid.kB=-1
# A box whose analysis would need more than 2e5 shells is refused before the run.
expect 2 "box.L" "output.analyze = false and equilibrium.enabled = false" -- run --set box.L=7.7e8
expect 2 "time.rtol" "in \\(0, 1\\)" -- run --set time.rtol=1e300
expect 2 "unknown command 'frobnicate'" "run study sweep" -- "$vdwsph" frobnicate
expect 2 "unknown option '--bogus'" "run study sweep" -- "$vdwsph" --bogus
expect 2 "an empty name is not a folder" -- "$vdwsph" run "$case" -o ''
expect 2 "an empty name is not a folder" -- "$vdwsph" sweep "$fix/dir.toml" -o ''
expect 2 "an empty name is not a folder" -- "$vdwsph" study convergence -o ''
# h0 below the spacing: each particle's own kernel weight is beyond close packing.
expect 2 "initial state \\(t = 0\\) is refused" "kernel.h0 = 0.4 " -- run --set kernel.h0=0.4
# Keys of another integrator are refused, not ignored.
expect 2 "time.adaptive" "applies to time.integrator = 'erk' only" -- run --set time.adaptive=true
expect 2 "time.erk_table" "applies to time.integrator = 'erk' only" -- \
  run --set time.erk_table=ARKODE_HEUN_EULER_2_1_2
# 12. theory finite-drop: every option checked before the table starts, the key or option named.
for dr in 1e-08 1e-300 0.02 5; do
  expect 2 "--dr = $dr" "H/256, H/4" -- "$vdwsph" theory finite-drop --dr "$dr" --masses 0.8 --T 0.5
done
for opt in "--N nan" "--N 0.5" "--N 1e300" "--T nan" "--masses inf" "--K -1" "--L abc"; do
  expect 2 "${opt%% *}" -- "$vdwsph" theory finite-drop $opt
done
expect 2 "--N = 900.5" "whole number" -- "$vdwsph" theory finite-drop --N 900.5
expect 2 "--L = 1e\\+07" "radial grid" -- "$vdwsph" theory finite-drop --L 1e7
expect 2 "korteweg.K=1" "only fluid.kB, fluid.alpha and fluid.beta" -- \
  "$vdwsph" theory finite-drop --set korteweg.K=1
# A run of it cannot recover T from U = kB T - alpha rho: refused, not failed at t = 0.
expect 2 "fluid.kB" "thermal energy" -- run --set fluid.kB=1e-308
# kB = 1e-308 is a fluid with T_c = 1.2e308: it has a phase diagram (exit 0, on stdout only).
"$vdwsph" phase-diagram --set fluid.kB=1e-308 --csv >"$work/pd.csv" || fail "kB = 1e-308"
[[ -z $(ls -A "$cwd") ]] || fail "phase-diagram wrote a file"
grep -q '^T,rho_vapor' "$work/pd.csv" || fail "no CSV for kB = 1e-308"
# 12. Sweeps.
expect 2 "more than 10000 points" -- "$vdwsph" sweep "$fix/many.toml" -o out --dry-run
expect 2 "point folder name" "255" -- "$vdwsph" sweep "$fix/longname.toml" -o out --dry-run
expect 2 "missing.toml" "No such file" -- "$vdwsph" sweep "$fix/missing.toml" -o out
expect 2 "case\.\*" -- "$vdwsph" sweep "$fix/casekey.toml" -o out --dry-run
# 13. Smaller ones.
expect 2 "time.t_end" "time.dt = 0.4" "whole number of steps" -- run --set time.dt=0.4 --set time.t_end=1
expect 2 "case.name" "A-Z a-z 0-9" -- run --set 'case.name="../../x"'
expect 2 "case.name" -- "$vdwsph" run "$case" --set 'case.name=".hidden"'
expect 2 "box.L" "lattice.spacing" -- run --set box.L=1e20
expect 2 "lattice.nx" "integer out of range" -- run --set lattice.nx=99999999999999999999
expect 2 "equilibrium.check_every" "output.diagnostics_every = 0.3 \(--set\)" -- \
  run --set output.diagnostics_every=0.3 --set equilibrium.enabled=true
expect 2 "holds no snapshot" -- "$vdwsph" analyze "$fix/tmpl_dir"
expect 2 "not a readable snapshot" -- "$vdwsph" analyze "$fix/big.toml"
expect 2 "no such file" -- "$vdwsph" analyze "$fix/none"
# Cases from the CLI fuzz campaign (docs/robustness.md, "Fuzz campaigns"): an override value with
# a second line is refused, not applied in part (exit 0, fluid.mass unchanged); the thermal-energy
# check names the key that was set, not the case file's fluid.kB, for --set fluid.T0=1e-300.
# A path component over 255 bytes is exit 2 naming the path, not a bare std::filesystem error.
expect 2 "$long" "File name too long" -- "$vdwsph" analyze "$fix/$long"
expect 2 "sweep point" "File name too long" -- \
  "$vdwsph" sweep "$src/cases/sweeps/reduced.toml" -o "$long" --dry-run
expect 2 "fluid.T0" "single TOML value" -- run --set $'fluid.T0=0.7\nfluid.mass=0.5'
expect 2 "--set: key 'fluid.T0' = 1e-300" "thermal energy" -- run --set fluid.T0=1e-300
expect 2 "--set: key 'fluid.alpha'" "thermal energy" -- run --set fluid.alpha=1e300
# Fewer particles than the analysis's liquid circle needs: refused before the run, not after it.
expect 2 "lattice.nx" "at least 10" -- run --set lattice.nx=3 --set lattice.ny=3
# Studies: a case that does not load is refused before the -o folder exists; without --case the
# study reads the build tree's copy of the default case (share/vdwsph beside the program).
for s in convergence work-precision stability; do
  expect 2 "missing.toml" "cannot open" -- "$vdwsph" study $s --case "$fix/missing.toml" -o out
  expect 2 "--set: key .fluid.mass. = 5" -- "$vdwsph" study $s --quick --set fluid.mass=5 -o out
done
expect 2 "missing.toml" "cannot open" -- "$vdwsph" study resolution "$fix/missing.toml" -o out
expect 2 "lattice must be square" "lattice.ny = 20" -- "$vdwsph" study resolution "$case" \
  --set lattice.ny=20 -o out
expect 2 "at least two different lattice sizes" -- "$vdwsph" study resolution "$case" \
  --levels 30,30 -o out
expect 2 "apply to the resolution study" -- "$vdwsph" study convergence --levels 30,40 -o out


# diagnostics_every = 0.3 is fine while equilibrium is off (check_every is then unused).
"$vdwsph" run "$case" -o "$work/ok" -q --set lattice.nx=6 --set lattice.ny=6 --set box.L=24 \
  --set time.t_end=0.6 --set output.diagnostics_every=0.3 --set output.snapshot_every=0.3 \
  --set output.splash=false --set output.plots=false >"$work/ok.log" 2>&1 ||
  { cat "$work/ok.log" >&2; fail "diagnostics_every = 0.3 with equilibrium off"; }
# analyze: a truncated last snapshot falls back to the one before, with a warning naming it.
last=$(ls "$work/ok"/snap_*.h5part | tail -n 1)
head -c 100 "$last" >"$last.cut" && mv "$last.cut" "$last"
"$vdwsph" analyze "$work/ok" --no-plots >"$work/an.log" 2>&1 ||
  { cat "$work/an.log" >&2; fail "analyze did not fall back from a truncated snapshot"; }
grep -q "warning: .*$(basename "$last")" "$work/an.log" ||
  { cat "$work/an.log" >&2; fail "no warning naming $(basename "$last")"; }
grep -q "snap_000001.h5part" "$work/ok/analysis.json" || fail "analysis.json is not of snap_000001"
# -o a/../b where a does not exist runs into b and leaves no stray a/ behind.
mkdir -p "$work/dotdot/D" "$work/dotdot/out2"
(cd "$work/dotdot/D" && "$vdwsph" run "$case" -o missing/../../out2 -q --set lattice.nx=6 \
  --set lattice.ny=6 --set box.L=24 --set time.t_end=0.2 --set output.splash=false \
  --set output.plots=false >"$work/dotdot.log" 2>&1) ||
  { cat "$work/dotdot.log" >&2; fail "-o missing/../../out2"; }
[[ ! -e $work/dotdot/D/missing ]] || fail "-o missing/../../out2 left a stray folder 'missing'"
[[ -f $work/dotdot/out2/analysis.json ]] || fail "-o missing/../../out2 did not write into out2"
# A snapshot name that is not a regular file (here a folder) is named, not skipped silently.
rm "$last" && mkdir "$last"
"$vdwsph" analyze "$work/ok" --no-plots >"$work/an.log" 2>&1 ||
  { cat "$work/an.log" >&2; fail "analyze beside an irregular snapshot"; }
grep -q "warning: .*$(basename "$last") is not a regular file" "$work/an.log" ||
  { cat "$work/an.log" >&2; fail "no warning naming the irregular $(basename "$last")"; }
# A snapshot of another run copied over the folder's newest one (its checksum beside it) is not
# analyzed as this folder's drop: exit 2 naming the keys that differ, and no analysis.json.
"$vdwsph" run "$case" -o "$work/other" -q --set lattice.nx=8 --set lattice.ny=8 --set box.L=24 \
  --set time.t_end=0.3 --set output.snapshot_every=0.3 --set output.splash=false \
  --set output.plots=false >"$work/other.log" 2>&1 || { cat "$work/other.log" >&2; fail "nx = 8"; }
foreign=$(ls "$work/other"/snap_*.h5part | tail -n 1)
newest=$(ls -d "$work/ok"/snap_*.h5part | grep -v "$(basename "$last")" | tail -n 1)
cp "$foreign" "$newest" && cp "$foreign.sha256" "$newest.sha256"
rm -f "$work/ok/analysis.json"
# analyze_refused TARGET PATTERN WHAT: `analyze TARGET` exits 2 with PATTERN (grep) in its output
# and writes no analysis.json into the folder ok.
analyze_refused() {
  set +e
  "$vdwsph" analyze "$1" --no-plots >"$work/an.log" 2>&1
  local code=$?
  set -e
  [[ $code == 2 ]] || { cat "$work/an.log" >&2; fail "analyze $3: exit $code"; }
  grep -q "$2" "$work/an.log" ||
    { cat "$work/an.log" >&2; fail "analyze $3: no '$2' in its message"; }
  [[ ! -e $work/ok/analysis.json ]] || fail "analyze $3 wrote analysis.json"
}
for target in "$work/ok" "$newest"; do
  analyze_refused "$target" "lattice.nx (snapshot 8, case.toml 6)" "$target over a foreign snapshot"
done
# The same snapshot in a folder without case.toml (snapshots gathered by hand) is analyzed.
mkdir "$work/loose" && cp "$foreign" "$foreign.sha256" "$work/loose/"
"$vdwsph" analyze "$work/loose" --no-plots >"$work/an.log" 2>&1 ||
  { cat "$work/an.log" >&2; fail "analyze of a folder of loose snapshots"; }
# A case.toml that is there but cannot be read is not a folder without one: a dangling link, a
# link to itself and a folder are each named, exit 2, nothing written.
for kind in dangling loop folder; do
  rm -rf "$work/ok/case.toml"
  case $kind in
  dangling) ln -s "$work/none/case.toml" "$work/ok/case.toml" && why="No such file" ;;
  loop) ln -s case.toml "$work/ok/case.toml" && why="Too many levels of symbolic links" ;;
  folder) mkdir "$work/ok/case.toml" && why="is a directory" ;;
  esac
  analyze_refused "$work/ok" "$work/ok/case.toml.*$why.*nothing was written" \
    "beside a $kind case.toml"
done
# A run continued with a later t_end and another snapshot interval (keys a restart may change) is
# still its folder's run: the folder and its first snapshot are analyzed.
"$vdwsph" run "$case" -o "$work/cont" -q --set lattice.nx=6 --set lattice.ny=6 --set box.L=24 \
  --set time.t_end=0.3 --set output.snapshot_every=0.3 --set output.splash=false \
  --set output.plots=false >"$work/cont.log" 2>&1 || { cat "$work/cont.log" >&2; fail "cont"; }
"$vdwsph" run --restart "$work/cont" -q --set time.t_end=0.6 --set output.snapshot_every=0.2 \
  >"$work/cont.log" 2>&1 || { cat "$work/cont.log" >&2; fail "restart of cont"; }
for target in "$work/cont" "$work/cont/snap_000000.h5part"; do
  "$vdwsph" analyze "$target" --no-plots >"$work/an.log" 2>&1 ||
    { cat "$work/an.log" >&2; fail "analyze $target of a continued run"; }
done
echo "input_cli: ok ($n refusals)"
