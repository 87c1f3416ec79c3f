#!/usr/bin/env python3
"""tools/schedule_table.py FILE.json...: bench-step runs with --schedule phases,streamed as
medians over the runs (the range in brackets); streamed / phases is taken within each run first."""
import json
import statistics
import sys


def fmt(xs, scale=1.0, digits=2):
    xs = [x * scale for x in xs]
    return f"{statistics.median(xs):.{digits}f} ({min(xs):.{digits}f}-{max(xs):.{digits}f})"


runs = []
for p in sys.argv[1:]:
    rows = json.load(open(p))["results"]
    runs.append({(r["grid"], r["threads"], r["schedule"]): r for r in rows if r["precision"] == "double"})
if not runs:
    sys.exit("usage: tools/schedule_table.py FILE.json...")
keys = sorted({(g, t) for r in runs for (g, t, s) in r if (g, t, "streamed") in r and (g, t, "phases") in r})
print(f"{len(runs)} runs: medians (range)\n")
print("| grid | threads | phases ms | streamed ms | streamed / phases | FFTW 3D ms "
      "| step / FFT3D, phases | step / FFT3D, streamed |\n|---|---|---|---|---|---|---|---|")
for g, t in keys:
    p = [r[(g, t, "phases")] for r in runs]
    s = [r[(g, t, "streamed")] for r in runs]
    print(f"| {g} | {t} | {fmt([a['seconds_per_step'] for a in p], 1e3)} "
          f"| {fmt([b['seconds_per_step'] for b in s], 1e3)} "
          f"| {fmt([b['seconds_per_step'] / a['seconds_per_step'] for a, b in zip(p, s)])} "
          f"| {fmt([a['fft3d_seconds'] for a in p], 1e3)} "
          f"| {fmt([a['step_over_fft3d'] for a in p])} | {fmt([b['step_over_fft3d'] for b in s])} |")
for g, t in keys:
    print(f"\n{g}^3, {t} thread(s), phases (medians, ms): " + ", ".join(
        f"{ph} {1e3 * statistics.median([r[(g, t, sc)]['phases'][ph] for r in runs]):.2f}"
        for sc in ("phases", "streamed") for ph in runs[0][(g, t, sc)]["phases"]))
