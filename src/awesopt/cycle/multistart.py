"""The search at one wind speed: starts from the guesses of the family search, from seeds
(optima of a curve) and from the descent (an optimum continued down from a higher speed), run in
this process or at once in forked workers, and the best of them by the one rule
(:mod:`awesopt.cycle.ranking`); :func:`solve_cycle` is its public face."""

from __future__ import annotations

import concurrent.futures as futures
import dataclasses

import numpy as np

from awesopt.config import Configuration, Numerics, System
from awesopt.cycle.families import SAME_POWER
from awesopt.cycle.ranking import best_index, rank
from awesopt.cycle.result import CycleResult
from awesopt.cycle.seeds import Seeds, shipped_seeds
from awesopt.cycle.solver import CycleSolver
from awesopt.cycle.solvers import SOLVERS
from awesopt.model.feasibility import NoCycleExists, infeasibility
from awesopt.ocp.guess import GUESSES
from awesopt.runtime import process_pool, solving_workers

#: IPOPT iteration limit of a warm step from a neighbouring speed's optimum: a seed's (at most
#: half a curve's spacing away), the descent's, and a sweep's continuation step
#: (:class:`~awesopt.curve.policy.SweepPolicy`'s ``continuation_iterations``): a step that
#: fails diverges slowly and grows costly.
WARM_STEP_ITERATIONS = 250
#: A later start replaces an earlier one only with more power than this fraction.
BETTER = SAME_POWER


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
    seeds = seeds_for(system, seeds)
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


def seeds_for(system: System | Configuration, seeds: Seeds | bool) -> Seeds | None:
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
    follows the one rule (:func:`~awesopt.cycle.ranking.replaces`): verified before converged
    before failed; a later start replaces an earlier one with more power by more than
    :data:`BETTER`. It is named in its ``guess``,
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
    ranks = [rank(r.status) for r in tried]
    best = tried[best_index(ranks, [r.average_power for r in tried], BETTER)]
    others = sorted((r for r in tried if r is not best), key=lambda r: (-rank(r.status), -np.nan_to_num(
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
                             max_iterations=WARM_STEP_ITERATIONS)
        if result.verified:
            return dataclasses.replace(result, guess=seed_name(seed))
    result = solver.warm(wind_speed_reference, seed, fallback=False,
                         max_iterations=WARM_STEP_ITERATIONS)
    return dataclasses.replace(result, guess=seed_name(seed))


def _route_in_worker(configuration: Configuration, wind: float,
                     route: str | CycleResult | None) -> CycleResult:
    """:func:`_route` in a worker process, with the solver it inherited
    (:data:`~awesopt.cycle.solvers.SOLVERS`: lent by its parent), or one it builds once."""
    return _route(SOLVERS.get(configuration), wind, route)


def _routes_in_processes(solver: CycleSolver, wind: float, routes: list, workers: int,
                         progress) -> list[CycleResult]:
    """The routes' results, in their order, solved at once in worker processes that inherit
    ``solver``, the longest (the descent, then the cold starts) first."""
    configuration = Configuration("the starts at one wind speed", "", solver.system,
                                  solver.numerics)
    with SOLVERS.lent(configuration, solver), process_pool(min(workers, len(routes))) as pool:
        longest_first = sorted(range(len(routes)), key=lambda k: (
            routes[k] is not None, isinstance(routes[k], CycleResult)))
        pending = {pool.submit(_route_in_worker, configuration, wind, routes[k]): k
                   for k in longest_first}
        results: list = [None] * len(routes)
        for future in futures.as_completed(pending):
            result = results[pending[future]] = future.result()
            if progress is not None:
                progress(result.guess, result)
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
                             max_iterations=WARM_STEP_ITERATIONS)
        steps += result.steps
        seconds += result.solve_time
    if result.wind_speed_reference != wind:        # the route broke off above it
        result = dataclasses.replace(result, status="failed", message=(
            f"the descent from {start_speed:g} m/s stopped at {result.wind_speed_reference:g} "
            f"m/s: {result.message}"), checks=None)
    return dataclasses.replace(result, guess=f"{name} at {start_speed:g} m/s, continued down",
                               steps=steps, solve_time=seconds)
