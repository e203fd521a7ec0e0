"""Benchmark of scouting on a coarse grid (issue 37, part 1) on the family search alone: the
search's cold starts on the configuration's grid (the baseline, as a sweep makes them today) and
on a coarser one, then the contenders of the coarse search (every family within a margin of the
best coarse optimum at its anchor) carried to the configuration's grid by one warm solve each.
It prints each start's outcome on both routes, the families' order at each anchor on each, and
the solver seconds and iterations of the coarse route as a ratio to the baseline's, both
measured in this run on the same workers.

Run: python benchmarks/scouting.py [--preset ap2] [--coarse 30] [--margin 0.03] [--workers 2]
The starts are a default sweep's (``SweepPolicy.starts`` at its anchors, placed on the
feasible speeds of the first wind grid, ``Sweep.starts``).
"""

import argparse
import time

from awesopt import load_preset
from awesopt.curve.execution import Request, solve_request
from awesopt.curve.grid import coarse_wind_speeds
from awesopt.curve.sweep import Sweep
from awesopt.cycle.families import features
from awesopt.runtime import limit_blas_threads, process_pool


def run(pool, configuration, requests):
    """Each request's result, solved on ``pool`` (in order)."""
    return [f.result() for f in [pool.submit(solve_request, configuration, r) for r in requests]]


def describe(result) -> str:
    """A result's status, power [W], iterations, solver seconds and family features."""
    if result.status not in ("verified", "unverified"):
        return f"{result.status:10s} {'':>9s} {result.iterations:4d} it {result.solve_time:6.1f} s"
    f = features(result)
    return (f"{result.status:10s} {result.average_power:9.1f} {result.iterations:4d} it "
            f"{result.solve_time:6.1f} s  strokes {f.strokes} winding {f.winding} "
            f"tether {f.tether_length_min:.0f}-{f.tether_length_max:.0f} m period {f.period:.1f} s")


def order_at(starts, results) -> dict[float, list[str]]:
    """At each anchor, its starts' guesses by power, best first (verified ones only)."""
    orders: dict[float, list[tuple[float, str]]] = {}
    for (guess, w), r in zip(starts, results):
        if r.verified:
            orders.setdefault(w, []).append((r.average_power, guess))
    return {w: [g for _, g in sorted(entries, reverse=True)] for w, entries in orders.items()}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--preset", default="ap2")
    parser.add_argument("--coarse", type=int, default=30, help="the coarse grid's intervals")
    parser.add_argument("--margin", type=float, default=0.03,
                        help="a coarse optimum within this of the best at its anchor is carried")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    configuration = load_preset(args.preset)
    fine = configuration.numerics.intervals
    starts = Sweep(configuration, coarse_wind_speeds()).starts
    with process_pool(args.workers) as pool:
        t = time.perf_counter()
        baseline = run(pool, configuration, [Request(w, guess=g) for g, w in starts])
        baseline_wall = time.perf_counter() - t
        t = time.perf_counter()
        coarse = run(pool, configuration,
                     [Request(w, guess=g, intervals=args.coarse) for g, w in starts])
        best = {}
        for (_, w), r in zip(starts, coarse):
            if r.verified:
                best[w] = max(best.get(w, -float("inf")), r.average_power)
        contenders = [i for i, ((_, w), r) in enumerate(zip(starts, coarse))
                      if r.verified and r.average_power >= best[w] - args.margin * abs(best[w])]
        polished = dict(zip(contenders, run(pool, configuration, [
            Request(starts[i][1], warm_start=coarse[i]) for i in contenders])))
        coarse_wall = time.perf_counter() - t
    print(f"{args.preset}: the search's {len(starts)} cold starts on {fine} intervals (baseline) "
          f"and on {args.coarse}, the coarse contenders (within {args.margin:.1%} of the best "
          f"at their anchor) carried to {fine} by a warm solve; {args.workers} workers")
    for i, ((guess, w), b, c) in enumerate(zip(starts, baseline, coarse)):
        print(f"{guess:>10s} at {w:4.1f} m/s")
        print(f"    {fine:3d} cold   {describe(b)}")
        print(f"    {args.coarse:3d} cold   {describe(c)}"
              + (f"  {c.average_power / b.average_power - 1:+.2%} against {fine}"
                 if b.verified and c.verified else ""))
        if i in polished:
            p = polished[i]
            print(f"    {fine:3d} warm   {describe(p)}"
                  + (f"  {p.average_power / b.average_power - 1:+.2%} against {fine} cold"
                     if b.verified and p.verified else ""))
        else:
            print("    not carried")
    print(f"order at each anchor, {fine} cold: {order_at(starts, baseline)}")
    print(f"order at each anchor, {args.coarse} cold: {order_at(starts, coarse)}")
    base_s = sum(r.solve_time for r in baseline)
    base_it = sum(r.iterations for r in baseline)
    route_s = sum(r.solve_time for r in coarse) + sum(r.solve_time for r in polished.values())
    route_it = sum(r.iterations for r in coarse) + sum(r.iterations for r in polished.values())
    print(f"| route | iterations | solver s | wall s |\n|---|---|---|---|\n"
          f"| {fine} cold (baseline) | {base_it} | {base_s:.1f} | {baseline_wall:.1f} |\n"
          f"| {args.coarse} cold + {len(polished)} carried | {route_it} | {route_s:.1f} | "
          f"{coarse_wall:.1f} |")
    print(f"ratio to the baseline: solver seconds {route_s / base_s:.2f}, "
          f"wall {coarse_wall / baseline_wall:.2f}")


if __name__ == "__main__":
    limit_blas_threads()
    main()
