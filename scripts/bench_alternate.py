#!/usr/bin/env python3
"""Alternating benchmark rounds, for a machine whose speed drifts (docs/performance.md).

    scripts/bench_alternate.py [--rounds R] [--filter REGEX] [--threads 1,2] [--reps K]
                               [--min-time S] [--json OUT] BENCH_RHS [BENCH_RHS ...]

Each round runs every binary (a bench_rhs, e.g. build/bench/bench_rhs and a copy built from
another commit) with every thread count in turn, K repetitions (median of K per round), so that
the drift between rounds hits every variant alike. Prints per benchmark and variant the median
and the best round (ms), the ratios of the first variant to the others, and with two thread
counts the speed-up per round. Python 3 standard library only.
"""
import argparse
import collections
import datetime
import json
import os
import statistics
import subprocess


def run(binary, threads, filt, reps, min_time):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    out = subprocess.run([binary, f"--benchmark_filter={filt}", f"--benchmark_min_time={min_time}",
                          f"--benchmark_repetitions={reps}", "--benchmark_report_aggregates_only=true",
                          "--benchmark_format=json"], capture_output=True, text=True, env=env,
                         check=True).stdout
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
    return {b["run_name"]: b["real_time"] * scale[b["time_unit"]]
            for b in json.loads(out)["benchmarks"]
            if b.get("aggregate_name") == "median" or (reps == 1 and b["run_type"] == "iteration")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("binaries", nargs="+")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--filter", default="^rhs/")
    ap.add_argument("--threads", default="1")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--min-time", type=float, default=0.3)
    ap.add_argument("--json")
    a = ap.parse_args()
    threads = [int(t) for t in a.threads.split(",")]
    variants = [(b, t) for b in a.binaries for t in threads]
    times = collections.defaultdict(list)  # (benchmark, variant index) -> ms per round
    for _ in range(a.rounds):
        for k, (b, t) in enumerate(variants):
            for name, ms in run(b, t, a.filter, a.reps, a.min_time).items():
                times[(name, k)].append(ms)
    names = sorted({n for n, _ in times},
                   key=lambda s: (s.split("/")[0], int(s.split(":")[1].split("/")[0])))
    label = [f"{os.path.basename(os.path.dirname(os.path.dirname(b))) or b}:{t}t"
             for b, t in variants]
    for n in names:
        cols = [f"{label[k]} med {statistics.median(times[(n, k)]):.3f} best "
                f"{min(times[(n, k)]):.3f}" for k in range(len(variants))]
        for k in range(1, len(variants)):
            r = [x / y for x, y in zip(times[(n, 0)], times[(n, k)])]
            cols.append(f"{label[0]}/{label[k]} per round {[round(v, 2) for v in r]} "
                        f"median {statistics.median(r):.2f}")
        print(n, " | ".join(cols))
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"date": datetime.datetime.now().isoformat(), "rounds": a.rounds,
                       "filter": a.filter, "variants": label, "binaries": a.binaries,
                       "ms_per_round": {f"{n}|{label[k]}": v for (n, k), v in times.items()}},
                      f, indent=1)


if __name__ == "__main__":
    main()
