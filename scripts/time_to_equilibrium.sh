#!/usr/bin/env bash
# Time to equilibrium of the default drop (docs/equilibrium.md), one thread, alternating runs.
#
#   scripts/time_to_equilibrium.sh [--build DIR] [--rounds R] [--out FILE] [--configs "A B ..."]
#
# Each round runs every configuration once, in turn, so that a change of the shared machine's
# speed falls on all of them; the ratios are taken within a round. Configurations:
#   verlet-0.005     the paper's scheme at its step
#   verlet-0.1       the same at dt = 0.1 (work-precision winner at 1 %, docs/integrator_studies.md)
#   cvode-adams      CVODE Adams, rtol = atol = 1e-5
#   cvode-adams-aa1  the same with Anderson acceleration (time.anderson_depth = 1)
# Writes one JSON line per run to FILE (default DIR/bench-results/time_to_equilibrium_runs.jsonl,
# regenerated, never committed) and prints, per configuration, the median and best wall time and
# the per-round ratios wall(verlet-0.005) / wall(configuration).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
rounds=3
out=""
configs="cvode-adams-aa1 verlet-0.005 cvode-adams verlet-0.1"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$(cd "$2" && pwd)"; shift 2 ;;
    --rounds) rounds="${2:-}"; shift $(($# > 1 ? 2 : 1)) ;;
    --out) out="$2"; shift 2 ;;
    --configs) configs="$2"; shift 2 ;;
    *) echo "time_to_equilibrium.sh: unknown argument '$1' (see the header of $0)" >&2; exit 2 ;;
  esac
done
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] ||
  { echo "time_to_equilibrium.sh: --rounds '$rounds': must be an integer >= 1" >&2; exit 2; }
out="${out:-$build/bench-results/time_to_equilibrium_runs.jsonl}"
exe="$build/vdwsph"
[[ -x "$exe" ]] || { echo "time_to_equilibrium.sh: $exe not built" >&2; exit 1; }

# t_end = 800: plain Adams and Verlet-PC dt = 0.1 reach equilibrium at t = 355 and 320, after
# the case's t_end = 300 (docs/equilibrium.md); each run still stops at its equilibrium.
base=(run "$root/cases/default_drop.toml" --set equilibrium.enabled=true --set time.t_end=800
      --json)
cvode=(--set time.integrator=cvode-adams --set time.rtol=1e-5 --set time.atol_position=1e-5
       --set time.atol_velocity=1e-5 --set time.atol_energy=1e-5)
args_of() {
  case "$1" in
    verlet-0.005) echo "" ;;
    verlet-0.1) echo "--set time.dt=0.1" ;;
    cvode-adams) echo "${cvode[*]}" ;;
    cvode-adams-aa1) echo "${cvode[*]} --set time.anderson_depth=1" ;;
    *) echo "time_to_equilibrium.sh: unknown configuration '$1'" >&2; exit 2 ;;
  esac
}
for k in $configs; do args_of "$k" >/dev/null; done

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
runs="$tmp/runs.jsonl" # moved to $out only when every run has reached equilibrium
: >"$runs"
for ((r = 1; r <= rounds; r++)); do
  for k in $configs; do
    # shellcheck disable=SC2046 # the configuration's --set words are meant to split
    OMP_NUM_THREADS=1 "$exe" "${base[@]}" $(args_of "$k") --output "$tmp/run" >"$tmp/out.json" \
      2>"$tmp/err.txt" || { cat "$tmp/err.txt" >&2; exit 1; }
    python3 - "$k" "$r" "$tmp/out.json" "$tmp/run/run_stats.json" >>"$runs" <<'PY' ||
import json, sys
k, r, path, stats = sys.argv[1:]
text = open(path).read()
run = json.loads(text[text.index('{'):])["run"]
eq = json.load(open(stats)).get("equilibrium", {})
if not eq.get("reached"):
    sys.exit("time_to_equilibrium.sh: %s did not reach equilibrium by t = %s (unmet: %s)"
             % (k, run.get("t_end"), eq.get("unmet_at_last_sample")))
keys = ["t_end", "rhs_evaluations", "steps", "convergence_failures", "neighbor_list_builds",
        "wall_seconds", "integrator_wall_seconds", "rhs_wall_seconds"]
print(json.dumps({"config": k, "round": int(r), **{x: run.get(x) for x in keys}}))
PY
      exit 1
    rm -rf "$tmp/run"
    echo "[time_to_equilibrium] round $r: $k $(tail -1 "$runs" | python3 -c \
      'import json,sys; d=json.load(sys.stdin); print("%.2f s, t = %g, %d RHS" % (d["wall_seconds"], d["t_end"], d["rhs_evaluations"]))')" >&2
  done
done

mkdir -p "$(dirname "$out")"
mv "$runs" "$out"
python3 - "$out" <<'PY'
import collections, json, statistics as st, sys
runs = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
wall = collections.defaultdict(list)
per_round = collections.defaultdict(dict)
for r in runs:
    wall[r["config"]].append(r["wall_seconds"])
    per_round[r["round"]][r["config"]] = r["wall_seconds"]
first = {r["config"]: r for r in reversed(runs)}
print("| configuration | t at equilibrium | RHS | builds | runs, wall s | median | best | "
      "verlet-0.005 / it, per round (median; range) |")
print("|---|---:|---:|---:|---|---:|---:|---|")
for k, w in wall.items():
    ratios = [rd["verlet-0.005"] / rd[k] for rd in per_round.values()
              if "verlet-0.005" in rd and k in rd]
    ratio = ("%.2f; %.2f-%.2f" % (st.median(ratios), min(ratios), max(ratios))
             if ratios and k != "verlet-0.005" else "")
    f = first[k]
    print("| %s | %g | %d | %d | %s | %.2f | %.2f | %s |" % (
        k, f["t_end"], f["rhs_evaluations"], f["neighbor_list_builds"],
        ", ".join("%.2f" % x for x in w), st.median(w), min(w), ratio))
PY
