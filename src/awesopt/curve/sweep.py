"""The power-curve sweep: find the families of optima, continue them across the wind speeds, and
make the curve a fixed point of warm starts from its neighbours.

The periodic OCP is non-convex: at one wind speed, optima of different stroke, period or pattern
differ by up to 15 % in power on the AP2, and a chain of warm starts keeps to the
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
   the envelope closes the optimum falls steeply: :meth:`~awesopt.curve.grid.WindGrid.closing`). After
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
   intervals of ``finest_step`` (:meth:`Sweep.infill`).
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
nothing). A continuation in the design keeps each speed's family, so it cannot see a family the
change of design makes the best: the family search's cold starts therefore run beside the base
phase (``SweepPolicy.base_search``), and where one of them lands more than
``SweepPolicy.base_margin`` above the curve at its anchor, or where a speed within the base's
verified range has still failed (neither converged nor proved infeasible by IPOPT), the case's
own continuation from the search runs, and the curve takes the better at each speed
(:meth:`Sweep.from_base`). Given the base's own search optima too (``base_families``: a site's
profiles from its first), the search beside carries each of them by one warm solve instead of
its cold starts (:mod:`~awesopt.curve.search`).

Determinism: the two passes of a phase never read each other's results (a pass's own
independent solves run at once, and it decides only when all are back), every decision depends
on iterations and powers only (no time limit decides: see ``Numerics.max_step_seconds``), and
the merge is a fixed rule. So the curve is the same with one worker or two, loaded or idle, and
after any interruption (:mod:`awesopt.curve.store`): a solve is stored when its pass has it
back, which for a base phase's speed and a cold start is the moment it ends, and for a
pass's solves made at once (a continuation's branches, a round of the infill's midpoints) the
moment the last of them ends.

Solves run on a :class:`concurrent.futures.Executor` (:mod:`awesopt.curve.execution`): by
default, in this process for one worker and in a pool of forked processes for more (the built
problem is inherited, not rebuilt); any other executor (a Dask client's, for instance) can be
given.

The roles, one module each: the wind speeds (:mod:`~awesopt.curve.grid`), the family search
(:mod:`~awesopt.curve.search`), the passes (:mod:`~awesopt.curve.passes`) and the infill
(:mod:`~awesopt.curve.infill`), their warm steps (:mod:`~awesopt.curve.stepping`), the scheduler
that runs passes at once (:mod:`~awesopt.curve.driver`), the account of steps, outcomes and
families (:mod:`~awesopt.curve.ledger`), the candidates at a speed and the rule that picks among
them (:mod:`~awesopt.curve.candidates`). This module keeps the order of the phases, the
orchestration from a base, and the merges.
"""


from __future__ import annotations

import contextlib
import math
import time
from dataclasses import asdict
from typing import Callable


from awesopt.config import Configuration
from awesopt.curve import passes
from awesopt.curve.cache import UserCache
from awesopt.curve.candidates import Cost, Outcome, outcome_of
from awesopt.curve.driver import drive
from awesopt.curve.execution import SOLVERS, InlineExecutor, Request, RunSetup, solve_request
from awesopt.curve.grid import WindGrid, coarse_wind_speeds, default_wind_speeds
from awesopt.curve.infill import IntervalErrors, SolvesAhead, infill_pass, midpoints
from awesopt.curve.ledger import Ledger, family_rows
from awesopt.curve.policy import SweepPolicy, anchor_speeds, placed_starts
from awesopt.curve.power_curve import CurveMeta, PowerCurve, PowerCurvePoint, Provenance
from awesopt.curve.search import FamilySearch, below_the_search, search_optima_taken
from awesopt.curve.stepping import Stepper
from awesopt.curve.store import PointStore, fingerprint
from awesopt.cycle.result import CycleResult, cycle_digest
from awesopt.cycle.seeds import SEED
from awesopt.cycle.summary import Grid
from awesopt.ocp.guess import GUESSES
from awesopt.runtime import process_pool, solving_workers

__all__ = ["IntervalErrors", "RunSetup", "Sweep", "SweepPolicy", "anchor_speeds", "sweep"]

#: A curve in the making: the outcome at each wind speed [m/s].
Curve = dict[float, Outcome]


def based_on(wind_speed: float, cycle: CycleResult) -> str:
    """What a point from a base started from, in words: a shipped curve's optimum (a site's
    first profile, :func:`awesopt.cycle.seeds.moved_seeds`) or the base case's cycle."""
    if cycle.message == SEED:
        return f"the shipped curve at {cycle.wind_speed_reference:g} m/s"
    return f"the base case at {float(wind_speed):g} m/s"


class Sweep:
    """The power curve of one configuration over a grid of wind speeds (see the module notes).

    Parameters
    ----------
    configuration : Configuration
    speeds : array
        The grid [m/s] (sorted and rounded to 0.01 m/s here).
    policy : SweepPolicy
        The knobs of the search, the passes and the checks.
    setup : RunSetup
        Where and how it runs: the store, the executor or the workers, a solver, the progress.
    interval_errors : callable, optional
        With it, the infill phase adds midpoints to ``speeds`` where this estimate asks
        (:data:`~awesopt.curve.infill.IntervalErrors`); without, the sweep solves ``speeds``
        exactly.
    base : dict of float -> CycleResult, optional
        Verified cycles of another system's curve by wind speed, to start from (the module
        notes; part of the store key).
    base_families : dict of (str, float) -> CycleResult, optional
        With ``base``, that system's family search's converged optima by start (guess, anchor
        speed [m/s]): the search beside the base phase carries each of them here by one warm
        solve instead of its cold starts (:func:`~awesopt.curve.search.carried_starts`; part
        of the store key).

    Attributes
    ----------
    grid : WindGrid
        The wind speeds: asked, solved, feasible (after :meth:`run`, with the infill's).
    anchors : list of float
        Anchor speeds of the search on the grid [m/s].
    starts : list of (str, float)
        The search's cold starts: (guess name, anchor speed).
    timings : dict
        Seconds per phase, after :meth:`run`.
    """

    def __init__(self, configuration: Configuration, speeds, policy: SweepPolicy = SweepPolicy(),
                 setup: RunSetup = RunSetup(), interval_errors: IntervalErrors | None = None,
                 base: dict[float, CycleResult] | None = None,
                 base_families: dict[tuple[str, float], CycleResult] | None = None):
        self.configuration, self.policy, self.setup = configuration, policy, setup.checked()
        self.interval_errors = interval_errors
        self.base = {float(w): outcome_of(float(w), c, Provenance("base", "given",
                                                                  family=based_on(w, c)), Cost())
                     for w, c in sorted((base or {}).items()) if c.verified}
        # an adaptive grid from a base begins with the base's own speeds (its infill's midpoints)
        self.grid = WindGrid.of(configuration.system, speeds,
                                self.base if interval_errors is not None else ())
        self.anchors = sorted(anchor_speeds(list(self.grid.feasible), policy).values())
        self.starts = placed_starts(list(self.grid.feasible), policy)
        if self.grid.feasible and not self.starts:
            raise ValueError(f"no start of the family search falls on the grid: starts "
                             f"{policy.starts!r}, anchors {policy.anchors!r}")
        self.timings: dict[str, float] = {}
        self.ledger = Ledger(setup.progress)
        self.stepper = Stepper(policy, self.grid, self.ledger)
        self.the = passes.Passes(policy, self.stepper, self.ledger, tuple(self.base))
        self.search = FamilySearch.of(self.starts, self.ledger, policy, self.base,
                                      base_families if self.base else None)
        self.starts = self.search.starts          # with carried ones, those the base converged
        self.executor = None

    @property
    def feasible(self) -> list[float]:
        """The speeds of the grid where a cycle may exist [m/s]."""
        return list(self.grid.feasible)

    @property
    def plan(self) -> dict:
        """What, beyond the configuration, decides the curve (part of the store key)."""
        policy = asdict(self.policy)
        if not self.base:                   # the base's knobs decide nothing without one
            policy = {k: v for k, v in policy.items() if not k.startswith("base_")}
        plan = {"wind_speeds": list(self.grid.asked), "starts": [list(s) for s in self.starts],
                "guesses": {g: GUESSES[g].as_dict() for g, _ in self.starts},
                "policy": policy}
        if self.base:
            plan["base"] = {f"{w:g}": cycle_digest(o.cycle) for w, o in self.base.items()}
        if self.search.carried:
            plan["base_families"] = {f"{g} at {a:g}": cycle_digest(c)
                                     for (g, a), c in self.search.carried.items()}
        return plan

    # ---- the phases --------------------------------------------------------------------------
    def run(self) -> PowerCurve:
        """Search, continuation, consistency, infill, refinement (with the store locked first,
        so a second sweep of the same store builds nothing); the curve with its families and
        phase timings."""
        key = fingerprint(self.configuration, self.plan)
        with contextlib.ExitStack() as stack:
            self._open(stack, key)
            curve, rounds = self._phases()
        points = [self.ledger.labelled(curve[w]) for w in self.grid.speeds]
        numerics = self.configuration.numerics
        return PowerCurve(points, cycles={w: o.cycle for w, o in curve.items()
                                          if o.cycle is not None},
                          search_cycles={s: o.cycle for s, o in self.search.found.items()
                                         if o.cycle is not None},
                          meta=CurveMeta(Grid(numerics.intervals, numerics.degree),
                                         dict(self.timings), rounds,
                                         family_rows(self.search.found, points),
                                         self.grid.asked, self.interval_errors is not None),
                          fingerprint=key)

    def _open(self, stack: contextlib.ExitStack, key: str) -> None:
        """The store (locked), this process's solver and the executor, for the run."""
        setup = self.setup
        if setup.store is not None:
            self.ledger.store = stack.enter_context(PointStore(setup.store, key, PowerCurvePoint,
                                                               self.plan))
            self.ledger.cache = UserCache.open(key, PowerCurvePoint, self.plan,
                                               beside=self.ledger.store.root)
            if self.ledger.cache is not None:
                stack.callback(self.ledger.cache.close)
        parallel = setup.executor is None and setup.workers > 1 and bool(self.grid.feasible)
        if setup.solver is not None or parallel:
            # this process's solver, for its own solves and for the workers forked from it
            stack.enter_context(SOLVERS.lent(self.configuration, setup.solver))
        self.executor = setup.executor or (stack.enter_context(process_pool(setup.workers))
                                           if parallel else InlineExecutor())

    def _timed(self, phase: str, run: Callable, *args):
        """``run(*args)``, its seconds added to :attr:`timings` under ``phase``."""
        t = time.perf_counter()
        value = run(*args)
        self.timings[phase] = self.timings.get(phase, 0.0) + time.perf_counter() - t
        return value

    def _drive(self, named: dict, ahead=None) -> dict[str, Curve]:
        """The passes ``named`` run at once on the executor (:func:`~awesopt.curve.driver.drive`)."""
        return drive(named, self._submit, self.setup.workers, self.search.in_flight, ahead,
                     self.stepper.solves, self.search.collect)

    def _submit(self, request: Request):
        return self.executor.submit(solve_request, self.configuration, request)

    def _phases(self) -> tuple[Curve, int]:
        if self.base:
            self.ledger.tally.planned = (3 * len(self.grid.feasible)
                                         + (len(self.starts) if self.policy.base_search else 0))
            curve, rounds = self.from_base()
        else:
            up, down = self.grid.passes(self.anchors)
            self.ledger.tally.planned = (len(self.starts) + len(up) + len(down)
                                         + 2 * len(self.grid.feasible))
            curve = self._search_and_continuation()
            curve, rounds = self._timed("consistency", self.consistency, curve)
        if self.interval_errors is not None:
            curve = self._timed("infill", self.infill, curve)
        curve = self._timed("refinement", self.refinement, curve)
        return curve, rounds

    def from_base(self) -> tuple[Curve, int]:
        """Phases 1 and 2 from a base (the module notes): the base phase, the failed speeds
        continued from their neighbours (:func:`~awesopt.curve.passes.repair_pass`), the
        consistency pass, and the search and the continuation where a speed within the base's
        verified range has failed after it (a point that converged, or that IPOPT proved
        infeasible, as a higher altitude floor makes the lowest speeds, asks for no fallback).
        A speed that is not on the grid asked for (one of the base's own, on an adaptive grid)
        is left out where its base solve did not converge: it is neither continued nor a reason
        for the fallback. Returns the curve and the consistency rounds run."""
        feasible = self.feasible
        checked = self.policy.base_search and bool(self.starts)
        started = time.perf_counter()
        if checked:                                  # the search's starts, beside the base
            self.ledger.begin("search", len(self.starts) - len(self.search.later))
            self.search.start(self._submit, everything=False)
        self.ledger.begin("base", len(feasible))
        solved = {w: o for point in self._timed(
            "base", self._drive, passes.base_passes(self.the, feasible, self.base)).values()
            for w, o in point.items()}
        curve = {w: solved.get(w) or self._unattempted(w) for w in self.grid.speeds}
        # a speed only the base brought stays where it converged (else the infill decides)
        dropped = {w for w in feasible if w not in self.grid.asked and not curve[w].converged}
        if dropped:
            curve = {w: o for w, o in curve.items() if w not in dropped}
            self.grid = self.grid.without(dropped)
        failed = [w for w in self.grid.feasible if curve[w].point.status == "failed"]
        if failed:
            self.ledger.begin("continuation", len(failed))
            repaired = self._timed("continuation", self._drive, {"repair": passes.repair_pass(
                self.the, self.feasible, failed, curve)})
            curve.update(repaired["repair"])
        curve, rounds = self._timed("consistency", self.consistency, curve)
        low, high = min(self.base), max(self.base)
        failed = any(curve[w].point.status == "failed" for w in self.grid.feasible
                     if low <= w <= high)
        below = []
        if checked:                     # every cold start back: how the curve stands to them
            self.search.finish()
            self.timings["search"] = self.search.seconds(started)
            below = below_the_search(self.search.found, curve, self.policy.base_margin)
        if not failed and not below:
            if checked:                 # within the margin: the better at each anchor, kept
                taken = search_optima_taken(self.search.found, curve, self.the.best)
                if taken is not curve:
                    curve, more = self._timed("consistency", self.consistency, taken)
                    rounds += more
            return curve, rounds
        cold = self._search_and_continuation()
        curve = {w: self.the.best([curve[w], cold[w]]) for w in curve}
        curve, more = self._timed("consistency", self.consistency, curve)
        return curve, rounds + more

    def _search_and_continuation(self) -> Curve:
        """Phases 1 and 2 together (the search's starts overlap the passes); their seconds are
        kept apart in :attr:`timings`: the search's until its last cold start ended."""
        start = time.perf_counter()
        up, down = self.grid.passes(self.anchors)
        self.ledger.begin("search", len(self.starts))
        self.ledger.begin("continuation", len(up) + len(down))
        self.search.start(self._submit)
        curve = self.continuation()
        search = self.search.seconds(start)
        for phase, seconds in (("search", search),
                               ("continuation", time.perf_counter() - start - search)):
            self.timings[phase] = self.timings.get(phase, 0.0) + seconds
        return curve

    def continuation(self) -> Curve:
        """Phase 2: the ``up`` and ``down`` passes, at once, with the search's optima (after
        :meth:`FamilySearch.start`); at each speed the better one."""
        if not self.anchors:                   # no feasible speed: nothing to continue
            return {w: self._unattempted(w) for w in self.grid.speeds}
        up, down = self.grid.passes(self.anchors)
        passed: dict[str, Curve] = {"up": {}, "down": {}}
        ahead = (SolvesAhead(self.the, self.interval_errors, self.grid, passed, up, down)
                 if self.interval_errors is not None and self.setup.ahead else None)
        chains = self._drive({
            name: passes.continuation_pass(self.the, order, self.search.at, self._unattempted,
                                           passed[name])
            for name, order in (("up", up), ("down", down))}, ahead)
        self.search.finish()
        curve = {}
        for w in self.grid.speeds:
            candidates = [chains[name][w] for name in ("up", "down") if w in chains[name]]
            curve[w] = self.the.best(candidates) if candidates else self._unattempted(w)
        return curve

    def consistency(self, curve: Curve) -> tuple[Curve, int]:
        """Phase 3: rounds of warm starts from each point's neighbours on the curve, until none
        improves a point (at most ``max_rounds``). Returns the curve and the rounds run."""
        feasible = self.feasible
        for number in range(1, self.policy.max_rounds + 1):
            self.ledger.begin("consistency", 2 * len(feasible))
            checks = self._drive({"up": passes.consistency_pass(self.the, feasible, curve),
                                  "down": passes.consistency_pass(self.the, feasible[::-1],
                                                                  curve)})
            changed = False
            for w in feasible:
                best = self.the.best([curve[w]] + [c[w] for c in checks.values() if w in c])
                if best is not curve[w]:
                    curve[w], changed = best, True
            if not changed:
                return curve, number
        return curve, self.policy.max_rounds

    def infill(self, curve: Curve) -> Curve:
        """Phase 4: midpoints where reading the curve between its points could cost more than
        the policy's ``grid_tolerance`` of the AEP, in rounds (at most ``infill_rounds``) until
        no interval asks for one (:func:`~awesopt.curve.infill.midpoints`,
        :func:`~awesopt.curve.infill.infill_pass`). The midpoints join the grid."""
        for _ in range(self.policy.infill_rounds):
            chosen = midpoints(curve, self.interval_errors, self.grid, self.policy)
            if not chosen:
                break
            self.ledger.begin("infill", len(chosen))
            curve.update(self._drive({"infill": infill_pass(self.the, chosen, curve)})["infill"])
            self.grid = self.grid.joined(w for w, _, _ in chosen)
        return curve

    @property
    def refined_intervals(self) -> int:
        """Intervals of the refinement's grid (``refinement`` times the configuration's)."""
        return math.ceil(self.policy.refinement * self.configuration.numerics.intervals)

    def refinement(self, curve: Curve) -> Curve:
        """Phase 5: the feasible points the default grid did not verify, solved again on a grid
        of :attr:`refined_intervals`, in one pass up in wind
        (:func:`~awesopt.curve.passes.refinement_pass`).

        Both candidates (the point's own optimum, where it converged: its checks failed,
        typically the re-simulation between collocation points; the verified point below) are
        resampled onto the finer grid (:func:`awesopt.cycle.result.resample`), so a run of
        failed speeds beyond the last verified one is continued on the finer grid. A refined
        point replaces the curve's only if it ranks higher (verified over unverified)."""
        order = [w for w in self.grid.feasible if not curve[w].verified]
        if not order:
            return curve
        self.ledger.begin("refinement", len(order))
        refined = self._drive({"refinement": passes.refinement_pass(
            self.the, order, self.feasible, curve, self.refined_intervals)})
        for w, outcome in refined["refinement"].items():
            curve[w] = self.the.best([curve[w], outcome])
        return curve

    def _unattempted(self, w: float) -> Outcome:
        return passes.unattempted(self.grid, w, self.policy)


def sweep(configuration: Configuration, wind_speeds=None, policy: SweepPolicy = SweepPolicy(),
          interval_errors: IntervalErrors | None = None,
          base: dict[float, CycleResult] | None = None, setup: RunSetup | None = None,
          base_families: dict[tuple[str, float], CycleResult] | None = None,
          **options) -> PowerCurve:
    """The power curve of ``configuration`` over ``wind_speeds`` [m/s].

    Parameters
    ----------
    configuration : Configuration
        System and numerics.
    wind_speeds : array, optional
        Reference-height wind speeds [m/s] (default
        :func:`~awesopt.curve.grid.default_wind_speeds`, or with ``interval_errors``
        :func:`~awesopt.curve.grid.coarse_wind_speeds`).
    policy : SweepPolicy, optional
        The sweep's knobs: anchors and cold starts of the family search, iteration limits,
        margins (default: the one the AP2 curve was tuned with, docs/tuning.md).
    interval_errors : callable, optional
        An error estimate of the AEP's interpolation
        (:data:`~awesopt.curve.infill.IntervalErrors`): the infill then adds midpoints to the
        grid where it asks (an adaptive grid); without it, exactly the grid given is solved.
    base : dict of float -> CycleResult, optional
        Another system's verified cycles by wind speed (a study's base case's curve) to start
        every speed from instead of the search (the module notes).
    base_families : dict of (str, float) -> CycleResult, optional
        With ``base``, that system's search optima by start, carried here warm instead of the
        cold starts (:class:`Sweep`; a site's profiles, from its first).
    setup : RunSetup, optional
        Where and how it runs; or its fields as keywords (``store``, ``workers``,
        ``executor``, ``solver``, ``progress``, ``ahead``: :class:`RunSetup`).

    Returns
    -------
    PowerCurve
        With ``meta.families`` (the search's optima), ``meta.phases_s`` (seconds per phase) and
        each point's provenance and family.
    """
    setup = RunSetup.of(setup, **options)
    setup = setup.replace(workers=solving_workers(setup.workers))
    if wind_speeds is None:
        wind_speeds = default_wind_speeds() if interval_errors is None else coarse_wind_speeds()
    return Sweep(configuration, wind_speeds, policy, setup, interval_errors, base,
                 base_families).run()
