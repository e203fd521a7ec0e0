"""A measured pumping cycle read into awesopt's frames and units, with the checks that show the
reading is right, on the data itself.

The file is the MAT layout of the AP2's validation cycle (Ampyx Power / TU Delft,
``validationDataFC114_1_v2_pc.mat``, flight FC114 of 3 October 2017, used by Malz et al.,
Renewable Energy 140, 2019): a struct ``validationData`` with the groups ``controls``
(``times``, ``aileron``, ``elevator``, ``rudder``, ``wind``) and ``response`` (``p``, ``v``,
``R``, ``w``, ``tetherTension``, ``tetherSpeed``, ``airspeed``, ``angleOfAttack``,
``sideSlip``, ``rollPitchYaw``, ``averagePower``). What the reading assumes, and the check of
each assumption (:func:`awesopt.validation.checks.data_checks`):

- p, v in a north-east-down frame at the ground station [m, m/s]: |p| follows the tether
  length paid out by the winch (its derivative against the reel speed), v = dp/dt;
- R with the body axes (x forward, y right wing, z down) as its columns in earth coordinates,
  awesopt's convention (v_b = R^T v): R orthonormal, ``velocityBody`` = R^T v, R the 3-2-1
  Euler rotation of ``rollPitchYaw``;
- ``wind`` the air's velocity (where the wind blows to) [m/s]: the airspeed, angle of attack and
  side slip computed from v, R and it against the measured ones;
- ``tetherTension`` [N] and ``tetherSpeed`` [m/s, positive paying out], from the winch: their
  product's mean against the file's own ``averagePower`` [W] (the running mean work over the
  cycle's duration; ``mechanicalWork`` is, despite its name, the instantaneous product).

The winch's signals are not on the navigation's clock: the delay is found from the data
(:func:`winch_delay`: d|p|/dt against the reel speed) and removed before any comparison, which
shortens the record by the delay.
"""

from __future__ import annotations

import io
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from awesopt.errors import DataError
from awesopt.validation.metric import Metric, check

#: Sampling of the validation data [Hz] (every 0.02 s); another rate is refused.
SAMPLING_RATE = 50.0

#: Fewest samples of a cycle [-]: the derivatives' window and a winch delay of seconds need them.
MIN_SAMPLES = 500

#: Longest winch delay searched [s].
MAX_DELAY = 10.0

#: The window of the Savitzky-Golay derivatives [s] (21 samples at 50 Hz, cubic): the
#: acceleration's noise (v's 0.08 m/s per sample) stays below 0.3 m/s^2 there, and the fastest
#: motion (the roll mode, about 0.06 s; the loops, about 8 s) is followed within a sample.
DERIVATIVE_WINDOW = 0.42

#: The groups and fields read, with their shapes per sample (() a scalar a sample).
FIELDS = {
    "controls": {"times": (), "aileron": (), "elevator": (), "rudder": (), "wind": (3,)},
    "response": {"p": (3,), "v": (3,), "R": (3, 3), "w": (3,), "tetherTension": (),
                 "tetherSpeed": (), "airspeed": (), "angleOfAttack": (), "sideSlip": (),
                 "rollPitchYaw": (3,), "velocityBody": (3,), "averagePower": (),
                 "mechanicalWork": ()},
}


@dataclass(frozen=True)
class Flight:
    """A measured cycle on one clock, in awesopt's frames and SI units (arrays over the samples,
    vectors as (3, n), R as (3, 3, n)).

    Attributes
    ----------
    time : (n,) [s], from 0
    position, velocity : (3, n) [m], [m/s], north-east-down at the ground station
    attitude : (3, 3, n), body axes as columns in earth coordinates
    body_rates : (3, n) [rad/s]
    deflections : (3, n) aileron, elevator, rudder [rad]
    wind : (3, n) the on-board estimate of the air's velocity [m/s]
    tension, reel_speed : (n,) [N], [m/s], the winch's, delayed by :attr:`winch_delay` to the
        navigation's clock
    airspeed, alpha, beta : (n,) measured [m/s], [rad], [rad]
    euler : (3, n) roll, pitch, yaw [rad]
    velocity_body : (3, n) the file's body-axis ground velocity [m/s]
    average_power : float, the file's own mean mechanical power over the cycle [W]
    delay : Delay, the winch's delay removed
    duration : float, the file's cycle [s]
    file_checks : tuple of Metric, the checks made on the file's own clocks (the power
        identity, ``mechanicalWork``)
    source : str, the file read
    """

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    attitude: np.ndarray
    body_rates: np.ndarray
    deflections: np.ndarray
    wind: np.ndarray
    tension: np.ndarray
    reel_speed: np.ndarray
    airspeed: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray
    euler: np.ndarray
    velocity_body: np.ndarray
    average_power: float
    delay: "Delay"
    duration: float
    file_checks: tuple
    source: str

    @property
    def samples(self) -> int:
        return int(self.time.size)

    @property
    def tether_length(self) -> np.ndarray:
        """|p| [m] (the model's tether: straight, from the ground station)."""
        return np.linalg.norm(self.position, axis=0)

    @property
    def altitude(self) -> np.ndarray:
        return -self.position[2]

    @staticmethod
    def derivative(signal: np.ndarray) -> np.ndarray:
        """d signal / dt along the last axis [unit/s] (:func:`derivative`)."""
        return derivative(signal)

    @property
    def acceleration(self) -> np.ndarray:
        """dv/dt (3, n) [m/s^2]."""
        return self.derivative(self.velocity)

    @property
    def air_velocity_body(self) -> np.ndarray:
        """R^T (v - wind) (3, n) [m/s]."""
        return np.einsum("jik,jk->ik", self.attitude, self.velocity - self.wind)

    def rotated(self, angle: float) -> "Flight":
        """The flight in a frame turned by ``angle`` [rad] about the vertical (down) axis: a
        horizontal vector at azimuth ``angle`` (from north, towards east) comes to north."""
        turn = turn_matrix(angle)
        return replace(self, position=turn @ self.position, velocity=turn @ self.velocity,
                       wind=turn @ self.wind,
                       attitude=np.einsum("ij,jkn->ikn", turn, self.attitude))

    @property
    def wind_azimuth(self) -> float:
        """The azimuth the mean wind blows to [rad], from north towards east."""
        mean = self.wind.mean(axis=1)
        return float(np.arctan2(mean[1], mean[0]))


def turn_matrix(angle: float) -> np.ndarray:
    """The rotation about the vertical (down) axis that brings a horizontal vector at azimuth
    ``angle`` [rad] (from north, towards east) to north."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def _odd(samples: float) -> int:
    n = int(round(samples))
    return n if n % 2 else n + 1


def derivative(signal: np.ndarray) -> np.ndarray:
    """d signal / dt along the last axis of a signal sampled at :data:`SAMPLING_RATE`
    [unit/s]: Savitzky-Golay, cubic, over :data:`DERIVATIVE_WINDOW`."""
    from scipy.signal import savgol_filter

    return savgol_filter(signal, _odd(DERIVATIVE_WINDOW * SAMPLING_RATE), 3, deriv=1,
                         delta=1.0 / SAMPLING_RATE, axis=-1)


# ----------------------------------------------------------------------------------------------
# Reading
# ----------------------------------------------------------------------------------------------

def _groups(path: Path) -> tuple[object, object]:
    """The ``controls`` and ``response`` structs of the file, or one line naming what is
    missing."""
    from scipy.io import loadmat

    from awesopt.files import NotARegularFile, read_regular

    try:
        data = read_regular(path, "flight data")
    except NotARegularFile as exc:
        raise DataError(f"{path}: {exc.strerror}, expected a MAT file of a measured flight") \
            from None
    except OSError as exc:
        raise DataError(f"{path}: cannot read the flight data ({exc.strerror})") from None
    try:
        mat = loadmat(io.BytesIO(data), squeeze_me=True, struct_as_record=False)
    except Exception as exc:           # scipy raises ValueError, TypeError, zlib errors, ...
        raise DataError(f"{path}: not a MATLAB MAT file ({type(exc).__name__}: {exc})") from None
    if "validationData" not in mat:
        found = ", ".join(k for k in mat if not k.startswith("__")) or "none"
        raise DataError(f"{path}: no 'validationData' struct (variables: {found}); expected the "
                        "AP2 validation layout with the groups 'controls' and 'response'")
    root = mat["validationData"]
    out = []
    for group in FIELDS:
        if not hasattr(root, group):
            raise DataError(f"{path}: validationData has no group '{group}' (expected "
                            f"{', '.join(FIELDS)})")
        out.append(getattr(root, group))
    return out[0], out[1]


def _field(path: Path, group: str, struct, name: str, shape: tuple, n: int | None) -> np.ndarray:
    """One field as float, with ``shape`` per sample and the samples last, finite."""
    if not hasattr(struct, name):
        raise DataError(f"{path}: {group} has no field '{name}'")
    try:
        value = np.asarray(getattr(struct, name), dtype=float)
    except (TypeError, ValueError):
        raise DataError(f"{path}: {group}.{name} is not numeric") from None
    if n is None:
        n = value.shape[-1] if value.ndim else 0
    if value.shape != (*shape, n):
        raise DataError(f"{path}: {group}.{name} has shape {value.shape}, expected "
                        f"{(*shape, n)} ({n} samples)")
    bad = ~np.isfinite(value)
    if bad.any():
        first = int(np.argwhere(bad.reshape(-1, n).any(axis=0))[0, 0])
        raise DataError(f"{path}: {group}.{name} has {int(bad.sum())} NaN or infinite values "
                        f"(the first at sample {first}); a cycle must be complete")
    return value


def read_raw(path) -> dict[str, np.ndarray]:
    """Every field of :data:`FIELDS` from the file, checked (present, numeric, finite, one length,
    at least :data:`MIN_SAMPLES` samples at :data:`SAMPLING_RATE`), by name."""
    path = Path(path)
    controls, response = _groups(path)
    times = _field(path, "controls", controls, "times", (), None)
    n = times.size
    if n < MIN_SAMPLES:
        raise DataError(f"{path}: a cycle of {n} samples; at least {MIN_SAMPLES} "
                        f"({MIN_SAMPLES / SAMPLING_RATE:.0f} s at {SAMPLING_RATE:.0f} Hz) are needed")
    steps = np.diff(times)
    rate = 1.0 / float(np.median(steps))
    if not abs(rate - SAMPLING_RATE) <= 0.01 * SAMPLING_RATE or steps.min() <= 0:
        raise DataError(f"{path}: controls.times is sampled at {rate:.4g} Hz (steps "
                        f"{steps.min():.4g} to {steps.max():.4g} s); expected {SAMPLING_RATE:.0f} "
                        "Hz, increasing")
    raw = {"times": times}
    for group, struct in (("controls", controls), ("response", response)):
        for name, shape in FIELDS[group].items():
            if name != "times":
                raw[name] = _field(path, group, struct, name, shape, n)
    return raw


# ----------------------------------------------------------------------------------------------
# The winch's clock
# ----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Delay:
    """The winch's delay behind the navigation, found from the data.

    Attributes
    ----------
    seconds : float
        The delay [s]: the reel speed recorded at t + delay is the motion's at t.
    rms_before, rms_after : float
        RMS of d|p|/dt minus the reel speed without and with the delay removed [m/s].
    correlation_before, correlation_after : float
        Their correlation [-].
    """

    seconds: float
    rms_before: float
    rms_after: float
    correlation_before: float
    correlation_after: float


def winch_delay(time, radial_speed, reel_speed, max_delay: float = MAX_DELAY) -> Delay:
    """The delay of the reel speed behind d|p|/dt [s] that minimises their RMS difference, to a
    sample, then refined between samples by the parabola through the three best.

    Parameters
    ----------
    time : (n,) [s], evenly sampled
    radial_speed : (n,) d|p|/dt [m/s], the navigation's
    reel_speed : (n,) [m/s], the winch's
    max_delay : float
        Delays searched, -max_delay to +max_delay [s].
    """
    dt = float(np.median(np.diff(time)))
    n = len(time)
    lags = np.arange(-int(max_delay / dt), int(max_delay / dt) + 1)
    lags = lags[np.abs(lags) < n // 2]

    def rms(lag):
        a, b = overlap(radial_speed, reel_speed, lag)
        return float(np.sqrt(np.mean((a - b) ** 2)))

    costs = np.array([rms(k) for k in lags])
    i = int(np.argmin(costs))
    shift = float(lags[i])
    if 0 < i < len(lags) - 1:
        c0, c1, c2 = costs[i - 1], costs[i], costs[i + 1]
        curvature = c0 - 2 * c1 + c2
        if curvature > 0:
            shift += 0.5 * (c0 - c2) / curvature
    seconds = shift * dt
    shifted = _delayed(time, reel_speed, seconds)
    keep = np.isfinite(shifted)
    return Delay(seconds, rms(0), float(np.sqrt(np.mean((radial_speed - shifted)[keep] ** 2))),
                 float(np.corrcoef(radial_speed, reel_speed)[0, 1]),
                 float(np.corrcoef(radial_speed[keep], shifted[keep])[0, 1]))


def overlap(a, b, lag: int):
    """a[i] against b[i + lag] where both exist."""
    if lag >= 0:
        return a[:len(a) - lag], b[lag:]
    return a[-lag:], b[:len(b) + lag]


def _delayed(time, signal, delay: float) -> np.ndarray:
    """signal(t + delay) at each t (NaN outside the record)."""
    return np.interp(time + delay, time, signal, left=np.nan, right=np.nan)


# ----------------------------------------------------------------------------------------------
# The flight
# ----------------------------------------------------------------------------------------------

def read_flight(path) -> Flight:
    """The measured cycle of ``path`` on the navigation's clock (:func:`winch_delay` removed,
    the record cut to where both clocks have data).

    Raises
    ------
    DataError
        One line naming the file, the field and what was expected.
    """
    raw = read_raw(path)
    time = raw["times"] - raw["times"][0]
    p = raw["p"]
    radial = derivative(np.linalg.norm(p, axis=0))
    delay = winch_delay(time, radial, raw["tetherSpeed"])
    tension = _delayed(time, raw["tetherTension"], delay.seconds)
    reel = _delayed(time, raw["tetherSpeed"], delay.seconds)
    keep = np.isfinite(tension) & np.isfinite(reel)
    if keep.sum() < MIN_SAMPLES:
        raise DataError(f"{path}: the winch's delay of {delay.seconds:.2f} s leaves "
                        f"{int(keep.sum())} samples on one clock; at least {MIN_SAMPLES} needed")
    cut = (lambda a: a[..., keep])
    return Flight(
        time=cut(time), position=cut(p), velocity=cut(raw["v"]), attitude=cut(raw["R"]),
        body_rates=cut(raw["w"]),
        deflections=cut(np.vstack([raw["aileron"], raw["elevator"], raw["rudder"]])),
        wind=cut(raw["wind"]), tension=tension[keep], reel_speed=reel[keep],
        airspeed=cut(raw["airspeed"]), alpha=cut(raw["angleOfAttack"]),
        beta=cut(raw["sideSlip"]), euler=cut(raw["rollPitchYaw"]),
        velocity_body=cut(raw["velocityBody"]), average_power=float(raw["averagePower"][-1]),
        delay=delay, duration=float(time[-1] - time[0]), file_checks=_file_checks(raw, time),
        source=str(path))


def _file_checks(raw: dict, time: np.ndarray) -> tuple[Metric, ...]:
    """The checks on the winch's own clock: the mean of tension x tether speed against the file's
    ``averagePower``, and ``mechanicalWork`` against that product."""
    product = raw["tetherTension"] * raw["tetherSpeed"]
    mean = float(np.trapezoid(product, time) / (time[-1] - time[0]))
    stated = float(raw["averagePower"][-1])
    running = np.concatenate([[0.0], np.cumsum(0.5 * (product[1:] + product[:-1])
                                               * np.diff(time))]) / (time[-1] - time[0])
    return (
        Metric("data", "mean tension x tether speed", mean, "W",
               note="over the file's cycle, on the winch's clock (trapezoids)"),
        check("data", "power identity: mean tension x tether speed against averagePower",
              abs(mean - stated) / abs(stated), "-", 0.005,
              f"averagePower at the cycle's end {stated:.1f} W"),
        check("data", "averagePower against the running work over the cycle's duration",
              float(np.max(np.abs(running - raw["averagePower"]))) / abs(stated), "-", 0.005,
              "largest difference over the cycle, relative to the mean power"),
        check("data", "mechanicalWork against tension x tether speed, sample by sample",
              float(np.max(np.abs(raw["mechanicalWork"] - product))), "W", 1e-6,
              "the field named mechanicalWork holds the instantaneous power"),
    )
