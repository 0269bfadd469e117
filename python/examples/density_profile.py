"""Read a run folder and plot the drop's density profile rho(r) with matplotlib.

Runs a short drop with the built `vdwsph run` in a temporary folder, reads it with
vdwsph.read_run (h5py), finds the drop centre and the shell means of rho again in NumPy (the
method of docs/analysis.md: weighted circular mean, then the liquid's centre of mass by minimum
image; shells of dr = 0.5 to L/2), checks them against the run's own analysis.json and
profiles.csv, and writes rho_profile.png (the particles and the shell means).

    PYTHONPATH=build/python python3 python/examples/density_profile.py [--keep DIR]
"""

import argparse
import os
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.image  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import vdwsph  # noqa: E402

SOURCE = os.environ.get("VDWSPH_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "../.."))
EXE = os.environ.get("VDWSPH_EXECUTABLE", os.path.join(SOURCE, "build/vdwsph"))
# 256 particles on a jittered lattice (no symmetry puts the centre at the box centre) in a box of
# 30 for t = 20 (4,000 Verlet-PC steps, about a second): the square has rounded and a vapor has
# boiled off, enough for a profile with a liquid core and a tail.
SETS = [
    "lattice.nx=16",
    "lattice.ny=16",
    "box.L=30",
    "lattice.jitter=0.2",
    "time.t_end=20",
    "output.snapshot_every=10",
    "output.diagnostics_every=1",
    "output.splash=false",
    "output.plots=false",
]


def min_image(d, L):
    return d - L * np.round(d / L)


def drop_centre(snap):
    """docs/analysis.md, "Drop center on a periodic box"."""
    L, rho, m = snap["box_length"], snap["rho"], snap["mass"]
    rho_mid = 0.5 * (rho.max() + rho.min())
    w = m * np.maximum(rho - rho_mid, 0.0)
    if not np.any(w > 0):
        w = m

    def circular_mean(x):
        th = 2 * np.pi * x / L
        angle = np.arctan2(-(w * np.sin(th)).sum(), -(w * np.cos(th)).sum()) + np.pi
        return np.mod(L * angle / (2 * np.pi), L)

    c = np.array([circular_mean(snap["x"]), circular_mean(snap["y"])])
    liquid = rho > rho_mid if np.any(rho > rho_mid) else np.ones_like(rho, dtype=bool)
    for _ in range(100):
        d = np.array([
            (m[liquid] * min_image(snap[k][liquid] - c[j], L)).sum() / m[liquid].sum()
            for j, k in enumerate(("x", "y"))
        ])
        c = np.mod(c + d, L)
        if np.hypot(*d) < 1e-13 * L:
            break
    return c


def shell_profile(snap, centre, dr=0.5):
    L = snap["box_length"]
    r = np.hypot(min_image(snap["x"] - centre[0], L), min_image(snap["y"] - centre[1], L))
    n_shells = int(np.floor(0.5 * L / dr + 1e-9))
    k = (r / dr).astype(int)
    inside = k < n_shells
    count = np.bincount(k[inside], minlength=n_shells)
    total = np.bincount(k[inside], weights=snap["rho"][inside], minlength=n_shells)
    with np.errstate(invalid="ignore"):
        mean = total / count
    return r, (np.arange(n_shells) + 0.5) * dr, count, mean


def main(keep=None):
    tmp = tempfile.TemporaryDirectory()
    work = keep or tmp.name
    folder = os.path.join(work, "drop")
    case = os.path.join(SOURCE, "cases/default_drop.toml")
    cmd = [EXE, "run", case, "-o", folder, "-q", "--force"]
    cmd += [a for s in SETS for a in ("--set", s)]
    subprocess.run(cmd, check=True, capture_output=True)

    run = vdwsph.read_run(folder, snapshots="last")
    snap = run["snapshots"][-1]
    centre = drop_centre(snap)
    r, r_mid, count, rho_mean = shell_profile(snap, centre)

    # The analysis found the same centre: both iterate the same fixed point to a shift below
    # 1e-13 L, so they agree to that tolerance times a few (sums in another order).
    an, prof = run["analysis"], run["profiles"]
    L = snap["box_length"]
    shift = np.hypot(*(min_image(centre - [an["center_x"], an["center_y"]], L)))
    assert shift < 1e-11 * L, f"centre differs from analysis.json by {shift}"
    # Same shells, same particles in them (no particle lies within round-off of an edge here),
    # means equal to the round-off of a sum of at most N terms (1e-12 relative).
    np.testing.assert_allclose(prof["r_mid"], r_mid, rtol=1e-15)
    np.testing.assert_array_equal(prof["count"], count)
    full = count > 0
    np.testing.assert_allclose(prof["rho"][full], rho_mean[full], rtol=1e-12)
    assert np.all(np.isnan(prof["rho"][~full]))
    # A drop: the core is liquid (above the critical density 1/(3 beta)), the tail vapor.
    rho_c = 1.0 / (3.0 * float(snap["case"]["fluid.beta"]))
    core, tail = rho_mean[full][0], rho_mean[full][-1]
    assert core > rho_c > tail, (core, tail)

    fig, ax = plt.subplots(figsize=(6, 4), dpi=100)
    ax.plot(r, snap["rho"], ".", ms=3, alpha=0.5, label="particles")
    ax.plot(r_mid[full], rho_mean[full], "o-", ms=3, label="shell means (dr = 0.5)")
    ax.axhline(an["rho_liquid"], ls="--", lw=0.8, color="k", label=r"$\rho_l$ (analysis.json)")
    ax.axvline(an["R_equimolar"], ls=":", lw=0.8, color="k", label="R equimolar")
    ax.set_xlabel("r")
    ax.set_ylabel(r"$\rho$")
    ax.set_title(f"{run['case']['case']['name']}: t = {snap['time']:g}, N = {len(r)}")
    ax.legend()
    png = os.path.join(work, "rho_profile.png")
    fig.savefig(png)
    image = matplotlib.image.imread(png)
    assert image.shape[:2] == (400, 600), image.shape
    print(f"rho(r) of {folder} at t = {snap['time']:g}: centre ({centre[0]:.6f}, {centre[1]:.6f}), "
          f"rho core {core:.4f}, tail {tail:.4f}; plot {png}")


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--keep", help="write into this folder instead of a temporary one")
    args = p.parse_args()
    if args.keep:
        os.makedirs(args.keep, exist_ok=True)
    main(args.keep)
    sys.exit(0)
