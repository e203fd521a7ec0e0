"""Configurations in and out of TOML: files, text, the presets shipped with awesopt, and
copies with some values replaced (by section, or by dotted path)."""

from __future__ import annotations

import dataclasses
import tomllib
import types
import typing
from importlib import resources
from pathlib import Path
from typing import Any, Union

import tomli_w

from awesopt.config.numerics import Numerics
from awesopt.config.schema import suggest
from awesopt.config.system import (
    Aerodynamics,
    BodyTableAerodynamics,
    Configuration,
    PolynomialAerodynamics,
    System,
)
from awesopt.errors import ConfigError, read_user_text

_SYSTEM_SECTIONS = ("aircraft", "aerodynamics", "tether", "ground_station", "envelope", "site")
_AERO_MODELS = {"polynomial": PolynomialAerodynamics, "body_table": BodyTableAerodynamics}


def _build(cls: type, data: Any, path: str) -> Any:
    """Build dataclass ``cls`` from a TOML table, naming ``path`` in every error."""
    if not isinstance(data, dict):
        raise ConfigError(f"{path or 'file'}: expected a table, got {data!r}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    prefix = f"{path}." if path else ""
    for key in data:
        if key not in fields:
            raise ConfigError(f"{prefix}{key}: unknown key{suggest(key, list(fields))}; "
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


def merge(base: dict, override: dict) -> dict:
    """Deep merge of TOML tables: ``override`` replaces values of ``base`` key by key."""
    out = dict(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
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
            raise ConfigError(f"{key}: unknown key{suggest(key, allowed)}; allowed top-level keys "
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
        raise ConfigError(f"preset {name!r}: unknown{suggest(name, preset_names())}; "
                          f"available presets are {', '.join(preset_names())}")
    return resources.files("awesopt.config.presets").joinpath(f"{name}.toml").read_text()


def parse(text: str, source: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: not valid TOML: {exc}") from None
    except RecursionError:
        raise ConfigError(f"{source}: nested too deeply for a configuration") from None


def load_preset(name: str) -> Configuration:
    """Load a preset shipped with awesopt (see :func:`preset_names`); a preset may start from
    another with ``preset = "NAME"``, as a configuration file may (:func:`loads`)."""
    return loads(preset_text(name), f"preset {name}")


def loads(text: str, source: str = "<string>") -> Configuration:
    """Load a configuration from TOML text.

    A document with a top-level ``preset = "NAME"`` key starts from that preset and replaces only
    the values it names; an ``[aerodynamics]`` section with another ``model`` replaces the
    preset's aerodynamics whole.
    """
    data = parse(text, source)
    base_name = data.pop("preset", None)
    if base_name is not None:
        if not isinstance(base_name, str):
            raise ConfigError(f"preset = {base_name!r}: expected a preset name, one of "
                              f"{', '.join(preset_names())}")
        base = parse(preset_text(base_name), f"preset {base_name}")
        new_aero = data.get("aerodynamics")
        if isinstance(new_aero, dict) and new_aero.get("model", base["aerodynamics"]["model"]) != \
                base["aerodynamics"]["model"]:
            del base["aerodynamics"]  # another model: its section replaces the preset's whole
        data = merge(base, data)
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
            return {f.name: plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)
                    if not (f.metadata.get("optional") and getattr(obj, f.name) == f.default)}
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
    return _document(merge(to_dict(config), sections))


def override(config: Configuration, values: dict[str, Any]) -> Configuration:
    """A copy of ``config`` with values set by dotted path, validated like a file.

    Example: ``override(cfg, {"envelope.tension_min": 50.0})``.

    Raises
    ------
    ConfigError
        For a path that is not a field of the configuration (naming it, with the closest key),
        a path to a table, or a value out of its range.
    """
    merged: dict = {}
    for path, value in values.items():
        value_at(config, path)
        table = value
        for part in reversed(path.split(".")):
            table = {part: table}
        merged = merge(merged, table)
    return replace(config, **merged)


def value_at(config: Configuration, path: str) -> Any:
    """The value at dotted ``path`` of a configuration (e.g. ``"envelope.tension_min"``)."""
    parts = path.split(".")
    node: Any = to_dict(config)
    for i, part in enumerate(parts):
        if not isinstance(node, dict) or part not in node:
            hint = suggest(part, list(node)) if isinstance(node, dict) else ""
            raise ConfigError(f"{path}: unknown field {'.'.join(parts[:i + 1])!r}{hint}")
        node = node[part]
    if isinstance(node, dict):
        raise ConfigError(f"{path}: is a table, not a value")
    return node
