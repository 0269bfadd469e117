#!/usr/bin/env bash
# Tables made from run folders (`vdwsph sweep --report-only`, `--theory`, `--results`) tabulate
# the folders' own cases or nothing: a point folder holding another case (copied from another
# sweep, or the template or [set] edited since) and a results.csv that is not this sweep's are
# exit 2 with the value named, and write nothing. Tiny drops (100 particles to t = 1).
# Usage: gather_cli.sh VDWSPH_BINARY
set -euo pipefail
vdwsph=$1
work=$(mktemp -d "${TMPDIR:-/tmp}/vdwsph_gather_cli.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() {
  echo "gather_cli: FAIL: $*" >&2
  exit 1
}
export OMP_NUM_THREADS=1
cd "$work"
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

# expect CODE PATTERN... -- COMMAND...: exit status CODE and every PATTERN (grep -F) in the output.
expect() {
  local code=$1
  shift
  local texts=()
  while [[ $1 != -- ]]; do
    texts+=("$1")
    shift
  done
  shift
  set +e
  "$@" >"$work/out.log" 2>&1
  local got=$?
  set -e
  [[ $got -eq $code ]] || { cat "$work/out.log" >&2; fail "exit status $got, expected $code: $*"; }
  for t in "${texts[@]}"; do
    grep -qF -- "$t" "$work/out.log" || { cat "$work/out.log" >&2; fail "no '$t' in: $*"; }
  done
}
# The folder's files and their contents, to show that a refusal changed nothing.
state() { find "$1" -type f -print0 | sort -z | xargs -0 sha256sum; }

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
[[ ! -e R ]] || fail "a refused --results created its -o folder"
echo "gather_cli: ok"
