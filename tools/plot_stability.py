#!/usr/bin/python3
"""The stability map from `fiberflow stability`: DIR/stability.json and stability_fit.json ->
DIR/stability.png. One panel per beta/dt of the paper's coupling and one for the implicit
coupling: stable (dot) and unstable (cross; blue: a CFL number above 1 in the first step, the
advective limit) runs in the (stiffness,
dt) plane, with the explicit boundary k dt^2 / h = C (fitted to the beta = 0 runs) and the
fitted power law.

usage: tools/plot_stability.py DIR
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    with open(os.path.join(d, "stability.json")) as f:
        runs = json.load(f)
    with open(os.path.join(d, "stability_fit.json")) as f:
        fit = json.load(f)
    betas = sorted({r["beta_over_dt"] for r in runs if r.get("coupling", "paper") == "paper"})
    if any(r.get("coupling", "paper") == "implicit" for r in runs):
        betas.append("implicit")
    fig, axes = plt.subplots(1, len(betas), figsize=(4 * len(betas), 4), sharey=True,
                             squeeze=False)
    ks = np.array(sorted({r["stiffness"] for r in runs}))
    b = fit["explicit_boundary"]
    for ax, beta in zip(axes[0], betas):
        if beta == "implicit":
            sel = [r for r in runs if r.get("coupling") == "implicit"]
        else:
            sel = [r for r in runs if r.get("coupling", "paper") == "paper" and r["beta_over_dt"] == beta]
        def kind(r):  # a CFL number above 1 in the first step: the advective limit, no growth
            if r["status"] == "ok":
                return "ok"
            first = "CFL number" in r.get("reason", "") and r.get("failed_step") == 1
            return "CFL > 1 at step 1" if first else "unstable"
        for status, m, c in [("ok", "o", "tab:green"), ("unstable", "x", "tab:red"),
                             ("CFL > 1 at step 1", "x", "tab:blue")]:
            pts = [(r["stiffness"], r["dt"]) for r in sel if kind(r) == status]
            if pts:
                ax.scatter(*zip(*pts), marker=m, color=c, label=status)
        if "C" in b:
            ax.plot(ks, np.sqrt(b["C"] * b["h"] / ks), "k--", lw=1,
                    label="k dt^2 / h = %.3g (theory's form)" % b["C"])
            ax.plot(ks, np.exp(b["intercept"]) * ks ** b["exponent"], "b:", lw=1,
                    label="fit: dt ~ k^%.2f" % b["exponent"])
        ax.axhline(fit["paper_dt"], color="0.5", lw=0.5)
        ax.axvline(fit["calibrated_stiffness"], color="0.5", lw=0.5)
        ax.set_xscale("log"), ax.set_yscale("log")
        ax.set_xlabel("stiffness k")
        if beta == "implicit":
            name = "implicit coupling (beta = 1)"
        else:
            name = "explicit (beta = 0)" if beta == 0 else "beta = %g dt%s" % (beta, " (paper)" if beta == 1 else "")
        ax.set_title(name, fontsize=10)
        ax.legend(fontsize=7)
    axes[0][0].set_ylabel("dt (grey: the paper's dt; the calibrated k)")
    fig.suptitle("stability at %d^3" % fit["grid"], fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "stability.png"), dpi=100)


if __name__ == "__main__":
    main()
