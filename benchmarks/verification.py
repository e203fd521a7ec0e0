"""The cost of verifying a solved cycle (every solve of a curve ends with it), measured on the
cycles of a stored curve: each stored cycle is verified again, its checks compared with the
stored ones, and the seconds of the per-interval re-simulation and of the whole-period
re-simulation are totalled.

The store is a sweep's ``points`` folder (``awesopt assess --out DIR`` writes ``DIR/points``).
Seconds depend on the machine's load: compare within one run. ``--baseline`` evaluates the
right-hand side through CasADi's ordinary Python call, as awesopt did before 0.6.0; the ratio
is baseline over the default.

Run: python benchmarks/verification.py STORE [--preset ap2] [--limit N]
"""

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from warm_steps import stored  # noqa: E402

from awesopt import load_preset  # noqa: E402
from awesopt.cycle import verification  # noqa: E402
from awesopt.model.dynamics import TetheredAircraft  # noqa: E402
from awesopt.model.variables import CONTROLS, STATES  # noqa: E402
from awesopt.runtime import limit_blas_threads  # noqa: E402


def python_call(verifier):
    """The right-hand side through CasADi's ordinary Python call (before 0.6.0)."""
    def evaluator(wind):
        return lambda y, u: np.asarray(verifier.power_ode(y[:-1], u, wind)).ravel()
    return evaluator


def collocated(cycle, degree: int) -> verification.Collocated:
    """What verification needs, from a stored cycle."""
    xs = np.array([cycle.states[n] for n in STATES])                    # (nx, M)
    us = np.array([cycle.controls[n][1::degree] for n in CONTROLS])     # (nu, N)
    mesh = np.column_stack([xs[:, 0], xs[:, degree::degree]]).T
    return verification.Collocated(cycle.wind_speed_reference, cycle.period, mesh, us.T, xs.T,
                                   cycle.average_power)


def timed(verifier, cycles, degree, tolerance):
    """(seconds of the intervals, seconds of the period, checks) over ``cycles``."""
    intervals = period = 0.0
    checks = []
    for cycle in cycles:
        c = collocated(cycle, degree)
        t = time.perf_counter()
        verifier._resimulate_intervals(c)
        t1 = time.perf_counter()
        verifier._resimulate_period(c)
        t2 = time.perf_counter()
        intervals += t1 - t
        period += t2 - t1
        checks.append(verifier.verify(c, cycle.checks.value("constraint_violation"), tolerance))
    return intervals, period, checks


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("store")
    parser.add_argument("--preset", default="ap2")
    parser.add_argument("--limit", type=int, default=None, help="the first N cycles only")
    args = parser.parse_args()
    config = load_preset(args.preset)
    cycles = [c for _, c in stored(Path(args.store)).values() if c is not None and c.checks]
    cycles = sorted(cycles, key=lambda c: c.wind_speed_reference)[:args.limit]
    model = TetheredAircraft(config.system, config.numerics.orthonormality_gain)
    degree, tolerance = config.numerics.degree, config.numerics.check_tolerance
    print(f"{len(cycles)} stored cycles from {args.store}")
    print(f"{'evaluation':<10} {'intervals s':>11} {'period s':>9} {'total s':>8} {'per cycle':>9} "
          f"{'same checks':>11} {'ratio':>6}")
    rows = {}
    for name, fast in (("baseline", False), ("default", True)):
        verifier = verification.Verifier(model)
        if not fast:
            verifier._evaluator = python_call(verifier)
        rows[name] = timed(verifier, cycles, degree, tolerance)
    base = sum(rows["baseline"][:2])
    for name, (intervals, period, checks) in rows.items():
        same = sum(a.to_dict() == b.checks.to_dict() or a.to_dict() == c.to_dict()
                   for a, b, c in zip(checks, cycles, rows["baseline"][2]))
        total = intervals + period
        print(f"{name:<10} {intervals:11.1f} {period:9.1f} {total:8.1f} {total / len(cycles):9.2f} "
              f"{same:>5d}/{len(cycles):<5d} {base / total:6.2f}", flush=True)
    identical = sum(a.to_dict() == b.to_dict() for a, b in zip(rows["baseline"][2],
                                                               rows["default"][2]))
    print(f"checks identical between the two evaluations: {identical}/{len(cycles)}")


if __name__ == "__main__":
    limit_blas_threads()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    main()
