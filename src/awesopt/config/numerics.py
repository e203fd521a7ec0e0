"""The numerics of the optimal-control problem: transcription grid, initial guess, homotopy and
IPOPT options, validated like the system."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Literal

from awesopt.config.schema import Validated
from awesopt.config.schema import quantity as _q
from awesopt.errors import ConfigError


@dataclass(frozen=True)
class Numerics(Validated):
    """Transcription, initial guess, homotopy and solver options of the optimal-control problem."""

    intervals: int = _q("-", "number of collocation intervals N", ge=4, le=2000, default=40)
    degree: int = _q("-", "degree of the Radau collocation polynomial", ge=1, le=9, default=4)
    guess_shape: Literal["lemniscate", "circle"] = field(default="lemniscate", metadata={"unit": "-"})
    guess_tether_length: float = _q("m", "tether length of the initial guess", gt=0, default=420.0)
    guess_elevation: float = _q("rad", "mean elevation angle of the initial guess", gt=0,
                                lt=math.pi / 2, default=0.45)
    guess_azimuth: float = _q("rad", "azimuth of the centre of the guess pattern (0: downwind; "
                              "the model is mirror-symmetric, so the sign does not matter)",
                              gt=-math.pi / 2, lt=math.pi / 2, default=0.0)
    guess_azimuth_amplitude: float = _q("rad", "half-width of the guess pattern in azimuth", gt=0,
                                        default=0.45)
    guess_elevation_amplitude: float = _q("rad", "half-height of the guess pattern", gt=0,
                                          default=0.12)
    guess_stroke: float = _q("m", "reel-out length of the guess: its tether length rises by this "
                             "much over the first half of the period and falls back over the "
                             "second (0: constant)", ge=0, default=0.0)
    guess_airspeed: float = _q("m/s", "airspeed aimed at by the guess (its ground speed follows the "
                               "wind)", gt=0, default=27.0)
    orthonormality_gain: float = _q("1/s", "kappa of the attitude stabilisation dR/dt = R Omega + "
                                    "kappa/2 R (I - R^T R)", ge=0, default=1.0)
    control_weight: float = _q("-", "weight of ||u||^2 in eq. 23a, scaled by the control ranges",
                               ge=0, default=1e-2)
    sideslip_weight: float = _q("-", "weight of beta^2 in eq. 23a, relative to the power scale",
                                ge=0, default=1.0)
    power_scale: float = _q("W", "power normalising the objective", gt=0, default=1e4)
    max_iterations: int = _q("-", "IPOPT iteration limit per homotopy step: it bounds the cost of a "
                             "hard point and, unlike a time limit, does not depend on how busy "
                             "the machine is", ge=1, default=400)
    max_step_seconds: float = _q("s", "wall-time limit of one homotopy step (IPOPT max_wall_time), a "
                                 "safety net behind max_iterations only: set far above what "
                                 "max_iterations costs (about 60 s on the default grid), so that "
                                 "iterations, not the machine's load, decide every result", gt=0,
                                 default=900.0)
    tolerance: float = _q("-", "IPOPT convergence tolerance", gt=0, lt=1, default=1e-7)
    linear_solver: Literal["mumps", "spral", "ma27", "ma57", "ma86", "ma97"] = field(
        default="mumps", metadata={"unit": "-"})
    phase_condition: Literal["none", "reel_start", "integral"] = field(
        default="none", metadata={"unit": "-", "doc": "how the OCP fixes the phase of the periodic "
                                  "cycle: not at all, reel speed 0 and reel acceleration >= 0 at "
                                  "t = 0, or the integral condition against the reference "
                                  "trajectory (int (p - p_ref) . v_ref dt = 0)"})
    check_tolerance: float = _q("-", "allowed relative deviation of the re-simulated average power",
                                gt=0, default=5e-3)

    def _check(self) -> None:
        reason = linear_solver_unavailable(self.linear_solver)
        if reason is not None:
            raise ConfigError(f"linear_solver = {self.linear_solver!r}: {reason}; 'mumps' and "
                              "'spral' come with CasADi")


@functools.cache
def linear_solver_unavailable(name: str) -> str | None:
    """Why IPOPT cannot use the linear solver ``name`` here, or None if it can.

    MUMPS and SPRAL ship with CasADi's IPOPT; the HSL solvers (ma27, ma57, ...) need a separately
    installed HSL library. A tiny problem is solved once per name to find out (about 10 ms).
    """
    if name == "mumps":
        return None
    import casadi as ca

    x = ca.SX.sym("x")
    probe = ca.nlpsol("linear_solver_probe", "ipopt", {"x": x, "f": (x - 1.0) ** 2},
                      {"ipopt.linear_solver": name, "ipopt.print_level": 0, "ipopt.sb": "yes",
                       "print_time": False})
    probe(x0=0.0)
    if probe.stats()["success"]:
        return None
    return (f"IPOPT cannot load it ({probe.stats()['return_status']}): the HSL library "
            "(libhsl) is not installed where IPOPT looks for it")
