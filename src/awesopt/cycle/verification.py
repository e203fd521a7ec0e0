"""Verification of a solved cycle, one named check each: constraint residuals, closure of the path
and of the attitude, tether-constraint and orthonormality drift, and a re-simulation of the
optimal controls with an independent adaptive integrator (SciPy's DOP853) that must reproduce the
collocated states, the average power and the envelope's path bounds.

Every limit below was set from measurement on converged AP2 cycles (40 intervals of degree 4: the
41 points of the default curve, 1 to 21 m/s, and a second family of optima at 2 to 18 m/s) and on
cycles with a planted error (a reel-jerk offset, a 5 % mass error, an attitude turned by pi), so
that a converged cycle passes with a margin and each planted error fails.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from awesopt.model.dynamics import TetheredAircraft
from awesopt.model.variables import CONTROLS, OUTPUTS, STATES

_POSITION, _VELOCITY = STATES.block("position"), STATES.block("velocity")
_ATTITUDE, _LENGTH = STATES.block("attitude"), STATES.index("tether_length")

#: Largest violation of any NLP constraint or bound, in the NLP's scaled units [-].
MAX_CONSTRAINT_VIOLATION = 1e-5
#: max | |p| - l | over the largest tether length, along the collocated trajectory [-].
MAX_TETHER_DRIFT = 1e-3
#: |p(T) - p(0)| over the largest tether length, all three coordinates [-].
MAX_CLOSURE = 1e-3
#: Rotation angle of R(0)^T R(T), both projected onto SO(3) [rad]: eq. 24 ties only three
#: entries of R(0)^T R(T) - I, which a rotation by pi about a body axis also satisfies.
MAX_ATTITUDE_CLOSURE = 1e-2
#: max |R^T R - I| along the collocated trajectory [-] (local collocation error at sharp turns).
MAX_ORTHONORMALITY_DRIFT = 0.05
#: Per-interval re-simulation from the collocated interval start: end-of-interval position error
#: over the distance flown in that interval [-].
MAX_INTERVAL_DEVIATION = 0.035           # above every verified cycle, below a 5 % mass error
#: The same for the velocity: end-of-interval velocity error over the speed there [-].
MAX_INTERVAL_VELOCITY_DEVIATION = 0.07   # above every verified cycle, below model errors
#: Samples per interval at which the re-simulated arcs are checked against the path bounds.
PATH_SAMPLES = 8
#: Right-hand-side evaluations allowed to each of the two re-simulations, per interval: about ten
#: times what a verified cycle needs, so that a diverging one stops early (docs/tuning.md).
RESIMULATION_BUDGET = 2500
#: The outputs checked along the re-simulated arcs (R projected onto SO(3)) against their
#: envelope bounds (:data:`awesopt.model.variables.OUTPUTS`), with how far beyond a bound an arc
#: may go between collocation points, where the NLP does not bound it [SI]: about twice the most
#: that converged cycles go (docs/tuning.md).
PATH_ALLOWANCES = {"airspeed": 2.0, "alpha": 0.07, "beta": 0.05, "tension": 70.0,
                   "altitude": 1.0, "speed": 2.0}


class _OverBudget(Exception):
    pass


class _Evaluator:
    """``(y, u) -> (dx/dt, electrical power)`` of a CasADi function ``f(x, u, w)`` at a fixed w,
    evaluated through a CasADi buffer: the same compiled function, without the conversions of a
    Python call (a re-simulation makes up to 10^5 calls, docs/tuning.md). The buffer reads and writes the arrays held here in place; each call returns
    a new array (an integrator keeps earlier ones)."""

    def __init__(self, function: ca.Function, wind: float):
        self._buffer, self._evaluate = function.buffer()
        self._x = np.zeros(function.size1_in(0))
        self._u = np.zeros(function.size1_in(1))
        self._w = np.array([float(wind)])
        self._out = np.zeros(function.size1_out(0))
        for i, array in enumerate((self._x, self._u, self._w)):
            self._buffer.set_arg(i, memoryview(array))
        self._buffer.set_res(0, memoryview(self._out))

    def __call__(self, y: np.ndarray, u: np.ndarray) -> np.ndarray:
        self._x[:] = y[:-1]
        self._u[:] = u
        self._evaluate()
        return self._out.copy()


@dataclass(frozen=True)
class Check:
    """One verification criterion.

    Attributes
    ----------
    name : str
        What is checked, e.g. ``"power"``.
    value : float
        The measured value (NaN when it could not be measured) [unit].
    limit : float
        The largest value that passes [unit].
    unit : str
        Unit of value and limit.
    passed : bool
        ``value <= limit``.
    detail : str
        The failure in words ("" when passed).
    """

    name: str
    value: float
    limit: float
    unit: str
    passed: bool
    detail: str = ""


@dataclass(frozen=True)
class Checks:
    """The verification of a cycle.

    Attributes
    ----------
    items : tuple of Check
        Every criterion, in order.
    resimulated_average_power : float
        Average electrical power integrated along the per-interval re-simulations [W].
    period_position_deviation : float
        Distance between the collocated state and one open-loop re-simulation of the whole period
        from x(0), at T or where it stopped [m] (reported, not a criterion: the uncontrolled
        aircraft may be unstable).
    period_resimulated_time : float
        How long that re-simulation stayed within a quarter tether length of the cycle [s].
    """

    items: tuple[Check, ...]
    resimulated_average_power: float
    period_position_deviation: float
    period_resimulated_time: float

    @property
    def passed(self) -> bool:
        """Every criterion met."""
        return all(c.passed for c in self.items)

    @property
    def failures(self) -> tuple[str, ...]:
        """What failed, in words."""
        return tuple(c.detail for c in self.items if not c.passed)

    def __getitem__(self, name: str) -> Check:
        for c in self.items:
            if c.name == name:
                return c
        raise KeyError(name)

    def value(self, name: str) -> float:
        """The measured value of check ``name``."""
        return self[name].value

    def to_dict(self) -> dict:
        out = asdict(self)
        out["items"] = [asdict(c) for c in self.items]
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "Checks":
        return cls(**{**data, "items": tuple(Check(**c) for c in data["items"])})


@dataclass(frozen=True)
class Collocated:
    """What verification needs of a collocated cycle.

    Attributes
    ----------
    wind_speed_reference : float
        [m/s]
    period : float
        T [s].
    mesh_states : ndarray, shape (N + 1, 24)
        States at the interval boundaries t_0 = 0, ..., t_N = T.
    controls : ndarray, shape (N, 4)
        Piecewise-constant controls.
    states : ndarray, shape (M, nx)
        States at every point of the trajectory.
    average_power : float
        Collocated average electrical power [W].
    """

    wind_speed_reference: float
    period: float
    mesh_states: np.ndarray
    controls: np.ndarray
    states: np.ndarray
    average_power: float


def _check(name, value, limit, unit, detail) -> Check:
    passed = bool(value <= limit)            # False for NaN
    return Check(name, float(value), float(limit), unit, passed, "" if passed else detail)


def project_to_rotation(R: np.ndarray) -> np.ndarray:
    """The nearest rotation matrices (polar decomposition) to ``R``, shape (..., 3, 3)."""
    U, _, Vt = np.linalg.svd(R)
    return U @ Vt


def rotation_angle(R0: np.ndarray, R1: np.ndarray) -> float:
    """Angle of the rotation R0^T R1 between two rotation matrices [rad]."""
    c = (np.trace(R0.T @ R1) - 1.0) / 2.0
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


class Verifier:
    """Verification of cycles of one model; its CasADi functions are built once.

    Parameters
    ----------
    model : TetheredAircraft
        The model the cycles were solved with (or, to test the checks, another one).
    """

    def __init__(self, model: TetheredAircraft):
        self.model = model
        x = ca.SX.sym("x", len(STATES))
        u = ca.SX.sym("u", len(CONTROLS))
        w = ca.SX.sym("w")
        lam = model.algebraic_solution(x, u, w)
        y = model.output(x, lam, u, w)
        self.power_ode = ca.Function("power_ode", [x, u, w], [ca.vertcat(
            model.ode(x, u, w), y[OUTPUTS.index("power_electrical")])])
        path = ca.vertcat(*[y[OUTPUTS.index(n)] for n in PATH_ALLOWANCES])
        self.path_outputs = ca.Function("path_outputs", [x, u, w], [path])

    # ------------------------------------------------------------------------------------------
    def verify(self, cycle: Collocated, violation: float, tolerance: float) -> Checks:
        """Every check of a collocated cycle.

        Parameters
        ----------
        cycle : Collocated
            The cycle.
        violation : float
            Largest constraint violation of the NLP solution [-].
        tolerance : float
            Allowed relative deviation of the re-simulated average power [-].
        """
        arcs = self._resimulate_intervals(cycle)
        items = [
            _check("constraint_violation", violation, MAX_CONSTRAINT_VIOLATION, "-",
                   f"constraint violation {violation:.2e} above {MAX_CONSTRAINT_VIOLATION:.0e}"),
            self._closure(cycle), self._attitude_closure(cycle), self._tether_drift(cycle),
            self._orthonormality(cycle), arcs["finished"], arcs["position"], arcs["velocity"],
            self._power(cycle, arcs["energy"], tolerance), self._path_bounds(cycle, arcs["samples"]),
        ]
        period_dev, held = self._resimulate_period(cycle)
        return Checks(items=tuple(items), resimulated_average_power=arcs["energy"] / cycle.period,
                      period_position_deviation=period_dev, period_resimulated_time=held)

    # ---- the collocated trajectory -----------------------------------------------------------
    @staticmethod
    def _length(cycle: Collocated) -> float:
        return float(np.max(cycle.states[:, _LENGTH]))

    def _closure(self, cycle: Collocated) -> Check:
        closure = float(np.linalg.norm(cycle.states[-1, _POSITION] - cycle.states[0, _POSITION]))
        return _check("closure", closure / self._length(cycle), MAX_CLOSURE, "-",
                      f"the path does not close: |p(T) - p(0)| = {closure:.3g} m")

    def _attitude_closure(self, cycle: Collocated) -> Check:
        R = project_to_rotation(cycle.states[[0, -1], _ATTITUDE].reshape(2, 3, 3))
        angle = rotation_angle(R[0], R[1])
        return _check("attitude_closure", angle, MAX_ATTITUDE_CLOSURE, "rad",
                      f"the attitude does not close: R(T) is R(0) turned by {np.degrees(angle):.1f}"
                      f" deg (above {np.degrees(MAX_ATTITUDE_CLOSURE):.2f} deg)")

    def _tether_drift(self, cycle: Collocated) -> Check:
        p = cycle.states[:, _POSITION]
        drift = float(np.max(np.abs(np.linalg.norm(p, axis=1) - cycle.states[:, _LENGTH])))
        rel = drift / self._length(cycle)
        return _check("tether_drift", rel, MAX_TETHER_DRIFT, "-",
                      f"tether-constraint drift {drift:.3g} m is {100 * rel:.2f} % of the tether "
                      f"length (above {100 * MAX_TETHER_DRIFT:.1f} %)")

    def _orthonormality(self, cycle: Collocated) -> Check:
        R = cycle.states[:, _ATTITUDE].reshape(-1, 3, 3)
        drift = float(np.max(np.abs(np.einsum("kji,kjl->kil", R, R) - np.eye(3))))
        return _check("orthonormality_drift", drift, MAX_ORTHONORMALITY_DRIFT, "-",
                      f"orthonormality drift {drift:.3f} above {MAX_ORTHONORMALITY_DRIFT}: the grid "
                      "is too coarse for the attitude dynamics")

    # ---- re-simulation -----------------------------------------------------------------------
    def _evaluator(self, wind: float) -> "_Evaluator":
        """The re-simulation's right-hand side at wind speed ``wind`` (:class:`_Evaluator`)."""
        return _Evaluator(self.power_ode, wind)

    def _integrator(self, wind: float, h: float, budget: int):
        """A one-interval integrator with a shared evaluation budget; None when it fails."""
        evaluations = [0]
        evaluate = self._evaluator(wind)

        def rhs(_t, y, u):
            evaluations[0] += 1
            if evaluations[0] > budget:
                raise _OverBudget
            return evaluate(y, u)

        def integrate(y0, u, dense=False):
            try:
                sol = solve_ivp(rhs, (0.0, h), y0, method="DOP853", rtol=1e-8, atol=1e-8,
                                args=(u,), dense_output=dense)
            except _OverBudget:
                return None
            return sol if sol.success else None

        return integrate

    def _resimulate_intervals(self, cycle: Collocated) -> dict:
        """Each interval re-simulated from its collocated start with its control."""
        N = cycle.controls.shape[0]
        h = cycle.period / N
        budget = RESIMULATION_BUDGET * N
        integrate = self._integrator(cycle.wind_speed_reference, h, budget)
        mesh = cycle.mesh_states
        rel_pos, rel_vel, pos, vel, energy = 0.0, 0.0, 0.0, 0.0, 0.0
        samples, unfinished = [], None
        inner = np.linspace(0.0, h, PATH_SAMPLES + 1)[1:]
        for k in range(N):
            sol = integrate(np.append(mesh[k], 0.0), cycle.controls[k], dense=True)
            if sol is None:
                unfinished = k
                rel_pos = rel_vel = pos = vel = energy = math.nan
                samples = []
                break
            end = sol.y[:, -1]
            miss = float(np.linalg.norm(end[_POSITION] - mesh[k + 1, _POSITION]))
            flown = float(np.sum(np.linalg.norm(np.diff(sol.y[_POSITION], axis=1), axis=0)))
            miss_v = float(np.linalg.norm(end[_VELOCITY] - mesh[k + 1, _VELOCITY]))
            speed = float(np.linalg.norm(mesh[k + 1, _VELOCITY]))
            pos, vel = max(pos, miss), max(vel, miss_v)
            rel_pos = max(rel_pos, miss / max(flown, 1.0))
            rel_vel = max(rel_vel, miss_v / max(speed, 1.0))
            energy += end[-1]
            samples.append((sol.sol(inner)[:-1].T, cycle.controls[k]))
        finished = _check(
            "resimulation_finished", 0.0 if unfinished is None else 1.0, 0.0, "-",
            f"the re-simulation of interval {unfinished} did not finish within {budget} "
            "evaluations (stiff or diverging dynamics)")
        position = _check(
            "interval_position", rel_pos, MAX_INTERVAL_DEVIATION, "-",
            f"re-simulated position deviates by {pos:.3g} m within one interval, "
            f"{100 * rel_pos:.1f} % of the distance flown (above {100 * MAX_INTERVAL_DEVIATION:.0f}"
            " %): the grid is too coarse or the dynamics differ")
        velocity = _check(
            "interval_velocity", rel_vel, MAX_INTERVAL_VELOCITY_DEVIATION, "-",
            f"re-simulated velocity deviates by {vel:.3g} m/s at an interval end, "
            f"{100 * rel_vel:.1f} % of the speed there (above "
            f"{100 * MAX_INTERVAL_VELOCITY_DEVIATION:.0f} %)")
        if unfinished is not None:          # reported once, by the finished check
            position = Check(position.name, math.nan, position.limit, position.unit, True)
            velocity = Check(velocity.name, math.nan, velocity.limit, velocity.unit, True)
        return {"finished": finished, "position": position, "velocity": velocity,
                "energy": energy, "samples": samples}

    def _power(self, cycle: Collocated, energy: float, tolerance: float) -> Check:
        resim = energy / cycle.period
        dev = abs(resim - cycle.average_power) / max(abs(cycle.average_power), 1000.0)
        if math.isnan(dev):                 # the unfinished re-simulation is reported already
            return Check("power", math.nan, tolerance, "-", True)
        return _check("power", dev, tolerance, "-",
                      f"re-simulated average power {resim:.0f} W deviates from the collocated "
                      f"{cycle.average_power:.0f} W by {100 * dev:.2f} % (above "
                      f"{100 * tolerance:.2f} %)")

    def _path_bounds(self, cycle: Collocated, samples) -> Check:
        """The envelope's path bounds along the re-simulated arcs, with R projected onto SO(3)
        (a drifted R would misstate the airspeed and the angles). The value is the largest excess
        beyond a bound over its allowance in :data:`PATH_ALLOWANCES` (passes up to 1)."""
        if not samples:
            return Check("path_bounds", math.nan, 1.0, "-", True)
        env = self.model.system.envelope
        states = np.vstack([s for s, _ in samples])
        controls = np.vstack([np.tile(u, (len(s), 1)) for s, u in samples])
        states[:, _ATTITUDE] = project_to_rotation(
            states[:, _ATTITUDE].reshape(-1, 3, 3)).reshape(-1, 9)
        values = np.asarray(self.path_outputs.map(len(states))(
            states.T, controls.T, cycle.wind_speed_reference))
        worst, what = 0.0, ""
        lower, upper = OUTPUTS.bounds(env)
        for row, (name, allowance) in zip(values, PATH_ALLOWANCES.items()):
            lo, hi = lower[OUTPUTS.index(name)], upper[OUTPUTS.index(name)]
            sides = [("above", hi, row.max() - hi, row.max()), ("below", lo, lo - row.min(), row.min())]
            for side, bound, excess, extreme in sides:
                if excess / allowance > worst:
                    worst = excess / allowance
                    what = (f"{name} reaches {extreme:.4g}, {excess:.3g} {side} its bound {bound:.4g} "
                            f"(allowed {allowance:g} between collocation points)")
        return _check("path_bounds", worst, 1.0, "-",
                      f"along the re-simulated arcs the {what}")

    def _resimulate_period(self, cycle: Collocated) -> tuple[float, float]:
        """One open-loop re-simulation of the whole period, stopped once it has clearly
        diverged."""
        N = cycle.controls.shape[0]
        h = cycle.period / N
        integrate = self._integrator(cycle.wind_speed_reference, h, RESIMULATION_BUDGET * N)
        y = np.append(cycle.mesh_states[0], 0.0)
        limit = 0.25 * self._length(cycle)
        deviation, held = 0.0, 0.0
        for k in range(N):
            sol = integrate(y, cycle.controls[k])
            if sol is None:
                break
            y = sol.y[:, -1]
            deviation = float(np.linalg.norm(y[_POSITION] - cycle.mesh_states[k + 1, _POSITION]))
            if deviation > limit:
                break
            held = (k + 1) * h
        return deviation, held


def constraint_violation(g, lbg, ubg, w, lbx, ubx) -> float:
    """Largest violation of g in [lbg, ubg] and w in [lbx, ubx] [-]."""
    gv = np.maximum(np.maximum(lbg - g, g - ubg), 0.0)
    wv = np.maximum(np.maximum(lbx - w, w - ubx), 0.0)
    return float(max(gv.max(initial=0.0), wv.max(initial=0.0)))
