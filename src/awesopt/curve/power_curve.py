"""The power curve as data: its points with their provenance, the derived cut-in, rated and
cut-out values, and CSV power curves in and out. The sweep that computes it is
:mod:`awesopt.curve.sweep`.
"""

from __future__ import annotations

import csv
import io
import math
import warnings
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Callable

import numpy as np

from awesopt.cycle.summary import CycleSummary, Grid
from awesopt.errors import AwesoptWarning, DataError, InputError, read_user_text
from awesopt.files import write_atomically
from awesopt.model.units import column_name

#: Wind speeds of a curve are rounded to this many decimals (0.01 m/s): the curve's resolution,
#: and the key of a stored point.
WIND_SPEED_DECIMALS = 2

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
    """

    points: list[PowerCurvePoint]
    fingerprint: str = ""
    meta: CurveMeta | None = None
    cycles: dict = field(default_factory=dict, repr=False, compare=False)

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


#: Units a power column may declare (suffix ``_W``, ``_kW``, ``_MW`` or ``[kW]``...) -> factor to W.
POWER_UNITS = {"W": 1.0, "kW": 1e3, "MW": 1e6}
#: Spellings of m/s a wind-speed column may declare.
WIND_UNITS = ("m_s", "m/s", "mps")
#: A power curve whose largest |P| in W lies outside this range gets a warning: its declared unit
#: is probably wrong (a kW curve under _W, say) [W].
PLAUSIBLE_POWER = (100.0, 2e10)


def _declared_unit(name: str) -> str | None:
    """The unit a column name declares: ``power_kW`` -> ``kW``, ``power [kW]`` -> ``kW``."""
    name = name.strip()
    if name.endswith("]") and "[" in name:
        return name[name.rindex("[") + 1:-1].strip()
    for unit in (*WIND_UNITS, *POWER_UNITS):
        if name.endswith("_" + unit):
            return unit
    return None


def _kept_status(path: Path, header: list[str], rows: list) -> str:
    """The status of the rows of awesopt's own curve file that make the curve: ``verified``, or
    ``estimated`` for a quasi-steady curve (with a warning that says what it is)."""
    if "model" not in header:
        return "verified"
    i = header.index("model")
    if not any(len(r) > i and r[i] == "quasi-steady" for _, r in rows):
        return "verified"
    warnings.warn(f"{path}: a quasi-steady estimate (awesopt assess --model quasi-steady), not "
                  "verified cycles", AwesoptWarning, stacklevel=3)
    return "estimated"


def read_power_curve(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Wind speeds [m/s] and power [W] from a CSV power curve.

    Either awesopt's own ``power_curve.csv`` (verified rows only; of a quasi-steady curve, its
    estimated rows, with a warning that says so) or any curve, e.g. a wind
    turbine's, whose first two columns are the wind speed and the power, each naming its unit in
    the header: ``wind_m_s`` (or ``[m/s]``, ``_mps``) and ``power_W``, ``_kW`` or ``_MW`` (or
    ``[kW]``...). Lines starting with ``#`` are comments.

    Raises
    ------
    DataError
        Unreadable or non-UTF-8 file, a header without units, a row that is not numbers, a
        non-finite or negative wind speed, non-finite power, wind speeds that do not increase
        strictly, or fewer than two usable rows.

    Warns
    -----
    AwesoptWarning
        When the largest |P| does not fit the declared unit (outside :data:`PLAUSIBLE_POWER`).
    """
    path = Path(path)
    text = read_user_text(path, "the power curve", DataError, "power curve")
    numbered = [(n, ln) for n, ln in enumerate(text.splitlines(), 1)
                if ln.strip() and not ln.lstrip().startswith("#")]
    if not numbered:
        raise DataError(f"{path}: no header and no rows; expected a wind-speed and a power column")
    header = [h.strip() for h in next(csv.reader([numbered[0][1]]))]
    rows = [(n, next(csv.reader([ln]))) for n, ln in numbered[1:]]
    own_w, own_p = column_name("wind_speed_reference"), column_name("average_power_electrical")
    if own_w in header and own_p in header and "status" in header:
        iw, ip, ist = header.index(own_w), header.index(own_p), header.index("status")
        kept = _kept_status(path, header, rows)
        body = [(n, r) for n, r in rows if len(r) > ist and r[ist] == kept]
        scale, what = 1.0, f"{kept} row"
    else:
        if len(header) < 2:
            raise DataError(f"{path}: expected two columns, wind speed [m/s] and power [W, kW or MW]")
        iw, ip = 0, 1
        if _declared_unit(header[0]) not in WIND_UNITS:
            raise DataError(f"{path}: the wind-speed column {header[0]!r} must name its unit, "
                            "e.g. wind_speed_m_s or 'wind speed [m/s]'")
        unit = _declared_unit(header[1])
        if unit not in POWER_UNITS:
            raise DataError(f"{path}: the power column {header[1]!r} must name its unit as a "
                            "suffix _W, _kW or _MW (or [W], [kW], [MW])")
        body, scale, what = rows, POWER_UNITS[unit], "row"
    data, lines = [], []
    for line, row in body:
        try:
            w, p = float(row[iw]), float(row[ip])
        except (ValueError, IndexError):
            raise DataError(f"{path}: line {line} is not numbers in the columns "
                            f"{header[iw]!r} and {header[ip]!r}: {','.join(row)!r}") from None
        if not (math.isfinite(w) and w >= 0):
            raise DataError(f"{path}: line {line}: wind speed {w!r} must be a finite number >= 0")
        if not math.isfinite(p):
            raise DataError(f"{path}: line {line}: power {p!r} is not a finite number")
        data.append((w, p * scale))
        lines.append(line)
    if len(data) < 2:
        raise DataError(f"{path}: {len(data)} {what}{'' if len(data) == 1 else 's'}; a power curve "
                        "needs at least two")
    w, p = np.array(data).T
    steps = np.flatnonzero(np.diff(w) <= 0)
    if steps.size:
        i = int(steps[0])
        kind = "repeats" if w[i + 1] == w[i] else "is below"
        raise DataError(f"{path}: wind speeds must increase strictly: {w[i + 1]:g} m/s {kind} "
                        f"{w[i]:g} m/s (lines {lines[i]} and {lines[i + 1]})")
    peak = float(np.max(np.abs(p)))
    if not (PLAUSIBLE_POWER[0] <= peak <= PLAUSIBLE_POWER[1]):
        warnings.warn(f"{path}: column {header[ip]!r}: the largest |power| is {peak:.4g} W, "
                      f"outside {PLAUSIBLE_POWER[0]:g} W to {PLAUSIBLE_POWER[1]:.0e} W for a "
                      "power curve: is the unit in the header right?", AwesoptWarning, stacklevel=2)
    return w, p


# --------------------------------------------------------------------------------------------
# Wind-speed grids
# --------------------------------------------------------------------------------------------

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


# --------------------------------------------------------------------------------------------
# A curve against another on a stretched wind axis
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class WindScaleFit:
    """The wind scale k that makes ``P(k w)`` closest to a reference curve ``P_ref(w)``."""

    scale: float                   #: k [-]
    wind_speeds: np.ndarray        #: the reference points fitted [m/s]
    residuals: np.ndarray          #: P(k w) - P_ref(w) at them [W]

    @property
    def mean_abs(self) -> float:
        """Mean |P(k w) - P_ref(w)| [W]."""
        return float(np.mean(np.abs(self.residuals)))

    @property
    def max_abs(self) -> float:
        """Largest |P(k w) - P_ref(w)| [W]."""
        return float(np.max(np.abs(self.residuals)))


def fit_wind_scale(wind_speeds, power, reference_wind_speeds, reference_power,
                   scale_range: tuple[float, float] = (0.5, 2.0)) -> WindScaleFit:
    """The scale k in ``scale_range`` that minimises the squared difference between the curve
    at k w and the reference at w, over the reference points that k w keeps inside the curve for
    every k of the range (a fixed set: the objective is smooth in k).

    Parameters
    ----------
    wind_speeds, power : array
        The curve [m/s], [W], interpolated shape-preserving (PCHIP).
    reference_wind_speeds, reference_power : array
        The reference curve's points [m/s], [W].
    scale_range : (float, float)
        The k searched [-].

    Raises
    ------
    ValueError
        Where fewer than two reference points stay inside the curve over the whole range.
    """
    from scipy.interpolate import PchipInterpolator
    from scipy.optimize import minimize_scalar

    w, p = (np.asarray(v, dtype=float) for v in (wind_speeds, power))
    w_ref, p_ref = (np.asarray(v, dtype=float) for v in (reference_wind_speeds, reference_power))
    low, high = scale_range
    inside = (w_ref * low >= w.min()) & (w_ref * high <= w.max())
    if inside.sum() < 2:
        raise ValueError(f"{int(inside.sum())} reference points stay within the curve's "
                         f"{w.min():g} to {w.max():g} m/s for k from {low:g} to {high:g}: at "
                         "least two are needed")
    curve = PchipInterpolator(w, p)
    w_fit, p_fit = w_ref[inside], p_ref[inside]
    best = minimize_scalar(lambda k: float(np.sum((curve(k * w_fit) - p_fit) ** 2)),
                           bounds=scale_range, method="bounded", options={"xatol": 1e-7})
    k = float(best.x)
    return WindScaleFit(k, w_fit, curve(k * w_fit) - p_fit)

