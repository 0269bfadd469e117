#!/usr/bin/env python3
"""Every snapshot of a run beside its finite-drop theory: is the drop still relaxing?

    scripts/relaxation_series.py RUN_DIR [--from T] [--vdwsph PATH] [--json]

Runs `vdwsph analyze SNAPSHOT --theory --json --no-plots -o SCRATCH` on each snapshot of RUN_DIR
at t >= T (default: all) and prints one row per snapshot: t, T_l and the deviations from the
theory at that snapshot's own T_l (measured / theory - 1, in %): rho_l, rho_v (ring and mass
count), R_e, sigma by the transmitted Young-Laplace pressure, by the virial route and by the
virial route against the estimator on the theory's profile (docs/analysis.md). The run folder is
not written to (the analyses go into a scratch folder that is removed), so a run still going can
be followed. A drop whose rows still move by more than the accuracy one wants has not reached
the equilibrium the comparison needs, whatever the equilibrium detector said
(docs/resolution_study.md, "The drops are still relaxing when the detector stops them").
Exit 2 for a folder without snapshots or an analysis that fails.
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
    if args.json:
        for r in rows:
            print(json.dumps(r))
        return 0
    print("| t | T_l | " + " | ".join(n for n, _ in COLUMNS) + " |")
    print("|---|---|" + "---|" * len(COLUMNS))
    for r in rows:
        cells = ["n/a" if r[n] is None else f"{r[n]:+.2f} %" for n, _ in COLUMNS]
        print(f"| {r['t']:g} | {r['T_l']:.5f} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
