"""The configuration layer: typed, validated records of the system (aircraft, tether, ground
station, envelope, site) and of the numerics, read from and written to TOML, with cited presets.

- :mod:`~awesopt.config.schema`: field metadata (unit, range) and the validator;
- :mod:`~awesopt.config.system`: ``Aircraft`` ... ``Site``, ``System``, ``Configuration``;
- :mod:`~awesopt.config.numerics`: ``Numerics``;
- :mod:`~awesopt.config.toml`: ``load``, ``loads``, ``load_preset``, ``dump(s)``, ``replace``,
  ``override``;
- ``presets/``: the shipped presets, each value with its source.
"""

from awesopt.config.numerics import Numerics, linear_solver_unavailable
from awesopt.config.system import (
    Aerodynamics,
    Aircraft,
    BodyTableAerodynamics,
    Configuration,
    Envelope,
    GroundStation,
    PolynomialAerodynamics,
    Site,
    System,
    TableCoefficient,
    Tether,
)
from awesopt.config.toml import (
    dump,
    dumps,
    load,
    load_preset,
    loads,
    override,
    preset_names,
    preset_text,
    replace,
    to_dict,
    value_at,
)
from awesopt.errors import ConfigError

__all__ = ["Aerodynamics", "Aircraft", "BodyTableAerodynamics", "ConfigError", "Configuration",
           "Envelope", "GroundStation", "Numerics", "PolynomialAerodynamics", "Site", "System",
           "TableCoefficient", "Tether", "dump", "dumps", "linear_solver_unavailable", "load",
           "load_preset", "loads", "override", "preset_names", "preset_text", "replace",
           "to_dict", "value_at"]
