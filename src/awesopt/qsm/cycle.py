"""The power-optimal quasi-steady pumping cycle at one wind speed: a reel-out phase and a reel-in
phase (:mod:`awesopt.qsm.phases`) at one elevation and one representative tether length, over
the same stroke, optimised within the envelope.

Over a stroke dl, reel-out takes dl / v_out and reel-in dl / |v_in|, so the cycle's average
electrical power does not depend on the stroke:

    P = (P_out / v_out + P_in / |v_in|) / (1 / v_out + 1 / |v_in|).

It is maximised over the angles of attack of both phases, the elevation, the tether length and
both reel speeds, with the tension, airspeed, reel-speed, tether-length and altitude bounds of
the envelope, and with each phase able to close its path (:func:`closure_margin`): SLSQP from
the best points of a fixed grid (deterministic). The optimum is local: :func:`optimal_curve`
continues it across the wind speeds. What it leaves out: gravity and inertia (the AP2 weighs
361 N), the transitions between the phases, the pattern's excursions in azimuth and elevation,
the side slip and the control surfaces. It is an estimate (on the AP2 the optimal-control
curve is 0.53 of it at 3 m/s and 0.80 to 0.86 from 7 to 17.5 m/s: tests/test_qsm.py), and a
seed for the optimal-control problem to come; never a verified cycle.
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.optimize import minimize

from awesopt.config import System
from awesopt.model import atmosphere
from awesopt.model.dynamics import numpy_on_casadi
from awesopt.model.feasibility import infeasibility
from awesopt.qsm.phases import Phase, phase, steady_flight

#: Largest constraint violation of an accepted optimum, relative to each bound [-].
FEASIBILITY_TOLERANCE = 1e-6
#: Lowest elevation searched [rad]: below it the tether would lie on the ground.
ELEVATION_MIN = 0.05
#: Highest elevation searched [rad] (the wing straight above the ground station at pi / 2).
ELEVATION_MAX = 1.4


@dataclass(frozen=True)
class QuasiSteadyCycle:
    """The quasi-steady optimum at one wind speed (SI units), or why there is none."""

    wind_speed_reference: float   #: [m/s]
    feasible: bool                #: whether a cycle within the envelope was found
    reason: str                   #: why not, when not
    elevation: float              #: [rad]
    tether_length: float          #: representative (mean) tether length [m]
    reel_out: Phase | None
    reel_in: Phase | None

    @property
    def altitude(self) -> float:
        """[m]"""
        return self.tether_length * math.sin(self.elevation)

    @property
    def average_power(self) -> float:
        """Cycle-average electrical power [W] (NaN without a cycle)."""
        if not self.feasible:
            return math.nan
        return cycle_power(self.reel_out, self.reel_in)

    @property
    def reel_out_fraction(self) -> float:
        """Reel-out time over the period [-]."""
        out, back = self.reel_out.reel_speed, -self.reel_in.reel_speed
        return (1.0 / out) / (1.0 / out + 1.0 / back)


def cycle_power(reel_out: Phase, reel_in: Phase) -> float:
    """The average electrical power of two phases over the same stroke [W] (module notes)."""
    return _stroke_average(reel_out.power_electrical, reel_out.reel_speed,
                           reel_in.power_electrical, -reel_in.reel_speed)


def _stroke_average(power_out, speed_out, power_in, speed_in):
    """P = (P_out / v_out + P_in / |v_in|) / (1 / v_out + 1 / |v_in|), of floats or arrays."""
    return (power_out / speed_out + power_in / speed_in) / (1.0 / speed_out + 1.0 / speed_in)


def _phases(system: System, wind: float, x) -> tuple[Phase, Phase]:
    alpha_out, alpha_in, elevation, length, v_out, v_in = x
    return (phase(system, wind, alpha_out, elevation, length, v_out),
            phase(system, wind, alpha_in, elevation, length, -v_in))


def closure_margin(p: Phase, elevation: float) -> float:
    """How far a phase is from being unable to close its path [-] (>= 0: it can).

    On a closed path the wing's mean velocity normal to the tether is zero, so the apparent
    wind's mean normal component is the wind's, w sin(beta); steady flight gives the apparent
    wind a normal component of G times its radial one. Hence G (w cos(beta) - v_r) >= w sin(beta)
    (relative to w). With the airspeed bound it gives back the envelope's proved wind limit
    (:func:`awesopt.model.feasibility.highest_feasible_wind_speed`): reeling in,
    v_a >= w(h_min)."""
    return float(_closure(p.airspeed, p.lift_to_drag, p.wind_speed, elevation))


def _closure(airspeed, lift_to_drag, wind_speed, elevation):
    """:func:`closure_margin` of floats or arrays."""
    radial = airspeed / np.sqrt(1.0 + lift_to_drag**2)
    return (lift_to_drag * radial - wind_speed * np.sin(elevation)) / wind_speed


def _phase_margins(env, tension, airspeed, lift_to_drag, wind_speed, elevation) -> list:
    """A phase's margins to the tension and airspeed bounds and to closing its path, relative
    (>= 0 where they hold), for floats or arrays."""
    return [1.0 - tension / env.tension_max, (tension - env.tension_min) / env.tension_max,
            1.0 - airspeed / env.airspeed_max, airspeed / env.airspeed_min - 1.0,
            _closure(airspeed, lift_to_drag, wind_speed, elevation)]


def _evaluate(system: System, wind: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The cycle's power [W] and each bound's margin, relative to the bound (>= 0 when it
    holds), at each column of ``x`` (the six variables by rows), in one vectorised evaluation
    of both phases (:func:`_power_and_margins`)."""
    power, margins = _power_and_margins(system, wind, x)
    return power, np.array(margins)


def _power_and_margins(system: System, wind, x) -> tuple:
    """The cycle's power [W] and the list of each bound's margin (the altitude's, and each
    phase's, :func:`_phase_margins`) at ``x``, the six variables: arrays of one row each, or
    CasADi symbols (within :func:`awesopt.model.dynamics.numpy_on_casadi`)."""
    env = system.envelope
    alpha_out, alpha_in, elevation, length, v_out, v_in = (x[i] for i in range(6))
    out = steady_flight(system, wind, alpha_out, elevation, length, v_out)
    back = steady_flight(system, wind, alpha_in, elevation, length, -v_in)
    power = _stroke_average(out["power_electrical"], v_out, back["power_electrical"], v_in)
    altitude = length * np.sin(elevation)
    margins = [altitude / env.altitude_min - 1.0, 1.0 - altitude / env.altitude_max]
    for f in (out, back):
        margins += _phase_margins(env, f["tension"], f["airspeed"], f["lift_to_drag"],
                                  f["wind_speed"], elevation)
    return power, margins


def _margins(system: System, wind: float, x) -> np.ndarray:
    """Each bound's margin at one point ``x`` of the six variables (:func:`_evaluate`)."""
    return _evaluate(system, wind, np.asarray(x, dtype=float)[:, None])[1][:, 0]


def optimal_cycle(system: System, wind_speed_reference: float,
                  starts: tuple[QuasiSteadyCycle, ...] = ()) -> QuasiSteadyCycle:
    """The power-optimal quasi-steady cycle at ``wind_speed_reference`` [m/s] (module notes):
    the best of SLSQP runs from the best points of a grid over the six variables
    (:func:`_grid_optima`), or, where no grid point is within the envelope (near the wind limit,
    where little is), from :func:`_starts`; and from the optima of ``starts`` (cycles at other
    wind speeds: :func:`optimal_curve` passes the neighbour's).

    Returns
    -------
    QuasiSteadyCycle
        ``feasible`` false, with the reason, above the envelope's proved wind limit (at once)
        or where no start reaches a cycle within the envelope.
    """
    wind = float(wind_speed_reference)
    reason = infeasibility(system, wind)
    if reason is not None:
        return QuasiSteadyCycle(wind, False, reason, math.nan, math.nan, None, None)
    lower, upper = _variable_bounds(system)
    points = _grid_optima(system, wind, lower, upper) or _starts(system, wind, lower, upper)
    points += [_variables(c) for c in starts if c.feasible]
    found = [x for x in (_polish(system, wind, s, lower, upper) for s in points) if x is not None]
    x = max(found, key=lambda x: cycle_power(*_phases(system, wind, x)), default=None)
    if x is None:
        return QuasiSteadyCycle(wind, False, f"no quasi-steady cycle within the envelope at "
                                f"w_ref = {wind:g} m/s", math.nan, math.nan, None, None)
    out, back = _phases(system, wind, x)
    return QuasiSteadyCycle(wind, True, "", float(x[2]), float(x[3]), out, back)


def optimal_curve(system: System, wind_speeds) -> list[QuasiSteadyCycle]:
    """The optimal cycle at each of ``wind_speeds`` [m/s] (in increasing order), each also
    polished from the optimum below it: a continuation that keeps the curve on one family of
    optima where the grid's best points alone miss it (docs/tuning.md)."""
    cycles: list[QuasiSteadyCycle] = []
    for wind in sorted(float(w) for w in wind_speeds):
        cycles.append(optimal_cycle(system, wind, tuple(cycles[-1:])))
    return cycles


def _variables(cycle: QuasiSteadyCycle) -> np.ndarray:
    """The optimiser's variables of a cycle."""
    return np.array([cycle.reel_out.alpha, cycle.reel_in.alpha, cycle.elevation,
                     cycle.tether_length, cycle.reel_out.reel_speed, -cycle.reel_in.reel_speed])


@functools.lru_cache(maxsize=4)
def _polish_problem(system: System) -> ca.Function:
    """The polish's objective and constraints, with their exact derivatives, in the variables
    scaled to [0, 1] by :func:`_variable_bounds`: (y, w_ref) -> (f, df/dy, g, dg/dy), with f the
    power over T_max w(h_min) (negated) and g the margins of :func:`_power_and_margins`. One
    CasADi call a point, not each phase through NumPy with forward differences (docs/tuning.md)."""
    lower, upper = _variable_bounds(system)
    y, wind = ca.SX.sym("y", 6), ca.SX.sym("w_ref")
    with numpy_on_casadi():
        x = ca.DM(lower) + ca.DM(upper - lower) * y
        power, margins = _power_and_margins(system, wind, ca.vertsplit(x))
        norm = system.envelope.tension_max * atmosphere.wind_speed(
            system.site, system.envelope.altitude_min, wind)
    f, g = -power / norm, ca.vertcat(*margins)
    # one dense output (f, df/dy, g, dg/dy column by column): one conversion a call
    return ca.Function("quasi_steady_polish", [y, wind],
                       [ca.vertcat(f, ca.gradient(f, y), g, ca.vec(ca.jacobian(g, y)))])


class _Scaled:
    """The polish's objective and constraints (:func:`_polish_problem`) at one wind speed,
    evaluated once per point for the objective, the constraints and both derivatives (SLSQP
    asks for all four)."""

    def __init__(self, system: System, wind: float, lower, upper):
        self.wind, self.lower, self.scale = wind, lower, upper - lower
        self._problem = _polish_problem(system)
        self._at, self._values = None, None

    def unscaled(self, y):
        return self.lower + self.scale * np.clip(y, 0.0, 1.0)

    def _evaluated(self, y):
        """(objective, gradient, constraints, their Jacobian) at ``y``, computed once."""
        if self._at is None or not np.array_equal(y, self._at):
            self._at = np.array(y, copy=True)
            values = self._problem(np.clip(y, 0.0, 1.0), self.wind).full().ravel()
            n, m = len(y), (len(values) - 1 - len(y)) // (1 + len(y))
            g = values[1 + n:1 + n + m]
            self._values = (values[0], values[1:1 + n], g,
                            values[1 + n + m:].reshape(n, m).T)
        return self._values

    def objective(self, y):
        return self._evaluated(y)[0]

    def gradient(self, y):
        return self._evaluated(y)[1]

    def constraints(self, y):
        return self._evaluated(y)[2]

    def jacobian(self, y):
        return self._evaluated(y)[3]


def _polish(system: System, wind: float, start, lower, upper) -> np.ndarray | None:
    """SLSQP from ``start``: its optimum, or the start where that left the envelope or lost
    power; None where neither is within the envelope."""
    scaled = _Scaled(system, wind, lower, upper)
    start = np.clip(start, lower, upper)
    result = minimize(scaled.objective, (start - lower) / scaled.scale, jac=scaled.gradient,
                      method="SLSQP", bounds=[(0.0, 1.0)] * len(start),
                      options={"maxiter": 200, "ftol": 1e-12},
                      constraints=[{"type": "ineq", "fun": scaled.constraints,
                                    "jac": scaled.jacobian}])
    candidates = [x for x in (scaled.unscaled(result.x), start)
                  if _margins(system, wind, x).min() >= -FEASIBILITY_TOLERANCE]
    return max(candidates, key=lambda x: cycle_power(*_phases(system, wind, x)), default=None)


def _variable_bounds(system: System) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of (alpha_out, alpha_in, elevation, tether length, v_out, |v_in|) [SI]."""
    env = system.envelope
    return (np.array([env.alpha_min, env.alpha_min, ELEVATION_MIN,
                      max(env.tether_length_min, env.altitude_min), 1e-3, 1e-3]),
            np.array([env.alpha_max, env.alpha_max, ELEVATION_MAX, env.tether_length_max,
                      env.reel_speed_max, -env.reel_speed_min]))


def _starts(system: System, wind: float, lower, upper) -> list[np.ndarray]:
    """The fallback's starts, the same for every call (16: two reel-out angles of attack, two
    elevations, two tether lengths and two reel-in speeds, reeling out at a third of the wind)."""
    env = system.envelope
    alpha_range = env.alpha_max - env.alpha_min
    starts = []
    for alpha, elevation, share, back in itertools.product((0.3, 0.6), (0.35, 0.7), (0.3, 0.8),
                                                           (0.2, 0.8)):
        length = lower[3] + share * (upper[3] - lower[3])
        starts.append(np.array([
            env.alpha_min + alpha * alpha_range, env.alpha_min + 0.3 * alpha_range, elevation,
            max(length, 1.05 * env.altitude_min / math.sin(elevation)),
            min(wind / 3.0, env.reel_speed_max), -back * env.reel_speed_min]))
    return starts


#: Points of the grid per variable: elevation, tether length (and the length at the altitude
#: floor), and for each phase the angle of attack and the reel speed.
GRID = {"elevation": 14, "tether_length": 10, "alpha": 12, "reel_speed": 12}
#: SLSQP runs from this many of the grid's best points (each of its own elevation and length):
#: from the best alone, it misses the best optimum at some speeds (docs/tuning.md).
GRID_STARTS = 4


def _grid_optima(system: System, wind: float, lower, upper) -> list[np.ndarray]:
    """The best points within every bound of a grid over the six variables, one per
    (elevation, tether length), at most :data:`GRID_STARTS`, best first (none: empty). Both
    phases are evaluated on every (elevation, tether length, angle of attack, reel speed), then
    every feasible reel-out is paired with every feasible reel-in of the same elevation and
    length."""
    env = system.envelope
    elevations = np.linspace(lower[2], upper[2], GRID["elevation"])
    # per elevation: the length that puts the wing at the altitude floor (where the optimum
    # often lies), then lengths evenly spread over their bounds
    floor = np.clip((1.0 + 1e-9) * env.altitude_min / np.sin(elevations), lower[3], upper[3])
    lengths = np.column_stack([floor, *np.linspace(lower[3], upper[3], GRID["tether_length"])
                               [:, None].repeat(len(elevations), axis=1)])
    alphas = np.linspace(lower[0], upper[0], GRID["alpha"])
    speeds = np.linspace(lower[4], upper[4], GRID["reel_speed"])
    shape = (len(elevations), lengths.shape[1], len(alphas), len(speeds))
    elevation = np.broadcast_to(elevations[:, None, None, None], shape)
    length = np.broadcast_to(lengths[:, :, None, None], shape)
    alpha = np.broadcast_to(alphas[None, None, :, None], shape)
    speed = np.broadcast_to(speeds[None, None, None, :], shape)
    back_speed = np.linspace(lower[5], upper[5], GRID["reel_speed"])[None, None, None, :]
    energy, time = [], []
    for sign, reel in ((1.0, speed), (-1.0, back_speed + 0.0 * speed)):
        flight = steady_flight(system, wind, alpha, elevation, length, sign * reel)
        margin = np.minimum.reduce(_phase_margins(
            env, flight["tension"], flight["airspeed"], flight["lift_to_drag"],
            flight["wind_speed"], elevation))
        feasible = margin >= 0.0
        energy.append(np.where(feasible, flight["power_electrical"] / reel, np.nan))  # J/m
        time.append(1.0 / reel)                                                        # s/m
    altitude = length[..., 0, 0] * np.sin(elevation[..., 0, 0])
    within = (altitude >= env.altitude_min) & (altitude <= env.altitude_max)
    n_e, n_l = within.shape
    e_out, e_in = (e.reshape(n_e, n_l, -1) for e in energy)
    t_out, t_in = (np.broadcast_to(t, speed.shape).reshape(n_e, n_l, -1) for t in time)
    power = ((e_out[..., :, None] + e_in[..., None, :])
             / (t_out[..., :, None] + t_in[..., None, :]))
    power = np.where(within[..., None, None], power, np.nan)
    flat = power.reshape(n_e * n_l, -1)
    has = ~np.all(np.isnan(flat), axis=1)
    best_pair = np.full(n_e * n_l, -np.inf)
    best_pair[has] = np.nanmax(flat[has], axis=1)
    starts = []
    for k in np.argsort(-best_pair, kind="stable")[:GRID_STARTS]:
        if not has[k]:
            break
        i, j = divmod(int(k), n_l)
        a, b = np.unravel_index(int(np.nanargmax(flat[k])), power.shape[2:])
        ia, iv = np.unravel_index(a, alpha.shape[2:])
        ib, jb = np.unravel_index(b, alpha.shape[2:])
        starts.append(np.array([alpha[i, j, ia, iv], alpha[i, j, ib, jb], elevation[i, j, 0, 0],
                                length[i, j, 0, 0], speed[i, j, ia, iv],
                                back_speed[0, 0, 0, jb]]))
    return starts
