"""Candidates for a point of the curve: a solve's outcome, the best-of rule that picks among
them, the runners-up a continuation pass keeps following, and when two are the same optimum or
one step jumped to a worse family."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PchipInterpolator

from awesopt.curve.policy import SweepPolicy
from awesopt.curve.power_curve import PowerCurvePoint, Provenance
from awesopt.cycle.families import features
from awesopt.cycle.ranking import best_index
from awesopt.cycle.result import CycleResult, cycle_digest
from awesopt.cycle.summary import CycleSummary


@dataclass
class Outcome:
    """A candidate point of one phase with its cycle (None without a converged one)."""

    point: PowerCurvePoint
    cycle: CycleResult | None
    resumed: bool = False

    @property
    def verified(self) -> bool:
        return self.point.verified

    @property
    def converged(self) -> bool:
        """A converged optimum (verified or not): it can carry a chain of warm starts."""
        return self.cycle is not None

    @property
    def rank(self) -> int:
        """2 verified, 1 converged but unverified, 0 without a cycle."""
        return 2 if self.verified else (1 if self.converged else 0)


@dataclass
class Cost:
    """What the solves behind one outcome cost."""

    iterations: int = 0
    seconds: float = 0.0

    def add(self, result: CycleResult) -> None:
        self.iterations += result.iterations
        self.seconds += result.solve_time


def outcome_of(wind: float, result: CycleResult, provenance: Provenance, cost: Cost) -> Outcome:
    """The candidate a solve gives at ``wind`` [m/s]: its point (status, reason, summary,
    family features) and, when it converged, its cycle."""
    if result.status in ("verified", "unverified"):
        status = result.status
        reason = "" if result.verified else "; ".join(result.checks.failures)
        summary = result.summary
        f = features(result)
        strokes, winding = f.strokes, f.winding
    else:
        last = result.steps[-1].status if result.steps else result.message
        status = "infeasible" if last == "Infeasible_Problem_Detected" else "failed"
        reason = (f"IPOPT: {last} (no periodic cycle within the envelope)"
                  if status == "infeasible" else result.message)
        summary, strokes, winding = CycleSummary.missing(), 0, 0
    point = PowerCurvePoint(wind, status, reason, provenance, summary, cost.iterations,
                            cost.seconds, strokes, winding)
    return Outcome(point, result if status in ("verified", "unverified") else None)


def without_cycle(wind: float, status: str, reason: str, provenance: Provenance) -> Outcome:
    """A point that no solve reached (outside the envelope, or skipped by every pass)."""
    return Outcome(PowerCurvePoint(wind, status, reason, provenance, CycleSummary.missing(), 0,
                                   0.0), None)


def best_of(candidates: list[Outcome], policy: SweepPolicy) -> Outcome:
    """The best candidate by the one rule (:func:`~awesopt.cycle.ranking.replaces`): verified
    before converged-but-unverified before failed; among equals the first, unless a later one
    has more power by more than the policy's ``improvement``."""
    return candidates[best_index([c.rank for c in candidates],
                                 [c.point.power for c in candidates], policy.improvement)]


def runners_up(best: Outcome, candidates: list[Outcome], policy: SweepPolicy) -> list[Outcome]:
    """Verified candidates of other optima than ``best`` within the policy's ``branch_margin``
    of its power, best first, at most ``max_branches - 1``."""
    floor = best.point.power - policy.branch_margin * abs(best.point.power)
    others: list[Outcome] = []
    for c in sorted(candidates, key=lambda c: -c.point.power if c.verified else math.inf):
        if not c.verified or c is best or c.point.power < floor:
            continue
        if any(same_optimum(c, o) for o in [best, *others]):
            continue
        others.append(c)
    return others[:policy.max_branches - 1]


def same_optimum(a: Outcome, b: Outcome) -> bool:
    """Whether two verified outcomes are the same optimum (to 1e-4 in power, same family)."""
    return (abs(a.point.power - b.point.power) <= 1e-4 * abs(b.point.power)
            and features(a.cycle).same_family(features(b.cycle)))


def jumped(start: CycleResult, result: CycleResult, policy: SweepPolicy,
           reading: Callable[[float], float] | None = None) -> bool:
    """Whether a verified warm step up in wind landed in another family with less power than
    expected by more than the policy's ``jump_drop``: a jump to a worse family, which a smaller
    step may avoid (docs/tuning.md). Power falls naturally with the wind below rated, and a
    family's features drift at low wind, so only this case is retried.

    The power expected is the start's, or where the curve around the speed is known (an
    infill midpoint: ``reading``, the curve read between its points, :func:`curve_reading`) the
    lower of the start's and the reading's: where the curve falls steeply (before cut-out) it
    falls between its points too (docs/tuning.md)."""
    expected = start.average_power
    if reading is not None:
        expected = min(expected, float(reading(result.wind_speed_reference)))
    return (result.wind_speed_reference > start.wind_speed_reference
            and result.average_power < expected - policy.jump_drop * abs(expected)
            and not features(result).same_family(features(start)))


def curve_reading(points: list[PowerCurvePoint]) -> Callable[[float], float]:
    """The curve of the verified ``points`` read between them [m/s -> W]: the shape-preserving
    cubic (monotone between monotone points, no overshoot at a knee or before cut-out), the one
    the AEP reads a curve with (:data:`awesopt.energy.aep.INTERPOLATIONS`)."""
    verified = sorted((p.wind_speed_reference, p.power) for p in points if p.verified)
    return PchipInterpolator(*np.array(verified).T)


def continues(neighbour: Outcome, point: Outcome, policy: SweepPolicy) -> bool:
    """Whether ``neighbour`` is a regular continuation step of ``point``: warm-started from
    ``point``'s very cycle in one plain step (not subdivided, and no jump: :func:`jumped`).
    A warm start back from it then returns to ``point``'s optimum, or fails:
    so the consistency pass skips it. The family's features are not asked: at low wind they
    drift along one chain (strokes, winding and period change from one speed to the next)
    (docs/tuning.md)."""
    return (point.verified and neighbour.converged and not neighbour.point.provenance.via
            and neighbour.point.provenance.origin_cycle == cycle_digest(point.cycle)
            and not jumped(point.cycle, neighbour.cycle, policy))
