#!/usr/bin/env python3
"""Checks a two-level resolution.json (vdwsph study resolution) for the verification tests.

Usage: check_resolution.py RESOLUTION_JSON LABEL KEY:MARGIN [KEY:MARGIN ...] [target:KEY ...]

Fails unless both levels reached equilibrium with a theory drop, and unless |KEY| falls from the
coarse level to the fine one by more than MARGIN (a fraction: 0.01 is one point) for every KEY.
The caller derives each MARGIN from the realization scatter it measured.
The issue's targets (rho_l 0.3 %, rho_v 5 % by both estimators, sigma 10 % by both routes) are
printed as MET or UNMET at the fine level. Those named as target:KEY must be met: the caller
names the ones its reduced sizes reach (measured), and the others are printed without failing.
"""
import json
import sys

TARGETS = (("dev_rho_l", 0.003), ("dev_rho_v", 0.05), ("dev_rho_v_count", 0.05),
           ("dev_sigma_transmitted", 0.10), ("dev_sigma_virial", 0.10))


def main(path, label, falls, required):
    rows = json.load(open(path))["levels"]
    if len(rows) != 2:
        sys.exit(f"{label}: {len(rows)} levels analyzed in {path}, expected 2")
    coarse, fine = rows
    bad = [f"N = {r['N']}: equilibrium {r['equilibrium']}, theory drop {r['theory_drop']}"
           for r in rows if not (r["equilibrium"] and r["theory_drop"])]
    if bad:
        sys.exit(f"{label}: " + "; ".join(bad))
    print(f"{label}: N = {coarse['N']} -> {fine['N']}")
    for k, margin in falls:
        a, b = abs(coarse[k]), abs(fine[k])
        ok = a - b > margin
        print(("PASS  " if ok else "FAIL  ") +
              f"|{k}| falls from {100 * a:.2f} % to {100 * b:.2f} % (must fall by more than "
              f"{100 * margin:g} points)")
        if not ok:
            bad.append(k)
    for k, target in TARGETS:
        met = abs(fine[k]) < target
        print(("MET   " if met else "UNMET ") +
              f"{k} = {100 * fine[k]:+.2f} % (target {100 * target:g} %" +
              (", required)" if k in required else ")"))
        if k in required and not met:
            bad.append(f"{k} misses its target")
    print(f"INFO  dev_sigma (EOS pressure) = {100 * coarse['dev_sigma']:+.2f} -> "
          f"{100 * fine['dev_sigma']:+.2f} %")
    if bad:
        sys.exit(f"{label}: " + "; ".join(bad))


if __name__ == "__main__":
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    pairs = [a.split(":") for a in sys.argv[3:]]
    required = {k for t, k in pairs if t == "target"}
    unknown = required - {k for k, _ in TARGETS}
    if unknown:
        sys.exit(f"no target for {sorted(unknown)}")
    falls = [(k, float(m)) for k, m in pairs if k != "target"]
    main(sys.argv[1], sys.argv[2], falls, required)
