#!/usr/bin/env python3
"""Every close pair of a run's snapshots, and whether it parts again.

    scripts/pair_episodes.py RUN_DIR [--floor F]

Reads RUN_DIR/snap_*.h5part in time order and finds, in each, every pair of particles closer than
F x lattice.spacing (F = 0.1, the health check's pair floor; periodic minimum image). A pair's
episode runs from the first snapshot that finds it below the floor to the last one in a row that
does. For each episode this prints the two particle ids, its first and last snapshot times, its
closest distance (in lattice spacings) and the particles' mean density there; then a summary: the
number of episodes, the longest, and how many are still below the floor at the last snapshot (a
bound pair is; a pair that parts again is not). Run with `health.pair_floor = 0` and a short
`output.snapshot_every` to follow the pairs that the check would have stopped at
(docs/pairing.md, "Pairs that part again"). Exit 2 for a folder without snapshots.
"""
import argparse
import glob
import os
import sys

import h5py
import numpy as np
from scipy.spatial import cKDTree


def snapshot(path):
    with h5py.File(path, "r") as F:
        steps = [k for k in F if k.startswith("Step")]
        if len(steps) != 1:
            raise ValueError(f"{path}: not a snapshot (expected one Step# group)")
        g = F[steps[0]]
        x, y, rho = (np.asarray(g[k][:], dtype=float) for k in ("x", "y", "rho"))
        ids = np.asarray(g["id"][:], dtype=np.int64)
        return (float(F.attrs["time"]), float(F.attrs["box_length"]),
                float(F.attrs["lattice.spacing"]), x, y, rho, ids)


def close_pairs(x, y, L, radius):
    """{(i, j): distance} for every minimum-image pair closer than radius (indices, i < j)."""
    pts = np.column_stack([np.mod(x, L), np.mod(y, L)])
    pts[pts >= L] = 0.0  # np.mod of a tiny negative value can round to L
    tree = cKDTree(pts, boxsize=L)
    out = {}
    for i, j in tree.query_pairs(radius):
        d = pts[j] - pts[i]
        d -= L * np.round(d / L)
        out[(min(i, j), max(i, j))] = float(np.hypot(*d))
    return out


def episodes(run_dir, floor):
    files = sorted(glob.glob(os.path.join(run_dir, "snap_*.h5part")))
    if not files:
        raise ValueError(f"{run_dir}: no snap_*.h5part")
    open_, done, t_last = {}, [], None
    for f in files:
        t, L, dx0, x, y, rho, ids = snapshot(f)
        now = {}
        for (i, j), d in close_pairs(x, y, L, floor * dx0).items():
            key = tuple(sorted((int(ids[i]), int(ids[j]))))
            e = open_.get(key) or {"pair": key, "first": t, "closest": np.inf, "rho": 0.0}
            e["last"] = t
            if d / dx0 < e["closest"]:
                e["closest"], e["rho"] = d / dx0, 0.5 * (rho[i] + rho[j])
            now[key] = e
        done += [e for k, e in open_.items() if k not in now]
        open_, t_last = now, t
    return done, list(open_.values()), t_last


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run", help="run folder with snap_*.h5part")
    ap.add_argument("--floor", type=float, default=0.1, help="in lattice spacings (default 0.1)")
    args = ap.parse_args()
    try:
        parted, bound, t_last = episodes(args.run, args.floor)
    except (OSError, KeyError, ValueError) as e:
        print(f"pair_episodes.py: {e}", file=sys.stderr)
        return 2
    every = sorted(parted + bound, key=lambda e: (e["first"], e["pair"]))
    for e in every:
        state = "still below at the last snapshot" if e in bound else "parted"
        print(f"particles {e['pair'][0]} and {e['pair'][1]}: below {args.floor:g} dx0 from "
              f"t = {e['first']:g} to {e['last']:g}, closest {e['closest']:.4f} dx0, "
              f"rho {e['rho']:.4g}: {state}")
    longest = max((e["last"] - e["first"] for e in every), default=0.0)
    print(f"{len(every)} episodes below {args.floor:g} dx0 up to t = {t_last:g}; longest "
          f"{longest:g} (between snapshots); {len(bound)} still below at the last snapshot")
    return 0


if __name__ == "__main__":
    sys.exit(main())
