"""The small records of a cycle that the layers above carry without its trajectories (and
without CasADi): what it amounts to, and the grid it was solved on."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields


@dataclass(frozen=True)
class CycleSummary:
    """What a cycle amounts to, in SI units (names and units in :mod:`awesopt.model.units`);
    NaN throughout for a point without a cycle (:meth:`missing`)."""

    average_power_electrical: float   #: cycle-average electrical power [W]
    average_power_mechanical: float   #: cycle-average mechanical power [W]
    period: float                     #: [s]
    energy_per_cycle: float           #: electrical energy per cycle [J]
    reel_out_power: float             #: average electrical power while reeling out [W]
    reel_in_power: float              #: average electrical power while reeling in [W]
    reel_out_time: float              #: time spent reeling out per cycle [s]
    reel_in_time: float               #: time spent reeling in per cycle [s]
    tension_max: float                #: maximum tether tension [N]
    tether_length_min: float          #: [m]
    tether_length_max: float          #: [m]
    altitude_min: float               #: [m]
    altitude_max: float               #: [m]

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The quantities, in order."""
        return tuple(f.name for f in fields(cls))

    @classmethod
    def missing(cls) -> CycleSummary:
        """The summary of a point without a cycle: every quantity NaN."""
        return cls(*[math.nan] * len(fields(cls)))

    @classmethod
    def from_dict(cls, values: dict) -> CycleSummary:
        """From a name -> value mapping (a record read from disk); NaN where one is missing."""
        return cls(*[float(values.get(name, math.nan)) for name in cls.names()])

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


@dataclass(frozen=True)
class Grid:
    """The collocation grid a cycle was solved on."""

    intervals: int   #: Radau collocation intervals over the period
    degree: int      #: collocation points per interval
