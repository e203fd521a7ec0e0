"""Typed, validated configuration of the system (aircraft, tether, ground station, envelope, site)
and of the numerics, with TOML load and save.

Every value is in SI units (angles in rad). Each field carries its unit and its allowed range in
its metadata; one validator reads that metadata, so an error always names the field, the value
and what is allowed, before any CasADi object is built.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import tomllib
import types
import typing
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Literal, Union

import tomli_w

from awesopt.errors import ConfigError, read_user_text


def _q(unit: str, doc: str, *, gt: float | None = None, ge: float | None = None,
       lt: float | None = None, le: float | None = None, default: Any = dataclasses.MISSING,
       length: int | None = None):
    """Field with unit, description and allowed range in its metadata."""
    meta = {"unit": unit, "doc": doc, "gt": gt, "ge": ge, "lt": lt, "le": le, "length": length}
    return field(default=default, metadata=meta)


def _describe_range(meta: dict) -> str:
    parts = []
    if meta.get("gt") is not None:
        parts.append(f"> {meta['gt']:g}")
    if meta.get("ge") is not None:
        parts.append(f">= {meta['ge']:g}")
    if meta.get("lt") is not None:
        parts.append(f"< {meta['lt']:g}")
    if meta.get("le") is not None:
        parts.append(f"<= {meta['le']:g}")
    return " and ".join(parts)


def _check_number(name: str, value: float, meta: dict) -> None:
    unit = meta.get("unit", "-")
    shown = f"{name} = {value!r}" + (f" [{unit}]" if unit not in ("-", "") else "")
    if not math.isfinite(value):
        raise ConfigError(f"{shown}: must be a finite number")
    bad = ((meta.get("gt") is not None and not value > meta["gt"])
           or (meta.get("ge") is not None and not value >= meta["ge"])
           or (meta.get("lt") is not None and not value < meta["lt"])
           or (meta.get("le") is not None and not value <= meta["le"]))
    if bad:
        raise ConfigError(f"{shown}: allowed range is {_describe_range(meta)}")


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))


def _coerce(name: str, value: Any, tp: Any, meta: dict) -> Any:
    """Check ``value`` against the annotation ``tp`` and return it normalised (int -> float,
    list -> tuple)."""
    origin = typing.get_origin(tp)
    if origin is Literal:
        allowed = typing.get_args(tp)
        if value not in allowed:
            raise ConfigError(f"{name} = {value!r}: allowed values are "
                              + ", ".join(repr(a) for a in allowed))
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{name} = {value!r}: expected a number, got {type(value).__name__}")
        value = float(value)
        _check_number(name, value, meta)
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{name} = {value!r}: expected an integer, got {type(value).__name__}")
        _check_number(name, value, meta)
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{name} = {value!r}: expected true or false")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{name} = {value!r}: expected a string")
        return value
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{name} = {value!r}: expected a list of numbers")
        n = meta.get("length")
        if n is not None and len(value) != n:
            raise ConfigError(f"{name} = {list(value)!r}: expected exactly {n} numbers, got {len(value)}")
        item_meta = {k: v for k, v in meta.items() if k != "length"}
        return tuple(_coerce(f"{name}[{i}]", v, float, item_meta) for i, v in enumerate(value))
    if dataclasses.is_dataclass(tp) or origin in (Union, types.UnionType):
        options = typing.get_args(tp) if origin in (Union, types.UnionType) else (tp,)
        if not any(isinstance(value, o) for o in options):
            raise ConfigError(f"{name}: expected {' or '.join(_type_name(o) for o in options)}, "
                              f"got {type(value).__name__}")
        return value
    raise TypeError(f"unsupported annotation {tp!r} for {name}")  # a programming error


class _Validated:
    """Mixin: validate every field from its annotation and metadata after construction, then
    check every ``X_min`` / ``X_max`` pair."""

    def __post_init__(self) -> None:
        hints = typing.get_type_hints(type(self))
        for f in dataclasses.fields(self):
            value = _coerce(f.name, getattr(self, f.name), hints[f.name], dict(f.metadata))
            object.__setattr__(self, f.name, value)
        names = {f.name for f in dataclasses.fields(self)}
        for name in names:
            if name.endswith("_min") and name[:-4] + "_max" in names:
                lo, hi = getattr(self, name), getattr(self, name[:-4] + "_max")
                if not lo < hi:
                    raise ConfigError(f"{name} = {lo!r} must be below {name[:-4]}_max = {hi!r}")
        self._check()

    def _check(self) -> None:
        """Cross-field checks beyond the generic ones (override where needed)."""


# --------------------------------------------------------------------------------------------
# System
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Aircraft(_Validated):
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
class PolynomialAerodynamics(_Validated):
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
class TableCoefficient(_Validated):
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
class BodyTableAerodynamics(_Validated):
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
class Tether(_Validated):
    """Tether: drag (eq. 19) and, optionally, weight."""

    diameter: float = _q("m", "tether diameter d", gt=0)
    drag_coefficient: float = _q("-", "normal drag coefficient C_DN of the tether", ge=0)
    linear_density: float = _q("kg/m", "tether mass per unit length", ge=0)
    include_weight: bool = field(default=False, metadata={"unit": "-"})


@dataclass(frozen=True)
class GroundStation(_Validated):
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
class Envelope(_Validated):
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


@dataclass(frozen=True)
class Site(_Validated):
    """Air density and wind profile (eq. 1)."""

    density_model: Literal["constant", "isa"] = field(metadata={"unit": "-"})
    air_density: float = _q("kg/m^3", "air density (at the ground for ISA)", gt=0)
    wind_profile: Literal["log", "power"] = field(metadata={"unit": "-"})
    reference_height: float = _q("m", "height h_ref of the wind measurement", gt=0)
    roughness_length: float = _q("m", "surface roughness h_r of the log law", gt=0)
    shear_exponent: float = _q("-", "exponent of the power law", ge=0, le=1)
    gravity: float = _q("m/s^2", "gravitational acceleration", gt=0, default=9.81)

    def _check(self) -> None:
        if not self.roughness_length < self.reference_height:
            raise ConfigError(f"roughness_length = {self.roughness_length!r} must be below "
                              f"reference_height = {self.reference_height!r}")


@dataclass(frozen=True)
class System(_Validated):
    """The physical system: aircraft, aerodynamics, tether, ground station, envelope, site."""

    aircraft: Aircraft
    aerodynamics: Aerodynamics
    tether: Tether
    ground_station: GroundStation
    envelope: Envelope
    site: Site


# --------------------------------------------------------------------------------------------
# Numerics
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Numerics(_Validated):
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


# --------------------------------------------------------------------------------------------
# The whole file
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Configuration(_Validated):
    """A configuration file: a named system and the numerics to solve it with."""

    name: str
    description: str
    system: System
    numerics: Numerics = field(default_factory=Numerics)


_SYSTEM_SECTIONS = ("aircraft", "aerodynamics", "tether", "ground_station", "envelope", "site")
_AERO_MODELS = {"polynomial": PolynomialAerodynamics, "body_table": BodyTableAerodynamics}


def _suggest(key: str, allowed: list[str]) -> str:
    close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _build(cls: type, data: Any, path: str) -> Any:
    """Build dataclass ``cls`` from a TOML table, naming ``path`` in every error."""
    if not isinstance(data, dict):
        raise ConfigError(f"{path or 'file'}: expected a table, got {data!r}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    prefix = f"{path}." if path else ""
    for key in data:
        if key not in fields:
            raise ConfigError(f"{prefix}{key}: unknown key{_suggest(key, list(fields))}; "
                              f"allowed keys are {', '.join(fields)}")
    kwargs = {}
    for name, f in fields.items():
        tp = hints[name]
        if name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ConfigError(f"{prefix}{name}: missing required key ({f.metadata.get('doc', name)})")
            continue
        value = data[name]
        if tp is Aerodynamics or typing.get_origin(tp) in (Union, types.UnionType):
            model = value.get("model") if isinstance(value, dict) else None
            if model not in _AERO_MODELS:
                raise ConfigError(f"{prefix}{name}.model = {model!r}: allowed values are "
                                  + ", ".join(repr(m) for m in _AERO_MODELS))
            value = _build(_AERO_MODELS[model], value, prefix + name)
        elif dataclasses.is_dataclass(tp):
            value = _build(tp, value, prefix + name)
        kwargs[name] = value
    try:
        return cls(**kwargs)
    except ConfigError as exc:
        raise ConfigError(prefix + str(exc)) from None


def _merge(base: dict, override: dict) -> dict:
    """Deep merge of TOML tables: ``override`` replaces values of ``base`` key by key."""
    out = dict(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def _document(data: dict) -> Configuration:
    """Build a configuration from a parsed TOML document in the file layout."""
    if not isinstance(data, dict):
        raise ConfigError("file: expected a TOML document")
    allowed = ["name", "description", *_SYSTEM_SECTIONS, "numerics"]
    for key in data:
        if key not in allowed:
            raise ConfigError(f"{key}: unknown key{_suggest(key, allowed)}; allowed top-level keys "
                              f"are {', '.join(allowed)}")
    system = _build(System, {k: data[k] for k in _SYSTEM_SECTIONS if k in data}, "")
    numerics = _build(Numerics, data.get("numerics", {}), "numerics")
    for key in ("name", "description"):
        if key not in data:
            raise ConfigError(f"{key}: missing required key")
    return Configuration(name=data["name"], description=data["description"], system=system,
                         numerics=numerics)


def preset_names() -> list[str]:
    """Names of the presets shipped with awesopt."""
    files = resources.files("awesopt.config.presets").iterdir()
    return sorted(p.name[:-5] for p in files if p.name.endswith(".toml"))


def preset_text(name: str) -> str:
    """The TOML text of a preset, with its source comments."""
    if name not in preset_names():
        raise ConfigError(f"preset {name!r}: unknown{_suggest(name, preset_names())}; "
                          f"available presets are {', '.join(preset_names())}")
    return resources.files("awesopt.config.presets").joinpath(f"{name}.toml").read_text()


def _parse(text: str, source: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: not valid TOML: {exc}") from None


def load_preset(name: str) -> Configuration:
    """Load a preset shipped with awesopt (see :func:`preset_names`)."""
    return _document(_parse(preset_text(name), f"preset {name}"))


def loads(text: str, source: str = "<string>") -> Configuration:
    """Load a configuration from TOML text.

    A document with a top-level ``preset = "NAME"`` key starts from that preset and replaces only
    the values it names; an ``[aerodynamics]`` section with another ``model`` replaces the
    preset's aerodynamics whole.
    """
    data = _parse(text, source)
    base_name = data.pop("preset", None)
    if base_name is not None:
        if not isinstance(base_name, str):
            raise ConfigError(f"preset = {base_name!r}: expected a preset name, one of "
                              f"{', '.join(preset_names())}")
        base = _parse(preset_text(base_name), f"preset {base_name}")
        new_aero = data.get("aerodynamics")
        if isinstance(new_aero, dict) and new_aero.get("model", base["aerodynamics"]["model"]) != \
                base["aerodynamics"]["model"]:
            del base["aerodynamics"]  # another model: its section replaces the preset's whole
        data = _merge(base, data)
    try:
        return _document(data)
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None


def load(path: str | Path) -> Configuration:
    """Load a configuration from a TOML file (see :func:`loads`)."""
    text = read_user_text(path, "the configuration", ConfigError, "configuration")
    return loads(text, source=str(path))


def to_dict(config: Configuration) -> dict:
    """The configuration as plain TOML-ready tables (tuples become lists)."""
    def plain(obj: Any) -> Any:
        if dataclasses.is_dataclass(obj):
            return {f.name: plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
        if isinstance(obj, tuple):
            return [plain(v) for v in obj]
        return obj

    out = {"name": config.name, "description": config.description}
    out.update(plain(config.system))
    out["numerics"] = plain(config.numerics)
    return out


def dumps(config: Configuration) -> str:
    """TOML text of a configuration; :func:`loads` of it gives an equal configuration."""
    return tomli_w.dumps(to_dict(config))


def dump(config: Configuration, path: str | Path) -> None:
    """Write a configuration to a TOML file."""
    from awesopt.files import write_atomically

    write_atomically(path, dumps(config))


def replace(config: Configuration, **sections: dict) -> Configuration:
    """A copy of ``config`` with some values replaced, validated like a file.

    Example: ``replace(cfg, envelope={"tension_max": 4000.0})``.
    """
    return _document(_merge(to_dict(config), sections))
