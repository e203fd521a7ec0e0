"""Ground station: mechanical power at the drum and electrical power to the grid (eqs. 20 to 22)."""

from __future__ import annotations

import numpy as np

from awesopt.config import GroundStation


def mechanical_power(tension, reel_speed):
    """Mechanical power at the drum, eq. 20: P_m = tau_d omega_d = T dl/dt [W].

    Parameters
    ----------
    tension : float, array or symbol
        Tether tension T [N].
    reel_speed : float, array or symbol
        Reel speed dl/dt [m/s], positive when reeling out (generating).
    """
    return tension * reel_speed


def electrical_power_constant(power_mechanical, efficiency, smoothing_power=10.0):
    """Electrical power with a constant efficiency, generating or motoring, eq. 21 [W].

    Parameters
    ----------
    power_mechanical : float, array or symbol
        Mechanical power P_m [W], positive when generating.
    efficiency : float
        Efficiency eta in (0, 1] [-].
    smoothing_power : float
        Width of the smooth switch between the two modes [W].

    Returns
    -------
    P_e [W]: eta P_m when generating, P_m / eta when motoring.

    Notes
    -----
    The reference paper writes P_e = eta P_m, which read literally would make motoring cheaper than
    the mechanical work. The physical reading is used, written as one smooth expression:

        P_e = P_m (eta + 1/eta) / 2 + (|P_m|_s - eps) (eta - 1/eta) / 2,
        |P_m|_s = sqrt(P_m^2 + eps^2),

    exact at P_m = 0 and within eps (1/eta - eta) / 2 of the two branches elsewhere.
    """
    eps = smoothing_power
    smooth_abs = np.sqrt(power_mechanical**2 + eps**2) - eps
    return (power_mechanical * (efficiency + 1.0 / efficiency) / 2.0
            + smooth_abs * (efficiency - 1.0 / efficiency) / 2.0)


def electrical_power_loss_map(tension, reel_speed, drum_radius, coefficients):
    """Electrical power from a fitted loss map, eq. 22 [W].

    Parameters
    ----------
    tension : float, array or symbol
        Tether tension T [N].
    reel_speed : float, array or symbol
        Reel speed dl/dt [m/s].
    drum_radius : float
        Drum radius r_d [m].
    coefficients : sequence of 4 floats
        p_0 [W], p_w2 [W s^2], p_t2 [W / (N m)^2], p_tw [-].

    Notes
    -----
    With drum torque tau = T r_d and drum speed omega = (dl/dt) / r_d,
    P_e = p_0 + p_w2 omega^2 + p_t2 tau^2 + p_tw omega tau   (22).
    """
    p0, pw2, pt2, ptw = coefficients
    torque = tension * drum_radius
    omega = reel_speed / drum_radius
    return p0 + pw2 * omega**2 + pt2 * torque**2 + ptw * omega * torque


def electrical_power(ground_station: GroundStation, tension, reel_speed):
    """Electrical power [W] for the ground station's model, from tension [N] and reel speed [m/s]."""
    if ground_station.efficiency_model == "loss_map":
        return electrical_power_loss_map(tension, reel_speed, ground_station.drum_radius,
                                         ground_station.loss_map)
    return electrical_power_constant(mechanical_power(tension, reel_speed),
                                     ground_station.efficiency, ground_station.smoothing_power)
