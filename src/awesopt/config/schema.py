"""How a configuration record validates itself: each field carries its SI unit and allowed range
in its metadata (:func:`quantity`), and one validator reads that metadata after construction, so
an error always names the field, the value and what is allowed."""

from __future__ import annotations

import dataclasses
import difflib
import math
import types
import typing
from dataclasses import field
from typing import Any, Literal, Union

from awesopt.errors import ConfigError


def quantity(unit: str, doc: str, *, gt: float | None = None, ge: float | None = None,
       lt: float | None = None, le: float | None = None, default: Any = dataclasses.MISSING,
       length: int | None = None, optional: bool = False):
    """Field with unit, description and allowed range in its metadata. ``optional``: a field
    that files leave out while it has its default (a configuration without it is written, and
    keyed, as before the field existed)."""
    meta = {"unit": unit, "doc": doc, "gt": gt, "ge": ge, "lt": lt, "le": le, "length": length,
            "optional": optional}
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


#: The largest magnitude of any quantity of a configuration, in SI units: beyond any physical
#: system's (a tension of a GN, an inertia of 1e9 kg m^2), so that a slip such as 1e308 is caught
#: before it overflows the model.
MAGNITUDE = 1e9


def _check_number(name: str, value: float, meta: dict) -> None:
    unit = meta.get("unit", "-")
    shown = f"{name} = {value!r}" + (f" [{unit}]" if unit not in ("-", "") else "")
    if not math.isfinite(value):
        raise ConfigError(f"{shown}: must be a finite number")
    if abs(value) > MAGNITUDE:
        raise ConfigError(f"{shown}: beyond any physical system's (at most {MAGNITUDE:g} in "
                          "magnitude, SI units)")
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
        check_text(name, value)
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


#: The most characters of a configuration's text (a name, a description).
MAX_TEXT = 1000


def check_text(name: str, value: str) -> None:
    """Refuse a text that would reach a terminal or a page as something else: control characters
    (ESC, BEL, CR, line breaks), invisible format characters (BiDi overrides, zero-width) or more
    than :data:`MAX_TEXT` characters; the message shows the offending character's code, never
    the text itself."""
    import unicodedata

    if len(value) > MAX_TEXT:
        raise ConfigError(f"{name}: {len(value)} characters; at most {MAX_TEXT}")
    for i, char in enumerate(value):
        if unicodedata.category(char) in ("Cc", "Cf", "Zl", "Zp", "Cs", "Co", "Cn"):
            raise ConfigError(f"{name}: character {i + 1} is U+{ord(char):04X} "
                              f"({unicodedata.name(char, 'a control character').lower()}), "
                              "which a text of a configuration may not hold")


class Validated:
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


def suggest(key: str, allowed: list[str]) -> str:
    """`` (did you mean 'x'?)`` for a key close to one of ``allowed``, else ""."""
    close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""
