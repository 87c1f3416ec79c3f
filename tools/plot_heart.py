#!/usr/bin/python3
"""Plots docs/heart/heart.json (tools/heart_study): beat.png, pump.png, pluck.png."""
import json, os, sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

d = sys.argv[1] if len(sys.argv) > 1 else "docs/heart"
r = json.load(open(os.path.join(d, "heart.json")))

fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
for name, b in r["beat"].items():
    t, v = np.array(b["t"]), np.array(b["vol_outer"])
    ax[0].plot(t, v / v[0] - 1, label="vol_outer, " + name)
    ax[1].plot(t, b["flux_z"], label="flux_z through the hole, " + name)
    ax[2].plot(t, b["newton"], label=name)
ax[0].set_ylabel("relative volume change")
ax[1].set_ylabel("volume flux")
ax[2].set_ylabel("Newton iterations")
ax[2].set_xlabel("t")
for a in ax:
    a.legend(fontsize=8)
    for k in range(4):
        a.axvline(0.0625 * k, color="0.8", lw=0.5)
fig.suptitle("scenes/beating_torus.toml, 64^3: three beats (period 0.0625)")
fig.tight_layout()
fig.savefig(os.path.join(d, "beat.png"), dpi=110)

fig, ax = plt.subplots(1, 2, figsize=(10, 4))
sq = [p for p in r["pump"] if p["tag"].startswith("squeeze")]
x = [1 - p["min_radius"] / 0.125 for p in sq]
ax[0].plot(x, [p["pumped_per_period"] for p in sq], "o-", label="measured (flux_x, last 2 periods)")
ax[0].plot(x, [p["theory_per_period"] for p in sq], "s--", label="lubrication theory, measured wall")
ax[0].set_xlabel("occlusion 1 - min radius / 0.125")
ax[0].set_ylabel("volume pumped per period")
ax[0].legend(fontsize=8)
ws = sorted([p for p in r["pump"] if p["rest_shortening"] == 0.6], key=lambda p: p["wave_speed"])
ax[1].plot([p["wave_speed"] for p in ws], [p["pumped_per_period"] for p in ws], "o-", label="measured")
ax[1].plot([p["wave_speed"] for p in ws], [p["theory_per_period"] for p in ws], "s--", label="theory")
ax[1].set_xlabel("wave speed (tube length / period)")
ax[1].legend(fontsize=8)
fig.suptitle("scenes/pump.toml, 32^3: peristalsis")
fig.tight_layout()
fig.savefig(os.path.join(d, "pump.png"), dpi=110)

p = r["pluck"]
fig, ax = plt.subplots(figsize=(6, 4))
t, a = np.array(p["t"]), np.array(p["amplitude"])
ax.semilogy(t, a, "o", ms=3, label="midpoint displacement (measured rate %.2f)" % p["rate"])
for k, rate in p["theory_rates"].items():
    ax.semilogy(t, a[0] * np.exp(-rate * t), "--", label="slender body, %s: rate %.2f" % (k, rate))
ax.set_xlabel("t")
ax.legend(fontsize=8)
ax.set_title("scenes/tethered_fiber.toml, 32^3: a plucked string relaxing")
fig.tight_layout()
fig.savefig(os.path.join(d, "pluck.png"), dpi=110)
