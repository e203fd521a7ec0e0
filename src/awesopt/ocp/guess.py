"""Initial guess of a periodic crosswind pattern, generated from the system alone.

The aircraft flies a lemniscate (or a circle) on the sphere of constant tether length, at a constant
ground speed chosen for a target airspeed in the wind at the pattern's mean altitude, its attitude
set so that it sees a nominal angle of attack with the lift pointing away from the ground station.
With a stroke (``Numerics.guess_stroke``, Delta l) the tether length follows
l(tau) = l_0 + Delta l (1 - cos 2 pi tau) / 2: one reel-out over the first half of the period and
one reel-in over the second, the pattern scaled radially with it; the position and velocity
then still satisfy |p| = l and p . v = l dl/dt (eq. 23k) at every point.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Literal

import numpy as np
from scipy.interpolate import CubicSpline

from awesopt.config import Numerics, System
from awesopt.model import atmosphere
from awesopt.model.variables import STATES

#: Angle of attack the guess attitude is built for [rad] (about C_L 1, well inside every envelope).
GUESS_ALPHA = np.radians(5.0)


@dataclass(frozen=True)
class Guess:
    """A periodic trajectory sampled at normalised times.

    Attributes
    ----------
    period : float
        Period [s].
    tau : ndarray
        Normalised times in [0, 1].
    states : ndarray, shape (len(tau), len(STATES))
        States at those times (order of :data:`awesopt.model.variables.STATES`).
    """

    period: float
    tau: np.ndarray
    states: np.ndarray


def _pattern(numerics: Numerics, s):
    """Azimuth and elevation [rad] along the pattern parameter s in [0, 2 pi)."""
    a0, a, b, e0 = (numerics.guess_azimuth, numerics.guess_azimuth_amplitude,
                    numerics.guess_elevation_amplitude, numerics.guess_elevation)
    if numerics.guess_shape == "circle":
        return a0 + a * np.sin(s), e0 + b * np.cos(s)
    return a0 + a * np.sin(s), e0 + b * np.sin(2.0 * s)


def _position(numerics: Numerics, s):
    """Earth-frame (NED) position on the sphere of radius guess_tether_length [m]."""
    azimuth, elevation = _pattern(numerics, s)
    r = numerics.guess_tether_length
    return r * np.stack([np.cos(elevation) * np.cos(azimuth),
                         np.cos(elevation) * np.sin(azimuth),
                         -np.sin(elevation)], axis=-1)


def _attitude(position, velocity_air, alpha):
    """R with body x pitched up by ``alpha`` from the air velocity and lift away from the station."""
    x_w = velocity_air / np.linalg.norm(velocity_air)
    outward = position / np.linalg.norm(position)
    z_w = -(outward - np.dot(outward, x_w) * x_w)
    z_w /= np.linalg.norm(z_w)
    e_x = np.cos(alpha) * x_w - np.sin(alpha) * z_w
    e_z = np.sin(alpha) * x_w + np.cos(alpha) * z_w
    e_y = np.cross(e_z, e_x)
    return np.column_stack([e_x, e_y, e_z])


def generate(system: System, numerics: Numerics, wind_speed_reference: float, tau) -> Guess:
    """The guess trajectory at normalised times ``tau``.

    Parameters
    ----------
    system : System
        The system (for the wind profile).
    numerics : Numerics
        Guess shape, tether length, elevation, amplitudes and airspeed.
    wind_speed_reference : float
        Wind speed at the reference height [m/s].
    tau : array
        Normalised times in [0, 1] at which to sample.

    Returns
    -------
    Guess
    """
    fine = np.linspace(0.0, 2.0 * np.pi, 2001)
    pos = _position(numerics, fine)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pos, axis=0), axis=1))])
    length = arc[-1]
    # ground speed: the target airspeed in crosswind flight through the wind at the mean altitude
    wind_mean = atmosphere.wind_speed(system.site, -np.mean(pos[:, 2]), wind_speed_reference)
    airspeed = numerics.guess_airspeed
    speed = np.sqrt(max(airspeed**2 - wind_mean**2, (0.5 * airspeed) ** 2))
    period = length / speed
    # constant ground speed: s as a function of arc length
    s_of_arc = CubicSpline(arc, fine)
    tau = np.asarray(tau, dtype=float)

    l0, stroke = numerics.guess_tether_length, numerics.guess_stroke
    omega = 2.0 * np.pi / period

    def reel(t_norm):
        """Tether length [m], reel speed [m/s] and reel acceleration [m/s^2]."""
        phase = 2.0 * np.pi * t_norm
        return (l0 + 0.5 * stroke * (1.0 - np.cos(phase)), 0.5 * stroke * omega * np.sin(phase),
                0.5 * stroke * omega**2 * np.cos(phase))

    def sample(t_norm):
        s = s_of_arc((t_norm % 1.0) * length)
        tether, reel_speed, _ = reel(t_norm)
        p = _position(numerics, s) * (tether / l0)[..., None]
        ds = 1e-4
        tangent = (_position(numerics, s + ds) - _position(numerics, s - ds)) / (2 * ds)
        tangent /= np.linalg.norm(tangent, axis=-1, keepdims=True)
        v = speed * tangent + reel_speed[..., None] * p / tether[..., None]
        wind = atmosphere.wind_speed(system.site, -p[..., 2], wind_speed_reference)
        v_air = v - np.stack([wind, 0 * wind, 0 * wind], axis=-1)
        R = np.stack([_attitude(pi, vi, GUESS_ALPHA) for pi, vi in zip(p, v_air)])
        return p, v, R

    p, v, R = sample(tau)
    dt = 1e-4
    _, _, R_plus = sample(tau + dt)
    _, _, R_minus = sample(tau - dt)
    tether, reel_speed, reel_acceleration = reel(tau)
    rows = []
    for i in range(tau.size):
        Rdot = (R_plus[i] - R_minus[i]) / (2 * dt * period)
        Omega = R[i].T @ Rdot
        omega_b = np.array([Omega[2, 1] - Omega[1, 2], Omega[0, 2] - Omega[2, 0],
                            Omega[1, 0] - Omega[0, 1]]) / 2.0
        rows.append(STATES.stack({"position": p[i], "velocity": v[i], "attitude": R[i],
                                  "body_rates": omega_b,
                                  "reel": [tether[i], reel_speed[i], reel_acceleration[i]],
                                  "deflections": np.zeros(3)}))
    return Guess(period=period, tau=tau, states=np.array(rows))


@dataclass(frozen=True)
class StartGuess:
    """A variant of the generated guess: the ``guess_*`` values of the numerics it sets (None:
    the configuration's own)."""

    shape: Literal["lemniscate", "circle"] | None = None
    tether_length: float | None = None        #: [m]
    elevation: float | None = None            #: [rad]
    stroke: float | None = None               #: [m]
    azimuth: float | None = None              #: [rad]

    def as_dict(self) -> dict:
        """The ``guess_*`` fields of :class:`~awesopt.config.Numerics` it sets, and their values."""
        return {f"guess_{f.name}": getattr(self, f.name) for f in fields(self)
                if getattr(self, f.name) is not None}

    def applied_to(self, numerics: Numerics) -> Numerics:
        """``numerics`` with this variant's values (validated as a file's are)."""
        values = self.as_dict()
        return replace(numerics, **values) if values else numerics


#: Generated-guess variants of a cold start, by name (the starts of the sweep's family search,
#: and of :func:`awesopt.cycle.solver.solve_cycle`). The optima differ in stroke more than in
#: pattern, hence ``stroke`` (reel-out from 440 to 700 m); in high wind they fly their loop to
#: the side, hence ``side`` (docs/tuning.md).
GUESSES: dict[str, StartGuess] = {
    "lemniscate": StartGuess(),
    "circle": StartGuess(shape="circle"),
    "wide": StartGuess(tether_length=600.0, elevation=0.3),
    "stroke": StartGuess(shape="circle", tether_length=440.0, stroke=260.0),
    "side": StartGuess(shape="circle", tether_length=440.0, stroke=260.0, azimuth=0.78),
}
