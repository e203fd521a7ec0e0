"""What a sweep keeps account of: the steps done and planned per phase, the progress event shown
after each, every outcome at every speed (read from the store, or solved and saved there), the
curve's points labelled with the best optimum of another family, and the table of families."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable

from awesopt.curve.cache import UserCache
from awesopt.curve.candidates import Outcome
from awesopt.curve.power_curve import Alternative, FamilyRow, PowerCurvePoint
from awesopt.curve.store import PointStore


@dataclass(frozen=True)
class SweepProgress:
    """One step of a sweep: a cold start of the search, or a point of a pass of a later phase.

    Attributes
    ----------
    phase : str
        ``search``, ``continuation``, ``consistency`` or ``refinement``.
    done, total : int
        Steps this phase has done and plans (both passes of a pass phase together).
    finished, planned : int
        The same over the whole sweep, as far as it is known: a further consistency round or a
        refinement adds to ``planned`` when it begins.
    point : PowerCurvePoint
        What the step gave: the start's optimum, or the pass's point at that speed.
    outcome : str
        What happened: the point's status (search, continuation), or ``improved``, ``no better``
        or ``kept`` (consistency, refinement: ``kept`` where nothing needed trying).
    resumed : bool
        Read back from the store, not solved in this run.
    """

    phase: str
    done: int
    total: int
    finished: int
    planned: int
    point: PowerCurvePoint
    outcome: str
    resumed: bool


#: ``progress(step)``: called by a sweep after each :class:`SweepProgress` step.
ProgressCallback = Callable[[SweepProgress], None]




@dataclass
class Tally:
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


class Ledger:
    """A sweep's account: its :class:`Tally`, its store (set once the store is open; none: in
    memory), every outcome at each speed, and the progress callback.

    Parameters
    ----------
    progress : callable, optional
        ``progress(step)`` after each step (:class:`SweepProgress`).
    """

    def __init__(self, progress: ProgressCallback | None = None):
        self.progress = progress
        self.tally = Tally()
        self.store: PointStore | None = None
        self.cache: UserCache | None = None                  # backs the store
        self.outcomes: dict[float, list[Outcome]] = {}      # every outcome at each speed

    def begin(self, phase: str, total: int) -> None:
        """A phase of ``total`` steps begins (:meth:`Tally.begin`)."""
        self.tally.begin(phase, total)

    def remember(self, outcome: Outcome) -> None:
        self.outcomes.setdefault(outcome.point.wind_speed_reference, []).append(outcome)

    def load(self, section: str, wind: float) -> Outcome | None:
        """The stored outcome of ``section`` at ``wind`` [m/s] (resumed), or None."""
        saved = self.stored(section, wind)
        if saved is None:
            return None
        outcome = Outcome(*saved, resumed=True)
        self.remember(outcome)
        return outcome

    def stored(self, section: str, wind: float):
        """The stored point and cycle of ``section`` at ``wind`` [m/s] (:meth:`PointStore.load`),
        from the user's cache where the store lacks it (then copied into the store, so that a
        results folder stands alone), or None."""
        if self.store is None:
            return None
        saved = self.store.load(wind, section)
        if saved is None and self.cache is not None:
            saved = self.cache.load(wind, section)
            if saved is not None:
                self.store.save(*saved, section)
        return saved

    def save(self, section: str, outcome: Outcome) -> None:
        """``outcome`` remembered, and stored under ``section`` (the moment it ends), in the
        user's cache too."""
        self.remember(outcome)
        if self.store is not None:
            self.store.save(outcome.point, outcome.cycle, section)
        if self.cache is not None:
            self.cache.save(outcome.point, outcome.cycle, section)

    def report(self, outcome: Outcome, word: str, resumed: bool, phase: str = "") -> None:
        """One step of ``phase`` done (default: the phase begun last; the search's cold starts
        are reported during the continuation): counted, and shown (:class:`SweepProgress`)."""
        t = self.tally
        phase = phase or t.phase
        done, total = t.step(phase)
        if self.progress is not None:
            self.progress(SweepProgress(phase, done, total, t.finished, t.planned,
                                        outcome.point, word, resumed))

    def labelled(self, outcome: Outcome) -> PowerCurvePoint:
        """The curve's point, with the best optimum of another family at its speed (if any)."""
        point = outcome.point
        others = [o for o in self.outcomes.get(point.wind_speed_reference, [])
                  if o.verified and o.point.provenance.family != point.provenance.family]
        if not others or not point.verified:
            return point
        # ties by family name: the outcomes' order depends on when each pass got there
        other = max(others, key=lambda o: (o.point.power, o.point.provenance.family))
        return replace(point, alternative=Alternative(other.point.provenance.family,
                                                      other.point.power))


def family_rows(found: dict[tuple[str, float], Outcome],
                points: list[PowerCurvePoint]) -> list[FamilyRow]:
    """The search's optima (by (guess, anchor speed)): anchor, guess, features, and how many of
    the curve's ``points`` descend from each."""
    rows = []
    for (guess, anchor), outcome in sorted(found.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        p = outcome.point
        family = p.provenance.family
        rows.append(FamilyRow(
            family, anchor, guess, p.status, p.power if p.verified else math.nan,
            p.summary.period, p.summary.tether_length_min, p.summary.tether_length_max,
            p.strokes, p.winding,
            sum(q.verified and q.provenance.family == family for q in points)))
    return rows
