"""The index-1 DAE of a 6-DOF tethered rigid aircraft in pumping mode (eqs. 3 to 6), as a named
model object.

Conventions (each pinned by a test):

- Earth frame north-east-down, origin at the ground station; altitude h = -p_z.
- Body frame x forward, y right wing, z down.
- R = [e_x, e_y, e_z]: its columns are the body axes in earth coordinates, so a vector maps to
  body axes as a_b = R^T a_e and dR/dt = R Omega(omega_b). The paper's eq. 8 (v_b = R v_r) is
  written for the transpose; we use v_b = R^T v_r.
- R is stored row by row as the states R_11, R_12, ..., R_33.
- Tether force F_t = -lambda p with lambda >= 0 when the tether pulls; tension T = lambda l.
- The wind blows towards north: v_w = [w(h), 0, 0] (a tabulated profile may veer:
  [u(h), v(h), 0], :func:`awesopt.model.atmosphere.wind_vector`).

Optionally (``orthonormality_gain`` kappa > 0) the attitude kinematics carry a stabilising term,
dR/dt = R Omega + (kappa / 2) R (I - R^T R), which vanishes on SO(3) and makes a drift
E = R^T R - I decay like exp(-kappa t) (to first order). The optimal-control problem uses it:
collocation, like any Runge-Kutta method of this kind, does not conserve R^T R = I exactly.
"""

from __future__ import annotations

import contextlib

import casadi as ca
import numpy as np

from awesopt.config import System
from awesopt.model import aerodynamics, atmosphere, ground_station
from awesopt.model import tether as tether_model
from awesopt.model.variables import (
    ALGEBRAIC,
    CONTROLS,
    FICTITIOUS,
    GROUPS,
    MODEL_GROUPS,
    OUTPUTS,
    STATES,
)


@contextlib.contextmanager
def numpy_on_casadi():
    """CasADi's type-preserving NumPy dispatch (CasADi >= 3.7) for the duration of a model build:
    the physics modules, written once with NumPy functions, then act on CasADi symbols as on
    floats. The process's previous mode is restored afterwards (older CasADi dispatches so
    without the option)."""
    options = ca.GlobalOptions
    if not hasattr(options, "setNumpyMode"):
        yield
        return
    previous = options.getNumpyMode()
    options.setNumpyMode(1)
    try:
        yield
    finally:
        options.setNumpyMode(previous)


def rotation_matrix(x):
    """The 3x3 rotation matrix R from a state vector (stored row by row as R_11 ... R_33)."""
    return ca.reshape(x[STATES.block("attitude")], 3, 3).T


def skew(w):
    """Skew-symmetric matrix Omega(w) with Omega(w) a = w x a."""
    return ca.vertcat(ca.horzcat(0, -w[2], w[1]),
                      ca.horzcat(w[2], 0, -w[0]),
                      ca.horzcat(-w[1], w[0], 0))


class TetheredAircraft:
    """The DAE of eqs. 5 and 6 for a system configuration.

    Parameters
    ----------
    system : System
        The system.
    orthonormality_gain : float
        kappa [1/s] of the attitude stabilisation (0: the plain kinematics dR/dt = R Omega).

    Attributes
    ----------
    dae : casadi.Function
        ``(x, z, u, w_ref) -> (xdot, g)``, with g the algebraic equation 5b (eq. 4b).
    dae_relaxed : casadi.Function
        ``(x, z, u, w_ref, f) -> (xdot, g)`` with a fictitious force and moment ``f`` added
        (used by the homotopy; ``dae`` is ``dae_relaxed`` with f = 0).
    ode : casadi.Function
        ``(x, u, w_ref) -> xdot`` with lambda eliminated from eq. 4b (for simulation).
    algebraic_solution : casadi.Function
        ``(x, u, w_ref) -> lambda`` solving eq. 4b (linear in lambda).
    output : casadi.Function
        ``(x, z, u, w_ref) -> y``, the outputs in the order of ``outputs``.
    """

    def __init__(self, system: System, orthonormality_gain: float = 0.0):
        if not (orthonormality_gain >= 0.0):
            raise ValueError(f"orthonormality_gain = {orthonormality_gain!r}: must be >= 0 [1/s]")
        self.system = system
        self.orthonormality_gain = float(orthonormality_gain)
        x = ca.SX.sym("x", len(STATES))
        z = ca.SX.sym("z", len(ALGEBRAIC))
        u = ca.SX.sym("u", len(CONTROLS))
        w_ref = ca.SX.sym("w_ref")
        fict = ca.SX.sym("f", len(FICTITIOUS))
        with numpy_on_casadi():
            xdot, g, outputs, lam_explicit = self._equations(x, z[0], u, w_ref, fict)
        names = dict(x=x, z=z, u=u, w_ref=w_ref)
        self.dae_relaxed = ca.Function("dae_relaxed", [x, z, u, w_ref, fict], [xdot, g],
                                       ["x", "z", "u", "w_ref", "f"], ["xdot", "g"])
        zero_f = ca.DM.zeros(len(FICTITIOUS))
        xdot0 = ca.substitute(xdot, fict, zero_f)
        g0 = ca.substitute(g, fict, zero_f)
        self.dae = ca.Function("dae", [x, z, u, w_ref], [xdot0, g0], list(names), ["xdot", "g"])
        lam0 = ca.substitute(lam_explicit, fict, zero_f)
        self.algebraic_solution = ca.Function("algebraic_solution", [x, u, w_ref], [lam0],
                                              ["x", "u", "w_ref"], ["z"])
        self.ode = ca.Function("ode", [x, u, w_ref], [ca.substitute(xdot0, z, lam0)],
                               ["x", "u", "w_ref"], ["xdot"])
        self.output = ca.Function("output", [x, z, u, w_ref], [ca.substitute(outputs, fict, zero_f)],
                                  list(names), ["y"])

    # ------------------------------------------------------------------------------------------

    def _equations(self, x, lam, u, w_ref, fict):
        """Right-hand side, algebraic equation, outputs and explicit lambda, symbolically."""
        s = self.system
        m, g = s.aircraft.mass, s.site.gravity
        p, v = x[STATES.block("position")], x[STATES.block("velocity")]
        R = rotation_matrix(x)
        omega = x[STATES.block("body_rates")]
        length, reel_speed, reel_accel = ca.vertsplit(x[STATES.block("reel")])
        deflections = x[STATES.block("deflections")]

        altitude = -p[2]
        wind_x, wind_y = atmosphere.wind_vector(s.site, altitude, w_ref)
        wind = (atmosphere.wind_speed(s.site, altitude, w_ref) if s.site.wind_profile == "table"
                else wind_x)
        rho = atmosphere.density(s.site, altitude)
        v_air = v - ca.vertcat(wind_x, wind_y, 0)                # eq. 7
        v_body = R.T @ v_air                                     # eq. 8 (column convention)
        cos2 = tether_model.cos2_from_vectors(ca.vertsplit(v_air), ca.vertsplit(p))
        c_dt = tether_model.tether_drag_coefficient(length, s.tether.diameter,
                                                    s.tether.drag_coefficient,
                                                    s.aircraft.wing_area, cos2)
        force_b, moment_b = aerodynamics.forces_and_moments(
            s.aerodynamics, s.aircraft, rho, ca.vertsplit(v_body), ca.vertsplit(omega),
            ca.vertsplit(deflections), c_dt)
        force_aero = R @ ca.vertcat(*force_b)
        weight = m * g
        if s.tether.include_weight:
            weight = weight + tether_model.tether_weight_at_aircraft(length, s.tether.linear_density, g)
        force_other = force_aero + ca.vertcat(0, 0, weight) + fict[FICTITIOUS.block("force")]
        accel = (force_other - lam * p) / m                       # eq. 5a, F_t = -lambda p
        J = ca.DM(s.aircraft.inertia)
        moment = ca.vertcat(*moment_b) + fict[FICTITIOUS.block("moment")]
        omega_dot = ca.solve(J, moment - ca.cross(omega, J @ omega))
        R_dot = R @ skew(omega) + 0.5 * self.orthonormality_gain * R @ (ca.DM.eye(3) - R.T @ R)
        xdot = STATES.stack({
            "position": v, "velocity": accel, "attitude": ca.reshape(R_dot.T, 9, 1),
            "body_rates": omega_dot, "reel": ca.vertcat(reel_speed, reel_accel,
                                                        u[CONTROLS.block("reel_jerk")]),
            "deflections": u[CONTROLS.block("deflection_rates")]}, ca.vertcat)
        # eq. 4b: d2c/dt2 = a.p + v.v - ldot^2 - l lddot = 0, linear in lambda
        rest = ca.dot(v, v) - reel_speed**2 - length * reel_accel
        residual = ca.dot(accel, p) + rest
        lam_explicit = (ca.dot(force_other, p) / m + rest) * m / ca.dot(p, p)

        airspeed, alpha, beta = aerodynamics.aerodynamic_angles(*ca.vertsplit(v_body))
        coeff_force = [f / (0.5 * rho * airspeed**2 * s.aircraft.wing_area) for f in force_b]
        lift_c, drag_total = aerodynamics.wind_axis_coefficients(coeff_force, ca.vertsplit(v_body))
        tension = lam * length
        outputs = OUTPUTS.stack({
            "tension": tension, "airspeed": airspeed, "alpha": alpha, "beta": beta,
            "altitude": altitude, "speed": ca.norm_2(v), "wind_speed": wind,
            "lift_coefficient": lift_c, "drag_coefficient": drag_total - c_dt,
            "tether_drag_coefficient": c_dt,
            "power_mechanical": ground_station.mechanical_power(tension, reel_speed),
            "power_electrical": ground_station.electrical_power(s.ground_station, tension,
                                                                reel_speed),
            "tether_constraint": 0.5 * (ca.dot(p, p) - length**2)}, ca.vertcat)
        return xdot, residual, outputs, lam_explicit

    # ------------------------------------------------------------------------------------------
    def evaluate(self, x, u, wind_speed_reference, z=None) -> dict[str, np.ndarray | float]:
        """Numerical evaluation at one point: state derivatives and outputs by name.

        Parameters
        ----------
        x : array of len(STATES) floats
            State [SI units, in the order of :data:`~awesopt.model.variables.STATES`].
        u : array of 4 floats
            Controls.
        wind_speed_reference : float
            Wind speed at the reference height [m/s].
        z : float, optional
            lambda [N/m]; solved from eq. 4b when omitted.

        Returns
        -------
        dict with ``"xdot"`` (array), ``"lambda"`` and every output name.
        """
        if z is None:
            z = float(self.algebraic_solution(x, u, wind_speed_reference))
        xdot, _ = self.dae(x, z, u, wind_speed_reference)
        y = np.asarray(self.output(x, z, u, wind_speed_reference)).ravel()
        out: dict[str, np.ndarray | float] = {"xdot": np.asarray(xdot).ravel(), "lambda": float(z)}
        out.update({name: float(y[i]) for i, name in enumerate(OUTPUTS)})
        return out

    def describe(self) -> str:
        """A table of the states, algebraic state, controls, parameters and outputs."""
        lines = []
        for title in MODEL_GROUPS:
            group = GROUPS[title].variables
            lines.append(f"{title} ({len(group)}):")
            lines.extend(f"  {v.name:<26} [{v.unit}]  {v.description}" for v in group)
        return "\n".join(lines)


def state_vector(position, velocity, rotation, body_rates=(0.0, 0.0, 0.0), tether_length=None,
                 reel_speed=0.0, reel_acceleration=0.0, deflections=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Assemble a state vector from named parts (SI units; ``rotation`` as a 3x3 matrix R).

    ``tether_length`` defaults to |position| (on the tether constraint).
    """
    position = np.asarray(position, dtype=float)
    length = float(np.linalg.norm(position)) if tether_length is None else tether_length
    return STATES.stack({"position": position, "velocity": velocity,
                         "attitude": np.asarray(rotation, dtype=float).reshape(9),
                         "body_rates": body_rates,
                         "reel": [length, reel_speed, reel_acceleration],
                         "deflections": deflections})
