"""The power curve: a warm-started sweep of the periodic OCP over wind speeds, durable and resumable.

The sweep starts cold at a well-converged wind speed and walks outwards in both directions, each
point warm-started from its verified neighbour, until two consecutive speeds give no verified
cycle (the rest of that side is reported as not attempted). A failed point is retried from a
point halfway to its neighbour (a smaller step), then from the cold homotopy; every homotopy step
has an iteration limit (Numerics.max_iterations, with a wall-time limit behind it as a safety
net), so a hard point costs bounded time.

The problem is non-convex, and a warm-started chain can follow a family of local optima that
another start beats by up to 15 % (measured on the AP2). Two defences: at a few guard speeds a
cold solve runs beside the warm one and the better verified optimum is kept; and whenever a
point's optimum did not come from its inner neighbour (a guard or a recovery found it), it is
carried back: the inner points are re-solved warm from it, for as long as that raises their
power, and an improvement that reaches the start crosses into the other side.

Speeds above :func:`awesopt.cycle.highest_feasible_wind_speed` are classified infeasible without
a solve (no periodic cycle exists there). Each point is written to disk the moment it is solved,
under a fingerprint of every input, so a rerun resumes and other inputs never reuse stale points.
"""

from __future__ import annotations

import contextlib
import csv
import io
import math
import multiprocessing
import os
import queue
import tempfile
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from awesopt.config import Configuration
from awesopt.cycle import SUMMARY, CycleResult, CycleSolver, infeasibility
from awesopt.errors import AwesoptWarning, DataError, InputError, read_user_text
from awesopt.io import write_atomically
from awesopt.store import WIND_SPEED_DECIMALS, PointStore, fingerprint
from awesopt.units import column_name

#: After this many consecutive wind speeds without a verified cycle, a sweep direction stops; the
#: remaining speeds are reported as not attempted.
GIVE_UP_AFTER = 2

#: A cold guard or a carried-back solution replaces a point when its power is higher by this
#: fraction.
IMPROVEMENT = 1e-3

#: IPOPT statuses that mean no cycle exists at that wind speed.
INFEASIBLE_STATUSES = ("Infeasible_Problem_Detected",)


@dataclass
class PowerCurvePoint:
    """One wind speed of the power curve.

    Attributes
    ----------
    wind_speed_reference : float
        [m/s]
    status : str
        ``"verified"``, ``"unverified"`` (converged, failed a check), ``"infeasible"`` (no cycle
        exists) or ``"failed"`` (the solver gave up).
    reason : str
        Why, for anything but verified.
    source : str
        How it was obtained: ``"cold"``, ``"warm from 9.5 m/s"``, ``"cold (guard)"``, ...
    summary : dict
        :data:`awesopt.cycle.SUMMARY` quantities [SI]; NaN without a cycle.
    iterations : int
        IPOPT iterations spent on this point.
    seconds : float
        Wall time spent on this point.
    """

    wind_speed_reference: float
    status: str
    reason: str
    source: str
    summary: dict[str, float]
    iterations: int
    seconds: float

    @property
    def verified(self) -> bool:
        return self.status == "verified"

    @property
    def power(self) -> float:
        return self.summary["average_power_electrical"]


@dataclass
class PowerCurve:
    """Points sorted by wind speed, with the derived cut-in, rated and cut-out values."""

    points: list[PowerCurvePoint]
    fingerprint: str = ""
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        self.points = sorted(self.points, key=lambda p: p.wind_speed_reference)

    @property
    def wind_speeds(self) -> np.ndarray:
        return np.array([p.wind_speed_reference for p in self.points])

    @property
    def power(self) -> np.ndarray:
        """Average electrical power [W] (NaN where no verified cycle)."""
        return np.array([p.power if p.verified else np.nan for p in self.points])

    def verified_curve(self) -> tuple[np.ndarray, np.ndarray]:
        """Wind speeds [m/s] and power [W] of the verified points only."""
        mask = np.array([p.verified for p in self.points], dtype=bool)
        return self.wind_speeds[mask], self.power[mask]

    @property
    def status_counts(self) -> dict[str, int]:
        """How many points have each status."""
        return {s: sum(p.status == s for p in self.points)
                for s in ("verified", "unverified", "infeasible", "failed")}

    @property
    def cut_in(self) -> float:
        """Lowest wind speed of net positive power [m/s] (linear interpolation at the first
        sign change; the first verified speed if the curve starts positive; NaN if never)."""
        w, p = self.verified_curve()
        for i in range(len(w)):
            if p[i] > 0:
                if i == 0:
                    return float(w[0])
                return float(w[i - 1] + (w[i] - w[i - 1]) * (0 - p[i - 1]) / (p[i] - p[i - 1]))
        return math.nan

    @property
    def rated_power(self) -> float:
        """Largest verified average power [W]."""
        _, p = self.verified_curve()
        return float(np.max(p)) if p.size else math.nan

    @property
    def rated_wind_speed(self) -> float:
        """Lowest wind speed at which 99 % of the rated power is reached [m/s]."""
        w, p = self.verified_curve()
        return float(w[np.argmax(p >= 0.99 * self.rated_power)]) if p.size else math.nan

    @property
    def cut_out(self) -> float:
        """Highest wind speed of the verified region above cut-in [m/s]: the last verified point
        before the first point (above rated) with no verified cycle."""
        if not self.points:
            return math.nan
        rated = self.rated_wind_speed
        last = math.nan
        for p in self.points:
            if p.wind_speed_reference < rated:
                continue
            if not p.verified:
                break
            last = p.wind_speed_reference
        return last

    # ------------------------------------------------------------------------------------------
    COLUMNS = ("average_power_electrical", "average_power_mechanical", "period",
               "energy_per_cycle", "reel_out_power", "reel_in_power", "reel_out_time",
               "reel_in_time", "tension_max", "tether_length_min", "tether_length_max",
               "altitude_min", "altitude_max")

    def to_csv(self, path: str | Path) -> Path:
        """One row per wind speed: status, powers, period, reel-out/in, tension, tether range."""
        table = io.StringIO(newline="")
        writer = csv.writer(table)
        writer.writerow([column_name("wind_speed_reference"), "status"]
                        + [column_name(c) for c in self.COLUMNS]
                        + ["iterations", "solve_time_s", "source", "reason"])
        for p in self.points:
            writer.writerow([p.wind_speed_reference, p.status]
                            + [repr(float(p.summary.get(c, math.nan))) for c in self.COLUMNS]
                            + [p.iterations, f"{p.seconds:.3f}", p.source, p.reason])
        return write_atomically(path, table.getvalue())


#: Units a power column may declare (suffix ``_W``, ``_kW``, ``_MW`` or ``[kW]``...) -> factor to W.
POWER_UNITS = {"W": 1.0, "kW": 1e3, "MW": 1e6}
#: Spellings of m/s a wind-speed column may declare.
WIND_UNITS = ("m_s", "m/s", "mps")
#: A power curve whose largest |P| in W lies outside this range gets a warning: its declared unit
#: is probably wrong (a kW curve under _W, say) [W].
PLAUSIBLE_POWER = (100.0, 2e10)


def _declared_unit(name: str) -> str | None:
    """The unit a column name declares: ``power_kW`` -> ``kW``, ``power [kW]`` -> ``kW``."""
    name = name.strip()
    if name.endswith("]") and "[" in name:
        return name[name.rindex("[") + 1:-1].strip()
    for unit in (*WIND_UNITS, *POWER_UNITS):
        if name.endswith("_" + unit):
            return unit
    return None


def read_power_curve(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Wind speeds [m/s] and power [W] from a CSV power curve.

    Either awesopt's own ``power_curve.csv`` (verified rows only) or any curve, e.g. a wind
    turbine's, whose first two columns are the wind speed and the power, each naming its unit in
    the header: ``wind_m_s`` (or ``[m/s]``, ``_mps``) and ``power_W``, ``_kW`` or ``_MW`` (or
    ``[kW]``...). Lines starting with ``#`` are comments.

    Raises
    ------
    DataError
        Unreadable or non-UTF-8 file, a header without units, a row that is not numbers, a
        non-finite or negative wind speed, non-finite power, wind speeds that do not increase
        strictly, or fewer than two usable rows.

    Warns
    -----
    AwesoptWarning
        When the largest |P| does not fit the declared unit (outside :data:`PLAUSIBLE_POWER`).
    """
    path = Path(path)
    text = read_user_text(path, "the power curve", DataError)
    numbered = [(n, ln) for n, ln in enumerate(text.splitlines(), 1)
                if ln.strip() and not ln.lstrip().startswith("#")]
    if not numbered:
        raise DataError(f"{path}: no header and no rows; expected a wind-speed and a power column")
    header = [h.strip() for h in next(csv.reader([numbered[0][1]]))]
    rows = [(n, next(csv.reader([ln]))) for n, ln in numbered[1:]]
    own_w, own_p = column_name("wind_speed_reference"), column_name("average_power_electrical")
    if own_w in header and own_p in header and "status" in header:
        iw, ip, ist = header.index(own_w), header.index(own_p), header.index("status")
        body = [(n, r) for n, r in rows if len(r) > ist and r[ist] == "verified"]
        scale, what = 1.0, "verified row"
    else:
        if len(header) < 2:
            raise DataError(f"{path}: expected two columns, wind speed [m/s] and power [W, kW or MW]")
        iw, ip = 0, 1
        if _declared_unit(header[0]) not in WIND_UNITS:
            raise DataError(f"{path}: the wind-speed column {header[0]!r} must name its unit, "
                            "e.g. wind_speed_m_s or 'wind speed [m/s]'")
        unit = _declared_unit(header[1])
        if unit not in POWER_UNITS:
            raise DataError(f"{path}: the power column {header[1]!r} must name its unit as a "
                            "suffix _W, _kW or _MW (or [W], [kW], [MW])")
        body, scale, what = rows, POWER_UNITS[unit], "row"
    data, lines = [], []
    for line, row in body:
        try:
            w, p = float(row[iw]), float(row[ip])
        except (ValueError, IndexError):
            raise DataError(f"{path}: line {line} is not numbers in the columns "
                            f"{header[iw]!r} and {header[ip]!r}: {','.join(row)!r}") from None
        if not (math.isfinite(w) and w >= 0):
            raise DataError(f"{path}: line {line}: wind speed {w!r} must be a finite number >= 0")
        if not math.isfinite(p):
            raise DataError(f"{path}: line {line}: power {p!r} is not a finite number")
        data.append((w, p * scale))
        lines.append(line)
    if len(data) < 2:
        raise DataError(f"{path}: {len(data)} {what}{'' if len(data) == 1 else 's'}; a power curve "
                        "needs at least two")
    w, p = np.array(data).T
    steps = np.flatnonzero(np.diff(w) <= 0)
    if steps.size:
        i = int(steps[0])
        kind = "repeats" if w[i + 1] == w[i] else "is below"
        raise DataError(f"{path}: wind speeds must increase strictly: {w[i + 1]:g} m/s {kind} "
                        f"{w[i]:g} m/s (lines {lines[i]} and {lines[i + 1]})")
    peak = float(np.max(np.abs(p)))
    if not (PLAUSIBLE_POWER[0] <= peak <= PLAUSIBLE_POWER[1]):
        warnings.warn(f"{path}: column {header[ip]!r}: the largest |power| is {peak:.4g} W, "
                      f"outside {PLAUSIBLE_POWER[0]:g} W to {PLAUSIBLE_POWER[1]:.0e} W for a "
                      "power curve: is the unit in the header right?", AwesoptWarning, stacklevel=2)
    return w, p


# --------------------------------------------------------------------------------------------
# The sweep
# --------------------------------------------------------------------------------------------

def default_wind_speeds() -> np.ndarray:
    """1 to 25 m/s in steps of 0.5 m/s (49 speeds)."""
    return wind_speed_grid(np.arange(1.0, 25.0 + 1e-9, 0.5))


def wind_speed_grid(speeds) -> np.ndarray:
    """The sorted wind speeds of a sweep [m/s], each rounded to 0.01 m/s, the resolution at which
    points are stored (:data:`awesopt.store.WIND_SPEED_DECIMALS`).

    Raises
    ------
    InputError
        For an empty list, a speed that is not a finite number >= 0, or two speeds that round to
        the same 0.01 m/s (e.g. 22.005 and 22.01).
    """
    try:
        raw = np.asarray(speeds, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"wind speeds {speeds!r}: expected a list of numbers [m/s]") from None
    if raw.ndim != 1 or raw.size == 0:
        raise InputError("wind speeds: expected a non-empty list of numbers [m/s]")
    bad = raw[~(np.isfinite(raw) & (raw >= 0))]
    if bad.size:
        raise InputError(f"wind speed {bad[0]!r}: must be a finite number >= 0 [m/s]")
    rounded = np.round(raw, WIND_SPEED_DECIMALS)
    order = np.argsort(rounded, kind="stable")
    for a, b in zip(order[:-1], order[1:]):
        if rounded[a] == rounded[b] and raw[a] != raw[b]:
            raise InputError(f"wind speeds {raw[a]:g} and {raw[b]:g} m/s both round to "
                             f"{rounded[a]:.{WIND_SPEED_DECIMALS}f} m/s, the resolution of the "
                             "power curve: space them at least 0.01 m/s apart")
    return np.unique(rounded)


def default_guard_speeds(speeds) -> list[float]:
    """Multiples of 2.5 m/s from 2.5 to 20 m/s among ``speeds``.

    Measured on the AP2 (40 x 4): at 15 m/s a cold solve found 8.81 kW where the warm-started
    chain had reached 7.94 kW at 14.5 m/s; cold solves above 20 m/s need a long wind-speed
    continuation.
    """
    return [float(w) for w in speeds if 2.5 <= w <= 20.0 and abs(w / 2.5 - round(w / 2.5)) < 1e-9]


def _classify(result: CycleResult) -> tuple[str, str]:
    if result.status in ("verified", "unverified"):
        reason = "" if result.verified else "; ".join(result.checks.failures)
        return result.status, reason
    last = result.steps[-1].status if result.steps else result.message
    if last in INFEASIBLE_STATUSES:
        return "infeasible", f"IPOPT: {last} (no periodic cycle within the envelope)"
    return "failed", result.message


def _point(wind: float, result: CycleResult | None, status: str, reason: str, source: str,
           iterations: int, seconds: float) -> PowerCurvePoint:
    summary = dict(result.summary) if result is not None and status in ("verified", "unverified") \
        else {k: math.nan for k in SUMMARY}
    return PowerCurvePoint(wind, status, reason, source, summary, iterations, seconds)


#: Source of a point where the guard's cold solve beat the warm-started one.
GUARD_WON = "cold (guard: better than warm)"

ProgressCallback = Callable[[int, int, PowerCurvePoint, bool], None]


def sweep(configuration: Configuration, wind_speeds=None, store: str | Path | None = None,
          guard_speeds=None, start: float = 10.0, progress: ProgressCallback | None = None,
          solver: CycleSolver | None = None, workers: int = 1) -> PowerCurve:
    """The power curve of ``configuration`` over ``wind_speeds`` [m/s].

    Parameters
    ----------
    configuration : Configuration
        System and numerics.
    wind_speeds : array, optional
        Reference-height wind speeds [m/s] (default :func:`default_wind_speeds`).
    store : path, optional
        Folder for the solved points (resumable); none: kept in memory only.
    guard_speeds : array, optional
        Speeds where a cold solve is compared with the warm one (default
        :func:`default_guard_speeds`).
    start : float
        The sweep starts cold at the listed speed closest to this one [m/s].
    progress : callable, optional
        ``progress(done, total, point, resumed)`` after each point.
    solver : CycleSolver, optional
        A solver already built for this configuration.
    workers : int
        1, or 2: after the start point the two sides run in two processes (forked, so the
        built problem is shared; where fork is unavailable the sides run one after the other).
        The algorithm is the same either way: each side walks outwards from the start, then an
        improvement that reached the start's neighbour is carried across the start.

    Returns
    -------
    PowerCurve
    """
    speeds = default_wind_speeds() if wind_speeds is None else wind_speed_grid(wind_speeds)
    if workers not in (1, 2):
        raise ValueError(f"workers = {workers!r}: must be 1 or 2")
    parallel = workers == 2 and "fork" in multiprocessing.get_all_start_methods()
    scratch = None
    if parallel and store is None:       # the processes exchange their cycles through a store
        scratch = tempfile.TemporaryDirectory(prefix="awesopt-sweep-")
        store = scratch.name
    if guard_speeds is None:
        guard_speeds = default_guard_speeds(speeds)
    guard = {float(w) for w in wind_speed_grid(guard_speeds)} if len(guard_speeds) else set()
    first = float(speeds[np.argmin(np.abs(speeds - start))])
    plan = {"wind_speeds": speeds.tolist(), "guard": sorted(guard), "start": first,
            "give_up_after": GIVE_UP_AFTER, "improvement": IMPROVEMENT}
    key = fingerprint(configuration, plan)
    points_store = PointStore(store, key, PowerCurvePoint, plan) if store is not None else None
    try:
        with points_store if points_store is not None else contextlib.nullcontext():
            curve = _sweep(configuration, speeds, guard, first, points_store, progress, solver,
                           parallel)
    finally:
        if scratch is not None:
            scratch.cleanup()
    curve.fingerprint = key
    return curve


def _sweep(configuration, speeds, guard, first, points_store, progress, solver, parallel):
    """The sweep itself, with the store (if any) locked by this process."""
    solver = solver or CycleSolver(configuration)

    done: dict[float, PowerCurvePoint] = {}
    cycles: dict[float, CycleResult] = {}
    total = speeds.size
    outbox = []           # in a forked side process: the queue to the parent

    def finish(point, cycle, resumed=False):
        done[point.wind_speed_reference] = point
        if cycle is not None and point.verified:
            cycles[point.wind_speed_reference] = cycle
        if points_store is not None and not resumed:
            points_store.save(point, cycle)
        if outbox:
            if not multiprocessing.parent_process().is_alive():
                os._exit(1)   # the sweep's main process was killed: stop, this point is saved
            outbox[0].put((point, resumed))
        elif progress is not None:
            progress(len(done), total, point, resumed)

    def solve_at(wind: float, neighbour: CycleResult | None):
        t0 = time.perf_counter()
        iterations = 0
        source = "cold" if neighbour is None else f"warm from {neighbour.wind_speed_reference:g} m/s"
        result = solver.solve(wind, warm_start=neighbour, fallback=False)
        iterations += result.iterations
        if not result.verified and neighbour is not None:
            # a smaller step: halfway from the neighbour, then on from there
            half = 0.5 * (wind + neighbour.wind_speed_reference)
            bridge = solver.solve(half, warm_start=neighbour, fallback=False)
            iterations += bridge.iterations
            if bridge.verified:
                retry = solver.solve(wind, warm_start=bridge, fallback=False)
                iterations += retry.iterations
                if retry.verified:
                    result, source = retry, f"warm via {half:g} m/s"
        tried_cold = neighbour is None
        if not result.verified and not tried_cold:
            cold = solver.solve(wind)   # the homotopy from the generated guess, last resort
            iterations += cold.iterations
            tried_cold = True
            if cold.verified or not result.checks:
                result, source = cold, "cold (warm start failed)"
        if wind in guard and not tried_cold:
            cold = solver.solve(wind)
            iterations += cold.iterations
            if cold.verified and (not result.verified
                                  or cold.average_power > result.average_power * (1 + IMPROVEMENT)):
                result, source = cold, GUARD_WON
        status, reason = _classify(result)
        return _point(wind, result, status, reason, source, iterations, time.perf_counter() - t0), result

    def carry_back(wind: float, inner) -> None:
        """The optimum at ``wind`` did not come from its inner neighbour (a cold guard or a
        recovery found it): re-solve the points between it and the start (``inner``, nearest
        first) warm from it, as long as that improves them. Resumable: carried-back points and
        declined attempts are on disk."""
        neighbour = cycles[wind]
        tag = f"carried back from {wind:g} m/s"
        for w in map(float, inner):
            old = done[w]
            if tag in old.source:                      # resumed, carried back before
                neighbour = cycles[w]
                continue
            if points_store is not None and points_store.tried(w, tag):
                return
            t0 = time.perf_counter()
            result = solver.solve(w, warm_start=neighbour, fallback=False)
            seconds = old.seconds + time.perf_counter() - t0
            if not (result.verified and (not old.verified
                                         or result.average_power > old.power * (1 + IMPROVEMENT))):
                if points_store is not None:
                    points_store.record_attempt(w, tag)
                return
            finish(_point(w, result, "verified", "",
                          f"warm from {neighbour.wind_speed_reference:g} m/s ({tag})",
                          old.iterations + result.iterations, seconds), result)
            neighbour = result

    def visit(wind: float, neighbour: CycleResult | None) -> CycleResult | None:
        """Solve (or resume) one point; return the warm start for the next one on this side."""
        if points_store is not None:
            saved = points_store.load(wind)
            if saved is not None:
                point, cycle = saved
                finish(point, cycle, resumed=True)
                return cycle if point.verified else neighbour
        reason = infeasibility(solver.system, wind)
        if reason is not None:
            finish(_point(wind, None, "infeasible", reason, "envelope bound", 0, 0.0), None)
            return neighbour
        point, result = solve_at(wind, neighbour)
        finish(point, result if point.status in ("verified", "unverified") else None)
        return result if point.verified else neighbour

    def walk(side) -> None:
        """One side, outwards from the start (carry-backs stop short of the start)."""
        neighbour, misses = cycles.get(first), 0
        for i, wind in enumerate(map(float, side)):
            if misses >= GIVE_UP_AFTER and infeasibility(solver.system, wind) is None:
                finish(_point(wind, None, "failed",
                              f"not attempted: the {GIVE_UP_AFTER} preceding wind speeds on this side "
                              "gave no verified cycle", "skipped", 0, 0.0), None, resumed=True)
                continue
            neighbour = visit(wind, neighbour)
            misses = 0 if done[wind].verified else misses + 1
            if done[wind].verified and not done[wind].source.startswith("warm from"):
                # a cold solve or a detour found this optimum: it may beat the inner points' too
                carry_back(wind, side[:i][::-1])

    visit(first, None)
    sides = [side for side in (speeds[speeds > first], speeds[speeds < first][::-1]) if side.size]
    if parallel:
        _walk_in_parallel(walk, sides, outbox, done, total, progress)
        for w in map(float, speeds):
            if done[w].verified and w not in cycles:
                saved = points_store.load(w)
                if saved is not None and saved[1] is not None:
                    cycles[w] = saved[1]
    else:
        for side in sides:
            walk(side)
    # both sides ran from the same start: carry an improvement at its neighbour across it
    for side, other in zip(sides, sides[::-1]):
        near = float(side[0])
        if done[near].verified and not done[near].source.startswith(f"warm from {first:g} m/s"):
            carry_back(near, [first])
            if other is not side and "carried back" in done[first].source:
                carry_back(first, other)
    return PowerCurve([done[float(w)] for w in speeds],
                      meta={"numerics": {"intervals": solver.numerics.intervals,
                                         "degree": solver.numerics.degree}})


def _walk_in_parallel(walk, sides, outbox, done, total, progress) -> None:
    """Run ``walk(side)`` for each side in a forked process; the parent records the finished
    points they send and reports progress."""
    context = multiprocessing.get_context("fork")
    channel = context.Queue()

    def child(side):
        outbox.append(channel)
        walk(side)

    processes = [context.Process(target=child, args=(side,), daemon=True) for side in sides]
    try:
        for process in processes:
            process.start()
        while True:
            try:
                point, resumed = channel.get(timeout=0.2)
            except queue.Empty:
                if any(p.is_alive() for p in processes):
                    continue
                try:                                 # a last message may still be in the pipe
                    point, resumed = channel.get(timeout=1.0)
                except queue.Empty:
                    break
            done[point.wind_speed_reference] = point
            if progress is not None:
                progress(len(done), total, point, resumed)
        for process in processes:
            process.join()
        failed = [p.exitcode for p in processes if p.exitcode != 0]
        if failed:
            raise RuntimeError(f"a sweep process stopped with exit code {failed[0]} (its message "
                               "is above); the points it solved are saved, rerun to resume")
    finally:
        for process in processes:
            if process.is_alive():
                process.terminate()


def text_progress(stream) -> ProgressCallback:
    """A progress bar on ``stream``: current wind speed, power and status, one line per point."""
    start = time.perf_counter()

    def report(done: int, total: int, point: PowerCurvePoint, resumed: bool) -> None:
        width = 24
        filled = int(round(width * done / total))
        power = f"{point.power / 1e3:6.2f} kW" if point.status in ("verified", "unverified") else "    --   "
        tag = "resumed" if resumed else f"{point.seconds:5.1f} s"
        if "carried back" in point.source:
            tag += " improved: " + point.source[point.source.index("carried back"):].rstrip(")")
        stream.write(f"[{'#' * filled}{'.' * (width - filled)}] {done:3d}/{total} "
                     f"w = {point.wind_speed_reference:5.2f} m/s  P = {power}  {point.status:<10} "
                     f"{tag}  (total {time.perf_counter() - start:6.1f} s)\n")
        stream.flush()

    return report
