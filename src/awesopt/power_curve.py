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

import csv
import hashlib
import json
import math
import multiprocessing
import os
import queue
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from awesopt import __version__
from awesopt.config import Configuration, dumps
from awesopt.cycle import SUMMARY, CycleResult, CycleSolver, infeasibility
from awesopt.io import load_cycle, save_cycle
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
        path = Path(path)
        with path.open("w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow([column_name("wind_speed_reference"), "status"]
                            + [column_name(c) for c in self.COLUMNS]
                            + ["iterations", "solve_time_s", "source", "reason"])
            for p in self.points:
                writer.writerow([p.wind_speed_reference, p.status]
                                + [repr(float(p.summary.get(c, math.nan))) for c in self.COLUMNS]
                                + [p.iterations, f"{p.seconds:.3f}", p.source, p.reason])
        return path


def read_power_curve(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Wind speeds [m/s] and power [W] from a CSV power curve.

    Either awesopt's own ``power_curve.csv`` (verified rows only) or any two-column curve, e.g. a
    wind turbine's, whose power column names its unit: ``..._W``, ``..._kW`` or ``..._MW``.
    Lines starting with ``#`` are comments.
    """
    from awesopt.config import ConfigError

    path = Path(path)
    try:
        lines = [ln for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the power curve ({exc.strerror})") from None
    rows = list(csv.reader(lines))
    if len(rows) < 3:
        raise ConfigError(f"{path}: a power curve needs a header and at least two rows")
    header = [h.strip() for h in rows[0]]
    own_w, own_p = column_name("wind_speed_reference"), column_name("average_power_electrical")
    try:
        if own_w in header and own_p in header:
            iw, ip, ist = header.index(own_w), header.index(own_p), header.index("status")
            data = [(float(r[iw]), float(r[ip])) for r in rows[1:] if r[ist] == "verified"]
            scale = 1.0
        else:
            if len(header) < 2:
                raise ConfigError(f"{path}: expected two columns, wind speed [m/s] and power")
            unit = header[1].rsplit("_", 1)[-1]
            scales = {"W": 1.0, "kW": 1e3, "MW": 1e6}
            if unit not in scales:
                raise ConfigError(f"{path}: the power column {header[1]!r} must name its unit as a "
                                  "suffix _W, _kW or _MW")
            scale = scales[unit]
            data = [(float(r[0]), float(r[1])) for r in rows[1:]]
    except (ValueError, IndexError):
        raise ConfigError(f"{path}: every row must hold numbers in the wind-speed and power "
                          "columns") from None
    w, p = np.array(data).T
    return w, p * scale


# --------------------------------------------------------------------------------------------
# The sweep
# --------------------------------------------------------------------------------------------

def default_wind_speeds() -> np.ndarray:
    """1 to 25 m/s in steps of 0.5 m/s (49 speeds)."""
    return np.round(np.arange(1.0, 25.0 + 1e-9, 0.5), 6)


def default_guard_speeds(speeds) -> list[float]:
    """Multiples of 2.5 m/s from 2.5 to 20 m/s among ``speeds``.

    Measured on the AP2 (40 x 4): at 15 m/s a cold solve found 8.81 kW where the warm-started
    chain had reached 7.94 kW at 14.5 m/s; cold solves above 20 m/s need a long wind-speed
    continuation.
    """
    return [float(w) for w in speeds if 2.5 <= w <= 20.0 and abs(w / 2.5 - round(w / 2.5)) < 1e-9]


def fingerprint(configuration: Configuration, wind_speeds, guard_speeds, start) -> str:
    """Hash of every input of a sweep: configuration (system and numerics), speeds, plan, version."""
    text = json.dumps({"configuration": dumps(configuration), "wind_speeds": list(map(float, wind_speeds)),
                       "guard": list(map(float, guard_speeds)), "start": float(start),
                       "version": __version__}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def _write_json_atomically(path: Path, data) -> None:
    """Write JSON through a temporary file, so a reader never sees a half-written one."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    os.replace(tmp, path)


class PointStore:
    """A folder of solved points for one fingerprint: ``DIR/<fingerprint[:16]>/w_XX.XX/``."""

    def __init__(self, directory: str | Path, key: str):
        self.root = Path(directory) / key[:16]
        self.root.mkdir(parents=True, exist_ok=True)
        manifest = self.root / "inputs.json"
        if not manifest.exists():
            manifest.write_text(json.dumps({"fingerprint": key, "awesopt_version": __version__}) + "\n")

    def _dir(self, wind: float) -> Path:
        return self.root / f"w_{wind:06.2f}"

    def load(self, wind: float) -> tuple[PowerCurvePoint, CycleResult | None] | None:
        path = self._dir(wind) / "point.json"
        if not path.exists():
            return None
        point = PowerCurvePoint(**json.loads(path.read_text()))
        cycle = load_cycle(self._dir(wind)) if point.status in ("verified", "unverified") else None
        return point, cycle

    def tried(self, wind: float, attempt: str) -> bool:
        """Whether ``attempt`` (a re-solve that did not improve the point) was made before."""
        path = self._dir(wind) / "attempts.json"
        return path.exists() and attempt in json.loads(path.read_text())

    def record_attempt(self, wind: float, attempt: str) -> None:
        """Remember a re-solve that did not improve the point, so a resume does not repeat it."""
        path = self._dir(wind) / "attempts.json"
        attempts = json.loads(path.read_text()) if path.exists() else []
        _write_json_atomically(path, attempts + [attempt])

    def save(self, point: PowerCurvePoint, cycle: CycleResult | None) -> None:
        """Write a point; ``point.json`` last, atomically, so a half-written point is never read."""
        d = self._dir(point.wind_speed_reference)
        d.mkdir(exist_ok=True)
        if cycle is not None:
            save_cycle(cycle, d)
        _write_json_atomically(d / "point.json", asdict(point))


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
    speeds = default_wind_speeds() if wind_speeds is None else np.asarray(wind_speeds, dtype=float)
    if speeds.ndim != 1 or speeds.size == 0 or np.any(~np.isfinite(speeds)) or np.any(speeds < 0):
        raise ValueError("wind speeds must be a non-empty list of finite numbers >= 0 [m/s]")
    speeds = np.unique(np.round(speeds, 6))
    if workers not in (1, 2):
        raise ValueError(f"workers = {workers!r}: must be 1 or 2")
    parallel = workers == 2 and "fork" in multiprocessing.get_all_start_methods()
    scratch = None
    if parallel and store is None:       # the processes exchange their cycles through a store
        scratch = tempfile.TemporaryDirectory(prefix="awesopt-sweep-")
        store = scratch.name
    if guard_speeds is None:
        guard_speeds = default_guard_speeds(speeds)
    guard = {float(w) for w in guard_speeds}
    first = float(speeds[np.argmin(np.abs(speeds - start))])
    key = fingerprint(configuration, speeds, sorted(guard), first)
    points_store = PointStore(store, key) if store is not None else None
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
        for w in speeds:
            if done[float(w)].verified and float(w) not in cycles:
                cycles[float(w)] = points_store.load(float(w))[1]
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
    if scratch is not None:
        scratch.cleanup()
    return PowerCurve([done[float(w)] for w in speeds], fingerprint=key,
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
