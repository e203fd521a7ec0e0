"""The power curve as data: its points with their provenance, the derived cut-in, rated and
cut-out values, and its CSV tables. The sweep that computes it is :mod:`awesopt.curve.sweep`;
a curve is read from a CSV file by :mod:`awesopt.curve.csv_reader`, back from a run's records by
:mod:`awesopt.curve.records`.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from awesopt.cycle.summary import CycleSummary, Grid
from awesopt.files import write_atomically
from awesopt.model.units import column_name

#: Phases of a sweep that can produce a point (:class:`Provenance`).
PHASES = ("search", "continuation", "base", "consistency", "infill", "refinement", "envelope",
          "skipped")


@dataclass(frozen=True)
class Provenance:
    """How a point's cycle was obtained.

    Attributes
    ----------
    phase : str
        One of :data:`PHASES`: the family search (a cold start at an anchor), the continuation
        (a warm start from the neighbour of a pass), the consistency pass (a warm start from the
        neighbour of the finished curve), the infill (a midpoint the AEP's interpolation needed,
        warm-started from a neighbour), the refinement (a solve on a finer grid, for a point
        the default grid could not verify), the envelope bound (infeasible, no solve) or skipped
        (not attempted); ``base``: a warm start from another system's cycle at this speed or
        the nearest (a study case from its base case's curve).
    start : str
        ``"cold"`` (from a generated guess), ``"warm"``, ``"none"``, or ``"given"`` (a cycle
        handed to the sweep to start from: a base case's).
    origin : float or None
        Wind speed of the warm start [m/s].
    origin_cycle : str
        Digest of the warm start's cycle (:func:`awesopt.cycle.result.cycle_digest`).
    via : tuple of float
        Intermediate wind speeds of a step that was subdivided after a failure [m/s].
    family : str
        The search start this optimum descends from, e.g. ``"lemniscate at 4 m/s"``.
    intervals : int
        Collocation intervals of the grid the cycle was solved on, where that is not the
        configuration's (a refined point); 0 otherwise.
    """

    phase: str
    start: str
    origin: float | None = None
    origin_cycle: str = ""
    via: tuple[float, ...] = ()
    family: str = ""
    intervals: int = 0

    def __post_init__(self):
        if self.phase not in PHASES:
            raise ValueError(f"phase {self.phase!r}: expected one of {PHASES}")
        object.__setattr__(self, "via", tuple(float(v) for v in self.via))

    def __str__(self) -> str:
        if self.start == "warm":
            text = f"warm from {self.origin:g} m/s"
            if self.via:
                text += " via " + ", ".join(f"{v:g}" for v in self.via) + " m/s"
            if self.intervals:
                text += f" on {self.intervals} intervals"
        elif self.start == "cold":
            text = "cold"
        else:
            text = self.phase
        if self.family:
            text += f" [{self.family}]"
        return f"{self.phase}: {text}" if self.start != "none" else text


@dataclass(frozen=True)
class Alternative:
    """The best optimum of another family found at a point's speed, which the curve did not
    follow."""

    family: str    #: the search start it descends from
    power: float   #: its cycle-average electrical power [W]


@dataclass
class PowerCurvePoint:
    """One wind speed of the power curve.

    Attributes
    ----------
    wind_speed_reference : float
        [m/s]
    status : str
        ``"verified"``, ``"unverified"`` (converged, failed a check), ``"infeasible"`` (no cycle
        exists) or ``"failed"`` (the solver gave up).
    reason : str
        Why, for anything but verified.
    provenance : Provenance
        How it was obtained (phase, warm start, family).
    summary : CycleSummary
        What the cycle amounts to [SI]; NaN without a cycle.
    iterations : int
        IPOPT iterations spent on this point.
    seconds : float
        Wall time spent on this point.
    strokes, winding : int
        Family features of the cycle (:class:`awesopt.cycle.families.Features`); 0 without a cycle.
    alternative : Alternative or None
        Where another family was found at this speed, the best of the candidates the curve did
        not follow.
    """

    wind_speed_reference: float
    status: str
    reason: str
    provenance: Provenance
    summary: CycleSummary
    iterations: int
    seconds: float
    strokes: int = 0
    winding: int = 0
    alternative: Alternative | None = None

    def __post_init__(self):                          # a record read from disk: dicts
        if isinstance(self.provenance, dict):
            self.provenance = Provenance(**self.provenance)
        if isinstance(self.summary, dict):
            self.summary = CycleSummary.from_dict(self.summary)
        if isinstance(self.alternative, dict):
            self.alternative = Alternative(**self.alternative) if self.alternative else None

    @property
    def verified(self) -> bool:
        return self.status == "verified"

    @property
    def power(self) -> float:
        return self.summary.average_power_electrical

    @property
    def source(self) -> str:
        """The provenance as one line of text."""
        return str(self.provenance)


def cycle_folder(wind_speed: float) -> str:
    """Where a curve point's cycle is written, relative to the results folder:
    ``cycles/w_10.00`` for 10 m/s (two decimals, the curve's resolution; sorted by speed)."""
    return f"cycles/w_{wind_speed:05.2f}"


@dataclass(frozen=True)
class FamilyRow:
    """One optimum of the sweep's family search (a row of ``families.csv``)."""

    family: str                      #: its name, e.g. "stroke at 10 m/s"
    anchor: float                    #: the anchor wind speed it was found at [m/s]
    guess: str                       #: the generated guess it started from
    status: str                      #: verified, unverified or failed
    average_power_electrical: float  #: [W]; NaN unless verified
    period: float                    #: [s]
    tether_length_min: float         #: [m]
    tether_length_max: float         #: [m]
    strokes: int                     #: reel-out strokes per cycle
    winding: int                     #: winding number of the path
    curve_points: int                #: verified curve points that descend from it

    def as_record(self) -> dict:
        """The row by column name of ``families.csv`` (units in the names)."""
        return {FAMILY_COLUMNS.get(f.name, f.name): getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class CurveMeta:
    """How a sweep made its curve."""

    grid: Grid                         #: the configuration's collocation grid
    phases_s: dict[str, float]         #: seconds per phase of the sweep
    consistency_rounds: int            #: rounds the consistency phase ran
    families: list[FamilyRow]          #: the search's optima
    asked: tuple[float, ...] = ()      #: the grid the sweep was given [m/s]
    adaptive: bool = False             #: whether the infill added midpoints where needed


@dataclass
class PowerCurve:
    """Points sorted by wind speed, with the derived cut-in, rated and cut-out values.

    ``cycles`` holds the cycle behind each point that has one (verified or not), by wind speed
    [m/s], in memory: :func:`awesopt.outputs.write.write_cycles` writes them to
    :func:`cycle_folder`, and ``power_curve.csv`` names that folder in its ``cycle`` column.
    ``search_cycles`` holds the family search's converged optima by start (guess, anchor speed
    [m/s]), in memory only: another system's sweep may carry them
    (:class:`~awesopt.curve.sweep.Sweep`'s ``base_families``).
    """

    points: list[PowerCurvePoint]
    fingerprint: str = ""
    meta: CurveMeta | None = None
    cycles: dict = field(default_factory=dict, repr=False, compare=False)
    search_cycles: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self):
        self.points = sorted(self.points, key=lambda p: p.wind_speed_reference)

    @property
    def wind_speeds(self) -> np.ndarray:
        return np.array([p.wind_speed_reference for p in self.points])

    @property
    def power(self) -> np.ndarray:
        """Average electrical power [W] (NaN where no verified cycle)."""
        return np.array([p.power if p.verified else np.nan for p in self.points])

    def verified_curve(self) -> tuple[np.ndarray, np.ndarray]:
        """Wind speeds [m/s] and power [W] of the verified points only."""
        mask = np.array([p.verified for p in self.points], dtype=bool)
        return self.wind_speeds[mask], self.power[mask]

    @property
    def status_counts(self) -> dict[str, int]:
        """How many points have each status."""
        return {s: sum(p.status == s for p in self.points)
                for s in ("verified", "unverified", "infeasible", "failed")}

    @property
    def cut_in(self) -> float:
        """Lowest wind speed of net positive power [m/s] (linear interpolation at the first
        sign change; the first verified speed if the curve starts positive; NaN if never)."""
        w, p = self.verified_curve()
        for i in range(len(w)):
            if p[i] > 0:
                if i == 0:
                    return float(w[0])
                return float(w[i - 1] + (w[i] - w[i - 1]) * (0 - p[i - 1]) / (p[i] - p[i - 1]))
        return math.nan

    @property
    def rated_power(self) -> float:
        """Largest verified average power [W]."""
        _, p = self.verified_curve()
        return float(np.max(p)) if p.size else math.nan

    @property
    def peak_wind_speed(self) -> float:
        """Wind speed of the largest verified average power [m/s]."""
        w, p = self.verified_curve()
        return float(w[np.argmax(p)]) if p.size else math.nan

    @property
    def rated_wind_speed(self) -> float:
        """Lowest wind speed at which 99 % of the rated power is reached [m/s]."""
        w, p = self.verified_curve()
        return float(w[np.argmax(p >= 0.99 * self.rated_power)]) if p.size else math.nan

    @property
    def cut_out(self) -> float:
        """Highest verified wind speed at or above rated [m/s]: the end of the range the energy
        yield integrates (a point inside it without a verified cycle is bridged by linear
        interpolation between its verified neighbours: see :attr:`gaps`)."""
        w, _ = self.verified_curve()
        above = w[w >= self.rated_wind_speed] if w.size else w
        return float(above[-1]) if above.size else math.nan

    @property
    def gaps(self) -> list[float]:
        """Wind speeds between the first and the last verified point without a verified cycle
        [m/s]: the energy yield interpolates across them."""
        w, _ = self.verified_curve()
        if w.size < 2:
            return []
        return [p.wind_speed_reference for p in self.points
                if w[0] < p.wind_speed_reference < w[-1] and not p.verified]

    # ------------------------------------------------------------------------------------------
    def _table(self) -> tuple[list[str], list[list]]:
        """The points as a header (unit-suffixed names) and a row of values per wind speed."""
        header = ([column_name("wind_speed_reference"), "status"]
                  + [column_name(c) for c in CycleSummary.names()]
                  + ["strokes", "winding", "family", "other_family",
                     column_name("other_family_power"), "iterations", column_name("solve_time"), "source",
                     "reason", "cycle"])
        rows = []
        for p in self.points:
            other = p.alternative or Alternative("", math.nan)
            w = p.wind_speed_reference
            rows.append([w, p.status] + [float(v) for v in p.summary.as_dict().values()]
                        + [p.strokes, p.winding, p.provenance.family, other.family,
                           float(other.power), p.iterations,
                           round(p.seconds, 3), p.source, p.reason,
                           cycle_folder(w) if w in self.cycles else ""])
        return header, rows

    def to_csv(self, path: str | Path) -> Path:
        """One row per wind speed: status, powers, period, reel-out/in, tension, tether range,
        family, provenance, reason, and the folder of its cycle."""
        header, rows = self._table()
        table = io.StringIO(newline="")
        writer = csv.writer(table)
        writer.writerow(header)
        for row in rows:
            writer.writerow([repr(v) if isinstance(v, float) else v for v in row])
        return write_atomically(path, table.getvalue())

    def to_frame(self):
        """The points as a pandas DataFrame indexed by the wind speed
        (``wind_speed_reference_m_s``), with the columns of ``power_curve.csv``."""
        import pandas as pd

        header, rows = self._table()
        return pd.DataFrame(rows, columns=header).set_index(header[0])

    def families_to_csv(self, path: str | Path) -> Path:
        """The optima of the sweep's family search (``meta.families``), one row each
        (:class:`FamilyRow`), the column names with their units."""
        table = io.StringIO(newline="")
        writer = csv.writer(table)
        writer.writerow([FAMILY_COLUMNS.get(f.name, f.name) for f in fields(FamilyRow)])
        for row in self.meta.families if self.meta else []:
            writer.writerow(row.as_record().values())
        return write_atomically(path, table.getvalue())


#: The columns of ``families.csv`` whose names carry a unit (the others are names as they are).
FAMILY_COLUMNS = {n: column_name(n) for n in (
    "anchor", "average_power_electrical", "period", "tether_length_min", "tether_length_max")}
