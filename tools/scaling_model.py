#!/usr/bin/env python3
"""The z-slab step's time on P ranks (docs/scaling.md): compute per plane measured here (a
one-process bench-step at 1 thread), the bytes and messages of each exchange as the code counts
them (bench-step under mpirun), a network of latency ALPHA and bandwidth BETA.

  T(P) = sum_dist T1_phase / P            the phases split by planes (or by rows, same cut)
       + T_fib / P                        predictor, Newton, X update: each rank its own fibers;
                                          the sort: each plane owner its markers
       + kappa T1_z (C + P - 1) / (C P)   the z-line pipeline: C = 4P row chunks, a chain of P
       + sum_kind (msgs ALPHA + bytes / BETA)
On this 2-core machine P ranks share 2 cores: the compute terms are multiplied by max(1, P/2).

Memory per rank (bytes): the 11 lattice arrays of the step (u, u^n, the last good u: 3 each; D.u
and p) over its planes and 3 ghost planes, the z-line pipeline's 27 plane buffers, its share of
the fiber points (about 330 bytes each: owned and held as markers), MPI's own footprint.

usage: tools/scaling_model.py docs/scaling   (reads serial_*.json, np*_*.json; prints markdown)
"""
import glob, json, sys

ALPHA_HERE, BETA_HERE = 2e-6, 3.2e9   # shared memory, measured by a ping-pong (MPI_Sendrecv)
KAPPA = 1.26                          # per-plane z kernels vs the line kernel (BM_ZsweepPlanes/BM_Adi)
DIST = ["adi_x", "adi_y", "interpolation", "poisson_fft", "poisson_zsolve", "projection", "spreading"]
REP = ["fiber_forces", "fiber_update"]
MPI_BYTES = 20e6       # one rank's resident size before the lattice (a 16^3 run under mpirun)
POINT_BYTES = 330      # per fiber point a rank owns or holds (owned groups, markers, buffers)

def rows(d, pat):
    out = []
    for f in sorted(glob.glob(f"{d}/{pat}")):
        out += json.load(open(f))["results"]
    return out

def med(v):
    v = sorted(v); return v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v)//2 - 1] + v[len(v)//2])

def one_process(d, n):
    r = [x for x in rows(d, "serial_*.json") if x["grid"] == n and x["threads"] == 1]
    ph = {k: med([x["phases"][k] for x in r]) for k in r[0]["phases"]}
    return ph, med([x["seconds_per_step"] for x in r])

def comm_here(n, P):
    """Bytes and messages per rank per step, as the code counts them (solver/dist/slabs.cpp)."""
    e, sy = 8, (n + 7) // 8 * 8 + (8 if n % 128 == 0 else 0)
    plane = sy * n * e
    nxc = n // 2 + 1
    spec = n * nxc * 16
    chunks = -(-n // -(-n // (4 * P)))
    return {
        "ghost_planes": (5 * plane, 2 * 5),                       # u: 1 + 2 planes, w: 1 + 1, p: 1 + 1
        "pipeline_adi_z": ((10 + 4 + 3 * (P - 1) / P) * plane, chunks * 3 * 8),
        "transpose_poisson": (2 * spec * n * (P - 1) / P**2, 2 * n / P * (P - 1)),
        "markers": (None, 4 * min(P - 1, 3) + (P - 1)),           # X, f out, U back twice; counts
    }

def predict(d, n, P, alpha, beta, cores=2, markers_bytes=None, t1=None):
    ph, _ = t1 or one_process(d, n)
    share = max(1.0, P / cores)
    dist = sum(ph[k] for k in DIST) / P * share
    rep = sum(ph[k] for k in REP) / P * share
    C = 4 * P
    z = KAPPA * ph["adi_z"] * (C + P - 1) / (C * P) * share
    comm = 0.0
    for k, (b, m) in comm_here(n, P).items():
        if b is None: b = markers_bytes or 0.0
        comm += m * alpha + b / beta
    return dist + rep + z + comm, {"distributed": dist, "fibers": rep, "zlines": z, "comm": comm}

def memory_per_rank(n, P, points):
    e, sy = 8, (n + 7) // 8 * 8 + (8 if n % 128 == 0 else 0)
    plane = sy * n * e
    planes = -(-n // P) + 3 if P > 1 else n
    return 11 * planes * plane + (27 * plane if P > 1 else 0) + POINT_BYTES * points / P + MPI_BYTES

def main(d):
    print("| grid | ranks | measured ms (median) | model ms | model / measured | split (ms) |")
    print("|---|---|---|---|---|---|")
    for n, P in [(128, 2), (128, 3), (128, 4), (256, 2)]:
        m = [x for x in rows(d, f"np{P}_*.json") if x["grid"] == n]
        if not m: continue
        meas = med([x["seconds_per_step"] for x in m])
        mb = med([x["bytes_sent_per_step"]["markers"] for x in m])
        t, parts = predict(d, n, P, ALPHA_HERE, BETA_HERE, markers_bytes=mb)
        split = ", ".join(f"{k} {1e3*v:.1f}" for k, v in parts.items())
        print(f"| {n}^3 | {P} | {1e3*meas:.1f} | {1e3*t:.1f} | {t/meas:.2f} | {split} |")
    # Beyond this machine: one core per rank, a network of 1 us and 10 GB/s; per-plane compute
    # scaled from 256^3 by n^3 (distributed) and by the fiber points, n^2 (replicated).
    ph, _ = one_process(d, 256)
    print("\n| grid | ranks | model s/step | distributed | fibers | z-lines | comm | speed-up vs 64 ranks | memory per rank |")
    print("|---|---|---|---|---|---|---|---|---|")
    for n in (512, 1024):
        s3, s2 = (n / 256) ** 3, (n / 256) ** 2
        t1 = ({k: v * (s2 if k in REP else s3) for k, v in ph.items()}, None)
        base = None
        for P in (64, 128, 256, 512, 1024, 2048, 4096):
            if P > n // 2:
                print(f"| {n}^3 | {P} | (slabs: at most {n//2} ranks of 2 planes) | | | | | | |"); continue
            points = 6.0e5 * s2                # the torus: 150k points at 128^3, as n^2
            mb = 4 * 3 * 8 * 1.1 * points / P     # X, f* out, U back twice; ~10% to two ranks
            t, p = predict(d, n, P, 1e-6, 10e9, cores=P, markers_bytes=mb, t1=t1)
            base = base or t
            mem = memory_per_rank(n, P, points)
            print(f"| {n}^3 | {P} | {t:.3f} | {p['distributed']:.3f} | {p['fibers']:.3f} | "
                  f"{p['zlines']:.3f} | {p['comm']:.3f} | {base/t:.2f} | {mem/2**20:.0f} MB |")

if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "docs/scaling")
