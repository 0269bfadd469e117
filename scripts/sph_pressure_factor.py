#!/usr/bin/env python3
"""The pressure an SPH liquid transmits, against the EOS pressure it is given.

    scripts/sph_pressure_factor.py RUN_DIR [--core R] [--lattice]

For a uniform pressure p, the pair force m_i m_j (p/rho_i^2 + p/rho_j^2) grad W_ij carries across
a plane the virial pressure S p, with, per particle,

    S_i = -(m / (2 rho_i)) sum_j r_ij W'(r_ij, h_ij)          (2D; h_ij = (h_i + h_j)/2)

S = 1 in the continuum (int r W'(r) d^2r = -2) and differs from 1 by the discretization error of
the kernel gradient at the particles' h/dx. The script evaluates S and h/dx_l over the particles
within R (default 2.5) of the drop's centre in the run's last snapshot, and checks that the SPH
density it recomputes from the snapshot's h equals the snapshot's rho (the convention of h_ij).
--lattice adds S on square lattices for comparison. --voronoi adds Z = rho_i A_i / m over the
same particles, A_i the particle's Voronoi cell: the density sum against the mass per area, which
the kernel sum's own lattice error makes differ from 1 (1.0031 on a square lattice at h/dx = 3.39,
the lattice table's rho_SPH dx^2/m). docs/resolution_study.md quotes its output.
"""
import argparse
import glob
import math
import os
import sys
import tomllib

import h5py
import numpy as np


def kernel(kind):
    if kind == "wendland-c2":
        w = lambda q, h: np.where(q < 1, 7 / (math.pi * h**2) * (1 - q) ** 4 * (1 + 4 * q), 0.0)
        dw = lambda q, h: np.where(q < 1, 7 / (math.pi * h**3) * (-20 * q) * (1 - q) ** 3, 0.0)
    else:
        w = lambda q, h: np.where(q < 1, 5 / (math.pi * h**2) * (1 + 3 * q) * (1 - q) ** 3, 0.0)
        dw = lambda q, h: np.where(q < 1, 5 / (math.pi * h**3) * (-12 * q) * (1 - q) ** 2, 0.0)
    return w, dw


def factor(x, y, h, m, rho, L, rows, w, dw):
    S, R = [], []
    for i in rows:
        dx = x - x[i]
        dy = y - y[i]
        dx -= L * np.round(dx / L)
        dy -= L * np.round(dy / L)
        r = np.hypot(dx, dy)
        hij = 0.5 * (h + h[i])
        R.append((m * w(r / hij, hij)).sum() / rho[i])
        S.append(-(m * r * dw(r / hij, hij)).sum() / (2 * rho[i]))
    return np.array(S), np.array(R)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    ap.add_argument("run_dir")
    ap.add_argument("--core", type=float, default=2.5)
    ap.add_argument("--lattice", action="store_true")
    ap.add_argument("--voronoi", action="store_true")
    a = ap.parse_args()
    snaps = sorted(glob.glob(os.path.join(a.run_dir, "snap_*.h5part")))
    case = os.path.join(a.run_dir, "case.toml")
    if not snaps or not os.path.isfile(case):
        sys.exit(f"sph_pressure_factor.py: {a.run_dir}: no snap_*.h5part or case.toml")
    with open(case, "rb") as fh:
        c = tomllib.load(fh)
    w, dw = kernel(c.get("kernel", {}).get("type", "lucy"))
    L = float(c.get("box", {}).get("L", 60.0))
    f = h5py.File(snaps[-1], "r")
    s = f[sorted(f.keys())[-1]]
    x, y, h, rho, m = (np.array(s[k], dtype=float) for k in ("x", "y", "h", "rho", "mass"))
    phase = lambda c: (np.angle(np.exp(2j * np.pi * c / L).mean()) * L / (2 * np.pi)) % L
    cx, cy = phase(x), phase(y)
    d = lambda c, c0: (c - c0) - L * np.round((c - c0) / L)
    rows = np.where(np.hypot(d(x, cx), d(y, cy)) < a.core)[0]
    if rows.size == 0:
        sys.exit(f"sph_pressure_factor.py: no particle within {a.core} of the centre")
    S, R = factor(x, y, h, m, rho, L, rows, w, dw)
    if abs(R.mean() - 1) > 1e-9:
        sys.exit(f"sph_pressure_factor.py: recomputed rho / snapshot rho = {R.mean():.12f}: the "
                 "kernel or the h_ij convention differs from the engine's")
    dx_l = np.sqrt(m[rows] / rho[rows])
    print(f"{snaps[-1]}: {rows.size} particles within {a.core} of the centre, "
          f"h/dx_l = {np.mean(h[rows] / dx_l):.3f}, S = {S.mean():.5f} "
          f"(standard error {S.std(ddof=1) / math.sqrt(max(1, rows.size - 1)):.5f})")
    if a.voronoi:
        from scipy.spatial import Voronoi

        # The cells of the rows are closed by their neighbours: take every particle within the core
        # plus four liquid spacings, in displacements from the centre (no periodic images needed).
        ex, ey = d(x, cx), d(y, cy)
        near = np.where(np.hypot(ex, ey) < a.core + 4 * dx_l.max())[0]
        vor = Voronoi(np.c_[ex[near], ey[near]])
        where = {int(k): n for n, k in enumerate(near)}
        Z = []
        for i in rows:
            region = vor.regions[vor.point_region[where[int(i)]]]
            vx, vy = vor.vertices[region, 0], vor.vertices[region, 1]
            area = 0.5 * abs(np.dot(vx, np.roll(vy, 1)) - np.dot(vy, np.roll(vx, 1)))
            Z.append(rho[i] * area / m[i])
        Z = np.array(Z)
        print(f"  Z = rho_i A_voronoi / m = {Z.mean():.5f} "
              f"(standard error {Z.std(ddof=1) / math.sqrt(max(1, rows.size - 1)):.5f})")
    if a.lattice:
        n = 40
        g = np.arange(n, dtype=float)
        X, Y = (v.ravel() for v in np.meshgrid(g, g))
        one = np.ones_like(X)
        for hr in (3.0, 3.39, 4.0, 5.0, 6.0, 8.0):
            rho_l = np.array([(w(np.hypot(X - X[0] - n * np.round((X - X[0]) / n),
                                          Y - Y[0] - n * np.round((Y - Y[0]) / n)) / hr, hr)).sum()])
            Sl, _ = factor(X, Y, hr * one, one, np.full_like(X, rho_l[0]), float(n), [0], w, dw)
            print(f"  square lattice h/dx = {hr:4.2f}: S = {Sl[0]:.5f}, "
                  f"rho_SPH dx^2/m = {rho_l[0]:.5f}")


if __name__ == "__main__":
    main()
