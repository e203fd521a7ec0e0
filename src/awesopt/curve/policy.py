"""The sweep's policy: every knob of the power-curve sweep in one frozen record, passed in and
hashed into the store key (``asdict(policy)``; the ``base_`` knobs only from a base). What each
value is and why is said here in a line; the measurements that chose them are in
``docs/tuning.md``."""

from __future__ import annotations

from dataclasses import dataclass, replace

from awesopt.cycle.multistart import WARM_STEP_ITERATIONS
from awesopt.ocp.guess import GUESSES


@dataclass(frozen=True)
class SweepPolicy:
    """How :class:`awesopt.curve.sweep.Sweep` searches, continues and checks a power curve.

    Attributes
    ----------
    anchors : tuple of float
        Anchor wind speeds of the family search [m/s], in order of priority; each moves to the
        nearest feasible speed of the grid (:func:`anchor_speeds`). Low speeds belong among
        them: the best AP2 family at 10 m/s is reached only from below (docs/tuning.md).
    anchor_gap : float
        An anchor that falls within this of one placed before it is left out [m/s].
    starts : tuple of (str, int)
        The search's cold starts: a guess of :data:`awesopt.ocp.guess.GUESSES` and the index of
        its anchor in ``anchors``; starts at an anchor left out are dropped.
    max_halvings : int
        A failed (or jumped) continuation step is retried through its midpoint, recursively,
        this many times.
    midpoint_decimals : int
        Where a step's midpoint is rounded [m/s decimals]: a midpoint is not a stored point.
    continuation_iterations : int
        IPOPT iteration limit of a continuation warm step (each leg of a subdivided step too):
        a step that fails diverges slowly and grows costly.
    jump_drop : float
        A verified step up in wind into another family with this much less power (relative)
        than its start is retried through its midpoint.
    max_branches : int
        A continuation pass follows at most this many families at once (a runner-up's failed
        step is not subdivided: that branch ends).
    branch_margin : float
        ... the next best within this fraction of the best's power.
    give_up_after : int
        After this many consecutive wind speeds without a converged optimum, a pass stops.
    improvement : float
        A candidate replaces a point when its verified power is higher by this fraction.
    max_rounds : int
        At most this many consistency rounds.
    consistency_iterations : int
        IPOPT iteration limit of a consistency warm start (not subdivided): the long ones
        improve nothing measurable.
    refinement : float
        The refinement's grid has this many times the configuration's intervals (rounded up).
    grid_tolerance : float
        The infill (with an error estimate, :class:`awesopt.curve.sweep.Sweep`) solves the
        midpoint of each interval of the curve whose estimated share of the AEP's interpolation
        error exceeds this fraction of the AEP times the interval's share of the curve's span;
        so the estimates sum to at most this [-].
    finest_step : float
        ... but not of an interval this short or shorter [m/s]: the infill's midpoints lie on
        the grid of this step from the coarse grid's points.
    infill_rounds : int
        At most this many rounds of midpoints.
    base_search : bool
        From a base (:meth:`~awesopt.curve.sweep.Sweep.from_base`), the search's cold starts
        run too, beside the base phase, and decide whether the case's own continuation runs.
    base_margin : float
        ... it runs where a cold start's verified optimum lands more than this fraction above
        the curve from the base at its anchor [-] (0.5 %: above the from-base curve's own
        spread against a cold curve where both find the same family, 0.03 %, docs/tuning.md).
    base_contenders : float
        From a base with its search's optima (a site's later profiles), a family carried to
        the case is solved beside the base phase only where it lay at most this fraction below
        the base's curve at its anchor; the others only if the case's own continuation runs
        [-] (3 %: across AWESPA's ERA5 profiles a family's place against the curve moved by at
        most 1.5 points, docs/tuning.md).
    """

    anchors: tuple[float, ...] = (10.0, 4.0, 16.0, 7.0)
    anchor_gap: float = 3.0
    starts: tuple[tuple[str, int], ...] = (("lemniscate", 0), ("stroke", 0), ("lemniscate", 1),
                                           ("wide", 1), ("side", 2), ("circle", 3))
    max_halvings: int = 2
    midpoint_decimals: int = 4
    continuation_iterations: int = WARM_STEP_ITERATIONS
    jump_drop: float = 0.03
    max_branches: int = 2
    branch_margin: float = 0.02
    give_up_after: int = 2
    improvement: float = 1e-3
    max_rounds: int = 4
    consistency_iterations: int = 150
    refinement: float = 1.5
    grid_tolerance: float = 1e-3
    finest_step: float = 0.5
    infill_rounds: int = 3
    base_search: bool = True
    base_margin: float = 0.005
    base_contenders: float = 0.03

    def __post_init__(self):
        object.__setattr__(self, "anchors", tuple(float(a) for a in self.anchors))
        object.__setattr__(self, "starts", tuple((str(g), int(i)) for g, i in self.starts))
        for name in ("base_margin", "base_contenders"):
            if not 0.0 <= getattr(self, name) < 1.0:
                raise ValueError(f"{name} = {getattr(self, name)!r}: expected a fraction, 0 to 1")
        for guess, index in self.starts:
            if guess not in GUESSES:
                raise ValueError(f"guess {guess!r}: expected one of {sorted(GUESSES)}")
            if not 0 <= index:
                raise ValueError(f"start ({guess!r}, {index}): an anchor index is >= 0")

    def with_starts_at(self, starts) -> SweepPolicy:
        """This policy with the cold starts given as (guess, anchor speed [m/s]) pairs, each
        speed one of :attr:`anchors`."""
        indexed = []
        for guess, speed in starts:
            if float(speed) not in self.anchors:
                raise ValueError(f"start ({guess!r}, {speed:g} m/s): not at an anchor "
                                 f"({', '.join(f'{a:g}' for a in self.anchors)} m/s)")
            indexed.append((guess, self.anchors.index(float(speed))))
        return replace(self, starts=tuple(indexed))


def anchor_speeds(feasible: list[float], policy: SweepPolicy = SweepPolicy()) -> dict[float, float]:
    """Where each anchor falls on the grid: anchor -> the nearest feasible grid speed [m/s], in
    the anchors' order of priority, leaving out an anchor that falls within the policy's
    ``anchor_gap`` of one placed before it.

    >>> anchor_speeds([9.5, 10.0, 10.5])
    {10.0: 10.0}
    >>> anchor_speeds([float(w) for w in range(1, 22)])
    {10.0: 10.0, 4.0: 4.0, 16.0: 16.0, 7.0: 7.0}
    """
    placed: dict[float, float] = {}
    if not feasible:
        return placed
    for anchor in policy.anchors:
        speed = feasible[min(range(len(feasible)), key=lambda i: abs(feasible[i] - anchor))]
        if all(abs(speed - other) >= policy.anchor_gap for other in placed.values()):
            placed[anchor] = float(speed)
    return placed


def placed_starts(feasible: list[float], policy: SweepPolicy) -> list[tuple[str, float]]:
    """The search's cold starts on the grid: (guess, anchor speed [m/s]), in the policy's
    order, without repeats; those at an anchor that was left out are dropped."""
    placed = anchor_speeds(feasible, policy)
    starts: list[tuple[str, float]] = []
    for guess, index in policy.starts:
        if index < len(policy.anchors) and policy.anchors[index] in placed:
            start = (guess, placed[policy.anchors[index]])
            if start not in starts:
                starts.append(start)
    return starts
