"""Where the envelope allows no cycle: the highest wind speed at which a periodic cycle can
exist (proved without a solve), and the reason at a speed above it."""

from __future__ import annotations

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
    return float(atmosphere.reference_wind_speed(system.site, env.altitude_min, env.airspeed_max))


def infeasibility(system: System, wind_speed_reference: float) -> str | None:
    """Why no cycle exists at ``wind_speed_reference`` [m/s], or None if one may."""
    limit = highest_feasible_wind_speed(system)
    if wind_speed_reference <= limit:
        return None
    env = system.envelope
    at_floor = atmosphere.wind_speed(system.site, env.altitude_min, wind_speed_reference)
    return (f"no periodic cycle exists at w_ref = {wind_speed_reference:g} m/s: the wind at the "
            f"lowest allowed altitude ({env.altitude_min:g} m) is {at_floor:.2f} m/s, above "
            f"envelope.airspeed_max = {env.airspeed_max:g} m/s, and a closed path must face at "
            f"least that airspeed (feasible only up to w_ref = {limit:.2f} m/s)")
