"""The physical system as frozen, validated records in SI units (angles in rad): aircraft,
aerodynamics, tether, ground station, flight envelope and site; and the configuration, a named
system with its numerics."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from awesopt.config.numerics import Numerics
from awesopt.config.schema import Validated
from awesopt.config.schema import quantity as _q
from awesopt.errors import ConfigError


@dataclass(frozen=True)
class Aircraft(Validated):
    """Rigid aircraft: mass, inertia and wing geometry."""

    mass: float = _q("kg", "mass m", gt=0)
    inertia_xx: float = _q("kg m^2", "moment of inertia J_x about body x", gt=0)
    inertia_yy: float = _q("kg m^2", "moment of inertia J_y about body y", gt=0)
    inertia_zz: float = _q("kg m^2", "moment of inertia J_z about body z", gt=0)
    inertia_xz: float = _q("kg m^2", "product of inertia J_xz; the matrix entry is -J_xz")
    wing_area: float = _q("m^2", "reference wing area S", gt=0)
    wing_span: float = _q("m", "wing span b", gt=0)
    chord: float = _q("m", "mean aerodynamic chord c", gt=0)

    def _check(self) -> None:
        jx, jz, jxz = self.inertia_xx, self.inertia_zz, self.inertia_xz
        if not jx * jz - jxz**2 > 0:
            raise ConfigError(f"inertia_xz = {jxz!r}: the inertia matrix must be positive definite "
                              f"(|inertia_xz| < sqrt(inertia_xx * inertia_zz) = {math.sqrt(jx * jz):g})")

    @property
    def inertia(self) -> list[list[float]]:
        """Inertia matrix in body axes [kg m^2], standard convention with -J_xz off-diagonal."""
        return [[self.inertia_xx, 0.0, -self.inertia_xz],
                [0.0, self.inertia_yy, 0.0],
                [-self.inertia_xz, 0.0, self.inertia_zz]]


_DERIVATIVE = "per rad (rates normalised as in eq. 13)"


@dataclass(frozen=True)
class PolynomialAerodynamics(Validated):
    """The reference paper's model (eq. 12): C_L, C_D polynomials in alpha, constant derivatives."""

    model: Literal["polynomial"]
    lift_coefficients: tuple[float, ...] = _q("-", "C_L0..C_L3 of eq. 12a (alpha in rad)", length=4)
    drag_coefficients: tuple[float, ...] = _q("-", "C_D0..C_D4 of eq. 12b (alpha in rad)", length=5)
    alpha_fit_min: float = _q("rad", "lower end of the alpha range of the fit", ge=-math.pi / 2)
    alpha_fit_max: float = _q("rad", "upper end of the alpha range of the fit", le=math.pi / 2)
    CY_beta: float = _q("-", "side-force derivative " + _DERIVATIVE)
    Cl_beta: float = _q("-", "roll moment due to side slip " + _DERIVATIVE)
    Cl_aileron: float = _q("-", "roll moment due to aileron " + _DERIVATIVE)
    Cl_rudder: float = _q("-", "roll moment due to rudder " + _DERIVATIVE)
    Cl_p: float = _q("-", "roll damping " + _DERIVATIVE)
    Cl_r: float = _q("-", "roll moment due to yaw rate " + _DERIVATIVE)
    Cm_0: float = _q("-", "pitch moment at zero alpha")
    Cm_alpha: float = _q("-", "pitch stiffness " + _DERIVATIVE)
    Cm_elevator: float = _q("-", "pitch moment due to elevator " + _DERIVATIVE)
    Cm_q: float = _q("-", "pitch damping " + _DERIVATIVE)
    Cn_beta: float = _q("-", "yaw stiffness " + _DERIVATIVE)
    Cn_aileron: float = _q("-", "yaw moment due to aileron " + _DERIVATIVE)
    Cn_rudder: float = _q("-", "yaw moment due to rudder " + _DERIVATIVE)
    Cn_p: float = _q("-", "yaw moment due to roll rate " + _DERIVATIVE)
    Cn_r: float = _q("-", "yaw damping " + _DERIVATIVE)


_K = "[k0, k1, k2]: (k0 + k1 alpha + k2 alpha^2) multiplies this input"


@dataclass(frozen=True)
class TableCoefficient(Validated):
    """One body-axis coefficient of the reference model: a sum over inputs of
    (k0 + k1 alpha + k2 alpha^2) * input (Malz et al. 2019, Table 2)."""

    bias: tuple[float, ...] = _q("-", "constant term " + _K, length=3, default=(0.0, 0.0, 0.0))
    alpha: tuple[float, ...] = _q("-", "alpha [rad] term " + _K, length=3, default=(0.0, 0.0, 0.0))
    beta: tuple[float, ...] = _q("-", "beta [rad] term " + _K, length=3, default=(0.0, 0.0, 0.0))
    p: tuple[float, ...] = _q("-", "normalised roll rate term " + _K, length=3, default=(0.0, 0.0, 0.0))
    q: tuple[float, ...] = _q("-", "normalised pitch rate term " + _K, length=3, default=(0.0, 0.0, 0.0))
    r: tuple[float, ...] = _q("-", "normalised yaw rate term " + _K, length=3, default=(0.0, 0.0, 0.0))
    aileron: tuple[float, ...] = _q("-", "aileron [rad] term " + _K, length=3, default=(0.0, 0.0, 0.0))
    elevator: tuple[float, ...] = _q("-", "elevator [rad] term " + _K, length=3, default=(0.0, 0.0, 0.0))
    rudder: tuple[float, ...] = _q("-", "rudder [rad] term " + _K, length=3, default=(0.0, 0.0, 0.0))


@dataclass(frozen=True)
class BodyTableAerodynamics(Validated):
    """Body-axis coefficient table, quadratic in alpha (Malz et al. 2019 AP2 reference model)."""

    model: Literal["body_table"]
    alpha_fit_min: float = _q("rad", "lower end of the alpha range of identification", ge=-math.pi / 2)
    alpha_fit_max: float = _q("rad", "upper end of the alpha range of identification", le=math.pi / 2)
    CX: TableCoefficient = field(default_factory=TableCoefficient, metadata={"unit": "-"})
    CY: TableCoefficient = field(default_factory=TableCoefficient, metadata={"unit": "-"})
    CZ: TableCoefficient = field(default_factory=TableCoefficient, metadata={"unit": "-"})
    Cl: TableCoefficient = field(default_factory=TableCoefficient, metadata={"unit": "-"})
    Cm: TableCoefficient = field(default_factory=TableCoefficient, metadata={"unit": "-"})
    Cn: TableCoefficient = field(default_factory=TableCoefficient, metadata={"unit": "-"})


Aerodynamics = PolynomialAerodynamics | BodyTableAerodynamics


@dataclass(frozen=True)
class Tether(Validated):
    """Tether: drag (eq. 19) and, optionally, weight."""

    diameter: float = _q("m", "tether diameter d", gt=0)
    drag_coefficient: float = _q("-", "normal drag coefficient C_DN of the tether", ge=0)
    linear_density: float = _q("kg/m", "tether mass per unit length", ge=0)
    include_weight: bool = field(default=False, metadata={"unit": "-"})


@dataclass(frozen=True)
class GroundStation(Validated):
    """Winch and generator: mechanical -> electrical power (eqs. 20 to 22)."""

    drum_radius: float = _q("m", "winch drum radius r_d", gt=0)
    efficiency_model: Literal["constant", "loss_map"] = field(metadata={"unit": "-"})
    efficiency: float = _q("-", "constant efficiency eta: P_e = eta P_m generating, P_m / eta motoring",
                           gt=0, le=1)
    smoothing_power: float = _q("W", "width of the smooth generating/motoring switch", gt=0,
                                default=10.0)
    loss_map: tuple[float, ...] = _q(
        "-", "eq. 22 coefficients [p_0 (W), p_w2 (W s^2), p_t2 (W/(N m)^2), p_tw (-)]", length=4,
        default=(0.0, 0.0, 0.0, 1.0))


@dataclass(frozen=True)
class Envelope(Validated):
    """Every bound of eqs. 23d to 23j (angles in rad)."""

    aileron_min: float = _q("rad", "aileron deflection, lower bound")
    aileron_max: float = _q("rad", "aileron deflection, upper bound")
    elevator_min: float = _q("rad", "elevator deflection, lower bound")
    elevator_max: float = _q("rad", "elevator deflection, upper bound")
    rudder_min: float = _q("rad", "rudder deflection, lower bound")
    rudder_max: float = _q("rad", "rudder deflection, upper bound")
    deflection_rate_min: float = _q("rad/s", "control-surface rate, lower bound", lt=0)
    deflection_rate_max: float = _q("rad/s", "control-surface rate, upper bound", gt=0)
    airspeed_min: float = _q("m/s", "airspeed, lower bound", gt=0)
    airspeed_max: float = _q("m/s", "airspeed, upper bound", gt=0)
    alpha_min: float = _q("rad", "angle of attack, lower bound", gt=-math.pi / 2)
    alpha_max: float = _q("rad", "angle of attack, upper bound", lt=math.pi / 2)
    beta_min: float = _q("rad", "side slip, lower bound", gt=-math.pi / 2)
    beta_max: float = _q("rad", "side slip, upper bound", lt=math.pi / 2)
    speed_max: float = _q("m/s", "ground speed |v|, upper bound (structural)", gt=0)
    body_rate_min: float = _q("rad/s", "each body rate, lower bound", lt=0)
    body_rate_max: float = _q("rad/s", "each body rate, upper bound", gt=0)
    tether_length_min: float = _q("m", "tether length, lower bound", gt=0)
    tether_length_max: float = _q("m", "tether length, upper bound", gt=0)
    reel_speed_min: float = _q("m/s", "reel speed, lower bound (reel-in)", lt=0)
    reel_speed_max: float = _q("m/s", "reel speed, upper bound (reel-out)", gt=0)
    reel_acceleration_min: float = _q("m/s^2", "reel acceleration, lower bound", lt=0)
    reel_acceleration_max: float = _q("m/s^2", "reel acceleration, upper bound", gt=0)
    reel_jerk_min: float = _q("m/s^3", "reel jerk (a control), lower bound", lt=0)
    reel_jerk_max: float = _q("m/s^3", "reel jerk (a control), upper bound", gt=0)
    tension_min: float = _q("N", "tether tension, lower bound", ge=0)
    tension_max: float = _q("N", "tether tension, upper bound", gt=0)
    altitude_min: float = _q("m", "altitude, lower bound", gt=0)
    altitude_max: float = _q("m", "altitude, upper bound", gt=0)
    period_min: float = _q("s", "cycle period, lower bound", gt=0)
    period_max: float = _q("s", "cycle period, upper bound", gt=0)

    def _check(self) -> None:
        if not self.tether_length_max > self.altitude_min:
            raise ConfigError(f"tether_length_max = {self.tether_length_max!r} [m] must be above "
                              f"altitude_min = {self.altitude_min!r} [m]: a tether that short cannot "
                              "reach the lowest allowed altitude, so no cycle exists")


#: A tabulated wind profile has at least this many altitudes (a cubic through them).
MIN_TABLE_POINTS = 4


@dataclass(frozen=True)
class Site(Validated):
    """Air density and wind profile: the log law (eq. 1), a power law, or a table of the wind
    over altitude (an awesIO profile shape, :mod:`awesopt.model.profile_table`)."""

    density_model: Literal["constant", "isa"] = field(metadata={"unit": "-"})
    air_density: float = _q("kg/m^3", "air density (at the ground for ISA)", gt=0)
    wind_profile: Literal["log", "power", "table"] = field(metadata={"unit": "-"})
    reference_height: float = _q("m", "height h_ref of the wind measurement", gt=0)
    roughness_length: float = _q("m", "surface roughness h_r of the log law (and of a table's "
                                 "continuation below its lowest altitude)", gt=0)
    shear_exponent: float = _q("-", "exponent of the power law", ge=0, le=1)
    gravity: float = _q("m/s^2", "gravitational acceleration", gt=0, default=9.81)
    profile_altitudes: tuple[float, ...] = _q(
        "m", "altitudes of a tabulated profile (wind_profile = table), increasing", gt=0,
        default=(), optional=True)
    profile_u: tuple[float, ...] = _q(
        "-", "a tabulated profile's wind along x (north, downwind at the reference height) at "
        "each altitude, in any unit (scaled to a speed of 1 at the reference height)",
        default=(), optional=True)
    profile_v: tuple[float, ...] = _q(
        "-", "a tabulated profile's wind along y (east) at each altitude, in the unit of "
        "profile_u (0 everywhere: no veer)", default=(), optional=True)

    def _check(self) -> None:
        if not self.roughness_length < self.reference_height:
            raise ConfigError(f"roughness_length = {self.roughness_length!r} must be below "
                              f"reference_height = {self.reference_height!r}")
        table = (self.profile_altitudes, self.profile_u, self.profile_v)
        if self.wind_profile != "table":
            if any(table):
                raise ConfigError(f"profile_altitudes, profile_u, profile_v: given, but "
                                  f"wind_profile = {self.wind_profile!r}; set wind_profile = "
                                  "'table' to use them")
            return
        h, u, v = table
        if len(h) < MIN_TABLE_POINTS or len(u) != len(h) or len(v) != len(h):
            raise ConfigError(f"wind_profile = 'table': profile_altitudes, profile_u and "
                              f"profile_v need the same length, at least {MIN_TABLE_POINTS} "
                              f"(got {len(h)}, {len(u)}, {len(v)})")
        if any(b <= a for a, b in zip(h, h[1:])):
            raise ConfigError("profile_altitudes: must increase strictly")
        if not (h[0] <= self.reference_height <= h[-1]):
            raise ConfigError(f"reference_height = {self.reference_height!r} [m]: outside the "
                              f"table's altitudes {h[0]!r} to {h[-1]!r} m")
        if not h[0] > self.roughness_length:
            raise ConfigError(f"profile_altitudes[0] = {h[0]!r} [m] must be above "
                              f"roughness_length = {self.roughness_length!r} [m]")
        if any(a * a + b * b <= 0 for a, b in zip(u, v)):
            raise ConfigError("profile_u, profile_v: the wind must not vanish at a tabulated "
                              "altitude")


@dataclass(frozen=True)
class System(Validated):
    """The physical system: aircraft, aerodynamics, tether, ground station, envelope, site."""

    aircraft: Aircraft
    aerodynamics: Aerodynamics
    tether: Tether
    ground_station: GroundStation
    envelope: Envelope
    site: Site


@dataclass(frozen=True)
class Configuration(Validated):
    """A configuration file: a named system and the numerics to solve it with."""

    name: str
    description: str
    system: System
    numerics: Numerics = field(default_factory=Numerics)
