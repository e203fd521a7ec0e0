"""A study case from its base case's cycles against the same case solved cold (issue 22, lever
6): the case's power curve by the sweep's own search and continuation, and from the base's
verified cycles at each speed (:meth:`awesopt.curve.sweep.Sweep.from_base`), each from an empty
store; seconds per phase, the ratio, and the largest power difference at the speeds both
verified.

The base's cycles come from a results folder of the base (``awesopt assess --out DIR``, its
``cycles/``); without ``--base-folder`` the base is solved first (not timed).

Run: python benchmarks/from_base.py [--set envelope.altitude_min=130] [--base-folder DIR]
                                    [--workers 2] [--wind-speeds ...] [--intervals N]
                                    [--out DIR] [--cold CSV SECONDS]
Goal (issue 22): the case from its base in <= 1/4 of its cold time, within 0.5 % at every speed.
"""

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

from awesopt import load_preset
from awesopt.config import override, replace
from awesopt.curve.csv_reader import read_power_curve
from awesopt.curve.sweep import sweep
from awesopt.cycle.seeds import folder_seeds
from awesopt.energy import wind_resource
from awesopt.energy.aep import energy_yield, relative_interval_errors
from awesopt.model.units import MWH
from awesopt.runtime import limit_blas_threads


def parse_value(text: str):
    path, _, value = text.partition("=")
    try:
        return path, float(value)
    except ValueError:
        return path, value


def run(config, store, workers, speeds, adaptive, classes, base=None):
    t = time.perf_counter()
    curve = sweep(config, speeds, store=store, workers=workers, base=base,
                  interval_errors=relative_interval_errors(classes) if adaptive else None)
    seconds = time.perf_counter() - t
    w, p = curve.verified_curve()
    aep = energy_yield(w, p, classes[0]).annual_energy / MWH if len(w) > 1 else float("nan")
    return curve, seconds, aep


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--preset", default="ap2")
    parser.add_argument("--set", dest="values", nargs="+", default=["envelope.altitude_min=130"],
                        metavar="PATH=VALUE", help="the case: fields changed from the base")
    parser.add_argument("--base-folder", default=None, help="a results folder of the base")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--wind-speeds", type=float, nargs="+", default=None)
    parser.add_argument("--intervals", type=int, default=None)
    parser.add_argument("--out", default=None, help="stores and each run's curve CSV "
                        "(default: a temporary folder)")
    parser.add_argument("--cold", nargs=2, metavar=("CSV", "SECONDS"), default=None,
                        help="the cold curve of an earlier run (its cold.csv) and its seconds, "
                        "instead of solving it again")
    args = parser.parse_args()
    base_config = load_preset(args.preset)
    if args.intervals:
        base_config = replace(base_config, numerics={"intervals": args.intervals})
    case = override(base_config, dict(parse_value(v) for v in args.values))
    classes = [wind_resource.iec_class(c, site=base_config.system.site) for c in ("I", "II")]
    adaptive = args.wind_speeds is None
    root = Path(args.out or tempfile.mkdtemp(prefix="awesopt-from-base-"))
    if args.base_folder:
        base = {c.wind_speed_reference: c for c in folder_seeds(args.base_folder,
                                                                 base_config).cycles}
    else:
        curve, seconds, _ = run(base_config, root / "base", args.workers, args.wind_speeds,
                                adaptive, classes)
        base = {w: c for w, c in curve.cycles.items() if c.verified}
        print(f"the base solved first: {seconds:.0f} s")
    print(f"case {' '.join(args.values)}; base: {len(base)} verified cycles; "
          f"{args.workers} workers", flush=True)
    powers, seconds_of = {}, {}
    runs = [("cold", None), ("from base", base)]
    if args.cold:
        w, p = read_power_curve(args.cold[0])
        powers["cold"], seconds_of["cold"] = dict(zip(w, p)), float(args.cold[1])
        print(f"cold       {seconds_of['cold']:6.0f} s  (from {args.cold[0]}: an earlier run)")
        runs = runs[1:]
    for name, start in runs:
        curve, seconds, aep = run(case, root / name.replace(" ", "-"), args.workers,
                                  args.wind_speeds, adaptive, classes, start)
        curve.to_csv(root / f"{name.replace(' ', '-')}.csv")
        powers[name] = {q.wind_speed_reference: q.power for q in curve.points if q.verified}
        seconds_of[name] = seconds
        phases = ", ".join(f"{k} {v:.0f} s" for k, v in curve.meta.phases_s.items())
        print(f"{name:<10} {seconds:6.0f} s  {curve.status_counts}  AEP class I {aep:.3f} MWh  "
              f"({phases})", flush=True)
    print(f"ratio cold / from base: {seconds_of['cold'] / seconds_of['from base']:.2f}")
    a, b = powers["cold"], powers["from base"]
    shared = sorted(set(a) & set(b))
    print(f"speeds verified: cold {len(a)}, from base {len(b)}, both {len(shared)}; only cold: "
          f"{sorted(set(a) - set(b))}; only from base: {sorted(set(b) - set(a))}")

    def gain(w):        # relative to the cold power's size: more power is positive, below 0 W too
        return (b[w] - a[w]) / abs(a[w])

    worst = min(shared, key=gain)
    print(f"from base against cold at the shared speeds (more power positive): worst "
          f"{100 * gain(worst):+.2f} % at {worst:g} m/s; best "
          f"{100 * max(map(gain, shared)):+.2f} %")
    for w in shared:
        print(f"  {w:5.2f}  cold {a[w] / 1e3:7.3f} kW  from base {b[w] / 1e3:7.3f} kW "
              f"{100 * gain(w):+6.2f} %")


if __name__ == "__main__":
    limit_blas_threads()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    sys.exit(main())
