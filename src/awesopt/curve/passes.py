"""The passes of a sweep over its wind speeds, each a generator of solve requests
(:func:`~awesopt.curve.driver.drive` runs them): the continuation's chains of warm starts, the
consistency pass from each point's neighbours, the base pass and the repair of its failures,
and the refinement on a finer grid. What each phase is for is said in :mod:`awesopt.curve.sweep`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Generator

from awesopt.curve.candidates import Outcome, best_of, continues, runners_up, without_cycle
from awesopt.curve.driver import together
from awesopt.curve.execution import Request
from awesopt.curve.grid import WindGrid
from awesopt.curve.ledger import Ledger
from awesopt.curve.policy import SweepPolicy
from awesopt.curve.power_curve import Provenance
from awesopt.curve.stepping import Stepper
from awesopt.cycle.result import CycleResult

#: A pass: yields lists of solve requests, receives their results, returns its point by speed.
Pass = Generator[list[Request], list[CycleResult], dict[float, Outcome]]


@dataclass(frozen=True)
class Passes:
    """What every pass of one sweep works with: its policy, its warm steps, its account, and the
    wind speeds of its base (none without one)."""

    policy: SweepPolicy
    stepper: Stepper
    ledger: Ledger
    base_speeds: tuple[float, ...] = ()

    def best(self, candidates: list[Outcome]) -> Outcome:
        """The best candidate (:func:`~awesopt.curve.candidates.best_of`)."""
        return best_of(candidates, self.policy)

    def base_neighbours(self, neighbour: Outcome, point: Outcome) -> bool:
        """Whether a verified ``point`` and its converged ``neighbour`` both come from the base
        phase, each from the base's own cycle at its speed, and those two cycles are neighbours
        on the base's curve: the base's curve was a fixed point of the consistency pass, so the
        consistency pass skips the warm start between the two (docs/tuning.md)."""
        a, b = neighbour.point, point.point
        if not (a.provenance.phase == b.provenance.phase == "base" and point.verified
                and neighbour.converged and a.provenance.origin == a.wind_speed_reference
                and b.provenance.origin == b.wind_speed_reference):
            return False
        low, high = sorted((a.wind_speed_reference, b.wind_speed_reference))
        return not any(low < w < high for w in self.base_speeds)


def unattempted(grid: WindGrid, w: float, policy: SweepPolicy) -> Outcome:
    """The point at ``w`` [m/s] that no pass solved: outside the envelope, or not reached."""
    reason = grid.reason(w)
    if reason is not None:
        return without_cycle(w, "infeasible", reason, Provenance("envelope", "none"))
    return without_cycle(w, "failed", "not attempted: no pass reached it (each stops after "
                         f"{policy.give_up_after} consecutive wind speeds without a "
                         "converged optimum)", Provenance("skipped", "none"))


def continuation_pass(the: Passes, order: list[float], searched, missing,
                      passed: dict[float, Outcome] | None = None) -> Pass:
    """A chain of warm starts over ``order``; the pass's point at each speed.

    The pass carries up to ``max_branches`` branches, each warm-started from its own previous
    point; at each speed the candidates are the branches' steps and, at an anchor, the search's
    optima there (``searched(w)``, :meth:`~awesopt.curve.search.FamilySearch.at`); the best is
    the pass's point, and the next best of another family within ``branch_margin`` of it stays
    a branch (so a family that loses at an anchor but wins further on is not dropped there).
    After ``give_up_after`` speeds in a row without a converged optimum the pass stops. An
    unverified optimum carries the chain: a check of its accuracy failed, not the solve
    (docs/tuning.md). ``missing(w)``: the point where there is no candidate. ``passed``
    receives the pass's point at each speed as it is decided."""
    results: dict[float, Outcome] = {}
    passed = {} if passed is None else passed
    branches: list[Outcome] = []
    misses = 0
    for w in order:
        solved = yield from together([the.stepper.warm(b, w, "continuation", subdivided=not i)
                                      for i, b in enumerate(branches)])
        candidates = solved + (yield from searched(w))
        if not candidates:
            results[w] = passed[w] = missing(w)
            the.ledger.report(results[w], results[w].point.status, False)
            misses += 1
            continue
        best = results[w] = passed[w] = the.best(candidates)
        the.ledger.report(best, best.point.status, bool(solved) and all(o.resumed for o in solved))
        misses = 0 if best.converged else misses + 1
        if misses >= the.policy.give_up_after:
            branches = []
        elif best.converged:
            branches = [best] + runners_up(best, candidates, the.policy)
    return results


def consistency_pass(the: Passes, order: list[float], curve: dict[float, Outcome]) -> Pass:
    """One branch over ``order``: at each speed the candidates are the curve's point and the
    warm start from the pass's previous point (not repeated where the curve's point is a
    regular continuation step of that previous point, :func:`continues`, nor between two of
    the base phase's points that were neighbours in the base, :meth:`Passes.base_neighbours`)."""
    results: dict[float, Outcome] = {}
    branches: list[Outcome] = []
    for w in order:
        steps = [the.stepper.warm(b, w, "consistency") for b in branches
                 if not continues(b, curve[w], the.policy)
                 and not the.base_neighbours(b, curve[w])]
        solved = yield from together(steps)
        best = results[w] = the.best([curve[w]] + solved)
        the.ledger.report(best, "kept" if not solved else (
            "no better" if best is curve[w] else "improved"),
            bool(solved) and all(o.resumed for o in solved))
        branches = [best] if best.converged else []
    return results


def base_passes(the: Passes, feasible: list[float], base: dict[float, Outcome]) -> dict[str, Pass]:
    """Every feasible speed from the base's cycle there or the nearest (ties: the lower): one
    pass a speed, by name, to be driven at once (:func:`~awesopt.curve.driver.drive`), so that
    each solve is stored the moment it ends, not when the last of them does."""
    speeds = list(base)
    return {f"base {i:04d}": _base_point(the, w, base[min(speeds, key=lambda s: abs(s - w))])
            for i, w in enumerate(feasible)}


def _base_point(the: Passes, w: float, start: Outcome) -> Pass:
    """The base phase at ``w`` [m/s], from the base's ``start``: {w: outcome}."""
    (outcome,) = yield from together([the.stepper.warm(start, w, "base")])
    the.ledger.report(outcome, outcome.point.status, outcome.resumed)
    return {w: outcome}


def repair_pass(the: Passes, feasible: list[float], failed: list[float],
                curve: dict[float, Outcome]) -> Pass:
    """The speeds the base phase ``failed``, each continued from the nearest converged point
    below it (a continuation step: subdivided where it fails), and those still failed from the
    nearest above."""
    results: dict[float, Outcome] = {}
    for order in (feasible, feasible[::-1]):
        previous = None
        for w in order:
            outcome = results.get(w, curve[w])
            if outcome.point.status == "failed" and w in failed and previous is not None:
                (step,) = yield from together([the.stepper.warm(previous, w, "continuation")])
                outcome = results[w] = the.best([outcome, step])
                the.ledger.report(outcome, outcome.point.status, step.resumed)
            previous = outcome if outcome.converged else previous
    return results


def refinement_pass(the: Passes, order: list[float], feasible: list[float],
                    curve: dict[float, Outcome], intervals: int) -> Pass:
    """The refined outcome at each speed of ``order`` that had a start, on a grid of
    ``intervals``: from the point's own optimum (where it converged) and from the previous
    feasible speed's point where that is verified (refined or not)."""
    refined: dict[float, Outcome] = {}
    for w in order:
        i = feasible.index(w)
        previous = None
        if i > 0:
            below = feasible[i - 1]
            previous = refined.get(below) or curve[below]
            previous = previous if previous.verified else None
        starts = [o for o in (curve[w], previous) if o is not None and o.converged]
        if not starts:
            the.ledger.report(curve[w], "kept", False)
            continue
        outcomes = yield from together([the.stepper.warm(o, w, "refinement", intervals=intervals)
                                        for o in starts])
        refined[w] = the.best(outcomes)
        better = the.best([curve[w], refined[w]]) is not curve[w]
        the.ledger.report(refined[w], "improved" if better else "no better",
                          all(o.resumed for o in outcomes))
    return refined
