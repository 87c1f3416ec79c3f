#!/usr/bin/env python3
"""tools/step_table.py FILE.json...: bench-step runs (1 and 2 threads) summarised as medians over
the runs, the range in brackets. Speed-ups and step / FFT3D are taken within each run first."""
import json
import statistics
import sys


def fmt(xs, scale=1.0, digits=2):
    xs = [x * scale for x in xs]
    return f"{statistics.median(xs):.{digits}f} ({min(xs):.{digits}f}-{max(xs):.{digits}f})"


def load(path):
    rows = json.load(open(path))["results"]
    return {(r["grid"], r["threads"]): r for r in rows
            if r["precision"] == "double" and r.get("schedule", "phases") == "phases"}


runs = [load(p) for p in sys.argv[1:]]
if not runs:
    sys.exit("usage: tools/step_table.py FILE.json...")
grids = sorted({g for r in runs for (g, t) in r if (g, 1) in r and (g, 2) in r})
print(f"{len(runs)} runs: medians (range)\n")
print("| grid | 1 thread ms | 2 threads ms | 2T speed-up | FFTW 3D, 2T ms | step / FFT3D (2T) "
      "| spreading 2T speed-up |\n|---|---|---|---|---|---|---|")
for g in grids:
    one = [r[(g, 1)] for r in runs]
    two = [r[(g, 2)] for r in runs]
    print(f"| {g} | {fmt([a['seconds_per_step'] for a in one], 1e3)} "
          f"| {fmt([b['seconds_per_step'] for b in two], 1e3)} "
          f"| {fmt([a['seconds_per_step'] / b['seconds_per_step'] for a, b in zip(one, two)])} "
          f"| {fmt([b['fft3d_seconds'] for b in two], 1e3)} "
          f"| {fmt([b['step_over_fft3d'] for b in two])} "
          f"| {fmt([a['phases']['spreading'] / b['phases']['spreading'] for a, b in zip(one, two)])} |")
print("\n| phase (medians) | " + " | ".join(f"{g}^3 1T ms | {g}^3 2T ms | speed-up" for g in grids)
      + " |\n|---|" + "---|---|---|" * len(grids))
for ph in runs[0][(grids[0], 1)]["phases"]:
    cells = []
    for g in grids:
        a = [r[(g, 1)]["phases"][ph] for r in runs]
        b = [r[(g, 2)]["phases"][ph] for r in runs]
        s = [x / y for x, y in zip(a, b) if y > 0]
        cells.append(f"{1e3 * statistics.median(a):.2f} | {1e3 * statistics.median(b):.2f} "
                     f"| {statistics.median(s):.2f}x")
    print(f"| {ph} | " + " | ".join(cells) + " |")
