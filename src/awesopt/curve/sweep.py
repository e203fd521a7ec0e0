"""The power-curve sweep: find the families of optima, continue them across the wind speeds, and
make the curve a fixed point of warm starts from its neighbours.

The periodic OCP is non-convex: at one wind speed, optima of different stroke, period or pattern
differ by up to 15 % in power (measured on the AP2), and a chain of warm starts keeps to the
family it started in. The sweep therefore runs in four named phases (:meth:`Sweep.run`):

1. **search**: cold starts from a few generated guesses at anchor wind speeds (low, middle and
   high: :data:`ANCHORS`). Each optimum found is classified (:mod:`awesopt.cycle.families`) and
   tabulated.
2. **continuation**: two passes, each a chain of warm starts over the grid: ``up`` from the
   lowest anchor to the highest speed, ``down`` from the highest anchor to the lowest. At each
   anchor the search's optima join as candidates, and each point of a pass keeps the best
   verified candidate (the chain's warm step or an anchor's cold optimum). A failed warm step is
   stopped at :data:`CONTINUATION_ITERATIONS` and subdivided (halfway, up to :data:`MAX_HALVINGS`
   times) before it counts as a miss; after
   :data:`GIVE_UP_AFTER` consecutive misses a pass stops. The curve takes, at each speed, the
   better of the two passes.
3. **consistency**: rounds of two passes over the curve (up and down again), each point
   warm-started from its neighbour's optimum on the curve; a point is replaced when that is
   better by more than :data:`IMPROVEMENT`. A warm start already made (from that exact cycle, in
   any phase) is not repeated, nor one back along a regular continuation step (the neighbour was
   warm-started from this very point and stayed in its family, so the step back returns to it).
   Rounds repeat until one changes nothing (at most :data:`MAX_ROUNDS`): then no neighbour's
   optimum improves any point, the curve is a fixed point. A consistency warm start is not
   subdivided and stops after :data:`CONSISTENCY_ITERATIONS`.
4. **refinement**: the feasible points still without a verified cycle are solved again on a
   grid of :data:`REFINEMENT` times the intervals, from their own optimum and from the verified
   neighbour below (:meth:`Sweep.refinement`).

Determinism: the two passes of a phase never read each other's results (a pass's own
independent solves run at once, and it decides only when all are back), every decision depends
on iterations and powers only (no time limit decides: see ``Numerics.max_step_seconds``), and
the merge is a fixed rule. So the curve is the same with one worker or two, loaded or idle, and
after any interruption (every solve is stored the moment it ends, see :mod:`awesopt.curve.store`).

Solves run on a :class:`concurrent.futures.Executor`: by default, in this process for one worker
and in a pool of forked processes for more (the built problem is inherited, not rebuilt); any
other executor (a Dask client's, for instance) can be given.
"""

from __future__ import annotations

import concurrent.futures as futures
import contextlib
import hashlib
import math
import multiprocessing
import os
import threading
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Generator

import numpy as np

from awesopt.config import Configuration, dumps
from awesopt.cycle.solver import SUMMARY, CycleResult, CycleSolver, infeasibility
from awesopt.cycle.families import cycle_digest, features
from awesopt.ocp.guess import GUESSES
from awesopt.curve.power_curve import (
    PowerCurve,
    PowerCurvePoint,
    ProgressCallback,
    Provenance,
    SweepProgress,
    default_wind_speeds,
    wind_speed_grid,
)
from awesopt.runtime import ignore_interrupts
from awesopt.curve.store import PointStore, fingerprint

#: Anchor wind speeds of the family search [m/s], in order of priority: each moves to the
#: nearest feasible speed of the grid and is dropped if that lies within :data:`ANCHOR_GAP` of
#: an anchor already placed (so a short grid has one). Low speeds belong among them: on the AP2
#: the best family at 10 m/s was reached only by continuation from below 4 m/s, never by a cold
#: start at 10 m/s (eight guesses tried).
ANCHORS = (10.0, 4.0, 16.0, 7.0)
ANCHOR_GAP = 3.0

def default_starts(anchors) -> list[tuple[str, float]]:
    """The search's cold starts, (guess, anchor) pairs: the lemniscate at the first two
    anchors, the stroke guess at the first, the wide guess at the second, the side guess at the
    third and the circle at the fourth (a cold start costs 20 to 60 s on the default grid). Measured on the
    AP2 (40 x 4) at 4 m/s: lemniscate 2.575 kW (3 strokes), circle 2.639 kW, wide 2.710 kW (a
    loop, period 43 s); at 7 m/s: lemniscate 7.27 kW, circle 7.88 kW (two loops, tether
    337-540 m); at 10 m/s: lemniscate 9.06 kW (two strokes, 587-700 m), circle 9.00 kW, stroke
    10.35 kW (one stroke, 437-700 m); at 16 m/s: lemniscate 8.61 kW, stroke 9.74 kW, side
    10.02 kW.

    >>> default_starts(ANCHORS)
    [('lemniscate', 10.0), ('stroke', 10.0), ('lemniscate', 4.0), ('wide', 4.0), ('side', 16.0), ('circle', 7.0)]
    """
    plan = (("lemniscate", 0), ("stroke", 0), ("lemniscate", 1), ("wide", 1), ("side", 2),
            ("circle", 3))
    anchors = [float(a) for a in anchors]
    return [(guess, anchors[i]) for guess, i in plan if i < len(anchors)]


#: A failed warm step is retried through its midpoint, recursively, this many times.
MAX_HALVINGS = 2

#: Iteration limit of a continuation warm step (each leg of a subdivided step too). Measured on
#: the AP2 (40 x 4): the warm steps that verified took 37 to 354 iterations, 4 of 85 more than
#: 250; a step that fails diverges slowly, with IPOPT's Hessian regularisation growing to 1e5-1e7,
#: and its iterations grow costly: from 19 to 19.5 m/s, 150 iterations took 20 s, 250 took 39 s
#: and the numerics' 400 took 381 s.
CONTINUATION_ITERATIONS = 250

#: A warm step up in wind that lands in another family with this much less power (relative)
#: than its start is retried through its midpoint (:func:`_jumped`).
JUMP_DROP = 0.03

#: A continuation pass follows at most this many families at once: its best and the next best
#: within BRANCH_MARGIN of it (relative power).
MAX_BRANCHES = 2
BRANCH_MARGIN = 0.02

#: After this many consecutive wind speeds without a converged optimum, a pass stops.
GIVE_UP_AFTER = 2

#: A candidate replaces a point when its verified power is higher by this fraction.
IMPROVEMENT = 1e-3

#: At most this many consistency rounds.
MAX_ROUNDS = 4

#: Where a step's midpoint is rounded [m/s decimals]: a midpoint is not a stored point.
MIDPOINT_DECIMALS = 4

#: Iteration limit of a consistency warm start (not subdivided). Measured on the AP2 (40 x 4):
#: the warm starts from a neighbour that improved a point took 40 to 106 iterations; those
#: above 150 (up to 383 iterations, 285 s) improved none by more than 0.2 %.
CONSISTENCY_ITERATIONS = 150

#: The refinement's grid has this many times the configuration's intervals (rounded up).
#: Measured on the AP2 at 17.5 to 19.5 m/s: on 40 intervals the re-simulated velocity deviates by
#: up to 10 % (7 % allowed) and the altitude dips up to 2.8 m below its floor between
#: collocation points (1 m allowed); the interval error falls about as h^5 (degree 4).
REFINEMENT = 1.5


# --------------------------------------------------------------------------------------------
# Solving on an executor
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Request:
    """One solve: cold from a named guess, or warm from a cycle."""

    wind: float
    warm_start: CycleResult | None = None
    guess: str = ""
    intervals: int = 0                     # another grid than the configuration's (refinement)
    max_iterations: int | None = None      # a lower iteration limit for a warm start


#: Solvers of this process, by configuration digest (forked workers inherit the parent's).
_SOLVERS: dict[str, CycleSolver] = {}


def _configuration_digest(configuration: Configuration) -> str:
    return hashlib.sha256(dumps(configuration).encode()).hexdigest()


def solve_request(configuration: Configuration, request: Request) -> CycleResult:
    """Run one solve in this process, building the configuration's solver on first use.

    This is what a worker executes; it is a plain module-level function of picklable
    arguments, so any :class:`concurrent.futures.Executor` can run it.
    """
    key = _configuration_digest(configuration)
    solver = _SOLVERS.get(key)
    if solver is None:
        solver = _SOLVERS[key] = CycleSolver(configuration)
    if request.intervals:
        solver = solver.refined(request.intervals)
    if request.warm_start is not None:
        return solver.solve(request.wind, warm_start=request.warm_start, fallback=False,
                            max_iterations=request.max_iterations)
    return solver.solve(request.wind, guess=GUESSES[request.guess])


class InlineExecutor(futures.Executor):
    """Runs each submitted call at once, in this process (the one-worker executor)."""

    def submit(self, fn, /, *args, **kwargs):
        future: futures.Future = futures.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:                     # delivered through the future
            future.set_exception(exc)
        return future


class NotStored(LookupError):
    """A sweep on :class:`StoredOnly` needed a solve that its store does not hold."""


class StoredOnly(futures.Executor):
    """An executor that runs nothing: a sweep on it rebuilds a finished curve from its store
    alone (a study's finished case, read back as data), and stops with :class:`NotStored` at
    the first solve the store does not hold."""

    def submit(self, fn, /, *args, **kwargs):
        future: futures.Future = futures.Future()
        request = next((a for a in args if isinstance(a, Request)), None)
        future.set_exception(NotStored(f"a solve at {request.wind:g} m/s is not in the store"
                                       if request else "a solve is not in the store"))
        return future


def _start_worker() -> None:
    """In a worker: leave interrupts to the sweep's process (:func:`ignore_interrupts`), and
    exit as soon as that process is gone (killed, even with -9), instead of solving on for
    nobody."""
    ignore_interrupts()
    parent = multiprocessing.parent_process()

    def watch():
        while parent is None or parent.is_alive():
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


class _Pool(futures.ProcessPoolExecutor):
    """A process pool whose workers die with the block that uses it when that block ends on an
    exception (an interrupt above all): their half-done solves are of no use, and waiting for
    them took minutes."""

    def __exit__(self, kind, value, traceback):
        if kind is None:
            return super().__exit__(kind, value, traceback)
        processes = list((self._processes or {}).values())   # the executor's own table
        self.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.kill()
        for process in processes:
            process.join()
        return False


def process_pool(workers: int) -> futures.Executor:
    """A pool of ``workers`` processes, forked where the platform can (each inherits the built
    problem), spawned elsewhere (each builds its own). Used as a context manager, it waits for
    its workers on a normal exit and kills them on an exception."""
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
    return _Pool(max_workers=workers, mp_context=context, initializer=_start_worker)


# --------------------------------------------------------------------------------------------
# The sweep
# --------------------------------------------------------------------------------------------

@dataclass
class _Outcome:
    """A point of one phase with its cycle (None without one)."""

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
        return 2 if self.verified else (1 if self.converged else 0)


@dataclass
class _Cost:
    iterations: int = 0
    seconds: float = 0.0

    def add(self, result: CycleResult) -> None:
        self.iterations += result.iterations
        self.seconds += result.solve_time


@dataclass
class _Tally:
    """Where a sweep stands: steps done and planned in the phase and over the sweep."""

    phase: str = ""
    done: int = 0
    total: int = 0
    finished: int = 0
    planned: int = 0

    def begin(self, phase: str, total: int) -> None:
        """A phase of ``total`` steps begins (those beyond the sweep's plan so far are added)."""
        self.planned += max(0, total - (self.planned - self.finished))
        self.phase, self.done, self.total = phase, 0, total


@dataclass
class Sweep:
    """The power curve of one configuration over a grid of wind speeds (see the module notes).

    Build it, then :meth:`run`; or call :func:`sweep`.

    Attributes
    ----------
    configuration : Configuration
    speeds : ndarray
        The grid [m/s], sorted, rounded to 0.01 m/s.
    anchors : list of float
        Anchor speeds of the search [m/s], on the grid.
    starts : list of (str, float)
        The search's cold starts: (guess name, anchor speed).
    timings : dict
        Seconds per phase, after :meth:`run`.
    """

    configuration: Configuration
    speeds: np.ndarray
    store: PointStore | None = None
    progress: ProgressCallback | None = None
    executor: futures.Executor | None = None
    anchors: list[float] = field(default_factory=list)
    starts: list[tuple[str, float]] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)

    def __post_init__(self):
        self.system = self.configuration.system
        self.feasible = [float(w) for w in self.speeds if infeasibility(self.system, w) is None]
        self._memo: dict[tuple[float, str], _Outcome] = {}   # (speed, start digest) -> warm solve
        self._all: dict[float, list[_Outcome]] = {}   # every outcome at each speed
        self.found: dict[tuple[str, float], _Outcome] = {}
        self._tally = _Tally()

    @property
    def plan(self) -> dict:
        """What, beyond the configuration, decides the curve (part of the store key)."""
        return {"wind_speeds": self.speeds.tolist(), "starts": [list(s) for s in self.starts],
                "guesses": {g: GUESSES[g] for g, _ in self.starts},
                "max_halvings": MAX_HALVINGS, "give_up_after": GIVE_UP_AFTER,
                "continuation_iterations": CONTINUATION_ITERATIONS,
                "max_branches": MAX_BRANCHES, "branch_margin": BRANCH_MARGIN,
                "jump_drop": JUMP_DROP,
                "improvement": IMPROVEMENT, "max_rounds": MAX_ROUNDS,
                "consistency_iterations": CONSISTENCY_ITERATIONS, "refinement": REFINEMENT}

    # ---- the phases --------------------------------------------------------------------------
    def run(self) -> PowerCurve:
        """Search, continuation, consistency, refinement; the curve with its families and phase
        timings."""
        up, down = self._pass_speeds()
        self._tally.planned = len(self.starts) + len(up) + len(down) + 2 * len(self.feasible)
        t = time.perf_counter()
        self.search()
        self.timings["search"] = time.perf_counter() - t
        t = time.perf_counter()
        curve = self.continuation()
        self.timings["continuation"] = time.perf_counter() - t
        t = time.perf_counter()
        curve, rounds = self.consistency(curve)
        self.timings["consistency"] = time.perf_counter() - t
        t = time.perf_counter()
        curve = self.refinement(curve)
        self.timings["refinement"] = time.perf_counter() - t
        points = [self._labelled(curve[float(w)]) for w in self.speeds]
        cycles = {w: o.cycle for w, o in curve.items() if o.cycle is not None}
        numerics = self.configuration.numerics
        return PowerCurve(points, cycles=cycles, meta={
            "numerics": {"intervals": numerics.intervals, "degree": numerics.degree},
            "phases_s": dict(self.timings), "consistency_rounds": rounds,
            "families": self.families(points)})

    def search(self) -> dict[tuple[str, float], _Outcome]:
        """Phase 1: a cold start from each (guess, anchor) of :attr:`starts`, all at once."""
        pending = {}
        self._tally.begin("search", len(self.starts))
        for guess, anchor in self.starts:
            saved = self._load(f"search-{guess}", anchor)
            if saved is not None:
                self.found[(guess, anchor)] = saved
                self._report(saved, saved.point.status, True)
            else:
                pending[(guess, anchor)] = self._submit(Request(anchor, guess=guess))
        for (guess, anchor), future in pending.items():
            result = future.result()
            cost = _Cost()
            cost.add(result)
            outcome = self._outcome(anchor, result, Provenance(
                "search", "cold", family=f"{guess} at {anchor:g} m/s"), cost)
            self._save(f"search-{guess}", outcome)
            self.found[(guess, anchor)] = outcome
            self._report(outcome, outcome.point.status, False)
        self.found = {start: self.found[start] for start in self.starts}   # a fixed order
        return self.found

    def continuation(self) -> dict[float, _Outcome]:
        """Phase 2: the ``up`` and ``down`` passes, at once; at each speed the better one."""
        if not self.anchors:                   # no feasible speed: nothing to continue
            return {float(w): self._unattempted(float(w)) for w in self.speeds}
        seeds: dict[float, list[_Outcome]] = {}
        for (_, anchor), outcome in self.found.items():
            seeds.setdefault(anchor, []).append(outcome)
        up, down = self._pass_speeds()
        self._tally.begin("continuation", len(up) + len(down))
        passes = self._drive({"up": self._pass("continuation", up, seeds=seeds),
                              "down": self._pass("continuation", down, seeds=seeds)})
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

    def consistency(self, curve: dict[float, _Outcome]) -> tuple[dict[float, _Outcome], int]:
        """Phase 3: rounds of warm starts from each point's neighbours on the curve, until none
        improves a point (at most :data:`MAX_ROUNDS`). Returns the curve and the rounds run."""
        for number in range(1, MAX_ROUNDS + 1):
            self._tally.begin("consistency", 2 * len(self.feasible))
            checks = self._drive({"up": self._pass("consistency", self.feasible, curve=curve),
                                  "down": self._pass("consistency", self.feasible[::-1],
                                                     curve=curve)})
            changed = False
            for w in self.feasible:
                best = self._best([curve[w]] + [c[w] for c in checks.values() if w in c])
                if best is not curve[w]:
                    curve[w], changed = best, True
            if not changed:
                return curve, number
        return curve, MAX_ROUNDS

    @property
    def refined_intervals(self) -> int:
        """Intervals of the refinement's grid (:data:`REFINEMENT` times the configuration's)."""
        return math.ceil(REFINEMENT * self.configuration.numerics.intervals)

    def refinement(self, curve: dict[float, _Outcome]) -> dict[float, _Outcome]:
        """Phase 4: the feasible points the default grid did not verify, solved again on a grid
        of :attr:`refined_intervals`, in one pass up in wind.

        At each such speed the candidates are the point's own optimum (when it converged: its
        checks failed, typically the re-simulation between collocation points) and the warm
        start from the previous speed, where that is verified (refined or not); both are
        resampled onto the finer grid (:func:`awesopt.cycle.solver.resample`). So a run of failed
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

    def _refine(self, order: list[float], curve: dict[float, _Outcome]):
        """The refinement's pass (a generator of solve requests, see :meth:`_drive`): the refined
        outcome at each speed of ``order`` that had a start."""
        intervals = self.refined_intervals
        refined: dict[float, _Outcome] = {}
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

    # ---- one pass ----------------------------------------------------------------------------
    def _pass(self, phase: str, order: list[float], seeds: dict | None = None,
              curve: dict | None = None) -> Generator[Request, CycleResult, dict[float, _Outcome]]:
        """A chain of warm starts over ``order``, as a generator of solve requests (see
        :meth:`_drive`); returns the pass's point at each speed.

        Continuation (``seeds``): the pass carries up to :data:`MAX_BRANCHES` branches, each
        warm-started from its own previous point; at each speed the candidates are the branches'
        steps and the seeds there; the best is the pass's point, and the next best of another
        family within :data:`BRANCH_MARGIN` of it stays a branch (so a family that loses at an
        anchor but wins further on is not dropped there). Consistency (``curve``): one branch,
        the candidates at each speed the curve's point and the warm start from the pass's
        previous point."""
        results: dict[float, _Outcome] = {}
        branches: list[_Outcome] = []
        misses = 0
        for w in order:
            candidates = [] if curve is None else [curve[w]]
            steps = [self._warm(branch, w, phase)
                     for branch in branches
                     if curve is None or not _continues(branch, curve[w])]
            solved = yield from _together(steps)
            candidates += solved + (seeds or {}).get(w, [])
            resumed = bool(solved) and all(o.resumed for o in solved)
            if not candidates:
                results[w] = self._unattempted(w)
                self._report(results[w], results[w].point.status, False)
                if curve is None and misses >= GIVE_UP_AFTER:
                    continue
                misses += 1
                continue
            best = self._best(candidates)
            results[w] = best
            if curve is not None:
                self._report(best, "kept" if not solved else (
                    "no better" if best is curve[w] else "improved"), resumed)
                branches = [best] if best.converged else []
                continue
            self._report(best, best.point.status, resumed)
            # an unverified optimum carries the chain: a check of its accuracy failed, not the
            # solve (measured on the AP2: the low-wind family's optima at 11 and 11.5 m/s fail
            # the interval check, and from them the chain reaches 10.4 kW at 12 m/s)
            misses = 0 if best.converged else misses + 1
            if misses >= GIVE_UP_AFTER:
                branches = []
            elif best.converged:
                branches = [best] + self._runners_up(best, candidates)
        return results

    def _runners_up(self, best: _Outcome, candidates: list[_Outcome]) -> list[_Outcome]:
        """Verified candidates of other optima than ``best`` within :data:`BRANCH_MARGIN` of its
        power, best first, at most :data:`MAX_BRANCHES` - 1."""
        floor = best.point.power - BRANCH_MARGIN * abs(best.point.power)
        others = []
        for c in sorted(candidates, key=lambda c: -c.point.power if c.verified else math.inf):
            if not c.verified or c is best or c.point.power < floor:
                continue
            if any(_same_optimum(c, o) for o in [best, *others]):
                continue
            others.append(c)
        return others[:MAX_BRANCHES - 1]

    def _warm(self, start: _Outcome, w: float, phase: str, intervals: int = 0):
        """The warm solve at ``w`` from ``start``'s cycle: from the memo when that exact start
        was solved at ``w`` (on the same grid) before, in any phase or run. In the continuation
        a step stops after :data:`CONTINUATION_ITERATIONS` and a failed one is subdivided
        (:meth:`_step`); in the other phases not, and a consistency warm start stops after
        :data:`CONSISTENCY_ITERATIONS`. ``intervals``: another grid."""
        digest = cycle_digest(start.cycle)
        key = (w, digest, intervals)
        if key in self._memo:
            return self._memo[key]
        section = f"warm-from-{digest}" + (f"-on-{intervals}" if intervals else "")
        outcome = self._load(section, w)
        if outcome is None:
            cost = _Cost()
            limit = {"continuation": CONTINUATION_ITERATIONS,
                     "consistency": CONSISTENCY_ITERATIONS}.get(phase)
            result, via = yield from self._step(
                start.cycle, w, cost, depth=0 if phase == "continuation" else MAX_HALVINGS,
                request=Request(w, intervals=intervals, max_iterations=limit))
            outcome = self._outcome(w, result, Provenance(
                phase, "warm", start.point.wind_speed_reference, digest, via,
                start.point.provenance.family, intervals), cost)
            self._save(section, outcome)
        self._memo[key] = outcome
        return outcome

    def _step(self, start: CycleResult, target: float, cost: _Cost, depth: int = 0,
              request: Request | None = None):
        """Warm step from ``start`` to ``target``. Where it fails, or jumps (:func:`_jumped`),
        it is retried through the midpoint (recursively, :data:`MAX_HALVINGS` deep), and the
        better of the two routes is kept. ``request``: the grid and iteration limit of the
        solves (their speed and start are set here). Returns the result and the intermediate
        speeds of its route."""
        request = request or Request(target)
        result = yield replace(request, wind=target, warm_start=start)
        cost.add(result)
        if (result.verified and not _jumped(start, result)) or depth >= MAX_HALVINGS:
            return result, ()
        mid = round(0.5 * (start.wind_speed_reference + target), MIDPOINT_DECIMALS)
        bridge, via_bridge = yield from self._step(start, mid, cost, depth + 1, request)
        if not bridge.verified:
            return result, ()
        retry, via_retry = yield from self._step(bridge, target, cost, depth + 1, request)
        if retry.verified and (not result.verified or retry.average_power > result.average_power
                               + IMPROVEMENT * abs(result.average_power)):
            return retry, (*via_bridge, mid, *via_retry)
        return result, ()

    def _drive(self, passes: dict[str, Generator]) -> dict[str, dict[float, _Outcome]]:
        """Run the passes at once on the executor. A pass yields a list of solve requests (its
        independent solves, e.g. one per branch) and receives their results in the same order,
        once all are done; each receives its own results only, so their order of completion
        changes nothing."""
        results: dict[str, dict] = {}
        flight: dict[futures.Future, tuple[str, int]] = {}
        waiting: dict[str, list] = {}

        def advance(name, value):
            try:
                requests = passes[name].send(value)
            except StopIteration as stop:
                results[name] = stop.value
                return
            waiting[name] = [None] * len(requests)
            for i, request in enumerate(requests):
                flight[self._submit(request)] = (name, i)

        for name in passes:
            advance(name, None)
        while flight:
            done, _ = futures.wait(list(flight), return_when=futures.FIRST_COMPLETED)
            for future in sorted(done, key=lambda f: flight[f]):
                name, i = flight.pop(future)
                waiting[name][i] = future.result()
                if all(r is not None for r in waiting[name]):
                    advance(name, waiting.pop(name))
        return results

    # ---- points ------------------------------------------------------------------------------
    def _submit(self, request: Request) -> futures.Future:
        return self.executor.submit(solve_request, self.configuration, request)

    def _outcome(self, wind: float, result: CycleResult, provenance: Provenance,
                 cost: _Cost) -> _Outcome:
        if result.status in ("verified", "unverified"):
            status = result.status
            reason = "" if result.verified else "; ".join(result.checks.failures)
            summary = dict(result.summary)
            f = features(result)
            strokes, winding = f.strokes, f.winding
        else:
            last = result.steps[-1].status if result.steps else result.message
            status = "infeasible" if last == "Infeasible_Problem_Detected" else "failed"
            reason = (f"IPOPT: {last} (no periodic cycle within the envelope)"
                      if status == "infeasible" else result.message)
            summary, strokes, winding = {k: math.nan for k in SUMMARY}, 0, 0
        point = PowerCurvePoint(wind, status, reason, provenance, summary, cost.iterations,
                                cost.seconds, strokes, winding)
        return _Outcome(point, result if status in ("verified", "unverified") else None)

    def _unattempted(self, w: float) -> _Outcome:
        reason = infeasibility(self.system, w)
        if reason is not None:
            return _Outcome(PowerCurvePoint(w, "infeasible", reason, Provenance("envelope", "none"),
                                            {k: math.nan for k in SUMMARY}, 0, 0.0), None)
        return _Outcome(PowerCurvePoint(
            w, "failed", f"not attempted: no pass reached it (each stops after {GIVE_UP_AFTER} "
            "consecutive wind speeds without a converged optimum)", Provenance("skipped", "none"),
            {k: math.nan for k in SUMMARY}, 0, 0.0), None)

    @staticmethod
    def _best(candidates: list[_Outcome]) -> _Outcome:
        """The best candidate: verified before converged-but-unverified before failed; among
        equals the first, unless a later one has more power by more than :data:`IMPROVEMENT`."""
        best = candidates[0]
        for c in candidates[1:]:
            if c.rank > best.rank or (c.rank == best.rank and c.rank > 0 and c.point.power
                                      > best.point.power + IMPROVEMENT * abs(best.point.power)):
                best = c
        return best

    def _labelled(self, outcome: _Outcome) -> PowerCurvePoint:
        """The curve's point, with the best optimum of another family at its speed (if any)."""
        point = outcome.point
        others = [o for o in self._all.get(point.wind_speed_reference, [])
                  if o.verified and o.point.provenance.family != point.provenance.family]
        if not others or not point.verified:
            return point
        other = max(others, key=lambda o: o.point.power)
        return replace(point, alternative={"family": other.point.provenance.family,
                                           "power": other.point.power})

    def families(self, points: list[PowerCurvePoint]) -> list[dict]:
        """The search's optima: anchor, guess, features, and how many curve points descend from
        each."""
        rows = []
        for (guess, anchor), outcome in sorted(self.found.items(), key=lambda kv: (kv[0][1], kv[0][0])):
            p = outcome.point
            family = p.provenance.family
            rows.append({
                "family": family, "anchor_m_s": anchor, "guess": guess, "status": p.status,
                "average_power_electrical_W": p.power if p.verified else math.nan,
                "period_s": p.summary["period"], "tether_length_min_m": p.summary["tether_length_min"],
                "tether_length_max_m": p.summary["tether_length_max"], "strokes": p.strokes,
                "winding": p.winding,
                "curve_points": sum(q.verified and q.provenance.family == family for q in points)})
        return rows

    # ---- the store ---------------------------------------------------------------------------
    def _remember(self, outcome: _Outcome) -> None:
        self._all.setdefault(outcome.point.wind_speed_reference, []).append(outcome)

    def _load(self, section: str, wind: float) -> _Outcome | None:
        if self.store is None:
            return None
        saved = self.store.load(wind, section)
        if saved is None:
            return None
        outcome = _Outcome(*saved, resumed=True)
        self._remember(outcome)
        return outcome

    def _save(self, section: str, outcome: _Outcome) -> None:
        self._remember(outcome)
        if self.store is not None:
            self.store.save(outcome.point, outcome.cycle, section)

    def _report(self, outcome: _Outcome, word: str, resumed: bool) -> None:
        """One step of the phase done: counted, and shown (:class:`SweepProgress`)."""
        t = self._tally
        t.done += 1
        t.finished += 1
        if self.progress is not None:
            self.progress(SweepProgress(t.phase, t.done, t.total, t.finished, t.planned,
                                        outcome.point, word, resumed))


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


def _jumped(start: CycleResult, result: CycleResult) -> bool:
    """Whether a verified warm step up in wind landed in another family with less power than
    its start by more than :data:`JUMP_DROP`: a jump to a worse family, which a smaller step
    may avoid (measured on the AP2 at 11.5 -> 12 m/s: 10.03 -> 8.96 kW, the tether range from
    220-484 m to 571-700 m, where 10.42 kW exists). Power falls naturally with the wind below
    rated and its family's features drift at low wind, so only this case is retried."""
    return (result.wind_speed_reference > start.wind_speed_reference
            and result.average_power < start.average_power - JUMP_DROP * abs(start.average_power)
            and not features(result).same_family(features(start)))


def _continues(neighbour: _Outcome, point: _Outcome) -> bool:
    """Whether ``neighbour`` is a regular continuation step of ``point``: warm-started from
    ``point``'s very cycle, and of its family. A warm start back from it then returns to
    ``point``'s optimum (the branch is locally unique), so the consistency pass skips it."""
    return (point.verified and neighbour.point.provenance.origin_cycle == cycle_digest(point.cycle)
            and features(neighbour.cycle).same_family(features(point.cycle)))


def _same_optimum(a: _Outcome, b: _Outcome) -> bool:
    """Whether two verified outcomes are the same optimum (to 1e-4 in power, same family)."""
    return (abs(a.point.power - b.point.power) <= 1e-4 * abs(b.point.power)
            and features(a.cycle).same_family(features(b.cycle)))


def _restore_solver(digest: str, previous: CycleSolver | None) -> None:
    if previous is None:
        _SOLVERS.pop(digest, None)
    else:
        _SOLVERS[digest] = previous


def anchor_speeds(feasible: list[float], anchors=ANCHORS) -> dict[float, float]:
    """Where each anchor falls on the grid: anchor -> the nearest feasible grid speed [m/s], in
    the anchors' order of priority, leaving out an anchor that falls within :data:`ANCHOR_GAP`
    of one placed before it.

    >>> anchor_speeds([9.5, 10.0, 10.5])
    {10.0: 10.0}
    >>> anchor_speeds([float(w) for w in range(1, 22)])
    {10.0: 10.0, 4.0: 4.0, 16.0: 16.0, 7.0: 7.0}
    """
    placed: dict[float, float] = {}
    if not feasible:
        return placed
    grid = np.asarray(feasible, dtype=float)
    for anchor in anchors:
        speed = float(grid[np.argmin(np.abs(grid - anchor))])
        if all(abs(speed - other) >= ANCHOR_GAP for other in placed.values()):
            placed[float(anchor)] = speed
    return placed


def sweep(configuration: Configuration, wind_speeds=None, store: str | Path | None = None,
          anchors=None, starts=None, progress: ProgressCallback | None = None,
          solver: CycleSolver | None = None, workers: int = 1,
          executor: futures.Executor | None = None) -> PowerCurve:
    """The power curve of ``configuration`` over ``wind_speeds`` [m/s].

    Parameters
    ----------
    configuration : Configuration
        System and numerics.
    wind_speeds : array, optional
        Reference-height wind speeds [m/s] (default :func:`default_wind_speeds`).
    store : path, optional
        Folder for the solved points (resumable); none: kept in memory only.
    anchors : list of float, optional
        Anchor speeds of the family search [m/s], in order of priority (default
        :data:`ANCHORS`; see :func:`anchor_speeds`).
    starts : list of (str, float), optional
        The search's cold starts: (a guess of :data:`GUESSES`, one of the anchors) (default
        :func:`default_starts`); starts at an anchor that was left out are dropped.
    progress : callable, optional
        ``progress(step)`` after each step (:class:`awesopt.curve.power_curve.SweepProgress`): each
        cold start of the search, each point of a pass of the later phases.
    solver : CycleSolver, optional
        A solver already built for this configuration (it is reused in this process and, forked,
        by the workers).
    workers : int
        Processes that solve: 1 (in this process) or more (a pool).
    executor : concurrent.futures.Executor, optional
        Run the solves there instead (e.g. a Dask client's executor); ``workers`` is then unused.

    Returns
    -------
    PowerCurve
        With ``meta["families"]`` (the search's optima), ``meta["phases_s"]`` (seconds per phase)
        and each point's provenance and family.
    """
    speeds = default_wind_speeds() if wind_speeds is None else wind_speed_grid(wind_speeds)
    if not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers = {workers!r}: must be an integer >= 1")
    plan_sweep = Sweep(configuration, speeds, progress=progress)
    anchors = ANCHORS if anchors is None else anchors
    placed = anchor_speeds(plan_sweep.feasible, anchors)
    plan_sweep.anchors = sorted(placed.values())
    for guess, anchor in default_starts(anchors) if starts is None else starts:
        if guess not in GUESSES:
            raise ValueError(f"guess {guess!r}: expected one of {sorted(GUESSES)}")
        if float(anchor) in placed and (guess, placed[float(anchor)]) not in plan_sweep.starts:
            plan_sweep.starts.append((guess, placed[float(anchor)]))
    if plan_sweep.feasible and not plan_sweep.starts:
        raise ValueError(f"no start of the family search falls on the grid: starts {starts!r}, "
                         f"anchors {anchors!r}")
    key = fingerprint(configuration, plan_sweep.plan)
    digest = _configuration_digest(configuration)
    with contextlib.ExitStack() as stack:
        if store is not None:                 # the lock first: a second sweep builds nothing
            plan_sweep.store = stack.enter_context(PointStore(store, key, PowerCurvePoint,
                                                              plan_sweep.plan))
        parallel = executor is None and workers > 1 and bool(plan_sweep.feasible)
        if solver is not None or parallel:
            # this process's solver, for its own solves and for the workers forked from it
            previous = _SOLVERS.get(digest)
            _SOLVERS[digest] = solver or previous or CycleSolver(configuration)
            stack.callback(_restore_solver, digest, previous)
        if executor is None:
            executor = stack.enter_context(process_pool(workers)) if parallel else InlineExecutor()
        plan_sweep.executor = executor
        curve = plan_sweep.run()
    curve.fingerprint = key
    return curve


