"""Benchmark of the default AP2 power curve (49 wind speeds, 1 to 25 m/s) from an empty store:
seconds per phase, the curve's figures and AEP, and (with --runs 2) a second run from another
empty store to show that the curve is the same.

Run: python benchmarks/power_curve.py [--workers 2] [--runs 2] [--intervals 40] [--out DIR]
                                    [--record] [--csv FILE]
Goal (issue: a power curve in under 3 minutes): <= 180 s on the 2-core machines. Baseline: the
v0.2.0 sweep, 1181 s on this machine (README), 66.07 MWh in IEC class 1A.

With --record, the last run is kept in benchmarks/records/: power_curve.json (its time, phases,
machine, versions and AEP; the README's run time is checked against it by tests/test_readme.py)
and power_curve_<preset>.csv (the curve itself, a reference for later changes).
"""

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

from awesopt import load_preset
from awesopt.config import replace
from awesopt.curve.sweep import sweep
from awesopt.energy import wind_resource
from awesopt.energy.aep import energy_yield
from awesopt.model.units import MWH
from awesopt.outputs.progress import TextProgress
from awesopt.outputs.write import manifest
from awesopt.runtime import limit_blas_threads

RECORDS = Path(__file__).parent / "records"

#: The v0.2.0 sweep on this machine (README): seconds and AEP in class 1A [MWh].
BASELINE_S = 1181.0
BASELINE_AEP_1A = 66.07


def one_run(config, out, workers, quiet):
    t = time.perf_counter()
    curve = sweep(config, store=out, workers=workers,
                  progress=None if quiet else TextProgress(sys.stdout))
    total = time.perf_counter() - t
    w, p = curve.verified_curve()
    aep = energy_yield(w, p, wind_resource.iec_class("I")).annual_energy / MWH
    return curve, total, aep


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default=None, help="stores (default: fresh temporary folders)")
    parser.add_argument("--preset", default="ap2")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--runs", type=int, default=2)
    parser.add_argument("--intervals", type=int, default=None)
    parser.add_argument("--quiet", action="store_true")
    parser.add_argument("--record", action="store_true", help="keep the last run in "
                        "benchmarks/records/")
    parser.add_argument("--csv", default=None, help="write the last run's curve to this CSV "
                        "(for benchmarks/behaviour.py curve)")
    args = parser.parse_args()
    config = load_preset(args.preset)
    if args.intervals:
        config = replace(config, numerics={"intervals": args.intervals})
    root = Path(args.out or tempfile.mkdtemp(prefix="awesopt-bench-"))
    curves = []
    for run in range(args.runs):
        curve, total, aep = one_run(config, root / f"run{run + 1}", args.workers, args.quiet)
        curves.append(curve)
        phases = ", ".join(f"{k} {v:.0f} s" for k, v in curve.meta.phases_s.items())
        print(f"run {run + 1}: {total:.0f} s with {args.workers} worker(s) ({phases}); "
              f"ratio to the v0.2.0 sweep's {BASELINE_S:.0f} s: {BASELINE_S / total:.2f}x; "
              f"{curve.status_counts}; consistency rounds {curve.meta.consistency_rounds}")
        print(f"  AEP class 1A {aep:.2f} MWh (v0.2.0: {BASELINE_AEP_1A}); cut-in "
              f"{curve.cut_in:.2f} m/s, maximum {curve.rated_power / 1e3:.2f} kW at "
              f"{curve.peak_wind_speed:.1f} m/s (99 % from {curve.rated_wind_speed:.1f} m/s), "
              f"cut-out {curve.cut_out:.1f} m/s", flush=True)
    if args.record:
        record(config, args, curves[-1], total, aep)
    if args.csv:
        curves[-1].to_csv(args.csv)
    if len(curves) > 1:
        a, b = curves[0], curves[1]
        same = ([p.status for p in a.points] == [p.status for p in b.points]
                and all(p.power == q.power for p, q in zip(a.points, b.points) if p.verified))
        print(f"runs identical (status and power at every speed): {same}")
    print("per point (last run): wind, status, kW, family, provenance")
    for p in curves[-1].points:
        kw = f"{p.power / 1e3:7.3f}" if p.verified else "     --"
        print(f"  {p.wind_speed_reference:5.2f} {p.status:<10} {kw}  {p.source}")


def record(config, args, curve, total, aep) -> None:
    """The run in benchmarks/records/: its figures and the curve."""
    RECORDS.mkdir(exist_ok=True)
    curve.to_csv(RECORDS / f"power_curve_{args.preset}.csv")
    numerics = config.numerics
    (RECORDS / "power_curve.json").write_text(json.dumps({
        "benchmark": "benchmarks/power_curve.py", "preset": args.preset,
        "intervals": numerics.intervals, "degree": numerics.degree, "workers": args.workers,
        "cores": os.cpu_count(), "seconds": round(total, 1),
        "phases_s": {k: round(v, 1) for k, v in curve.meta.phases_s.items()},
        "points": curve.status_counts, "aep_class_I_MWh": round(aep, 3),
        "manifest": manifest()}, indent=2) + "\n")


if __name__ == "__main__":
    limit_blas_threads()
    main()
