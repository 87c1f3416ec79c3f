#!/usr/bin/python3
"""Stacked bar chart of a `fiberflow bench-step` JSON: the phases of a step (ms) for each grid,
thread count and precision, with the FFTW 3D r2c + c2r of the same lattice and threads marked.

usage: tools/plot_bench_step.py BENCH.json [OUT.png]   (default OUT: BENCH.png beside it)
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ORDER = ["fiber_forces", "spreading", "adi_x", "adi_y", "adi_z", "poisson_fft",
         "poisson_zsolve", "projection", "interpolation", "fiber_update"]


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    src = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else src.rsplit(".", 1)[0] + ".png"
    data = json.load(open(src))
    rows = data["results"] if isinstance(data, dict) else data
    grids = sorted({r["grid"] for r in rows})
    fig, axes = plt.subplots(1, len(grids), figsize=(4.2 * len(grids), 4.8), squeeze=False)
    colors = plt.get_cmap("tab10").colors
    for ax, n in zip(axes[0], grids):
        sel = [r for r in rows if r["grid"] == n]
        labels = ["%d thr\n%s" % (r["threads"], r["precision"]) for r in sel]
        bottom = [0.0] * len(sel)
        for i, ph in enumerate(ORDER):
            v = [1e3 * r["phases"].get(ph, 0.0) for r in sel]
            ax.bar(labels, v, bottom=bottom, color=colors[i % 10], label=ph)
            bottom = [b + x for b, x in zip(bottom, v)]
        for j, r in enumerate(sel):
            f = 1e3 * r["fft3d_seconds"]
            ax.plot([j - 0.4, j + 0.4], [f, f], "k--", lw=1.2,
                    label="FFTW 3D r2c+c2r" if j == 0 else None)
            ax.text(j, bottom[j], "%.1f ms\n%.1fx FFT" % (1e3 * r["seconds_per_step"],
                                                          r["step_over_fft3d"]),
                    ha="center", va="bottom", fontsize=8)
        ax.set_title("torus step, %d^3" % n)
        ax.set_ylabel("ms per step (phase medians)")
        ax.set_ylim(0, max(bottom) * 1.25)
    h, lab = axes[0][0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=6, fontsize=8)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    main()
