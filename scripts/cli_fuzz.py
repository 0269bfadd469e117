#!/usr/bin/env python3
"""Hostile command-line campaign against build/vdwsph (docs/robustness.md, "Fuzz campaigns").

Usage: cli_fuzz.py REPO WORKDIR [--n N] [--seed S] [--only run,analyze,phase,sweep,restart]
                   [--budget SECONDS]

Generates invocations of `vdwsph run cases/default_drop.toml --set ...` (keys of cases/README.md
with extreme values, contradictory combinations, malformed assignments, hostile paths),
`analyze` on damaged copies of a run folder, `phase-diagram` with hostile options, `sweep` with
generated sweep files (mostly --dry-run) and `run --restart` from tampered folders. Checks per
invocation: exit status in {0, 1, 2}, no signal, no internal text (BAD_TEXT) in the output; exit 2:
a message, and the -o folder and the working folder unchanged; exit 0 of a run: case.toml echoes
every numeric --set, diagnostics.csv strictly increasing and ending at time.t_end (unless an
equilibrium stop), analysis.json at that time. Every invocation is a JSON line in
WORKDIR/log.jsonl; violations are printed as FINDING (those marked SOFT are for reading: the
message names a key, but not one of those set). Folders of findings are kept in WORKDIR.
Run with OMP_NUM_THREADS=1 (set for the children) and nice; about 5-10 invocations a second.
"""
import argparse
import hashlib
import json
import math
import os
import random
import re
import shutil
import subprocess
import time
import tomllib

BAD_TEXT = ["terminate called", "std::", "bad_alloc", "stoi", "stod", "basic_string", "Brent",
            "what():", "Assertion", "Segmentation", "core dumped", "AddressSanitizer", "HDF5-DIAG",
            "vector::", "out_of_range", "length_error", "invalid_argument", "nlohmann", "toml::",
            "Traceback", "Aborted", "infinite loop closing library", "HDF5-DIAG", "filesystem error", "CVODE_", "ARK_", "[ARKODE", "[CVODE", "#000:"]

VALUES = ["0", "-1", "nan", "-nan", "inf", "-inf", "+inf", "1e308", "-1e308", "1e-308", "4.9e-324",
          "1e-320", "99999999999999999999", "9223372036854775807", "-9223372036854775808",
          "4294967297", "2147483648", "", " ", "abc", "true", "false", '"quoted"', "'single'",
          "\u00fcn\u00efc\u00f8d\u00e9", "\u2603", "../../x", "/etc/passwd", "a/b", "..", ".",
          "0x10", "1_000", "[1,2]", "{a=1}", "1.5", "0.5", "2", "3.12", "1e9", "-0", "0.0", " 1",
          "1 ", "1e", "1..2", "x" * 300, "=", "a=b", "\t", "NaN", "INF", "1e-5", "0.1", "10",
          "1000000", "-0.5", "0.999999", "1.0000001", "0.005", "3", "64", "[]", "\"\"", "#",
          "1 # comment", "\x01", "1e400", "-1e400", "1e-400"]

CONTRADICTIONS = [
    ["kernel.H0=1", "kernel.h0=3.12"],
    ["adke.lambda_min=5", "adke.lambda_max=1"],
    ["equilibrium.enabled=true", "equilibrium.check_every=0.7"],
    ["equilibrium.enabled=true", "equilibrium.window=0.5", "equilibrium.check_every=1"],
    ["equilibrium.enabled=true", "equilibrium.check_every=0.5", "equilibrium.window=0.5",
     "equilibrium.stop=true"],
    ["terms.energy=false", "time.integrator=cvode-bdf"],
    ["terms.energy=false", "time.integrator=erk", "time.adaptive=true"],
    ["time.adaptive=true", "time.integrator=verlet-pc"],
    ["output.snapshot_every=100"], ["output.diagnostics_every=100"],
    ["output.diagnostics_every=0.3"], ["output.snapshot_every=0.3"],
    ["time.dt=0.4"], ["time.dt=5"], ["time.dt=0.007"],
    ["lattice.nx=0"], ["lattice.nx=1", "lattice.ny=1"], ["lattice.nx=2", "lattice.ny=2"],
    ["box.L=1"], ["box.L=10"], ["box.L=1e20"], ["box.L=100000"],
    ["lattice.spacing=100"], ["lattice.spacing=1e-5"],
    ["fluid.mass=2.5"], ["fluid.mass=1.99"], ["fluid.beta=0"],
    ["fluid.T0=0"], ["fluid.T0=1e-300"], ["fluid.T0=1e300"],
    ["kernel.h0=0.001"], ["kernel.h0=30", "kernel.H0=30"], ["kernel.H0=31"],
    ["adke.enabled=false", "kernel.h0=0.8", "kernel.H0=0.8"],
    ["adke.pilot_h=31"], ["adke.reference_density=1e308"], ["adke.k=0"], ["adke.epsilon=1.01"],
    ["time.integrator=erk", "time.erk_table=NOPE"],
    ["time.integrator=erk", "time.erk_table=ARKODE_HEUN_EULER_2_1_2", "time.adaptive=true"],
    ["time.integrator=cvode-adams", "time.anderson_depth=17"],
    ["time.integrator=cvode-adams", "time.anderson_depth=16"],
    ["time.integrator=cvode-bdf", "time.rtol=0"], ["time.integrator=cvode-bdf", "time.rtol=1"],
    ["time.integrator=cvode-bdf", "time.atol_energy=0", "time.atol_position=0"],
    ["time.integrator=erk", "time.max_steps=1"], ["time.integrator=cvode-bdf", "time.max_steps=0"],
    ["output.analyze=false", "output.plots=true"], ["output.splash=false", "output.analyze=false"],
    ["case.name=../x"], ["case.name=a/b"], ["case.name=.hidden"], ["case.name=-x"],
    ["case.name=" + "n" * 256], ["case.description=" + "d" * 5000],
    ["terms.cohesion=false", "fluid.alpha=0"], ["terms.cohesion=false", "terms.korteweg=false",
                                                "terms.viscosity=false", "terms.conduction=false"],
    ["lattice.jitter=0.999"], ["lattice.jitter=1"], ["lattice.seed=-1"],
    ["lattice.seed=18446744073709551615"],
    ["fluid.kB=1e-300"], ["fluid.alpha=1e300"], ["fluid.beta=1e-300"],
    ["transport.eta=1e300"], ["transport.kappa=1e300"], ["korteweg.K=1e300"],
]


def keys_from_readme(repo):
    text = open(os.path.join(repo, "cases/README.md"), encoding="utf-8").read()
    keys = set(re.findall(r"`([a-z]+\.[A-Za-z0-9_]+)`", text))
    keys |= {"equilibrium.drift_rho", "equilibrium.drift_R", "equilibrium.drift_T"}
    return sorted(k for k in keys if k.split(".")[0] in (
        "case", "box", "lattice", "fluid", "transport", "korteweg", "kernel", "adke", "terms",
        "time", "output", "equilibrium"))


def tree_digest(path):
    """md5 of every file (name, size, content) under path; None when path does not exist."""
    if not os.path.lexists(path):
        return None
    if not os.path.isdir(path) or os.path.islink(path):
        st = os.lstat(path)
        return ("file", st.st_size, _md5(path) if os.path.isfile(path) else "")
    out = []
    for root, dirs, files in os.walk(path):
        dirs.sort()
        for f in sorted(files + [d for d in dirs if os.path.islink(os.path.join(root, d))]):
            p = os.path.join(root, f)
            rel = os.path.relpath(p, path)
            if os.path.isfile(p) and not os.path.islink(p):
                out.append((rel, os.path.getsize(p), _md5(p)))
            else:
                out.append((rel, "special"))
        for d in dirs:
            out.append((os.path.relpath(os.path.join(root, d), path) + "/",))
    return tuple(out)


def _md5(p):
    h = hashlib.md5()
    with open(p, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


class Campaign:
    def __init__(self, repo, work, seed):
        self.repo = os.path.abspath(repo)
        self.exe = os.path.join(self.repo, "build/vdwsph")
        self.case = os.path.join(self.repo, "cases/default_drop.toml")
        self.work = os.path.abspath(work)
        os.makedirs(self.work, exist_ok=True)
        self.rng = random.Random(seed)
        self.keys = keys_from_readme(self.repo)
        self.n = 0
        self.findings = []
        self.stats = {}
        self.log = open(os.path.join(self.work, "log.jsonl"), "a")
        self.env = dict(os.environ, OMP_NUM_THREADS="1")

    # ------------------------------------------------------------------ core
    def invoke(self, cat, args, cwd, watch, expect_unchanged_on_2=True, timeout=60,
               check=None):
        """Runs one command; watch: paths whose tree must be unchanged after exit 2."""
        self.n += 1
        before = {w: tree_digest(w) for w in watch}
        cwd_before = tree_digest(cwd)
        t0 = time.time()
        try:
            p = subprocess.run([self.exe] + args, cwd=cwd, env=self.env, capture_output=True,
                               timeout=timeout, stdin=subprocess.DEVNULL)
            rc, out, err = p.returncode, p.stdout.decode("utf-8", "replace"), \
                p.stderr.decode("utf-8", "replace")
        except subprocess.TimeoutExpired as e:
            rc, out, err = "timeout", (e.stdout or b"").decode("utf-8", "replace"), \
                (e.stderr or b"").decode("utf-8", "replace")
        wall = time.time() - t0
        problems = []
        if rc == "timeout":
            problems.append("timeout %ds" % timeout)
        elif rc < 0:
            problems.append("killed by signal %d" % -rc)
        elif rc not in (0, 1, 2):
            problems.append("exit %d not in {0,1,2}" % rc)
        for b in BAD_TEXT:
            if b in err or b in out:
                problems.append("internal text %r in output" % b)
        if rc == 2:
            if expect_unchanged_on_2:
                for w in watch:
                    if tree_digest(w) != before[w]:
                        problems.append("exit 2 but %s changed" % w)
                if tree_digest(cwd) != cwd_before:
                    problems.append("exit 2 but cwd %s changed" % cwd)
            if not err.strip():
                problems.append("exit 2 with empty stderr")
        if rc == 1 and not err.strip():
            problems.append("exit 1 with empty stderr")
        if check and rc == 0:
            try:
                problems += check(out, err) or []
            except Exception as e:  # noqa: BLE001 - a check that cannot read is a finding
                problems.append("post-check failed: %r" % (e,))
        if check and rc in (1, 2):
            try:
                problems += getattr(check, "on_fail", lambda o, e, r: [])(out, err, rc) or []
            except Exception as e:  # noqa: BLE001
                problems.append("post-check failed: %r" % (e,))
        rec = {"n": self.n, "cat": cat, "args": args, "cwd": cwd, "rc": rc, "wall": round(wall, 2),
               "stderr_tail": err[-600:], "problems": problems}
        self.log.write(json.dumps(rec) + "\n")
        self.log.flush()
        key = (cat, rc)
        self.stats[key] = self.stats.get(key, 0) + 1
        if problems:
            self.findings.append(rec)
            print("FINDING #%d [%s] rc=%s %s\n  args=%r\n  stderr=%s" % (
                self.n, cat, rc, problems, args, err[-400:].replace("\n", "\n         ")),
                flush=True)
        return rc, out, err

    def fresh(self, tag):
        d = os.path.join(self.work, "%05d_%s" % (self.n + 1, tag))
        if os.path.exists(d):
            shutil.rmtree(d)
        os.makedirs(d)
        return d

    # ------------------------------------------------------------------ run
    def hostile_sets(self):
        r = self.rng
        sets = []
        mode = r.random()
        if mode < 0.25:
            plaus = {"fluid.T0": ["0.3", "0.7", "1.1", "0.9"], "fluid.mass": ["0.4", "0.5", "1.0"],
                     "time.integrator": ["erk", "cvode-adams", "cvode-bdf", "verlet-pc"],
                     "time.adaptive": ["true", "false"], "kernel.type": ["wendland-c2", "lucy"],
                     "adke.enabled": ["false"], "terms.energy": ["false"],
                     "terms.korteweg": ["false"], "terms.cohesion": ["false"],
                     "lattice.jitter": ["0.1", "0.5"], "lattice.nx": ["10", "20"],
                     "lattice.ny": ["10", "20"], "time.dt": ["0.0025", "0.01", "0.001"],
                     "output.snapshot_every": ["0.25", "0.5", "1", "0.005"],
                     "output.diagnostics_every": ["0.25", "0.005", "0.1"],
                     "equilibrium.enabled": ["true"], "output.splash": ["false"],
                     "output.analyze": ["false", "true"], "korteweg.K": ["1", "0"],
                     "time.rtol": ["1e-4", "1e-8"], "adke.scale_long_range": ["false"],
                     "adke.reference_density": ["1.0"], "adke.pilot_h": ["2"]}
            for _ in range(r.randint(1, 3)):
                k = r.choice(sorted(plaus))
                sets.append("%s=%s" % (k, r.choice(plaus[k])))
        elif mode < 0.55:
            for _ in range(r.randint(1, 3)):
                sets.append("%s=%s" % (r.choice(self.keys), r.choice(VALUES)))
        elif mode < 0.85:
            sets += r.choice(CONTRADICTIONS)
            if r.random() < 0.3:
                sets.append("%s=%s" % (r.choice(self.keys), r.choice(VALUES)))
        elif mode < 0.93:
            bad = r.choice(["foo.bar=1", "case=1", ".=1", "time.=1", "time.t_end.x=1", "=1",
                            "time.t_end", "time.t_end==1", " time.t_end=1", "TIME.T_END=1",
                            "time.t_end=1=2", "time..t_end=1", "box.L=1\nbox.L=2",
                            "fluid.T0=0.7\nfluid.mass=0.5", "fluid.T0=0.7 # c",
                            "lattice=1", "[x]=1", "\"time.t_end\"=1"])
            sets.append(bad)
        else:
            k = r.choice(self.keys)
            sets += ["%s=%s" % (k, r.choice(VALUES)), "%s=%s" % (k, r.choice(VALUES))]
        return sets

    def run_case(self):
        r = self.rng
        d = self.fresh("run")
        out = os.path.join(d, "out")
        t_end = r.choice(["0.5", "1", "1.5", "2", "0.5", "1"])
        sets = self.hostile_sets()
        if r.random() < 0.1:
            t_end = r.choice(["0.005", "0.0025", "0.501", "1e-9", "0", "-1", "nan", "inf",
                              "1e17", "0.5000000001", "2.0000000000000004"])
        speed = ["output.plots=false"] if r.random() < 0.7 else []
        allsets = speed + sets + ["time.t_end=" + t_end]
        if r.random() < 0.04:
            out = os.path.join(d, r.choice(["y" * 300, "a/" * 2100, "out/../../out2"]))
        args = ["run", self.case, "-o", out, "-q"]
        if r.random() < 0.04:
            args[1] = r.choice([os.path.join(d, "z" * 300 + ".toml"), "/proc/self/status",
                                "/dev/stdin", d + "/", self.case + "/"])
        for s in allsets:
            args += ["--set", s]
        if r.random() < 0.05:
            args.append("--json")
        expect = self._expected(allsets)
        chk = self._run_check(out, expect)
        rc, _, err = self.invoke("run", args, d, [out], check=chk)
        shutil.rmtree(d, ignore_errors=True) if rc in (0, 2) and not self._last_problem() else None

    def _last_problem(self):
        return self.findings and self.findings[-1]["n"] == self.n

    @staticmethod
    def _expected(sets):
        """Effective overrides (last wins) that parse as plain numbers."""
        e = {}
        for s in sets:
            if "=" not in s:
                continue
            k, v = s.split("=", 1)
            e[k] = v
        return e

    def _run_check(self, out, expect):
        def check(o, err):
            probs = []
            ct = os.path.join(out, "case.toml")
            if not os.path.isfile(ct):
                return ["exit 0 but no case.toml"]
            case = tomllib.load(open(ct, "rb"))
            t_end = case["time"]["t_end"]
            dt = case["time"]["dt"]
            eq = case["equilibrium"]["enabled"] and case["equilibrium"]["stop"]
            # echoed overrides equal the requested numeric values
            for k, v in expect.items():
                sec, key = k.split(".", 1)
                try:
                    want = float(v)
                except ValueError:
                    continue
                if not math.isfinite(want) or sec not in case or key not in case[sec]:
                    continue
                got = case[sec][key]
                if isinstance(got, bool):
                    continue
                if isinstance(got, (int, float)) and abs(got - want) > 1e-12 * max(1, abs(want)):
                    probs.append("case.toml %s = %r but --set %r" % (k, got, v))
            # diagnostics reached t_end
            dg = os.path.join(out, "diagnostics.csv")
            rows = [l for l in open(dg).read().splitlines() if l and not l.startswith("#")]
            last_t = float(rows[-1].split(",")[0])
            if not eq and abs(last_t - t_end) > 1e-9 * max(1.0, t_end):
                probs.append("diagnostics end at t=%r but t_end=%r" % (last_t, t_end))
            if last_t > t_end * (1 + 1e-9) + 1e-12:
                probs.append("diagnostics beyond t_end: %r > %r" % (last_t, t_end))
            ts = [float(l.split(",")[0]) for l in rows[1:]]
            if any(b <= a for a, b in zip(ts, ts[1:])):
                probs.append("diagnostics times not strictly increasing")
            for l in rows[1:]:
                for x in l.split(","):
                    try:
                        if not math.isfinite(float(x)):
                            probs.append("non-finite diagnostics value in row %r" % l[:80])
                            break
                    except ValueError:
                        pass
            if case["output"]["analyze"]:
                aj = os.path.join(out, "analysis.json")
                if not os.path.isfile(aj):
                    probs.append("output.analyze=true but no analysis.json")
                else:
                    a = json.load(open(aj))
                    ta = a.get("time")
                    if ta is None:
                        probs.append("analysis.json without time")
                    elif not eq and abs(ta - t_end) > 1e-9 * max(1.0, t_end):
                        probs.append("analysis.json time %r != t_end %r" % (ta, t_end))
                    elif eq and abs(ta - last_t) > 1e-9 * max(1.0, ta):
                        probs.append("analysis.json time %r != last diag %r" % (ta, last_t))
            else:
                if os.path.exists(os.path.join(out, "analysis.json")):
                    probs.append("output.analyze=false but analysis.json written")
            rs = os.path.join(out, "run_stats.json")
            if os.path.isfile(rs):
                s = json.load(open(rs))
                if s.get("interrupted"):
                    probs.append("run_stats interrupted at exit 0")
            else:
                probs.append("no run_stats.json")
            return probs

        def on_fail(o, err, rc):
            probs = []
            if rc == 2:
                low = err.lower()
                about_files = any(w in low for w in ("checkpoint", "diagnostics.csv",
                                                     "case.toml", "lock", "in use"))
                names_key = re.search(r"\b[a-z]+\.[A-Za-z0-9_]+\b", err) or "--" in err
                if not names_key:
                    probs.append("exit 2 message names no key or option")
                elif not about_files and not any(k.lower() in low for k in expect):
                    probs.append("SOFT: exit 2 message names none of the keys set")
            return probs
        check.on_fail = on_fail
        return check

    # ------------------------------------------------------------------ base folders
    def base_run(self, name, extra=()):
        d = os.path.join(self.work, "base_" + name)
        if os.path.isdir(os.path.join(d, "out")) and \
                os.path.isfile(os.path.join(d, "out/checkpoint.h5")):
            return os.path.join(d, "out")
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(d)
        args = ["run", self.case, "-o", os.path.join(d, "out"), "-q", "--set", "time.t_end=1",
                "--set", "output.snapshot_every=0.5", "--set", "output.plots=false"]
        for e in extra:
            args += ["--set", e]
        p = subprocess.run([self.exe] + args, cwd=d, env=self.env, capture_output=True)
        if p.returncode != 0:
            raise RuntimeError("base run failed: %s" % p.stderr.decode())
        return os.path.join(d, "out")

    # ------------------------------------------------------------------ analyze
    def analyze_case(self):
        r = self.rng
        base = self.base_run("drop")
        d = self.fresh("analyze")
        tgt = os.path.join(d, "run")
        shutil.copytree(base, tgt)
        snaps = sorted(f for f in os.listdir(tgt) if re.fullmatch(r"snap_\d+\.h5part", f))
        kind = r.choice(["truncate_last", "truncate_all", "empty_last", "empty_all", "flip_last",
                         "flip_all", "rm_snaps", "dir_as_snap", "symlink_loop", "empty_folder",
                         "missing", "text_file", "series_only", "rm_series", "zero_fill",
                         "snapshot_direct_truncated", "snapshot_direct_flip", "garbage_series",
                         "dangling_symlink", "fifo", "unreadable", "case_toml_garbage",
                         "devnull", "rm_case_toml", "huge_name"])
        target = tgt
        def trunc(p, frac):
            sz = os.path.getsize(p)
            with open(p, "r+b") as f:
                f.truncate(int(sz * frac))
        def flip(p, n):
            sz = os.path.getsize(p)
            with open(p, "r+b") as f:
                for _ in range(n):
                    off = r.randrange(sz)
                    f.seek(off)
                    b = f.read(1)
                    f.seek(off)
                    f.write(bytes([b[0] ^ (1 << r.randrange(8))]))
        if kind == "truncate_last":
            trunc(os.path.join(tgt, snaps[-1]), r.random())
        elif kind == "truncate_all":
            for s in snaps:
                trunc(os.path.join(tgt, s), r.random())
        elif kind == "empty_last":
            trunc(os.path.join(tgt, snaps[-1]), 0)
        elif kind == "empty_all":
            for s in snaps:
                trunc(os.path.join(tgt, s), 0)
        elif kind == "flip_last":
            flip(os.path.join(tgt, snaps[-1]), r.randint(1, 200))
        elif kind == "flip_all":
            for s in snaps:
                flip(os.path.join(tgt, s), r.randint(1, 200))
        elif kind == "rm_snaps":
            for s in snaps:
                os.remove(os.path.join(tgt, s))
        elif kind == "dir_as_snap":
            os.remove(os.path.join(tgt, snaps[-1]))
            os.mkdir(os.path.join(tgt, snaps[-1]))
        elif kind == "symlink_loop":
            os.remove(os.path.join(tgt, snaps[-1]))
            os.symlink(snaps[-1], os.path.join(tgt, snaps[-1]))
        elif kind == "dangling_symlink":
            os.remove(os.path.join(tgt, snaps[-1]))
            os.symlink("/nonexistent/x", os.path.join(tgt, snaps[-1]))
        elif kind == "fifo":
            os.remove(os.path.join(tgt, snaps[-1]))
            os.mkfifo(os.path.join(tgt, snaps[-1]))
        elif kind == "unreadable":
            os.chmod(os.path.join(tgt, snaps[-1]), 0)
        elif kind == "empty_folder":
            shutil.rmtree(tgt)
            os.mkdir(tgt)
        elif kind == "missing":
            shutil.rmtree(tgt)
        elif kind == "text_file":
            shutil.rmtree(tgt)
            open(tgt, "w").write("hello\n")
        elif kind == "series_only":
            for s in snaps:
                os.remove(os.path.join(tgt, s))
        elif kind == "rm_series":
            if os.path.exists(os.path.join(tgt, "snapshots.h5part")):
                os.remove(os.path.join(tgt, "snapshots.h5part"))
        elif kind == "garbage_series":
            open(os.path.join(tgt, "snapshots.h5part"), "wb").write(os.urandom(4096))
        elif kind == "zero_fill":
            p = os.path.join(tgt, snaps[-1])
            sz = os.path.getsize(p)
            with open(p, "r+b") as f:
                off = r.randrange(sz)
                f.seek(off)
                f.write(b"\0" * min(4096, sz - off))
        elif kind == "snapshot_direct_truncated":
            target = os.path.join(tgt, snaps[-1])
            trunc(target, r.random())
        elif kind == "snapshot_direct_flip":
            target = os.path.join(tgt, snaps[-1])
            flip(target, r.randint(1, 50))
        elif kind == "case_toml_garbage":
            open(os.path.join(tgt, "case.toml"), "wb").write(os.urandom(300))
        elif kind == "rm_case_toml":
            os.remove(os.path.join(tgt, "case.toml"))
        elif kind == "devnull":
            target = "/dev/null"
        elif kind == "huge_name":
            target = os.path.join(d, "x" * 300)
        args = ["analyze", target]
        if r.random() < 0.5:
            args.append("--no-plots")
        if r.random() < 0.5:
            args.append("--json")
        if r.random() < 0.05:
            args.append(r.choice(["--bogus", "--json=1", "", "extra_arg"]))
        def check(o, err):
            probs = []
            aj = os.path.join(tgt, "analysis.json") if os.path.isdir(tgt) else None
            if aj and os.path.isfile(aj) and os.path.isfile(os.path.join(tgt, "case.toml")):
                ta = json.load(open(aj)).get("time")
                try:
                    te = tomllib.load(open(os.path.join(tgt, "case.toml"), "rb"))["time"]["t_end"]
                except Exception:  # noqa: BLE001 - tampered case.toml
                    te = None
                if te is not None and ta is not None and abs(ta - te) > 1e-9 \
                        and "warning" not in err.lower():
                    probs.append("analyze exit 0 at t=%r (t_end %r) without a warning" % (ta, te))
            if "--json" in args:
                j = json.loads(o)
                for k in ("time", "T_liquid", "rho_liquid"):
                    if k not in j:
                        probs.append("analyze --json lacks %s" % k)
            return probs
        check.on_fail = lambda o, e, rc: []
        rc, o, err = self.invoke("analyze:" + kind, args, d, [tgt], check=check)
        if os.path.exists(os.path.join(tgt, snaps[-1])):
            try:
                os.chmod(os.path.join(tgt, snaps[-1]), 0o644)
            except OSError:
                pass
        if not self._last_problem():
            shutil.rmtree(d, ignore_errors=True)

    # ------------------------------------------------------------------ phase diagram
    def phase_case(self):
        r = self.rng
        d = self.fresh("phase")
        args = ["phase-diagram"]
        for _ in range(r.randint(1, 3)):
            c = r.random()
            if c < 0.35:
                args += ["--T-min", r.choice(VALUES + ["0.2", "0.29", "0.2962", "0.002963",
                                                       "0.00296", "0.9", "1e-3", "0.01"])]
            elif c < 0.55:
                args += ["-n", r.choice(VALUES + ["1", "2", "100000000", "1000"])]
            elif c < 0.85:
                k = r.choice(["fluid.kB", "fluid.alpha", "fluid.beta", "fluid.mass", "box.L",
                              "lattice.nx", "fluid.T0", "fluid"])
                args += ["--set", "%s=%s" % (k, r.choice(VALUES))]
            elif c < 0.93:
                args.append("--csv")
            else:
                args.append(r.choice(["--T-min", "-n", "--set", "--bogus", "x", "--T-min=0.3",
                                      "-n5", "--", "-"]))
        def check(o, err):
            probs = []
            nums = re.findall(r"[-+]?(?:\d+\.?\d*(?:[eE][-+]?\d+)?|nan|inf)", o)
            if any(x in ("nan", "inf", "-nan", "-inf", "+inf") for x in nums):
                probs.append("phase-diagram printed nan/inf")
            if not o.strip():
                probs.append("phase-diagram exit 0 printed nothing")
            return probs
        def on_fail(o, err, rc):
            if rc == 1:
                return ["phase-diagram exit 1 (input should be refused with 2 or computed)"]
            return []
        check.on_fail = on_fail
        self.invoke("phase", args, d, [d], timeout=60, check=check)
        if not self._last_problem():
            shutil.rmtree(d, ignore_errors=True)

    # ------------------------------------------------------------------ sweep
    def sweep_case(self):
        r = self.rng
        d = self.fresh("sweep")
        tmpl = r.choice(["%s" % self.case, "../nope.toml", "", "/dev/zero", d, "/etc/passwd",
                         "tmpl.toml", self.case, self.case, self.case])
        open(os.path.join(d, "tmpl.toml"), "w").write("[time]\nt_end = 1.0\n")
        name = r.choice(["fz"] * 12 + ["../x", "a/b", "", "." , "x" * 201, "\u00fc", "-x",
                         "ok.name+1"])
        jobs = r.choice(["0", "1", "2", "1", "0"] * 3 + ["-1", "1e9", "\"two\"",
                                                        "99999999999999999999"])
        lines = ["[sweep]", 'name = %s' % json.dumps(name), 'template = %s' % json.dumps(tmpl),
                 "jobs = %s" % jobs]
        if r.random() < 0.8:
            lines.append("[set]")
            for _ in range(r.randint(0, 3)):
                k = r.choice(self.keys + ["case.name", "foo.bar", "time"])
                lines.append('"%s" = %s' % (k, self._toml_val()))
            lines.append('"time.t_end" = 1.0')
        if r.random() < 0.8:
            lines.append("[grid]")
            for _ in range(r.randint(0, 3)):
                k = r.choice(self.keys)
                c = r.random()
                if c < 0.15:
                    v = "[]"
                elif c < 0.3:
                    v = self._toml_val()
                elif c < 0.4:
                    v = "[%s]" % ", ".join(["%d" % i for i in range(r.choice([200, 10001, 3]))])
                elif c < 0.5:
                    v = "[%s]" % ", ".join(['"%s"' % ("v" * r.choice([1, 100, 250]) + str(i))
                                            for i in range(3)])
                else:
                    v = "[%s]" % ", ".join(self._toml_val() for _ in range(r.randint(1, 4)))
                lines.append('"%s" = %s' % (k, v))
        for _ in range(r.choice([0, 0, 1, 2])):
            lines.append("[[runs]]")
            for _ in range(r.randint(0, 2)):
                lines.append('"%s" = %s' % (r.choice(self.keys), self._toml_val()))
        if r.random() < 0.1:
            lines.append(r.choice(["[extra]", "x = 1", "[sweep]", "[[grid]]", "garbage ]]",
                                   "[runs]"]))
        sf = os.path.join(d, "s.toml")
        open(sf, "w", encoding="utf-8").write("\n".join(lines) + "\n")
        out = os.path.join(d, "out")
        args = ["sweep", sf, "-o", out]
        dry = r.random() < 0.9
        if dry:
            args.append("--dry-run")
        else:
            args += ["-j", "1"]
        if r.random() < 0.1:
            args += ["-j", r.choice(["0", "-1", "abc", "1e3", "99999999999"])]
        if r.random() < 0.05:
            args.append("--report-only")
        def check(o, err):
            probs = []
            if dry and os.path.exists(out):
                probs.append("--dry-run created the output folder")
            return probs
        check.on_fail = lambda o, e, rc: []
        self.invoke("sweep" + (":dry" if dry else ":run"), args, d, [out], check=check,
                    timeout=120 if not dry else 60)
        if not self._last_problem():
            shutil.rmtree(d, ignore_errors=True)

    def _toml_val(self):
        return self.rng.choice(["0", "-1", "nan", "inf", "-inf", "1e308", "1e-308", "1.5", "0.5",
                                "99999999999999999999", "9223372036854775807", '""', '"abc"',
                                "true", "false", "[1, 2]", "{a = 1}", '"\u00fc"', '"../x"',
                                "0.1", "2", "1979-05-27", "0.8", "0.3"])

    # ------------------------------------------------------------------ restart
    def restart_case(self):
        r = self.rng
        base = self.base_run("drop")
        d = self.fresh("restart")
        tgt = os.path.join(d, "run")
        shutil.copytree(base, tgt)
        ck = os.path.join(tgt, "checkpoint.h5")
        kind = r.choice(["none", "flip", "flip", "truncate", "empty", "edit_text", "edit_text",
                         "rm_diag_rows", "garbage_case_toml", "rm_case_toml", "other_case",
                         "dir_ckpt", "swap_snap", "append_junk", "rm_snaps", "add_diag_rows",
                         "edit_case_toml_nx", "lock_file_junk"])
        if kind == "flip":
            sz = os.path.getsize(ck)
            with open(ck, "r+b") as f:
                for _ in range(r.randint(1, 20)):
                    off = r.randrange(sz)
                    f.seek(off)
                    b = f.read(1)
                    f.seek(off)
                    f.write(bytes([b[0] ^ (1 << r.randrange(8))]))
        elif kind == "truncate":
            with open(ck, "r+b") as f:
                f.truncate(int(os.path.getsize(ck) * r.random()))
        elif kind == "empty":
            open(ck, "wb").close()
        elif kind == "edit_text":
            data = open(ck, "rb").read()
            subs = [(b"kappa = 5", b"kappa = 9"), (b"t_end = 1", b"t_end = 7"),
                    (b"nx = 30", b"nx = 31"), (b"verlet-pc", b"verlet-pX"),
                    (b"vdwsph-checkpoint", b"vdwsph-checkpoinX")]
            a, b = r.choice(subs)
            if a in data:
                data = data.replace(a, b, 1)
            open(ck, "wb").write(data)
        elif kind == "rm_diag_rows":
            p = os.path.join(tgt, "diagnostics.csv")
            ls = open(p).read().splitlines()
            open(p, "w").write("\n".join(ls[:max(1, len(ls) - r.randint(1, 5))]) + "\n")
        elif kind == "add_diag_rows":
            p = os.path.join(tgt, "diagnostics.csv")
            ls = open(p).read().splitlines()
            open(p, "w").write("\n".join(ls + ls[-2:]) + "\n")
        elif kind == "garbage_case_toml":
            open(os.path.join(tgt, "case.toml"), "wb").write(os.urandom(200))
        elif kind == "rm_case_toml":
            os.remove(os.path.join(tgt, "case.toml"))
        elif kind == "edit_case_toml_nx":
            p = os.path.join(tgt, "case.toml")
            t = open(p).read()
            open(p, "w").write(t.replace("T0 = 0.5", "T0 = 0.6", 1))
        elif kind == "other_case":
            other = self.base_run("small", ["lattice.nx=10", "lattice.ny=10"])
            shutil.copy(os.path.join(other, "checkpoint.h5"), ck)
        elif kind == "dir_ckpt":
            os.remove(ck)
            os.mkdir(ck)
        elif kind == "swap_snap":
            shutil.copy(os.path.join(tgt, "snap_000000.h5part")
                        if os.path.exists(os.path.join(tgt, "snap_000000.h5part"))
                        else os.path.join(tgt, sorted(f for f in os.listdir(tgt)
                                                      if f.startswith("snap_"))[0]), ck)
        elif kind == "append_junk":
            open(ck, "ab").write(os.urandom(1000))
        elif kind == "rm_snaps":
            for f in os.listdir(tgt):
                if f.startswith("snap_"):
                    os.remove(os.path.join(tgt, f))
        elif kind == "lock_file_junk":
            open(os.path.join(tgt, ".vdwsph.lock"), "w").write("process 1 on host nowhere\n")
        args = ["run", "--restart", r.choice([ck, tgt, tgt + "/"]), "-q"]
        t_end = r.choice(["1.5", "2", "1.5", "1", "0.5", "nan", "inf", "1e308", "1e17", "-1",
                          "1.0000001", "1.5", "abc", ""])
        args += ["--set", "time.t_end=" + t_end]
        if r.random() < 0.5:
            args += ["--set", "output.plots=false"]
        if r.random() < 0.3:
            k = r.choice(["output.snapshot_every", "output.diagnostics_every", "output.analyze",
                          "output.splash", "equilibrium.enabled", "equilibrium.check_every",
                          "fluid.T0", "time.dt", "lattice.nx", "case.name", "time.integrator",
                          "equilibrium.window"])
            args += ["--set", "%s=%s" % (k, r.choice(VALUES))]
        if r.random() < 0.05:
            args += r.choice([[self.case], ["-o", d], ["--force"]])
        expect = self._expected([a for a in args if "=" in a and not a.startswith("/")])
        chk = self._run_check(tgt, expect)
        rc, o, err = self.invoke("restart:" + kind, args, d, [tgt], check=chk)
        # Extra diagnostics rows are what a run killed between a row and its checkpoint leaves:
        # the restart rewrites the file with the checkpoint's rows (checked by _run_check).
        if rc == 0 and kind not in ("none", "append_junk", "rm_snaps", "lock_file_junk",
                                    "add_diag_rows"):
            self.findings.append({"n": self.n, "cat": "restart:" + kind, "args": args, "rc": 0,
                                  "problems": ["restart from tampered folder (%s) exit 0" % kind]})
            print("FINDING #%d restart from tampered (%s) exit 0: %r" % (self.n, kind, args),
                  flush=True)
        if not self._last_problem():
            shutil.rmtree(d, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("repo")
    ap.add_argument("work")
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--budget", type=float, default=1e9)
    ap.add_argument("--only", default="run,analyze,phase,sweep,restart")
    a = ap.parse_args()
    c = Campaign(a.repo, a.work, a.seed)
    cats = a.only.split(",")
    weights = {"run": 45, "analyze": 15, "phase": 15, "sweep": 15, "restart": 15}
    pop = [k for k in cats for _ in range(weights[k])]
    t0 = time.time()
    i = 0
    while i < a.n and time.time() - t0 < a.budget:
        getattr(c, pop[c.rng.randrange(len(pop))] + "_case")()
        i += 1
    print("DONE: %d invocations in %.0f s, %d findings" % (c.n, time.time() - t0,
                                                         len(c.findings)))
    for k in sorted(c.stats, key=str):
        print("  %-32s rc=%-8s %d" % (k[0], k[1], c.stats[k]))


if __name__ == "__main__":
    main()
