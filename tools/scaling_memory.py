#!/usr/bin/python3
"""Memory per rank against the rank count (docs/scaling.md): the torus at 128^3 (3 steps) and
256^3 (2 steps) on 1 process and on P = 1..4 ranks (1 thread each), the largest rank's peak RSS
beside the ideal: MPI's own footprint (a 16^3 run under mpirun) + what one process holds
beyond its own footprint (a 16^3 run alone), times the share of a rank's planes with their 3
ghost planes, + the z-line pipeline's 27 plane buffers.

usage: tools/scaling_memory.py [OUT_DIR] [--plot]   (default docs/scaling: memory.json, memory.png;
       --plot: the chart from OUT_DIR/memory.json again, without the runs)
Runs build/fiberflow; OpenMPI as root needs OMPI_ALLOW_RUN_AS_ROOT(_CONFIRM)=1 (set here).
"""
import json, os, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FF = os.path.join(ROOT, "build", "fiberflow")
SCENE = os.path.join(ROOT, "scenes", "torus.toml")
os.environ.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def run(n, steps, ranks, tmp):
    out = os.path.join(tmp, f"n{n}_p{ranks}")
    cmd = [FF, "run", SCENE, "--set", f"grid={n}", "--steps", str(steps), "--threads", "1",
           "--quiet", "--out", out]
    if ranks:
        cmd = ["mpirun", "--oversubscribe", "-np", str(ranks)] + cmd
    subprocess.run(cmd, check=True)
    return json.load(open(os.path.join(out, "summary.json")))


def plane_bytes(n):
    sy = (n + 7) // 8 * 8
    while sy & (sy - 1) == 0 or sy * 8 % 4096 == 0:
        sy += 8
    sz = sy * n
    while sz & (sz - 1) == 0 or sz * 8 % 4096 == 0:
        sz += 8
    return sz * 8


def main(out_dir, plot_only=False):
    if plot_only:
        return plot(json.load(open(os.path.join(out_dir, "memory.json")))["runs"], out_dir)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        base1 = run(16, 1, 0, tmp)["peak_rss_mb"]
        base_mpi = max(run(16, 1, 2, tmp)["peak_rss_mb_per_rank"])
        for n, steps in ((128, 3), (256, 2)):
            one = run(n, steps, 0, tmp)
            for P in (1, 2, 3, 4):
                s = run(n, steps, P, tmp)
                assert s["state_checksum"] == one["state_checksum"], (n, P)
                planes = -(-n // P) + 3 if P > 1 else n
                ideal = base_mpi + (one["peak_rss_mb"] - base1) * planes / n + (
                    27 * plane_bytes(n) / 2**20 if P > 1 else 0)
                rows.append({"grid": n, "ranks": P, "one_process_mb": one["peak_rss_mb"],
                             "largest_rank_mb": s["peak_rss_mb"],
                             "per_rank_mb": s["peak_rss_mb_per_rank"],
                             "lattice_bytes_per_rank": s["lattice_bytes_per_rank"],
                             "ideal_mb": ideal, "ratio": s["peak_rss_mb"] / one["peak_rss_mb"]})
    res = {"one_process_footprint_mb": base1, "mpi_footprint_mb": base_mpi, "runs": rows}
    os.makedirs(out_dir, exist_ok=True)
    json.dump(res, open(os.path.join(out_dir, "memory.json"), "w"), indent=1)
    print("| grid | ranks | one process MB | largest rank MB | / one process | ideal MB |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['grid']}^3 | {r['ranks']} | {r['one_process_mb']:.0f} | "
              f"{r['largest_rank_mb']:.0f} | {r['ratio']:.2f} | {r['ideal_mb']:.0f} |")
    plot(rows, out_dir)


def plot(rows, out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    for ax, n in zip(axes, (128, 256)):
        rs = [r for r in rows if r["grid"] == n]
        P = [r["ranks"] for r in rs]
        ax.plot(P, [r["largest_rank_mb"] for r in rs], "o-", label="largest rank (measured)")
        ax.plot(P, [r["ideal_mb"] for r in rs], "s--", label="ideal: 1/P + ghosts + MPI")
        ax.plot(P, [rs[0]["one_process_mb"] / p for p in P], ":", label="one process / P")
        ax.axhline(rs[0]["one_process_mb"], color="gray", lw=0.8, label="one process")
        ax.set_xticks(P), ax.set_xlabel("ranks P"), ax.set_ylabel("peak RSS per rank (MB)")
        ax.set_title(f"torus {n}^3"), ax.set_ylim(0, None)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "memory.png"), dpi=120)


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--plot"]
    main(args[0] if args else os.path.join(ROOT, "docs", "scaling"), "--plot" in sys.argv)
