"""awesopt's results in awesIO's schemas: the power curve (``power_curve.awesio.yml`` in awesIO's
current layout, which AWESPA reads: the curve at the reference height, the wind profile at the
schema's altitudes, the cycle's performance per wind speed, and its time histories in
``power_curve.awesio.npz``) and the operational constraints (``operational_constraints.awesio.yml``:
the flight envelope the cycles kept, and the curve's wind envelope)."""

from __future__ import annotations

import io
import math
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import yaml

from awesopt import __version__
from awesopt.energy.assessment import Assessment
from awesopt.files import write_atomically
from awesopt.model import atmosphere

#: Altitudes at which the wind profile is written to awesIO [m].
AWESIO_ALTITUDES = (10.0, 25.0, 50.0, 100.0, 150.0, 200.0, 300.0, 400.0, 500.0)
#: The time histories of the companion ``.npz``: outputs and states of the cycle, resampled on
#: :data:`PHASE_SAMPLES` points of its phase t / T in [0, 1].
TIME_HISTORY_CHANNELS = ("power_electrical", "power_mechanical", "tension", "reel_speed",
                         "tether_length", "altitude", "airspeed")
PHASE_SAMPLES = 201


def _performance(summary) -> dict:
    """A verified point's ``performance`` (awesIO's ``power`` and ``timing``, and AWESPA's
    ``electrical_power`` and ``tether_force_ground``): SI units, powers averaged over the cycle
    or its phase."""
    return {
        "power": {"average_cycle_power": float(summary.average_power_mechanical)},
        "electrical_power": {"average_cycle_power": float(summary.average_power_electrical),
                             "average_reel_out_power": float(summary.reel_out_power),
                             "average_reel_in_power": float(summary.reel_in_power)},
        "timing": {"reel_out_time": float(summary.reel_out_time),
                   "reel_in_time": float(summary.reel_in_time),
                   "cycle_time": float(summary.period)},
        "tether_force_ground": {"maximum_tether_force_cycle": float(summary.tension_max)},
    }


def _without_cycle() -> dict:
    """The ``performance`` of a speed without a cycle beyond the curve's cut-out: no power."""
    zero = {"average_cycle_power": 0.0}
    return {"power": dict(zero), "electrical_power": {**zero, "average_reel_out_power": 0.0,
                                                      "average_reel_in_power": 0.0}}


def curve_speeds(pc) -> list:
    """The points an awesIO curve lists, in increasing wind: the verified ones, and those past
    the last verified one, where no cycle exists (written without power, so that a reader that
    holds the last value beyond the curve, as AWESPA's ``np.interp`` does, reads none there).
    A failed point inside the curve is left out: the curve is read across it."""
    verified = [p for p in pc.points if p.verified]
    if not verified:
        return []
    last = verified[-1].wind_speed_reference
    return [p for p in pc.points if p.verified or p.wind_speed_reference > last]


def awesio_document(study: Assessment, time_history: str | None = None) -> dict:
    """The power curve as an awesIO ``power_curves_schema.yml`` document (awesIO's current,
    plain-key layout, which AWESPA's ``calculate_aep`` reads): one profile, the site's, with the
    verified points and those beyond the cut-out. ``time_history``: the name of the companion
    ``.npz`` (:func:`time_history_arrays`)."""
    pc = study.power_curve
    system = study.configuration.system
    site = system.site
    points = curve_speeds(pc)
    verified = [p for p in points if p.verified]
    alt_mean = [p.summary.altitude_min / 2 + p.summary.altitude_max / 2 for p in verified]
    operating_altitude = float(np.median(alt_mean)) if alt_mean else 0.0
    tether = float(np.median([p.summary.tether_length_max for p in verified])) if verified else 0.0
    at_reference = atmosphere.wind_speed(site, site.reference_height, 1.0)
    components = [atmosphere.wind_vector(site, h, 1.0) for h in AWESIO_ALTITUDES]
    profile = [float(u / at_reference) for u, _ in components]
    veer = [float(v / at_reference) for _, v in components]
    tension = [p.summary.tension_max for p in verified]
    document = {
        "metadata": {
            "name": f"{study.configuration.name} power curve",
            "description": study.configuration.description,
            "note": ("Power-optimal periodic pumping cycles (6-DOF optimal control, awesopt): the "
                     "verified points, and no power beyond the cut-out. Wind speeds at the "
                     f"reference height {site.reference_height:g} m, {site.wind_profile} profile; "
                     "SI units (W, s, N, m)."),
            "awesIO_version": "0.1.0",
            "schema": "power_curves_schema.yml",
            "time_created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "model_config": {
                "wing_area": system.aircraft.wing_area,
                "wing_mass": system.aircraft.mass,
                "nominal_electrical_power": max(pc.rated_power, 0.0) if verified else 0.0,
                "nominal_tether_force": max(tension) if verified else 0.0,
                "cut_in_wind_speed": pc.cut_in if math.isfinite(pc.cut_in) else 0.0,
                "cut_out_wind_speed": pc.cut_out if math.isfinite(pc.cut_out) else 0.0,
                "operating_altitude": operating_altitude,
                "tether_length_operational": tether,
                "awesopt_version": __version__,
            },
            "wind_resource": {
                "n_clusters": 1,
                "reference_height": site.reference_height,
                "data_source": (f"the {site.wind_profile} wind profile of awesopt's configuration"
                                + {"log": f" (roughness {site.roughness_length:g} m)",
                                   "power": f" (exponent {site.shear_exponent:g})"}.get(
                                       site.wind_profile, "")),
            },
        },
        "altitudes": list(AWESIO_ALTITUDES),
        "reference_wind_speeds": [p.wind_speed_reference for p in points],
        "power_curves": [{
            "profile_id": 1,
            "probability_weight": 1.0,
            "wind_profile": {"u_normalized": profile, "v_normalized": veer},
            "wind_speed_data": [{
                "wind_speed": p.wind_speed_reference, "successful": p.verified,
                "performance": _performance(p.summary) if p.verified else _without_cycle()}
                for p in points],
        }],
    }
    if time_history is not None:
        document["time_history"] = {"channels": list(TIME_HISTORY_CHANNELS),
                                    "filename": time_history}
    return document


def time_history_arrays(study: Assessment) -> dict[str, np.ndarray]:
    """The companion ``.npz`` of :func:`awesio_document`: ``wind_speed`` [m/s] and ``period``
    [s] of each verified point with its cycle in memory, ``phase`` (t / T, [0, 1]) and each of
    :data:`TIME_HISTORY_CHANNELS` resampled linearly on it, an array (speeds x phase) in SI
    units."""
    pc = study.power_curve
    cycles = [(p.wind_speed_reference, pc.cycles[p.wind_speed_reference])
              for p in pc.points if p.verified and p.wind_speed_reference in pc.cycles]
    phase = np.linspace(0.0, 1.0, PHASE_SAMPLES)
    arrays = {"wind_speed": np.array([w for w, _ in cycles], dtype=float),
              "period": np.array([c.period for _, c in cycles], dtype=float), "phase": phase}
    for name in TIME_HISTORY_CHANNELS:
        rows = []
        for _, c in cycles:
            series = c.outputs.get(name, c.states.get(name))
            rows.append(np.interp(phase * c.period, c.time, np.asarray(series, dtype=float)))
        arrays[name] = np.array(rows, dtype=float).reshape(len(cycles), PHASE_SAMPLES)
    return arrays


def write_awesio(study: Assessment, path: str | Path) -> list[Path]:
    """Write :func:`awesio_document` as YAML at ``path`` and its time histories beside it
    (``.npz`` of the same stem, :func:`time_history_arrays`); both paths."""
    path = Path(path)
    npz = path.with_name(path.name.removesuffix(".yml") + ".npz")
    buffer = io.BytesIO()
    np.savez(buffer, **time_history_arrays(study))
    return [write_atomically(path, yaml.safe_dump(awesio_document(study, npz.name),
                                                  sort_keys=False)),
            write_atomically(npz, buffer.getvalue())]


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

