"""The Python module against the library and the command line: errors with the command line's
messages, f on NumPy buffers without copies (and the conservation laws it must keep), the
initial state, checkpoints written and read from Python (a command-line restart from one), and
the run-folder readers. Run by ctest (label python) with PYTHONPATH at the build's package."""

import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import vdwsph

SOURCE = os.environ.get("VDWSPH_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "../.."))
EXE = os.environ.get("VDWSPH_EXECUTABLE", os.path.join(SOURCE, "build/vdwsph"))
CASE = os.path.join(SOURCE, "cases/default_drop.toml")
# A small drop, every term on, in a box that holds it with its vapor (the restart test's scene).
SMALL = ["lattice.nx=10", "lattice.ny=10", "box.L=24", "lattice.jitter=0.2"]
QUIET_OUTPUT = ["output.splash=false", "output.analyze=false", "output.plots=false"]


def sets(overrides):
    return [a for o in overrides for a in ("--set", o)]


def run_cli(*args):
    return subprocess.run([EXE, *args], capture_output=True, text=True)


def perturbed_state(case, seed=7, v_amp=0.3):
    """The case's initial state with random velocities and temperatures T0 (1 +- 0.2), so that
    every term of f is active (tests/scene_fixture.hpp does the same in C++)."""
    y = vdwsph.initial_state(case)
    b = vdwsph.state_blocks(y, case.n)
    rng = np.random.default_rng(seed)
    b["vx"][:] = v_amp * rng.uniform(-1, 1, case.n)
    b["vy"][:] = v_amp * rng.uniform(-1, 1, case.n)
    b["u"][:] += 0.2 * case.T0 * case.kB * rng.uniform(-1, 1, case.n)
    return y


class Errors(unittest.TestCase):
    def test_bad_override_has_the_command_lines_message(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "run")
            for bad in ("lattice.nx=-3", "fluid.mass=abc", "nosuch.key=1", "time.integrator=rk4"):
                with self.subTest(bad=bad):
                    cli = run_cli("run", CASE, "-o", out, "--set", bad)
                    self.assertEqual(cli.returncode, 2, cli.stderr)
                    self.assertFalse(os.path.exists(out), "bad input must write nothing")
                    prefix = "vdwsph: error: "
                    self.assertTrue(cli.stderr.startswith(prefix), cli.stderr)
                    with self.assertRaises(ValueError) as e:
                        vdwsph.load_case(CASE, [bad])
                    self.assertEqual(str(e.exception), cli.stderr[len(prefix) :].strip())

    def test_missing_case_file_is_a_value_error_naming_it(self):
        with self.assertRaisesRegex(ValueError, "no_such_case.toml"):
            vdwsph.load_case("no_such_case.toml")

    def test_bad_phase_diagram_request_has_the_command_lines_message(self):
        for args, kwargs in (
            (["--set", "fluid.gamma=1"], {"sets": ["fluid.gamma=1"]}),
            (["--T-min", "5"], {"T_min": 5}),
            (["--set", "fluid.alpha=-2"], {"sets": ["fluid.alpha=-2"]}),
        ):
            with self.subTest(args=args):
                cli = run_cli("phase-diagram", "--csv", *args)
                self.assertEqual(cli.returncode, 2, cli.stderr)
                with self.assertRaises(ValueError) as e:
                    vdwsph.phase_diagram(**kwargs)
                self.assertEqual("vdwsph: error: " + str(e.exception), cli.stderr.strip())


class RightHandSide(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.case = vdwsph.load_case(CASE, SMALL)
        cls.rhs = vdwsph.Rhs(cls.case)
        cls.y = perturbed_state(cls.case)

    def test_f_writes_into_out_and_reads_y_in_place(self):
        out = np.full(self.rhs.size, np.nan)
        y_before = self.y.copy()
        r = self.rhs.f(0.0, self.y, out=out)
        self.assertIs(r, out)
        self.assertTrue(np.all(np.isfinite(out)))
        np.testing.assert_array_equal(self.y, y_before)
        # A view into a larger buffer is written in place too: no hidden copy.
        big = np.zeros(self.rhs.size + 10)
        self.rhs.f(0.0, self.y, out=big[5:-5])
        np.testing.assert_array_equal(big[5:-5], out)
        self.assertTrue(np.all(big[:5] == 0) and np.all(big[-5:] == 0))
        # f is a pure function of y: the call form solve_ivp uses gives the same bits.
        np.testing.assert_array_equal(self.rhs(0.0, self.y), out)

    def test_f_refuses_what_it_would_have_to_copy(self):
        n = self.rhs.size
        for name, y, out in (
            ("float32 y", self.y.astype(np.float32), None),
            ("strided y", np.repeat(self.y, 2)[::2], None),
            ("short y", self.y[:-1], None),
            ("list y", list(self.y), None),
            ("read-only out", self.y, np.zeros(n)[:].view()),
            ("float32 out", self.y, np.zeros(n, dtype=np.float32)),
        ):
            with self.subTest(name=name):
                if name == "read-only out":
                    out.flags.writeable = False
                expected = f"C-contiguous 1-D numpy array of float64 with {n} entries"
                with self.assertRaisesRegex(ValueError, expected):
                    self.rhs.f(0.0, y, out=out)

    def test_f_conserves_momentum_and_energy(self):
        # The pair forces are antisymmetric, so the total momentum has zero rate; with the
        # Korteweg stress off (Eq. 12 leaves its work out: docs/deviations.md) the heating returns
        # what the forces take, and E = sum m (|v|^2/2 + U) has zero rate too
        # (tests/test_conservation.cpp asserts the same in C++). Round-off: each rate is a sum of
        # pair terms, each row of ~100 pairs rounded (~100 eps of the sum of magnitudes, 2e-14);
        # 1e-12 of that sum is 50 times more, and far below any missing term.
        b = vdwsph.state_blocks(self.y, self.case.n)
        m = self.rhs.mass
        d = vdwsph.state_blocks(self.rhs.f(0.0, self.y), self.case.n)
        for comp in ("vx", "vy"):
            terms = m * d[comp]
            self.assertLess(abs(terms.sum()), 1e-12 * np.abs(terms).sum(), comp)
            self.assertGreater(np.abs(terms).sum(), 1.0)  # the forces are not trivially zero
        np.testing.assert_array_equal(d["x"], b["vx"])
        np.testing.assert_array_equal(d["y"], b["vy"])
        no_korteweg = vdwsph.Rhs(vdwsph.load_case(CASE, SMALL + ["terms.korteweg=false"]))
        d = vdwsph.state_blocks(no_korteweg.f(0.0, self.y), self.case.n)
        terms = m * (b["vx"] * d["vx"] + b["vy"] * d["vy"] + d["u"])
        self.assertLess(abs(terms.sum()), 1e-12 * np.abs(terms).sum())
        # With it on, the rate is the Korteweg power, well above round-off: the test can fail.
        d = vdwsph.state_blocks(self.rhs.f(0.0, self.y), self.case.n)
        terms = m * (b["vx"] * d["vx"] + b["vy"] * d["vy"] + d["u"])
        self.assertGreater(abs(terms.sum()), 1e-6 * np.abs(terms).sum())

    def test_physics_fault_is_a_python_exception(self):
        y = self.y.copy()
        b = vdwsph.state_blocks(y, self.case.n)
        b["x"][:] = b["x"][0]  # every particle on one point: beyond close packing
        b["y"][:] = b["y"][0]
        with self.assertRaises(vdwsph.PhysicsFault) as e:
            self.rhs.f(0.0, y)
        self.assertIsInstance(e.exception, RuntimeError)

    def test_initial_state_is_the_runs_and_at_T0(self):
        y0 = vdwsph.initial_state(self.case)
        sim = vdwsph.Simulation(self.case)
        np.testing.assert_array_equal(sim.state, y0)
        T = self.rhs.fields(y0)["T"]
        # U_i is set from rho^H_i so that T = (U + alpha rho^H)/kB is T0 up to the round-off of
        # one subtraction and one division of numbers of size ~1 (a few ulp).
        np.testing.assert_allclose(T, self.case.T0, rtol=1e-14)


class Checkpoints(unittest.TestCase):
    def test_cli_checkpoint_matches_its_snapshot_and_restarts_from_python(self):
        run_sets = SMALL + QUIET_OUTPUT + [
            "output.snapshot_every=0.5",
            "output.diagnostics_every=0.1",
        ]
        with tempfile.TemporaryDirectory() as tmp:
            a, b = os.path.join(tmp, "a"), os.path.join(tmp, "b")
            for folder, t_end in ((a, "1.0"), (b, "1.5")):
                args = sets(run_sets + [f"time.t_end={t_end}"])
                cli = run_cli("run", CASE, "-o", folder, "-q", *args)
                self.assertEqual(cli.returncode, 0, cli.stderr)
            ckpt_file = os.path.join(a, "checkpoint.h5")
            ckpt = vdwsph.read_checkpoint(ckpt_file)
            self.assertEqual(ckpt["integrator"]["name"], "verlet-pc")
            self.assertEqual(ckpt["integrator"]["t"], 1.0)
            run = vdwsph.read_run(a, snapshots="last")
            snap = run["snapshots"][-1]
            self.assertEqual(snap["time"], 1.0)
            n = len(snap["x"])
            blocks = vdwsph.state_blocks(ckpt["integrator"]["y"], n)
            # The snapshot holds the checkpoint's state, positions wrapped into [0, L): the wrap
            # is one subtraction of L, exact to one ulp of L.
            L = snap["box_length"]
            for k in ("x", "y"):
                np.testing.assert_allclose(np.mod(blocks[k], L), snap[k], rtol=0, atol=4e-16 * L)
            for k in ("vx", "vy", "u"):
                np.testing.assert_array_equal(blocks[k], snap[k])

            # Written back from Python, the checkpoint still continues the run bitwise: the
            # restart to t = 1.5 gives the uninterrupted run's last snapshot.
            vdwsph.write_checkpoint(ckpt_file, ckpt)
            again = vdwsph.read_checkpoint(ckpt_file)
            np.testing.assert_array_equal(again["integrator"]["y"], ckpt["integrator"]["y"])
            np.testing.assert_array_equal(again["integrator"]["rates"], ckpt["integrator"]["rates"])
            cli = run_cli("run", "--restart", ckpt_file, "--set", "time.t_end=1.5", "-q")
            self.assertEqual(cli.returncode, 0, cli.stderr)
            restarted = vdwsph.read_run(a, snapshots="last")["snapshots"][-1]
            straight = vdwsph.read_run(b, snapshots="last")["snapshots"][-1]
            self.assertEqual(restarted["time"], 1.5)
            for k in vdwsph.run_folder.SNAPSHOT_ARRAYS:
                np.testing.assert_array_equal(restarted[k], straight[k], err_msg=k)

            # A checkpoint changed by hand is refused (content_sha256), as the command line does.
            with open(ckpt_file, "r+b") as f:
                f.seek(-64, os.SEEK_END)
                f.write(b"\x00" * 8)
            with self.assertRaisesRegex(RuntimeError, "checkpoint"):
                vdwsph.read_checkpoint(ckpt_file)

    def test_simulation_continues_bitwise_from_its_checkpoint(self):
        case = vdwsph.load_case(CASE, SMALL)
        whole = vdwsph.Simulation(case)
        whole.advance(0.5)
        first = vdwsph.Simulation(case)
        first.advance(0.25)
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "c.h5")
            ckpt = {"case_toml": case.to_toml(), "integrator": first.checkpoint()}
            vdwsph.write_checkpoint(path, ckpt)
            second = vdwsph.Simulation(case)
            second.restore(vdwsph.read_checkpoint(path)["integrator"])
        second.advance(0.5)
        np.testing.assert_array_equal(second.state, whole.state)

    def test_write_checkpoint_refuses_unknown_keys(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "c.h5")
            with self.assertRaisesRegex(ValueError, "unknown key 'restart'"):
                vdwsph.write_checkpoint(path, {"restart": 1, "integrator": {"name": "verlet-pc"}})
            with self.assertRaisesRegex(ValueError, "'integrator'.* is missing"):
                vdwsph.write_checkpoint(path, {"case_toml": ""})
            self.assertFalse(os.path.exists(path))


class RunFolder(unittest.TestCase):
    def test_reads_what_a_run_wrote(self):
        with tempfile.TemporaryDirectory() as tmp:
            folder = os.path.join(tmp, "run")
            run_sets = SMALL + [
                "output.splash=false",
                "output.plots=false",
                "output.snapshot_every=0.5",
                "output.diagnostics_every=0.25",
                "time.t_end=1.0",
            ]
            cli = run_cli("run", CASE, "-o", folder, "-q", *sets(run_sets))
            self.assertEqual(cli.returncode, 0, cli.stderr)
            run = vdwsph.read_run(folder)
            self.assertEqual([s["time"] for s in run["snapshots"]], [0.0, 0.5, 1.0])
            np.testing.assert_array_equal(run["diagnostics"]["t"], [0.0, 0.25, 0.5, 0.75, 1.0])
            self.assertEqual(run["case"]["lattice"]["nx"], 10)
            self.assertEqual(run["snapshots"][0]["case"]["lattice.nx"], "10")
            # diagnostics.csv is computed from the same state as the snapshot at that time.
            last = run["snapshots"][-1]
            ek = 0.5 * np.sum(last["mass"] * (last["vx"] ** 2 + last["vy"] ** 2))
            self.assertAlmostEqual(run["diagnostics"]["E_kinetic"][-1], ek, delta=1e-14 * ek)
            self.assertEqual(run["analysis"]["time"], 1.0)
            self.assertIn("r_mid", run["profiles"])
            self.assertEqual(run["run_stats"]["integrator"], "verlet-pc")

            # A damaged snapshot is refused before h5py parses it, naming the file.
            with open(run["snapshot_files"][1], "r+b") as f:
                f.seek(100)
                f.write(b"\xff")
            with self.assertRaisesRegex(ValueError, "snap_000001.h5part': damaged"):
                vdwsph.read_snapshot(run["snapshot_files"][1])

    def test_not_a_run_folder(self):
        with tempfile.TemporaryDirectory() as tmp:
            with self.assertRaisesRegex(ValueError, "not a vdwsph run folder"):
                vdwsph.read_run(tmp)
            with self.assertRaises(FileNotFoundError):
                vdwsph.read_run(os.path.join(tmp, "missing"))


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0], "-v"])
