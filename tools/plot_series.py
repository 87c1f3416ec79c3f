#!/usr/bin/python3
"""A run against time, from its diagnostics.csv and summary.json, for any scene: the energies
(kinetic, the fibers' elastic energy, their sum, and the integral of the dissipation), then what
the scene has: the torus's chamber volumes (relative change, outer / inner / between) and bump
amplitude with its measured period; a fibers scene's [[fibers]] tables' lengths and enclosed
areas (relative change); a flux plane's flux. Columns a scene does not have are left out.

usage: tools/plot_series.py RUN_DIR [OUT.png]   (default RUN_DIR/series.png)
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def columns(path):
    """diagnostics.csv as {name: array}, empty cells (rows without a full measure) NaN."""
    with open(path) as f:
        rows = list(csv.reader(f))
    if not rows:
        sys.exit("%s is empty" % path)
    head, body = rows[0], rows[1:]
    out = {}
    for i, name in enumerate(head):
        out[name] = np.array([float(r[i]) if i < len(r) and r[i] != "" else np.nan for r in body])
    return out


def relative(v):
    ok = ~np.isnan(v)
    if not ok.any() or v[ok][0] == 0:
        return v * np.nan
    return 100 * (v / v[ok][0] - 1)


def panels(d, s):
    """[(title, [(label, t, values)], ylabel)] for what the run has."""
    t = d["t"]
    out = []
    energy = [("kinetic", t, d["kinetic_energy"])]
    if "elastic_energy" in d:
        energy.append(("elastic", t, d["elastic_energy"]))
        energy.append(("kinetic + elastic", t, d["kinetic_energy"] + d["elastic_energy"]))
    if "dissipation" in d:  # the energy dissipated so far (trapezoids between full rows)
        ok = ~np.isnan(d["dissipation"])
        tt, dd = t[ok], d["dissipation"][ok]
        lost = np.concatenate([[0], np.cumsum(np.diff(tt) * (dd[1:] + dd[:-1]) / 2)])
        energy.append(("dissipated", tt, lost))
    out.append(("energy", energy, "energy"))
    if "vol_outer" in d:
        between = d["vol_outer"] - d["vol_inner"]
        out.append(("chamber volumes (paper: -0.5 / -0.5 / -1 % at the end)",
                     [(n, t, relative(v)) for n, v in
                      [("outer", d["vol_outer"]), ("inner", d["vol_inner"]),
                       ("between", between)]], "volume change (%)"))
    if "bump" in d:
        period = s.get("period")
        out.append(("bump; measured period %s" % ("%.4f" % period if period else "none"),
                    [("cos(w phi) amplitude", t, d["bump"])], "bump amplitude"))
    tables = sorted({c.split("_")[0] for c in d if c.startswith("fibers") and "_" in c})
    if tables:
        lines = []
        for tb in tables:
            for what in ("length", "area"):
                if tb + "_" + what in d:
                    lines.append(("%s %s" % (tb, what), t, relative(d[tb + "_" + what])))
        out.append(("the [[fibers]] tables", lines, "change (%)"))
    for c in d:
        if c.startswith("flux_"):
            out.append(("flux through the flux plane", [(c, t, d[c])], "volume flux"))
    return out


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    run = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(run, "series.png")
    d = columns(os.path.join(run, "diagnostics.csv"))
    s = {}
    if os.path.exists(os.path.join(run, "summary.json")):
        with open(os.path.join(run, "summary.json")) as f:
            s = json.load(f)
    ps = panels(d, s)
    fig, ax = plt.subplots(len(ps), 1, figsize=(7, 2.6 * len(ps) + 1), sharex=True, squeeze=False)
    for a, (title, lines, ylabel) in zip(ax[:, 0], ps):
        for label, t, v in lines:
            ok = ~np.isnan(v)
            if ok.any():
                a.plot(t[ok], v[ok], label=label)
        a.set_ylabel(ylabel)
        a.set_title(title, fontsize=10)
        if len(lines) > 1:
            a.legend(fontsize=8)
    ax[-1, 0].set_xlabel("t (box units)")
    fig.suptitle("%s, %s^3, %s steps" % (s.get("scene", os.path.basename(run)), s.get("grid", "?"),
                                          s.get("steps_completed", len(d["t"]) - 1)))
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    print(out)


if __name__ == "__main__":
    main()
