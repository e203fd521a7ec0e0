"""The flown cycle beside awesopt's power-optimal cycle at the flight's wind, and the flight
against the configuration's envelope.

The flight's wind is the on-board estimate's mean horizontal speed over the cycle at the
cycle's mean altitude; the optimum is solved on the configuration's own profile scaled to give
that speed there (:func:`awesopt.model.atmosphere.reference_wind_speed`). What the data says of
the profile is stated beside it: the shear exponent of a power law fitted to the estimate over
the altitudes flown (:func:`fitted_shear`), against the local exponent of the configuration's
profile at the mean altitude.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from awesopt.config import Configuration
from awesopt.model import atmosphere
from awesopt.validation.flight import Flight
from awesopt.validation.metric import Metric


@dataclass(frozen=True)
class FlightWind:
    """The flight's wind.

    Attributes
    ----------
    speed : float
        Mean horizontal speed of the on-board estimate [m/s].
    altitude : float
        The cycle's mean altitude [m].
    azimuth : float
        Where the mean wind blows to [rad], from north towards east.
    shear_exponent, shear_error : float
        A power law's exponent fitted to the estimate over the altitudes flown, and its standard
        error [-].
    model_exponent : float
        The configuration's profile's local exponent d ln w / d ln h at :attr:`altitude` [-].
    reference_speed : float
        The configuration's reference-height wind speed that gives :attr:`speed` at
        :attr:`altitude` [m/s].
    """

    speed: float
    altitude: float
    azimuth: float
    shear_exponent: float
    shear_error: float
    model_exponent: float
    reference_speed: float


def fitted_shear(altitude, speed) -> tuple[float, float]:
    """Least-squares exponent of ln w = a + alpha ln h, and its standard error [-]."""
    x, y = np.log(altitude), np.log(speed)
    A = np.column_stack([np.ones_like(x), x])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    dof = max(len(x) - 2, 1)
    sigma2 = float(np.sum((y - A @ coef) ** 2)) / dof
    cov = sigma2 * np.linalg.inv(A.T @ A)
    return float(coef[1]), float(np.sqrt(cov[1, 1]))


def flight_wind(configuration: Configuration, flight: Flight) -> FlightWind:
    """The flight's wind (:class:`FlightWind`)."""
    site = configuration.system.site
    horizontal = np.hypot(flight.wind[0], flight.wind[1])
    altitude = float(np.mean(flight.altitude))
    exponent, error = fitted_shear(flight.altitude, horizontal)
    step = 1.0
    local = float((np.log(atmosphere.wind_speed(site, altitude + step, 1.0))
                   - np.log(atmosphere.wind_speed(site, altitude - step, 1.0)))
                  / (np.log(altitude + step) - np.log(altitude - step)))
    speed = float(np.mean(horizontal))
    return FlightWind(speed, altitude, flight.wind_azimuth, exponent, error, local,
                      float(atmosphere.reference_wind_speed(site, altitude, speed)))


def optimum_at(configuration: Configuration, wind: FlightWind, workers: int = 1):
    """The power-optimal cycle at the flight's wind (:func:`awesopt.cycle.solve_cycle`, from the
    configuration's shipped optima where it has them, else the family search)."""
    from awesopt.cycle.multistart import solve_cycle

    return solve_cycle(configuration, wind.reference_speed, workers=workers)


def _range(values) -> str:
    return f"{float(np.min(values)):.1f} to {float(np.max(values)):.1f}"


def comparison_metrics(flight: Flight, wind: FlightWind, cycle) -> list[Metric]:
    """The flown cycle against the optimum, quantity by quantity (``value`` the optimum's over
    the flight's, the two in the note)."""
    s = cycle.summary
    tension = cycle.outputs["tension"]
    reel = cycle.states["reel_speed"]
    flown_power = flight.average_power
    rows = [
        Metric("optimum", "flight's wind: mean horizontal speed at the mean altitude",
               wind.speed, "m/s", note=f"at {wind.altitude:.0f} m; to "
               f"{np.degrees(wind.azimuth) % 360:.0f} deg from north"),
        Metric("optimum", "flight's wind: fitted shear exponent", wind.shear_exponent, "-",
               note=f"+- {wind.shear_error:.3f} over {_range(flight.altitude)} m; the "
                    f"configuration's profile has {wind.model_exponent:.3f} there"),
        Metric("optimum", "optimum's reference wind speed", wind.reference_speed, "m/s",
               note="the configuration's profile scaled to the flight's wind at its altitude"),
    ]
    pairs = [
        ("mean mechanical power", s.average_power_mechanical, flown_power, "W"),
        ("period", s.period, flight.duration, "s"),
        ("tether length, shortest", s.tether_length_min, float(flight.tether_length.min()), "m"),
        ("tether length, longest", s.tether_length_max, float(flight.tether_length.max()), "m"),
        ("largest tension", s.tension_max, float(flight.tension.max()), "N"),
        ("fastest reel-out", float(np.max(reel)), float(flight.reel_speed.max()), "m/s"),
        ("fastest reel-in", float(-np.min(reel)), float(-flight.reel_speed.min()), "m/s"),
        ("mean tension", float(np.mean(tension)), float(np.mean(flight.tension)), "N"),
        ("lowest altitude", s.altitude_min, float(flight.altitude.min()), "m"),
        ("highest altitude", s.altitude_max, float(flight.altitude.max()), "m"),
    ]
    for name, optimal, flown, unit in pairs:
        rows.append(Metric("optimum", f"{name}: optimum over flight", optimal / flown, "-",
                           note=f"optimum {optimal:.4g} {unit}, flight {flown:.4g} {unit}"))
    return rows


#: The envelope's bounds the data measures: (name, bound fields, the flight's signal, unit
#: shown, factor shown).
_ENVELOPE = (
    ("airspeed", ("airspeed_min", "airspeed_max"), lambda f: f.airspeed, "m/s", 1.0),
    ("angle of attack", ("alpha_min", "alpha_max"), lambda f: f.alpha, "deg", 180 / np.pi),
    ("side slip", ("beta_min", "beta_max"), lambda f: f.beta, "deg", 180 / np.pi),
    *((f"body rate {a}", ("body_rate_min", "body_rate_max"),
       (lambda f, i=i: f.body_rates[i]), "rad/s", 1.0) for i, a in enumerate("pqr")),
    ("aileron", ("aileron_min", "aileron_max"), lambda f: f.deflections[0], "deg", 180 / np.pi),
    ("elevator", ("elevator_min", "elevator_max"), lambda f: f.deflections[1], "deg", 180 / np.pi),
    ("rudder", ("rudder_min", "rudder_max"), lambda f: f.deflections[2], "deg", 180 / np.pi),
    ("tension", ("tension_min", "tension_max"), lambda f: f.tension, "N", 1.0),
    ("reel speed", ("reel_speed_min", "reel_speed_max"), lambda f: f.reel_speed, "m/s", 1.0),
    ("reel acceleration", ("reel_acceleration_min", "reel_acceleration_max"),
     lambda f: f.derivative(f.reel_speed), "m/s^2", 1.0),
    ("tether length", ("tether_length_min", "tether_length_max"), lambda f: f.tether_length,
     "m", 1.0),
    ("altitude", ("altitude_min", "altitude_max"), lambda f: f.altitude, "m", 1.0),
)


def envelope_metrics(configuration: Configuration, flight: Flight) -> list[Metric]:
    """Per bound of the envelope that the data measures: the share of the cycle outside it
    (``passed``: the flight stays inside), the flight's range and the bounds in the note; and
    the period against its bounds."""
    envelope = configuration.system.envelope
    rows = []
    for name, (low, high), signal, unit, factor in _ENVELOPE:
        values = np.asarray(signal(flight))
        lo, hi = getattr(envelope, low), getattr(envelope, high)
        outside = float(np.mean((values < lo) | (values > hi)))
        rows.append(Metric("envelope", f"{name}: share of the cycle outside the bounds", outside,
                           "-", 0.0, outside == 0.0,
                           f"flight {_range(values * factor)} {unit}, bounds "
                           f"{lo * factor:.4g} to {hi * factor:.4g} {unit}"))
    inside = envelope.period_min <= flight.duration <= envelope.period_max
    rows.append(Metric("envelope", "period: within the bounds", flight.duration, "s", None,
                       inside, f"bounds {envelope.period_min:g} to {envelope.period_max:g} s"))
    return rows
