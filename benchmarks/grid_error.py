"""The grid's share of a finished curve's power: each chosen point of a results folder's curve
warm-started, as it is, on finer collocation grids of the same degree, and (``--neighbours``)
the point's speed warm-started from every stored verified optimum up to 1.5 m/s below it, each
alone and through the midpoint (the routes a sweep could have taken there).

Run: python benchmarks/grid_error.py DIR [--speeds 4 10 16 21] [--intervals 60 80] [--neighbours]
(``--intervals`` with no value: no finer grid, only the neighbours.)
DIR: a folder of ``awesopt assess`` or ``awesopt power-curve`` (its ``power_curve.csv``,
``config.toml`` and ``points/``). Prints each solve's status, power and iterations, and the
power as a ratio to the curve's point (the baseline, read from the folder).
"""

import argparse
import sys
from pathlib import Path

from awesopt import load
from awesopt.curve.csv_reader import read_power_curve
from awesopt.cycle.solver import CycleSolver
from awesopt.runtime import limit_blas_threads

sys.path.insert(0, str(Path(__file__).parent))
from warm_steps import stored  # noqa: E402

#: Stored optima this far below a speed are tried as its starts with --neighbours [m/s].
NEIGHBOURHOOD = 1.5


def line(label: str, result, baseline: float) -> str:
    power = result.average_power
    ratio = f"{power / baseline - 1:+.2%}" if result.status in ("verified", "unverified") else ""
    return (f"  {label:42s} {result.status:10s} {power:9.1f} W {result.iterations:4d} it  "
            f"{ratio}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--speeds", type=float, nargs="+", default=[4.0, 10.0, 16.0, 21.0])
    parser.add_argument("--intervals", type=int, nargs="*", default=[60, 80])
    parser.add_argument("--neighbours", action="store_true")
    args = parser.parse_args()
    configuration = load(args.folder / "config.toml")
    solver = CycleSolver(configuration.system, configuration.numerics)
    curve = {float(w): float(p)                      # its verified points: speed -> power
             for w, p in zip(*read_power_curve(args.folder / "power_curve.csv"))}
    records = stored(args.folder / "points")
    for w in args.speeds:
        if w not in curve:
            sys.exit(f"{w:g} m/s: not a verified point of {args.folder}/power_curve.csv")
        own = [c for (_, sw), (p, c) in records.items()
               if sw == w and c is not None and p.verified and p.power == curve[w]]
        if not own:
            sys.exit(f"{w:g} m/s: the curve's point is not in {args.folder}/points")
        print(f"{w:g} m/s, the curve's point {curve[w]:.1f} W on "
              f"{configuration.numerics.intervals} intervals:")
        for n in args.intervals:
            print(line(f"on {n} intervals", solver.refined(n).warm(w, own[0], fallback=False),
                       curve[w]))
        if not args.neighbours:
            continue
        for (section, sw), (p, c) in sorted(records.items(), key=lambda kv: kv[0][1]):
            if c is None or not p.verified or not w - NEIGHBOURHOOD <= sw < w:
                continue
            origin = f"from {sw:g} m/s ({p.provenance.phase}, {p.power:.1f} W)"
            print(line(origin, solver.warm(w, c, fallback=False), curve[w]))
            middle = solver.warm((sw + w) / 2, c, fallback=False)
            if middle.verified:
                print(line(f"... via {(sw + w) / 2:g} m/s ({middle.average_power:.1f} W)",
                           solver.warm(w, middle, fallback=False), curve[w]))


if __name__ == "__main__":
    limit_blas_threads()
    main()
