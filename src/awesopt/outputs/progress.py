"""How a sweep's progress is shown: a live bar on a terminal (tqdm), plain lines in a log or pipe.

Both show the phase, the steps done of the phase and of the whole sweep, the time elapsed and an
estimate of the time left (from the steps solved in this run: resumed ones cost nothing).
"""

from __future__ import annotations

import math
import time

from awesopt.curve.ledger import SweepProgress

#: The width a plain progress line keeps within [characters].
LINE_WIDTH = 100


def clock(seconds: float) -> str:
    """``m:ss``, or ``h:mm:ss`` from an hour; ``?`` when not known.

    >>> clock(75.2), clock(3725.0), clock(math.nan)
    ('1:15', '1:02:05', '?')
    """
    if not math.isfinite(seconds):
        return "?"
    s = int(round(seconds))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


#: What a step costs relative to a continuation step, by phase, until this run has measured
#: that phase (:class:`Estimate`); fitted to a whole ``ap2`` curve's timeline
#: (``tests/data/timeline_ap2.jsonl``, docs/tuning.md).
PRIOR_COST = {"search": 4.0, "continuation": 1.0, "base": 1.0, "consistency": 0.4,
              "infill": 1.2, "refinement": 2.0}
#: Steps of a phase this run must have solved before their mean replaces the prior.
MEASURED_STEPS = 3


class Estimate:
    """Time elapsed and left, from this run's own steps: the wall time of each phase's solved
    steps (resumed ones cost nothing), the steps left in each phase begun, and the rest of the
    sweep's plan at the cost of a consistency step; a phase measured on fewer than
    :data:`MEASURED_STEPS` steps costs its :data:`PRIOR_COST` times this run's pooled cost of a
    continuation step."""

    def __init__(self):
        self.start = time.perf_counter()
        self.solved: dict[str, int] = {}
        self.seconds: dict[str, float] = {}
        self.steps_left: dict[str, int] = {}
        self._last = self.start

    def update(self, step: SweepProgress, now: float | None = None) -> None:
        now = time.perf_counter() if now is None else now
        if not step.resumed:
            self.solved[step.phase] = self.solved.get(step.phase, 0) + 1
            self.seconds[step.phase] = self.seconds.get(step.phase, 0.0) + now - self._last
        self._last = now
        self.steps_left[step.phase] = max(step.total - step.done, 0)

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def cost(self, phase: str) -> float:
        """Wall seconds a step of ``phase`` is expected to take (NaN before any solved step)."""
        if self.solved.get(phase, 0) >= MEASURED_STEPS:
            return self.seconds[phase] / self.solved[phase]
        weight = sum(n * PRIOR_COST.get(p, 1.0) for p, n in self.solved.items())
        unit = sum(self.seconds.values()) / weight if weight else math.nan
        return unit * PRIOR_COST.get(phase, 1.0)

    def left(self, step: SweepProgress) -> float:
        """Seconds left: each begun phase's steps left at its cost, the rest of the plan at a
        consistency step's."""
        if not self.solved:
            return math.nan
        begun = sum(self.steps_left.values())
        later = max(step.planned - step.finished - begun, 0)
        return (sum(n * self.cost(p) for p, n in self.steps_left.items() if n)
                + later * self.cost("consistency"))


def _power(step: SweepProgress) -> str:
    point = step.point
    return (f"{point.power / 1e3:6.2f} kW" if point.status in ("verified", "unverified")
            else "    --   ")


def progress_line(step: SweepProgress, elapsed: float, left: float) -> str:
    """One plain line (at most :data:`LINE_WIDTH` characters) of a sweep's step."""
    line = (f"{step.phase:<12} {step.done:3d}/{step.total:<3d} "
            f"w {step.point.wind_speed_reference:5.2f} m/s {_power(step)}  {step.outcome:<10}"
            f"{' (resumed)' if step.resumed else ''}  all {step.finished}/{step.planned}, "
            f"{clock(elapsed)} elapsed, about {clock(left)} left")
    return line[:LINE_WIDTH]


class TextProgress:
    """A plain line per step on ``stream`` (a log file, a pipe)."""

    def __init__(self, stream):
        self.stream = stream
        self.estimate = Estimate()

    def __call__(self, step: SweepProgress) -> None:
        self.estimate.update(step)
        self.stream.write(progress_line(step, self.estimate.elapsed, self.estimate.left(step))
                          + "\n")
        self.stream.flush()

    def close(self) -> None:
        """Nothing to close (the bar's counterpart)."""


class LiveProgress:
    """One live bar on a terminal (tqdm): phase, steps done of the sweep, elapsed and left, and
    the last step's speed, power and outcome."""

    def __init__(self, stream):
        from tqdm import tqdm

        self.estimate = Estimate()
        self.bar = tqdm(total=1, file=stream, unit="step", dynamic_ncols=True, leave=True,
                        bar_format="{desc} {bar} {n_fmt}/{total_fmt} {postfix}")

    def __call__(self, step: SweepProgress) -> None:
        self.estimate.update(step)
        self.bar.total = step.planned
        self.bar.n = step.finished
        self.bar.set_description_str(f"{step.phase} {step.done}/{step.total}", refresh=False)
        self.bar.set_postfix_str(
            f"w {step.point.wind_speed_reference:.2f} m/s {_power(step).strip()} {step.outcome}, "
            f"{clock(self.estimate.elapsed)} elapsed, about "
            f"{clock(self.estimate.left(step))} left", refresh=False)
        self.bar.refresh()

    def close(self) -> None:
        self.bar.close()


def progress_display(stream):
    """The display for ``stream``: a live bar on a terminal, plain lines otherwise. Call it
    with each :class:`SweepProgress`; ``close()`` it after the sweep."""
    isatty = getattr(stream, "isatty", None)
    return LiveProgress(stream) if isatty is not None and isatty() else TextProgress(stream)
