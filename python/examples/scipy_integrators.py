"""Integrate a short drop with scipy.integrate.solve_ivp (DOP853) on vdwsph's right-hand side and
compare with vdwsph's own integrators at the same horizon: ARKODE's Dormand-Prince 5(4)
(time.integrator = "erk", time.erk_table = "ARKODE_DORMAND_PRINCE_7_4_5", adaptive) and the
paper's Verlet predictor-corrector.

The bounds asserted are derived from the tolerances, not from the results:

* Both adaptive integrators keep each step's error estimate at or below 1 in the weighted RMS
  norm ||e||_w = sqrt(mean((e_i / w_i)^2)), w_i = atol + rtol |y_i| (SciPy's and SUNDIALS' own
  norm; the same rtol and atol for both). Each local error is then carried to the horizon and
  multiplied by at most the growth G of a perturbation over the run, so each integrator's global
  error is at most G * (its steps) in that norm, and the difference of the two at most
  G * (N_scipy + N_dopri). G is measured: a perturbation of the initial state, integrated to
  the horizon by vdwsph's DOPRI, grows by G in the same norm. The weights use max_t |y_i(t)|
  over SciPy's steps, so that an early error, measured against a smaller |y|, is not
  undercounted. This bound is loose (the estimators overestimate the error of DOP853 and of
  DOPRI5 by orders of magnitude at such tolerances) but it is what the tolerances promise.
* Verlet-PC has a fixed step and no tolerance: it is second order, so its error at dt is
  4/3 of the difference between its states at dt and dt/2 (Richardson), up to O(dt^3). Against
  SciPy's far more accurate trajectory, the difference must be that estimate (as a vector) to
  within half its norm (the O(dt^3) remainder and SciPy's own error are far below that here).

    PYTHONPATH=build/python python3 python/examples/scipy_integrators.py
"""

import os
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

import vdwsph

SOURCE = os.environ.get("VDWSPH_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "../.."))
CASE = os.path.join(SOURCE, "cases/default_drop.toml")
RTOL, ATOL = 1e-10, 1e-12
# t = 10: particles have moved by 0.34 (median) to 1.5 (max), 0.4 to 2 spacings, at
# speeds up to 0.22: long enough for a perturbation to grow (G = 70), short enough for seconds.
HORIZON = 10.0
# 144 particles on a jittered lattice in a box of 24, every term on: about 0.1 ms per f on one
# core, so SciPy's Python loop (12 stages per DOP853 step, 4,500 f) takes seconds, not minutes.
SCENE = ["lattice.nx=12", "lattice.ny=12", "box.L=24", "lattice.jitter=0.2"]
TOLERANCES = [
    f"time.rtol={RTOL}",
    f"time.atol_position={ATOL}",
    f"time.atol_velocity={ATOL}",
    f"time.atol_energy={ATOL}",
]
DOPRI = ["time.integrator=erk", "time.erk_table=ARKODE_DORMAND_PRINCE_7_4_5", "time.adaptive=true"]
VERLET_DT = 0.01


def state_diff(a, b, n, L):
    """a - b, positions by minimum image (an integrator may wrap them into the box)."""
    d = a - b
    d[: 2 * n] -= L * np.round(d[: 2 * n] / L)
    return d


def wrms(e, w):
    return float(np.sqrt(np.mean((e / w) ** 2)))


def differences(a, b, n, L):
    """max abs and relative L2 of a - b per block (positions by minimum image)."""
    out = {}
    groups = (("positions", ("x", "y")), ("velocities", ("vx", "vy")), ("energies", ("u",)))
    for name, blocks in groups:
        d = np.concatenate([a[k] - b[k] for k in blocks])
        if name == "positions":
            d = d - L * np.round(d / L)
        ref = np.concatenate([b[k] for k in blocks])
        out[name] = (float(np.abs(d).max()), float(np.linalg.norm(d) / np.linalg.norm(ref)))
    return out


def vdwsph_run(overrides, horizon=HORIZON, y0=None):
    case = vdwsph.load_case(CASE, SCENE + overrides + [f"time.t_end={horizon}"])
    sim = vdwsph.Simulation(case)
    if y0 is not None:  # start from another state: the integrator's checkpoint with y replaced
        ck = sim.checkpoint()
        ck["y"] = y0
        sim.restore(ck)
    start = time.perf_counter()
    sim.advance(horizon)
    wall = time.perf_counter() - start
    assert sim.time == horizon, (sim.time, horizon)
    return sim.state, sim.stats, wall


def main():
    case = vdwsph.load_case(CASE, SCENE)
    rhs = vdwsph.Rhs(case)
    y0 = vdwsph.initial_state(case)
    n, L = case.n, case.box_length

    start = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, HORIZON), y0, method="DOP853", rtol=RTOL, atol=ATOL)
    scipy_wall = time.perf_counter() - start
    assert sol.success, sol.message
    y_scipy = sol.y[:, -1]
    n_scipy = sol.t.size - 1
    w = ATOL + RTOL * np.abs(sol.y).max(axis=1)

    y_dopri, st_dopri, dopri_wall = vdwsph_run(DOPRI + TOLERANCES)
    n_dopri = st_dopri["steps"]

    # Growth of a perturbation of relative size 1e-6 in the weighted norm: far above the
    # integration error (~1e-10 relative) and small enough to stay linear.
    rng = np.random.default_rng(1)
    delta = 1e-6 * w / RTOL * rng.standard_normal(y0.size)
    y_pert, _, _ = vdwsph_run(DOPRI + TOLERANCES, y0=y0 + delta)
    growth = max(1.0, wrms(state_diff(y_pert, y_dopri, n, L), w) / wrms(delta, w))

    diff_dopri = wrms(state_diff(y_scipy, y_dopri, n, L), w)
    bound_dopri = growth * (n_scipy + n_dopri)

    # Which leg is off: both against DOP853 at rtol 1e-13 (informative, not asserted: that
    # reference's own error is of the order of DORMAND_PRINCE's at 1e-10).
    ref = solve_ivp(rhs, (0.0, HORIZON), y0, method="DOP853", rtol=1e-13, atol=1e-15)
    assert ref.success, ref.message

    y_v1, st_v1, verlet_wall = vdwsph_run([f"time.dt={VERLET_DT}"])
    y_v2, _, _ = vdwsph_run([f"time.dt={VERLET_DT / 2}"])
    richardson = 4.0 / 3.0 * state_diff(y_v1, y_v2, n, L)
    err_verlet = state_diff(y_v1, y_scipy, n, L)
    ratio = np.linalg.norm(err_verlet) / np.linalg.norm(richardson)
    mismatch = np.linalg.norm(err_verlet - richardson) / np.linalg.norm(richardson)

    blocks = lambda y: vdwsph.state_blocks(y, n)  # noqa: E731
    print(f"scene: {n} particles, horizon t = {HORIZON}, rtol = {RTOL:g}, atol = {ATOL:g}")
    print(f"SciPy DOP853:          {n_scipy} steps, {sol.nfev} f, {scipy_wall:.2f} s")
    print(f"vdwsph DORMAND_PRINCE: {n_dopri} steps, {st_dopri['rhs_evaluations']} f, "
          f"{dopri_wall:.2f} s")
    print(f"vdwsph verlet-pc dt = {VERLET_DT}: {st_v1['steps']} steps, {verlet_wall:.2f} s")
    for label, y in (("DORMAND_PRINCE", y_dopri), (f"verlet-pc dt={VERLET_DT}", y_v1)):
        for block, (mx, rel) in differences(blocks(y), blocks(y_scipy), n, L).items():
            print(f"  {label:22s} - SciPy, {block:10s}: max abs {mx:.3e}, relative L2 {rel:.3e}")
    for label, y in (("SciPy DOP853", y_scipy), ("DORMAND_PRINCE", y_dopri)):
        mx = np.abs(state_diff(y, ref.y[:, -1], n, L)).max()
        print(f"  {label} - DOP853 at rtol 1e-13 ({ref.t.size - 1} steps): max abs {mx:.3e}")
    print(f"weighted RMS norm of DORMAND_PRINCE - SciPy: {diff_dopri:.3e}; bound G (N_scipy + "
          f"N_dopri) = {growth:.3f} x {n_scipy + n_dopri} = {bound_dopri:.3e}")
    print(f"verlet-pc: |error| / |Richardson estimate| = {ratio:.3f}, |error - estimate| / "
          f"|estimate| = {mismatch:.3f} (second order: 1 and 0)")

    assert diff_dopri <= bound_dopri, (diff_dopri, bound_dopri)
    assert mismatch < 0.5, (ratio, mismatch)
    # SciPy's own error is far below Verlet's, or the Richardson check would not mean anything.
    assert diff_dopri * 100 < wrms(err_verlet, w), "SciPy is not the reference"


if __name__ == "__main__":
    main()
    sys.exit(0)
