"""Benchmark of the AP2 power curve as ``awesopt assess`` makes it by default (the adaptive grid:
1 to 25 m/s by 1 and the infill's midpoints for IEC classes I and II) from an empty store:
seconds per phase, the curve's figures and AEP, the largest difference from the reference curve
at the speeds both have, and (with --runs 2) a second run from another empty store to show that
the curve is the same.

Run: python benchmarks/power_curve.py [--workers 2] [--runs 2] [--intervals 40] [--out DIR]
                                    [--exact-grid] [--record] [--csv FILE] [--timeline FILE]
--exact-grid solves the 0.5 m/s grid (49 speeds), the default before 0.5.0. --timeline writes
the last run's progress steps as JSON lines (the seconds since the start of the sweep, and each
step's phase, counts, speed, iterations and outcome): the data the progress display's estimate
of the time left is tested on (tests/data/timeline_ap2.jsonl).
Goal (issue 22): <= 300 s on the 2-core machines, AEP class I within 0.3 % of 66.25 MWh, every
verified point within 0.5 % of the reference curve. Baseline: the last record before the
adaptive grid, 1819.8 s (0.3.0, 0.5 m/s grid, 2 workers, 2026-12-16).

With --record, the last run is kept in benchmarks/records/: power_curve.json (its time, phases,
machine, versions and AEP; the README's run time is checked against it by tests/test_readme.py)
and power_curve_<preset>.csv (the curve itself, a reference for later changes); for a preset as
shipped, its verified cycles become the seeds of ``awesopt cycle``
(src/awesopt/data/seeds/<preset>.npz, awesopt.cycle.seeds).
"""

import argparse
import datetime
import json
import os
import sys
import tempfile
import time
from pathlib import Path

from awesopt import __version__, load_preset
from awesopt.config import replace
from awesopt.curve.csv_reader import read_power_curve
from awesopt.curve.sweep import sweep
from awesopt.cycle.seeds import write_seeds
from awesopt.energy import wind_resource
from awesopt.energy.aep import energy_yield, relative_interval_errors
from awesopt.model.units import MWH
from awesopt.outputs.progress import TextProgress
from awesopt.outputs.write import manifest
from awesopt.runtime import limit_blas_threads

RECORDS = Path(__file__).parent / "records"
#: Where the presets' seeds live in the source tree (awesopt.cycle.seeds.shipped_path).
SEEDS = Path(__file__).parents[1] / "src" / "awesopt" / "data" / "seeds"

#: The record before the adaptive grid (0.3.0, 0.5 m/s grid, 2 workers): seconds, and its AEP
#: in class I as 0.5.0 reads it (the shape-preserving cubic) [MWh].
BASELINE_S = 1819.8
BASELINE_AEP_1A = 66.28
#: The reference curve for the point-by-point comparison (tests/data/README.md).
REFERENCE = Path(__file__).parents[1] / "tests" / "data" / "ap2_power_curve_half_m_s.csv"


class Timeline:
    """A progress callback that keeps each step with its time, and passes it on."""

    def __init__(self, then=None):
        self.start, self.then, self.steps = time.perf_counter(), then, []

    def __call__(self, step):
        self.steps.append({
            "t": round(time.perf_counter() - self.start, 3), "phase": step.phase,
            "done": step.done, "total": step.total, "finished": step.finished,
            "planned": step.planned, "wind": step.point.wind_speed_reference,
            "iterations": step.point.iterations, "seconds": round(step.point.seconds, 3),
            "outcome": step.outcome, "resumed": step.resumed})
        if self.then is not None:
            self.then(step)

    def write(self, path) -> None:
        Path(path).write_text("".join(json.dumps(s) + "\n" for s in self.steps))


def one_run(config, out, workers, quiet, exact, timeline=None):
    classes = [wind_resource.iec_class(c, site=config.system.site) for c in ("I", "II")]
    t = time.perf_counter()
    display = None if quiet else TextProgress(sys.stdout)
    progress = display if timeline is None else timeline
    if timeline is not None:
        timeline.then, timeline.start = display, t
    curve = sweep(config, store=out, workers=workers, progress=progress,
                  interval_errors=None if exact else relative_interval_errors(classes))
    total = time.perf_counter() - t
    w, p = curve.verified_curve()
    aep = energy_yield(w, p, classes[0]).annual_energy / MWH
    return curve, total, aep


def largest_difference(curve) -> tuple[float, float]:
    """The largest relative difference of a verified point from the reference curve at the
    speeds both verified [-], and its wind speed [m/s]."""
    reference = dict(zip(*read_power_curve(REFERENCE)))
    shared = [(abs(p.power / reference[p.wind_speed_reference] - 1), p.wind_speed_reference)
              for p in curve.points if p.verified and p.wind_speed_reference in reference]
    return max(shared)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default=None, help="stores (default: fresh temporary folders)")
    parser.add_argument("--preset", default="ap2")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--runs", type=int, default=2)
    parser.add_argument("--intervals", type=int, default=None)
    parser.add_argument("--quiet", action="store_true")
    parser.add_argument("--exact-grid", action="store_true", help="the 0.5 m/s grid, no infill")
    parser.add_argument("--record", action="store_true", help="keep the last run in "
                        "benchmarks/records/")
    parser.add_argument("--csv", default=None, help="write the last run's curve to this CSV "
                        "(for benchmarks/behaviour.py curve)")
    parser.add_argument("--timeline", default=None, help="write the last run's progress steps "
                        "to this file (JSON lines)")
    args = parser.parse_args()
    config = load_preset(args.preset)
    if args.intervals:
        config = replace(config, numerics={"intervals": args.intervals})
    root = Path(args.out or tempfile.mkdtemp(prefix="awesopt-bench-"))
    curves = []
    for run in range(args.runs):
        timeline = Timeline() if args.timeline else None
        curve, total, aep = one_run(config, root / f"run{run + 1}", args.workers, args.quiet,
                                    args.exact_grid, timeline)
        if timeline is not None:
            timeline.write(args.timeline)
        curves.append(curve)
        phases = ", ".join(f"{k} {v:.0f} s" for k, v in curve.meta.phases_s.items())
        print(f"run {run + 1}: {total:.0f} s with {args.workers} worker(s) ({phases}); "
              f"ratio to the baseline's {BASELINE_S:.0f} s: {BASELINE_S / total:.2f}x; "
              f"{len(curve.points)} speeds {curve.status_counts}; consistency rounds "
              f"{curve.meta.consistency_rounds}")
        difference, where = largest_difference(curve)
        print(f"  largest difference from the reference curve: {100 * difference:.2f} % at "
              f"{where:g} m/s")
        print(f"  AEP class 1A {aep:.2f} MWh (baseline: {BASELINE_AEP_1A}); cut-in "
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
        "grid": "0.5 m/s" if args.exact_grid else "adaptive", "speeds": len(curve.points),
        "cores": os.cpu_count(), "seconds": round(total, 1),
        "phases_s": {k: round(v, 1) for k, v in curve.meta.phases_s.items()},
        "points": curve.status_counts, "aep_class_I_MWh": round(aep, 3),
        "manifest": manifest()}, indent=2) + "\n")
    if config == load_preset(args.preset):       # the preset as shipped: its curve's seeds
        seeds = SEEDS / f"{args.preset}.npz"
        write_seeds(curve.cycles.values(), config, seeds,
                    f"the {args.preset} curve of awesopt {__version__} (benchmarks/power_curve.py"
                    f" --record, {datetime.date.today().isoformat()})")
        print(f"seeds of the single-cycle command: {seeds}")


if __name__ == "__main__":
    limit_blas_threads()
    main()
