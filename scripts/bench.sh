#!/usr/bin/env bash
# Benchmarks of the RHS and the integrator steps (docs/performance.md).
#
#   scripts/bench.sh [--build DIR] [-o OUT] [--tag NAME] [--reps R] [--min-time S]
#                    [--filter REGEX] [--threads "1 2"]
#       runs DIR/bench/bench_rhs with OMP_NUM_THREADS=1 and =2, R repetitions (median, mean, cv
#       are computed by Google Benchmark), and writes OUT/NAME_1t.json, OUT/NAME_2t.json.
#   scripts/bench.sh --callgrind [--build DIR] [-o OUT] [--tag NAME] [--scale S]
#       counts instructions (valgrind callgrind, 1 thread) of DIR/bench/profile_rhs for one RHS,
#       each phase and one Verlet-PC step at N = 900 S^2 (default S = 2, N = 3,600) and writes
#       OUT/callgrind_NAME.json. DIR must be built with -march=x86-64-v3 (valgrind stops
#       on AVX-512 instructions), e.g.
#       cmake -S . -B build-cg -DCMAKE_BUILD_TYPE=Release -DVDWSPH_ARCH=x86-64-v3 -DCMAKE_CXX_FLAGS=-g
#
# OUT defaults to DIR/bench-results (results are regenerated, never committed). Then
# scripts/bench_report.py --results OUT writes the tables and the plot into OUT. A paired A/B of
# two builds, for a machine whose speed drifts, is scripts/bench_alternate.py.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
tag="current"
reps=3
min_time=0.5
filter="."
callgrind=0
scale=2
thread_counts="1 2"
results=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$(cd "$2" && pwd)"; shift 2 ;;
    --tag) tag="$2"; shift 2 ;;
    --reps) reps="$2"; shift 2 ;;
    --min-time) min_time="$2"; shift 2 ;;
    --filter) filter="$2"; shift 2 ;;
    --scale) scale="$2"; shift 2 ;;
    --threads) thread_counts="$2"; shift 2 ;;
    --callgrind) callgrind=1; shift ;;
    -o | --out) results="$2"; shift 2 ;;
    *) echo "bench.sh: unknown argument '$1' (see the header of $0)" >&2; exit 2 ;;
  esac
done
results="${results:-$build/bench-results}"

if [[ $callgrind == 1 ]]; then
  exe="$build/bench/profile_rhs"
  [[ -x "$exe" ]] || { echo "bench.sh: $exe not built (target profile_rhs)" >&2; exit 1; }
  command -v valgrind >/dev/null || { echo "bench.sh: valgrind not found" >&2; exit 1; }
  mkdir -p "$results"
  tmp="$(mktemp -d)"
  trap 'rm -rf "$tmp"' EXIT
  json="$results/callgrind_$tag.json"
  {
    echo "{\"tag\": \"$tag\", \"N\": $((900 * scale * scale)), \"instructions\": {"
    first=1
    # mode:count (counts: enough repetitions that one-off work does not dominate; verlet moves
    # the state, so it includes the neighbor-list rebuilds that a real run does)
    for spec in rhs:2 rhs_fresh:2 neighbors:2 density:2 gradients:2 forces:2 verlet:30; do
      mode="${spec%%:*}"; count="${spec##*:}"
      OMP_NUM_THREADS=1 valgrind --tool=callgrind --instr-atstart=no \
        --callgrind-out-file="$tmp/$mode.out" "$exe" "$scale" "$count" "$mode" >"$tmp/$mode.log" 2>&1 ||
        { cat "$tmp/$mode.log" >&2; exit 1; }
      per_call=$(awk -v c="$count" '/^totals:/ {s += $2} END {printf "%.0f", s / c}' "$tmp/$mode.out")
      [[ $first == 1 ]] || echo ","
      first=0
      printf '  "%s": %s' "$mode" "$per_call"
      echo "callgrind $mode: $per_call instructions per call" >&2
    done
    echo ""
    echo "},"
    # Two threads: callgrind runs them one at a time but counts each apart (--separate-threads);
    # the larger count is the critical path, so Ir(1 thread) / max Ir(thread) is the speed-up the
    # work split allows, free of the machine's load (waiting threads sleep: OMP_WAIT_POLICY).
    echo "\"two_threads_max_thread\": {"
    first=1
    for spec in rhs:2 verlet:30; do
      mode="${spec%%:*}"; count="${spec##*:}"
      OMP_WAIT_POLICY=passive OMP_NUM_THREADS=2 valgrind --tool=callgrind --instr-atstart=no \
        --separate-threads=yes --callgrind-out-file="$tmp/t2_$mode.out" "$exe" "$scale" "$count" \
        "$mode" >"$tmp/t2_$mode.log" 2>&1 || { cat "$tmp/t2_$mode.log" >&2; exit 1; }
      per_call=$(for f in "$tmp/t2_$mode.out"-*; do awk '/^totals:/ {s += $2} END {printf "%.0f\n", s}' "$f"; done |
        sort -n | tail -1 | awk -v c="$count" '{printf "%.0f", $1 / c}')
      [[ $first == 1 ]] || echo ","
      first=0
      printf '  "%s": %s' "$mode" "$per_call"
      echo "callgrind 2 threads $mode: $per_call instructions per call on the busiest thread" >&2
    done
    echo ""
    echo "}}"
  } >"$json.tmp" || exit 1
  mv "$json.tmp" "$json"
  echo "wrote $json"
  exit 0
fi

exe="$build/bench/bench_rhs"
[[ -x "$exe" ]] || { echo "bench.sh: $exe not built (configure with Google Benchmark installed)" >&2; exit 1; }

mkdir -p "$results"
for threads in $thread_counts; do
  out="$results/${tag}_${threads}t.json"
  # Waiting threads sleep (passive): on a machine shared with other jobs a spinning thread
  # steals the core its partner needs, and 2-thread runs then time the other jobs.
  OMP_NUM_THREADS=$threads OMP_PROC_BIND=false OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}" "$exe" \
    --benchmark_filter="$filter" \
    --benchmark_repetitions="$reps" \
    --benchmark_min_time="$min_time" \
    --benchmark_report_aggregates_only=true \
    --benchmark_out="$out" --benchmark_out_format=json
  echo "wrote $out"
done
