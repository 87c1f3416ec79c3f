#!/usr/bin/env python3
"""Per-kernel table (ref, simd, ratio, bandwidth) from Google Benchmark JSON (tools/bench)."""
import glob
import json
import sys

if len(sys.argv) > 1 and sys.argv[1] == "--floors":
    # The floors from runs of just those benchmarks (tools/bench_floors): each run's
    # median of 7 repetitions, ratios within the run, then the median over the runs.
    paths = sys.argv[2:] or sorted(glob.glob("bench/results_floors_*.json"))
    unit = {"ns": 1e-6, "us": 1e-3, "ms": 1.0}
    rows = {}  # floor -> (values of each run, how to print one, floor text)
    for path in paths:
        d = json.load(open(path))
        med = {b["run_name"]: b for b in d["benchmarks"] if b.get("aggregate_name") == "median"}
        tri = med["BM_Triad/16"]["bytes_per_second"]
        for ax, name in ((0, "x"), (1, "y"), (2, "z")):
            bw = med[f"BM_Adi_Simd<double>/n:128/axis:{ax}"]["bytes_per_second"]
            rows.setdefault(f"ADI {name}-lines at 128^3, of the triad", ([], "{:.0%}", ">= 40%"))[0].append(bw / tri)
        for k, fl in (("Interp", 25), ("Spread", 35)):
            b, r = med[f"BM_{k}_Simd<double>/64"], med[f"BM_{k}_Ref<double>/64"]
            t = b["real_time"] * unit[b["time_unit"]]
            tr = r["real_time"] * unit[r["time_unit"]]
            rows.setdefault(f"{k} at 64^3, ns per point", ([], "{:.1f}", f"<= {fl} ns"))[0].append(t * 1e6 / 36924)
            rows.setdefault(f"{k} at 64^3, simd over ref", ([], "{:.1f}x", ">= 3x"))[0].append(tr / t)
        rows.setdefault("triad, GB/s", ([], "{:.1f}", ""))[0].append(tri / 1e9)
    runs = " | ".join(f"run {i + 1}" for i in range(len(paths)))
    print(f"| floor | {runs} | median | floor |\n|---|" + "---|" * (len(paths) + 2))
    for name, (v, fmt, fl) in rows.items():
        cells = " | ".join(fmt.format(x) for x in v)
        print(f"| {name} | {cells} | {fmt.format(sorted(v)[len(v) // 2])} | {fl} |")
    sys.exit(0)
path = sys.argv[1] if len(sys.argv) > 1 else "bench/results.json"
d = json.load(open(path))
med = {b["run_name"]: b for b in d["benchmarks"] if b.get("aggregate_name") == "median"}
triad = med.get("BM_Triad/16", {}).get("bytes_per_second", float("nan"))


def ms(b):
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
    return b["real_time"] * scale


rows = [("Delta coefficients (per batch of 64)", "Delta", "<double>/64", None),
        ("Interpolation (41)", "Interp", "<double>/64", 36924),
        ("Interpolation (41)", "Interp", "<double>/128", 149970),
        ("Spreading (42)", "Spread", "<double>/64", 36924),
        ("Spreading (42)", "Spread", "<double>/128", 149970),
        ("Fiber force (38)", "FiberForce", "<double>/64", None),
        ("Newton (44)-(47), (76)-(85)", "Newton", "<double>/64", None),
        ("ADI x-lines (50)", "Adi", "<double>/n:64/axis:0", None),
        ("ADI x-lines (50)", "Adi", "<double>/n:128/axis:0", None),
        ("ADI y-lines (50)", "Adi", "<double>/n:64/axis:1", None),
        ("ADI y-lines (50)", "Adi", "<double>/n:128/axis:1", None),
        ("ADI z-lines (50)", "Adi", "<double>/n:64/axis:2", None),
        ("ADI z-lines (50)", "Adi", "<double>/n:128/axis:2", None),
        ("Divergence + gradient (51)-(52)", "Stencil", "<double>/64", None),
        ("Divergence + gradient (51)-(52)", "Stencil", "<double>/128", None),
        ("Fourier-Toeplitz z-solves (53)", "Zsolve", "<double>/64", None),
        ("Fourier-Toeplitz z-solves (53)", "Zsolve", "<double>/128", None),
        ("Poisson: 2D FFTs + z-solves (53)", "Poisson", "<double>/64", None),
        ("Whole step (44)-(54)", "Step", "<double>/64", None)]
print("| kernel | case | ref ms | simd ms | simd/ref speed-up | simd GB/s | of triad | per point |")
print("|---|---|---|---|---|---|---|---|")
for title, k, case, pts in rows:
    r, s = med.get(f"BM_{k}_Ref{case}"), med.get(f"BM_{k}_Simd{case}")
    if not r or not s:
        continue
    bw = s.get("bytes_per_second")
    bws = f"{bw / 1e9:.1f}" if bw else ""
    frac = f"{bw / triad:.0%}" if bw else ""
    per = f"{ms(s) * 1e6 / pts:.1f} ns" if pts else ""
    print(f"| {title} | {case.strip('<>/').replace('double>/', '')} | {ms(r):.3f} | {ms(s):.3f} | "
          f"{ms(r) / ms(s):.1f}x | {bws} | {frac} | {per} |")
print(f"\nSTREAM-like triad (same binary, same run): {triad / 1e9:.1f} GB/s.")
print("\n| padded vs power-of-two strides (SIMD sweep) | padded ms | unpadded ms | unpadded / padded |")
print("|---|---|---|---|")
for n in (64, 128):
    for axis, name in ((0, "x"), (1, "y"), (2, "z")):
        p = med.get(f"BM_Adi_Simd<double>/n:{n}/axis:{axis}")
        u = med.get(f"BM_Adi_SimdUnpadded<double>/n:{n}/axis:{axis}")
        if p and u:
            print(f"| {name}-lines, {n}^3 | {ms(p):.3f} | {ms(u):.3f} | {ms(u) / ms(p):.2f} |")
print("\n| paper's form vs separable form (SIMD) | separable ms | paper's GATHER/SCATTER ms |")
print("|---|---|---|")
for k, alt in (("Interp", "InterpSimdGather"), ("Spread", "SpreadSimdScatter")):
    for n in (64, 128):
        a, b = med.get(f"BM_{k}_Simd<double>/{n}"), med.get(f"BM_{alt.replace(k, k + '_')}<double>/{n}")
        if a and b:
            print(f"| {k} {n}^3 | {ms(a):.3f} | {ms(b):.3f} |")
print("\n| colored scatter (torus), 1 and 2 threads in turns | 1 thread ms | 2 threads ms | speed-up |")
print("|---|---|---|---|")
for k in ("Ref", "Simd"):
    for n in (64, 128):
        b = med.get(f"BM_ColoredSpread_{k}<double>/{n}/manual_time")
        if b:
            print(f"| {k} {n}^3 | {b['ms_1thread']:.3f} | {b['ms_2threads']:.3f} | "
                  f"{b['speedup_2T']:.2f}x |")
fft = med.get("BM_Fft3d/64")
st = med.get("BM_Step_Simd<double>/64")
if fft and st:
    print(f"\nWhole SIMD step at 64^3 over one FFTW 3D r2c + c2r of the same lattice: {ms(st) / ms(fft):.1f}.")
