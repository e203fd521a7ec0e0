"""Verification of a solved cycle: constraint residuals, tether-constraint and orthonormality drift,
and re-simulation of the optimal controls with an independent adaptive integrator (SciPy)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from awesopt.dynamics import TetheredAircraft

#: Pass thresholds. The principal criterion is the average power re-integrated along an
#: independent re-simulation (within Numerics.check_tolerance); the others catch gross errors.
#: Constraint violation is in the NLP's scaled units.
MAX_CONSTRAINT_VIOLATION = 1e-5
MAX_TETHER_DRIFT = 1e-3          # [-]: max | |p| - l | / max l along the collocated trajectory
MAX_CLOSURE = 1e-3               # [-]: |p(T) - p(0)| / max l, over all three coordinates
MAX_ORTHONORMALITY_DRIFT = 0.05  # [-]: max |R^T R - I| (local collocation error at sharp turns)
MAX_INTERVAL_DEVIATION = 0.05    # [-]: per-interval re-simulation, end-of-interval position
                                 # error over the distance flown in one interval
#: Right-hand-side evaluations allowed to each of the two re-simulations, per interval. A verified
#: AP2 cycle needs about 230; a stiff or diverging trajectory would otherwise make the adaptive
#: integrator crawl for minutes.
RESIMULATION_BUDGET = 2500


class _OverBudget(Exception):
    pass


@dataclass(frozen=True)
class Checks:
    """Results of the verification of a cycle.

    Attributes
    ----------
    max_constraint_violation : float
        Largest violation of any NLP constraint or bound (scaled units) [-].
    max_tether_drift : float
        max | |p| - l | over the trajectory [m].
    max_tether_drift_relative : float
        The same over the largest tether length [-].
    max_orthonormality_drift : float
        max |R^T R - I| over the trajectory [-].
    max_interval_position_deviation : float
        Largest distance between the collocated state and the re-simulation of each interval from
        its collocated start, at the interval end [m].
    max_interval_velocity_deviation : float
        The same for the velocity [m/s].
    max_interval_deviation_relative : float
        Largest end-of-interval position deviation over the distance flown in that interval [-].
    period_position_deviation : float
        Distance between the collocated state and one open-loop re-simulation from x(0), at T or
        where the re-simulation stopped [m] (reported, not a pass criterion: open-loop flight of
        the aircraft may be unstable).
    period_resimulated_time : float
        How long that re-simulation stayed within a quarter tether length of the cycle [s].
    resimulated_average_power : float
        Average electrical power integrated along the per-interval re-simulations [W].
    power_relative_deviation : float
        |resimulated - collocated| / max(|collocated|, 1 kW) [-].
    tolerance : float
        Allowed power deviation [-].
    passed : bool
        Every criterion met.
    failures : tuple of str
        What failed, in words.
    closure : float
        |p(T) - p(0)|, all three coordinates (eq. 24 ties p_x only through |p| = l) [m].
    """

    max_constraint_violation: float
    max_tether_drift: float
    max_tether_drift_relative: float
    max_orthonormality_drift: float
    max_interval_position_deviation: float
    max_interval_velocity_deviation: float
    max_interval_deviation_relative: float
    period_position_deviation: float
    period_resimulated_time: float
    resimulated_average_power: float
    power_relative_deviation: float
    tolerance: float
    passed: bool
    failures: tuple[str, ...]
    closure: float = math.nan          # absent from files written before awesopt 0.2

    def to_dict(self) -> dict:
        out = asdict(self)
        out["failures"] = list(self.failures)
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "Checks":
        return cls(**{**data, "failures": tuple(data["failures"])})


def power_ode(model: TetheredAircraft) -> ca.Function:
    """(x, u, w) -> [xdot; P_e]: the ODE form with electrical power as a quadrature state."""
    x = ca.SX.sym("x", len(model.states))
    u = ca.SX.sym("u", len(model.controls))
    w = ca.SX.sym("w")
    lam = model.algebraic_solution(x, u, w)
    y = model.output(x, lam, u, w)
    return ca.Function("power_ode", [x, u, w], [ca.vertcat(model.ode(x, u, w),
                                                         y[model.index("outputs", "power_electrical")])])


def constraint_violation(g, lbg, ubg, w, lbx, ubx) -> float:
    """Largest violation of g in [lbg, ubg] and w in [lbx, ubx] [-]."""
    gv = np.maximum(np.maximum(lbg - g, g - ubg), 0.0)
    wv = np.maximum(np.maximum(lbx - w, w - ubx), 0.0)
    return float(max(gv.max(initial=0.0), wv.max(initial=0.0)))


def verify(model: TetheredAircraft, wind_speed_reference: float, period: float,
           mesh_states: np.ndarray, controls: np.ndarray, trajectory_states: np.ndarray,
           average_power: float, violation: float, tolerance: float,
           ode: ca.Function | None = None) -> Checks:
    """Verify a collocated cycle.

    Parameters
    ----------
    model : TetheredAircraft
        The model the cycle was solved with.
    wind_speed_reference : float
        Wind speed [m/s].
    period : float
        Period T [s].
    mesh_states : ndarray, shape (N + 1, 24)
        Collocated states at the interval boundaries t_0 = 0, ..., t_N = T.
    controls : ndarray, shape (N, 4)
        Piecewise-constant controls.
    trajectory_states : ndarray, shape (M, 24)
        Collocated states at every point of the trajectory.
    average_power : float
        Collocated average electrical power [W].
    violation : float
        Largest constraint violation of the NLP solution [-].
    tolerance : float
        Allowed relative deviation of the re-simulated average power [-].
    ode : casadi.Function, optional
        :func:`power_ode` of the model, built once by the caller for repeated checks.
    """
    N = controls.shape[0]
    h = period / N
    f = ode if ode is not None else power_ode(model)

    evaluations = [0]
    budget = RESIMULATION_BUDGET * N

    def rhs(_t, y, u):
        evaluations[0] += 1
        if evaluations[0] > budget:
            raise _OverBudget
        return np.asarray(f(y[:-1], u, wind_speed_reference)).ravel()

    def integrate(y0, u):
        """One interval; None if the integrator failed or ran out of its budget."""
        try:
            sol = solve_ivp(rhs, (0.0, h), y0, method="DOP853", rtol=1e-8, atol=1e-8, args=(u,))
        except _OverBudget:
            return None
        return sol if sol.success else None

    pos_dev, vel_dev, rel_dev, energy = 0.0, 0.0, 0.0, 0.0
    unfinished = None
    for k in range(N):
        sol = integrate(np.append(mesh_states[k], 0.0), controls[k])
        if sol is None:
            unfinished = k
            pos_dev = vel_dev = rel_dev = energy = math.nan
            break
        end = sol.y[:, -1]
        miss = float(np.linalg.norm(end[0:3] - mesh_states[k + 1][0:3]))
        flown = float(np.sum(np.linalg.norm(np.diff(sol.y[0:3], axis=1), axis=0)))
        pos_dev = max(pos_dev, miss)
        rel_dev = max(rel_dev, miss / max(flown, 1.0))
        vel_dev = max(vel_dev, float(np.linalg.norm(end[3:6] - mesh_states[k + 1][3:6])))
        energy += end[-1]
    resim_power = energy / period

    # one open-loop re-simulation of the whole period, stopped once it has clearly diverged
    # (an uncontrolled aircraft may be unstable: this is reported, not a pass criterion)
    y = np.append(mesh_states[0], 0.0)
    limit = 0.25 * float(np.max(mesh_states[:, 18]))
    period_dev, held = 0.0, 0.0
    evaluations[0] = 0
    for k in range(N):
        sol = integrate(y, controls[k])
        if sol is None:
            break
        y = sol.y[:, -1]
        period_dev = float(np.linalg.norm(y[0:3] - mesh_states[k + 1][0:3]))
        if period_dev > limit:
            break
        held = (k + 1) * h

    p = trajectory_states[:, 0:3]
    tether = float(np.max(np.abs(np.linalg.norm(p, axis=1) - trajectory_states[:, 18])))
    tether_rel = tether / float(np.max(trajectory_states[:, 18]))
    R = trajectory_states[:, 6:15].reshape(-1, 3, 3)
    ortho = float(np.max(np.abs(np.einsum("kji,kjl->kil", R, R) - np.eye(3))))
    closure = float(np.linalg.norm(p[-1] - p[0]))
    power_dev = abs(resim_power - average_power) / max(abs(average_power), 1000.0)

    failures = []
    if unfinished is not None:
        failures.append(f"the re-simulation of interval {unfinished} did not finish within "
                        f"{budget} evaluations (stiff or diverging dynamics)")
    if violation > MAX_CONSTRAINT_VIOLATION:
        failures.append(f"constraint violation {violation:.2e} above {MAX_CONSTRAINT_VIOLATION:.0e}")
    if closure > MAX_CLOSURE * float(np.max(trajectory_states[:, 18])):
        failures.append(f"the path does not close: |p(T) - p(0)| = {closure:.3g} m")
    if tether_rel > MAX_TETHER_DRIFT:
        failures.append(f"tether-constraint drift {tether:.3g} m is {100 * tether_rel:.2f} % of the "
                        f"tether length (above {100 * MAX_TETHER_DRIFT:.1f} %)")
    if ortho > MAX_ORTHONORMALITY_DRIFT:
        failures.append(f"orthonormality drift {ortho:.3f} above {MAX_ORTHONORMALITY_DRIFT}: "
                        "the grid is too coarse for the attitude dynamics")
    if rel_dev > MAX_INTERVAL_DEVIATION:   # False for NaN: an unfinished run is reported above
        failures.append(f"re-simulated position deviates by {pos_dev:.3g} m within one interval, "
                        f"{100 * rel_dev:.1f} % of the distance flown (above "
                        f"{100 * MAX_INTERVAL_DEVIATION:.0f} %): the grid is too coarse")
    if power_dev > tolerance:              # likewise
        failures.append(f"re-simulated average power {resim_power:.0f} W deviates from the "
                        f"collocated {average_power:.0f} W by {100 * power_dev:.1f} % "
                        f"(above {100 * tolerance:.1f} %)")
    return Checks(max_constraint_violation=violation, max_tether_drift=tether,
                  max_tether_drift_relative=tether_rel, max_orthonormality_drift=ortho,
                  max_interval_position_deviation=pos_dev, max_interval_velocity_deviation=vel_dev,
                  max_interval_deviation_relative=rel_dev, period_position_deviation=period_dev,
                  period_resimulated_time=held,
                  resimulated_average_power=float(resim_power), power_relative_deviation=float(power_dev),
                  tolerance=tolerance, passed=not failures, failures=tuple(failures),
                  closure=closure)
