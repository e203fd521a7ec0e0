"""Aerodynamic angles, coefficients, forces and moments (eqs. 7 to 13), and the polynomial fit of
C_L and C_D to a look-up table (as for Fig. 3 of the reference paper).

Forces and moments are returned in body axes (x forward, y right wing, z down) as tuples of
components, so every function works on floats, NumPy arrays and CasADi symbols alike.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from awesopt.config import Aerodynamics, Aircraft, BodyTableAerodynamics, PolynomialAerodynamics


def aerodynamic_angles(u, v, w):
    """Airspeed, angle of attack and side slip from the body-axis air velocity, eq. 9.

    Parameters
    ----------
    u, v, w : float, array or symbol
        Air-relative velocity in body axes [m/s].

    Returns
    -------
    airspeed [m/s], alpha [rad], beta [rad]

    Notes
    -----
    V_a = |v_b|, alpha = atan2(w, u) (the paper's atan(w / u), valid for u < 0 too),
    beta = asin(v / V_a).
    """
    airspeed = np.sqrt(u**2 + v**2 + w**2)
    return airspeed, np.arctan2(w, u), np.arcsin(v / airspeed)


def normalised_rates(aircraft: Aircraft, airspeed, p, q, r):
    """Normalised body rates of eq. 13: (b p, c q, b r) / (2 V_a) [-]."""
    b, c = aircraft.wing_span, aircraft.chord
    return b * p / (2 * airspeed), c * q / (2 * airspeed), b * r / (2 * airspeed)


def polynomial(coefficients, x):
    """sum_i coefficients[i] x^i, for floats, arrays and symbols."""
    out = 0.0 * x
    for k in reversed(coefficients):
        out = out * x + k
    return out


def lift_coefficient(aero: PolynomialAerodynamics, alpha):
    """C_L(alpha) of eq. 12a [-], alpha in rad."""
    return polynomial(aero.lift_coefficients, alpha)


def drag_coefficient(aero: PolynomialAerodynamics, alpha):
    """Wing C_D(alpha) of eq. 12b without the tether term [-], alpha in rad."""
    return polynomial(aero.drag_coefficients, alpha)


def _polynomial_model(aero: PolynomialAerodynamics, alpha, beta, rates, deflections, unit_air):
    """Body-axis force and moment coefficients of the reference paper's model (eqs. 10 to 12)."""
    ph, qh, rh = rates
    da, de, dr = deflections
    ux, uy, uz = unit_air  # v_hat in body axes
    cl = lift_coefficient(aero, alpha)
    cd = drag_coefficient(aero, alpha)
    cy = aero.CY_beta * beta
    # eq. 11 in body axes with e_y = [0, 1, 0]: e_L = e_y x v_hat, e_Y = e_L x v_hat
    e_lift = (uz, 0.0 * ux, -ux)
    e_side = (ux * uy, -(ux**2 + uz**2), uz * uy)
    force = tuple(cl * e_lift[i] - cd * unit_air[i] - cy * e_side[i] for i in range(3))
    roll = (aero.Cl_beta * beta + aero.Cl_aileron * da + aero.Cl_rudder * dr
            + aero.Cl_p * ph + aero.Cl_r * rh)
    pitch = aero.Cm_0 + aero.Cm_alpha * alpha + aero.Cm_elevator * de + aero.Cm_q * qh
    yaw = (aero.Cn_beta * beta + aero.Cn_aileron * da + aero.Cn_rudder * dr
           + aero.Cn_p * ph + aero.Cn_r * rh)
    return force, (roll, pitch, yaw)


def _table_model(aero: BodyTableAerodynamics, alpha, beta, rates, deflections, unit_air):
    """Body-axis force and moment coefficients of the quadratic-in-alpha table (Malz et al. 2019)."""
    ph, qh, rh = rates
    da, de, dr = deflections
    inputs = {"bias": 1.0, "alpha": alpha, "beta": beta, "p": ph, "q": qh, "r": rh,
              "aileron": da, "elevator": de, "rudder": dr}

    def coefficient(table):
        return sum(polynomial(getattr(table, name), alpha) * value
                   for name, value in inputs.items())

    force = (coefficient(aero.CX), coefficient(aero.CY), coefficient(aero.CZ))
    return force, (coefficient(aero.Cl), coefficient(aero.Cm), coefficient(aero.Cn))


_MODELS = {"polynomial": _polynomial_model, "body_table": _table_model}


def coefficients(aero: Aerodynamics, aircraft: Aircraft, air_velocity_body, body_rates,
                 deflections):
    """Body-axis force and moment coefficients of the wing, without tether drag.

    Parameters
    ----------
    aero : PolynomialAerodynamics or BodyTableAerodynamics
        Aerodynamic model.
    aircraft : Aircraft
        Geometry for the rate normalisation (eq. 13).
    air_velocity_body : 3 floats or symbols
        Air-relative velocity in body axes (u, v, w) [m/s].
    body_rates : 3 floats or symbols
        Body rates (p, q, r) [rad/s].
    deflections : 3 floats or symbols
        Aileron, elevator, rudder deflections [rad].

    Returns
    -------
    force : (C_X, C_Y, C_Z) [-], normalised by q_dyn S
    moment : (C_l, C_m, C_n) [-], normalised by q_dyn S b, q_dyn S c, q_dyn S b
    """
    u, v, w = air_velocity_body
    airspeed, alpha, beta = aerodynamic_angles(u, v, w)
    rates = normalised_rates(aircraft, airspeed, *body_rates)
    unit_air = (u / airspeed, v / airspeed, w / airspeed)
    return _MODELS[aero.model](aero, alpha, beta, rates, deflections, unit_air)


def forces_and_moments(aero: Aerodynamics, aircraft: Aircraft, density, air_velocity_body,
                       body_rates, deflections, tether_drag_coefficient=0.0):
    """Aerodynamic force and moment in body axes, eq. 10, including the tether drag of eq. 19.

    Parameters
    ----------
    aero, aircraft, air_velocity_body, body_rates, deflections
        As for :func:`coefficients`.
    density : float or symbol
        Air density rho [kg/m^3].
    tether_drag_coefficient : float or symbol
        C_Dt [-], acting along the air velocity like the wing drag (eq. 12b).

    Returns
    -------
    force : 3-tuple [N], body axes
    moment : 3-tuple [N m], body axes

    Notes
    -----
    F_a = q S (C_L e_L - C_D e_D - C_Y e_Y) (10a); M_a = q S [b C_l, c C_m, b C_n] (10b, with the
    usual normalisation by span and chord), q = rho V_a^2 / 2.
    """
    u, v, w = air_velocity_body
    airspeed2 = u**2 + v**2 + w**2
    airspeed = np.sqrt(airspeed2)
    force_c, moment_c = coefficients(aero, aircraft, air_velocity_body, body_rates, deflections)
    qs = 0.5 * density * airspeed2 * aircraft.wing_area
    unit_air = (u / airspeed, v / airspeed, w / airspeed)
    force = tuple(qs * (force_c[i] - tether_drag_coefficient * unit_air[i]) for i in range(3))
    b, c = aircraft.wing_span, aircraft.chord
    moment = (qs * b * moment_c[0], qs * c * moment_c[1], qs * b * moment_c[2])
    return force, moment


def wind_axis_coefficients(force_coefficients, air_velocity_body):
    """Lift and drag coefficients of a body-axis force coefficient vector [-].

    Drag is the component against the air velocity; lift the component along e_L = e_y x v_hat,
    normalised (so that it is the usual lift at any side slip).
    """
    u, v, w = air_velocity_body
    airspeed = np.sqrt(u**2 + v**2 + w**2)
    cx, cy, cz = force_coefficients
    drag = -(cx * u + cy * v + cz * w) / airspeed
    lift = (cx * w - cz * u) / np.sqrt(u**2 + w**2)
    return lift, drag


@dataclass(frozen=True)
class PolynomialFit:
    """Least-squares polynomial fit of C_L and C_D over an alpha range.

    Attributes
    ----------
    lift_coefficients, drag_coefficients : tuple of float
        Coefficients in increasing powers of alpha [rad].
    alpha_min, alpha_max : float
        Range of the table [rad]: the fit is valid there only.
    lift_residual, drag_residual : float
        Largest absolute deviation of the fit from the table [-].
    """

    lift_coefficients: tuple[float, ...]
    drag_coefficients: tuple[float, ...]
    alpha_min: float
    alpha_max: float
    lift_residual: float
    drag_residual: float


def fit_polynomials(alpha, lift, drag, lift_degree=3, drag_degree=4) -> PolynomialFit:
    """Fit C_L and C_D polynomials to a look-up table, as the paper does for Fig. 3 (eq. 12).

    Parameters
    ----------
    alpha : array
        Angles of attack [rad], at least ``max(lift_degree, drag_degree) + 1`` distinct values.
    lift, drag : array
        C_L and C_D at those angles [-].
    lift_degree, drag_degree : int
        Polynomial degrees (3 and 4 in eq. 12).

    Returns
    -------
    PolynomialFit
    """
    alpha = np.asarray(alpha, dtype=float)
    lift = np.asarray(lift, dtype=float)
    drag = np.asarray(drag, dtype=float)
    if not (alpha.shape == lift.shape == drag.shape) or alpha.ndim != 1:
        raise ValueError("alpha, lift and drag must be 1-D arrays of the same length, got shapes "
                         f"{alpha.shape}, {lift.shape}, {drag.shape}")
    needed = max(lift_degree, drag_degree) + 1
    if np.unique(alpha).size < needed:
        raise ValueError(f"the table needs at least {needed} distinct angles of attack for "
                         f"degrees {lift_degree} and {drag_degree}, got {np.unique(alpha).size}")
    cl = np.polynomial.polynomial.polyfit(alpha, lift, lift_degree)
    cd = np.polynomial.polynomial.polyfit(alpha, drag, drag_degree)
    return PolynomialFit(
        lift_coefficients=tuple(float(c) for c in cl),
        drag_coefficients=tuple(float(c) for c in cd),
        alpha_min=float(alpha.min()), alpha_max=float(alpha.max()),
        lift_residual=float(np.max(np.abs(np.polynomial.polynomial.polyval(alpha, cl) - lift))),
        drag_residual=float(np.max(np.abs(np.polynomial.polynomial.polyval(alpha, cd) - drag))))


def glide_figure_of_merit(aero: Aerodynamics, alpha_min: float, alpha_max: float,
                          samples: int = 601) -> float:
    """max over alpha of C_L^3 / C_D^2 of the wing alone, at zero side slip, rates and deflections.

    Parameters
    ----------
    aero : Aerodynamics
        Aerodynamic model.
    alpha_min, alpha_max : float
        Range of angle of attack searched [rad].
    samples : int
        Grid points in that range.
    """
    alpha = np.linspace(alpha_min, alpha_max, samples)
    v_b = (np.cos(alpha), 0.0 * alpha, np.sin(alpha))
    unit = (v_b[0], v_b[1], v_b[2])
    zero = 0.0 * alpha
    force, _ = _MODELS[aero.model](aero, alpha, zero, (zero, zero, zero), (zero, zero, zero), unit)
    lift, drag = wind_axis_coefficients(force, v_b)
    return float(np.max(np.where(lift > 0, lift**3 / drag**2, 0.0)))


def loyd_power_limit(density, wing_area, wind_speed, figure_of_merit):
    """Loyd's crosswind power limit P = (2/27) rho S w^3 C_L^3 / C_D^2 [W].

    Parameters
    ----------
    density : float
        Air density [kg/m^3].
    wing_area : float
        Wing area S [m^2].
    wind_speed : float
        Wind speed at the wing [m/s].
    figure_of_merit : float
        C_L^3 / C_D^2 [-].

    Notes
    -----
    Reeling out at a third of the wind speed, straight downwind, with the wing's own drag only
    (no tether drag, no gravity, no retraction): an upper bound for the average power of any
    pumping cycle at that wind speed.

    References
    ----------
    M. L. Loyd, "Crosswind kite power", Journal of Energy 4(3), 1980, doi:10.2514/3.48021.
    """
    return 2.0 / 27.0 * density * wing_area * wind_speed**3 * figure_of_merit
