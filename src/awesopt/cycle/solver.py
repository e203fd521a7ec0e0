"""The power-optimal pumping cycle at one wind speed: the solver built once for a system, and
the public solve function that searches the families of optima."""

from __future__ import annotations

import concurrent.futures as futures
import dataclasses
import time
from typing import Protocol

import numpy as np

from awesopt.config import Configuration, Numerics, System
from awesopt.cycle import verification
from awesopt.cycle.families import SAME_POWER
from awesopt.cycle.result import CycleResult, CycleSummary, Grid, StepReport, resample
from awesopt.cycle.seeds import Seeds, shipped_seeds
from awesopt.model.dynamics import TetheredAircraft
from awesopt.model.feasibility import NoCycleExists, infeasibility
from awesopt.model.variables import CONTROLS, OUTPUTS, STATES
from awesopt.ocp import homotopy
from awesopt.ocp.guess import GUESSES
from awesopt.ocp.solver import Solution
from awesopt.ocp.transcription import TRACKED_STATES, Parameters, PeriodicOCP
from awesopt.runtime import (process_pool, reuse_freed_memory, solving_workers,
                             warn_if_blas_threads_unset)


class Solver(Protocol):
    """What a sweep needs from a cycle solver (:class:`CycleSolver`, or a stand-in in tests)."""

    def cold(self, wind_speed_reference: float, guess: dict | None = None) -> CycleResult: ...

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
        reuse_freed_memory()          # a warm step spent 11 % faulting its pages back in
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
    def cold(self, wind_speed_reference: float, guess: dict | None = None) -> CycleResult:
        """The power-optimal cycle at ``wind_speed_reference`` [m/s] from nothing: the homotopy
        of :mod:`awesopt.ocp.homotopy` from the generated guess (followed by a continuation in
        wind speed above 13 m/s). ``guess``: other values of the numerics' ``guess_*`` fields
        for the generated guess (e.g. ``{"guess_shape": "circle"}``); the NLP is the same."""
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
            sol = self._cold(wind, steps, self._guess_numerics(guess))
        solve_time = time.perf_counter() - start - (self.ocp.ipopt.build_seconds - built)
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
        period = blocks["T"]
        tau = np.concatenate([[0.0], ocp.collocation.collocation_times.reshape(-1)])
        xs = np.column_stack([blocks["X0"], blocks["XC"]])                     # (nx, M)
        us = np.column_stack([blocks["U"][:, 0], np.repeat(blocks["U"], d, axis=1)])
        z0 = float(model.algebraic_solution(xs[:, 0], us[:, 0], wind))
        zs = np.concatenate([[z0], blocks["ZC"]])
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
            collocated = verification.Collocated(wind, period, mesh, blocks["U"].T, xs.T,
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


def solve_cycle(system: System | Configuration, wind_speed_reference: float,
                numerics: Numerics | None = None, warm_start: CycleResult | None = None,
                guess: str | None = None, progress=None, workers: int | None = None,
                seeds: Seeds | bool = True, search: bool = False) -> CycleResult:
    """Solve the power-optimal pumping cycle of ``system`` at one wind speed.

    The OCP has several local optima (families of cycles that differ in strokes, pattern and
    tether range; up to 15 % apart in power on the AP2). Without a ``warm_start`` or a
    ``guess``, this starts from the best optima a power curve of this system found
    (:mod:`awesopt.cycle.seeds`): the curve's optimum at this speed, or its optima at the
    nearest speeds below and above, each re-solved here (seconds). Without seeds for the
    system, where none of them verifies, or with ``search``, it runs the family search too:
    a cold start from each guess of the sweep's (:data:`awesopt.ocp.guess.GUESSES`), and below
    :data:`DESCENT`'s wind speed also that start's optimum continued down (:func:`descent`: at
    low wind the best family comes down from above; minutes). It returns the best verified
    optimum, with the others in ``result.others``.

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
        ``progress(guess, result)`` after each start of the search (the descent's named as in
        :func:`descent`).
    workers : int, optional
        Processes of the search's starts; the result is the same (default: the CLI's).
    seeds : Seeds or bool
        The optima to start from: True for those shipped for this system
        (:func:`~awesopt.cycle.seeds.shipped_seeds`, the presets' curves), False for none (the
        search), or :class:`~awesopt.cycle.seeds.Seeds` (e.g.
        :func:`~awesopt.cycle.seeds.folder_seeds` of an earlier run).
    search : bool
        Run the family search beside the seeds.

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
        For a ``guess`` not in :data:`~awesopt.ocp.guess.GUESSES`, or seeds of another system.

    Notes
    -----
    At many wind speeds, build a :class:`CycleSolver` once (``cold``, ``warm``), or run a sweep
    (:func:`awesopt.curve.sweep.sweep`), which continues each family across the speeds.
    """
    if guess is not None and guess not in GUESSES:
        raise ValueError(f"guess {guess!r}: expected one of {', '.join(GUESSES)}")
    workers = solving_workers(workers)
    reason = infeasibility(system.system if isinstance(system, Configuration) else system,
                           float(wind_speed_reference))
    if reason is not None:
        raise NoCycleExists(reason)
    seeds = _seeds_for(system, seeds)
    solver = CycleSolver(system, numerics)
    if warm_start is not None:
        return solver.warm(wind_speed_reference, warm_start)
    if guess is not None:
        return best_start(solver, wind_speed_reference, [guess], progress)
    starts = seeds.starts(wind_speed_reference, solver.numerics) if seeds is not None else []
    if starts and not search:
        result = best_start(solver, wind_speed_reference, starts, progress, workers=workers)
        if result.verified:
            return result
    return best_start(solver, wind_speed_reference, starts + list(GUESSES), progress,
                      descend=True, workers=workers)


def _seeds_for(system: System | Configuration, seeds: Seeds | bool) -> Seeds | None:
    """:func:`solve_cycle`'s ``seeds`` as Seeds of ``system`` (or None)."""
    if seeds is True:
        return shipped_seeds(system)
    if seeds is False:
        return None
    if not seeds.applies_to(system):
        raise ValueError(f"seeds from {seeds.source}: solved for another system")
    return seeds


def seed_name(seed: CycleResult) -> str:
    """How a start from a seed is named (its ``guess``)."""
    return f"seed {seed.wind_speed_reference:g} m/s"


def best_start(solver: CycleSolver, wind_speed_reference: float, routes: list,
               progress=None, descend: bool = False, workers: int = 1) -> CycleResult:
    """Starts at one wind speed [m/s] and the best of them. ``routes``: names of
    :data:`awesopt.ocp.guess.GUESSES` (a cold start from that guess) and seeds (CycleResults: a
    warm solve from each, :func:`seeded`); with ``descend`` the :func:`descent` too. The best
    follows the sweep's rule: verified before converged before failed; a later start replaces
    an earlier one with more power by more than :data:`BETTER`. It is named in its ``guess``,
    with the others in its ``others``, the most powerful first. ``progress``: called as
    ``progress(guess, result)`` after each start. ``workers`` > 1: the starts run at once in
    that many worker processes (:func:`awesopt.runtime.process_pool`), the longest (the
    descent) first; the result is the same as in one process."""
    wind = float(wind_speed_reference)
    routes = list(routes) + ([None] if descend and wind < DESCENT[1] else [])
    if workers > 1 and len(routes) > 1:
        tried = _routes_in_processes(solver, wind, routes, workers, progress)
    else:
        tried = []
        for route in routes:
            tried.append(_route(solver, wind, route))
            if progress is not None:
                progress(tried[-1].guess, tried[-1])
    best = tried[0]
    for result in tried[1:]:
        if _rank(result) > _rank(best) or (_rank(result) == _rank(best) == 2 and result.average_power
                                            > best.average_power + BETTER * abs(best.average_power)):
            best = result
    others = sorted((r for r in tried if r is not best), key=lambda r: (-_rank(r), -np.nan_to_num(
        r.average_power, nan=-np.inf)))
    return dataclasses.replace(best, others={r.guess: r for r in others})


def _route(solver: CycleSolver, wind: float, route: str | CycleResult | None) -> CycleResult:
    """One start of :func:`best_start`: a cold start from the guess named ``route``, a warm
    solve from a seed, or (None) the :func:`descent`."""
    if route is None:
        return descent(solver, wind)
    if isinstance(route, CycleResult):
        return seeded(solver, wind, route)
    return dataclasses.replace(solver.cold(wind, GUESSES[route]), guess=route)


#: IPOPT iteration limit of each warm step of this module (from a seed, at most half a curve's
#: spacing away, and the descent's): a continuation step's (``SweepPolicy``).
STEP_ITERATIONS = 250


def seeded(solver: CycleSolver, wind_speed_reference: float, seed: CycleResult) -> CycleResult:
    """The optimum at ``wind_speed_reference`` [m/s] from a seed (a verified optimum of a
    curve, at this speed or a neighbouring one), named by :func:`seed_name`: from its primal
    and dual point where it has its multipliers (:meth:`~awesopt.cycle.seeds.Seeds.starts`: at
    its own speed, on its own numerics), from its primal point otherwise or where that does not
    verify; failed where the warm solve fails (no homotopy: the search is the caller's
    fallback)."""
    ocp = getattr(solver, "ocp", None)
    if seed.multipliers is not None and ocp is not None and tuple(
            np.size(m) for m in seed.multipliers) == (ocp.n_variables, ocp.n_constraints):
        result = solver.warm(wind_speed_reference, seed, fallback=False, multipliers=True,
                             max_iterations=STEP_ITERATIONS)
        if result.verified:
            return dataclasses.replace(result, guess=seed_name(seed))
    result = solver.warm(wind_speed_reference, seed, fallback=False,
                         max_iterations=STEP_ITERATIONS)
    return dataclasses.replace(result, guess=seed_name(seed))


#: The solver that :func:`best_start` lends its forked workers (they inherit it, built).
_LENT: list[CycleSolver] = []


def _route_in_worker(system: System, numerics: Numerics, options: dict | None, wind: float,
                     route: str | CycleResult | None) -> CycleResult:
    """:func:`_route` in a worker process: with the solver it inherited, or, where workers are
    spawned, one it builds once."""
    if not _LENT:
        _LENT.append(CycleSolver(system, numerics, options))
    return _route(_LENT[0], wind, route)


def _routes_in_processes(solver: CycleSolver, wind: float, routes: list, workers: int,
                         progress) -> list[CycleResult]:
    """The routes' results, in their order, solved at once in worker processes."""
    _LENT[:] = [solver]
    try:
        with process_pool(min(workers, len(routes))) as pool:
            longest_first = sorted(range(len(routes)), key=lambda k: (
                routes[k] is not None, isinstance(routes[k], CycleResult)))
            pending = {pool.submit(_route_in_worker, solver.system, solver.numerics,
                                   solver.ipopt_options, wind, routes[k]): k
                       for k in longest_first}
            results: list = [None] * len(routes)
            for future in futures.as_completed(pending):
                result = results[pending[future]] = future.result()
                if progress is not None:
                    progress(result.guess, result)
    finally:
        _LENT.clear()
    return results


#: The start whose optimum the search continues down to a lower wind speed: a guess of
#: :data:`awesopt.ocp.guess.GUESSES` and the speed of its cold start [m/s] (the sweep's start at
#: its 7 m/s anchor, where the AP2 curve's family from 4 to 6 m/s comes from: docs/tuning.md).
DESCENT = ("circle", 7.0)
#: The descent's steps in wind speed [m/s] (the default grid's spacing).
DESCENT_STEP = 0.5


def descent(solver: CycleSolver, wind_speed_reference: float) -> CycleResult | None:
    """The cold optimum of :data:`DESCENT` at its wind speed, continued down to
    ``wind_speed_reference`` [m/s] in warm steps of :data:`DESCENT_STEP` (None at or above that
    speed). Its ``guess`` is ``"circle at 7 m/s, continued down"``, its steps and solve time
    those of the whole route; it is failed where a step fails."""
    name, start_speed = DESCENT
    wind = float(wind_speed_reference)
    if wind >= start_speed:
        return None
    result = solver.cold(start_speed, GUESSES[name])
    steps, seconds = list(result.steps), result.solve_time
    speeds = [s for s in np.arange(start_speed - DESCENT_STEP, wind, -DESCENT_STEP)
              if s > wind + 1e-9] + [wind]
    for speed in speeds:
        if not result.verified:
            break
        result = solver.warm(float(speed), result, fallback=False,
                             max_iterations=STEP_ITERATIONS)
        steps += result.steps
        seconds += result.solve_time
    if result.wind_speed_reference != wind:        # the route broke off above it
        result = dataclasses.replace(result, status="failed", message=(
            f"the descent from {start_speed:g} m/s stopped at {result.wind_speed_reference:g} "
            f"m/s: {result.message}"), checks=None)
    return dataclasses.replace(result, guess=f"{name} at {start_speed:g} m/s, continued down",
                               steps=steps, solve_time=seconds)


#: A later start replaces an earlier one only with more power than this fraction.
BETTER = SAME_POWER


def _rank(result: CycleResult) -> int:
    """2 verified, 1 converged but unverified, 0 failed."""
    return {"verified": 2, "unverified": 1}.get(result.status, 0)
