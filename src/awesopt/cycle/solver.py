"""The power-optimal pumping cycle at one wind speed: the public solve function and its result."""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from awesopt.model import atmosphere

from awesopt.ocp import homotopy
from awesopt.cycle import verification as checks_module
from awesopt.ocp.collocation import RadauCollocation
from awesopt.config import Configuration, Numerics, System
from awesopt.model.dynamics import TetheredAircraft
from awesopt.ocp.guess import GUESSES
from awesopt.ocp.transcription import TRACKED_STATES, Parameters, PeriodicOCP, Solution
from awesopt.runtime import warn_if_blas_threads_unset
from awesopt.model.units import column_name


@dataclass(frozen=True)
class StepReport:
    """What one homotopy step did."""

    name: str
    status: str
    iterations: int
    seconds: float


#: Summary quantities of a cycle, in SI units (names from :mod:`awesopt.model.units`).
SUMMARY = ("average_power_electrical", "average_power_mechanical", "period", "energy_per_cycle",
           "reel_out_power", "reel_in_power", "reel_out_time", "reel_in_time", "tension_max",
           "tether_length_min", "tether_length_max", "altitude_min", "altitude_max")


@dataclass
class CycleResult:
    """A solved (or failed) periodic cycle.

    Attributes
    ----------
    wind_speed_reference : float
        Wind speed at the reference height [m/s].
    status : str
        ``"verified"`` (converged and every check passed), ``"unverified"`` (converged, a check
        failed: do not quote its numbers), or ``"failed"`` (the solver did not converge).
    message : str
        IPOPT's return status of the last step, or the reason of the failure.
    steps : list of StepReport
        Homotopy steps with their iterations and times.
    build_time, solve_time : float
        Seconds spent building the solver that gave this result (the same for all its
        results) and in this result's solves.
    time : ndarray
        Time grid [s]: t = 0, then every collocation point.
    states, controls, algebraic, outputs : dict of name -> ndarray
        Trajectories on the time grid (controls are piecewise constant per interval).
    summary : dict of name -> float
        The quantities of :data:`SUMMARY`, SI units.
    checks : Checks or None
        Verification (None for a failed solve).
    """

    wind_speed_reference: float
    status: str
    message: str
    steps: list[StepReport]
    build_time: float
    solve_time: float
    time: np.ndarray
    states: dict[str, np.ndarray]
    controls: dict[str, np.ndarray]
    algebraic: dict[str, np.ndarray]
    outputs: dict[str, np.ndarray]
    summary: dict[str, float]
    checks: checks_module.Checks | None
    numerics: dict = field(default_factory=dict)
    #: IPOPT's multipliers (lam_x, lam_g) of the solution, for a primal-dual warm start; kept in
    #: memory only (None for a result loaded from disk).
    multipliers: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)
    #: The generated guess (a name of :data:`awesopt.ocp.guess.GUESSES`) of a cold start chosen by
    #: :func:`solve_cycle`'s search; "" otherwise.
    guess: str = ""
    #: The search's other starts at this speed, by guess name (best first): the local optima it
    #: did not keep.
    others: dict[str, "CycleResult"] = field(default_factory=dict, repr=False)

    @property
    def verified(self) -> bool:
        return self.status == "verified"

    @property
    def iterations(self) -> int:
        """Total IPOPT iterations over the homotopy steps."""
        return sum(s.iterations for s in self.steps)

    @property
    def average_power(self) -> float:
        """Average electrical power over the cycle [W]."""
        return self.summary["average_power_electrical"]

    @property
    def period(self) -> float:
        """Period [s]."""
        return self.summary["period"]

    def to_frame(self):
        """The trajectories as a pandas DataFrame indexed by time (``time_s``): every state,
        algebraic variable, control and output, and the elevation, azimuth, roll, pitch and yaw
        (:func:`flight_angles`), each column named with its SI unit (``tension_N``)."""
        import pandas as pd

        series = {**self.states, **self.algebraic, **self.controls, **self.outputs,
                  **flight_angles(self.states)}
        frame = pd.DataFrame({column_name(k): np.asarray(v) for k, v in series.items()},
                             index=pd.Index(np.asarray(self.time), name=column_name("time")))
        return frame


def flight_angles(states: dict) -> dict[str, np.ndarray]:
    """Elevation, azimuth and the ZYX Euler angles of a trajectory [rad].

    Parameters
    ----------
    states : dict
        ``p_x, p_y, p_z`` [m] (north, east, down at the ground station) and ``R_11 ... R_33``
        (the body axes in earth coordinates, row by row).

    Returns
    -------
    dict
        ``elevation`` = atan2(-p_z, sqrt(p_x^2 + p_y^2)), ``azimuth`` = atan2(p_y, p_x) (0
        downwind, positive east), and for R = R_z(yaw) R_y(pitch) R_x(roll): ``roll`` =
        atan2(R_32, R_33), ``pitch`` = -asin(R_31), ``yaw`` = atan2(R_21, R_11).
    """
    p_x, p_y, p_z = (np.asarray(states[n], dtype=float) for n in ("p_x", "p_y", "p_z"))
    r = {n: np.asarray(states[n], dtype=float) for n in ("R_11", "R_21", "R_31", "R_32", "R_33")}
    return {"elevation": np.arctan2(-p_z, np.hypot(p_x, p_y)), "azimuth": np.arctan2(p_y, p_x),
            "roll": np.arctan2(r["R_32"], r["R_33"]),
            "pitch": -np.arcsin(np.clip(r["R_31"], -1.0, 1.0)),
            "yaw": np.arctan2(r["R_21"], r["R_11"])}


class NoCycleExists(ValueError):
    """No periodic cycle can exist at this wind speed within the envelope (proved, not solved)."""


def highest_feasible_wind_speed(system: System) -> float:
    """Reference wind speed above which no periodic cycle exists in the envelope [m/s].

    Over one period the position returns to its start, so the mean ground velocity is zero and
    the mean apparent-wind vector v - w is minus the mean wind. The wind blows in one direction
    and grows with height, so that mean is at least w(h_min): somewhere on the cycle the airspeed
    is at least w(h_min). Hence no cycle exists once w(h_min) > airspeed_max, i.e. above
    w_ref = airspeed_max / (w(h_min) / w_ref). For the AP2 preset (log profile, 32 m/s, 100 m)
    this is 21.33 m/s; the optimal cycle loses its power somewhat below it.
    """
    env = system.envelope
    return float(atmosphere.reference_wind_speed(system.site, env.altitude_min, env.airspeed_max))


def infeasibility(system: System, wind_speed_reference: float) -> str | None:
    """Why no cycle exists at ``wind_speed_reference`` [m/s], or None if one may."""
    limit = highest_feasible_wind_speed(system)
    if wind_speed_reference <= limit:
        return None
    env = system.envelope
    at_floor = atmosphere.wind_speed(system.site, env.altitude_min, wind_speed_reference)
    return (f"no periodic cycle exists at w_ref = {wind_speed_reference:g} m/s: the wind at the "
            f"lowest allowed altitude ({env.altitude_min:g} m) is {at_floor:.2f} m/s, above "
            f"envelope.airspeed_max = {env.airspeed_max:g} m/s, and a closed path must face at "
            f"least that airspeed (feasible only up to w_ref = {limit:.2f} m/s)")


class CycleSolver:
    """Builds the periodic OCP once for a system and numerics, and solves it at any wind speed.

    Parameters
    ----------
    system : System or Configuration
        The system (a Configuration brings its numerics too).
    numerics : Numerics, optional
        Overrides the configuration's numerics.
    ipopt_options : dict, optional
        Further IPOPT options (names without the ``ipopt.`` prefix), for diagnostics and
        benchmarks.
    """

    def __init__(self, system: System | Configuration, numerics: Numerics | None = None,
                 ipopt_options: dict | None = None):
        if isinstance(system, Configuration):
            numerics = numerics or system.numerics
            system = system.system
        self.system = system
        self.numerics = numerics or Numerics()
        warn_if_blas_threads_unset()
        start = time.perf_counter()
        self.model = TetheredAircraft(system, self.numerics.orthonormality_gain)
        self.ocp = PeriodicOCP(self.model, self.numerics, ipopt_options)
        points = self.numerics.intervals * self.numerics.degree + 1
        self._outputs_on_grid = self.model.output.map(points)
        self.verifier = checks_module.Verifier(self.model)
        self.build_time = time.perf_counter() - start
        self._ipopt_options = ipopt_options
        self._grids: dict[int, CycleSolver] = {}

    def refined(self, intervals: int) -> CycleSolver:
        """A solver of the same system and numerics on a grid of ``intervals`` collocation
        intervals (itself for its own grid), built on first use and kept. Its :meth:`solve`
        warm-starts from a result of any grid (:func:`resample`)."""
        if intervals == self.numerics.intervals:
            return self
        if intervals not in self._grids:
            numerics = dataclasses.replace(self.numerics, intervals=int(intervals))
            self._grids[intervals] = CycleSolver(self.system, numerics, self._ipopt_options)
        return self._grids[intervals]

    # ------------------------------------------------------------------------------------------
    def solve(self, wind_speed_reference: float, warm_start: CycleResult | None = None,
              fallback: bool = True, multipliers: bool = False,
              guess: dict | None = None, max_iterations: int | None = None) -> CycleResult:
        """Solve the power-optimal cycle at ``wind_speed_reference`` [m/s].

        From nothing, the homotopy of :mod:`awesopt.ocp.homotopy` starts at the generated guess
        (followed by a continuation in wind speed above 13 m/s); with ``warm_start`` (a verified
        result, e.g. at a neighbouring wind speed) the power problem is solved directly from it,
        and the homotopy runs only if that fails and ``fallback`` is true. ``multipliers``: start
        from the warm start's multipliers too (primal-dual warm start), where it has them.
        ``guess``: other values of the numerics' ``guess_*`` fields for the generated guess of a
        cold start (e.g. ``{"guess_shape": "circle"}``); the NLP is the same.
        ``max_iterations``: a lower iteration limit for the warm start's solve (a warm start that
        needs more is abandoned: status failed); the homotopy keeps the numerics' limit.
        """
        wind = float(wind_speed_reference)
        if not (np.isfinite(wind) and wind >= 0.0):
            raise ValueError(f"wind_speed_reference = {wind_speed_reference!r}: must be a finite "
                             "number >= 0 [m/s]")
        steps: list[StepReport] = []
        start = time.perf_counter()
        sol = None
        if warm_start is not None:
            duals = warm_start.multipliers if multipliers else None
            sol = self._run(self._pack(warm_start), self._reference(warm_start), wind,
                            (homotopy.POWER,), steps, duals, max_iterations)
        if sol is None or (not sol.success and fallback):
            sol = self._cold(wind, steps, self._guess_numerics(guess))
        solve_time = time.perf_counter() - start
        return self._result(wind, sol, steps, solve_time)

    def _guess_numerics(self, guess: dict | None) -> Numerics:
        """The numerics of a cold start's generated guess: these numerics with ``guess``'s
        ``guess_*`` values (validated like a file)."""
        if not guess:
            return self.numerics
        unknown = [k for k in guess if not k.startswith("guess_")
                   or k not in {f.name for f in dataclasses.fields(Numerics)}]
        if unknown:
            raise ValueError(f"guess {unknown[0]!r}: not a guess_* field of Numerics")
        return dataclasses.replace(self.numerics, **guess)

    def _cold(self, wind: float, steps: list[StepReport], numerics: Numerics) -> dict:
        """From the generated guess: the homotopy at the first continuation speed, then the power
        optimum followed in wind speed up to ``wind``."""
        speeds = homotopy.continuation_speeds(wind)
        w0, reference = homotopy.initial_point(self.ocp, speeds[0], numerics)
        track = self._run(w0, reference, speeds[0], (homotopy.TRACK,), steps)
        sol = track
        if track.success:
            sol = self._run(track.w, reference, speeds[0], (homotopy.POWER,), steps)
            if not sol.success:
                sol = self._run(track.w, reference, speeds[0], homotopy.LADDER, steps)
        for speed in speeds[1:]:
            if not sol.success:
                break
            sol = self._run(sol.w, reference, speed,
                            (homotopy.Step(f"power at {speed:g} m/s", 0.0, 1.0),), steps)
        return sol

    def _reference(self, result: CycleResult) -> np.ndarray | None:
        """The tracked states of a result at the collocation points: the reference of the
        integral phase condition for a warm start (None without that condition)."""
        if self.numerics.phase_condition != "integral":
            return None
        states, _, _ = resample(result, self.numerics.intervals, self.numerics.degree)
        return np.array([states[n][1:] for n in TRACKED_STATES])

    def _run(self, w0, reference, wind, sequence, steps, multipliers=None,
             max_iterations=None) -> Solution:
        """Run homotopy steps in order (at least one), each from the previous solution; stop
        at a failure."""
        sol = None
        for step in sequence:
            t = time.perf_counter()
            parameters = Parameters(wind, step.relaxation, step.power_weight, reference)
            sol = self.ocp.solve(w0 if sol is None else sol.w, parameters, multipliers,
                                 max_iterations)
            multipliers = None
            steps.append(StepReport(step.name, sol.status, sol.iterations,
                                    time.perf_counter() - t))
            if not sol.success:
                break
        return sol

    def _pack(self, result: CycleResult) -> np.ndarray:
        """NLP vector from a result's trajectories (the inverse of the time-grid layout), on this
        solver's grid (see :func:`resample` for a result of another grid)."""
        n = self.numerics
        states, controls, lam = resample(result, n.intervals, n.degree)
        names = [v.name for v in self.model.states]
        xs = np.array([states[k] for k in names])
        us = np.array([controls[v.name][1::n.degree] for v in self.model.controls])
        return self.ocp.pack(xs[:, 0], xs[:, 1:], lam[1:], us,
                             np.zeros((self.ocp.nf, n.intervals)), result.period)

    # ------------------------------------------------------------------------------------------
    def _result(self, wind, sol: Solution, steps, solve_time) -> CycleResult:
        model, ocp, n = self.model, self.ocp, self.numerics
        N, d = n.intervals, n.degree
        blocks = ocp.unpack(sol.w)
        period = blocks["T"]
        tau = np.concatenate([[0.0], ocp.collocation.collocation_times.reshape(-1)])
        xs = np.column_stack([blocks["X0"], blocks["XC"]])                     # (nx, M)
        us = np.column_stack([blocks["U"][:, 0], np.repeat(blocks["U"], d, axis=1)])
        z0 = float(model.algebraic_solution(xs[:, 0], us[:, 0], wind))
        zs = np.concatenate([[z0], blocks["ZC"]])
        ys = np.asarray(self._outputs_on_grid(xs, zs[None, :], us, wind))
        out_names = [v.name for v in model.outputs]
        outputs = {k: ys[i] for i, k in enumerate(out_names)}
        states = {v.name: xs[i] for i, v in enumerate(model.states)}
        controls = {v.name: us[i] for i, v in enumerate(model.controls)}

        weights = np.concatenate([[0.0], ocp.collocation.weights.reshape(-1)])  # over [0, 1]
        p_e, p_m = outputs["power_electrical"], outputs["power_mechanical"]
        out_mask = states["reel_speed"] > 0
        t_out = period * weights[out_mask].sum()
        t_in = period * weights[~out_mask].sum()
        summary = {
            "average_power_electrical": float(weights @ p_e),
            "average_power_mechanical": float(weights @ p_m),
            "period": period,
            "energy_per_cycle": float(weights @ p_e) * period,
            "reel_out_power": float(period * weights[out_mask] @ p_e[out_mask] / t_out) if t_out > 0 else 0.0,
            "reel_in_power": float(period * weights[~out_mask] @ p_e[~out_mask] / t_in) if t_in > 0 else 0.0,
            "reel_out_time": float(t_out),
            "reel_in_time": float(t_in),
            "tension_max": float(outputs["tension"].max()),
            "tether_length_min": float(states["tether_length"].min()),
            "tether_length_max": float(states["tether_length"].max()),
            "altitude_min": float(outputs["altitude"].min()),
            "altitude_max": float(outputs["altitude"].max()),
        }
        message = sol.status
        checks = None
        if sol.success:
            violation = checks_module.constraint_violation(sol.g, ocp.lbg, ocp.ubg, sol.w,
                                                           *ocp.variable_bounds(0.0))
            mesh = np.column_stack([xs[:, 0], xs[:, d::d]]).T                    # (N + 1, nx)
            collocated = checks_module.Collocated(wind, period, mesh, blocks["U"].T, xs.T,
                                                  summary["average_power_electrical"])
            checks = self.verifier.verify(collocated, violation, n.check_tolerance)
            status = "verified" if checks.passed else "unverified"
        else:
            status = "failed"
            message = f"IPOPT did not converge: {sol.status}"
            if sol.status == "Maximum_WallTime_Exceeded":
                message += (f" (a homotopy step did not converge within numerics.max_step_seconds = "
                            f"{n.max_step_seconds:g} s; on grids much finer than the default, "
                            "raise it)")
            elif sol.status == "User_Requested_Stop":
                message += (f" (stopped at the limit of this warm start, {sol.iterations} "
                            "iterations)")
            elif sol.status == "Maximum_Iterations_Exceeded":
                message += (f" (a homotopy step did not converge within numerics.max_iterations = "
                            f"{n.max_iterations} iterations)")
        return CycleResult(
            wind_speed_reference=wind, status=status, message=message, steps=steps,
            build_time=self.build_time, solve_time=solve_time, time=tau * period, states=states,
            controls=controls, algebraic={"lambda": zs}, outputs=outputs, summary=summary,
            checks=checks, numerics={"intervals": N, "degree": d},
            multipliers=(sol.lam_x, sol.lam_g))


def resample(result: CycleResult, intervals: int, degree: int
             ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray], np.ndarray]:
    """A result's states, controls and lambda on the time grid of ``intervals`` Radau intervals
    of ``degree`` (t = 0 and the collocation points), e.g. to warm-start a finer grid.

    On the result's own grid they are returned as they are. Otherwise, in normalised time
    t / T: states and lambda are interpolated linearly between the result's points (exact at
    t = 0, so the consistency conditions of eq. 23k still hold there), and each new interval's
    control is that of the result's interval containing its midpoint.

    Returns
    -------
    states, controls : dict of ndarray
        By name, each (intervals * degree + 1,), controls constant on each interval.
    lam : ndarray
        lambda [N/m] at the same points.
    """
    tau = np.concatenate([[0.0], RadauCollocation(degree, intervals).collocation_times.reshape(-1)])
    own = result.numerics.get("intervals"), result.numerics.get("degree")
    if own == (intervals, degree) or (None in own and np.size(result.time) == tau.size):
        return result.states, result.controls, np.asarray(result.algebraic["lambda"])
    if None in own:
        raise ValueError(f"the result has {np.size(result.time)} time points and no grid "
                         f"(numerics) to resample from; this grid has {tau.size}")
    old_intervals, old_degree = own
    old_tau = np.asarray(result.time) / result.period
    states = {k: np.interp(tau, old_tau, v) for k, v in result.states.items()}
    lam = np.interp(tau, old_tau, result.algebraic["lambda"])
    midpoints = (np.arange(intervals) + 0.5) / intervals
    source = np.minimum((midpoints * old_intervals).astype(int), old_intervals - 1)
    controls = {}
    for k, v in result.controls.items():
        per_interval = np.asarray(v)[1::old_degree][source]
        controls[k] = np.concatenate([[per_interval[0]], np.repeat(per_interval, degree)])
    return states, controls, lam


def solve_cycle(system: System | Configuration, wind_speed_reference: float,
                numerics: Numerics | None = None, warm_start: CycleResult | None = None,
                guess: str | None = None, progress=None) -> CycleResult:
    """Solve the power-optimal pumping cycle of ``system`` at one wind speed.

    The OCP has several local optima (families of cycles that differ in strokes, pattern and
    tether range; up to 15 % apart in power on the AP2). Without a ``warm_start`` or a ``guess``
    this runs a cold start from each guess of the sweep's family search
    (:data:`awesopt.ocp.guess.GUESSES`) and returns the best verified optimum, with the others in
    ``result.others``. A sweep, which carries families across the wind speeds, can reach better
    ones: on the AP2 this search is within 1 % of the curve at 7, 10, 16 and 20 m/s, but 2.2 %
    below it at 4 m/s (measured 2026-12-16), where the curve's family comes down from 7 m/s.

    Parameters
    ----------
    system : System or Configuration
        The system (a Configuration brings its numerics).
    wind_speed_reference : float
        Wind speed at the reference height [m/s].
    numerics : Numerics, optional
        Grid and solver options (default: the configuration's, or :class:`Numerics()`).
    warm_start : CycleResult, optional
        A previous result on the same grid to start from (no search).
    guess : str, optional
        One cold start from this guess of :data:`awesopt.ocp.guess.GUESSES` (no search).
    progress : callable, optional
        ``progress(guess, result)`` after each cold start of the search.

    Returns
    -------
    CycleResult
        Check ``result.status``: only ``"verified"`` results should be quoted. ``result.guess``
        names the start it came from.

    Raises
    ------
    NoCycleExists
        Above :func:`highest_feasible_wind_speed`, before the problem is built.
    ValueError
        For a ``guess`` that is not a name of :data:`awesopt.ocp.guess.GUESSES`.

    Notes
    -----
    To solve at many wind speeds, build a :class:`CycleSolver` once and call its ``solve``, or
    run a sweep (:func:`awesopt.curve.sweep.sweep`), which continues each family across the speeds.
    """
    if guess is not None and guess not in GUESSES:
        raise ValueError(f"guess {guess!r}: expected one of {', '.join(GUESSES)}")
    reason = infeasibility(system.system if isinstance(system, Configuration) else system,
                           float(wind_speed_reference))
    if reason is not None:
        raise NoCycleExists(reason)
    solver = CycleSolver(system, numerics)
    if warm_start is not None:
        return solver.solve(wind_speed_reference, warm_start)
    return best_start(solver, wind_speed_reference, [guess] if guess else list(GUESSES),
                      progress)


def best_start(solver: CycleSolver, wind_speed_reference: float, guesses: list[str],
               progress=None) -> CycleResult:
    """Cold starts from ``guesses`` (names of :data:`awesopt.ocp.guess.GUESSES`) at one wind speed
    [m/s], and the best of them (the sweep's rule: verified before converged before failed; a
    later start replaces an earlier one with more power by more than :data:`BETTER`), named in
    its ``guess``, with the others in its ``others``, the most powerful first. ``progress``:
    called as ``progress(guess, result)`` after each start."""
    tried = []
    for name in guesses:
        tried.append(dataclasses.replace(solver.solve(wind_speed_reference, guess=GUESSES[name]),
                                         guess=name))
        if progress is not None:
            progress(name, tried[-1])
    best = tried[0]
    for result in tried[1:]:
        if _rank(result) > _rank(best) or (_rank(result) == _rank(best) == 2 and result.average_power
                                            > best.average_power + BETTER * abs(best.average_power)):
            best = result
    others = sorted((r for r in tried if r is not best), key=lambda r: (-_rank(r), -np.nan_to_num(
        r.average_power, nan=-np.inf)))
    return dataclasses.replace(best, others={r.guess: r for r in others})


#: A later start replaces an earlier one only with more power than this fraction (as a sweep's
#: candidate replaces a point: :data:`awesopt.curve.sweep.IMPROVEMENT`).
BETTER = 1e-3


def _rank(result: CycleResult) -> int:
    """2 verified, 1 converged but unverified, 0 failed."""
    return {"verified": 2, "unverified": 1}.get(result.status, 0)
