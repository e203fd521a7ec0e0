"""awesopt: viability assessment of rigid-wing pumping-mode airborne wind energy systems.

The physics modules are written once with NumPy functions, which act on floats, arrays and CasADi
symbols alike; CasADi's own type-preserving NumPy dispatch is switched on here for that.
"""

import casadi as _ca

try:  # CasADi >= 3.7: make numpy functions on CasADi values type-preserving and silent
    _ca.GlobalOptions.setNumpyMode(1)
except AttributeError:  # older CasADi: legacy dispatch, which behaves the same for our use
    pass

from awesopt.config import (  # noqa: E402
    ConfigError,
    Configuration,
    Numerics,
    System,
    load,
    load_preset,
    loads,
    preset_names,
)
from awesopt.errors import AwesoptWarning, DataError, InputError  # noqa: E402

__version__ = "0.2.0"

__all__ = ["AwesoptWarning", "ConfigError", "DataError", "InputError", "Configuration", "Numerics", "System", "load", "load_preset", "loads",
           "preset_names", "__version__"]
