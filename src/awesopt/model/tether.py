"""Tether drag as an equivalent wing drag coefficient (eqs. 14 to 19) and optional tether weight."""

from __future__ import annotations

import numpy as np


def tether_drag_coefficient(tether_length, diameter, drag_coefficient_normal, wing_area, cos2):
    """Equivalent tether drag coefficient, eq. 19 of the reference paper.

    Parameters
    ----------
    tether_length : float, array or symbol
        Tether length l [m].
    diameter : float
        Tether diameter d [m].
    drag_coefficient_normal : float
        Normal drag coefficient of the tether C_DN [-].
    wing_area : float
        Wing reference area S [m^2].
    cos2 : float, array or symbol
        cos^2(gamma + psi) [-]: the squared fraction of the airspeed normal to the tether.

    Returns
    -------
    C_Dt [-], to be added to the wing drag coefficient (eq. 12b).

    Notes
    -----
    The tether airspeed grows linearly along the tether, V_t(s) = (s / l) V_a cos(gamma + psi)
    (eq. 14). The drag moment about the ground station, divided by l, is an equivalent force at
    the aircraft D_t = rho V_a^2 cos^2(gamma + psi) C_DN d l / 8 (eq. 18), so that

        C_Dt = C_DN d l cos^2(gamma + psi) / (4 S)     (19)
    """
    return drag_coefficient_normal * diameter * tether_length * cos2 / (4.0 * wing_area)


def cos2_from_angles(flight_path_angle, zenith_angle):
    """cos^2(gamma + psi) of eq. 19 from the flight path angle and the zenith angle [rad]."""
    return np.cos(flight_path_angle + zenith_angle) ** 2


def cos2_from_vectors(air_velocity, position):
    """cos^2(gamma + psi) as the squared sine of the angle between the air velocity and the tether.

    Parameters
    ----------
    air_velocity : sequence of 3 floats or symbols
        Velocity relative to the air v_r [m/s], any frame.
    position : sequence of 3 floats or symbols
        Position of the aircraft p [m], same frame.

    Notes
    -----
    In the longitudinal plane, with the tether at zenith angle psi and the air path at flight path
    angle gamma, the unit vectors are (sin psi, cos psi) and (cos gamma, sin gamma); their dot
    product is sin(gamma + psi). Hence cos^2(gamma + psi) = 1 - (v_r . p)^2 / (|v_r|^2 |p|^2),
    which extends eq. 19 to flight out of that plane.
    """
    vr, p = air_velocity, position
    dot = vr[0] * p[0] + vr[1] * p[1] + vr[2] * p[2]
    vv = vr[0] ** 2 + vr[1] ** 2 + vr[2] ** 2
    pp = p[0] ** 2 + p[1] ** 2 + p[2] ** 2
    return 1.0 - dot**2 / (vv * pp)


def tether_weight_at_aircraft(tether_length, linear_density, gravity):
    """Downward force at the aircraft from the tether's weight [N]: half of it, the other half
    carried by the ground station (a straight tether without sag)."""
    return 0.5 * linear_density * tether_length * gravity
