#!/usr/bin/python3
"""The paper's Fig. 1: the outer and inner layers of the torus in two perpendicular views
(from above, the x-y plane, and from the side, the x-z plane), from a run's first frame.

usage: tools/plot_fibers.py RUN_DIR [OUT.png]   (default RUN_DIR/fig1_fibers.png)
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def layers(fdir, index, frame):
    xyz = np.load(os.path.join(fdir, frame["fibers"]))
    start = 0
    for g in index["groups"]:
        nf, np_ = g["fibers"], g["points_per_fiber"]
        block = xyz[:, start:start + nf * np_].reshape(3, np_, nf)
        start += nf * np_
        yield block  # [axis][point k][fiber l]


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    run = sys.argv[1]
    fdir = os.path.join(run, "frames")
    with open(os.path.join(fdir, "index.json")) as f:
        index = json.load(f)
    out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(run, "fig1_fibers.png")
    frame = index["frames"][0]
    fig, axes = plt.subplots(2, 2, figsize=(8, 8))
    names = ["outer layer", "inner layer"]
    for row, block in enumerate(layers(fdir, index, frame)):
        nf = block.shape[2]
        for col, (a, b, view) in enumerate([(0, 1, "from above (x-y)"), (0, 2, "from the side (x-z)")]):
            ax = axes[row][col]
            # Near half of each view solid, far half dashed (the paper's hidden lines).
            depth = 2 if col == 0 else 1
            for l in range(0, nf, max(1, nf // 27)):
                x, y, d = block[a, :, l], block[b, :, l], block[depth, :, l]
                near = np.where(d >= 0.5, y, np.nan)
                far = np.where(d < 0.5, y, np.nan)
                ax.plot(x, near, "-", color="k", lw=0.5)
                ax.plot(x, far, "--", color="0.6", lw=0.4)
            ax.plot([0, 1, 1, 0, 0], [0, 0, 1, 1, 0], color="k", lw=1)
            ax.set_xlim(-0.02, 1.02), ax.set_ylim(-0.02, 1.02), ax.set_aspect("equal")
            ax.set_xticks([]), ax.set_yticks([])
            ax.set_title("%s, %s (%d fibers)" % (names[row], view, nf), fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    print(out)


if __name__ == "__main__":
    main()
