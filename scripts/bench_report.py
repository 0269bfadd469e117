#!/usr/bin/env python3
"""Writes the benchmark report (tables and plot) from the benchmark JSON of one results folder.

    scripts/bench_report.py [--results build/bench-results] [--out RESULTS/report.md]
                            [--baseline TAG] [--current TAG] [--rerun TAG] [--paired FILE]

Reads RESULTS/<tag>_1t.json and <tag>_2t.json (Google Benchmark, scripts/bench.sh) for the
current code and, where present, a baseline (a reference build, e.g. an older commit) and a
rerun of that baseline next to the current code; the alternating rounds of a baseline build and
the current one (scripts/bench_alternate.py --threads 1,2 --json, default RESULTS/paired.json);
and every RESULTS/callgrind_*.json (scripts/bench.sh --callgrind; names sort in the order shown).
Writes the report (markdown) to OUT and the plot rhs_per_particle.png beside it (gnuplot, pngcairo).
Nothing is written into the repository. Python 3 standard library only.
"""
import argparse
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

SIZES = [900, 3600, 14400, 57600]
PHASES = ["phase_neighbors", "phase_density", "phase_gradients", "phase_forces"]
STEPS = ["step_verlet-pc", "step_erk", "step_cvode-adams", "step_cvode-bdf"]


def load_run(path):
    """{(benchmark, N): {aggregate: record}} plus the context, or None if the file is missing."""
    if not os.path.exists(path):
        return None
    with open(path) as f:
        data = json.load(f)
    out = {}
    for b in data["benchmarks"]:
        m = re.match(r"([^/]+)/N:(\d+)/", b["run_name"])
        if not m:
            continue
        key = (m.group(1), int(m.group(2)))
        agg = b.get("aggregate_name", "single")
        if b.get("time_unit", "ms") != "ms":
            raise ValueError(f"{path}: {b['name']} not in ms")
        out.setdefault(key, {})[agg] = b
    return {"context": data["context"], "rows": out}


def median(run, name, n, field="real_time"):
    if not run:
        return None
    rec = run["rows"].get((name, n), {}).get("median")
    return None if rec is None or field not in rec else rec[field]


def cv(run, name, n):
    if not run:
        return None
    rec = run["rows"].get((name, n), {}).get("cv")
    return None if rec is None else 100.0 * rec["real_time"]


def fmt(v, digits=3):
    if v is None:
        return "–"
    if v == 0:
        return "0"
    a = abs(v)
    if a >= 100:
        return f"{v:.0f}"
    if a >= 10:
        return f"{v:.1f}"
    if a >= 1:
        return f"{v:.2f}"
    return f"{v:.{digits}g}"


def ratio(a, b):
    return None if a is None or b is None or b == 0 else a / b


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def context_line(label, run):
    if not run:
        return f"- {label}: not measured"
    c = run["context"]
    load = ", ".join(f"{x:.1f}" for x in c.get("load_avg", []))
    return (f"- {label}: {c.get('date', '?')}, {c.get('num_cpus', '?')} CPUs at "
            f"{c.get('mhz_per_cpu', '?')} MHz, OMP threads {c.get('omp_threads', '?')}, "
            f"load average {load}")


def section_context(runs):
    lines = ["Runs (load average = other jobs on this shared 2-core machine; wall times are only as",
             "good as it was quiet):", ""]
    for label, run in runs:
        lines.append(context_line(label, run))
    return "\n".join(lines)


def section_main_table(cur1, cur2):
    names = ["rhs", "rhs_fresh"] + PHASES + STEPS
    header = ["benchmark"] + [f"N={n}: 1t ms (cv%)" for n in SIZES] + \
             [f"N={n}: 2t ms" for n in SIZES] + ["pairs/s, 1t, N=57600"]
    rows = []
    for name in names:
        r = [f"`{name}`"]
        for n in SIZES:
            m = median(cur1, name, n)
            c = cv(cur1, name, n)
            r.append("–" if m is None else f"{fmt(m)} ({c:.0f})" if c is not None else fmt(m))
        for n in SIZES:
            r.append(fmt(median(cur2, name, n)))
        pps = median(cur1, name, 57600, "pairs_per_s")
        r.append("–" if pps is None else fmt(pps / 1e6) + "M")
        rows.append(r)
    return table(header, rows)


def section_before_after(base1, rerun1, cur1):
    names = ["rhs", "rhs_fresh"] + PHASES + STEPS
    header = ["benchmark", "N", "baseline wall", "baseline CPU", "rerun wall", "rerun CPU",
              "now wall", "now CPU", "speed-up (CPU)", "speed-up (wall, rerun)"]
    rows = []
    for name in names:
        for n in SIZES:
            b_w, b_c = median(base1, name, n), median(base1, name, n, "cpu_time")
            r_w, r_c = median(rerun1, name, n), median(rerun1, name, n, "cpu_time")
            c_w, c_c = median(cur1, name, n), median(cur1, name, n, "cpu_time")
            if name == "rhs_fresh": # the baseline rebuilds at every call: its rhs is rhs_fresh
                b_w, b_c = median(base1, "rhs", n), median(base1, "rhs", n, "cpu_time")
                r_w, r_c = median(rerun1, "rhs", n), median(rerun1, "rhs", n, "cpu_time")
            if c_w is None:
                continue
            rows.append([f"`{name}`", str(n), fmt(b_w), fmt(b_c), fmt(r_w), fmt(r_c), fmt(c_w),
                         fmt(c_c), fmt(ratio(b_c, c_c)), fmt(ratio(r_w, c_w))])
    return table(header, rows)


def per_particle(run, name="rhs", field="real_time"):
    """microseconds per particle per RHS, and nanoseconds per pair interaction."""
    out = {}
    for n in SIZES:
        t = median(run, name, n, field)
        pairs = median(run, name, n, "pairs")
        if t is not None:
            out[n] = (1e3 * t / n, 1e6 * t / pairs if pairs else None, pairs / n if pairs else None)
    return out


def section_scaling(base1, cur1, cur2):
    header = ["series", "N", "µs / particle / RHS", "ratio to N=900", "pairs / particle",
              "ns / pair", "ns / pair ratio to N=900"]
    rows = []
    for label, run, name, field in [("baseline, 1 thread, CPU", base1, "rhs", "cpu_time"),
                                    ("now `rhs`, 1 thread, wall", cur1, "rhs", "real_time"),
                                    ("now `rhs`, 1 thread, CPU", cur1, "rhs", "cpu_time"),
                                    ("now `rhs_fresh`, 1 thread, CPU", cur1, "rhs_fresh",
                                     "cpu_time"),
                                    ("now `step_verlet-pc`, 1 thread, CPU", cur1, "step_verlet-pc",
                                     "cpu_time"),
                                    ("now `rhs`, 2 threads, wall", cur2, "rhs", "real_time")]:
        pp = per_particle(run, name, field)
        if not pp:
            continue
        ref = pp.get(900)
        for n, (us, ns_pair, ppp) in pp.items():
            rows.append([label, str(n), fmt(us), fmt(ratio(us, ref[0]) if ref else None),
                         fmt(ppp), fmt(ns_pair),
                         fmt(ratio(ns_pair, ref[1]) if ref and ref[1] and ns_pair else None)])
    return table(header, rows)


def section_phases(cur1):
    header = ["N"] + [f"{p[6:]} ms (share)" for p in PHASES] + ["sum of phases", "`rhs_fresh`",
                                                                "`rhs`"]
    rows = []
    for n in SIZES:
        ts = [median(cur1, p, n) for p in PHASES]
        if any(t is None for t in ts):
            continue
        total = sum(ts)
        rows.append([str(n)] + [f"{fmt(t)} ({100 * t / total:.0f}%)" for t in ts] +
                    [fmt(total), fmt(median(cur1, "rhs_fresh", n)), fmt(median(cur1, "rhs", n))])
    return table(header, rows)


def section_threads(cur1, cur2, callgrind):
    header = ["benchmark", "N", "1 thread wall ms", "2 threads wall ms", "speed-up (wall)",
              "1t CPU / 2t main-thread CPU"]
    rows = []
    for name in ["rhs", "rhs_fresh"] + PHASES + ["step_verlet-pc"]:
        for n in SIZES:
            a, b = median(cur1, name, n), median(cur2, name, n)
            ac, bc = median(cur1, name, n, "cpu_time"), median(cur2, name, n, "cpu_time")
            if a is None or b is None:
                continue
            rows.append([f"`{name}`", str(n), fmt(a), fmt(b), fmt(ratio(a, b)), fmt(ratio(ac, bc))])
    out = table(header, rows)
    if callgrind:
        last = callgrind[-1]
        two = last.get("two_threads_max_thread", {})
        lines = ["", "", f"Instruction counts with 2 threads (callgrind `{last['tag']}`, N = "
                 f"{last['N']}): the busiest thread's share bounds the speed-up the work split "
                 "allows.", ""]
        rows2 = []
        for mode in ["rhs", "verlet"]:
            one = last["instructions"].get(mode)
            busiest = two.get(mode)
            if one and busiest:
                rows2.append([f"`{mode}`", f"{one / 1e6:.1f}M", f"{busiest / 1e6:.1f}M",
                              fmt(one / busiest)])
        if rows2:
            lines.append(table(["mode", "1 thread Ir", "2 threads: busiest thread Ir",
                                "speed-up bound"], rows2))
        out += "\n".join(lines)
    return out


def section_callgrind(callgrind):
    modes = ["rhs", "rhs_fresh", "neighbors", "density", "gradients", "forces", "verlet"]
    header = ["step"] + [f"`{m}`" for m in modes] + ["`verlet` vs previous",
                                                     "`verlet` vs baseline"]
    rows = []
    base = prev = None
    for c in callgrind:
        ins = c["instructions"]
        r = [f"`{c['tag']}`"] + [f"{ins[m] / 1e6:.1f}M" if m in ins else "–" for m in modes]
        cur = ins.get("verlet") or ins.get("rhs")
        if base is None:
            base = cur
        r += [fmt(ratio(prev, cur)) if prev else "–", fmt(ratio(base, cur))]
        prev = cur
        rows.append(r)
    return table(header, rows)


def load_paired(path):
    """Alternating rounds of scripts/bench_alternate.py --json (first binary: the baseline, last:
    the current code): {"base", "now", "two": {(benchmark, N): [ms per round]}, "rounds"}, or
    None without a file."""
    if not path or not os.path.exists(path):
        return None
    with open(path) as f:
        data = json.load(f)
    first, last = data["binaries"][0], data["binaries"][-1]
    out = {"base": {}, "now": {}, "two": {}, "rounds": data["rounds"], "date": data.get("date")}
    for run in data.get("runs", []):
        side = ("base" if run["binary"] == first and run["threads"] == 1 and first != last else
                "now" if run["binary"] == last and run["threads"] == 1 else
                "two" if run["binary"] == last and run["threads"] == 2 else None)
        if side is None:
            continue
        for name, ms in run["ms_per_round"].items():
            m = re.match(r"([^/]+)/N:(\d+)/", name)
            if m:
                out[side][(m.group(1), int(m.group(2)))] = ms
    return out


def med(values):
    v = sorted(x for x in values if x is not None)
    if not v:
        return None
    m = len(v) // 2
    return v[m] if len(v) % 2 else 0.5 * (v[m - 1] + v[m])


def section_paired(paired):
    if not paired:
        return ("(no paired rounds: scripts/bench_alternate.py --threads 1,2 --json FILE "
                "BASELINE/bench/bench_rhs build/bench/bench_rhs, then --paired FILE)")
    lines = [f"{paired['rounds']} rounds ({paired['date']}), each running the baseline binary "
             "(1 thread) and the current binary (1 and 2 threads) in turn, so that the drift of "
             "the machine's speed between rounds cancels in the ratios. Medians over the rounds, "
             "and of the per-round ratios.", ""]
    header = ["benchmark", "N", "baseline ms", "now ms", "speed-up", "now 2 threads ms",
              "2-thread speed-up", "now µs / particle", "ratio to N=900"]
    rows = []
    per_particle_ref = {}
    for name, n in sorted(paired["now"], key=lambda k: (k[0], k[1])):
        base = paired["base"].get((name, n), [])
        now = paired["now"][(name, n)]
        two = paired["two"].get((name, n), [])
        speed = med([ratio(b, c) for b, c in zip(base, now)])
        speed2 = med([ratio(c, t) for c, t in zip(now, two)])
        us = None if med(now) is None else 1e3 * med(now) / n
        if n == 900:
            per_particle_ref[name] = us
        ref = per_particle_ref.get(name)
        rows.append([f"`{name}`", str(n), fmt(med(base)), fmt(med(now)), fmt(speed),
                     fmt(med(two)), fmt(speed2), fmt(us), fmt(ratio(us, ref))])
    lines.append(table(header, rows))
    return "\n".join(lines)


def paired_per_particle(paired, name):
    """{N: (µs per particle,)} from the current binary's medians over the paired rounds."""
    out = {}
    for n in SIZES:
        t = med(paired["now"].get((name, n), []))
        if t is not None:
            out[n] = (1e3 * t / n,)
    return out


def plot(base1, cur1, cur2, rounds, png):
    if not shutil.which("gnuplot"):
        print("bench_report.py: gnuplot not found, plot skipped", file=sys.stderr)
        return False
    # The current runs, against the baseline and (when recorded) the paired rounds.
    series = [("baseline, 1 thread (CPU time)", per_particle(base1, "rhs", "cpu_time"))]
    if rounds:
        series.append(("paired rounds, this build, 1 thread",
                       paired_per_particle(rounds, "rhs")))
    series += [("now, list reused, 1 thread", per_particle(cur1, "rhs", "real_time")),
               ("now, list rebuilt at every call, 1 thread",
                per_particle(cur1, "rhs_fresh", "real_time")),
               ("now, Verlet-PC step, 1 thread", per_particle(cur1, "step_verlet-pc", "real_time")),
               ("now, list reused, 2 threads", per_particle(cur2, "rhs", "real_time"))]
    series = [(t, s) for t, s in series if s]
    with tempfile.TemporaryDirectory() as tmp:
        plots = []
        for k, (title, s) in enumerate(series):
            path = os.path.join(tmp, f"s{k}.dat")
            with open(path, "w") as f:
                for n in sorted(s):
                    f.write(f"{n} {s[n][0]}\n")
            plots.append(f"'{path}' using 1:2 with linespoints lw 2 title '{title}'")
        script = os.path.join(tmp, "plot.gp")
        with open(script, "w") as f:
            f.write(f"""set terminal pngcairo size 900,560 font 'sans,11'
set output '{png}'
set logscale x
set xtics (900, 3600, 14400, 57600)
set xlabel 'N (particles)'
set ylabel 'wall time per particle per RHS (µs)'
set yrange [0:*]
set grid
set key top left
set title 'SPH right-hand side: cost per particle (default drop scaled at fixed spacing)'
plot {', '.join(plots)}
""")
        subprocess.run(["gnuplot", script], check=True)
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap.add_argument("--results", default=os.path.join(root, "build", "bench-results"))
    ap.add_argument("--out", help="report file (default RESULTS/report.md)")
    ap.add_argument("--baseline", default="baseline")
    ap.add_argument("--rerun", default="baseline_rerun")
    ap.add_argument("--current", default="current")
    ap.add_argument("--paired", metavar="FILE",
                    help="alternating rounds (scripts/bench_alternate.py --json; default "
                         "RESULTS/paired.json)")
    a = ap.parse_args()

    def run(tag, t):
        return load_run(os.path.join(a.results, f"{tag}_{t}t.json"))

    base1, base2 = run(a.baseline, 1), run(a.baseline, 2)
    rerun1, rerun2 = run(a.rerun, 1), run(a.rerun, 2)
    cur1, cur2 = run(a.current, 1), run(a.current, 2)
    if not cur1:
        sys.exit(f"bench_report.py: {a.results}/{a.current}_1t.json missing (run scripts/bench.sh)")
    paired = load_paired(a.paired or os.path.join(a.results, "paired.json"))
    callgrind = []
    for path in sorted(glob.glob(os.path.join(a.results, "callgrind_*.json"))):
        with open(path) as f:
            callgrind.append(json.load(f))

    out = a.out or os.path.join(a.results, "report.md")
    png_name = "rhs_per_particle.png"
    have_plot = plot(base1, cur1, cur2, paired, os.path.join(os.path.dirname(out) or ".", png_name))
    parts = [
        "### Runs", section_context([("baseline, 1 thread", base1), ("baseline, 2 threads", base2),
                                     ("baseline rerun, 1 thread", rerun1),
                                     ("baseline rerun, 2 threads", rerun2),
                                     ("now, 1 thread", cur1), ("now, 2 threads", cur2)]),
        "### Paired before/after and thread speed-up (the fair wall-clock comparison)",
        section_paired(paired),
        "### Benchmark table (now)",
        "Medians of the repetitions, milliseconds per call (per step for `step_*`); cv = "
        "coefficient of variation of the repetitions.",
        section_main_table(cur1, cur2),
        "### Before and after (1 thread)",
        "CPU = the benchmark thread's CPU time, which the other jobs on the machine disturb far "
        "less than the wall time; the baseline rebuilt its lists at every call, so its `rhs` is "
        "compared with both `rhs` and `rhs_fresh`. The rerun is the baseline binary measured next "
        "to the current one.",
        section_before_after(base1, rerun1, cur1),
        "### Time per particle per RHS against N",
        (f"![time per particle per RHS]({png_name})" if have_plot else "(plot not generated)"),
        section_scaling(base1, cur1, cur2),
        "### Per-phase breakdown (now, 1 thread)",
        section_phases(cur1),
        "### Thread speed-up (now, from the runs above)",
        section_threads(cur1, cur2, callgrind),
        "### Instruction counts (callgrind, 1 thread)",
        "Instructions per call at N = 3,600 (`verlet`: per Verlet-PC step, list rebuilds "
        "included); the ratios use `verlet` (or `rhs` where missing).",
        section_callgrind(callgrind),
    ]
    with open(out, "w") as f:
        f.write("# Benchmark report (scripts/bench_report.py)\n\n" + "\n\n".join(parts) + "\n")
    print(f"wrote {out}" + (f" and {png_name}" if have_plot else ""))


if __name__ == "__main__":
    main()
