"""The family search of a sweep: a cold start from each (guess, anchor speed), all submitted at
once, each optimum classified, stored and shown once; a continuation pass takes an anchor's
optima when it reaches the anchor, waiting only for the starts there.

From another system's search (``carried``: a site's first profile's optima, by start), a start
is instead one warm solve from that system's optimum of the same start: each family it found is
carried to this system, and a start it did not converge is not made (a continuation in the
system, as the base phase is, of every family instead of the curve's only)."""

from __future__ import annotations

import concurrent.futures as futures
import time
from typing import Callable

from awesopt.curve.candidates import Cost, Outcome, outcome_of
from awesopt.curve.execution import Request
from awesopt.curve.ledger import Ledger
from awesopt.curve.policy import SweepPolicy
from awesopt.curve.power_curve import Provenance
from awesopt.curve.stepping import iteration_limit
from awesopt.cycle.result import CycleResult, cycle_digest

#: A cold start of the search: (guess name, anchor speed [m/s]).
Start = tuple[str, float]


def search_section(guess: str) -> str:
    """The store's section of the search's cold start from ``guess``."""
    return f"search-{guess}"


class FamilySearch:
    """The cold starts of one sweep (:attr:`starts`, in the policy's order) and their optima.

    Attributes
    ----------
    found : dict of (str, float) -> Outcome
        The optima taken so far, by start.
    running : dict of (str, float) -> Future
        The starts submitted and not read back.
    ends : list of float
        When each submitted start ended [``time.perf_counter`` s].
    carried : dict of (str, float) -> CycleResult
        Another system's optima by start, each start's warm start instead of its guess (the
        module notes); empty: every start is cold.
    carried_iterations : int, optional
        The IPOPT iteration limit of a carried start (the base phase's; None: the numerics').
    later : set of (str, float)
        Starts that :meth:`start` makes only when asked for all (carried families that were
        no contenders: :func:`contenders`).
    """

    def __init__(self, starts: list[Start], ledger: Ledger,
                 carried: dict[Start, CycleResult] | None = None,
                 carried_iterations: int | None = None, later=frozenset()):
        carried = dict(carried or {})
        if carried:                              # only the starts the other system converged
            starts = [s for s in starts if s in carried]
        self.starts, self.ledger, self.carried = list(starts), ledger, carried
        self.carried_iterations, self.later = carried_iterations, frozenset(later)
        self.found: dict[Start, Outcome] = {}
        self.running: dict[Start, futures.Future] = {}
        self.ends: list[float] = []

    @classmethod
    def of(cls, starts: list[Start], ledger: Ledger, policy: SweepPolicy,
           base: dict[float, Outcome], base_families: dict[Start, CycleResult] | None
           ) -> FamilySearch:
        """The search of a sweep: cold from ``starts``, or, given another system's search optima
        (``base_families``, by start; ``base``: its curve's outcomes by speed), carrying them
        (:func:`carried_starts`) at the base phase's iteration limit, those that were no
        :func:`contenders` made only when asked for all."""
        optima = {(str(g), float(a)): c for (g, a), c in (base_families or {}).items()
                  if c is not None}
        carried = carried_starts(starts, optima)
        powers = {w: o.point.power for w, o in base.items()}
        return cls(starts, ledger, carried, iteration_limit(policy, "base"),
                   set(carried) - contenders(carried, powers, policy.base_contenders))

    def start(self, submit: Callable[[Request], futures.Future], everything: bool = True) -> None:
        """A cold start from each of :attr:`starts`, all submitted at once (those stored are read
        back), but those started before, and without ``everything`` those of :attr:`later`. It
        does not wait for them (:meth:`at`). (In this process, one worker, each start is solved
        as it is submitted, and shown.)"""
        self.running = {k: f for k, f in self.running.items() if k not in self.found}
        for guess, anchor in self.starts:
            if (guess, anchor) in self.found or (guess, anchor) in self.running:
                continue                      # started before (a sweep from a base)
            if not everything and (guess, anchor) in self.later:
                continue
            saved = self.ledger.load(search_section(guess), anchor)
            if saved is not None:
                self.found[(guess, anchor)] = saved
                self.ledger.report(saved, saved.point.status, True, phase="search")
            else:
                carried = self.carried.get((guess, anchor))
                future = submit(Request(anchor, guess=guess) if carried is None
                                else Request(anchor, warm_start=carried,
                                             max_iterations=self.carried_iterations))
                future.add_done_callback(lambda _: self.ends.append(time.perf_counter()))
                self.running[(guess, anchor)] = future
                if future.done() and future.exception() is None:    # solved in this process
                    self.take((guess, anchor), future.result())     # shown as it ends

    def at(self, w: float):
        """The optima at ``w`` (none where no start is), in the order of :attr:`starts`: a
        generator of requests (:func:`~awesopt.curve.driver.drive`) that waits for the cold
        starts there still running."""
        starts = [start for start in self.starts if start[1] == w]
        running = [start for start in starts if start not in self.found]
        if running:
            results = yield [self.running[start] for start in running]
            for start, result in zip(running, results):
                self.take(start, result)
        return [self.found[start] for start in starts]

    def take(self, start: Start, result: CycleResult) -> None:
        """A cold start's result, classified, stored and shown once (both passes may wait for
        the same one)."""
        if start in self.found:
            return
        guess, anchor = start
        cost = Cost()
        cost.add(result)
        carried = self.carried.get(start)
        family = f"{guess} at {anchor:g} m/s"
        outcome = outcome_of(anchor, result, Provenance("search", "cold", family=family)
                             if carried is None else Provenance(
                                 "search", "warm", carried.wind_speed_reference,
                                 cycle_digest(carried), family=family), cost)
        self.ledger.save(search_section(guess), outcome)
        self.found[start] = outcome
        self.ledger.report(outcome, outcome.point.status, False, phase="search")

    def collect(self) -> None:
        """The starts that have ended (without an error: an interrupt is raised where the
        start is read), taken: stored the moment the sweep notices, not when a pass reaches
        their anchor or the search finishes. What each is does not depend on when."""
        for start, future in list(self.running.items()):
            if (start not in self.found and future.done() and not future.cancelled()
                    and future.exception() is None):
                self.take(start, future.result())

    def finish(self) -> None:
        """After the passes: the starts at an anchor no pass reached taken, and :attr:`found`
        in the order of :attr:`starts`."""
        for start in self.starts:
            if start not in self.found and start in self.running:
                self.take(start, self.running[start].result())
        self.found = {start: self.found[start] for start in self.starts if start in self.found}

    def in_flight(self) -> set[futures.Future]:
        """The futures of the starts submitted (:func:`~awesopt.curve.driver.drive`'s
        ``running``)."""
        return set(self.running.values())

    def seconds(self, since: float) -> float:
        """The search's seconds from ``since`` [perf_counter s] until its last start ended."""
        return max(0.0, max(self.ends, default=since) - since)


def carried_starts(starts: list[Start], optima: dict[Start, CycleResult]) -> dict[Start, CycleResult]:
    """The warm start of each of ``starts`` from another system's converged ``optima`` (by
    start): the optimum of the same guess at the nearest anchor (the lower of two as near; the
    two systems' grids may place their anchors apart, where their envelopes' wind limits
    differ). A start whose guess has no converged optimum there is left out."""
    carried = {}
    for guess, anchor in starts:
        same = sorted((abs(a - anchor), a) for g, a in optima if g == guess)
        if same:
            carried[(guess, anchor)] = optima[(guess, same[0][1])]
    return carried


def contenders(carried: dict[Start, CycleResult], curve_power: dict[float, float],
               margin: float) -> set[Start]:
    """The carried starts whose optimum lay at most ``margin`` (a fraction) below the other
    system's curve at its speed (``curve_power``: its verified power by speed [W]), or above
    it, or where that curve has no point: those worth solving before the case's own
    continuation is known to run."""
    chosen = set()
    for start, cycle in carried.items():
        power = curve_power.get(cycle.wind_speed_reference)
        if power is None or cycle.average_power >= power - margin * abs(power):
            chosen.add(start)
    return chosen


def below_the_search(found: dict[Start, Outcome], curve: dict[float, Outcome],
                     margin: float) -> list[float]:
    """The anchors where a verified optimum of the search (``found``, by start) lies more than
    ``margin`` (a fraction) above ``curve``'s point, or where the curve has no verified point
    (a curve from a base, :meth:`awesopt.curve.sweep.Sweep.from_base`)."""
    below = set()
    for (_, anchor), outcome in found.items():
        if outcome.point.status != "verified":
            continue
        point = curve[anchor].point if anchor in curve else None
        if point is None or point.status != "verified" or (
                outcome.point.power - point.power > margin * abs(point.power)):
            below.add(anchor)
    return sorted(below)


def search_optima_taken(found: dict[Start, Outcome], curve: dict[float, Outcome],
                        best: Callable[[list[Outcome]], Outcome]) -> dict[float, Outcome]:
    """``curve`` with the search's optimum at an anchor where ``best`` (the ranking rule)
    prefers it: a copy, or ``curve`` itself where none is."""
    at: dict[float, list[Outcome]] = {}
    for (_, anchor), outcome in found.items():
        at.setdefault(anchor, []).append(outcome)
    better = {w: best([curve[w], *outcomes]) for w, outcomes in at.items() if w in curve}
    changed = {w: o for w, o in better.items() if o is not curve[w]}
    return {**curve, **changed} if changed else curve
