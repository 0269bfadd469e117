#!/usr/bin/env python3
"""Where a run's particle pair formed, and whether it sits on a symmetry line of its lattice.

    scripts/pair_site.py RUN_DIR|failed.h5part [...]

A run that the health check stops for pairing (two particles closer than 0.1 dx) leaves its
failing state in RUN_DIR/failed.h5part. For each, this prints the time, the closest pair (minimum
image in the periodic box), the two particles' density and h, and the symmetry lines of the
initial lattice that the pair lies on. The initial square is centred in the box, so the lines
x = L/2, y = L/2, x = 0 and y = 0 (the periodic boundary, midway between images) and the two
diagonals through the centre are mirror lines of a perfect lattice; a symmetric collapse's flow
converges on them (docs/pairing.md). A pair counts as on a line when both particles lie within
0.05 dx0 of it, or as a mirror pair across it when its midpoint does and the pair is within
0.05 dx0 of normal to it (dx0 = lattice.spacing).
"""
import argparse
import math
import os
import sys

import h5py
import numpy as np


def closest_pair(x, y, L):
    """The closest pair (minimum image) by a cell grid of about one mean spacing."""
    n = len(x)
    c = max(L / max(int(math.sqrt(n)), 1), 1e-9)
    nc = max(int(L // c), 1)
    c = L / nc
    ix = np.floor(x / c).astype(int) % nc
    iy = np.floor(y / c).astype(int) % nc
    cells = {}
    for i in range(n):
        cells.setdefault((ix[i], iy[i]), []).append(i)
    best = (math.inf, -1, -1)
    for (cx, cy), members in cells.items():
        cand = []
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                cand += cells.get(((cx + dx) % nc, (cy + dy) % nc), [])
        cand = np.array(sorted(set(cand)))
        for i in members:
            ddx = x[cand] - x[i]
            ddy = y[cand] - y[i]
            ddx -= L * np.round(ddx / L)
            ddy -= L * np.round(ddy / L)
            d = np.hypot(ddx, ddy)
            d[cand == i] = math.inf
            k = int(np.argmin(d))
            if d[k] < best[0]:
                best = (float(d[k]), i, int(cand[k]))
    return best


def line_distance(px, py, line, L):
    """Distance of (px, py) from a symmetry line, periodic in both directions."""
    def wrap(v):
        return (v + L / 2) % L - L / 2
    if line == "x = L/2":
        return abs(wrap(px - L / 2))
    if line == "x = 0":
        return abs(wrap(px))
    if line == "y = L/2":
        return abs(wrap(py - L / 2))
    if line == "y = 0":
        return abs(wrap(py))
    u, v = wrap(px - L / 2), wrap(py - L / 2)
    return abs(u - v) / math.sqrt(2) if line == "diagonal" else abs(u + v) / math.sqrt(2)


LINES = ("x = L/2", "x = 0", "y = L/2", "y = 0", "diagonal", "anti-diagonal")
NORMALS = {"x = L/2": (1, 0), "x = 0": (1, 0), "y = L/2": (0, 1), "y = 0": (0, 1),
           "diagonal": (1 / math.sqrt(2), -1 / math.sqrt(2)),
           "anti-diagonal": (1 / math.sqrt(2), 1 / math.sqrt(2))}


def site(path):
    f = os.path.join(path, "failed.h5part") if os.path.isdir(path) else path
    with h5py.File(f, "r") as F:
        steps = [k for k in F if k.startswith("Step")]
        if len(steps) != 1:
            raise ValueError(f"{f}: not a snapshot (expected one Step# group)")
        g = F[steps[0]]
        x, y, rho, h = (np.asarray(g[k][:], dtype=float) for k in ("x", "y", "rho", "h"))
        L = float(F.attrs["box_length"])
        t = float(F.attrs["time"])
        dx0 = float(F.attrs["lattice.spacing"])
        jitter = float(F.attrs["lattice.jitter"]) if "lattice.jitter" in F.attrs else 0.0
    d, i, j = closest_pair(x, y, L)
    sx = x[j] - x[i] - L * round((x[j] - x[i]) / L)
    sy = y[j] - y[i] - L * round((y[j] - y[i]) / L)
    mx, my = x[i] + sx / 2, y[i] + sy / 2
    tol = 0.05 * dx0
    tags = []
    for line in LINES:
        if line_distance(x[i], y[i], line, L) < tol and line_distance(x[j], y[j], line, L) < tol:
            tags.append(f"on {line}")
        elif line_distance(mx, my, line, L) < tol:
            nx, ny = NORMALS[line]
            # the pair's offset along the line, against tol: normal to it within 0.05 dx0
            if abs(-ny * sx + nx * sy) < tol:
                tags.append(f"mirror pair across {line}")
    print(f"{f}: t = {t:g}, jitter {jitter:g}, particles {i} and {j}, {d:.4g} apart "
          f"({d / dx0:.3f} dx0), midpoint ({mx % L:.3f}, {my % L:.3f}), rho {rho[i]:.4g} / "
          f"{rho[j]:.4g}, h {h[i]:.4g} / {h[j]:.4g}: " + (", ".join(tags) or "on no symmetry line"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", help="run folders (their failed.h5part) or snapshots")
    args = ap.parse_args()
    status = 0
    for r in args.runs:
        try:
            site(r)
        except (OSError, KeyError, ValueError) as e:
            print(f"pair_site.py: {r}: {e}", file=sys.stderr)
            status = 2
    return status


if __name__ == "__main__":
    sys.exit(main())
