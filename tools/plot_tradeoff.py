#!/usr/bin/python3
"""Error against cost from `fiberflow tradeoff`: DIR/tradeoff.json -> DIR/tradeoff.png, and the
chambers' volume loss against cost -> DIR/tradeoff_volume.png (a torus scene).
Log axes; marker by kernel (or the method: divergence-free, implicit, both) and dt scaling, colour by
precision, size by grid; the Pareto front (no run both cheaper and more accurate) joined by a line.

usage: tools/plot_tradeoff.py DIR
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    with open(os.path.join(d, "tradeoff.json")) as f:
        runs = json.load(f)
    ok = [r for r in runs if r["status"] == "ok" and r["error_L2"] is not None]
    fig, ax = plt.subplots(figsize=(8, 6))
    markers = {("cosine", "h^2"): "o", ("peskin4", "h^2"): "s", ("cosine", "h"): "^",
               ("peskin4", "h"): "D", ("divfree", "h^2"): "*", ("divfree", "h"): "P",
               ("implicit", "h^2"): "v", ("divfree+implicit", "h^2"): "X"}
    colours = {"double": "tab:blue", "float": "tab:orange"}
    seen = set()
    for r in ok:
        key = (kind(r), r["dt_scaling"], r["precision"])
        label = "%s, dt ~ %s, %s" % key if key not in seen else None
        seen.add(key)
        face = colours[r["precision"]] if r["beta_over_dt"] == 1 else "none"
        ax.scatter(r["seconds"], r["error_L2"], marker=markers[(kind(r), r["dt_scaling"])],
                   s=12 + r["grid"] / 2, facecolors=face, edgecolors=colours[r["precision"]],
                   label=label)
        ax.annotate(str(r["grid"]), (r["seconds"], r["error_L2"]), fontsize=6,
                    xytext=(3, 3), textcoords="offset points")
    front = sorted((r for r in ok if r.get("pareto")), key=lambda r: r["seconds"])
    ax.plot([r["seconds"] for r in front], [r["error_L2"] for r in front], "k--", lw=1,
            label="Pareto front")
    bad = [r for r in runs if r["status"] != "ok"]
    ax.set_xscale("log"), ax.set_yscale("log")
    ax.set_xlabel("wall seconds to the comparison time")
    ax.set_ylabel("relative L2 error of the velocity against the reference")
    title = "speed against accuracy: %d runs" % len(runs)
    if bad:
        title += " (%d unstable or failed, not drawn)" % len(bad)
    ax.set_title(title + "\nhollow: beta larger than dt; label: grid", fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "tradeoff.png"), dpi=100)
    volume_chart(runs, d)


def kind(r):
    """The kernel, or the method: divfree (the divergence-free pair), implicit (the implicit
    coupling with the paper's interaction), divfree+implicit (both)."""
    i = r.get("interaction", "paper")
    if r.get("coupling", "paper") == "implicit":
        return "divfree+implicit" if i == "divfree" else "implicit"
    return "divfree" if i == "divfree" else r["kernel"]


def volume_chart(runs, d):
    ok = [r for r in runs if r["status"] == "ok" and r.get("volume_loss") is not None]
    if not ok:
        return
    fig, ax = plt.subplots(figsize=(8, 6))
    colours = {"paper": "tab:red", "divfree": "tab:green", "paper+implicit": "tab:orange",
               "divfree+implicit": "tab:purple"}
    seen = set()
    for r in ok:
        i = r.get("interaction", "paper")
        if r.get("coupling", "paper") == "implicit":
            i += "+implicit"
        key = (i, r["precision"])
        label = "%s, %s" % key if key not in seen else None
        seen.add(key)
        ax.scatter(r["seconds"], max(r["volume_loss"], 1e-9), s=12 + r["grid"] / 2,
                   marker="o" if r["precision"] == "double" else "^",
                   facecolors=colours.get(i, "k") if r["beta_over_dt"] == 1 else "none",
                   edgecolors=colours.get(i, "k"), label=label)
        ax.annotate(str(r["grid"]), (r["seconds"], max(r["volume_loss"], 1e-9)), fontsize=6,
                    xytext=(3, 3), textcoords="offset points")
    ax.set_xscale("log"), ax.set_yscale("log")
    ax.set_xlabel("wall seconds to the comparison time")
    ax.set_ylabel("largest relative volume change of a chamber")
    ax.set_title("volume loss against cost: %d runs; label: grid" % len(ok), fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "tradeoff_volume.png"), dpi=100)


if __name__ == "__main__":
    main()
