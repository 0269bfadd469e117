#!/usr/bin/env python3
"""Every snapshot of a run beside its finite-drop theory: is the drop still relaxing?

    scripts/relaxation_series.py RUN_DIR [--from T] [--fit] [--vdwsph PATH] [--json]

Runs `vdwsph analyze SNAPSHOT --theory --json --no-plots -o SCRATCH` on each snapshot of RUN_DIR
at t >= T (default: all) and prints one row per snapshot: t, T_l and the deviations from the
theory at that snapshot's own T_l (measured / theory - 1, in %): rho_l, rho_v (ring and mass
count), R_e, sigma by the transmitted Young-Laplace pressure, by the virial route and by the
virial route against the estimator on the theory's profile (docs/analysis.md). The run folder is
not written to (the analyses go into a scratch folder that is removed), so a run still going can
be followed. A drop whose rows still move by more than the accuracy one wants has not reached
the equilibrium the comparison needs, whatever the equilibrium detector said
(docs/resolution_study.md, "The drops are still relaxing when the detector stops them").
`--fit` adds, for each column, the limit of x(t) = x_inf + A exp(-t / tau) fitted to the rows
(at least four; scipy's curve_fit), with tau and the fit's one-sigma error of x_inf: an estimate
of where the drop is going, not a measurement, and only as good as one exponential describes the
rows; a column whose fitted tau exceeds ten times the rows' span, or whose error exceeds the
change still to come, is left out (n/a). Exit 2 for a folder without snapshots or an analysis
that fails.
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile

import h5py

COLUMNS = [("rho_l", "rel_dev_rho_liquid"), ("ring", "rel_dev_rho_vapor"),
           ("count", "rel_dev_rho_vapor_count"), ("R_e", "rel_dev_R"),
           ("sigma_trans", "rel_dev_sigma_transmitted"), ("sigma_virial", "rel_dev_sigma_virial"),
           ("sigma_virial_on_profile", "rel_dev_sigma_virial_on_profile")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--from", dest="t_from", type=float, default=float("-inf"))
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--vdwsph", default=os.path.join(here, "..", "build", "vdwsph"))
    ap.add_argument("--json", action="store_true", help="one JSON object per row instead")
    ap.add_argument("--fit", action="store_true", help="fit x_inf + A exp(-t/tau) per column")
    args = ap.parse_args()
    snaps = sorted(glob.glob(os.path.join(args.run_dir, "snap_*.h5part")))
    if not snaps:
        print(f"relaxation_series: '{args.run_dir}' holds no snap_*.h5part", file=sys.stderr)
        return 2
    def time_of(path):
        with h5py.File(path, "r") as F:
            return float(F.attrs["time"])

    snaps = [s for s in snaps if time_of(s) >= args.t_from]
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for k, snap in enumerate(snaps):
            out = os.path.join(scratch, str(k))
            p = subprocess.run([args.vdwsph, "analyze", snap, "--theory", "--json", "--no-plots",
                                "-o", out], capture_output=True, text=True)
            if p.returncode != 0:
                print(f"relaxation_series: analyze {snap}: {p.stderr.strip()}", file=sys.stderr)
                return 2
            a = json.loads(p.stdout)
            t = a.get("finite_drop_theory") or {}
            row = {"t": a["time"], "T_l": a["T_liquid"], "snapshot": os.path.basename(snap)}
            for name, key in COLUMNS:
                v = t.get(key)
                row[name] = None if v is None else 100.0 * v
            rows.append(row)
    fits = fit_limits(rows) if args.fit else {}
    if args.json:
        for r in rows:
            print(json.dumps(r))
        if fits:
            print(json.dumps({"fit": fits}))
        return 0
    print("| t | T_l | " + " | ".join(n for n, _ in COLUMNS) + " |")
    print("|---|---|" + "---|" * len(COLUMNS))
    for r in rows:
        cells = ["n/a" if r[n] is None else f"{r[n]:+.2f} %" for n, _ in COLUMNS]
        print(f"| {r['t']:g} | {r['T_l']:.5f} | " + " | ".join(cells) + " |")
    if fits:
        cells = []
        for name in ["T_l"] + [n for n, _ in COLUMNS]:
            f = fits.get(name)
            fmt = "{:.5f} ± {:.5f}" if name == "T_l" else "{:+.2f} ± {:.2f} %"
            cells.append("n/a" if f is None else
                         fmt.format(f["limit"], f["error"]) + f" (τ {f['tau']:.0f})")
        print("| fit: t → ∞ | " + " | ".join(cells) + " |")
    return 0


def fit_limits(rows):
    """{column: {limit, error, tau}} of x_inf + A exp(-t/tau) over the rows, where it converges."""
    import numpy as np
    from scipy.optimize import curve_fit

    out = {}
    for name in ["T_l"] + [n for n, _ in COLUMNS]:
        pts = [(r["t"], r[name]) for r in rows if r[name] is not None]
        if len(pts) < 4:
            continue
        t, x = (np.array(v, dtype=float) for v in zip(*pts))
        t0 = t[0]
        model = lambda tt, xinf, a, tau: xinf + a * np.exp(-(tt - t0) / tau)
        try:
            p, cov = curve_fit(model, t, x, p0=(x[-1], x[0] - x[-1], 0.5 * (t[-1] - t0)),
                               maxfev=20000)
        except (RuntimeError, ValueError):
            continue
        if not (p[2] > 0 and np.all(np.isfinite(cov))):
            continue
        # A limit the rows do not determine: a time constant far beyond their span, or an error
        # as large as the change still to come.
        err = float(np.sqrt(cov[0, 0]))
        if p[2] > 10.0 * (t[-1] - t0) or (err > abs(p[0] - x[-1]) and err > 1e-9 * abs(x[-1])):
            continue
        out[name] = {"limit": float(p[0]), "error": err, "tau": float(p[2])}
    return out


if __name__ == "__main__":
    sys.exit(main())
