"""scripts/pair_episodes.py on a synthetic run: a lattice of spacing 0.5 in a box of 20 with
three snapshots. Particles 0 and 1 come within 0.02 (0.04 dx0) at t = 1 and 2 and part at t = 3;
particles 5 and 6 meet through the periodic boundary at t = 3 and are still close at the end. The
script must report both episodes, with their times and ids (not array positions: the last
snapshot is stored in reverse order), and count one still below the floor; a folder without
snapshots is exit 2 with its name."""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

SCRIPT = os.path.join(os.environ.get("VDWSPH_SOURCE_DIR", "."), "scripts", "pair_episodes.py")
L, DX = 20.0, 0.5


def write(path, t, moves, reverse=False):
    g = (np.arange(40) + 0.5) * DX
    x, y = (v.ravel().copy() for v in np.meshgrid(g, g))
    ids = np.arange(x.size)
    for k, (px, py) in moves.items():
        x[k], y[k] = px, py
    if reverse:
        x, y, ids = x[::-1], y[::-1], ids[::-1]
    with h5py.File(path, "w") as f:
        s = f.create_group("Step#0")
        for name, v in (("x", x), ("y", y), ("rho", np.full_like(x, 0.1)), ("id", ids)):
            s.create_dataset(name, data=v)
        f.attrs["box_length"] = L
        f.attrs["time"] = t
        f.attrs["lattice.spacing"] = DX


def main():
    with tempfile.TemporaryDirectory() as d:
        close = {0: (3.3, 4.7), 1: (3.32, 4.7)}
        boundary = {5: (19.995, 12.3), 6: (0.005, 12.3)}
        write(os.path.join(d, "snap_000000.h5part"), 1.0, close)
        write(os.path.join(d, "snap_000001.h5part"), 2.0, close)
        write(os.path.join(d, "snap_000002.h5part"), 3.0, boundary, reverse=True)
        r = subprocess.run([sys.executable, SCRIPT, d], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        lines = r.stdout.strip().splitlines()
        assert lines[0].startswith("particles 0 and 1: below 0.1 dx0 from t = 1 to 2, closest "
                                   "0.0400 dx0"), lines[0]
        assert lines[0].endswith(": parted"), lines[0]
        assert lines[1].startswith("particles 5 and 6: below 0.1 dx0 from t = 3 to 3, closest "
                                   "0.0200 dx0"), lines[1]
        assert lines[1].endswith("still below at the last snapshot"), lines[1]
        assert lines[2] == ("2 episodes below 0.1 dx0 up to t = 3; longest 1 (between "
                            "snapshots); 1 still below at the last snapshot"), lines[2]
        empty = os.path.join(d, "no_snapshots")
        os.mkdir(empty)
        r = subprocess.run([sys.executable, SCRIPT, empty], capture_output=True, text=True)
        assert r.returncode == 2 and "no_snapshots" in r.stderr, (r.returncode, r.stderr)
    print("pair_episodes: ok")


if __name__ == "__main__":
    main()
