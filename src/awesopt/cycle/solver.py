"""The power-optimal pumping cycle at one wind speed: the solver built once for a system, and
the public solve function (its search over starts is :mod:`awesopt.cycle.multistart`)."""

from __future__ import annotations

import dataclasses
import time
from typing import Protocol

import numpy as np

from awesopt.config import Configuration, Numerics, System
from awesopt.cycle import verification
from awesopt.cycle.result import CycleResult, CycleSummary, Grid, StepReport, resample
from awesopt.model.dynamics import TetheredAircraft
from awesopt.model.variables import CONTROLS, OUTPUTS, STATES
from awesopt.ocp import homotopy
from awesopt.ocp.guess import StartGuess
from awesopt.ocp.solver import Solution
from awesopt.ocp.transcription import TRACKED_STATES, Parameters, PeriodicOCP
from awesopt.runtime import reuse_freed_memory, warn_if_blas_threads_unset


class Solver(Protocol):
    """What a sweep needs from a cycle solver (:class:`CycleSolver`, or a stand-in in tests)."""

    def cold(self, wind_speed_reference: float, guess: StartGuess | None = None) -> CycleResult: ...

    def warm(self, wind_speed_reference: float, start: CycleResult, fallback: bool = True,
             multipliers: bool = False, max_iterations: int | None = None) -> CycleResult: ...

    def refined(self, intervals: int) -> Solver: ...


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
        reuse_freed_memory()          # MUMPS's work arrays: not faulted in anew each time
        start = time.perf_counter()
        self.model = TetheredAircraft(system, self.numerics.orthonormality_gain)
        self.ocp = PeriodicOCP(self.model, self.numerics, ipopt_options)
        points = self.numerics.intervals * self.numerics.degree + 1
        self._outputs_on_grid = self.model.output.map(points)
        self.verifier = verification.Verifier(self.model)
        self._setup_time = time.perf_counter() - start
        self.ipopt_options = ipopt_options
        self._grids: dict[int, CycleSolver] = {}

    @property
    def build_time(self) -> float:
        """Seconds spent building this solver so far: the model and the NLP, and the IPOPT
        instances built on first use (:class:`awesopt.ocp.solver.IpoptSolver`)."""
        return self._setup_time + self.ocp.ipopt.build_seconds

    def refined(self, intervals: int) -> CycleSolver:
        """A solver of the same system and numerics on a grid of ``intervals`` collocation
        intervals (itself for its own grid), built on first use and kept. Its :meth:`solve`
        warm start is from a result of any grid (:func:`resample`)."""
        if intervals == self.numerics.intervals:
            return self
        if intervals not in self._grids:
            numerics = dataclasses.replace(self.numerics, intervals=int(intervals))
            self._grids[intervals] = CycleSolver(self.system, numerics, self.ipopt_options)
        return self._grids[intervals]

    # ------------------------------------------------------------------------------------------
    def cold(self, wind_speed_reference: float, guess: StartGuess | None = None) -> CycleResult:
        """The power-optimal cycle at ``wind_speed_reference`` [m/s] from nothing: the homotopy
        of :mod:`awesopt.ocp.homotopy` from the generated guess (followed by a continuation in
        wind speed above 13 m/s on the AP2's site, or the same wind at the guess's altitude on
        another: :func:`~awesopt.ocp.homotopy.continuation_start`). ``guess``: a variant of the
        generated guess (e.g. ``GUESSES["circle"]``, :class:`~awesopt.ocp.guess.StartGuess`); the
        NLP is the same."""
        return self._solve(wind_speed_reference, None, True, False, guess, None)

    def warm(self, wind_speed_reference: float, start: CycleResult, fallback: bool = True,
             multipliers: bool = False, max_iterations: int | None = None) -> CycleResult:
        """The power-optimal cycle at ``wind_speed_reference`` [m/s] from ``start`` (a result of
        any grid, e.g. at a neighbouring wind speed): the power problem solved directly from
        it, and the homotopy of :meth:`cold` only if that fails and ``fallback`` is true.
        ``multipliers``: from the start's multipliers too (a primal-dual warm start), where it
        has them. ``max_iterations``: a lower iteration limit for this solve (one that needs
        more is abandoned: status failed); the homotopy keeps the numerics' limit."""
        return self._solve(wind_speed_reference, start, fallback, multipliers, None,
                           max_iterations)

    def _solve(self, wind_speed_reference, warm_start, fallback, multipliers, guess,
               max_iterations) -> CycleResult:
        wind = float(wind_speed_reference)
        if not (np.isfinite(wind) and wind >= 0.0):
            raise ValueError(f"wind_speed_reference = {wind_speed_reference!r}: must be a finite "
                             "number >= 0 [m/s]")
        steps: list[StepReport] = []
        start, built = time.perf_counter(), self.ocp.ipopt.build_seconds
        sol = None
        if warm_start is not None:
            duals = warm_start.multipliers if multipliers else None
            sol = self._run(self._pack(warm_start), self._reference(warm_start), wind,
                            (homotopy.POWER,), steps, duals, max_iterations, warm_step=True)
        if sol is None or (not sol.success and fallback):
            sol = self._cold(wind, steps, guess.applied_to(self.numerics) if guess
                             else self.numerics)
        solve_time = time.perf_counter() - start - (self.ocp.ipopt.build_seconds - built)
        return self._result(wind, sol, steps, solve_time)

    def _cold(self, wind: float, steps: list[StepReport], numerics: Numerics) -> dict:
        """From the generated guess: the homotopy at the first continuation speed, then the power
        optimum followed in wind speed up to ``wind``."""
        speeds = homotopy.continuation_speeds(wind, homotopy.continuation_start(
            self.system.site, homotopy.guess_altitude(numerics)))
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
             max_iterations=None, warm_step: bool = False) -> Solution:
        """Run homotopy steps in order (at least one), each from the previous solution; stop
        at a failure. ``warm_step``: a warm step from another wind speed's optimum (its own
        IPOPT options, :data:`awesopt.ocp.solver.WARM_STEP_OPTIONS`)."""
        sol = None
        for step in sequence:
            t, built = time.perf_counter(), self.ocp.ipopt.build_seconds
            parameters = Parameters(wind, step.relaxation, step.power_weight, reference)
            sol = self.ocp.solve(w0 if sol is None else sol.w, parameters, multipliers,
                                 max_iterations, warm_step)
            multipliers = None
            steps.append(StepReport(step.name, sol.status, sol.iterations, time.perf_counter() - t
                                    - (self.ocp.ipopt.build_seconds - built)))
            if not sol.success:
                break
        return sol

    def _pack(self, result: CycleResult) -> np.ndarray:
        """NLP vector from a result's trajectories (the inverse of the time-grid layout), on this
        solver's grid (see :func:`resample` for a result of another grid)."""
        n = self.numerics
        states, controls, lam = resample(result, n.intervals, n.degree)
        names = list(STATES)
        xs = np.array([states[k] for k in names])
        us = np.array([controls[name][1::n.degree] for name in CONTROLS])
        return self.ocp.pack(xs[:, 0], xs[:, 1:], lam[1:], us,
                             np.zeros((self.ocp.nf, n.intervals)), result.period)

    # ------------------------------------------------------------------------------------------
    def _result(self, wind, sol: Solution, steps, solve_time) -> CycleResult:
        model, ocp, n = self.model, self.ocp, self.numerics
        N, d = n.intervals, n.degree
        blocks = ocp.unpack(sol.w)
        period = blocks.T
        tau = np.concatenate([[0.0], ocp.collocation.collocation_times.reshape(-1)])
        xs = np.column_stack([blocks.X0, blocks.XC])                     # (nx, M)
        us = np.column_stack([blocks.U[:, 0], np.repeat(blocks.U, d, axis=1)])
        z0 = float(model.algebraic_solution(xs[:, 0], us[:, 0], wind))
        zs = np.concatenate([[z0], blocks.ZC])
        ys = np.asarray(self._outputs_on_grid(xs, zs[None, :], us, wind))
        out_names = list(OUTPUTS)
        outputs = {k: ys[i] for i, k in enumerate(out_names)}
        states = {name: xs[i] for i, name in enumerate(STATES)}
        controls = {name: us[i] for i, name in enumerate(CONTROLS)}

        weights = np.concatenate([[0.0], ocp.collocation.weights.reshape(-1)])  # over [0, 1]
        p_e, p_m = outputs["power_electrical"], outputs["power_mechanical"]
        out_mask = states["reel_speed"] > 0
        t_out = period * weights[out_mask].sum()
        t_in = period * weights[~out_mask].sum()
        summary = CycleSummary(**{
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
        })
        message = sol.status
        checks = None
        if sol.success:
            violation = verification.constraint_violation(sol.g, ocp.lbg, ocp.ubg, sol.w,
                                                           *ocp.variable_bounds(0.0))
            mesh = np.column_stack([xs[:, 0], xs[:, d::d]]).T                    # (N + 1, nx)
            collocated = verification.Collocated(wind, period, mesh, blocks.U.T, xs.T,
                                                  summary.average_power_electrical)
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
            checks=checks, grid=Grid(N, d),
            multipliers=(sol.lam_x, sol.lam_g))
