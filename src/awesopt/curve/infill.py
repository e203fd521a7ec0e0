"""The infill of an adaptive grid: where reading the curve between two verified points could
cost more than the policy's ``grid_tolerance`` of the AEP, the interval's midpoint is solved,
warm-started from its neighbours; and the first of those solves made ahead, on a worker the
continuation leaves idle."""

from __future__ import annotations

from dataclasses import replace
from typing import Callable

import numpy as np

from awesopt.curve.candidates import Outcome, curve_reading
from awesopt.curve.driver import together
from awesopt.curve.execution import Request
from awesopt.curve.grid import WindGrid
from awesopt.curve.passes import Pass, Passes
from awesopt.curve.policy import SweepPolicy
from awesopt.curve.stepping import solve_key, warm_section
from awesopt.cycle.result import cycle_digest

#: An error estimate for the infill: ``errors(w, p)`` of a curve's verified points (wind speeds
#: [m/s] and powers [W], increasing) -> each interval's estimated interpolation error as a
#: fraction of the AEP [-] (:func:`awesopt.energy.aep.relative_interval_errors` makes one for
#: given wind resources).
IntervalErrors = Callable[[np.ndarray, np.ndarray], np.ndarray]

#: An infill midpoint: (its speed [m/s], the point below, the point above).
Midpoint = tuple[float, Outcome, Outcome]


def intervals_to_fill(wind_speeds, power, interval_errors: IntervalErrors,
                      policy: SweepPolicy = SweepPolicy()) -> list[int]:
    """The infill's rule: the indices i of the intervals [w_i, w_i+1] of a curve (verified
    points, increasing wind [m/s], power [W]) whose estimated error exceeds the policy's
    ``grid_tolerance`` times their share of the span, and that are longer than its
    ``finest_step``. Where no interval is chosen, the estimates of the intervals that could
    still be halved sum to at most ``grid_tolerance``."""
    w, p = np.asarray(wind_speeds, dtype=float), np.asarray(power, dtype=float)
    if w.size < 3:
        return []
    errors = np.asarray(interval_errors(w, p), dtype=float)
    h = np.diff(w)
    allowed = policy.grid_tolerance * h / (w[-1] - w[0])
    return [int(i) for i in np.flatnonzero((errors > allowed)
                                           & (h > policy.finest_step + 1e-9))]


def midpoints(curve: dict[float, Outcome], interval_errors: IntervalErrors, grid: WindGrid,
              policy: SweepPolicy) -> list[Midpoint]:
    """The infill's next midpoints (:func:`intervals_to_fill` on the verified points of
    ``curve``) that are feasible and not solved yet, in increasing wind."""
    verified = sorted((w, o) for w, o in curve.items() if o.verified)
    w = np.array([v for v, _ in verified])
    p = np.array([o.point.power for _, o in verified])
    chosen = []
    for i in intervals_to_fill(w, p, interval_errors, policy):
        mid = round(float(0.5 * (w[i] + w[i + 1])), 2)
        if mid not in curve and grid.feasible_at(mid):
            chosen.append((mid, verified[i][1], verified[i + 1][1]))
    return chosen


def infill_starts(below: Outcome, above: Outcome, one_family: bool = False) -> list[Outcome]:
    """An infill midpoint's first warm starts: both neighbours when their families differ;
    otherwise the one of more power (where the curve rises, the upper: docs/tuning.md).
    ``one_family``: the two are of one family whatever their names (two points from the base's
    neighbouring cycles, each named after its own speed)."""
    if not one_family and below.point.provenance.family != above.point.provenance.family:
        return [below, above]
    return [above if above.point.power >= below.point.power else below]


def infill_pass(the: Passes, chosen: list[Midpoint], curve: dict[float, Outcome]) -> Pass:
    """The infill's solves, all midpoints at once: each from its neighbours when they are of two
    families, otherwise from the neighbour of more power and, only where that fails, then from
    the other. A step that lands in another family is a jump only below the curve's reading
    there as well (:func:`~awesopt.curve.candidates.jumped`)."""
    firsts = [infill_starts(below, above, the.base_neighbours(below, above))
              for _, below, above in chosen]
    reading = curve_reading([o.point for o in curve.values()])   # for the jump test
    solved = yield from together([the.stepper.warm(o, mid, "infill", reading=reading)
                                  for (mid, _, _), starts in zip(chosen, firsts)
                                  for o in starts])
    outcomes, k = [], 0
    for starts in firsts:
        outcomes.append(solved[k: k + len(starts)])
        k += len(starts)
    retry = [i for i, (o, starts) in enumerate(zip(outcomes, firsts))
             if len(starts) == 1 and not o[0].verified]
    others = []
    for i in retry:                         # the neighbour not tried first
        _, below, above = chosen[i]
        others.append(below if firsts[i][0] is above else above)
    second = yield from together([the.stepper.warm(o, chosen[i][0], "infill", reading=reading)
                                  for i, o in zip(retry, others)])
    for i, outcome in zip(retry, second):
        outcomes[i] = [*outcomes[i], outcome]
    results = {}
    for (mid, _, _), tried in zip(chosen, outcomes):
        best = results[mid] = the.best(tried)
        the.ledger.report(best, best.point.status, all(o.resumed for o in tried))
    return results


class SolvesAhead:
    """The infill's first warm solves, made ahead on a worker that the continuation leaves idle
    (:func:`~awesopt.curve.driver.drive`'s ``ahead``): on each stretch of speeds that both
    continuation passes have passed, read as the infill will read the curve.

    Such a solve is wasted where the consistency pass then changes a neighbour, never wrong: a
    solve is a function of its start, speed, grid and iteration limit alone, and the infill
    takes it only as the very solve it asks for, so the curve is the one made without it. Only
    the speeds that both passes reach count (the better of two chains' optima): the consistency
    pass rarely changes those, often those one pass alone reaches (docs/tuning.md).

    Parameters
    ----------
    the : Passes
    interval_errors : IntervalErrors
    grid : WindGrid
    passed : dict of str -> dict of float -> Outcome
        Each continuation pass's point at each speed it has passed, filled as the passes run.
    """

    def __init__(self, the: Passes, interval_errors: IntervalErrors, grid: WindGrid,
                 passed: dict[str, dict[float, Outcome]], up: list[float], down: list[float]):
        self.the, self.interval_errors, self.grid = the, interval_errors, grid
        self.passed, self.up, self.down = passed, up, down
        self.looked: set[tuple] = set()      # the keys of solves already looked for

    def __call__(self) -> tuple[tuple, Request] | None:
        """The next solve to make ahead: (its key, its request), or None (none, or no more)."""
        the = self.the
        stretches: list[dict[float, Outcome]] = [{}]
        for w in self.grid.feasible:
            if (w in self.up and w in self.down and w in self.passed["up"]
                    and w in self.passed["down"]):
                stretches[-1][w] = the.best([self.passed["up"][w], self.passed["down"][w]])
            elif stretches[-1]:
                stretches.append({})
        request = Request(0.0, max_iterations=the.policy.continuation_iterations)  # the infill's
        ledger = the.ledger
        for stretch in stretches:
            for mid, below, above in midpoints(stretch, self.interval_errors, self.grid,
                                               the.policy):
                for start in infill_starts(below, above, the.base_neighbours(below, above)):
                    key = solve_key(mid, start.cycle, request)
                    if (key in the.stepper.solves or key in self.looked
                            or self.grid.closing(start.point.wind_speed_reference, mid)):
                        continue
                    self.looked.add(key)
                    if ledger.stored(warm_section(cycle_digest(start.cycle)), mid) is None:
                        return key, replace(request, wind=mid, warm_start=start.cycle)
        return None
