"""One phase of a quasi-steady pumping cycle: a massless wing in steady flight on a straight
tether, at one elevation and tether length, reeling out (crosswind, generating) or in.

The wing's resultant aerodynamic force, with the tether's drag (eq. 19), lies along the tether,
so the apparent wind meets the tether at the angle whose cotangent is the kinematic ratio
G = C_L / (C_D + C_Dt). With the wind v_w at the wing's altitude, elevation beta (the wing
straight downwind) and reel speed v_r (> 0 out), the apparent wind's component along the tether
is v_w cos(beta) - v_r, and

    v_a = (v_w cos(beta) - v_r) sqrt(1 + G^2),    T = rho S C_R v_a^2 / 2,
    C_R = sqrt(C_L^2 + (C_D + C_Dt)^2),    P_m = T v_r,

the tangential-velocity model of Schmehl, Noom and van der Vlugt, "Traction power generation
with tethered wings" (Airborne Wind Energy, Springer 2013, ch. 2), here without gravity and
inertia. Eq. 19's cos^2(gamma + psi) is the squared sine of the angle between the apparent wind
and the tether, G^2 / (1 + G^2), found with G by a few fixed-point steps. At v_r = v_w cos(beta)
/ 3 and without tether drag the reel-out power is Loyd's limit (times (1 + 1/G^2)^(3/2)).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from awesopt.config import System
from awesopt.model import aerodynamics, atmosphere, ground_station, tether

#: Fixed-point steps for G and eq. 19's cos^2 (after six, G is consistent to about 1e-10).
TETHER_DRAG_STEPS = 6


@dataclass(frozen=True)
class Phase:
    """A phase in steady flight: what the wing and the ground station do (SI units)."""

    alpha: float              #: angle of attack [rad]
    reel_speed: float         #: [m/s], > 0 reeling out
    wind_speed: float         #: wind at the wing's altitude [m/s]
    airspeed: float           #: [m/s]
    tension: float            #: [N]
    lift_to_drag: float       #: kinematic ratio G = C_L / (C_D + C_Dt) [-]
    power_mechanical: float   #: T v_r [W]
    power_electrical: float   #: to the grid (negative: drawn) [W]


def wing_coefficients(system: System, alpha):
    """The wing's lift and drag coefficients at ``alpha`` [rad] (a float, an array or a CasADi
    symbol), without the tether, at zero side slip, body rates and deflections (any
    aerodynamic model)."""
    air = (np.cos(alpha), 0.0 * alpha, np.sin(alpha))
    zero = 0.0 * alpha
    force, _ = aerodynamics.coefficients(system.aerodynamics, system.aircraft, air,
                                         (zero, zero, zero), (zero, zero, zero))
    return aerodynamics.wind_axis_coefficients(force, air)


def steady_flight(system: System, wind_speed_reference: float, alpha, elevation, tether_length,
                  reel_speed) -> dict[str, np.ndarray]:
    """The phase's quantities of :class:`Phase` (but ``alpha`` and ``reel_speed``) for arrays
    of conditions that broadcast together (module notes; the arguments as in :func:`phase`).
    The same equations act on CasADi symbols within
    :func:`awesopt.model.dynamics.numpy_on_casadi` (the arguments then not converted)."""
    site, wing = system.site, system.aircraft
    if not _symbolic(alpha, elevation, tether_length, reel_speed, wind_speed_reference):
        alpha, elevation, tether_length = (np.asarray(v, float)
                                           for v in (alpha, elevation, tether_length))
    altitude = tether_length * np.sin(elevation)
    wind = atmosphere.wind_speed(site, altitude, wind_speed_reference) + 0.0 * altitude
    density = atmosphere.density(site, altitude) + 0.0 * altitude
    lift, drag = wing_coefficients(system, alpha)
    cos2 = 1.0
    for _ in range(TETHER_DRAG_STEPS):
        drag_total = drag + tether.tether_drag_coefficient(
            tether_length, system.tether.diameter, system.tether.drag_coefficient,
            wing.wing_area, cos2)
        ratio = lift / drag_total
        cos2 = ratio**2 / (1.0 + ratio**2)
    radial = np.maximum(wind * np.cos(elevation) - reel_speed, 0.0)
    airspeed = radial * np.sqrt(1.0 + ratio**2)
    tension = 0.5 * density * wing.wing_area * np.sqrt(lift**2 + drag_total**2) * airspeed**2
    return {"wind_speed": wind, "airspeed": airspeed, "tension": tension, "lift_to_drag": ratio,
            "power_mechanical": ground_station.mechanical_power(tension, reel_speed),
            "power_electrical": ground_station.electrical_power(system.ground_station, tension,
                                                                reel_speed)}


def _symbolic(*values) -> bool:
    """Whether any of ``values`` is a CasADi expression."""
    return any(isinstance(v, (ca.SX, ca.MX)) for v in values)


def phase(system: System, wind_speed_reference: float, alpha: float, elevation: float,
          tether_length: float, reel_speed: float) -> Phase:
    """The phase at these conditions (module notes).

    Parameters
    ----------
    system : System
    wind_speed_reference : float
        Wind speed at the reference height [m/s].
    alpha : float
        Angle of attack [rad].
    elevation : float
        Elevation of the tether [rad], the wing straight downwind.
    tether_length : float
        [m]
    reel_speed : float
        [m/s], > 0 reeling out, < 0 in.

    Returns
    -------
    Phase
        With zero airspeed and tension where the apparent wind would blow from behind the wing
        (v_r >= v_w cos(beta): no steady flight).
    """
    flight = steady_flight(system, wind_speed_reference, alpha, elevation, tether_length,
                           reel_speed)
    return Phase(float(alpha), float(reel_speed), **{k: float(v) for k, v in flight.items()})
