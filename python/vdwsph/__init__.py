"""vdwsph from Python: cases, the SPH right-hand side on NumPy arrays, the built-in integrators,
checkpoints, the exact phase diagram (the C++ extension _vdwsph), and the readers of a run folder
(run_folder.py, h5py). docs/python.md describes the interface."""

from ._vdwsph import (
    Case,
    PhysicsFault,
    Rhs,
    Simulation,
    Thermodynamics,
    initial_state,
    load_case,
    masses,
    parse_case,
    phase_diagram,
    read_checkpoint,
    write_checkpoint,
)
from .run_folder import (
    list_snapshots,
    read_csv,
    read_diagnostics,
    read_run,
    read_snapshot,
    state_blocks,
)

__all__ = [
    "Case",
    "PhysicsFault",
    "Rhs",
    "Simulation",
    "Thermodynamics",
    "initial_state",
    "list_snapshots",
    "load_case",
    "masses",
    "parse_case",
    "phase_diagram",
    "read_checkpoint",
    "read_csv",
    "read_diagnostics",
    "read_run",
    "read_snapshot",
    "state_blocks",
    "write_checkpoint",
]
