"""scripts/pair_site.py on synthetic failing states: a lattice of spacing 0.5 in a box of 20
(the square centred at L/2) with two particles moved close together. The script must find that
pair (minimum image included) and name the symmetry line it lies on, or none; a missing file is
exit 2 with its name."""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

SCRIPT = os.path.join(os.environ.get("VDWSPH_SOURCE_DIR", "."), "scripts", "pair_site.py")
L, DX = 20.0, 0.5


def failing_state(path, a, b):
    g = (np.arange(40) + 0.5) * DX
    x, y = (v.ravel().copy() for v in np.meshgrid(g, g))
    # particles 0 and 1 (at the lattice's corner) become the pair
    x[0], y[0] = a
    x[1], y[1] = b
    with h5py.File(path, "w") as f:
        s = f.create_group("Step#0")
        for name, v in (("x", x), ("y", y), ("rho", np.full_like(x, 0.1)),
                        ("h", np.full_like(x, 2.0))):
            s.create_dataset(name, data=v)
        f.attrs["box_length"] = L
        f.attrs["time"] = 12.5
        f.attrs["lattice.spacing"] = DX
        f.attrs["lattice.jitter"] = 0.0


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)


def main():
    with tempfile.TemporaryDirectory() as d:
        cases = [
            # 0.03 either side of y = L/2: farther from the line than 0.05 dx0 = 0.025, so only
            # the midpoint and the normal offset make it a mirror pair
            ((7.3, 10.03), (7.3, 9.97), "mirror pair across y = L/2", "0.06 apart"),
            # through the periodic boundary: 0.02 apart by minimum image, both on x = 0
            ((19.99, 4.3), (0.01, 4.3), "on x = 0", "0.02 apart"),
            ((3.3, 4.7), (3.34, 4.71), "on no symmetry line", "0.04123 apart"),
        ]
        for k, (a, b, where, apart) in enumerate(cases):
            path = os.path.join(d, f"failed_{k}.h5part")
            failing_state(path, a, b)
            r = run(path)
            assert r.returncode == 0, r.stderr
            assert "particles 0 and 1" in r.stdout, r.stdout
            assert apart in r.stdout, (apart, r.stdout)
            assert r.stdout.rstrip().endswith(where), (where, r.stdout)
        missing = os.path.join(d, "no_such_run")
        r = run(missing)
        assert r.returncode == 2 and "no_such_run" in r.stderr, (r.returncode, r.stderr)
    print("pair_site: ok")


if __name__ == "__main__":
    main()
