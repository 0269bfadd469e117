#!/usr/bin/env python3
"""Resolution study of one drop against its finite-drop theory (docs/resolution_study.md).

The same physical drop (box, total mass, initial square, H0, K, ADKE's k and epsilon) at several
lattice spacings: level nx has nx^2 particles of mass m0 (nx0/nx)^2 on spacing dx0 nx0/nx, with
h0 scaled like dx. Mode "converging" fixes the cohesive range (adke.scale_long_range = false), the
ADKE reference density (the initial density m0/dx0^2) and caps h at H0 (adke.lambda_max = H0/h0);
mode "paper" keeps the paper's ADKE. Each level runs to equilibrium through `vdwsph sweep` (so the
study resumes where it stopped), is analyzed with `vdwsph analyze --theory`, and the table gives
each observable beside the theory of that drop at its own T_l, the observed order of the deviation
between the finest levels, a Richardson estimate of the limit and the wall time of each level.

  scripts/resolution_study.py CASE -o DIR [--levels 30,40,60] [--mode converging|paper]
                              [--set key=value ...] [--vdwsph build/vdwsph] [--jobs 1]
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tomllib


def fail(msg, code=2):
    print(f"resolution_study: {msg}", file=sys.stderr)
    sys.exit(code)


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    return json.dumps(v)


def parse_sets(sets):
    out = {}
    for s in sets:
        if "=" not in s:
            fail(f"--set '{s}': expected section.key=value")
        k, v = s.split("=", 1)
        try:
            out[k] = tomllib.loads(f"x = {v}")["x"]
        except tomllib.TOMLDecodeError:
            out[k] = v
    return out


def case_value(case, sets, key, default=None):
    if key in sets:
        return sets[key]
    sec, name = key.split(".")
    return case.get(sec, {}).get(name, default)


def level_overrides(case, sets, nx, mode):
    nx0 = case_value(case, sets, "lattice.nx")
    if case_value(case, sets, "lattice.ny") != nx0:
        fail("the case's lattice must be square (lattice.nx = lattice.ny)")
    dx0 = case_value(case, sets, "lattice.spacing")
    m0 = case_value(case, sets, "fluid.mass")
    h00 = case_value(case, sets, "kernel.h0")
    H0 = case_value(case, sets, "kernel.H0")
    r = lambda v: float("%.10g" % v)
    dx = r(dx0 * nx0 / nx)
    h0 = r(h00 * nx0 / nx)
    o = {"lattice.nx": nx, "lattice.ny": nx, "lattice.spacing": dx,
         "fluid.mass": r(m0 * (nx0 / nx) ** 2), "kernel.h0": h0}
    if mode == "converging":
        o["adke.lambda_max"] = r(H0 / h0)
    return o


def write_sweep(path, case_file, sets, levels, case, mode):
    common = {"equilibrium.enabled": True, "output.splash": False, "output.plots": False}
    common.update(sets)
    if mode == "converging":
        common["adke.scale_long_range"] = False
        common["adke.reference_density"] = float(
            "%.10g" % (case_value(case, sets, "fluid.mass")
                       / case_value(case, sets, "lattice.spacing") ** 2))
    lines = ["[sweep]", 'name = "resolution"', f"template = {json.dumps(os.path.abspath(case_file))}",
             "jobs = 1", "", "[set]"]
    lines += [f'"{k}" = {toml_value(v)}' for k, v in sorted(common.items())]
    for nx in levels:
        lines += ["", "[[runs]]"]
        lines += [f'"{k}" = {toml_value(v)}' for k, v in level_overrides(case, sets, nx, mode).items()]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def richardson(dx, e):
    """e = e_inf + C dx^p through the three finest levels: (p, e_inf), NaN where no p in
    [0.5, 8] fits (a deviation that is not yet monotone in dx has no asymptotic order)."""
    nan = (float("nan"), float("nan"))
    if len(dx) < 3 or not all(isinstance(v, float) and math.isfinite(v) for v in e[-3:]):
        return nan
    (d1, d2, d3), (e1, e2, e3) = dx[-3:], e[-3:]
    if e2 == e3 or (e1 - e2) * (e2 - e3) <= 0:
        return nan
    target = (e1 - e2) / (e2 - e3)
    g = lambda q: (d1 ** q - d2 ** q) / (d2 ** q - d3 ** q) - target
    lo, hi = 0.5, 8.0  # below 1/2 the levels are read as not yet asymptotic
    if g(lo) * g(hi) > 0:
        return nan
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if g(lo) * g(mid) <= 0:
            hi = mid
        else:
            lo = mid
    q = 0.5 * (lo + hi)
    C = (e2 - e3) / (d2 ** q - d3 ** q)
    return q, e3 - C * d3 ** q


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--levels", default="30,40,60")
    ap.add_argument("--mode", choices=["converging", "paper"], default="converging")
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--vdwsph", default=os.path.join(os.path.dirname(__file__), "..", "build", "vdwsph"))
    ap.add_argument("--report-only", action="store_true", help="tabulate the levels that exist")
    a = ap.parse_args()
    try:
        levels = sorted({int(x) for x in a.levels.split(",")})
    except ValueError:
        fail(f"--levels '{a.levels}': expected integers such as 30,40,60")
    if len(levels) < 2 or levels[0] < 2:
        fail(f"--levels '{a.levels}': at least two lattice sizes >= 2")
    try:
        with open(a.case, "rb") as f:
            case = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"case '{a.case}': {e}")
    sets = parse_sets(a.set)
    os.makedirs(a.output, exist_ok=True)
    sweep_file = os.path.join(a.output, "resolution.toml")
    write_sweep(sweep_file, a.case, sets, levels, case, a.mode)
    runs = os.path.join(a.output, "runs")
    if not a.report_only:
        rc = subprocess.call([a.vdwsph, "sweep", sweep_file, "-o", runs])
        if rc != 0:
            fail(f"vdwsph sweep exited with {rc}", rc)
    listing = subprocess.run([a.vdwsph, "sweep", sweep_file, "-o", runs, "--dry-run"],
                             capture_output=True, text=True)
    names = [ln.split()[0] for ln in (listing.stdout + listing.stderr).splitlines()
             if ln.startswith("  ")]
    rows = []
    for nx, name in zip(levels, names):
        d = os.path.join(runs, name)
        if not os.path.exists(os.path.join(d, "sweep_result.json")):
            continue
        res = json.load(open(os.path.join(d, "sweep_result.json")))
        an = subprocess.run([a.vdwsph, "analyze", d, "--json", "--no-plots", "--theory"],
                            capture_output=True, text=True)
        if an.returncode != 0:
            print(f"level nx = {nx}: analyze failed: {an.stderr.strip()}", file=sys.stderr)
            continue
        j = json.loads(an.stdout)
        eq = json.load(open(os.path.join(d, "equilibrium.json"))) if os.path.exists(
            os.path.join(d, "equilibrium.json")) else {}
        th = j.get("finite_drop_theory", {})
        o = level_overrides(case, sets, nx, a.mode)
        rows.append({"nx": nx, "N": nx * nx, "dx": o["lattice.spacing"], "status": res.get("status"),
                     "equilibrium": eq.get("reached"), "t": j["time"],
                     "wall_s": res.get("wall_seconds"), "T_l": j["T_liquid"],
                     "rho_l": j["rho_liquid"], "rho_v": j["rho_vapor"],
                     "rho_v_count": j.get("rho_vapor_count"), "R": j["R_equimolar"],
                     "sigma_dynamic": j.get("sigma_dynamic"), "sigma_vdw": j["sigma"],
                     "theory_drop": th.get("drop_exists"), "theory_rho_l": th.get("rho_liquid"),
                     "theory_rho_v": th.get("rho_vapor"), "theory_R": th.get("R_equimolar"),
                     "theory_sigma_laplace": th.get("sigma_laplace"),
                     "dev_rho_l": th.get("rel_dev_rho_liquid"), "dev_rho_v": th.get("rel_dev_rho_vapor"),
                     "dev_rho_v_count": th.get("rel_dev_rho_vapor_count"),
                     "dev_R": th.get("rel_dev_R"), "dev_sigma": th.get("rel_dev_sigma_dynamic"),
                     "sigma_virial": j.get("sigma_virial"),
                     "theory_sigma_virial": th.get("sigma_virial"),
                     "dev_sigma_virial": th.get("rel_dev_sigma_virial"),
                     "theory_note": th.get("note", "")})
    f = lambda v, fmt: (fmt % v) if isinstance(v, (int, float)) and math.isfinite(v) else "—"
    devs = ["dev_rho_l", "dev_rho_v", "dev_rho_v_count", "dev_R", "dev_sigma", "dev_sigma_virial"]
    out = ["# Resolution study", "", f"case `{a.case}`, mode `{a.mode}`, overrides {a.set or 'none'}", "",
           "| N | Δx | eq. | t | wall s | T_l | ρ_l (theory) | ρ_v ring (theory) | ρ_v count | R (theory) | σ_dyn (theory σ_L) | σ_virial (theory) | dev ρ_l | dev ρ_v | dev ρ_v count | dev R | dev σ_dyn | dev σ_virial |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append("| " + " | ".join([
            str(r["N"]), f(r["dx"], "%.4g"), "yes" if r["equilibrium"] else "no", f(r["t"], "%g"),
            f(r["wall_s"], "%.0f"), f(r["T_l"], "%.4f"),
            f"{f(r['rho_l'], '%.4f')} ({f(r['theory_rho_l'], '%.4f')})",
            f"{f(r['rho_v'], '%.4f')} ({f(r['theory_rho_v'], '%.4f')})", f(r["rho_v_count"], "%.4f"),
            f"{f(r['R'], '%.2f')} ({f(r['theory_R'], '%.2f')})",
            f"{f(r['sigma_dynamic'], '%.3f')} ({f(r['theory_sigma_laplace'], '%.3f')})",
            f"{f(r['sigma_virial'], '%.3f')} ({f(r['theory_sigma_virial'], '%.3f')})"]
            + [f(100 * r[k], "%+.2f %%") if isinstance(r[k], float) else "—" for k in devs]) + " |")
        if not r["theory_drop"]:
            out.append(f"|  | theory: no drop ({r['theory_note']}) |" + " |" * 16)
    if len(rows) >= 3:
        out += ["", "Each deviation fitted as e_inf + C dx^p through the three finest levels: the "
                    "observed order p and the limit e_inf (— where the deviation is not monotone "
                    "in dx, so that no order can be read off yet):", "",
                "| deviation | order p | limit e_inf |", "|---|---|---|"]
        for k in devs:
            q, lim = richardson([r["dx"] for r in rows], [r[k] for r in rows])
            out.append(f"| {k} | {f(q, '%.2f')} | {f(100 * lim, '%+.2f %%')} |")
    text = "\n".join(out) + "\n"
    with open(os.path.join(a.output, "resolution.md"), "w") as fo:
        fo.write(text)
    with open(os.path.join(a.output, "resolution.json"), "w") as fo:
        json.dump(rows, fo, indent=1)
    print(text)
    dat = os.path.join(a.output, "resolution.dat")
    with open(dat, "w") as fo:
        fo.write("# dx |dev_rho_l| |dev_rho_v| |dev_rho_v_count| |dev_sigma| |dev_sigma_virial|\n")
        for r in rows:
            vals = [abs(r[k]) if isinstance(r[k], float) else float("nan")
                    for k in ("dev_rho_l", "dev_rho_v", "dev_rho_v_count", "dev_sigma",
                              "dev_sigma_virial")]
            fo.write(" ".join(["%.8g" % r["dx"]] + ["%.8g" % v for v in vals]) + "\n")
    gp = os.path.join(a.output, "resolution.gp")
    with open(gp, "w") as fo:
        fo.write(f"""set terminal pngcairo size 1100,600 font ',12'
set output '{os.path.join(a.output, 'resolution.png')}'
set logscale xy
set xlabel 'lattice spacing Δx'
set ylabel '|measured / finite-drop theory − 1|'
set title 'Resolution study ({a.mode}): deviation from the finite-drop theory'
set key outside right
set grid
plot '{dat}' u 1:2 w lp pt 7 t 'ρ_l', '' u 1:3 w lp pt 5 t 'ρ_v (ring mean)', \\
     '' u 1:4 w lp pt 9 t 'ρ_v (mass count)', '' u 1:5 w lp pt 11 t 'σ (Young–Laplace, dynamic p)', \
     '' u 1:6 w lp pt 13 t 'σ (virial)', \
     0.003 w l dt 2 lc 1 t 'target ρ_l (0.3 %)', 0.05 w l dt 2 lc 2 t 'target ρ_v (5 %)', \
     0.1 w l dt 2 lc 4 t 'target σ (10 %)'
""")
    if subprocess.call(["gnuplot", gp]) != 0:
        print("resolution_study: gnuplot failed; resolution.gp kept", file=sys.stderr)


if __name__ == "__main__":
    main()
