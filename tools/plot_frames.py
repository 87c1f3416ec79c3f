#!/usr/bin/python3
"""The paper's Figs. 2 and 3 from a run's frames (fiberflow run --planes K):
velocity vectors (16 x 16 per plane) and pressure contours (on the even nodes, as the pressure
of the wide-stencil D.G has a constant per even/odd sub-lattice) in the three coordinate planes
through the centre, one row per frame, with the fiber points near each plane.

usage: tools/plot_frames.py RUN_DIR [OUT_DIR]   (writes fig2_velocity.png, fig3_pressure.png)
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PLANES = [("z = 1/2", 0, 1, 2), ("y = 1/2", 0, 2, 1), ("x = 1/2", 1, 2, 0)]  # (title, b, a, normal)


def load(run):
    fdir = os.path.join(run, "frames")
    with open(os.path.join(fdir, "index.json")) as f:
        index = json.load(f)
    frames = [fr for fr in index["frames"] if fr["step"] > 0]
    return fdir, index, frames


def near_plane(xyz, normal, h):
    return np.abs(xyz[normal] - 0.5) < h / 2


def draw(run, out, kind):
    fdir, index, frames = load(run)
    n = index["grid"]
    h = 1.0 / n
    stride = max(1, n // 16)
    fig, axes = plt.subplots(len(frames), 3, figsize=(7.5, 2.5 * len(frames)), squeeze=False)
    c = np.arange(n) * h
    for row, fr in enumerate(frames):
        planes = np.load(os.path.join(fdir, fr["planes"]))
        xyz = np.load(os.path.join(fdir, fr["fibers"]))
        for col, (title, b, a, normal) in enumerate(PLANES):
            ax = axes[row][col]
            comp_b, comp_a = planes[col][b], planes[col][a]
            if kind == "velocity":
                s = slice(0, n, stride)
                B, A = np.meshgrid(c[s], c[s])
                ax.quiver(B, A, comp_b[s, s], comp_a[s, s], scale=8, width=0.004)
            else:
                # The wide-stencil pressure carries a constant per sub-lattice of even and odd
                # nodes (the checkerboard null space of D.G): contour the even nodes alone.
                p = planes[col][3][::2, ::2]
                ax.contour(c[::2], c[::2], p - np.median(p), levels=24, linewidths=0.5,
                           cmap="viridis")
            m = near_plane(xyz, normal, h)
            if kind == "velocity":
                ax.plot(xyz[b][m], xyz[a][m], ",", color="tab:red")
            ax.set_xlim(0, 1), ax.set_ylim(0, 1), ax.set_aspect("equal")
            ax.set_xticks([]), ax.set_yticks([])
            if row == 0:
                ax.set_title(title, fontsize=9)
            if col == 0:
                ax.set_ylabel("frame %d\nstep %d" % (row + 1, fr["step"]), fontsize=8)
    fig.tight_layout()
    name = "fig2_velocity.png" if kind == "velocity" else "fig3_pressure.png"
    fig.savefig(os.path.join(out, name), dpi=90)
    plt.close(fig)
    return os.path.join(out, name)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    run = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else run
    os.makedirs(out, exist_ok=True)
    for kind in ("velocity", "pressure"):
        print(draw(run, out, kind))


if __name__ == "__main__":
    main()
