"""Benchmark: one warm step of a stored power curve replayed leg by leg with the checkout's rule
(``awesopt.curve.stepping.Stepper.step`` itself: the step, and where it fails or jumps its retries through midpoints;
near the envelope's wind limit the midpoint first, ``Sweep.closing``),
each leg solved for real; prints every leg (speeds, status, iterations, power, whether it counts
as a jump) and the route's total, to see what a rule of the subdivision costs where.

The step is the stored point at ``--to`` of ``--phase`` warm-started from ``--from``; with
``--reading`` the jump test reads the curve between its points (as the infill does,
:func:`awesopt.curve.candidates.curve_reading`) through the store's best verified point at every
other speed outside the step.

Run: python benchmarks/step_route.py STORE --from 20 --to 20.5 [--phase infill] [--reading]
"""

import argparse
import sys
from pathlib import Path

from awesopt import load_preset
from awesopt.curve.candidates import Cost, curve_reading, jumped
from awesopt.curve.execution import Request
from awesopt.curve.policy import SweepPolicy
from awesopt.curve.grid import WindGrid
from awesopt.curve.ledger import Ledger
from awesopt.curve.stepping import Stepper
from awesopt.cycle.result import cycle_digest
from awesopt.cycle.solver import CycleSolver
from awesopt.model.feasibility import highest_feasible_wind_speed
from awesopt.runtime import limit_blas_threads

sys.path.insert(0, str(Path(__file__).parent))
from warm_steps import stored  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store", type=Path)
    parser.add_argument("--from", dest="origin", type=float, required=True)
    parser.add_argument("--to", dest="target", type=float, required=True)
    parser.add_argument("--phase", default="continuation")
    parser.add_argument("--reading", action="store_true")
    parser.add_argument("--preset", default="ap2")
    args = parser.parse_args()
    records = stored(args.store)
    by_digest = {cycle_digest(c): c for _, c in records.values() if c is not None}
    step = next(((p, by_digest[p.provenance.origin_cycle]) for (_, w), (p, _) in records.items()
                 if w == args.target and p.provenance.phase == args.phase
                 and p.provenance.origin == args.origin), None)
    if step is None:
        sys.exit(f"no stored {args.phase} point at {args.target:g} m/s from {args.origin:g} m/s")
    point, start = step
    low, high = sorted((args.origin, args.target))
    best = {}                                    # the best verified point at each speed
    for (_, w), (p, _) in records.items():
        if p.verified and not low <= w <= high and (w not in best or p.power > best[w].power):
            best[w] = p
    reading = curve_reading(list(best.values())) if args.reading else None
    config = load_preset(args.preset)
    policy = SweepPolicy()
    solver = CycleSolver(config)
    grid = WindGrid.of(config.system, [low, high])
    route = Stepper(policy, grid, Ledger()).step(
        start, args.target, Cost(), 0,
        Request(args.target, max_iterations=policy.continuation_iterations), reading)
    total, result = 0, None
    closing = grid.closing(args.origin, args.target)    # its route has no jump test
    print(f"stored: {point.status} {point.power:.1f} W, {point.iterations} iterations, via "
          f"{list(point.provenance.via)}; the envelope's wind limit "
          f"{highest_feasible_wind_speed(config.system):.2f} m/s"
          f"{' (closing: the midpoint first, no jump test)' if closing else ''}")
    try:
        request = next(route)
        while True:
            result = solver.warm(request.wind, request.warm_start, fallback=False,
                                 max_iterations=request.max_iterations)
            total += result.iterations
            jump = (result.verified and not closing
                    and jumped(request.warm_start, result, policy, reading))
            print(f"  {request.warm_start.wind_speed_reference:g} -> {request.wind:g} m/s: "
                  f"{result.status}, {result.iterations} iterations, "
                  f"{result.average_power:.4f} W{', a jump' if jump else ''}", flush=True)
            request = route.send(result)
    except StopIteration as done:
        result, via = done.value
    print(f"route: {result.status} {result.average_power:.4f} W via {list(via)}, {total} "
          f"iterations")


if __name__ == "__main__":
    limit_blas_threads()
    main()
