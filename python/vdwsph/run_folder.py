"""Readers of a run folder (docs/output_format.md) into NumPy arrays and dicts, with h5py.

A snapshot is checked against its SHA-256 file before h5py opens it, as the C++ reader does
(HDF5 can crash on corrupt metadata). Errors name the file and what is wrong: FileNotFoundError
for a missing file or folder, ValueError for a file that is not what it should be.
"""

import hashlib
import json
import math
import os
import re

import h5py
import numpy as np

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11: the case stays text only
    tomllib = None

SNAPSHOT_PATTERN = re.compile(r"^snap_(\d+)\.h5part$")
SNAPSHOT_ARRAYS = ("x", "y", "vx", "vy", "rho", "rho_long", "T", "p", "u", "h", "H", "mass")
RESERVED_ROOT_ATTRIBUTES = ("box_length", "time", "step", "vdwsph_version")


def state_blocks(y, n):
    """Views (no copies) of the blocks x, y, vx, vy and, when present, u of a state vector."""
    y = np.asarray(y)
    if y.ndim != 1 or y.size not in (4 * n, 5 * n):
        raise ValueError(f"a state of {n} particles has {4 * n} or {5 * n} entries, not {y.shape}")
    names = ("x", "y", "vx", "vy", "u")[: y.size // n]
    return {name: y[k * n : (k + 1) * n] for k, name in enumerate(names)}


def list_snapshots(folder):
    """The snap_<digits>.h5part files of a folder, by output index."""
    if not os.path.isdir(folder):
        raise FileNotFoundError(f"run folder '{folder}': no such folder")
    found = []
    for name in os.listdir(folder):
        m = SNAPSHOT_PATTERN.match(name)
        path = os.path.join(folder, name)
        if m and os.path.isfile(path):
            found.append((int(m.group(1)), path))
    return [path for _, path in sorted(found)]


def _sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 16), b""):
            h.update(block)
    return h.hexdigest()


def _text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def read_snapshot(path):
    """One H5Part snapshot: {'time', 'step', 'index', 'box_length', 'vdwsph_version', 'case'
    (the case echo, key -> TOML text), and the arrays x y vx vy rho rho_long T p u h H mass id}."""
    if not os.path.isfile(path):
        raise FileNotFoundError(f"H5Part file '{path}': no such file")
    checksum = path + ".sha256"
    if os.path.isfile(checksum):
        with open(checksum) as f:
            expected = f.read().split()
        if not expected or expected[0] != _sha256(path):
            raise ValueError(
                f"H5Part file '{path}': damaged: its SHA-256 does not match "
                f"{os.path.basename(checksum)}"
            )
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise ValueError(f"H5Part file '{path}': not an HDF5 file ({e})") from None
    with f:
        steps = [k for k in f.keys() if k.startswith("Step#")]
        if len(steps) != 1:
            raise ValueError(
                f"H5Part file '{path}': expected exactly one 'Step#' group, found {len(steps)}"
            )
        group = f[steps[0]]
        snap = {}
        for name in RESERVED_ROOT_ATTRIBUTES:
            if name not in f.attrs:
                raise ValueError(f"H5Part file '{path}': missing attribute '{name}' on the root")
        snap["time"] = float(f.attrs["time"])
        snap["step"] = int(f.attrs["step"])
        snap["index"] = int(group.attrs["Step"]) if "Step" in group.attrs else None
        snap["box_length"] = float(f.attrs["box_length"])
        snap["vdwsph_version"] = _text(f.attrs["vdwsph_version"])
        snap["case"] = {
            k: _text(v) for k, v in f.attrs.items() if k not in RESERVED_ROOT_ATTRIBUTES
        }
        n = None
        for name in SNAPSHOT_ARRAYS + ("id",):
            if name not in group:
                raise ValueError(f"H5Part file '{path}': missing dataset '{steps[0]}/{name}'")
            a = group[name][()]
            if n is None:
                n = a.shape[0]
            elif a.shape != (n,):
                raise ValueError(
                    f"H5Part file '{path}': dataset '{steps[0]}/{name}' has {a.shape[0]} "
                    f"entries but '{steps[0]}/x' has {n}"
                )
            snap[name] = a
    return snap


def read_csv(path):
    """A CSV with one header line (diagnostics.csv, profiles.csv, equilibrium.csv): column name ->
    float64 array ('nan' where the file says nan)."""
    with open(path) as f:
        header = f.readline().strip()
        if not header:
            raise ValueError(f"CSV file '{path}': empty, no header line")
        names = header.split(",")
        rows = [line.strip().split(",") for line in f if line.strip()]
    for k, row in enumerate(rows):
        if len(row) != len(names):
            raise ValueError(
                f"CSV file '{path}': line {k + 2} has {len(row)} fields, the header {len(names)}"
            )
    data = np.array(rows, dtype=np.float64).reshape(len(rows), len(names))
    return {name: data[:, j].copy() for j, name in enumerate(names)}


def read_diagnostics(folder):
    """diagnostics.csv of a run folder as column arrays (t, step, E_kinetic, ...)."""
    return read_csv(os.path.join(folder, "diagnostics.csv"))


def _read_text(path):
    with open(path) as f:
        return f.read()


def _json(path):
    with open(path) as f:
        return json.load(f)


def _nan_for_none(value):
    """JSON null (the C++ side's NaN) back to NaN, recursively."""
    if value is None:
        return math.nan
    if isinstance(value, dict):
        return {k: _nan_for_none(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_nan_for_none(v) for v in value]
    return value


def read_run(folder, snapshots="all"):
    """Everything a run folder holds, as a dict. snapshots: "all", "last" or "none".

    Keys (None where the run did not write the file): 'folder', 'case_toml' (text), 'case' (the
    parsed TOML), 'diagnostics', 'profiles', 'equilibrium' (column arrays), 'analysis',
    'run_stats', 'equilibrium_verdict' (JSON, nulls as NaN), 'snapshot_files', 'snapshots' (list
    of read_snapshot dicts, by output index), 'checkpoint' (its file name, or None).
    """
    if snapshots not in ("all", "last", "none"):
        raise ValueError(f"snapshots = {snapshots!r}: must be 'all', 'last' or 'none'")
    if not os.path.isdir(folder):
        raise FileNotFoundError(f"run folder '{folder}': no such folder")
    files = list_snapshots(folder)
    case_file = os.path.join(folder, "case.toml")
    if not files and not os.path.isfile(case_file):
        raise ValueError(
            f"run folder '{folder}': neither case.toml nor a snap_*.h5part: not a vdwsph run folder"
        )

    def optional(name, reader):
        path = os.path.join(folder, name)
        return reader(path) if os.path.isfile(path) else None

    run = {"folder": folder, "snapshot_files": files}
    run["case_toml"] = optional("case.toml", _read_text)
    run["case"] = (
        tomllib.loads(run["case_toml"]) if tomllib and run["case_toml"] is not None else None
    )
    run["diagnostics"] = optional("diagnostics.csv", read_csv)
    run["profiles"] = optional("profiles.csv", read_csv)
    run["equilibrium"] = optional("equilibrium.csv", read_csv)
    run["analysis"] = optional("analysis.json", lambda p: _nan_for_none(_json(p)))
    run["run_stats"] = optional("run_stats.json", lambda p: _nan_for_none(_json(p)))
    run["equilibrium_verdict"] = optional("equilibrium.json", lambda p: _nan_for_none(_json(p)))
    chosen = {"all": files, "last": files[-1:], "none": []}[snapshots]
    run["snapshots"] = [read_snapshot(p) for p in chosen]
    ckpt = os.path.join(folder, "checkpoint.h5")
    run["checkpoint"] = ckpt if os.path.isfile(ckpt) else None
    return run
