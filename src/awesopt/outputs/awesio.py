"""awesopt's results in awesIO's schemas: the power curve (``power_curve.awesio.yml``: the curve at
the reference height, with the wind profile at the schema's altitudes and the cycle's operating
figures per wind speed) and the operational constraints (``operational_constraints.awesio.yml``:
the flight envelope the cycles kept, and the curve's wind envelope)."""

from __future__ import annotations

import math
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import yaml

from awesopt.energy.assessment import Assessment
from awesopt.files import write_atomically
from awesopt.model import atmosphere

#: Altitudes at which the wind profile is written to awesIO [m].
AWESIO_ALTITUDES = (10.0, 25.0, 50.0, 100.0, 150.0, 200.0, 300.0, 400.0, 500.0)


def awesio_document(study: Assessment) -> dict:
    """The power curve as an awesIO ``power_curves_schema.yml`` document (verified points)."""
    pc = study.power_curve
    system = study.configuration.system
    verified = [p for p in pc.points if p.verified]
    w = [p.wind_speed_reference for p in verified]
    site = system.site
    alt_rated = [p.summary.altitude_min / 2 + p.summary.altitude_max / 2 for p in verified]
    operating_altitude = float(np.median(alt_rated)) if alt_rated else 0.0
    ratio = float(atmosphere.wind_speed(site, operating_altitude, 1.0)) if operating_altitude > 0 else 0.0
    tether = float(np.median([p.summary.tether_length_max for p in verified])) if verified else 0.0
    profile = [float(atmosphere.wind_speed(site, h, 1.0) / atmosphere.wind_speed(site, site.reference_height, 1.0))
               for h in AWESIO_ALTITUDES]

    def column(name):
        return [float(getattr(p.summary, name)) for p in verified]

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


def operational_constraints_document(study: Assessment) -> dict:
    """The envelope and the curve's wind envelope as an awesIO ``operational_constraints_schema.yml``
    document (SI units; the schema's free-form ranges as ``{min, max}``)."""
    env = study.configuration.system.envelope
    pc = study.power_curve
    wind = {"cut_in_wind_speed": pc.cut_in, "rated_wind_speed": pc.rated_wind_speed,
            "cut_out_wind_speed": pc.cut_out}
    return {
        "metadata": {
            "name": f"{study.configuration.name} operational constraints",
            "description": study.configuration.description,
            "note": ("The flight envelope every cycle of the power curve kept (awesopt's "
                     "configuration, SI units: m, m/s, N, s) and the curve's cut-in, rated and "
                     "cut-out wind speeds at the reference height "
                     f"{study.configuration.system.site.reference_height:g} m."),
            "awesIO_version": "0.1.0",
            "schema": "operational_constraints_schema.yml",
            "system_type": "pumping_ground_gen",
        },
        "wind_envelope": {k: float(v) for k, v in wind.items() if math.isfinite(v)},
        "flight_envelope": {"altitude": {"min": env.altitude_min, "max": env.altitude_max}},
        "tether_constraints": {
            "max_tether_force": env.tension_max, "min_tether_force": env.tension_min,
            "tether_length": {"min": env.tether_length_min, "max": env.tether_length_max},
            "max_tether_speed": max(env.reel_speed_max, -env.reel_speed_min)},
        "cycle_constraints": {"reel_out_speed": {"max": env.reel_speed_max},
                              "reel_in_speed": {"max": -env.reel_speed_min},
                              "min_cycle_time": env.period_min, "max_cycle_time": env.period_max},
        "safety_constraints": {"min_ground_clearance": env.altitude_min},
        "airspace_constraints": {"max_altitude_agl": env.altitude_max},
    }


def write_operational_constraints(study: Assessment, path: str | Path) -> Path:
    """``operational_constraints.awesio.yml`` (:func:`operational_constraints_document`)."""
    return write_atomically(path, yaml.safe_dump(operational_constraints_document(study),
                                                 sort_keys=False))

