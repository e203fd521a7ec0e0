"""IPOPT settings for warm steps, measured over every continuation step a solved curve made
(issue 22, lever 3): each step of the curve's point store is solved again from its own start,
with the sweep's iteration limit, under each setting; totals of iterations, solver seconds and
failures, and the largest power difference from the stored step.

The store is a sweep's ``points`` folder (``awesopt assess --out DIR`` writes ``DIR/points``;
``benchmarks/power_curve.py --out DIR`` writes ``DIR/run1``); only its plain steps are replayed
(no subdivided ones, no steps on a refined grid). Iterations are deterministic; seconds depend
on the machine's load: compare within one run.

Run: python benchmarks/warm_steps.py STORE [--preset ap2] [--settings baseline mu5 ...]
                                           [--workers 2] [--limit N] [--every K] [--predictor]
--predictor replays, instead of settings, the steps whose start has its own predecessor in the
store (the step before it in its chain, on the same grid) from two starts each: the start itself
(as the sweep does) and the secant prediction through the predecessor and the start
(:func:`extrapolated`), with the default settings.
"""

import argparse
import concurrent.futures as futures
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

from awesopt import load_preset
from awesopt.curve.policy import SweepPolicy
from awesopt.curve.power_curve import PowerCurvePoint
from awesopt.curve.store import PointStore
from awesopt.cycle.result import CycleResult, cycle_digest
from awesopt.cycle.solver import CycleSolver
from awesopt.cycle.summary import CycleSummary
from awesopt.runtime import limit_blas_threads

#: name -> IPOPT options over the sweep's (no prefix); "baseline" is what the sweep uses (since
#: 0.5.0 mu_init 1e-5 for a warm step, awesopt.ocp.solver.WARM_STEP_OPTIONS), "mu4" what it
#: used before (the cold solves' 1e-4)
SETTINGS = {
    "baseline": {},
    "mu4": {"mu_init": 1e-4},
    "mu5": {"mu_init": 1e-5},
    "mu6": {"mu_init": 1e-6},
    "mu5-push6": {"mu_init": 1e-5, "bound_push": 1e-6, "bound_frac": 1e-6},
    "mu6-push6": {"mu_init": 1e-6, "bound_push": 1e-6, "bound_frac": 1e-6},
    # the linear algebra of each iteration (0.6.0): MUMPS's pivot tolerance, its ordering
    # (5 METIS, 7 automatic), and IPOPT's inertia test with curvature regularisation
    "pivtol8": {"mumps_pivtol": 1e-8},
    "metis": {"mumps_pivot_order": 5},
    "negcurv-no": {"neg_curv_test_reg": "no"},
    # the line search and the dual step of an iteration (0.7.0): most of a long warm step's
    # iterations are short, backtracked steps at the first barrier parameter
    "alpha-y-full": {"alpha_for_y": "full"},
    "alpha-y-min": {"alpha_for_y": "min-dual-infeas"},
    "soc-none": {"max_soc": 0},
    "watchdog-off": {"watchdog_shortened_iter_trigger": 0},
    "no-scaling": {"nlp_scaling_method": "none"},
    "soc-none-no-scaling": {"max_soc": 0, "nlp_scaling_method": "none"},
    # MUMPS's own scaling of the KKT matrix (0.8.0; about 2800 delayed pivots a factorisation
    # with the defaults): none, the row and column iterative one, and no permuting scaling
    "mumps-scaling-0": {"mumps_scaling": 0},
    "mumps-scaling-8": {"mumps_scaling": 8},
    "mumps-permuting-0": {"mumps_permuting_scaling": 0},
}


def stored(folder: Path):
    """Every record of the store: (section, wind) -> (point, cycle)."""
    roots = [p.parent for p in folder.glob("*/inputs.json")]
    if len(roots) != 1:
        sys.exit(f"{folder}: expected one store (a folder with inputs.json), found {len(roots)}")
    store = PointStore(folder, roots[0].name, PowerCurvePoint)
    records = {}
    for record in sorted(roots[0].glob("*/w_*/point.json")):
        section, wind = record.parent.parent.name, json.loads(record.read_text())["point"][
            "wind_speed_reference"]
        loaded = store.load(wind, section)
        if loaded is not None:
            records[(section, wind)] = loaded
    return records


def plain_steps(records, phases=("continuation",)):
    """The plain steps of ``phases``: (start cycle, target wind, stored point)."""
    by_digest = {cycle_digest(c): c for _, c in records.values() if c is not None}
    steps = []
    for (section, wind), (point, _) in sorted(records.items(), key=lambda kv: kv[0][1]):
        prov = point.provenance
        if (section.startswith("warm-from-") and prov.phase in phases and not prov.via
                and not prov.intervals and prov.origin_cycle in by_digest):
            steps.append((by_digest[prov.origin_cycle], wind, point))
    return steps


def extrapolated(earlier: CycleResult, later: CycleResult, wind_speed_reference: float
                 ) -> CycleResult:
    """The secant predictor of a continuation in wind: the optimum at ``wind_speed_reference``
    [m/s] predicted from two optima of one chain (``earlier`` at w0, ``later`` at w1, on one
    grid) by following the straight line through them in wind, point by point in normalised
    time t / T: each state, control, lambda and the period. A start for a warm solve, not a
    solution (its status is "predicted"; the rotation matrix is not re-orthonormalised).
    Measured and not adopted (docs/tuning.md): it is here for this benchmark only.

    Raises
    ------
    ValueError
        When the two are on different grids or at the same wind speed.
    """
    w0, w1 = earlier.wind_speed_reference, later.wind_speed_reference
    if earlier.grid != later.grid or np.size(earlier.time) != np.size(later.time):
        raise ValueError(f"cycles at {w0:g} and {w1:g} m/s: not on one grid")
    if abs(w1 - w0) < 1e-9:
        raise ValueError(f"cycles at {w0:g} and {w1:g} m/s: no secant between one wind speed")
    s = (float(wind_speed_reference) - w1) / (w1 - w0)

    def line(a, b):
        return {k: np.asarray(b[k], dtype=float) + s * (np.asarray(b[k], dtype=float)
                                                         - np.asarray(a[k], dtype=float))
                for k in b}

    period = later.period + s * (later.period - earlier.period)
    summary = CycleSummary(**{**CycleSummary.missing().as_dict(), "period": period,
                              "average_power_electrical": later.average_power + s * (
                                  later.average_power - earlier.average_power)})
    return CycleResult(
        wind_speed_reference=float(wind_speed_reference), status="predicted",
        message=later.message, steps=[], build_time=0.0, solve_time=0.0,
        time=np.asarray(later.time, dtype=float) / later.period * period,
        states=line(earlier.states, later.states), controls=line(earlier.controls,
                                                                 later.controls),
        algebraic=line(earlier.algebraic, later.algebraic), outputs={}, summary=summary,
        checks=None, grid=later.grid)


def predicted_steps(records):
    """The plain continuation and infill steps whose start is itself a stored step's cycle,
    from a predecessor on the same grid: (start, target wind, stored point, prediction)."""
    origin = {cycle_digest(c): point.provenance.origin_cycle for point, c in records.values()
              if c is not None}
    by_digest = {cycle_digest(c): c for _, c in records.values() if c is not None}
    steps = []
    for start, wind, point in plain_steps(records, ("continuation", "infill")):
        before = by_digest.get(origin.get(cycle_digest(start), ""))
        if before is not None and before.grid == start.grid and abs(
                before.wind_speed_reference - start.wind_speed_reference) > 1e-9:
            steps.append((start, wind, point, extrapolated(before, start, wind)))
    return steps


def predictor(args, limit):
    """Each step of :func:`predicted_steps` from its start and from its prediction."""
    steps = predicted_steps(stored(Path(args.store)))[::args.every][:args.limit]
    print(f"{len(steps)} steps with a predecessor in {args.store}; iteration limit {limit}")
    with futures.ProcessPoolExecutor(args.workers, initializer=limit_blas_threads) as pool:
        jobs = [(pool.submit(_replay, args.preset, "baseline", start, wind, limit),
                 pool.submit(_replay, args.preset, "baseline", guess, wind, limit))
                for start, wind, _, guess in steps]
        rows = [(a.result(), b.result()) for a, b in jobs]
    for name, k in (("from the start", 0), ("from the secant prediction", 1)):
        iterations = sum(r[k][1] for r in rows)
        seconds = sum(r[k][2] for r in rows)
        failed = sum(r[k][0] != "verified" for r in rows)
        print(f"{name:<28} {iterations:6d} iterations {seconds:7.1f} s  {failed} not verified "
              f"ratio {iterations / max(1, sum(r[0][1] for r in rows)):.2f}")
    for (start, wind, point, _), (a, b) in zip(steps, rows):
        print(f"    {start.wind_speed_reference:5.2f} -> {wind:5.2f} ({point.provenance.phase}) "
              f"start {a[0]:<10} {a[1]:4d} it {a[3] / 1e3:7.3f} kW | predicted {b[0]:<10} "
              f"{b[1]:4d} it {b[3] / 1e3:7.3f} kW  (stored {point.iterations} it)")


_SOLVER = {}


def _replay(preset, setting, start, wind, limit):
    key = (preset, setting)
    if key not in _SOLVER:
        _SOLVER.clear()
        _SOLVER[key] = CycleSolver(load_preset(preset), ipopt_options=SETTINGS[setting] or None)
    t = time.perf_counter()
    result = _SOLVER[key].warm(wind, start, fallback=False, max_iterations=limit)
    return (result.status, result.iterations, time.perf_counter() - t, result.average_power)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("store")
    parser.add_argument("--preset", default="ap2")
    parser.add_argument("--settings", nargs="+", default=list(SETTINGS), choices=list(SETTINGS))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--limit", type=int, default=None, help="replay the first N steps only")
    parser.add_argument("--every", type=int, default=1, help="replay every K-th step only")
    parser.add_argument("--predictor", action="store_true",
                        help="the steps from their start and from the secant prediction")
    args = parser.parse_args()
    if args.predictor:
        return predictor(args, SweepPolicy().continuation_iterations)
    steps = plain_steps(stored(Path(args.store)))[::args.every][:args.limit]
    limit = SweepPolicy().continuation_iterations
    print(f"{len(steps)} plain continuation steps from {args.store}; iteration limit {limit}")
    print(f"{'setting':<10} {'iterations':>10} {'seconds':>8} {'failed':>6} {'largest dP':>10} "
          f"{'ratio':>6}")
    baseline = None
    for setting in args.settings:
        with futures.ProcessPoolExecutor(args.workers, initializer=limit_blas_threads) as pool:
            jobs = [pool.submit(_replay, args.preset, setting, start, wind, limit)
                    for start, wind, _ in steps]
            rows = [job.result() for job in jobs]
        iterations = sum(r[1] for r in rows)
        seconds = sum(r[2] for r in rows)
        failed = sum(r[0] != "verified" for r in rows)
        dp = max((abs(r[3] / p.power - 1) for r, (_, _, p) in zip(rows, steps)
                  if r[0] == "verified" and p.verified), default=float("nan"))
        baseline = baseline or iterations
        print(f"{setting:<10} {iterations:10d} {seconds:8.0f} {failed:6d} {100 * dp:9.3f}% "
              f"{iterations / baseline:6.2f}", flush=True)
        for (start, wind, p), r in zip(steps, rows):
            print(f"    {start.wind_speed_reference:5.2f} -> {wind:5.2f}  {r[0]:<10} {r[1]:4d} it "
                  f"{r[2]:6.1f} s  {r[3] / 1e3:7.3f} kW (stored {p.power / 1e3:7.3f}, "
                  f"{p.iterations} it)")


if __name__ == "__main__":
    limit_blas_threads()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    main()
