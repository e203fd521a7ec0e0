"""awesopt: viability assessment of rigid-wing pumping-mode airborne wind energy systems.

Importing the package changes nothing in the process: no environment variable, no CasADi option,
no matplotlib backend. What a process should set is set by its entry point (the CLI, the sweep's
workers): see :func:`awesopt.runtime.limit_blas_threads`.
"""

from awesopt.config import (
    ConfigError,
    Configuration,
    Numerics,
    System,
    load,
    load_preset,
    loads,
    preset_names,
)
from awesopt.errors import AwesoptWarning, DataError, InputError

#: The version, bumped whenever results change (CHANGELOG.md); the store key includes it.
__version__ = "0.3.0"

__all__ = ["AwesoptWarning", "ConfigError", "DataError", "InputError", "Configuration", "Numerics", "System", "load", "load_preset", "loads",
           "preset_names", "__version__"]
