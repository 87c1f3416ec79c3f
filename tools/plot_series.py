#!/usr/bin/python3
"""The torus run against time, from its diagnostics.csv and summary.json: the chamber volumes
(relative change, outer / inner / between), the kinetic energy, and the bump amplitude with
the measured period.

usage: tools/plot_series.py RUN_DIR [OUT.png]   (default RUN_DIR/series.png)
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
    run = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(run, "series.png")
    d = np.genfromtxt(os.path.join(run, "diagnostics.csv"), delimiter=",", names=True)
    with open(os.path.join(run, "summary.json")) as f:
        s = json.load(f)
    full = ~np.isnan(d["vol_outer"])
    t = d["t"]
    fig, ax = plt.subplots(3, 1, figsize=(7, 9), sharex=True)
    between = d["vol_outer"] - d["vol_inner"]
    for name, v in [("outer", d["vol_outer"]), ("inner", d["vol_inner"]), ("between", between)]:
        ax[0].plot(t[full], 100 * (v[full] / v[full][0] - 1), label=name)
    ax[0].set_ylabel("volume change (%)")
    ax[0].legend(title="paper: -0.5 / -0.5 / -1 % at the end")
    ax[1].semilogy(t[1:], d["kinetic_energy"][1:])
    ax[1].set_ylabel("kinetic energy")
    ax[2].plot(t, d["bump"])
    period = s.get("period")
    ax[2].set_ylabel("bump amplitude (cos %s phi)" % "3")
    ax[2].set_title("measured period %s (paper: about 0.0625)" %
                    ("%.4f" % period if period else "none"), fontsize=10)
    ax[2].set_xlabel("t (box units; 0.0625 = 1 s physical)")
    fig.suptitle("%s, %d^3, %d steps" % (s["scene"], s["grid"], s["steps_completed"]))
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    print(out)


if __name__ == "__main__":
    main()
