"""The viability study: power curve, energy yield per wind resource, and every output on disk
(section IV of the reference paper)."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import yaml

from awesopt import __version__, atmosphere
from awesopt.aep import HOUSEHOLD_ENERGY, EnergyYield, energy_yield
from awesopt.config import Configuration
from awesopt.io import write_atomically
from awesopt.power_curve import PowerCurve, ProgressCallback
from awesopt.sweep import sweep
from awesopt.wind_resource import WindResource

MWH = 3.6e9


class AssessmentIncomplete(RuntimeError):
    """The sweep ran but gave too few verified points for an energy yield; every output that
    does not need one was written. ``study`` holds what there is."""

    def __init__(self, message: str, study: "Assessment"):
        super().__init__(message)
        self.study = study


@dataclass
class Assessment:
    """A finished study.

    Attributes
    ----------
    configuration : Configuration
    power_curve : PowerCurve
    yields : list of EnergyYield
        One per wind resource (empty when the curve has fewer than two verified points).
    """

    configuration: Configuration
    power_curve: PowerCurve
    yields: list[EnergyYield]

    def summary(self) -> dict:
        """The study's figures, SI units in the key names (also ``summary.json``)."""
        pc = self.power_curve
        return {
            "awesopt_version": __version__,
            "system": self.configuration.name,
            "description": self.configuration.description,
            "cut_in_wind_speed_m_s": pc.cut_in,
            "rated_power_W": pc.rated_power,
            "rated_wind_speed_m_s": pc.rated_wind_speed,
            "cut_out_wind_speed_m_s": pc.cut_out,
            "interpolated_gaps_m_s": pc.gaps,
            "power_at_10_m_s_W": _power_at(pc, 10.0),
            "points": pc.status_counts,
            "numerics": pc.meta.get("numerics", {}),
            "sweep_phases_s": pc.meta.get("phases_s", {}),
            "consistency_rounds": pc.meta.get("consistency_rounds"),
            "families": pc.meta.get("families", []),
            "wind_resources": [{
                "name": y.resource.name,
                "weibull_shape": y.resource.shape,
                "weibull_scale_m_s": y.resource.scale,
                "mean_wind_speed_m_s": y.resource.mean,
                "annual_energy_J": y.annual_energy,
                "annual_energy_MWh": y.annual_energy / MWH,
                "annual_energy_bin_method_MWh": y.annual_energy_bins / MWH,
                "rated_power_W": y.rated_power,
                "capacity_factor": y.capacity_factor,
                "households": y.households,
                "household_energy_kWh": y.household_energy / 3.6e6,
            } for y in self.yields],
        }


def _power_at(pc: PowerCurve, wind: float) -> float:
    w, p = pc.verified_curve()
    if w.size == 0 or not (w[0] <= wind <= w[-1]):
        return math.nan
    return float(np.interp(wind, w, p))


def yields_of(power_curve: PowerCurve, resources: list[WindResource], rated_power=None,
              household_energy=HOUSEHOLD_ENERGY) -> list[EnergyYield]:
    """Energy yield of a power curve's verified points for each resource."""
    w, p = power_curve.verified_curve()
    if w.size < 2:
        raise ValueError(f"the power curve has {w.size} verified points: at least 2 are needed for "
                         "an energy yield")
    return [energy_yield(w, p, r, rated_power, household_energy) for r in resources]


def _too_few_points(curve: PowerCurve) -> str | None:
    """Why the curve cannot give an energy yield, or None."""
    verified = curve.status_counts["verified"]
    if verified >= 2:
        return None
    reasons = sorted({p.reason for p in curve.points if not p.verified and p.reason})
    return (f"{verified} of {len(curve.points)} wind speeds gave a verified cycle; an energy yield "
            "needs at least 2" + (f" (first reason: {reasons[0]})" if reasons else ""))


def assess(configuration: Configuration, resources: list[WindResource], out: str | Path,
           wind_speeds=None, progress: ProgressCallback | None = None, rated_power=None,
           household_energy: float = HOUSEHOLD_ENERGY, figures: bool = True,
           workers: int = 1) -> Assessment:
    """Run the whole study and write its outputs into ``out``.

    Parameters
    ----------
    configuration : Configuration
        System and numerics.
    resources : list of WindResource
        Wind distributions at the reference height.
    out : path
        Output folder: ``power_curve.csv``, ``families.csv`` (the optima of the family
        search), ``power_curve.awesio.yml``, ``summary.json``,
        figures and ``report.html``; solved points under ``points/`` (a rerun resumes).
    wind_speeds : array, optional
        Reference wind speeds of the power curve [m/s] (default 1 to 25 by 0.5).
    progress : callable, optional
        Progress callback of :func:`awesopt.sweep.sweep`.
    rated_power : float, optional
        P_max of the capacity factor [W] (default: the curve's maximum).
    household_energy : float
        Consumption per household [J per year] (default 3500 kWh).
    figures : bool
        Write the figures and the report.
    workers : int
        Processes of the sweep (see :func:`awesopt.sweep.sweep`).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    curve = sweep(configuration, wind_speeds, store=out / "points", progress=progress,
                  workers=workers)
    problem = _too_few_points(curve)
    yields = [] if problem else yields_of(curve, resources, rated_power, household_energy)
    study = Assessment(configuration, curve, yields)
    curve.to_csv(out / "power_curve.csv")
    curve.families_to_csv(out / "families.csv")
    write_awesio(study, out / "power_curve.awesio.yml")
    write_atomically(out / "summary.json", json.dumps(study.summary(), indent=2) + "\n")
    if figures:
        from awesopt import plots, report

        plots.save_assessment_figure(study, out / "assessment.png")
        report.write_report(study, out / "report.html", out / "assessment.png", problem)
    if problem:
        raise AssessmentIncomplete(f"no energy yield: {problem}; the points and their reasons are "
                                   f"in {out / 'power_curve.csv'} and {out / 'report.html'}", study)
    return study


# --------------------------------------------------------------------------------------------
# awesIO export
# --------------------------------------------------------------------------------------------

#: Altitudes at which the wind profile is written to awesIO [m].
AWESIO_ALTITUDES = (10.0, 25.0, 50.0, 100.0, 150.0, 200.0, 300.0, 400.0, 500.0)


def awesio_document(study: Assessment) -> dict:
    """The power curve as an awesIO ``power_curves_schema.yml`` document (verified points)."""
    pc = study.power_curve
    system = study.configuration.system
    verified = [p for p in pc.points if p.verified]
    w = [p.wind_speed_reference for p in verified]
    site = system.site
    alt_rated = [p.summary["altitude_min"] / 2 + p.summary["altitude_max"] / 2 for p in verified]
    operating_altitude = float(np.median(alt_rated)) if alt_rated else 0.0
    ratio = float(atmosphere.wind_speed(site, operating_altitude, 1.0)) if operating_altitude > 0 else 0.0
    tether = float(np.median([p.summary["tether_length_max"] for p in verified])) if verified else 0.0
    profile = [float(atmosphere.wind_speed(site, h, 1.0) / atmosphere.wind_speed(site, site.reference_height, 1.0))
               for h in AWESIO_ALTITUDES]

    def column(name):
        return [float(p.summary[name]) for p in verified]

    return {
        "metadata": {
            "name": f"{study.configuration.name} power curve",
            "description": study.configuration.description,
            "note": ("Average electrical power of power-optimal periodic pumping cycles (6-DOF "
                     "optimal control, awesopt); verified points only. Wind speeds at the reference "
                     f"height {site.reference_height:g} m, {site.wind_profile} profile."),
            "awesIO_version": "0.1.0",
            "schema": "power_curves_schema.yml",
            "time_created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "model_config": {
                "wing_area_m2": system.aircraft.wing_area,
                "nominal_power_w": max(pc.rated_power, 0.0) if verified else 0.0,
                "nominal_tether_force_n": max(column("tension_max")) if verified else 0.0,
                "cut_in_wind_speed_m_s": pc.cut_in if math.isfinite(pc.cut_in) else 0.0,
                "cut_out_wind_speed_m_s": pc.cut_out if math.isfinite(pc.cut_out) else 0.0,
                "operating_altitude_m": operating_altitude,
                "tether_length_operational_m": tether,
            },
            "wind_resource": {
                "n_clusters": 1,
                "reference_height_m": site.reference_height,
                "data_source": f"{site.wind_profile} wind profile of awesopt (roughness "
                               f"{site.roughness_length:g} m)",
            },
        },
        "altitudes_m": list(AWESIO_ALTITUDES),
        "reference_wind_speeds_m_s": w,
        "power_curves": [{
            "profile_id": 1,
            "speed_ratio_at_operating_altitude": ratio,
            "u_normalized": profile,
            "v_normalized": [0.0] * len(AWESIO_ALTITUDES),
            "probability_weight": 1.0,
            "cycle_power_w": column("average_power_electrical"),
            "reel_out_power_w": column("reel_out_power"),
            "reel_in_power_w": column("reel_in_power"),
            "reel_out_time_s": column("reel_out_time"),
            "reel_in_time_s": column("reel_in_time"),
            "cycle_time_s": column("period"),
        }],
    }


def write_awesio(study: Assessment, path: str | Path) -> Path:
    """Write :func:`awesio_document` as YAML."""
    return write_atomically(path, yaml.safe_dump(awesio_document(study), sort_keys=False))
