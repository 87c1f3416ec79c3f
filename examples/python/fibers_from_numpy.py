"""A fibers scene built from NumPy arrays, not a CSV file: three stretched rings in a 32^3 box.

    PYTHONPATH=build/python python3 examples/python/fibers_from_numpy.py
"""
import numpy as np

import fiberflow

n = 64  # points per ring
a = 2 * np.pi * np.arange(n) / n
rings = []
for z, r in [(0.35, 0.22), (0.5, 0.25), (0.65, 0.22)]:
    ellipse = np.column_stack([0.5 + 1.2 * r * np.cos(a), 0.5 + r * np.sin(a) / 1.2, np.full(n, z)])
    rings.append(ellipse)
points = np.vstack(rings)  # (3 n, 3) float64
fiber = np.repeat(np.arange(3), n)  # the fiber of each point

scene = {
    "grid": 32,
    "steps": 40,
    "fluid": {"mu": 0.05},
    "fibers": [{"points": points, "fiber": fiber, "law": "linear", "stiffness": 1.0, "spacing": 0.03}],
}
sim = fiberflow.Simulation(scene, threads=2)
x0 = sim.points()
for _ in range(4):
    d = sim.step(10)
    print(f"step {sim.steps_done:3d}  t {d['t']:.4f}  kinetic energy {d['kinetic_energy']:.3e}  "
          f"max |tension| {np.abs(sim.tensions()).max():.3f}")
x = sim.points()
ecc = [np.ptp(x[i * n:(i + 1) * n, 0]) / np.ptp(x[i * n:(i + 1) * n, 1]) for i in range(3)]
print("the ellipses relax toward circles: x/y extent", " ".join(f"{e:.3f}" for e in ecc),
      "(from 1.44)")
