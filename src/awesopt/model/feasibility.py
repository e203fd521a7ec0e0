"""Where the envelope allows no cycle: the highest wind speed at which a periodic cycle can
exist (proved without a solve), and the reason at a speed above it."""

from __future__ import annotations

import functools
import math

import numpy as np

from awesopt.config import System
from awesopt.model import atmosphere


class NoCycleExists(ValueError):
    """No periodic cycle can exist at this wind speed within the envelope (proved, not solved)."""


def highest_feasible_wind_speed(system: System) -> float:
    """Reference wind speed above which no periodic cycle exists in the envelope [m/s].

    Over one period the position returns to its start, so the mean ground velocity is zero and
    the mean apparent-wind vector v - w is minus the mean wind. The wind blows in one direction
    and grows with height, so that mean is at least w(h_min): somewhere on the cycle the airspeed
    is at least w(h_min). Hence no cycle exists once w(h_min) > airspeed_max, i.e. above
    w_ref = airspeed_max / (w(h_min) / w_ref). For the AP2 preset (log profile, 32 m/s, 100 m)
    this is 21.33 m/s; the optimal cycle loses its power somewhat below it.
    """
    env = system.envelope
    if system.site.wind_profile == "table":
        bound, _ = table_bound(system)
        return env.airspeed_max / bound if bound > 0 else math.inf
    return float(atmosphere.reference_wind_speed(system.site, env.altitude_min, env.airspeed_max))


#: Directions and altitudes on which :func:`table_bound` takes its maximum and minimum.
BOUND_DIRECTIONS, BOUND_ALTITUDE_STEP = 1801, 1.0


@functools.lru_cache(maxsize=16)
def table_bound(system: System) -> tuple[float, float]:
    """For a tabulated profile, which may veer: the largest c [-] such that, along some
    direction e (the angle returned [rad], from x towards y), the wind per unit reference speed
    projected on e is at least c at every altitude the envelope allows (from ``altitude_min``
    to the lower of ``altitude_max`` and ``tether_length_max``). Over a period the mean
    apparent wind is minus the mean wind, whose projection on e is at least c w_ref: no cycle
    exists once c w_ref > airspeed_max. (Of a profile that blows along x and grows with height,
    c is w(h_min) / w_ref: the log and power laws' bound.) A grid of directions and altitudes
    gives a c at most the true one, so the proof stays sound."""
    env = system.envelope
    top = min(env.altitude_max, env.tether_length_max)
    heights = np.arange(env.altitude_min, top + BOUND_ALTITUDE_STEP / 2, BOUND_ALTITUDE_STEP)
    u, v = atmosphere.wind_vector(system.site, heights, 1.0)
    angles = np.linspace(-np.pi / 2, np.pi / 2, BOUND_DIRECTIONS)
    projected = np.cos(angles)[:, None] * u[None, :] + np.sin(angles)[:, None] * v[None, :]
    lowest = projected.min(axis=1)
    best = int(np.argmax(lowest))
    return float(lowest[best]), float(angles[best])


def infeasibility(system: System, wind_speed_reference: float) -> str | None:
    """Why no cycle exists at ``wind_speed_reference`` [m/s], or None if one may."""
    limit = highest_feasible_wind_speed(system)
    if wind_speed_reference <= limit:
        return None
    env = system.envelope
    if system.site.wind_profile == "table":
        bound, angle = table_bound(system)
        return (f"no periodic cycle exists at w_ref = {wind_speed_reference:g} m/s: between the "
                f"allowed altitudes ({env.altitude_min:g} m and up) the tabulated wind, projected "
                f"on the direction {np.degrees(angle):.1f} deg from north towards east, is at "
                f"least {bound * wind_speed_reference:.2f} m/s, above envelope.airspeed_max = "
                f"{env.airspeed_max:g} m/s, and a closed path must face at least that airspeed "
                f"(feasible only up to w_ref = {limit:.2f} m/s)")
    at_floor = atmosphere.wind_speed(system.site, env.altitude_min, wind_speed_reference)
    return (f"no periodic cycle exists at w_ref = {wind_speed_reference:g} m/s: the wind at the "
            f"lowest allowed altitude ({env.altitude_min:g} m) is {at_floor:.2f} m/s, above "
            f"envelope.airspeed_max = {env.airspeed_max:g} m/s, and a closed path must face at "
            f"least that airspeed (feasible only up to w_ref = {limit:.2f} m/s)")
