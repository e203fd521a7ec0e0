"""The wind speeds of a sweep: the grids a user asks for (checked before anything is built), and
the :class:`WindGrid` a sweep runs on (the speeds asked, those solved, the feasible ones, and
the envelope's proved limit), built once and derived, never changed in place."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from awesopt.config import System
from awesopt.errors import InputError
from awesopt.model.feasibility import highest_feasible_wind_speed, infeasibility

#: Wind speeds of a curve are rounded to this many decimals (0.01 m/s): the curve's resolution,
#: and the key of a stored point.
WIND_SPEED_DECIMALS = 2


#: The highest wind speed a sweep or a cycle is asked for [m/s]: far above any cut-out (the
#: envelope's own limit, :func:`awesopt.model.feasibility.highest_feasible_wind_speed`, is about 21 m/s
#: for the AP2), low enough that a typing slip (1000 for 10.00) is caught.
MAX_WIND_SPEED = 60.0
#: The most wind speeds one sweep takes: a point costs seconds to minutes, so a longer grid is
#: a slip (a step of 1e-3 for 1e-1), refused before anything is built.
MAX_WIND_SPEEDS = 1000


def grid_from_range(start: float, stop: float, step: float) -> np.ndarray:
    """The wind speeds start, start + step, ... up to stop [m/s] (inclusive), checked before the
    grid is built: finite, 0 <= start <= stop <= :data:`MAX_WIND_SPEED`, at most
    :data:`MAX_WIND_SPEEDS` speeds.

    Raises
    ------
    InputError
        Naming the bound that is broken.
    """
    if not all(math.isfinite(v) for v in (start, stop, step)):
        raise InputError("need finite numbers")
    if not (0 <= start <= stop <= MAX_WIND_SPEED and step > 0):
        raise InputError(f"need 0 <= START <= STOP <= {MAX_WIND_SPEED:g} m/s and STEP > 0")
    steps = (stop - start) / step + 1e-9            # a float: a step of 1e-300 is no 300-digit int
    if steps + 1 > MAX_WIND_SPEEDS:
        raise InputError(f"{'more than ' + str(MAX_WIND_SPEEDS) if steps > 1e6 else math.floor(steps) + 1}"
                         f" wind speeds; a sweep takes at most {MAX_WIND_SPEEDS} (a larger STEP?)")
    count = math.floor(steps) + 1
    return wind_speed_grid(start + step * np.arange(count))


def default_wind_speeds() -> np.ndarray:
    """1 to 25 m/s in steps of 0.5 m/s (49 speeds)."""
    return wind_speed_grid(np.arange(1.0, 25.0 + 1e-9, 0.5))


def coarse_wind_speeds() -> np.ndarray:
    """1 to 25 m/s in steps of 1 m/s (25 speeds): the grid an adaptive sweep starts from, its
    infill adding midpoints where the curve bends (:class:`awesopt.curve.sweep.Sweep`)."""
    return wind_speed_grid(np.arange(1.0, 25.0 + 1e-9, 1.0))


def wind_speed_grid(speeds) -> np.ndarray:
    """The sorted wind speeds of a sweep [m/s], each rounded to 0.01 m/s, the resolution at which
    points are stored (:data:`WIND_SPEED_DECIMALS`).

    Raises
    ------
    InputError
        For an empty list, more than :data:`MAX_WIND_SPEEDS` speeds, a speed that is not a
        number from 0 to :data:`MAX_WIND_SPEED`, or two speeds that round to the same 0.01 m/s
        (e.g. 22.005 and 22.01).
    """
    try:
        raw = np.asarray(speeds, dtype=float)
    except (TypeError, ValueError):
        raise InputError("wind speeds: expected a list of numbers [m/s]") from None
    if raw.ndim != 1 or raw.size == 0:
        raise InputError("wind speeds: expected a non-empty list of numbers [m/s]")
    if raw.size > MAX_WIND_SPEEDS:
        raise InputError(f"{raw.size} wind speeds; a sweep takes at most {MAX_WIND_SPEEDS}")
    bad = raw[~(np.isfinite(raw) & (raw >= 0) & (raw <= MAX_WIND_SPEED))]
    if bad.size:
        raise InputError(f"wind speed {float(bad[0])!r}: must be a number from 0 to "
                         f"{MAX_WIND_SPEED:g} m/s")
    rounded = np.round(raw, WIND_SPEED_DECIMALS)
    order = np.argsort(rounded, kind="stable")
    for a, b in zip(order[:-1], order[1:]):
        if rounded[a] == rounded[b] and raw[a] != raw[b]:
            raise InputError(f"wind speeds {raw[a]:g} and {raw[b]:g} m/s both round to "
                             f"{rounded[a]:.{WIND_SPEED_DECIMALS}f} m/s, the resolution of the "
                             "power curve: space them at least 0.01 m/s apart")
    return np.unique(rounded)




@dataclass(frozen=True)
class WindGrid:
    """The wind speeds of one sweep [m/s].

    Attributes
    ----------
    asked : tuple of float
        The grid given (part of the store key).
    speeds : tuple of float
        The curve's speeds: the grid given, with those a base or the infill added.
    feasible : tuple of float
        The speeds of :attr:`speeds` where a cycle may exist (the envelope's tests).
    limit : float
        The envelope's proved wind limit
        (:func:`~awesopt.model.feasibility.highest_feasible_wind_speed`).
    """

    system: System = field(compare=False, repr=False)
    asked: tuple[float, ...]
    speeds: tuple[float, ...]
    feasible: tuple[float, ...]
    limit: float

    @classmethod
    def of(cls, system: System, speeds, joined=()) -> WindGrid:
        """The grid of ``speeds`` (:func:`wind_speed_grid`) for ``system``, with the feasible
        speeds of ``joined`` strictly inside it added (a base's own speeds)."""
        asked = tuple(float(w) for w in wind_speed_grid(speeds))
        grid = cls(system, asked, asked, (), highest_feasible_wind_speed(system))
        inside = [w for w in joined if asked[0] < w < asked[-1] and grid.feasible_at(w)]
        return grid.with_speeds(sorted(set(asked) | set(inside)))

    def feasible_at(self, w: float) -> bool:
        """Whether a cycle may exist at ``w`` [m/s]
        (:func:`~awesopt.model.feasibility.infeasibility` is None)."""
        return infeasibility(self.system, w) is None

    def reason(self, w: float) -> str | None:
        """Why no cycle exists at ``w`` [m/s], or None."""
        return infeasibility(self.system, w)

    def with_speeds(self, speeds) -> WindGrid:
        """This grid on ``speeds`` (rounded and sorted), their feasible ones re-derived."""
        speeds = tuple(float(w) for w in wind_speed_grid(speeds))
        return replace(self, speeds=speeds,
                       feasible=tuple(w for w in speeds if self.feasible_at(w)))

    def without(self, dropped) -> WindGrid:
        """This grid without the speeds ``dropped``."""
        return self.with_speeds([w for w in self.speeds if w not in set(dropped)])

    def joined(self, added) -> WindGrid:
        """This grid with the speeds ``added`` (the infill's midpoints)."""
        return self.with_speeds(sorted(set(self.speeds) | set(added)))

    def passes(self, anchors) -> tuple[list[float], list[float]]:
        """The continuation's ``up`` speeds (from the lowest of ``anchors``) and ``down`` speeds
        (from the highest down), both empty without an anchor."""
        if not anchors:
            return [], []
        lowest, highest = min(anchors), max(anchors)
        return ([w for w in self.feasible if w >= lowest],
                [w for w in self.feasible if w <= highest][::-1])

    def closing(self, origin: float, target: float) -> bool:
        """Whether a step from ``origin`` up to ``target`` [m/s] ends closer to :attr:`limit`
        than it is long: where the envelope closes, the optimum changes fast and its power falls
        steeply (:meth:`awesopt.curve.stepping.Stepper.step`)."""
        return target > origin and self.limit - target < target - origin
