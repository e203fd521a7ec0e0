"""The figures of a finished assessment as one record (:class:`AssessmentSummary`), read by the
command line and the report by name, and written as ``summary.json`` (:meth:`~AssessmentSummary.to_json`,
SI units in the key names)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from awesopt import __version__
from awesopt.curve.power_curve import FamilyRow, PowerCurve, PowerCurvePoint
from awesopt.cycle.summary import Grid
from awesopt.energy.aep import EnergyYield
from awesopt.energy.wind_resource import resource_record
from awesopt.model.units import KWH, MWH, column_name

#: The layout of the results in a folder (``summary.json``'s ``results_schema``): 1, awesopt
#: 0.11.0 and earlier (no schema named, no point records); 2, the point records and the
#: quasi-steady powers in ``summary.json`` (:mod:`awesopt.energy.readback` reads both).
RESULTS_SCHEMA = 2


@dataclass(frozen=True)
class AssessmentSummary:
    """What an assessment found (:meth:`awesopt.energy.assessment.Assessment.summary`).

    Attributes
    ----------
    system, description : str
        The configuration's name and description.
    cut_in_wind_speed, rated_wind_speed, cut_out_wind_speed : float
        [m/s] (:class:`~awesopt.curve.power_curve.PowerCurve`'s).
    rated_power : float
        The curve's maximum [W].
    power_at_10_m_s : float
        The verified curve read at 10 m/s [W] (NaN outside it).
    interpolated_gaps : tuple of float
        Speeds inside the curve without a verified point [m/s].
    points : dict of str -> int
        Points by status.
    grid : Grid or None
        The collocation grid (None: a curve without its sweep's record).
    adaptive : bool or None
        Whether the infill added midpoints.
    asked : tuple of float
        The grid the sweep was given [m/s].
    phases_s : dict of str -> float
        Seconds per phase of the sweep.
    consistency_rounds : int or None
    families : tuple of FamilyRow
        The search's optima.
    quasi_steady_ratio, quasi_steady_power : dict of float -> float
        Each verified point's power over the quasi-steady model's [-], and the latter [W].
    yields : tuple of EnergyYield
        One per wind resource.
    point_records : tuple of PowerCurvePoint
        Every point of the curve.
    """

    system: str
    description: str
    cut_in_wind_speed: float
    rated_power: float
    rated_wind_speed: float
    cut_out_wind_speed: float
    interpolated_gaps: tuple[float, ...]
    power_at_10_m_s: float
    points: dict[str, int]
    grid: Grid | None = None
    adaptive: bool | None = None
    asked: tuple[float, ...] = ()
    phases_s: dict[str, float] = field(default_factory=dict)
    consistency_rounds: int | None = None
    families: tuple[FamilyRow, ...] = ()
    quasi_steady_ratio: dict[float, float] = field(default_factory=dict)
    quasi_steady_power: dict[float, float] = field(default_factory=dict)
    yields: tuple[EnergyYield, ...] = ()
    point_records: tuple[PowerCurvePoint, ...] = ()

    @classmethod
    def of(cls, name: str, description: str, pc: PowerCurve, yields, ratio: dict[float, float],
           quasi_steady: dict[float, float]) -> AssessmentSummary:
        """The summary of a power curve ``pc`` and its ``yields``, with the quasi-steady model's
        ``ratio`` and powers ``quasi_steady`` by wind speed."""
        meta = pc.meta
        return cls(name, description, pc.cut_in, pc.rated_power, pc.rated_wind_speed,
                   pc.cut_out, tuple(pc.gaps), power_at(pc, 10.0), pc.status_counts,
                   meta.grid if meta else None, meta.adaptive if meta else None,
                   tuple(meta.asked) if meta else (), dict(meta.phases_s) if meta else {},
                   meta.consistency_rounds if meta else None,
                   tuple(meta.families) if meta else (), dict(ratio),
                   dict(sorted(quasi_steady.items())), tuple(yields), tuple(pc.points))

    def to_json(self) -> dict:
        """The summary as ``summary.json`` holds it (results schema :data:`RESULTS_SCHEMA`)."""
        with_meta = self.grid is not None
        return {
            "results_schema": RESULTS_SCHEMA,
            "awesopt_version": __version__,
            "system": self.system,
            "description": self.description,
            column_name("cut_in_wind_speed"): self.cut_in_wind_speed,
            column_name("rated_power"): self.rated_power,
            column_name("rated_wind_speed"): self.rated_wind_speed,
            column_name("cut_out_wind_speed"): self.cut_out_wind_speed,
            column_name("interpolated_gaps"): list(self.interpolated_gaps),
            "power_at_10_m_s_W": self.power_at_10_m_s,
            "points": self.points,
            "numerics": asdict(self.grid) if with_meta else {},
            "wind_speed_grid": {"adaptive": self.adaptive,
                                column_name("asked_wind_speeds"): list(self.asked)
                                } if with_meta else {},
            "sweep_phases_s": self.phases_s,
            "consistency_rounds": self.consistency_rounds,
            "families": [row.as_record() for row in self.families],
            "quasi_steady_ratio": [{column_name("wind_speed_reference"): w, "ratio": r}
                                   for w, r in self.quasi_steady_ratio.items()],
            "quasi_steady_power_W": [{column_name("wind_speed_reference"): w, "power_W": q}
                                     for w, q in self.quasi_steady_power.items()],
            "wind_resources": [yield_record(y) for y in self.yields],
            "point_records": [asdict(p) for p in self.point_records],
        }


def yield_record(y: EnergyYield) -> dict:
    """One wind resource's energy yield as ``summary.json`` holds it."""
    return {
        **resource_record(y.resource),
        column_name("mean_wind_speed"): y.resource.mean,
        column_name("annual_energy"): y.annual_energy,
        "annual_energy_MWh": y.annual_energy / MWH,
        "annual_energy_bin_method_MWh": y.annual_energy_bins / MWH,
        column_name("interpolation_error"): y.interpolation_error,
        "interpolation_error_MWh": y.interpolation_error / MWH,
        column_name("rated_power"): y.rated_power,
        "capacity_factor": y.capacity_factor,
        "households": y.households,
        "household_energy_kWh": y.household_energy / KWH,
    }


def power_at(pc: PowerCurve, wind: float) -> float:
    """The verified curve read linearly at ``wind`` [m/s] -> [W] (NaN outside it)."""
    w, p = pc.verified_curve()
    if w.size == 0 or not (w[0] <= wind <= w[-1]):
        return math.nan
    return float(np.interp(wind, w, p))
