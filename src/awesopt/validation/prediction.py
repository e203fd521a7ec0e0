"""Short-horizon prediction: the model integrated from measured states along the cycle, with the
measured deflections, reel speed and wind, against the measured motion and against a
constant-velocity baseline.

Each window starts from the measured position, velocity, attitude and body rates; along it the
deflections, the tether length (|p| at the start plus the reel speed's integral), the reel
speed and its derivative are the measured ones (prescribed, not integrated), and the wind is the
on-board estimate's mean over the window (the frame turned so that it blows along x, as the
model's does; the model's profile made uniform over the window's few metres of altitude). The
position, velocity, attitude and body rates follow the model's DAE
(:attr:`awesopt.model.dynamics.TetheredAircraft.ode`, lambda eliminated) by the classical
Runge-Kutta method at half the sampling step, all windows at once. Errors: position |p - p_m|
[m], attitude the angle of R^T R_m [deg], airspeed |V - V_m| [m/s] with V = |R^T (v - wind)|
of each; the baseline flies on at the start's velocity, attitude and airspeed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from awesopt.config import Configuration, replace
from awesopt.model.variables import STATES
from awesopt.validation.checks import rotation_angle
from awesopt.validation.flight import Flight, derivative, turn_matrix
from awesopt.validation.metric import Metric

#: The horizons of the table [s].
HORIZONS = (0.5, 1.0, 2.0)

#: A window starts every this many seconds [s].
WINDOW_SPACING = 0.5

#: A prediction whose position error passes this is counted as diverged [m].
DIVERGED = 1000.0


@dataclass(frozen=True)
class Prediction:
    """The errors of the windows over their horizon.

    Attributes
    ----------
    horizon : (k,) time since the window's start [s]
    starts : (w,) the windows' start times [s]
    position, attitude, airspeed : (w, k) the model's errors [m], [deg], [m/s]
    baseline_position, baseline_attitude, baseline_airspeed : (w, k) the constant-velocity
        baseline's
    """

    horizon: np.ndarray
    starts: np.ndarray
    position: np.ndarray
    attitude: np.ndarray
    airspeed: np.ndarray
    baseline_position: np.ndarray
    baseline_attitude: np.ndarray
    baseline_airspeed: np.ndarray

    def diverged(self) -> np.ndarray:
        """The windows whose prediction left :data:`DIVERGED` or became NaN (w,)."""
        error = self.position[:, -1]
        return ~np.isfinite(error) | (error > DIVERGED)


def predict(configuration: Configuration, flight: Flight, horizon: float = max(HORIZONS),
            spacing: float = WINDOW_SPACING) -> Prediction:
    """The model's and the baseline's errors over windows of ``horizon`` [s], one every
    ``spacing`` [s] (the module notes)."""
    from awesopt.model.dynamics import TetheredAircraft

    dt = float(np.median(np.diff(flight.time)))
    steps = int(round(horizon / dt))
    every = max(1, int(round(spacing / dt)))
    starts = np.arange(0, flight.samples - steps, every)
    uniform = replace(configuration, site={"wind_profile": "power", "shear_exponent": 0.0})
    ode = TetheredAircraft(uniform.system).ode.map(len(starts))
    n = len(starts)
    # each window in its own frame, its mean wind along x
    wind_mean = np.stack([flight.wind[:, s:s + steps + 1].mean(axis=1) for s in starts], axis=1)
    azimuth = np.arctan2(wind_mean[1], wind_mean[0])
    turns = np.stack([turn_matrix(a) for a in azimuth])                   # (n, 3, 3)
    w_ref = np.hypot(wind_mean[0], wind_mean[1])

    def turned(vectors, index):               # (3, samples) at sample index -> (3, n) per window
        return np.einsum("nij,jn->in", turns, vectors[:, index])

    reel_accel = derivative(flight.reel_speed)
    paid = np.concatenate([[0.0], np.cumsum(0.5 * (flight.reel_speed[1:] + flight.reel_speed[:-1])
                                            * np.diff(flight.time))])
    length0 = flight.tether_length[starts] - paid[starts]

    def prescribed(k: float) -> np.ndarray:
        """Reel (length, speed, acceleration) and deflections at ``k`` samples into each
        window, interpolated (6, n)."""
        at = starts + k
        interp = (lambda signal: np.interp(at, np.arange(flight.samples), signal))
        return np.vstack([length0 + interp(paid), interp(flight.reel_speed), interp(reel_accel),
                          *(interp(flight.deflections[i]) for i in range(3))])

    def start_states() -> np.ndarray:
        x = np.zeros((len(STATES), n))
        x[STATES.block("position")] = turned(flight.position, starts)
        x[STATES.block("velocity")] = turned(flight.velocity, starts)
        R = np.einsum("nij,jkn->ikn", turns, flight.attitude[:, :, starts])
        x[STATES.block("attitude")] = R.reshape(9, n)                  # row by row
        x[STATES.block("body_rates")] = flight.body_rates[:, starts]
        return x

    core = np.r_[STATES.block("position"), STATES.block("velocity"),
                 STATES.block("attitude"), STATES.block("body_rates")]
    free = np.zeros(len(STATES), dtype=bool)
    free[core] = True
    zero_u = np.zeros((4, n))

    def rate(x, k):
        x = x.copy()
        x[~free] = prescribed(k)
        return np.asarray(ode(x, zero_u, w_ref[None, :]))

    x = start_states()
    x[~free] = prescribed(0)
    half = 0.5                                  # samples per Runge-Kutta step
    path = [x.copy()]
    for step in range(2 * steps):
        k = step * half
        k1 = rate(x, k)
        k2 = rate(x + 0.5 * half * dt * k1, k + 0.5 * half)
        k3 = rate(x + 0.5 * half * dt * k2, k + 0.5 * half)
        k4 = rate(x + half * dt * k3, k + half)
        x = x + half * dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        x[~free] = prescribed(k + half)
        if step % 2 == 1:
            path.append(x.copy())
    path = np.stack(path, axis=2)                                        # (states, n, k)
    return _errors(flight, path, starts, steps, turns, dt)


def _errors(flight: Flight, path, starts, steps, turns, dt) -> Prediction:
    n = len(starts)
    offsets = np.arange(steps + 1)
    index = starts[:, None] + offsets[None, :]                           # (n, k)

    def measured(vectors):                      # (3, samples) -> (3, n, k) in each window's frame
        return np.einsum("nij,jnk->ink", turns, vectors[:, index])

    p_m, v_m, w_m = measured(flight.position), measured(flight.velocity), measured(flight.wind)
    R_m = np.einsum("nij,jlnk->ilnk", turns, flight.attitude[:, :, index])
    p = path[STATES.block("position")]
    v = path[STATES.block("velocity")]
    R = path[STATES.block("attitude")].reshape(3, 3, n, steps + 1)

    def airspeed(R, v):
        return np.linalg.norm(np.einsum("jink,jnk->ink", R, v - w_m), axis=0)

    def angle(a, b):
        return np.degrees(rotation_angle(a.reshape(3, 3, -1), b.reshape(3, 3, -1))).reshape(n, -1)

    with np.errstate(invalid="ignore", over="ignore"):
        va_m = airspeed(R_m, v_m)
        model = (np.linalg.norm(p - p_m, axis=0), angle(R, R_m), np.abs(airspeed(R, v) - va_m))
    tau = offsets * dt
    p_b = p_m[:, :, :1] + v_m[:, :, :1] * tau[None, None, :]
    R_b = np.broadcast_to(R_m[:, :, :, :1], R_m.shape)
    base = (np.linalg.norm(p_b - p_m, axis=0), angle(np.ascontiguousarray(R_b), R_m),
            np.abs(va_m[:, :1] - va_m))
    return Prediction(tau, flight.time[starts], *model, *base)


def prediction_metrics(prediction: Prediction, horizons=HORIZONS) -> list[Metric]:
    """Per horizon and quantity: the model's median and RMS error over the windows (the
    diverged left out and counted) and the baseline's median."""
    rows = []
    ok = ~prediction.diverged()
    rows.append(Metric("prediction", "windows predicted", float(ok.size), "-",
                       note=f"one every {WINDOW_SPACING} s; {int((~ok).sum())} diverged "
                            f"(position error over {DIVERGED:.0f} m or NaN), left out below"))
    units = {"position": "m", "attitude": "deg", "airspeed": "m/s"}
    for h in horizons:
        k = int(np.argmin(np.abs(prediction.horizon - h)))
        for name, unit in units.items():
            model = getattr(prediction, name)[ok, k]
            base = getattr(prediction, f"baseline_{name}")[ok, k]
            rows += [Metric("prediction", f"{name} error at {h:g} s: model, median",
                            float(np.median(model)), unit,
                            note=f"RMS {float(np.sqrt(np.mean(model**2))):.3g} {unit}"),
                     Metric("prediction", f"{name} error at {h:g} s: constant-velocity baseline, "
                            "median", float(np.median(base)), unit,
                            note=f"model over baseline "
                                 f"{float(np.median(model) / max(np.median(base), 1e-12)):.2f}")]
    return rows
