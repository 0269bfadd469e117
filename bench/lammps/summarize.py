#!/usr/bin/env python3
"""Summarizes scripts/lammps_compare.sh's raw runs into results.json and results.md.

Pair interactions per second (both codes): P(c) x passes / t, P(c) = unordered pairs {i, j} with
r_ij^2 < c^2, t = wall time per vdwsph RHS evaluation or per LAMMPS step's Pair section. Medians:
vdwsph, the median over rounds of each round's median evaluation time; LAMMPS, the median over
rounds of each round's median Pair time per step (5 timed runs a round, the warm-up run dropped).
The ratio is vdwsph / LAMMPS (above 1: vdwsph is faster per pair and pass).
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys

LAMMPS_PASSES = 2  # sph/rhosum (density) + sph/taitwater (force), one sweep each per step


def parse_lammps(path):
    """Timed runs of one LAMMPS log: the first run (warm-up) is dropped."""
    runs, cur, in_thermo = [], None, False
    with open(path) as f:
        for line in f:
            if line.startswith("Step v_pairs"):
                cur = {"pairs": []}
                in_thermo = True
                continue
            if in_thermo:
                m = re.match(r"^\s*(\d+)\s+(\d+)\s*$", line)
                if m:
                    cur["pairs"].append(int(m.group(2)))
                    continue
                in_thermo = False
            if cur is None:
                continue
            m = re.match(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", line)
            if m:
                cur.update(loop_s=float(m.group(1)), procs=int(m.group(2)), steps=int(m.group(3)),
                           atoms=int(m.group(4)))
            m = re.match(r"\s*([\d.]+)% CPU use", line)
            if m:
                cur["cpu_use"] = float(m.group(1)) / 100.0
            m = re.match(r"^(Pair|Neigh)\s*\|\s*(\S+)\s*\|\s*(\S+)\s*\|", line)
            if m:
                cur[m.group(1).lower() + "_s"] = float(m.group(3))
            m = re.match(r"^(Neighs|FullNghs):\s+(\S+) ave", line)
            if m:
                cur[m.group(1).lower() + "_with_skin"] = float(m.group(2))
            m = re.match(r"Neighbor list builds = (\d+)", line)
            if m:
                cur["neighbor_builds"] = int(m.group(1))
            if line.startswith("Dangerous builds"):
                runs.append(cur)
                cur = None
    if len(runs) < 2:
        sys.exit(f"summarize.py: {path}: fewer than 2 runs (warm-up + timed) in the LAMMPS log")
    for r in runs:
        for key in ("pair_s", "steps", "cpu_use"):
            if key not in r:
                sys.exit(f"summarize.py: {path}: a run without '{key}' (is it a LAMMPS screen log?)")
    return runs[1:]


def load(path):
    with open(path) as f:
        return json.load(f)


def git_state(root):
    def run(*args):
        try:
            return subprocess.run(["git", "-C", root, *args], capture_output=True, text=True,
                                  check=True).stdout.strip()
        except (OSError, subprocess.CalledProcessError):
            return ""
    return {"commit": run("rev-parse", "HEAD"),
            "uncommitted_files": len([l for l in run("status", "--porcelain").splitlines() if l])}


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--raw", required=True)
    ap.add_argument("--sizes", required=True)
    ap.add_argument("--cutoffs", required=True)
    ap.add_argument("--rounds", type=int, required=True)
    ap.add_argument("--integrator", required=True)
    ap.add_argument("--lammps", required=True)
    ap.add_argument("--timer-flags", required=True)
    ap.add_argument("--json", required=True)
    ap.add_argument("--md", required=True)
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    med = statistics.median

    rows, problems = [], []
    for n in a.sizes.split():
        for c in a.cutoffs.split():
            v_rounds, l_rounds = [], []
            for r in range(1, a.rounds + 1):
                tag = f"n{n}_c{c}_r{r}"
                v_rounds.append(load(os.path.join(a.raw, f"vdwsph_{tag}.json")))
                l_rounds.append(parse_lammps(os.path.join(a.raw, f"lammps_{tag}.log")))
            v0 = v_rounds[0]
            p_v = v0["pairs_brute_force_h0"]
            # Same pairs: every vdwsph list holds P(c), and LAMMPS counts the same P(c).
            for v in v_rounds:
                if not (v["pairs_pilot_list"] == v["pairs_final_list"] == v["pairs_brute_force_h0"]):
                    problems.append(f"N={n} c={c}: vdwsph lists {v['pairs_pilot_list']}/"
                                    f"{v['pairs_final_list']} != brute force {v['pairs_brute_force_h0']}")
            l_pairs = sorted({p for runs in l_rounds for run in runs for p in run["pairs"]})
            if l_pairs != [p_v]:
                problems.append(f"N={n} c={c}: LAMMPS pair counts {l_pairs} != vdwsph's {p_v}")
            p_l = med([p for runs in l_rounds for run in runs for p in run["pairs"]])

            v_t = [v["eval_s_median"] for v in v_rounds]
            v_cpu = [v["eval_cpu_s_median"] for v in v_rounds]
            per_eval = v0["pair_interactions_per_eval"]
            l_t = [med([run["pair_s"] / run["steps"] for run in runs]) for runs in l_rounds]
            # LAMMPS prints only wall times per section; its CPU share of the whole loop scales
            # the Pair time (an estimate: preemption is taken as spread evenly over the loop).
            l_cpu = [med([run["pair_s"] * run["cpu_use"] / run["steps"] for run in runs])
                     for runs in l_rounds]
            v_pips = per_eval / med(v_t)
            l_pips = LAMMPS_PASSES * p_l / med(l_t)
            ratio_rounds = [(per_eval / vt) / (LAMMPS_PASSES * p_l / lt) for vt, lt in zip(v_t, l_t)]
            last = l_rounds[-1][-1]
            rows.append({
                "n": int(n), "cutoff": float(c), "box_L": v0["box_L"],
                "pairs": p_v, "pairs_lammps": p_l,
                "mean_neighbors": 2.0 * p_v / int(n),
                "vdwsph": {
                    "h0": v0["h0"], "H0": v0["H0"], "adke": v0["adke"],
                    "passes_pilot": v0["passes_pilot"], "passes_final": v0["passes_final"],
                    "pair_interactions_per_eval": per_eval,
                    "eval_s_rounds": v_t, "eval_s_median": med(v_t),
                    "eval_cpu_s_median": med(v_cpu),
                    "neighbor_build_s_median": med([v["neighbor_build_s_median"] for v in v_rounds]),
                    "pair_interactions_per_s": v_pips,
                    "pair_interactions_per_cpu_s": per_eval / med(v_cpu),
                },
                "lammps": {
                    "passes": LAMMPS_PASSES, "integrator": a.integrator,
                    "steps_per_run": last["steps"], "timed_runs_per_round": len(l_rounds[0]),
                    "pair_s_per_step_rounds": l_t, "pair_s_per_step_median": med(l_t),
                    "pair_cpu_s_per_step_median": med(l_cpu),
                    "cpu_use_median": med([run["cpu_use"] for runs in l_rounds for run in runs]),
                    "neighbor_builds_last_run": last.get("neighbor_builds"),
                    "half_list_neighbors_with_skin": last.get("neighs_with_skin"),
                    "full_list_neighbors_with_skin": last.get("fullnghs_with_skin"),
                    "pair_interactions_per_s": l_pips,
                    "pair_interactions_per_cpu_s": LAMMPS_PASSES * p_l / med(l_cpu),
                },
                "ratio": v_pips / l_pips,
                # Each round times both codes back to back: the median of the rounds' own ratios
                # pairs times of the same minutes, which the ratio of the medians does not.
                "ratio_rounds_median": med(ratio_rounds),
                "ratio_rounds_min": min(ratio_rounds), "ratio_rounds_max": max(ratio_rounds),
                "ratio_cpu": (per_eval / med(v_cpu)) / (LAMMPS_PASSES * p_l / med(l_cpu)),
                # Informational: at rest the evaluation reuses its skin lists; this is the ratio
                # if one list build (timed apart) were paid on every evaluation.
                "ratio_with_a_build_per_eval":
                    per_eval / (med(v_t) + med([v["neighbor_build_s_median"] for v in v_rounds]))
                    / l_pips,
            })

    paper = []
    for n in a.sizes.split():
        pr = [load(os.path.join(a.raw, f"vdwsph_paper_n{n}_r{r}.json")) for r in range(1, a.rounds + 1)]
        p0 = pr[0]
        t = med([p["eval_s_median"] for p in pr])
        paper.append({"n": int(n), "h0": p0["h0"], "H0": p0["H0"], "adke": p0["adke"],
                      "pairs_pilot_list": p0["pairs_pilot_list"],
                      "pairs_final_list": p0["pairs_final_list"],
                      "pairs_final_within_h": p0["pairs_final_within_h"],
                      "passes_pilot": p0["passes_pilot"], "passes_final": p0["passes_final"],
                      "pair_interactions_per_eval": p0["pair_interactions_per_eval"],
                      "eval_s_median": t,
                      "pair_interactions_per_s": p0["pair_interactions_per_eval"] / t})

    load_start = ""
    try:
        with open(os.path.join(a.raw, "load_start.txt")) as f:
            load_start = f.read().strip()
    except OSError:
        pass
    with open("/proc/loadavg") as f:
        load_end = f.read().strip()
    result = {
        "definition": "pair interactions per second = P(c) x passes / t; P(c) = unordered pairs "
                      "{i,j}, i != j, with r_ij^2 < c^2; t = wall time of one vdwsph "
                      "SphRhs::evaluate() / of one LAMMPS step's Pair section",
        "machine": {"cpu": cpu_model(), "nproc": os.cpu_count(), "threads_per_code": 1,
                    "loadavg_start": load_start, "loadavg_end": load_end},
        "vdwsph": {**git_state(root), "timer_flags": a.timer_flags},
        "lammps": {"binary": a.lammps, "source": "Debian bookworm lammps 20220106.git7586adbb6a+ds1-2",
                   "flags": "CMAKE_BUILD_TYPE=Release (-O3 -DNDEBUG), serial, PKG_SPH=on",
                   "pair_style": "hybrid/overlay sph/rhosum 1 sph/taitwater",
                   "integrator": a.integrator},
        "rounds": a.rounds,
        "rows": rows, "paper_configuration": paper, "problems": problems,
    }
    with open(a.json, "w") as f:
        json.dump(result, f, indent=2)

    def passes_text(rows):
        counts = sorted({(r["vdwsph"]["passes_pilot"], r["vdwsph"]["passes_final"]) for r in rows})
        return " or ".join(f"{p} + {f} passes" for p, f in counts)

    md = ["# vdwsph vs LAMMPS: pair interactions per second", "",
          "Pair interactions per second = P(c) x passes / t, P(c) = unordered pairs with "
          "r^2 < c^2; t = wall time per vdwsph RHS evaluation (`SphRhs::evaluate`; at rest its skin "
          "lists are reused, no build) or per LAMMPS step (Pair section). vdwsph: h0 = H0 = c, ADKE off, all terms "
          f"on, {passes_text(rows)}; LAMMPS: sph/rhosum + sph/taitwater, 2 passes, fix {a.integrator}. "
          f"One thread each; medians over {a.rounds} rounds. Machine: {cpu_model()}, "
          f"{os.cpu_count()} cores shared (load average at start {load_start or '?'}, at end "
          f"{load_end}): wall times are noisy.", "",
          "| N | cutoff | P(c) | neighbors 2P/N | vdwsph ms/eval | vdwsph M pair/s | "
          "LAMMPS ms/step (Pair) | LAMMPS M pair/s | ratio vdwsph/LAMMPS | ratio, median of "
          "rounds | ratio range (rounds) | ratio, CPU time |",
          "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        v, l = r["vdwsph"], r["lammps"]
        md.append(f"| {r['n']} | {r['cutoff']:g} | {r['pairs']} | {r['mean_neighbors']:.1f} | "
                  f"{1e3 * v['eval_s_median']:.3g} | {v['pair_interactions_per_s'] / 1e6:.3g} | "
                  f"{1e3 * l['pair_s_per_step_median']:.3g} | "
                  f"{l['pair_interactions_per_s'] / 1e6:.3g} | {r['ratio']:.2f} | "
                  f"{r['ratio_rounds_median']:.2f} | {r['ratio_rounds_min']:.2f}-{r['ratio_rounds_max']:.2f} | {r['ratio_cpu']:.2f} |")
    md += ["", "vdwsph's list build, timed apart (at rest the evaluations above reuse the skin "
           "lists; in a run a build is needed when a particle has moved half the skin):", "",
           "| N | cutoff | build ms | build / evaluate | ratio with a build per evaluation |",
           "|---:|---:|---:|---:|---:|"]
    for r in rows:
        v = r["vdwsph"]
        md.append(f"| {r['n']} | {r['cutoff']:g} | {1e3 * v['neighbor_build_s_median']:.3g} | "
                  f"{v['neighbor_build_s_median'] / v['eval_s_median']:.0%} | "
                  f"{r['ratio_with_a_build_per_eval']:.2f} |")
    md += ["", "The paper's configuration (vdwsph only; h0 = 3.12, H0 = 6.24, ADKE on):", "",
           "| N | pilot pairs (h0) | final pairs (max(h,H)) | of which within h | "
           "pair interactions/eval | ms/eval | M pair/s |", "|---:|---:|---:|---:|---:|---:|---:|"]
    for p in paper:
        md.append(f"| {p['n']} | {p['pairs_pilot_list']} | {p['pairs_final_list']} | "
                  f"{p['pairs_final_within_h']} | {p['pair_interactions_per_eval']:.0f} | "
                  f"{1e3 * p['eval_s_median']:.3g} | {p['pair_interactions_per_s'] / 1e6:.3g} |")
    if problems:
        md += ["", "Problems:", ""] + [f"- {p}" for p in problems]
    with open(a.md, "w") as f:
        f.write("\n".join(md) + "\n")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
