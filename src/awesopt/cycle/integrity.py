"""A cycle read from disk held against itself: its record (status, summary) must be what its
trajectory says, so that an edited or corrupt file is told from a solved one before any of its
numbers is used.

The summary of a solved cycle is computed from its trajectory on the collocation grid
(:meth:`awesopt.cycle.solver.CycleSolver` with the Radau quadrature of
:class:`awesopt.ocp.collocation.RadauCollocation`); here it is computed again, from the file's
trajectory alone, and compared. Costs milliseconds a cycle: no model is built.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from awesopt.cycle.result import CycleResult
from awesopt.cycle.serialization import CYCLE_JSON, TRAJECTORY_CSV, load_cycle
from awesopt.errors import DataError
from awesopt.files import NotARegularFile
from awesopt.ocp.collocation import RadauCollocation

#: How far a recomputed quantity may differ from the record's [-, relative]: both are sums of
#: the same floats in another order (1e-12), far below any edit that matters.
TOLERANCE = 1e-9
#: The most bytes of cycles one folder may make a :class:`CycleReader` parse (each file is
#: bounded by :data:`awesopt.files.SIZE_LIMITS` too): a curve of 60 points on 40 x 4 is 12 MB.
CYCLES_LIMIT = 128 << 20


def _close(a: float, b: float, scale: float) -> bool:
    return abs(a - b) <= TOLERANCE * max(abs(a), abs(b), scale)


def disagreement(result: CycleResult) -> str | None:
    """Why the cycle's record disagrees with its trajectory, or None where it agrees.

    Checks that the trajectory lies on the record's grid (``N d + 1`` times, at the collocation
    times of its period, every value finite), that its period, average electrical and mechanical
    power, energy per cycle, maximum tension, tether-length and altitude ranges are those of the
    summary, and that its status is that of its checks (verified only with every check passed).
    """
    if result.status == "failed":                  # no numbers of it are used
        return _status_disagreement(result)
    grid = result.grid
    if grid is None:
        return "no collocation grid in its record"
    try:
        collocation = RadauCollocation(int(grid.degree), int(grid.intervals))
    except (TypeError, ValueError) as exc:
        return f"its grid is not a collocation grid ({exc})"
    time = np.asarray(result.time, dtype=float)
    count = grid.intervals * grid.degree + 1
    if time.shape != (count,):
        return f"{time.size} trajectory rows, where its grid of {grid.intervals} x {grid.degree} has {count}"
    series = {**result.states, **result.algebraic, **result.controls, **result.outputs}
    bad = [name for name, values in series.items()
           if np.shape(values) != (count,) or not np.all(np.isfinite(values))]
    if bad or not np.all(np.isfinite(time)):
        return f"trajectory column {(bad or ['time'])[0]} is not {count} finite numbers"
    summary = result.summary
    period = time[-1]
    tau = np.concatenate([[0.0], collocation.collocation_times.reshape(-1)])
    if not (period > 0 and np.allclose(time, period * tau, rtol=1e-9, atol=1e-9 * period)):
        return "its time column is not the collocation times of its period"
    weights = np.concatenate([[0.0], collocation.weights.reshape(-1)])
    p_e, p_m = np.asarray(result.outputs["power_electrical"]), np.asarray(result.outputs["power_mechanical"])
    scale = float(np.max(np.abs(p_e))) or 1.0
    recomputed = {
        "period": (float(period), summary.period, period),
        "average_power_electrical": (float(weights @ p_e), summary.average_power_electrical, scale),
        "average_power_mechanical": (float(weights @ p_m), summary.average_power_mechanical, scale),
        "energy_per_cycle": (float(weights @ p_e) * period, summary.energy_per_cycle, scale * period),
        "tension_max": (float(np.max(result.outputs["tension"])), summary.tension_max, 1.0),
        "tether_length_min": (float(np.min(result.states["tether_length"])),
                              summary.tether_length_min, 1.0),
        "tether_length_max": (float(np.max(result.states["tether_length"])),
                              summary.tether_length_max, 1.0),
        "altitude_min": (float(np.min(result.outputs["altitude"])), summary.altitude_min, 1.0),
        "altitude_max": (float(np.max(result.outputs["altitude"])), summary.altitude_max, 1.0),
    }
    for name, (from_trajectory, recorded, size) in recomputed.items():
        if not (math.isfinite(recorded) and _close(from_trajectory, recorded, size)):
            return f"its {name} is {recorded!r}, its trajectory's {from_trajectory!r}"
    return _status_disagreement(result)


def _status_disagreement(result: CycleResult) -> str | None:
    """Why the status disagrees with the checks, or None."""
    checks = result.checks
    if result.status == "verified" and (checks is None or not checks.passed):
        return "verified, but its checks did not all pass"
    if result.status == "unverified" and (checks is None or checks.passed):
        return "unverified, but its checks " + ("are missing" if checks is None else "passed")
    if result.status not in ("verified", "unverified", "failed"):
        return f"status {result.status!r} is not a cycle's"
    return None


class CycleReader:
    """Reads the cycles of a results folder (``cycles/w_10.00/``), each checked against its own
    trajectory (:func:`disagreement`), all of them within ``limit`` bytes [B] together, so that
    hard links or copies of one large file cannot make a folder exhaust memory.

    Every failure is a :class:`~awesopt.errors.DataError` of one line naming the file."""

    def __init__(self, limit: int):
        self.limit = limit
        self.read = 0

    def __call__(self, where: Path) -> CycleResult:
        try:
            self.read += sum((where / name).lstat().st_size for name in (CYCLE_JSON, TRAJECTORY_CSV))
        except OSError as exc:
            raise DataError(f"{where}: cannot read the cycle ({exc.strerror})") from None
        if self.read > self.limit:
            raise DataError(f"{where.parent}: more than {self.limit / 2**20:.3g} MiB of cycles, "
                            "more than a curve of awesopt holds")
        try:
            cycle = load_cycle(where)
        except NotARegularFile as exc:
            raise DataError(f"{exc.filename}: {exc.strerror}") from None
        except OSError as exc:
            raise DataError(f"{where}: cannot read the cycle ({exc.strerror})") from None
        except (ValueError, KeyError, TypeError, IndexError, AttributeError) as exc:
            raise DataError(f"{where}: not a cycle awesopt wrote ({type(exc).__name__}: "
                            f"{str(exc)[:120]})") from None
        why = disagreement(cycle)
        if why is not None:
            raise DataError(f"{where}: the cycle's record disagrees with its trajectory ({why})")
        return cycle
