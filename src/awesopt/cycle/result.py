"""A solved cycle as data: its result (trajectories, summary, checks, grid), what it amounts to
(:class:`CycleSummary`), its flight angles, a digest of its trajectory, and the same cycle on
another collocation grid (:func:`resample`)."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np

from awesopt.cycle.summary import CycleSummary, Grid
from awesopt.cycle.verification import Checks
from awesopt.model.units import column_name
from awesopt.model.variables import ALGEBRAIC, CONTROLS, STATES
from awesopt.ocp.collocation import RadauCollocation


@dataclass(frozen=True)
class StepReport:
    """What one homotopy step did."""

    name: str
    status: str
    iterations: int
    seconds: float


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
    summary : CycleSummary
        What the cycle amounts to (SI units).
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
    summary: CycleSummary
    checks: Checks | None
    grid: Grid | None = None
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
        return self.summary.average_power_electrical

    @property
    def period(self) -> float:
        """Period [s]."""
        return self.summary.period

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


def cycle_digest(result: CycleResult) -> str:
    """A short digest of a cycle's trajectory (states, controls, lambda, time grid): equal for a
    cycle and its copy loaded from disk, different for any other solve."""
    digest = hashlib.sha256()
    for group, names in ((result.states, STATES), (result.controls, CONTROLS),
                         (result.algebraic, ALGEBRAIC)):
        for name in names:
            digest.update(name.encode() + np.ascontiguousarray(group[name], dtype=float).tobytes())
    digest.update(np.ascontiguousarray(result.time, dtype=float).tobytes())
    return digest.hexdigest()[:16]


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
    own = result.grid
    if own == Grid(intervals, degree) or (own is None and np.size(result.time) == tau.size):
        return result.states, result.controls, np.asarray(result.algebraic["lambda"])
    if own is None:
        raise ValueError(f"the result has {np.size(result.time)} time points and no grid "
                         f"to resample from; this grid has {tau.size}")
    old_intervals, old_degree = own.intervals, own.degree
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
