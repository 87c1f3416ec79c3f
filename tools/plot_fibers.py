#!/usr/bin/python3
"""A run's fibers in two perpendicular views (from above, the x-y plane, and from the side, the
x-z plane), at its first frame and its last: for the torus the paper's Fig. 1 (its outer and
inner layers), for any other scene every fiber, a colour per group. It reads the NumPy frames
(--planes: frames/index.json and fibers_STEP.npy) or else the ParaView frames (--frames:
fibers_STEP.vtp, or an MPI run's fibers_STEP_pR.vtp pieces), whose appended raw data it reads
itself. The box [0, 1]^2 is drawn; a fiber across its seams keeps its unwrapped points.

usage: tools/plot_fibers.py RUN_DIR [OUT.png]   (default RUN_DIR/fig1_fibers.png)
"""
import glob
import json
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def npy_frames(fdir):
    """[(step, [fibers as (3, np) arrays], [group of each])] from the NumPy frames."""
    with open(os.path.join(fdir, "index.json")) as f:
        index = json.load(f)
    out = []
    for fr in index["frames"]:
        xyz = np.load(os.path.join(fdir, fr["fibers"]))
        fibers, groups, start = [], [], 0
        for g, grp in enumerate(index["groups"]):
            nf, np_ = grp["fibers"], grp["points_per_fiber"]
            block = xyz[:, start:start + nf * np_].reshape(3, np_, nf)
            start += nf * np_
            ring = grp.get("closed", True)  # a closed fiber drawn back to its first point
            fibers += [np.hstack([block[:, :, l], block[:, :1, l]]) if ring else block[:, :, l]
                       for l in range(nf)]
            groups += [g] * nf
        out.append((fr["step"], fibers, groups))
    return out


def vtp_lines(path):
    """The polylines of a .vtp file fiberflow wrote (appended raw data, UInt64 counts)."""
    b = open(path, "rb").read()
    head = b[:b.index(b"<AppendedData")].decode()
    data = b.index(b"_", b.index(b"<AppendedData")) + 1

    def array(name, dtype):
        m = re.search(r'<DataArray[^>]*Name="%s"[^>]*offset="(\d+)"' % name, head) if name else \
            re.search(r'<Points>\s*<DataArray[^>]*offset="(\d+)"', head)
        off = data + int(m.group(1))
        n = int(np.frombuffer(b[off:off + 8], dtype=np.uint64)[0])
        return np.frombuffer(b[off + 8:off + 8 + n], dtype=dtype)

    ftype = np.float64 if 'type="Float64"' in head else np.float32
    pts = array(None, ftype).reshape(-1, 3)
    conn, offs = array("connectivity", np.int64), array("offsets", np.int64)
    lines, start = [], 0
    for end in offs:
        lines.append(pts[conn[start:end]].T)  # (3, points), a closed fiber's first point again
        start = end
    return lines


def vtp_frames(fdir):
    steps = {}
    for p in glob.glob(os.path.join(fdir, "fibers_*.vtp")):
        m = re.match(r"fibers_(\d+)(_p\d+)?\.vtp$", os.path.basename(p))
        if m:
            steps.setdefault(int(m.group(1)), []).append(p)
    out = []
    for step in sorted(steps):
        fibers, groups = [], []
        for i, p in enumerate(sorted(steps[step])):
            ls = vtp_lines(p)
            fibers += ls
            groups += [i] * len(ls)
        out.append((step, fibers, groups))
    return out


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    run = sys.argv[1]
    fdir = os.path.join(run, "frames")
    out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(run, "fig1_fibers.png")
    if os.path.exists(os.path.join(fdir, "index.json")):
        frames = npy_frames(fdir)
    else:
        frames = vtp_frames(fdir)
    if not frames:
        sys.exit("no frames in %s: run with --planes K or --frames K" % fdir)
    summary = {}
    if os.path.exists(os.path.join(run, "summary.json")):
        with open(os.path.join(run, "summary.json")) as f:
            summary = json.load(f)
    torus = summary.get("kind") == "torus" and len(set(frames[0][2])) == 2
    if torus:  # the paper's Fig. 1: the first frame, its outer layer (group 0), then the inner
        step, fibers, groups = frames[0]
        shown = [(step, [f for f, g in zip(fibers, groups) if g == layer], [layer] * groups.count(layer))
                 for layer in (0, 1)]
    else:
        shown = [frames[0], frames[-1]] if len(frames) > 1 else [frames[0]]
    fig, axes = plt.subplots(len(shown), 2, figsize=(8, 4 * len(shown)), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for row, (step, fibers, groups) in enumerate(shown):
        views = [(0, 1, 2, "from above (x-y)"), (0, 2, 1, "from the side (x-z)")]
        for col, (a, b, depth, view) in enumerate(views):
            ax = axes[row][col]
            every = max(1, len(fibers) // 60)  # a torus layer's hundreds of fibers: a sample
            for f, g in list(zip(fibers, groups))[::every]:
                near = np.where(f[depth] >= 0.5, f[b], np.nan)
                far = np.where(f[depth] < 0.5, f[b], np.nan)
                c = "k" if torus else colours[g % len(colours)]
                ax.plot(f[a], near, "-", color=c, lw=0.6)
                ax.plot(f[a], far, "--", color=c, lw=0.4, alpha=0.5)
            ax.plot([0, 1, 1, 0, 0], [0, 0, 1, 1, 0], color="0.5", lw=1)
            ax.set_aspect("equal")
            ax.set_xticks([]), ax.set_yticks([])
            what = ["outer layer", "inner layer"][row] if torus else "%d fibers" % len(fibers)
            ax.set_title("step %d: %s, %s" % (step, what, view), fontsize=9)
    fig.suptitle(summary.get("scene", os.path.basename(os.path.abspath(run))))
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    print(out)


if __name__ == "__main__":
    main()
