"""The paper's torus at 32^3 stepped from Python; its chamber volumes plotted (torus_volumes.png).

    PYTHONPATH=build/python python3 examples/python/torus.py
"""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import fiberflow

ROOT = __file__.rsplit("/examples/", 1)[0]
sim = fiberflow.Simulation(f"{ROOT}/scenes/torus.toml", set={"grid": 32}, threads=2)
t, outer, inner = [], [], []
d = sim.diagnostics()
while True:
    t.append(d["t"]), outer.append(d["vol_outer"]), inner.append(d["vol_inner"])
    if sim.steps_done >= 200:
        break
    d = sim.step(4)
u = sim.velocity[0]  # a view of the solver's u: (z, y, x), padded strides
print(f"{sim.steps_done} steps, t = {sim.time:.4f}; u is {u.shape} {u.dtype}, strides {u.strides}")
print(f"volume change: outer {outer[-1] / outer[0] - 1:+.3%}, inner {inner[-1] / inner[0] - 1:+.3%}")
print("state checksum", sim.state_checksum())

fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(t, 100 * (np.array(outer) / outer[0] - 1), label="outer chamber")
ax.plot(t, 100 * (np.array(inner) / inner[0] - 1), label="inner chamber")
ax.set_xlabel("t")
ax.set_ylabel("volume change (%)")
ax.set_title("The paper's torus at 32^3, stepped from Python")
ax.legend()
fig.tight_layout()
fig.savefig("torus_volumes.png", dpi=120)
print("wrote torus_volumes.png")
