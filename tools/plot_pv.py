#!/usr/bin/python3
"""A chamber's beats from a run of a scene with [chamber] and [[sources]] (scenes/ventricle.toml):
the pressure-volume loop of each beat (chamber_pressure against chamber_volume, one curve per
beat of summary.json's "beats", each labelled with its ejection fraction), and against time the
chamber's and the load's pressures and the inflow and outflow.

usage: tools/plot_pv.py RUN_DIR [OUT.png]   (default RUN_DIR/pv_loop.png)
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from plot_series import columns  # noqa: E402  (diagnostics.csv as {name: array}, blanks NaN)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    run = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(run, "pv_loop.png")
    c = columns(os.path.join(run, "diagnostics.csv"))
    for k in ("t", "chamber_volume", "chamber_pressure"):
        if k not in c:
            sys.exit("%s/diagnostics.csv has no %s: a scene with [chamber] draws a PV loop" % (run, k))
    beats = []
    if os.path.exists(os.path.join(run, "summary.json")):
        with open(os.path.join(run, "summary.json")) as f:
            beats = json.load(f).get("beats") or []
    t, V, p = c["t"], c["chamber_volume"], c["chamber_pressure"]
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.5))
    if not beats:  # no beat completed: the whole run as one curve
        a.plot(V, p, label="t = %.3g to %.3g" % (t[0], t[-1]))
    for i, bt in enumerate(beats):
        m = (t >= bt["t_start"] - 1e-12) & (t <= bt["t_end"] + 1e-12)
        a.plot(V[m], p[m], label="beat %d: EF %.2f, SV %.3g" % (i + 1, bt["ejection_fraction"], bt["stroke_volume"]))
    a.set_xlabel("chamber volume")
    a.set_ylabel("chamber pressure (relative to the box's mean)")
    a.set_title("pressure-volume loops")
    a.legend(fontsize=8)
    b.plot(t, p, label="chamber pressure")
    if "load_pressure" in c:
        b.plot(t, c["load_pressure"], label="load pressure")
    b.set_xlabel("t")
    b.set_ylabel("pressure")
    if "inflow" in c:
        f = b.twinx()
        f.plot(t, c["inflow"], "g--", label="inflow")
        f.plot(t, c["outflow"], "r--", label="outflow")
        f.set_ylabel("flow (volume per unit time)")
        f.legend(loc="upper right", fontsize=8)
    b.legend(loc="upper left", fontsize=8)
    b.set_title("pressures and flows")
    summary_name = os.path.basename(os.path.normpath(run))
    fig.suptitle("%s: %d beats" % (summary_name, len(beats)))
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    print(out)


if __name__ == "__main__":
    main()
