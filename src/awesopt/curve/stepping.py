"""Warm steps: the solve at one wind speed from a neighbouring speed's cycle, remembered for the
run (the memo of warm solves, the solves made by their keys) and in the store, subdivided
through midpoints where a step fails or jumps to a worse family, and routed through its midpoint
first where it ends near the envelope's limit.

Each method that solves is a generator of solve requests: it yields a
:class:`~awesopt.curve.execution.Request` (or the future of one made ahead), receives its
result, and returns its outcome; :func:`awesopt.curve.driver.drive` runs such generators."""

from __future__ import annotations

import concurrent.futures as futures
from dataclasses import replace

from awesopt.curve.candidates import Cost, Outcome, jumped, outcome_of
from awesopt.curve.execution import Request
from awesopt.curve.grid import WindGrid
from awesopt.curve.ledger import Ledger
from awesopt.curve.policy import SweepPolicy
from awesopt.curve.power_curve import Provenance
from awesopt.cycle.result import CycleResult, cycle_digest

#: The phases whose warm steps are continuation steps: stopped at the policy's
#: ``continuation_iterations`` and subdivided where they fail.
STEPPING = ("continuation", "infill")


def solve_key(target: float, start: CycleResult, request: Request) -> tuple:
    """The key of a run's warm solve (:meth:`Stepper.solved`): speed, start, grid and limit."""
    return (target, cycle_digest(start), request.intervals, request.max_iterations)


def warm_section(digest: str, intervals: int = 0, once: bool = False) -> str:
    """The store's section of a warm solve's outcome from the cycle of ``digest``
    (:meth:`Stepper.warm`)."""
    return (f"warm-from-{digest}" + (f"-on-{intervals}" if intervals else "")
            + ("-once" if once else ""))


def iteration_limit(policy: SweepPolicy, phase: str) -> int | None:
    """The IPOPT iteration limit of a warm start of ``phase`` (None: the numerics')."""
    if phase in STEPPING or phase == "base":
        return policy.continuation_iterations
    return policy.consistency_iterations if phase == "consistency" else None


class Stepper:
    """The warm steps of one sweep.

    Parameters
    ----------
    policy : SweepPolicy
    grid : WindGrid
        For the envelope's limit (:meth:`WindGrid.closing`).
    ledger : Ledger
        Where outcomes are loaded from and saved to.
    """

    def __init__(self, policy: SweepPolicy, grid: WindGrid, ledger: Ledger):
        self.policy, self.grid, self.ledger = policy, grid, ledger
        self.memo: dict[tuple, Outcome] = {}   # (speed, start digest, grid, once) -> warm solve
        # solve_key -> one solve, a subdivided step's too (the infill's midpoint from a
        # neighbour is often a bridge the continuation already solved), or its future if made
        # ahead (:class:`awesopt.curve.infill.SolvesAhead`)
        self.solves: dict[tuple, CycleResult | futures.Future] = {}

    def warm(self, start: Outcome, w: float, phase: str, intervals: int = 0,
             subdivided: bool = True, reading=None):
        """The warm solve at ``w`` from ``start``'s cycle: from the memo when that exact start
        was solved at ``w`` (on the same grid) before, in any phase or run. In the continuation
        and the infill a step stops after ``continuation_iterations`` and a failed one is
        subdivided (:meth:`step`), unless ``subdivided`` is false (a continuation pass's
        runner-up branch: docs/tuning.md); in the other phases not, and a consistency warm
        start stops after ``consistency_iterations``. ``intervals``: another grid.
        ``reading``: the curve read between its points, where it is known around ``w`` (an
        infill midpoint), for the jump test (:func:`~awesopt.curve.candidates.jumped`)."""
        digest = cycle_digest(start.cycle)
        stepping = phase in STEPPING
        once = stepping and not subdivided           # its own record: it may end otherwise
        key = (w, digest, intervals, once)
        if key in self.memo:
            return self.memo[key]
        section = warm_section(digest, intervals, once)
        outcome = self.ledger.load(section, w)
        if outcome is None:
            cost = Cost()
            request = Request(w, intervals=intervals,
                              max_iterations=iteration_limit(self.policy, phase))
            depth = self.policy.max_halvings if once or not stepping else 0
            result, via = yield from self.step(start.cycle, w, cost, depth, request, reading)
            outcome = outcome_of(w, result, Provenance(
                phase, "warm", start.point.wind_speed_reference, digest, via,
                start.point.provenance.family, intervals), cost)
            self.ledger.save(section, outcome)
        self.memo[key] = outcome
        return outcome

    def step(self, start: CycleResult, target: float, cost: Cost, depth: int = 0,
             request: Request | None = None, reading=None, closing: bool | None = None):
        """Warm step from ``start`` to ``target``. Where it fails, or jumps
        (:func:`~awesopt.curve.candidates.jumped`), it is retried through the midpoint
        (recursively, ``max_halvings`` deep), and the better of the two routes is kept. A solve
        made before in this run (the same start, speed, grid and limit) is not repeated.

        A step up that ends closer to the envelope's proved wind limit than it is long
        (:meth:`WindGrid.closing`) goes through its midpoint first, and is solved directly only
        if that route fails; on its route the jump test is off: where the envelope closes the
        optimum's power falls steeply and its legs would count as jumps (docs/tuning.md).

        ``request``: the grid and iteration limit of the solves (their speed and start are set
        here); ``reading``: see :meth:`warm`; ``closing``: set by a route's first step for its
        legs. Returns the result and the intermediate speeds of its route."""
        request = request or Request(target)
        if closing is None:
            closing = self.grid.closing(start.wind_speed_reference, target)
        halving = depth < self.policy.max_halvings
        if closing and halving and depth == 0:          # the midpoint's route first
            routed = yield from self.halves(start, target, cost, depth, request, reading,
                                            closing, None)
            if routed is not None:
                return routed
        result = yield from self.solved(start, target, cost, request)
        if (result.verified and (closing or not jumped(start, result, self.policy, reading))
                or not halving or (closing and depth == 0)):
            return result, ()
        routed = yield from self.halves(start, target, cost, depth, request, reading, closing,
                                        result)
        return routed or (result, ())

    def solved(self, start: CycleResult, target: float, cost: Cost, request: Request):
        """One warm solve of a step (see :meth:`step`), from this run's solves if it was made."""
        key = solve_key(target, start, request)
        result = self.solves.get(key)
        if result is None:
            result = yield replace(request, wind=target, warm_start=start)
        elif isinstance(result, futures.Future):      # made ahead
            result = yield result
        self.solves[key] = result
        cost.add(result)
        return result

    def halves(self, start: CycleResult, target: float, cost: Cost, depth: int,
               request: Request, reading, closing: bool, result: CycleResult | None):
        """The route of a step through its midpoint (:meth:`step`): the result and its
        intermediate speeds where both legs are verified and it beats the direct ``result``
        (None: not solved) by more than ``improvement``; otherwise None."""
        mid = round(0.5 * (start.wind_speed_reference + target), self.policy.midpoint_decimals)
        bridge, via_bridge = yield from self.step(start, mid, cost, depth + 1, request,
                                                  reading, closing)
        if not bridge.verified:
            return None
        retry, via_retry = yield from self.step(bridge, target, cost, depth + 1, request,
                                                reading, closing)
        if retry.verified and (result is None or not result.verified or retry.average_power
                               > result.average_power
                               + self.policy.improvement * abs(result.average_power)):
            return retry, (*via_bridge, mid, *via_retry)
        return None
