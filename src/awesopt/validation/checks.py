"""The checks that show a flight was read right (:mod:`awesopt.validation.flight`'s notes), each
on the data itself: the tether against the reel, v against dp/dt, R a rotation in awesopt's
convention (against ``velocityBody``, the body rates and the Euler angles), the air data against
v, R and the wind estimate, and the file's own power identities."""

from __future__ import annotations

import numpy as np

from awesopt.validation.flight import Flight, derivative
from awesopt.validation.metric import Metric, check

# ----------------------------------------------------------------------------------------------

def euler_rotation(roll, pitch, yaw) -> np.ndarray:
    """The rotation (3, 3, n) with the body axes as columns of the 3-2-1 (yaw, pitch, roll)
    Euler angles [rad]: R = R_z(yaw) R_y(pitch) R_x(roll)."""
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def rotation_angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The angle of the rotation a^T b (n,) [rad] between two attitudes (3, 3, n)."""
    trace = np.einsum("jik,jik->k", a, b)
    return np.arccos(np.clip(0.5 * (trace - 1.0), -1.0, 1.0))


def _rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def data_checks(flight: Flight) -> list[Metric]:
    """Every check of the reading (the module notes), on the data itself; the bounds are the
    sensors' noise with a margin (stated in each note)."""
    f = flight
    d = f.delay
    length = f.tether_length
    paid = np.concatenate([[0.0], np.cumsum(0.5 * (f.reel_speed[1:] + f.reel_speed[:-1])
                                            * np.diff(f.time))])
    offset = float(np.mean(length - paid))
    dp = derivative(f.position)
    orth = np.einsum("jik,jlk->ilk", f.attitude, f.attitude) - np.eye(3)[:, :, None]
    det = np.linalg.det(np.moveaxis(f.attitude, 2, 0))
    body = np.einsum("jik,jk->ik", f.attitude, f.velocity)
    va = f.air_velocity_body
    airspeed = np.linalg.norm(va, axis=0)
    reverse = np.linalg.norm(np.einsum("jik,jk->ik", f.attitude, f.velocity + f.wind), axis=0)
    alpha = np.arctan2(va[2], va[0])
    beta = np.arcsin(va[1] / airspeed)
    euler = euler_rotation(*f.euler)
    spin = np.einsum("jik,jlk->ilk", f.attitude, derivative(f.attitude))     # R^T dR/dt
    rates = np.array([spin[2, 1], spin[0, 2], spin[1, 0]])
    deg = 180.0 / np.pi
    return [
        Metric("data", "winch delay behind the navigation", d.seconds, "s",
               note=f"found from d|p|/dt against the reel speed: RMS {d.rms_before:.2f} -> "
                    f"{d.rms_after:.2f} m/s, correlation {d.correlation_before:.3f} -> "
                    f"{d.correlation_after:.3f}; removed before every comparison"),
        check("data", "d|p|/dt against the reel speed, delay removed (RMS)", d.rms_after, "m/s",
              2.0, f"the tether's sag and the winch's filtering; {d.rms_before:.1f} m/s with the "
              "clocks as recorded"),
        check("data", "|p| against the paid-out tether (RMS)",
              _rms(length - paid - offset), "m", 10.0,
              f"|p| minus the reel speed's integral, less its mean {offset:.1f} m (the tether "
              "length at the start)"),
        *[check("data", f"v_{a} against dp/dt (RMS)", _rms(f.velocity[i] - dp[i]), "m/s", 1.0,
                "dp/dt by Savitzky-Golay; the GNSS position's noise of 0.05 to 0.07 m")
          for i, a in enumerate("NED")],
        check("data", "R orthonormal: max |R^T R - I|", float(np.abs(orth).max()), "-", 1e-6),
        check("data", "R a rotation: min det R", float(det.min()), "-", 0.999999, below=False),
        check("data", "velocityBody = R^T v: max difference", float(np.abs(body
              - f.velocity_body).max()), "m/s", 1e-6,
              "R's columns are the body axes in earth coordinates, as in awesopt"),
        *[check("data", f"body rate {a} against R^T dR/dt (RMS)", _rms(rates[i]
                - f.body_rates[i]), "rad/s", 0.1, "w in body axes, as in awesopt "
                f"(correlation {float(np.corrcoef(rates[i], f.body_rates[i])[0, 1]):.3f})")
          for i, a in enumerate("pqr")],
        check("data", "R against the 3-2-1 Euler angles rollPitchYaw: max angle",
              float(rotation_angle(f.attitude, euler).max()) * deg, "deg", 0.1),
        check("data", "airspeed |R^T (v - wind)| against the measured (RMS)",
              _rms(airspeed - f.airspeed), "m/s", 1.5,
              f"bias {float(np.mean(airspeed - f.airspeed)):+.2f} m/s; with the wind's sign "
              f"reversed the RMS is {_rms(reverse - f.airspeed):.1f} m/s (wind: where the air "
              "goes)"),
        check("data", "angle of attack from v, R, wind against the measured (RMS)",
              _rms(alpha - f.alpha) * deg, "deg", 4.0,
              f"bias {float(np.mean(alpha - f.alpha)) * deg:+.2f} deg, correlation "
              f"{float(np.corrcoef(alpha, f.alpha)[0, 1]):.3f}"),
        check("data", "side slip from v, R, wind against the measured (RMS)",
              _rms(beta - f.beta) * deg, "deg", 4.0,
              f"bias {float(np.mean(beta - f.beta)) * deg:+.2f} deg, correlation "
              f"{float(np.corrcoef(beta, f.beta)[0, 1]):.3f}"),
        *f.file_checks,
    ]
