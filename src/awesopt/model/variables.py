"""The model's variables, declared once: every vector of the DAE and of the NLP (states, lambda,
controls, the homotopy's fictitious forces, outputs), in vector order, each with its SI unit, its
meaning, the block it belongs to, its nominal scale in the NLP and the source of its bounds.

Every module reads the layout from here (by name or by block, never by position), in the spirit
of rockit's and dymos' per-variable declarations. A scale or a bound that is a string names a
field: a scale, one of :class:`awesopt.config.Numerics`; a bound, one of
:class:`awesopt.config.Envelope`, negated when written with a leading ``-``.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass

import numpy as np

#: Bound of each entry of the attitude matrix R in the NLP. Its entries are direction cosines
#: (|R_ij| <= 1 on SO(3)); 5 % more leaves room for the collocation's drift off SO(3).
ROTATION_ENTRY_BOUND = 1.05


@dataclass(frozen=True)
class Quantity:
    """A named physical quantity's unit and meaning.

    Parameters
    ----------
    unit : str
        SI unit as written in labels, e.g. ``"m/s"``; ``"-"`` for dimensionless.
    description : str
        Human-readable description.
    """

    unit: str
    description: str

    @property
    def unit_tag(self) -> str:
        """The unit as a column-name suffix: ``m/s`` -> ``m_s``, ``-`` -> ``""``."""
        if self.unit == "-":
            return ""
        return (self.unit.replace("/", "_").replace("^", "").replace(" ", "")
                .replace("(", "").replace(")", ""))


@dataclass(frozen=True)
class Variable(Quantity):
    """A variable of the model's vectors.

    Attributes
    ----------
    name : str
        Its name (also its column in results).
    block : str
        The group of variables it belongs to, e.g. ``"position"``; a block is contiguous.
    scale : float or str
        Nominal magnitude: the NLP's variable or constraint is this variable over its scale
        [its unit]; a string names a :class:`~awesopt.config.Numerics` field.
    bounds : tuple
        Lower and upper bound (float, :class:`~awesopt.config.Envelope` field name, optionally
        ``-`` prefixed for its negative, or None for none).
    """

    name: str = ""
    block: str = ""
    scale: float | str = 1.0
    bounds: tuple[float | str | None, float | str | None] = (None, None)


def _value(source, fields, default):
    if source is None:
        return default
    if isinstance(source, str):
        negate = source.startswith("-")
        value = float(getattr(fields, source.lstrip("-")))
        return -value if negate else value
    return float(source)


_COVERED = object()          # a vector entry filled by the part placed at its block's start


class Group(Mapping):
    """An ordered set of variables: a vector's layout. Iterating gives the names, in order;
    ``group[name]`` the :class:`Variable`."""

    def __init__(self, *variables: Variable):
        self.variables = tuple(variables)
        self.names = tuple(v.name for v in variables)
        self._index = {n: i for i, n in enumerate(self.names)}
        self._blocks: dict[str, slice] = {}
        for i, v in enumerate(variables):
            if v.block:
                start = self._blocks[v.block].start if v.block in self._blocks else i
                if v.block in self._blocks and self._blocks[v.block].stop != i:
                    raise ValueError(f"block {v.block!r} is not contiguous")
                self._blocks[v.block] = slice(start, i + 1)

    def __getitem__(self, name: str) -> Variable:
        return self.variables[self._index[name]]

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.variables)

    def index(self, name: str) -> int:
        """Position of ``name`` in the vector."""
        return self._index[name]

    def indices(self, names) -> list[int]:
        """Positions of several names."""
        return [self._index[n] for n in names]

    def block(self, name: str) -> slice:
        """Where block ``name`` sits in the vector."""
        return self._blocks[name]

    def stack(self, parts: Mapping, vertcat=None):
        """The vector from its parts, given by block or variable name in any order (each
        variable exactly once), joined by ``vertcat`` (e.g. ``casadi.vertcat``; by default a
        NumPy vector of the parts' values)."""
        placed: list = [None] * len(self)
        for key, value in parts.items():
            if key in self._blocks:
                where = self._blocks[key]
            elif key in self._index:
                where = slice(self._index[key], self._index[key] + 1)
            else:
                raise KeyError(f"{key!r} is neither a block nor a variable")
            if any(placed[i] is not None for i in range(where.start, where.stop)):
                raise ValueError(f"{key!r} given twice")
            placed[where.start] = value
            for i in range(where.start + 1, where.stop):
                placed[i] = _COVERED
        missing = [n for n, p in zip(self.names, placed) if p is None]
        if missing:
            raise ValueError(f"missing {missing}")
        ordered = [p for p in placed if p is not _COVERED]
        if vertcat is None:
            return np.concatenate([np.ravel(np.asarray(p, dtype=float)) for p in ordered])
        return vertcat(*ordered)

    def scales(self, numerics=None) -> np.ndarray:
        """Nominal scales in vector order (string scales read from ``numerics``)."""
        return np.array([_value(v.scale, numerics, 1.0) for v in self.variables])

    def bounds(self, envelope) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds in vector order (-inf, inf where there is none)."""
        lo = np.array([_value(v.bounds[0], envelope, -np.inf) for v in self.variables])
        hi = np.array([_value(v.bounds[1], envelope, np.inf) for v in self.variables])
        return lo, hi


_R = (-ROTATION_ENTRY_BOUND, ROTATION_ENTRY_BOUND)
_LENGTH = "guess_tether_length"       # lengths scale with the guess's tether length

STATES = Group(
    Variable("m", "position north", "p_x", "position", _LENGTH),
    Variable("m", "position east", "p_y", "position", _LENGTH),
    Variable("m", "position down", "p_z", "position", _LENGTH,
             ("-altitude_max", "-altitude_min")),
    *(Variable("m/s", f"velocity {d}", f"v_{a}", "velocity", 30.0, ("-speed_max", "speed_max"))
      for a, d in (("x", "north"), ("y", "east"), ("z", "down"))),
    *(Variable("-", f"rotation matrix entry ({i},{j}): body axis {j} in earth frame",
               f"R_{i}{j}", "attitude", 1.0, _R) for i in (1, 2, 3) for j in (1, 2, 3)),
    *(Variable("rad/s", f"body {d} rate {r}", f"omega_{a}", "body_rates", 1.0,
               ("body_rate_min", "body_rate_max"))
      for a, d, r in (("x", "roll", "p"), ("y", "pitch", "q"), ("z", "yaw", "r"))),
    Variable("m", "tether length l", "tether_length", "reel", _LENGTH,
             ("tether_length_min", "tether_length_max")),
    Variable("m/s", "reel speed dl/dt (positive reeling out)", "reel_speed", "reel", 10.0,
             ("reel_speed_min", "reel_speed_max")),
    Variable("m/s^2", "reel acceleration d2l/dt2", "reel_acceleration", "reel", 2.0,
             ("reel_acceleration_min", "reel_acceleration_max")),
    Variable("rad", "aileron deflection (positive: right trailing edge up)", "aileron",
             "deflections", 0.3, ("aileron_min", "aileron_max")),
    Variable("rad", "elevator deflection (positive: trailing edge down)", "elevator",
             "deflections", 0.3, ("elevator_min", "elevator_max")),
    Variable("rad", "rudder deflection (positive: trailing edge left)", "rudder",
             "deflections", 0.3, ("rudder_min", "rudder_max")),
)

ALGEBRAIC = Group(
    Variable("N/m", "tether force per unit length, F_t = -lambda p", "lambda", "tether_force",
             10.0),
)

CONTROLS = Group(
    *(Variable("rad/s", f"{n} deflection rate", f"{n}_rate", "deflection_rates", 1.0,
               ("deflection_rate_min", "deflection_rate_max"))
      for n in ("aileron", "elevator", "rudder")),
    Variable("m/s^3", "reel jerk d3l/dt3", "reel_jerk", "reel_jerk", 10.0,
             ("reel_jerk_min", "reel_jerk_max")),
)

PARAMETERS = Group(
    Variable("m/s", "wind speed at the reference height", "wind_speed_reference"),
)

#: Fictitious force (earth axes) and moment (body axes) of the homotopy, zero in the true model.
FICTITIOUS = Group(
    *(Variable("N", f"fictitious force {a} (earth axes)", f"force_{a}", "force", 200.0)
      for a in "xyz"),
    *(Variable("N m", f"fictitious moment {a} (body axes)", f"moment_{a}", "moment", 100.0)
      for a in "xyz"),
)

#: Outputs of the model, with the envelope bounds of those the envelope limits (the NLP bounds
#: some at the collocation points, :data:`awesopt.ocp.transcription.PATH_OUTPUTS`; the altitude
#: through the states) and the nominal scale of those it bounds.
OUTPUTS = Group(
    Variable("N", "tether tension at the aircraft", "tension", scale=1000.0,
             bounds=("tension_min", "tension_max")),
    Variable("m/s", "true airspeed", "airspeed", scale=10.0,
             bounds=("airspeed_min", "airspeed_max")),
    Variable("rad", "angle of attack", "alpha", scale=0.1, bounds=("alpha_min", "alpha_max")),
    Variable("rad", "angle of side slip", "beta", scale=0.1, bounds=("beta_min", "beta_max")),
    Variable("m", "altitude above the ground station", "altitude",
             bounds=("altitude_min", "altitude_max")),
    Variable("m/s", "ground speed |v|", "speed", scale=10.0, bounds=(0.0, "speed_max")),
    Variable("m/s", "wind speed at the aircraft", "wind_speed"),
    Variable("-", "lift coefficient C_L", "lift_coefficient"),
    Variable("-", "wing drag coefficient C_D (without tether)", "drag_coefficient"),
    Variable("-", "equivalent tether drag coefficient C_Dt (eq. 19)", "tether_drag_coefficient"),
    Variable("W", "mechanical power at the drum, T dl/dt", "power_mechanical"),
    Variable("W", "electrical power to the grid", "power_electrical"),
    Variable("m^2", "tether constraint c = (p.p - l^2)/2", "tether_constraint"),
)

#: Every group, by the name the model uses for it.
GROUPS = {"states": STATES, "algebraic": ALGEBRAIC, "controls": CONTROLS,
          "parameters": PARAMETERS, "fictitious": FICTITIOUS, "outputs": OUTPUTS}
#: The groups of the model proper (the fictitious forces belong to the homotopy only).
MODEL_GROUPS = ("states", "algebraic", "controls", "parameters", "outputs")


def dimensions() -> dict[str, int]:
    """Sizes of the model's vectors, by group (:data:`MODEL_GROUPS`)."""
    return {name: len(GROUPS[name]) for name in MODEL_GROUPS}
