"""The phase diagram from Python: vdwsph.phase_diagram against `vdwsph phase-diagram --csv`, and
both against an independent Maxwell construction done here with SciPy.

For two fluids (the default, and alpha = 3, beta = 0.4 from T = 0.3 with 40 points):
1. vdwsph.phase_diagram(...) gives the command line's table exactly (the CSV's 17 significant
   digits read back to the same doubles);
2. the binodal by Maxwell's construction (equal pressure and chemical potential, the formulas of
   docs/thermodynamics.md, solved with scipy.optimize.brentq) and the spinodal (the roots of
   (dp/drho)_T = 0) agree with it to the round-off floor of such a solve: the densities of a
   direct Maxwell solve carry eps (1 - T/T_c)^(-3/2) of round-off (thermo.hpp) near T_c, and at
   low T eps alpha/(beta kB T): mu of either phase is of size alpha/beta (the latent heat), and
   equal mu fixes ln p only to eps alpha/beta over d(mu)/d(ln p) ~ kB T; the spinodal's densities
   carry eps (1 - T/T_c)^(-1/2) (a simple root whose slope vanishes as sqrt(1 - T/T_c)). The
   assertions allow 100 times that, floored at 100 eps.
3. phase_diagram.png shows both curves with the critical point.

    PYTHONPATH=build/python python3 python/examples/phase_diagram.py
"""

import io
import os
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.optimize import brentq  # noqa: E402

import vdwsph  # noqa: E402

SOURCE = os.environ.get("VDWSPH_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "../.."))
EXE = os.environ.get("VDWSPH_EXECUTABLE", os.path.join(SOURCE, "build/vdwsph"))
EPS = np.finfo(float).eps
TIGHT = {"xtol": 1e-300, "rtol": 4 * EPS}  # brentq to the last bits


def cli_phase_diagram(sets, T_min, points):
    args = [EXE, "phase-diagram", "--csv", "-n", str(points)]
    args += [a for s in sets for a in ("--set", s)]
    if T_min is not None:
        args += ["--T-min", repr(T_min)]
    text = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    binodal, spinodal = text.split("\n\n")
    read = lambda block: np.genfromtxt(io.StringIO(block), delimiter=",", names=True)  # noqa: E731
    return read(binodal), read(spinodal)


class VanDerWaals:
    """p, mu and dp/drho of the 2D van der Waals fluid (docs/thermodynamics.md), per unit mass."""

    def __init__(self, kB, alpha, beta):
        self.kB, self.a, self.b = kB, alpha, beta
        self.Tc = 8 * alpha / (27 * beta * kB)
        self.rho_c = 1 / (3 * beta)
        self.rho_top = (1 - 1e-15) / beta  # just below close packing, where p -> +inf

    def p(self, rho, T):
        return rho * self.kB * T / (1 - self.b * rho) - self.a * rho**2

    def mu(self, rho, T):
        f = -self.kB * T * np.log(T * (1 / rho - self.b)) - self.a * rho
        return f + self.p(rho, T) / rho

    def dp(self, rho, T):
        return self.kB * T / (1 - self.b * rho) ** 2 - 2 * self.a * rho

    def spinodal(self, T):
        lo = brentq(self.dp, 1e-300, self.rho_c, args=(T,), **TIGHT)
        hi = brentq(self.dp, self.rho_c, self.rho_top, args=(T,), **TIGHT)
        return lo, hi

    def binodal(self, T):
        """Maxwell: the pressure at which the vapor and liquid roots of p(rho) = p have equal mu."""
        lo, hi = self.spinodal(T)
        p_top, p_bottom = self.p(lo, T), max(self.p(hi, T), 0.0)

        def roots(p):
            rv = brentq(lambda r: self.p(r, T) - p, 0.0, lo, **TIGHT)
            rl = brentq(lambda r: self.p(r, T) - p, hi, self.rho_top, **TIGHT)
            return rv, rl

        def dmu(p):
            rv, rl = roots(p)
            return self.mu(rv, T) - self.mu(rl, T)

        # At p_bottom the vapor's mu is below the liquid's; at p_top above (its root meets lo).
        p = brentq(dmu, p_bottom * (1 + 1e-12) + 1e-300, p_top * (1 - 1e-12), **TIGHT)
        rv, rl = roots(p)
        return rv, rl, p


def check(sets, T_min, points, ax):
    py = vdwsph.phase_diagram(sets, T_min, points)
    cli_bin, cli_spi = cli_phase_diagram(sets, T_min, points)
    for name, cli in (("binodal", cli_bin), ("spinodal", cli_spi)):
        for col in cli.dtype.names:
            np.testing.assert_array_equal(py[name][col], cli[col], err_msg=f"{name} {col}")

    fluid = VanDerWaals(py["kB"], py["alpha"], py["beta"])
    b, s = py["binodal"], py["spinodal"]
    assert b["T"][-1] == fluid.Tc or abs(b["T"][-1] / fluid.Tc - 1) < 4 * EPS
    worst_b = worst_s = 0.0
    for k, T in enumerate(b["T"][:-1]):  # the last row is the critical point itself
        gap = 1 - T / fluid.Tc
        rv, rl, p = fluid.binodal(T)
        tol_b = 100 * EPS * max(1.0, gap**-1.5) * max(1.0, fluid.a / (fluid.b * fluid.kB * T))
        pairs = ((rv, b["rho_vapor"][k]), (rl, b["rho_liquid"][k]), (p, b["p_coex"][k]))
        for mine, theirs in pairs:
            err = abs(mine / theirs - 1)
            worst_b = max(worst_b, err / tol_b)
            assert err <= tol_b, (T, mine, theirs, err, tol_b)
        lo, hi = fluid.spinodal(T)
        tol_s = 100 * EPS * max(1.0, gap**-0.5)
        for mine, theirs in ((lo, s["rho_low"][k]), (hi, s["rho_high"][k])):
            err = abs(mine / theirs - 1)
            worst_s = max(worst_s, err / tol_s)
            assert err <= tol_s, (T, mine, theirs, err, tol_s)
    cp = py["critical_point"]
    np.testing.assert_allclose([cp["T"], cp["rho_liquid"]], [fluid.Tc, fluid.rho_c], rtol=4 * EPS)

    label = ", ".join(sets) or "default fluid"
    (line,) = ax.plot(b["rho_vapor"], b["T"], label=f"binodal ({label})")
    ax.plot(b["rho_liquid"], b["T"], color=line.get_color())
    ax.plot(s["rho_low"], s["T"], "--", color=line.get_color(), label="spinodal")
    ax.plot(s["rho_high"], s["T"], "--", color=line.get_color())
    ax.plot([cp["rho_liquid"]], [cp["T"]], "o", color=line.get_color())
    print(f"{label}: {points} points from T = {b['T'][0]:g} to T_c = {cp['T']:.6g}: "
          f"identical to the command line; SciPy's Maxwell construction within "
          f"{worst_b:.2g} of its bound, spinodal within {worst_s:.2g}")


def main():
    fig, ax = plt.subplots(figsize=(6, 4.5), dpi=100)
    check([], None, 60, ax)
    check(["fluid.alpha=3", "fluid.beta=0.4"], 0.3, 40, ax)
    ax.set_xlabel(r"$\rho$")
    ax.set_ylabel("T")
    ax.legend(fontsize=7)
    with tempfile.TemporaryDirectory() as tmp:
        png = os.path.join(tmp, "phase_diagram.png")
        fig.savefig(png)
        assert os.path.getsize(png) > 0


if __name__ == "__main__":
    main()
    sys.exit(0)
