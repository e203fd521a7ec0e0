"""Families of local optima: the features that tell two power-optimal cycles apart.

The periodic OCP is non-convex. Its local optima at one wind speed differ mainly in the stroke
(tether range and period split between reel-out and reel-in), in how many reel-out strokes one
period holds, and in the pattern: a lemniscate (the path's projection winds 0 times around its
centre) or a circle (+1 or -1, the sign giving the direction). These features are computed from a
cycle alone, so that every optimum a sweep finds can be classified and tabulated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from awesopt.cycle.result import CycleResult
from awesopt.model.variables import STATES

#: Two optima are of the same family when their integer features agree and their tether ranges
#: and periods differ by less than these [m], [s]: more than a family drifts per step, less
#: than families differ at one speed (docs/tuning.md).
SAME_TETHER = 60.0
SAME_PERIOD = 6.0
#: Two optima of one family whose powers differ by at most this fraction are the same optimum
#: found twice; only more than this makes one start better than another (as a sweep's
#: candidate replaces a point: ``SweepPolicy.improvement``).
SAME_POWER = 1e-3


@dataclass(frozen=True)
class Features:
    """What distinguishes one local optimum from another.

    Attributes
    ----------
    power : float
        Average electrical power [W].
    period : float
        [s]
    tether_length_min, tether_length_max : float
        [m]
    strokes : int
        Reel-out strokes per period (runs of positive reel speed around the closed cycle).
    winding : int
        Winding number of the pattern around its centre, seen from the ground station: 0 for a
        lemniscate, +1 or -1 for a circle (positive: counter-clockwise seen from the ground
        station looking downwind), n for n loops.
    """

    power: float
    period: float
    tether_length_min: float
    tether_length_max: float
    strokes: int
    winding: int

    @property
    def pattern(self) -> str:
        if self.winding == 0:
            return "lemniscate"
        turn = "ccw" if self.winding > 0 else "cw"
        return f"{abs(self.winding)} loop{'s' if abs(self.winding) > 1 else ''} {turn}"

    def same_family(self, other: "Features") -> bool:
        return (self.strokes == other.strokes and self.winding == other.winding
                and abs(self.tether_length_min - other.tether_length_min) < SAME_TETHER
                and abs(self.tether_length_max - other.tether_length_max) < SAME_TETHER
                and abs(self.period - other.period) < SAME_PERIOD)

    def describe(self) -> str:
        return (f"{self.pattern}, {self.strokes} stroke{'s' if self.strokes != 1 else ''}, tether "
                f"{self.tether_length_min:.0f}-{self.tether_length_max:.0f} m, period "
                f"{self.period:.1f} s")


def reel_out_strokes(reel_speed: np.ndarray) -> int:
    """Runs of positive reel speed on a closed cycle (the last sample joins the first).

    >>> reel_out_strokes(np.array([-1.0, 1.0, 2.0, -1.0, 1.0, -1.0]))
    2
    """
    positive = np.asarray(reel_speed) > 0
    if positive.all():
        return 1
    starts = positive & ~np.roll(positive, 1)
    return int(starts.sum())


def winding_number(positions: np.ndarray) -> int:
    """How many times the pattern, seen from the origin, winds around its centre.

    The unit directions p/|p| are projected on the plane normal to their mean, around their
    mean; the unwrapped polar angle over the closed path, divided by 2 pi and rounded. The frame
    is the ground station's with z down (the model's): seen from the ground station looking
    along the mean direction, positive means counter-clockwise.

    Parameters
    ----------
    positions : ndarray, shape (M, 3)
        Aircraft positions along one period [m], first and last sample one period apart.
    """
    p = np.asarray(positions, dtype=float)
    e = p / np.linalg.norm(p, axis=1, keepdims=True)
    m = e.mean(axis=0)
    m /= np.linalg.norm(m)
    a = np.cross(m, [0.0, 0.0, 1.0])
    if np.linalg.norm(a) < 1e-9:
        a = np.cross(m, [0.0, 1.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(m, a)
    q = np.column_stack([e @ a, e @ b])
    q -= q.mean(axis=0)
    angle = np.unwrap(np.arctan2(q[:, 1], q[:, 0]))
    closed = angle[-1] - angle[0]
    return int(round(closed / (2 * math.pi)))


def features(result: CycleResult) -> Features:
    """The family features of a converged cycle."""
    s = result.summary
    positions = np.column_stack([result.states[n]
                                 for n in STATES.names[STATES.block("position")]])
    return Features(power=float(s.average_power_electrical), period=float(s.period),
                    tether_length_min=float(s.tether_length_min),
                    tether_length_max=float(s.tether_length_max),
                    strokes=reel_out_strokes(result.states["reel_speed"][1:]),
                    winding=winding_number(positions))
