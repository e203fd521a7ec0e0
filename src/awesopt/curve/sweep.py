"""The power-curve sweep: find the families of optima, continue them across the wind speeds, and
make the curve a fixed point of warm starts from its neighbours.

The periodic OCP is non-convex: at one wind speed, optima of different stroke, period or pattern
differ by up to 15 % in power (measured on the AP2), and a chain of warm starts keeps to the
family it started in. The sweep therefore runs in five named phases (:meth:`Sweep.run`),
whose knobs (the names in ``code`` below) are those of one :class:`~awesopt.curve.policy.SweepPolicy`:

1. **search**: cold starts from a few generated guesses at anchor wind speeds (low, middle and
   high: the policy's ``anchors``). Each optimum found is classified (:mod:`awesopt.cycle.families`) and
   tabulated. The starts are all submitted at once, and the continuation does not wait for
   them all: a pass waits only for those at the anchor it reaches.
2. **continuation**: two passes, each a chain of warm starts over the grid: ``up`` from the
   lowest anchor to the highest speed, ``down`` from the highest anchor to the lowest. At each
   anchor the search's optima join as candidates, and each point of a pass keeps the best
   verified candidate (the chain's warm step or an anchor's cold optimum). A failed warm step is
   stopped at ``continuation_iterations`` and subdivided (halfway, up to ``max_halvings``
   times) before it counts as a miss; a step up that ends closer to the envelope's proved
   wind limit than it is long goes through its midpoint first, without the jump test (where
   the envelope closes the optimum falls steeply: :meth:`Sweep.closing`). After
   ``give_up_after`` consecutive misses a pass stops. A pass also follows runner-up families
   (``max_branches``), whose failed steps are not subdivided: the branch ends there. The curve
   takes, at each speed, the better of the two passes.
3. **consistency**: rounds of two passes over the curve (up and down again), each point
   warm-started from its neighbour's optimum on the curve; a point is replaced when that is
   better by more than ``improvement``. A warm start already made (from that exact cycle, in
   any phase) is not repeated, nor one back along a regular continuation step (the neighbour was
   warm-started from this very point in one plain step, so the step back returns to it).
   Rounds repeat until one changes nothing (at most ``max_rounds``): then no neighbour's
   optimum improves any point, the curve is a fixed point. A consistency warm start is not
   subdivided and stops after ``consistency_iterations``.
4. **infill** (an adaptive grid: only with an error estimate, ``interval_errors``): the curve
   is read between its points by a shape-preserving cubic for the AEP; where that reading could
   be off by more than ``grid_tolerance`` of the AEP (pro rata of the interval's length), the
   interval's midpoint is solved, warm-started from its neighbours, in rounds, down to
   intervals of ``finest_step`` (:meth:`Sweep.infill`). On the AP2, 1 m/s and the infill keep
   the AEP of the 0.5 m/s grid to 0.01 % with four fifths of its points (docs/tuning.md).
5. **refinement**: the feasible points still without a verified cycle are solved again on a
   grid of ``refinement`` times the intervals, from their own optimum and from the verified
   neighbour below (:meth:`Sweep.refinement`).

From a ``base`` (the verified cycles of another system's curve: a study case from its base
case's), phases 1 and 2 give way to one, **base**: every feasible speed is a warm solve from the
base's cycle at that speed or the nearest, all at once (a continuation in the design, not in
the wind: every point is independent); on an adaptive grid the base's own speeds (its infill's
midpoints) join the grid first, so the case's infill begins where the base's ended (one of
them that does not converge is left out). A speed that fails is continued from its nearest
converged neighbour below, then above (subdivided steps), and the consistency pass follows,
where a point is not from the base's cycle at its speed (between two points continued from
neighbouring cycles of the base, the base's curve being a fixed point, it warm-starts
nothing); only where a speed within the base's verified range has still failed (neither
converged nor proved infeasible by IPOPT) do the search and the continuation run, and the
curve takes the better at each speed (:meth:`Sweep.from_base`).

Determinism: the two passes of a phase never read each other's results (a pass's own
independent solves run at once, and it decides only when all are back), every decision depends
on iterations and powers only (no time limit decides: see ``Numerics.max_step_seconds``), and
the merge is a fixed rule. So the curve is the same with one worker or two, loaded or idle, and
after any interruption (every solve is stored the moment it ends, see :mod:`awesopt.curve.store`).

Solves run on a :class:`concurrent.futures.Executor` (:mod:`awesopt.curve.execution`): by
default, in this process for one worker and in a pool of forked processes for more (the built
problem is inherited, not rebuilt); any other executor (a Dask client's, for instance) can be
given. The candidates at a speed and the rule that picks among them are in
:mod:`awesopt.curve.candidates`.
"""


from __future__ import annotations

import concurrent.futures as futures
import contextlib
import math
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Callable, Generator

import numpy as np

from awesopt.config import Configuration
from awesopt.curve.candidates import (
    Cost,
    Outcome,
    best_of,
    continues,
    curve_reading,
    jumped,
    outcome_of,
    runners_up,
    without_cycle,
)
from awesopt.curve.execution import SOLVERS, InlineExecutor, Request, solve_request
from awesopt.curve.policy import SweepPolicy, anchor_speeds, placed_starts
from awesopt.curve.power_curve import (
    Alternative,
    CurveMeta,
    FamilyRow,
    PowerCurve,
    PowerCurvePoint,
    ProgressCallback,
    Provenance,
    SweepProgress,
    coarse_wind_speeds,
    default_wind_speeds,
    wind_speed_grid,
)
from awesopt.curve.store import PointStore, fingerprint
from awesopt.cycle.result import CycleResult, cycle_digest
from awesopt.cycle.solver import CycleSolver
from awesopt.cycle.summary import Grid
from awesopt.model.feasibility import highest_feasible_wind_speed, infeasibility
from awesopt.ocp.guess import GUESSES
from awesopt.runtime import process_pool, solving_workers

__all__ = ["IntervalErrors", "Sweep", "SweepPolicy", "anchor_speeds", "sweep"]

#: An error estimate for the infill: ``errors(w, p)`` of a curve's verified points (wind speeds
#: [m/s] and powers [W], increasing) -> each interval's estimated interpolation error as a
#: fraction of the AEP [-] (:func:`awesopt.energy.aep.relative_interval_errors` makes one for
#: given wind resources).
IntervalErrors = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass
class _Tally:
    """Where a sweep stands: steps done and planned in each phase begun (the search and the
    continuation run at once) and over the sweep."""

    phase: str = ""
    counts: dict[str, list[int]] = field(default_factory=dict)   # phase -> [done, total]
    finished: int = 0
    planned: int = 0

    def begin(self, phase: str, total: int) -> None:
        """A phase of ``total`` steps begins (those beyond the sweep's plan so far are added);
        steps are counted in it until another begins."""
        self.planned += max(0, total - (self.planned - self.finished))
        self.phase, self.counts[phase] = phase, [0, total]

    def step(self, phase: str) -> tuple[int, int]:
        """One step of ``phase`` done: its (done, total)."""
        count = self.counts[phase]
        count[0] += 1
        self.finished += 1
        return count[0], count[1]


class Sweep:
    """The power curve of one configuration over a grid of wind speeds (see the module notes).

    Parameters
    ----------
    configuration : Configuration
    speeds : array
        The grid [m/s] (sorted and rounded to 0.01 m/s here).
    policy : SweepPolicy
        The knobs of the search, the passes and the checks.
    store : path, optional
        Folder of the solved points (locked for the run; a rerun resumes); none: in memory.
    executor : concurrent.futures.Executor, optional
        Where the solves run; default: this process (``workers`` 1) or a pool of ``workers``.
    workers : int
        Processes of the default executor.
    solver : CycleSolver, optional
        A solver already built for this configuration (reused, and inherited by the workers).
    progress : callable, optional
        ``progress(step)`` after each step (:class:`~awesopt.curve.power_curve.SweepProgress`).
    interval_errors : callable, optional
        With it, the infill phase adds midpoints to ``speeds`` where this estimate asks
        (:data:`IntervalErrors`); without, the sweep solves ``speeds`` exactly.
    base : dict of float -> CycleResult, optional
        Verified cycles of another system's curve by wind speed, to start from (the module
        notes; part of the store key).

    Attributes
    ----------
    asked : numpy.ndarray
        The grid given [m/s] (part of the store key).
    speeds : numpy.ndarray
        The curve's speeds [m/s]: the grid given (from a ``base``, with ``interval_errors``,
        and the base's speeds within it) and, after :meth:`run`, the infill's.
    feasible : list of float
        The speeds of :attr:`speeds` where a cycle may exist [m/s].
    anchors : list of float
        Anchor speeds of the search on the grid [m/s].
    starts : list of (str, float)
        The search's cold starts: (guess name, anchor speed).
    timings : dict
        Seconds per phase, after :meth:`run`.
    """

    def __init__(self, configuration: Configuration, speeds, policy: SweepPolicy = SweepPolicy(),
                 store: str | Path | None = None, executor: futures.Executor | None = None,
                 workers: int = 1, solver: CycleSolver | None = None,
                 progress: ProgressCallback | None = None,
                 interval_errors: IntervalErrors | None = None,
                 base: dict[float, CycleResult] | None = None):
        if not (isinstance(workers, int) and workers >= 1):
            raise ValueError(f"workers = {workers!r}: must be an integer >= 1")
        self.configuration, self.policy = configuration, policy
        self.asked = self.speeds = wind_speed_grid(speeds)
        self.interval_errors = interval_errors
        self.system = configuration.system
        self.base = {float(w): outcome_of(float(w), c, Provenance("base", "given", family=(
            f"the base case at {float(w):g} m/s")), Cost())
            for w, c in sorted((base or {}).items()) if c.verified}
        if self.base and interval_errors is not None:
            # an adaptive grid from a base begins with the base's own (its infill's midpoints)
            inside = [w for w in self.base if self.asked[0] < w < self.asked[-1]
                      and infeasibility(self.system, w) is None]
            self.speeds = wind_speed_grid(sorted(set(self.asked.tolist()) | set(inside)))
        self.feasible = [float(w) for w in self.speeds if infeasibility(self.system, w) is None]
        self._limit = highest_feasible_wind_speed(self.system)
        self.anchors = sorted(anchor_speeds(self.feasible, policy).values())
        self.starts = placed_starts(self.feasible, policy)
        if self.feasible and not self.starts:
            raise ValueError(f"no start of the family search falls on the grid: starts "
                             f"{policy.starts!r}, anchors {policy.anchors!r}")
        self._store_folder, self._executor, self._workers = store, executor, workers
        self._solver, self.progress = solver, progress
        self.store: PointStore | None = None
        self.executor: futures.Executor | None = None
        self.timings: dict[str, float] = {}
        self._memo: dict[tuple, Outcome] = {}   # (speed, start digest, grid, once) -> warm solve
        # (speed, start digest, grid, iteration limit) -> one solve, a subdivided step's too: the
        # infill's midpoint from a neighbour is often a bridge the continuation already solved
        self._solves: dict[tuple, CycleResult | futures.Future] = {}
        # each continuation pass's point at each speed it has passed (for the infill's
        # speculative solves, :meth:`_speculated`), and the keys of solves already looked for
        self._passed: dict[str, dict[float, Outcome]] = {}
        self._looked: set[tuple] = set()
        self._all: dict[float, list[Outcome]] = {}   # every outcome at each speed
        self.found: dict[tuple[str, float], Outcome] = {}
        self._searching: dict[tuple[str, float], futures.Future] = {}   # cold starts submitted
        self._search_ends: list[float] = []          # when each ended [perf_counter s]
        self._tally = _Tally()

    @property
    def plan(self) -> dict:
        """What, beyond the configuration, decides the curve (part of the store key)."""
        plan = {"wind_speeds": self.asked.tolist(), "starts": [list(s) for s in self.starts],
                "guesses": {g: GUESSES[g] for g, _ in self.starts}, "policy": asdict(self.policy)}
        if self.base:
            plan["base"] = {f"{w:g}": cycle_digest(o.cycle) for w, o in self.base.items()}
        return plan

    # ---- the phases --------------------------------------------------------------------------
    def run(self) -> PowerCurve:
        """Search, continuation, consistency, refinement (with the store locked first, so a
        second sweep of the same store builds nothing); the curve with its families and phase
        timings."""
        key = fingerprint(self.configuration, self.plan)
        with contextlib.ExitStack() as stack:
            self._open(stack, key)
            curve, rounds = self._phases()
        points = [self._labelled(curve[float(w)]) for w in self.speeds]
        numerics = self.configuration.numerics
        return PowerCurve(points, cycles={w: o.cycle for w, o in curve.items()
                                          if o.cycle is not None},
                          meta=CurveMeta(Grid(numerics.intervals, numerics.degree),
                                         dict(self.timings), rounds, self.families(points),
                                         tuple(self.asked.tolist()),
                                         self.interval_errors is not None),
                          fingerprint=key)

    def _open(self, stack: contextlib.ExitStack, key: str) -> None:
        """The store (locked), this process's solver and the executor, for the run."""
        if self._store_folder is not None:
            self.store = stack.enter_context(PointStore(self._store_folder, key, PowerCurvePoint,
                                                        self.plan))
        parallel = self._executor is None and self._workers > 1 and bool(self.feasible)
        if self._solver is not None or parallel:
            # this process's solver, for its own solves and for the workers forked from it
            stack.enter_context(SOLVERS.lent(self.configuration, self._solver))
        self.executor = self._executor or (stack.enter_context(process_pool(self._workers))
                                           if parallel else InlineExecutor())

    def _timed(self, phase: str, run: Callable, *args):
        """``run(*args)``, its seconds added to :attr:`timings` under ``phase``."""
        t = time.perf_counter()
        value = run(*args)
        self.timings[phase] = self.timings.get(phase, 0.0) + time.perf_counter() - t
        return value

    def _phases(self) -> tuple[dict[float, Outcome], int]:
        if self.base:
            self._tally.planned = 3 * len(self.feasible)
            curve, rounds = self.from_base()
        else:
            up, down = self._pass_speeds()
            self._tally.planned = len(self.starts) + len(up) + len(down) + 2 * len(self.feasible)
            curve = self._search_and_continuation()
            curve, rounds = self._timed("consistency", self.consistency, curve)
        if self.interval_errors is not None:
            curve = self._timed("infill", self.infill, curve)
        curve = self._timed("refinement", self.refinement, curve)
        return curve, rounds

    def from_base(self) -> tuple[dict[float, Outcome], int]:
        """Phases 1 and 2 from a base (the module notes): the base phase, the failed speeds
        continued from their neighbours (:meth:`_repair_pass`), the consistency pass, and the
        search and the continuation where a speed within the base's verified range has failed
        after it (a point that converged, or that IPOPT proved infeasible, as a higher altitude
        floor makes the lowest speeds, asks for no fallback). A speed that is not on the grid
        asked for (one of the base's own, on an adaptive grid) is left out where its base solve
        did not converge: it is neither continued nor a reason for the fallback. Returns the
        curve and the consistency rounds run."""
        self._tally.begin("base", len(self.feasible))
        passes = self._timed("base", self._drive, {"base": self._base_pass()})
        curve = {w: passes["base"].get(w) or self._unattempted(w) for w in map(float, self.speeds)}
        asked = set(self.asked.tolist())
        # a speed only the base brought stays where it converged (else the infill decides)
        dropped = {w for w in self.feasible if w not in asked and not curve[w].converged}
        if dropped:
            curve = {w: o for w, o in curve.items() if w not in dropped}
            self.speeds = wind_speed_grid(sorted(curve))
            self.feasible = [w for w in self.feasible if w not in dropped]
        failed = [w for w in self.feasible if curve[w].point.status == "failed"]
        if failed:
            self._tally.begin("continuation", len(failed))
            repaired = self._timed("continuation", self._drive,
                                   {"repair": self._repair_pass(failed, curve)})
            curve.update(repaired["repair"])
        curve, rounds = self._timed("consistency", self.consistency, curve)
        low, high = min(self.base), max(self.base)
        if all(curve[w].point.status != "failed" for w in self.feasible if low <= w <= high):
            return curve, rounds
        cold = self._search_and_continuation()
        curve = {w: self._best([curve[w], cold[w]]) for w in curve}
        curve, more = self._timed("consistency", self.consistency, curve)
        return curve, rounds + more

    def _base_pass(self):
        """Every feasible speed from the base's cycle there or the nearest (ties: the lower),
        all at once (a generator of requests, see :meth:`_drive`)."""
        speeds = np.array(list(self.base))
        starts = [self.base[float(speeds[np.argmin(np.abs(speeds - w))])] for w in self.feasible]
        solved = yield from _together([self._warm(o, w, "base")
                                       for o, w in zip(starts, self.feasible)])
        for outcome in solved:
            self._report(outcome, outcome.point.status, outcome.resumed)
        return dict(zip(self.feasible, solved))

    def _repair_pass(self, failed: list[float], curve: dict[float, Outcome]):
        """The speeds the base phase failed, each continued from the nearest converged point
        below it (a continuation step: subdivided where it fails), and those still failed from
        the nearest above (a generator of requests, see :meth:`_drive`)."""
        results: dict[float, Outcome] = {}
        for order in (self.feasible, self.feasible[::-1]):
            previous = None
            for w in order:
                outcome = results.get(w, curve[w])
                if outcome.point.status == "failed" and w in failed and previous is not None:
                    (step,) = yield from _together([self._warm(previous, w, "continuation")])
                    outcome = results[w] = self._best([outcome, step])
                    self._report(outcome, outcome.point.status, step.resumed)
                previous = outcome if outcome.converged else previous
        return results

    def search(self) -> None:
        """Phase 1: a cold start from each (guess, anchor) of :attr:`starts`, all submitted at
        once (those stored are read back). It does not wait for them: a continuation pass takes
        an anchor's optima when it reaches the anchor (:meth:`_searched`), so the passes begin
        as soon as the starts at their first anchors are done, while the others still run.
        (In this process, one worker, each start is solved as it is submitted, and shown.)"""
        self._searching.clear()
        self._search_ends.clear()
        for guess, anchor in self.starts:
            saved = self._load(f"search-{guess}", anchor)
            if saved is not None:
                self.found[(guess, anchor)] = saved
                self._report(saved, saved.point.status, True, phase="search")
            else:
                future = self._submit(Request(anchor, guess=guess))
                future.add_done_callback(lambda _: self._search_ends.append(time.perf_counter()))
                self._searching[(guess, anchor)] = future
                if future.done() and future.exception() is None:    # solved in this process
                    self._take((guess, anchor), future.result())    # shown as it ends

    def _searched(self, w: float):
        """The search's optima at ``w`` (none where no start is), in the order of
        :attr:`starts`: a generator of requests (see :meth:`_drive`) that waits for the cold
        starts there still running."""
        starts = [start for start in self.starts if start[1] == w]
        running = [start for start in starts if start not in self.found]
        if running:
            results = yield [self._searching[start] for start in running]
            for start, result in zip(running, results):
                self._take(start, result)
        return [self.found[start] for start in starts]

    def _take(self, start: tuple[str, float], result: CycleResult) -> None:
        """A cold start's result, classified, stored and shown once (both passes may wait for
        the same one)."""
        if start in self.found:
            return
        guess, anchor = start
        cost = Cost()
        cost.add(result)
        outcome = outcome_of(anchor, result, Provenance(
            "search", "cold", family=f"{guess} at {anchor:g} m/s"), cost)
        self._save(f"search-{guess}", outcome)
        self.found[start] = outcome
        self._report(outcome, outcome.point.status, False, phase="search")

    def _search_and_continuation(self) -> dict[float, Outcome]:
        """Phases 1 and 2 together (the search's starts overlap the passes); their seconds are
        kept apart in :attr:`timings`: the search's until its last cold start ended."""
        start = time.perf_counter()
        up, down = self._pass_speeds()
        self._tally.begin("search", len(self.starts))
        self._tally.begin("continuation", len(up) + len(down))
        self.search()
        curve = self.continuation()
        search = max(self._search_ends, default=start) - start
        for phase, seconds in (("search", search),
                               ("continuation", time.perf_counter() - start - search)):
            self.timings[phase] = self.timings.get(phase, 0.0) + seconds
        return curve

    def continuation(self) -> dict[float, Outcome]:
        """Phase 2: the ``up`` and ``down`` passes, at once, with the search's optima (after
        :meth:`search`); at each speed the better one."""
        if not self.anchors:                   # no feasible speed: nothing to continue
            return {float(w): self._unattempted(float(w)) for w in self.speeds}
        up, down = self._pass_speeds()
        self._passed = {"up": {}, "down": {}}
        passes = self._drive({"up": self._continuation_pass(up, self._passed["up"]),
                              "down": self._continuation_pass(down, self._passed["down"])},
                             speculate=self._speculated)
        for start in self.starts:              # a start at an anchor no pass reached
            if start not in self.found:
                self._take(start, self._searching[start].result())
        self.found = {start: self.found[start] for start in self.starts}   # a fixed order
        curve = {}
        for w in map(float, self.speeds):
            candidates = [passes[name][w] for name in ("up", "down") if w in passes[name]]
            curve[w] = self._best(candidates) if candidates else self._unattempted(w)
        return curve

    def _pass_speeds(self) -> tuple[list[float], list[float]]:
        """The continuation's ``up`` speeds (from the lowest anchor) and ``down`` speeds (from the
        highest anchor down), both empty without an anchor."""
        if not self.anchors:
            return [], []
        lowest, highest = min(self.anchors), max(self.anchors)
        return ([w for w in self.feasible if w >= lowest],
                [w for w in self.feasible if w <= highest][::-1])

    def consistency(self, curve: dict[float, Outcome]) -> tuple[dict[float, Outcome], int]:
        """Phase 3: rounds of warm starts from each point's neighbours on the curve, until none
        improves a point (at most ``max_rounds``). Returns the curve and the rounds run."""
        for number in range(1, self.policy.max_rounds + 1):
            self._tally.begin("consistency", 2 * len(self.feasible))
            checks = self._drive({"up": self._consistency_pass(self.feasible, curve),
                                  "down": self._consistency_pass(self.feasible[::-1], curve)})
            changed = False
            for w in self.feasible:
                best = self._best([curve[w]] + [c[w] for c in checks.values() if w in c])
                if best is not curve[w]:
                    curve[w], changed = best, True
            if not changed:
                return curve, number
        return curve, self.policy.max_rounds

    def infill(self, curve: dict[float, Outcome]) -> dict[float, Outcome]:
        """Phase 4: midpoints where reading the curve between its points could cost more than
        the policy's ``grid_tolerance`` of the AEP, in rounds (at most ``infill_rounds``)
        until no interval asks for one (:meth:`midpoints`). Each midpoint's candidates are
        warm starts from its neighbours (continuation steps, subdivided where they fail: from
        both where they are of two families, else from the one of more power, and from the
        other only where that fails); the best is the point. The midpoints join
        :attr:`speeds`."""
        for _ in range(self.policy.infill_rounds):
            midpoints = self.midpoints(curve)
            if not midpoints:
                break
            self._tally.begin("infill", len(midpoints))
            passes = self._drive({"infill": self._infill_pass(midpoints, curve)})
            curve.update(passes["infill"])
            self.speeds = wind_speed_grid(sorted(curve))
            self.feasible = sorted(self.feasible + [w for w, _, _ in midpoints])
        return curve

    def midpoints(self, curve: dict[float, Outcome]) -> list[tuple[float, Outcome, Outcome]]:
        """The infill's next midpoints (:func:`intervals_to_fill` on the verified points of
        ``curve``) that are feasible and not solved yet: (midpoint [m/s], the point below, the
        point above), in increasing wind."""
        verified = sorted((w, o) for w, o in curve.items() if o.verified)
        w = np.array([v for v, _ in verified])
        p = np.array([o.point.power for _, o in verified])
        chosen = []
        for i in intervals_to_fill(w, p, self.interval_errors, self.policy):
            mid = round(float(0.5 * (w[i] + w[i + 1])), 2)
            if mid not in curve and infeasibility(self.system, mid) is None:
                chosen.append((mid, verified[i][1], verified[i + 1][1]))
        return chosen

    def _infill_pass(self, midpoints, curve):
        """The infill's solves (a generator of requests, see :meth:`_drive`), all midpoints at
        once: each from its neighbours when they are of two families, otherwise from the
        neighbour of more power and, only where that fails, then from the other. A step that
        lands in another family is a jump only below the curve's reading there as well
        (:func:`~awesopt.curve.candidates.jumped`)."""
        firsts = [_infill_starts(below, above, self._base_neighbours(below, above))
                  for _, below, above in midpoints]
        reading = curve_reading([o.point for o in curve.values()])   # for the jump test
        solved = yield from _together([self._warm(o, mid, "infill", reading=reading)
                                       for (mid, _, _), starts in zip(midpoints, firsts)
                                       for o in starts])
        outcomes, k = [], 0
        for starts in firsts:
            outcomes.append(solved[k: k + len(starts)])
            k += len(starts)
        retry = [i for i, (o, starts) in enumerate(zip(outcomes, firsts))
                 if len(starts) == 1 and not o[0].verified]
        others = []
        for i in retry:                         # the neighbour not tried first
            _, below, above = midpoints[i]
            others.append(below if firsts[i][0] is above else above)
        second = yield from _together([self._warm(o, midpoints[i][0], "infill",
                                                  reading=reading)
                                       for i, o in zip(retry, others)])
        for i, outcome in zip(retry, second):
            outcomes[i] = [*outcomes[i], outcome]
        results = {}
        for (mid, _, _), tried in zip(midpoints, outcomes):
            best = results[mid] = self._best(tried)
            self._report(best, best.point.status, all(o.resumed for o in tried))
        return results

    @property
    def refined_intervals(self) -> int:
        """Intervals of the refinement's grid (``refinement`` times the configuration's)."""
        return math.ceil(self.policy.refinement * self.configuration.numerics.intervals)

    def refinement(self, curve: dict[float, Outcome]) -> dict[float, Outcome]:
        """Phase 5: the feasible points the default grid did not verify, solved again on a grid
        of :attr:`refined_intervals`, in one pass up in wind.

        At each such speed the candidates are the point's own optimum (when it converged: its
        checks failed, typically the re-simulation between collocation points) and the warm
        start from the previous speed, where that is verified (refined or not); both are
        resampled onto the finer grid (:func:`awesopt.cycle.result.resample`). So a run of failed
        speeds beyond the last verified one is continued on the finer grid. A refined point
        replaces the curve's only if it ranks higher (verified over unverified)."""
        order = [w for w in self.feasible if not curve[w].verified]
        if not order:
            return curve
        self._tally.begin("refinement", len(order))
        passes = self._drive({"refinement": self._refine(order, curve)})
        for w, outcome in passes["refinement"].items():
            curve[w] = self._best([curve[w], outcome])
        return curve

    def _refine(self, order: list[float], curve: dict[float, Outcome]):
        """The refinement's pass (a generator of solve requests, see :meth:`_drive`): the refined
        outcome at each speed of ``order`` that had a start."""
        intervals = self.refined_intervals
        refined: dict[float, Outcome] = {}
        for number, w in enumerate(order, 1):
            i = self.feasible.index(w)
            previous = None
            if i > 0:
                below = self.feasible[i - 1]
                previous = refined.get(below) or curve[below]
                previous = previous if previous.verified else None
            starts = [o for o in (curve[w], previous) if o is not None and o.converged]
            if not starts:
                self._report(curve[w], "kept", False)
                continue
            outcomes = yield from _together([self._warm(o, w, "refinement", intervals=intervals)
                                             for o in starts])
            refined[w] = self._best(outcomes)
            better = self._best([curve[w], refined[w]]) is not curve[w]
            self._report(refined[w], "improved" if better else "no better",
                         all(o.resumed for o in outcomes))
        return refined


    # ---- the passes --------------------------------------------------------------------------
    def _continuation_pass(self, order: list[float], passed: dict[float, Outcome] | None = None
                           ) -> Generator[list[Request], list[CycleResult], dict[float, Outcome]]:
        """A chain of warm starts over ``order``, as a generator of solve requests (see
        :meth:`_drive`); returns the pass's point at each speed.

        The pass carries up to ``max_branches`` branches, each warm-started from its own
        previous point; at each speed the candidates are the branches' steps and, at an
        anchor, the search's optima there; the best is the pass's point, and the next best of
        another family within ``branch_margin`` of it stays a branch (so a family that loses at
        an anchor but wins further on is not dropped there). After ``give_up_after`` speeds in a
        row without a converged optimum the pass stops. An unverified optimum carries the
        chain: a check of its accuracy failed, not the solve (docs/tuning.md). ``passed``
        receives the pass's point at each speed as it is decided."""
        results: dict[float, Outcome] = {}
        passed = {} if passed is None else passed
        branches: list[Outcome] = []
        misses = 0
        for w in order:
            solved = yield from _together([self._warm(b, w, "continuation", subdivided=not i)
                                           for i, b in enumerate(branches)])
            candidates = solved + (yield from self._searched(w))
            if not candidates:
                results[w] = passed[w] = self._unattempted(w)
                self._report(results[w], results[w].point.status, False)
                misses += 1
                continue
            best = results[w] = passed[w] = self._best(candidates)
            self._report(best, best.point.status, bool(solved) and all(o.resumed for o in solved))
            misses = 0 if best.converged else misses + 1
            if misses >= self.policy.give_up_after:
                branches = []
            elif best.converged:
                branches = [best] + runners_up(best, candidates, self.policy)
        return results

    def _consistency_pass(self, order: list[float], curve: dict[float, Outcome]
                          ) -> Generator[list[Request], list[CycleResult], dict[float, Outcome]]:
        """One branch over ``order``: at each speed the candidates are the curve's point and the
        warm start from the pass's previous point (not repeated where the curve's point is a
        regular continuation step of that previous point, :func:`continues`, nor between two
        of the base phase's points that were neighbours in the base, :meth:`_base_neighbours`)."""
        results: dict[float, Outcome] = {}
        branches: list[Outcome] = []
        for w in order:
            steps = [self._warm(b, w, "consistency") for b in branches
                     if not continues(b, curve[w], self.policy)
                     and not self._base_neighbours(b, curve[w])]
            solved = yield from _together(steps)
            best = results[w] = self._best([curve[w]] + solved)
            self._report(best, "kept" if not solved else (
                "no better" if best is curve[w] else "improved"),
                bool(solved) and all(o.resumed for o in solved))
            branches = [best] if best.converged else []
        return results

    def _base_neighbours(self, neighbour: Outcome, point: Outcome) -> bool:
        """Whether a verified ``point`` and its converged ``neighbour`` both come from the base
        phase, each from the base's own cycle at its speed, and those two cycles are neighbours
        on the base's curve: the base's curve was a fixed point of the consistency pass, and
        the consistency pass skips the warm start between the two (on the AP2 with a 130 m
        altitude floor, 45 of its 47 warm starts were such, 396 solver seconds, and one of them
        improved a point, by 0.16 %: docs/tuning.md)."""
        a, b = neighbour.point, point.point
        if not (a.provenance.phase == b.provenance.phase == "base" and point.verified
                and neighbour.converged and a.provenance.origin == a.wind_speed_reference
                and b.provenance.origin == b.wind_speed_reference):
            return False
        low, high = sorted((a.wind_speed_reference, b.wind_speed_reference))
        return not any(low < w < high for w in self.base)

    def _warm(self, start: Outcome, w: float, phase: str, intervals: int = 0,
              subdivided: bool = True, reading=None):
        """The warm solve at ``w`` from ``start``'s cycle: from the memo when that exact start
        was solved at ``w`` (on the same grid) before, in any phase or run. In the continuation
        and the infill a step stops after ``continuation_iterations`` and a failed one is
        subdivided (:meth:`_step`), unless ``subdivided`` is false (a continuation pass's
        runner-up branch: on the AP2 curve the one such rescue cost 68 s and the branch never
        became the curve, docs/tuning.md); in the other phases not, and a consistency warm start
        stops after ``consistency_iterations``. ``intervals``: another grid. ``reading``: the
        curve read between its points, where it is known around ``w`` (an infill midpoint),
        for the jump test (:func:`~awesopt.curve.candidates.jumped`)."""
        digest = cycle_digest(start.cycle)
        stepping = phase in ("continuation", "infill")
        once = stepping and not subdivided           # its own record: it may end otherwise
        key = (w, digest, intervals, once)
        if key in self._memo:
            return self._memo[key]
        section = _warm_section(digest, intervals, once)
        outcome = self._load(section, w)
        if outcome is None:
            cost = Cost()
            limit = (self.policy.continuation_iterations if stepping else
                     {"consistency": self.policy.consistency_iterations,
                      "base": self.policy.continuation_iterations}.get(phase))
            result, via = yield from self._step(
                start.cycle, w, cost, depth=self.policy.max_halvings if once or not stepping
                else 0, request=Request(w, intervals=intervals, max_iterations=limit),
                reading=reading)
            outcome = outcome_of(w, result, Provenance(
                phase, "warm", start.point.wind_speed_reference, digest, via,
                start.point.provenance.family, intervals), cost)
            self._save(section, outcome)
        self._memo[key] = outcome
        return outcome

    def _step(self, start: CycleResult, target: float, cost: Cost, depth: int = 0,
              request: Request | None = None, reading=None, closing: bool | None = None):
        """Warm step from ``start`` to ``target``. Where it fails, or jumps
        (:func:`~awesopt.curve.candidates.jumped`), it is retried through the midpoint
        (recursively, ``max_halvings`` deep), and the better of the two routes is kept. A solve
        made before in this run (the same start, speed, grid and limit) is not repeated.

        A step up that ends closer to the envelope's proved wind limit than it is long
        (:meth:`closing`) goes through its midpoint first, and is solved directly only if that
        route fails; on its route the jump test is off. Where the envelope closes, the optimum
        changes fast and its power falls steeply: on the AP2 the step 20 -> 21 m/s (limit 21.33
        m/s) failed after its 250 iterations, and its legs through 20.5 m/s, which fall 12 and
        36 %, counted as jumps, whose retries (381 iterations) came back to the same optimum
        (914 iterations in all, against 285 for the two legs: docs/tuning.md).

        ``request``: the grid and iteration limit of the solves (their speed and start are set
        here); ``reading``: see :meth:`_warm`; ``closing``: set by a route's first step for its
        legs. Returns the result and the intermediate speeds of its route."""
        request = request or Request(target)
        if closing is None:
            closing = self.closing(start.wind_speed_reference, target)
        halving = depth < self.policy.max_halvings
        if closing and halving and depth == 0:          # the midpoint's route first
            routed = yield from self._halves(start, target, cost, depth, request, reading,
                                             closing, None)
            if routed is not None:
                return routed
        result = yield from self._solved(start, target, cost, request)
        if (result.verified and (closing or not jumped(start, result, self.policy, reading))
                or not halving or (closing and depth == 0)):
            return result, ()
        routed = yield from self._halves(start, target, cost, depth, request, reading, closing,
                                         result)
        return routed or (result, ())

    def _solved(self, start: CycleResult, target: float, cost: Cost, request: Request):
        """One warm solve of a step (see :meth:`_step`), from this run's solves if it was made."""
        key = _solve_key(target, start, request)
        result = self._solves.get(key)
        if result is None:
            result = yield replace(request, wind=target, warm_start=start)
        elif isinstance(result, futures.Future):      # submitted ahead (:meth:`_speculated`)
            result = yield result
        self._solves[key] = result
        cost.add(result)
        return result

    def _halves(self, start: CycleResult, target: float, cost: Cost, depth: int,
                request: Request, reading, closing: bool, result: CycleResult | None):
        """The route of a step through its midpoint (:meth:`_step`): the result and its
        intermediate speeds where both legs are verified and it beats the direct ``result``
        (None: not solved) by more than ``improvement``; otherwise None."""
        mid = round(0.5 * (start.wind_speed_reference + target), self.policy.midpoint_decimals)
        bridge, via_bridge = yield from self._step(start, mid, cost, depth + 1, request,
                                                   reading, closing)
        if not bridge.verified:
            return None
        retry, via_retry = yield from self._step(bridge, target, cost, depth + 1, request,
                                                 reading, closing)
        if retry.verified and (result is None or not result.verified or retry.average_power
                               > result.average_power
                               + self.policy.improvement * abs(result.average_power)):
            return retry, (*via_bridge, mid, *via_retry)
        return None

    def _speculated(self) -> tuple[tuple, Request] | None:
        """The next solve to make ahead on a worker that the continuation leaves idle (its last
        pass's chain, :meth:`_drive`): the first warm solve of an infill midpoint
        (:meth:`_infill_pass`: from the neighbour of more power, from both where their families
        differ) on each stretch of speeds that both passes have passed, read as the infill
        will read the curve. None: none (more).

        Such a solve is wasted where the consistency pass then changes a neighbour, never
        wrong: a solve is a function of its start, speed, grid and iteration limit alone, and
        the infill takes it only as the very solve it asks for, so the curve is the one made
        without it. Only the speeds that both passes reach count (the better of two chains'
        optima): on the AP2 the consistency pass changed none of them, but four of the five it
        reaches from the up pass alone (17 to 20 m/s). There the last pass's chain (4 m/s down
        to 1) runs alone for about a minute, and the infill's midpoints at 4.5 to 9.5 m/s fit in
        it (docs/tuning.md)."""
        if self.interval_errors is None or not self._passed:
            return None
        up, down = self._pass_speeds()
        stretches: list[dict[float, Outcome]] = [{}]
        for w in self.feasible:
            if w in up and w in down and w in self._passed["up"] and w in self._passed["down"]:
                stretches[-1][w] = self._best([self._passed["up"][w], self._passed["down"][w]])
            elif stretches[-1]:
                stretches.append({})
        request = Request(0.0, max_iterations=self.policy.continuation_iterations)  # the infill's
        for stretch in stretches:
            for mid, below, above in self.midpoints(stretch):
                for start in _infill_starts(below, above, self._base_neighbours(below, above)):
                    key = _solve_key(mid, start.cycle, request)
                    if (key in self._solves or key in self._looked
                            or self.closing(start.point.wind_speed_reference, mid)):
                        continue
                    self._looked.add(key)
                    if self.store is None or self.store.load(
                            mid, _warm_section(cycle_digest(start.cycle))) is None:
                        return key, replace(request, wind=mid, warm_start=start.cycle)
        return None

    def closing(self, origin: float, target: float) -> bool:
        """Whether a step from ``origin`` up to ``target`` [m/s] ends closer to the envelope's
        proved wind limit (:func:`~awesopt.model.feasibility.highest_feasible_wind_speed`) than
        it is long: where the envelope closes (:meth:`_step`)."""
        return target > origin and self._limit - target < target - origin

    def _drive(self, passes: dict[str, Generator], speculate: Callable | None = None
               ) -> dict[str, dict[float, Outcome]]:
        """Run the passes at once on the executor. A pass yields a list of solve requests (its
        independent solves, e.g. one per branch), or futures of solves already submitted (the
        search's, which two passes may wait for), and receives their results in the same order,
        once all are done; each receives its own results only, so their order of completion
        changes nothing. ``speculate``: where a worker would idle (the passes' solves and the
        search's fewer than the workers), it names a solve to make ahead, (key, request), or
        None; the solve joins this run's solves under its key (:meth:`_speculated`)."""
        results: dict[str, dict] = {}
        flight: dict[futures.Future, list[tuple[str, int]]] = {}
        waiting: dict[str, list] = {}
        ahead: set[futures.Future] = set()

        def top_up():
            while speculate is not None and self._workers > 1:
                searching = {f for f in self._searching.values() if not f.done()}
                if len(searching | ahead | set(flight)) >= self._workers:
                    return
                made = speculate()
                if made is None:
                    return
                key, request = made
                self._solves[key] = future = self._submit(request)
                ahead.add(future)

        def advance(name, value):
            try:
                requests = passes[name].send(value)
            except StopIteration as stop:
                results[name] = stop.value
                return
            waiting[name] = [None] * len(requests)
            for i, request in enumerate(requests):
                future = (request if isinstance(request, futures.Future)
                          else self._submit(request))
                flight.setdefault(future, []).append((name, i))

        for name in passes:
            advance(name, None)
        top_up()
        while flight:
            done, _ = futures.wait([*flight, *ahead], return_when=futures.FIRST_COMPLETED)
            ahead -= done
            ready = sorted(((slot, future) for future in done if future in flight
                            for slot in flight.pop(future)), key=lambda entry: entry[0])
            for (name, i), future in ready:
                waiting[name][i] = future.result()
                if all(r is not None for r in waiting[name]):
                    advance(name, waiting.pop(name))
            top_up()
        return results

    # ---- points ------------------------------------------------------------------------------
    def _submit(self, request: Request) -> futures.Future:
        return self.executor.submit(solve_request, self.configuration, request)

    def _unattempted(self, w: float) -> Outcome:
        reason = infeasibility(self.system, w)
        if reason is not None:
            return without_cycle(w, "infeasible", reason, Provenance("envelope", "none"))
        return without_cycle(w, "failed", "not attempted: no pass reached it (each stops after "
                             f"{self.policy.give_up_after} consecutive wind speeds without a "
                             "converged optimum)", Provenance("skipped", "none"))

    def _best(self, candidates: list[Outcome]) -> Outcome:
        return best_of(candidates, self.policy)

    def _labelled(self, outcome: Outcome) -> PowerCurvePoint:
        """The curve's point, with the best optimum of another family at its speed (if any)."""
        point = outcome.point
        others = [o for o in self._all.get(point.wind_speed_reference, [])
                  if o.verified and o.point.provenance.family != point.provenance.family]
        if not others or not point.verified:
            return point
        # ties by family name: the outcomes' order depends on when each pass got there
        other = max(others, key=lambda o: (o.point.power, o.point.provenance.family))
        return replace(point, alternative=Alternative(other.point.provenance.family,
                                                      other.point.power))

    def families(self, points: list[PowerCurvePoint]) -> list[FamilyRow]:
        """The search's optima: anchor, guess, features, and how many curve points descend from
        each."""
        rows = []
        for (guess, anchor), outcome in sorted(self.found.items(), key=lambda kv: (kv[0][1], kv[0][0])):
            p = outcome.point
            family = p.provenance.family
            rows.append(FamilyRow(
                family, anchor, guess, p.status, p.power if p.verified else math.nan,
                p.summary.period, p.summary.tether_length_min, p.summary.tether_length_max,
                p.strokes, p.winding,
                sum(q.verified and q.provenance.family == family for q in points)))
        return rows

    # ---- the store ---------------------------------------------------------------------------
    def _remember(self, outcome: Outcome) -> None:
        self._all.setdefault(outcome.point.wind_speed_reference, []).append(outcome)

    def _load(self, section: str, wind: float) -> Outcome | None:
        if self.store is None:
            return None
        saved = self.store.load(wind, section)
        if saved is None:
            return None
        outcome = Outcome(*saved, resumed=True)
        self._remember(outcome)
        return outcome

    def _save(self, section: str, outcome: Outcome) -> None:
        self._remember(outcome)
        if self.store is not None:
            self.store.save(outcome.point, outcome.cycle, section)

    def _report(self, outcome: Outcome, word: str, resumed: bool, phase: str = "") -> None:
        """One step of ``phase`` done (default: the phase begun last; the search's cold starts
        are reported during the continuation): counted, and shown (:class:`SweepProgress`)."""
        t = self._tally
        phase = phase or t.phase
        done, total = t.step(phase)
        if self.progress is not None:
            self.progress(SweepProgress(phase, done, total, t.finished, t.planned,
                                        outcome.point, word, resumed))


def _solve_key(target: float, start: CycleResult, request: Request) -> tuple:
    """The key of a run's warm solve (:meth:`Sweep._solved`): speed, start, grid and limit."""
    return (target, cycle_digest(start), request.intervals, request.max_iterations)


def _warm_section(digest: str, intervals: int = 0, once: bool = False) -> str:
    """The store's section of a warm solve's outcome from the cycle of ``digest``
    (:meth:`Sweep._warm`)."""
    return (f"warm-from-{digest}" + (f"-on-{intervals}" if intervals else "")
            + ("-once" if once else ""))


def _infill_starts(below: Outcome, above: Outcome, one_family: bool = False) -> list[Outcome]:
    """An infill midpoint's first warm starts: both neighbours when their families differ;
    otherwise the one of more power (where the curve rises, the upper), whose step measured
    within 0.03 % of the better of both at about a third of their cost (docs/tuning.md).
    ``one_family``: the two are of one family whatever their names (two points from the base's
    neighbouring cycles, each named after its own speed)."""
    if not one_family and below.point.provenance.family != above.point.provenance.family:
        return [below, above]
    return [above if above.point.power >= below.point.power else below]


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


def _together(steps: list[Generator]):
    """Drive several solve generators (each yielding one request at a time) in lock-step: yield
    the list of their pending requests, send each its result; return their return values in
    order. Independent solves then run at once on the executor."""
    values: list = [None] * len(steps)
    pending: dict[int, Request] = {}
    for i, step in enumerate(steps):
        try:
            pending[i] = next(step)
        except StopIteration as stop:
            values[i] = stop.value
    while pending:
        order = sorted(pending)
        answers = yield [pending[i] for i in order]
        pending = {}
        for i, answer in zip(order, answers):
            try:
                pending[i] = steps[i].send(answer)
            except StopIteration as stop:
                values[i] = stop.value
    return values


def sweep(configuration: Configuration, wind_speeds=None, store: str | Path | None = None,
          policy: SweepPolicy = SweepPolicy(), progress: ProgressCallback | None = None,
          solver: CycleSolver | None = None, workers: int | None = None,
          executor: futures.Executor | None = None,
          interval_errors: IntervalErrors | None = None,
          base: dict[float, CycleResult] | None = None) -> PowerCurve:
    """The power curve of ``configuration`` over ``wind_speeds`` [m/s].

    Parameters
    ----------
    configuration : Configuration
        System and numerics.
    wind_speeds : array, optional
        Reference-height wind speeds [m/s] (default :func:`default_wind_speeds`, or with
        ``interval_errors`` :func:`coarse_wind_speeds`).
    store : path, optional
        Folder for the solved points (resumable); none: kept in memory only.
    policy : SweepPolicy, optional
        The sweep's knobs: anchors and cold starts of the family search, iteration limits,
        margins (default: the one the AP2 curve was tuned with, docs/tuning.md).
    progress : callable, optional
        ``progress(step)`` after each step (:class:`awesopt.curve.power_curve.SweepProgress`):
        each cold start of the search, each point of a pass of the later phases.
    solver : CycleSolver, optional
        A solver already built for this configuration (it is reused in this process and, forked,
        by the workers).
    workers : int, optional
        Processes that solve: 1 (in this process) or more (a pool); by default the command
        line's, the cores up to 2 (:func:`awesopt.runtime.default_workers`).
    executor : concurrent.futures.Executor, optional
        Run the solves there instead (e.g. a Dask client's executor); ``workers`` is then unused.
    interval_errors : callable, optional
        An error estimate of the AEP's interpolation (:data:`IntervalErrors`): the infill then
        adds midpoints to the grid where it asks (an adaptive grid); without it, exactly the
        grid given is solved.
    base : dict of float -> CycleResult, optional
        Another system's verified cycles by wind speed (a study's base case's curve) to start
        every speed from instead of the search (the module notes).

    Returns
    -------
    PowerCurve
        With ``meta.families`` (the search's optima), ``meta.phases_s`` (seconds per phase) and
        each point's provenance and family.
    """
    workers = solving_workers(workers)
    if wind_speeds is None:
        wind_speeds = default_wind_speeds() if interval_errors is None else coarse_wind_speeds()
    return Sweep(configuration, wind_speeds, policy, store=store, executor=executor,
                 workers=workers, solver=solver, progress=progress,
                 interval_errors=interval_errors, base=base).run()
