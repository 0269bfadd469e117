"""The cost of one f evaluation through Python against the same evaluation in a C++ loop.

Same object, same state (a perturbed drop, every term on), one thread. Blocks of calls from
Python (rhs.f(t, y, out=ydot), and rhs(t, y) as solve_ivp calls it, which allocates ydot) alternate
with blocks timed inside C++ (Rhs.time_evaluations: a steady_clock around each evaluate()), so
that a machine whose speed drifts slows both alike; each figure is the median over all calls.

    PYTHONPATH=build/python OMP_NUM_THREADS=1 python3 python/examples/rhs_cost.py [--blocks B]
"""

import argparse
import os
import sys
import time

import numpy as np

import vdwsph

SOURCE = os.environ.get("VDWSPH_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "../.."))
CASE = os.path.join(SOURCE, "cases/default_drop.toml")
SCENES = {
    "144 particles (scipy_integrators.py)": [
        "lattice.nx=12",
        "lattice.ny=12",
        "box.L=24",
        "lattice.jitter=0.2",
    ],
    "900 particles (default drop)": ["lattice.jitter=0.2"],
}


def perturbed(case, seed=7):
    y = vdwsph.initial_state(case)
    b = vdwsph.state_blocks(y, case.n)
    rng = np.random.default_rng(seed)
    b["vx"][:] = 0.3 * rng.uniform(-1, 1, case.n)
    b["vy"][:] = 0.3 * rng.uniform(-1, 1, case.n)
    return y


def measure(overrides, blocks, per_block):
    case = vdwsph.load_case(CASE, overrides)
    rhs = vdwsph.Rhs(case)
    y = perturbed(case)
    ydot = np.empty(rhs.size)
    first = rhs.f(0.0, y, out=ydot).copy()
    py_out, py_alloc, cpp = [], [], []
    for _ in range(blocks):
        for _ in range(per_block):
            t0 = time.perf_counter()
            rhs.f(0.0, y, out=ydot)
            py_out.append(time.perf_counter() - t0)
        for _ in range(per_block):
            t0 = time.perf_counter()
            rhs(0.0, y)
            py_alloc.append(time.perf_counter() - t0)
        cpp.extend(rhs.time_evaluations(0.0, y, per_block))
    # f is a pure function of y: thousands of calls on a reused neighbor list give the same bits.
    np.testing.assert_array_equal(rhs.f(0.0, y, out=ydot), first)
    return case.n, np.median(py_out), np.median(py_alloc), np.median(cpp)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--blocks", type=int, default=10)
    args = p.parse_args()
    print(f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}, {args.blocks} blocks")
    for label, overrides in SCENES.items():
        per_block = 100 if "144" in label else 20
        n, py_out, py_alloc, cpp = measure(overrides, args.blocks, per_block)
        calls = args.blocks * per_block
        print(f"{label}: median of {calls} calls each: C++ loop {cpp * 1e6:.1f} us, "
              f"Python f(t, y, out) {py_out * 1e6:.1f} us (+{(py_out - cpp) * 1e6:.1f} us, "
              f"{py_out / cpp:.3f}x), Python f(t, y) allocating {py_alloc * 1e6:.1f} us "
              f"(+{(py_alloc - cpp) * 1e6:.1f} us)")


if __name__ == "__main__":
    main()
    sys.exit(0)
