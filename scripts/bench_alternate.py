#!/usr/bin/env python3
"""Alternating benchmark rounds, for a machine whose speed drifts (docs/performance.md).

    scripts/bench_alternate.py [--rounds R] [--filter REGEX] [--threads 1,2] [--reps K]
                               [--min-time S] [--json FILE] [--report-as TAG] [-o OUT]
                               BENCH_RHS [...]

Each round runs every binary (a bench_rhs, e.g. build/bench/bench_rhs and a copy built from
another commit) with every thread count in turn, K repetitions (median of K per round), so that
the drift between rounds hits every variant alike. Prints per benchmark and variant the median
and the best round (ms), the ratios of the first variant to the others, and with two thread
counts the speed-up per round. With --report-as TAG it also writes the last binary's rounds as
OUT/TAG_<t>t.json (OUT defaults to build/bench-results) in Google Benchmark's layout, for
scripts/bench_report.py --results OUT --current TAG: per benchmark a "median" record (wall and
CPU times the medians over the rounds, the counters of the round with the median wall time) and
a "cv" record (over the rounds), so that the generated tables come from alternating rounds when a
single scripts/bench.sh run is disturbed. With --json FILE it writes every round's times ("runs":
binary, threads, ms per round of each benchmark): the paired A/B of a baseline build against this
one, which scripts/bench_report.py --paired FILE tabulates. Python 3 standard library only.
"""
import argparse
import collections
import datetime
import json
import os
import statistics
import subprocess
import sys


def run(binary, threads, filt, reps, min_time):
    """The context and {run_name: record} of one run, times converted to ms."""
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    done = subprocess.run([binary, f"--benchmark_filter={filt}", f"--benchmark_min_time={min_time}",
                           f"--benchmark_repetitions={reps}", "--benchmark_report_aggregates_only=true",
                           "--benchmark_format=json"], capture_output=True, text=True, env=env)
    if done.returncode != 0 or not done.stdout.strip():
        sys.exit(f"bench_alternate.py: {binary} --benchmark_filter={filt} gave no results "
                 f"(exit {done.returncode}): {done.stderr.strip()}")
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
    data = json.loads(done.stdout)
    records = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name") == "median" or (reps == 1 and b["run_type"] == "iteration"):
            f = scale[b["time_unit"]]
            records[b["run_name"]] = dict(b, real_time=b["real_time"] * f,
                                          cpu_time=b["cpu_time"] * f, time_unit="ms")
    return data["context"], records


def report_as(out_dir, tag, threads, rounds, context, records, argv):
    """Writes OUT/<tag>_<threads>t.json: medians and cv over the rounds."""
    benchmarks = []
    for name, per_round in sorted(records.items()):
        wall = [r["real_time"] for r in per_round]
        cpu = [r["cpu_time"] for r in per_round]
        mid = sorted(per_round, key=lambda r: r["real_time"])[(len(per_round) - 1) // 2]
        med = dict(mid, name=name + "_median", run_type="aggregate", aggregate_name="median",
                   real_time=statistics.median(wall), cpu_time=statistics.median(cpu))
        mean_w, mean_c = statistics.mean(wall), statistics.mean(cpu)
        sd = (lambda v: statistics.stdev(v) if len(v) > 1 else 0.0)
        cv = {"name": name + "_cv", "run_name": name, "run_type": "aggregate",
              "aggregate_name": "cv", "aggregate_unit": "percentage", "time_unit": "ms",
              "real_time": sd(wall) / mean_w, "cpu_time": sd(cpu) / mean_c}
        benchmarks += [med, cv]
    context = dict(context, omp_threads=threads, alternating_rounds=rounds,
                   alternating_command=" ".join(argv))
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, f"{tag}_{threads}t.json")
    with open(path, "w") as f:
        json.dump({"context": context, "benchmarks": benchmarks}, f, indent=1)
    print(f"wrote {path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("binaries", nargs="+")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--filter", default="^rhs/")
    ap.add_argument("--threads", default="1")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--min-time", type=float, default=0.3)
    ap.add_argument("--json")
    ap.add_argument("--report-as", metavar="TAG")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap.add_argument("-o", "--out", default=os.path.join(root, "build", "bench-results"),
                    help="folder for --report-as (default build/bench-results)")
    a = ap.parse_args()
    threads = [int(t) for t in a.threads.split(",")]
    variants = [(b, t) for b in a.binaries for t in threads]
    times = collections.defaultdict(list)  # (benchmark, variant index) -> ms per round
    last = collections.defaultdict(lambda: collections.defaultdict(list))  # threads -> name -> recs
    contexts = {}
    for _ in range(a.rounds):
        for k, (b, t) in enumerate(variants):
            context, records = run(b, t, a.filter, a.reps, a.min_time)
            for name, rec in records.items():
                times[(name, k)].append(rec["real_time"])
                if b == a.binaries[-1]:
                    last[t][name].append(rec)
            if b == a.binaries[-1]:
                contexts.setdefault(t, context)
    names = sorted({n for n, _ in times},
                   key=lambda s: (s.split("/")[0], int(s.split(":")[1].split("/")[0])))
    # BUILD/bench/bench_rhs is labelled BUILD; two builds of the same name by their full path
    short = [os.path.basename(os.path.dirname(os.path.dirname(b))) or b for b in a.binaries]
    name_of = {b: (sh if short.count(sh) == 1 else b) for b, sh in zip(a.binaries, short)}
    label = [f"{name_of[b]}:{t}t" for b, t in variants]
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
                       "runs": [{"binary": b, "threads": t, "label": label[k],
                                 "ms_per_round": {n: times[(n, k)] for n in names
                                                  if (n, k) in times}}
                                for k, (b, t) in enumerate(variants)]},
                      f, indent=1)
    if a.report_as:
        for t in threads:
            report_as(a.out, a.report_as, t, a.rounds, contexts[t], last[t], sys.argv)


if __name__ == "__main__":
    main()
