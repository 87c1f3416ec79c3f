#!/usr/bin/python3
"""The paper's Figs. 4 and 5 from `fiberflow converge` output: the velocity in the three
coordinate planes through the centre on grid N and on grid 2N (injected: every other node),
and their difference, 16 x 16 vectors per plane, for each successive pair of grids.

usage: tools/plot_converge.py CONVERGE_DIR   (writes fig4_32_64.png, fig5_64_128.png, ...)
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PLANES = [("z = 1/2", 0, 1), ("y = 1/2", 0, 2), ("x = 1/2", 1, 2)]  # (title, b, a)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    with open(os.path.join(d, "convergence.json")) as f:
        conv = json.load(f)
    grids = conv["grids"]
    for fig_no, (n, m) in enumerate(zip(grids, grids[1:]), start=4):
        coarse = np.load(os.path.join(d, "planes_%d.npy" % n))
        fine = np.load(os.path.join(d, "planes_%d.npy" % m))[:, :, ::2, ::2]  # injection
        fig, axes = plt.subplots(3, 3, figsize=(8, 8))
        s = slice(0, n, max(1, n // 16))
        c = np.arange(n)[s] / n
        B, A = np.meshgrid(c, c)
        for row, (title, b, a) in enumerate(PLANES):
            fields = [coarse[row], fine[row], coarse[row] - fine[row]]
            labels = ["%d^3" % n, "%d^3 (every other node)" % m, "difference"]
            for col, (f, lab) in enumerate(zip(fields, labels)):
                ax = axes[row][col]
                ax.quiver(B, A, f[b][s, s], f[a][s, s], scale=8, width=0.005)
                ax.set_xlim(0, 1), ax.set_ylim(0, 1), ax.set_aspect("equal")
                ax.set_xticks([]), ax.set_yticks([])
                if row == 0:
                    ax.set_title(lab, fontsize=9)
                if col == 0:
                    ax.set_ylabel(title, fontsize=9)
        fig.suptitle("velocity at t = %.6g: %d^3 against %d^3" % (conv["time"], n, m))
        fig.tight_layout()
        out = os.path.join(d, "fig%d_%d_%d.png" % (fig_no, n, m))
        fig.savefig(out, dpi=90)
        plt.close(fig)
        print(out)


if __name__ == "__main__":
    main()
