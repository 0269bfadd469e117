#!/usr/bin/env python3
"""The efficiency model of docs/mpi.md ("Scaling: modelled at 16-1,024 ranks").

An interior rank owns a square of a = sqrt(N/P) particles and computes a (1 + f) rows, with
f = 4 w/a + pi (w/a)^2 (the square dilated by the halo depth w, in particles); it sends 48 f N/P
bytes per exchange. Inputs are the measurements of bench_mpi_rhs on one core (t per particle and
RHS) and the halo of cases/drop_1e6.toml (W = 3 H0 + h0 plus the skin h0/4, over dx).
"""
import math

T_PARTICLE = 0.0515 / 57600  # s per particle and RHS: serial SphRhs, N = 57,600 (bench_mpi_rhs)
DX, H0_SHORT, H0_LONG = 0.78, 3.12, 6.24
SKIN = 0.25 * H0_SHORT
BANDWIDTH, LATENCY, PER_RANK = 5e9, 2e-6, 0.25e-6  # network: B/s, s per message, s per rank


def rank_model(n, p, w, exchanges):
    a = math.sqrt(n / p)
    f = 0.0 if p == 1 else 4 * w / a + math.pi * (w / a) ** 2
    compute = T_PARTICLE * n / p * (1 + f)
    sent = 48 * f * n / p
    comm = 0.0 if p == 1 else exchanges * (sent / BANDWIDTH + 3 * math.log2(p) * LATENCY
                                           + p * PER_RANK)
    return f, T_PARTICLE * n / (p * (compute + comm)), sent, comm / (compute + comm)


def main():
    deep = (3 * H0_LONG + H0_SHORT + SKIN) / DX
    phase = (max(H0_LONG, H0_SHORT) + SKIN) / DX
    print(f"halo depth in particles: deep {deep:.0f}, per-phase {phase:.0f}")
    print("| N | P | N/P | f (deep halo) | E (deep halo) | MB sent per rank per RHS "
          "| E with per-phase exchange | communication share (deep) |")
    for n in (1e5, 1e6, 1e7):
        for p in (16, 64, 256, 1024):
            f, e, sent, share = rank_model(n, p, deep, 1)
            _, e2, _, _ = rank_model(n, p, phase, 5)
            print(f"| {n:.0e} | {p} | {n / p:,.0f} | {f:.2f} | {e:.2f} | {sent / 1e6:.2f} "
                  f"| {e2:.2f} | {share:.3f} |")


if __name__ == "__main__":
    main()
