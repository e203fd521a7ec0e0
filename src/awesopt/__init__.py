"""awesopt: viability assessment of rigid-wing pumping-mode airborne wind energy systems.

The public API, by layer (README, Architecture)::

    load_preset, load, loads, Configuration, System, Numerics    the configuration
    solve_cycle, CycleSolver, CycleResult                         one cycle
    sweep, SweepPolicy, PowerCurve, read_power_curve              the power curve
    assess, power_curve, Assessment, energy_yield, iec_class, weibull   energy
    write_assessment                                              outputs

The names of the layers above the configuration are imported on first use, so that importing
awesopt (to read a power curve, say) does not load CasADi. Importing the package changes
nothing in the process: no environment variable, no CasADi option, no matplotlib backend. What
a process should set is set by its entry point (the CLI, the sweep's workers): see
:func:`awesopt.runtime.limit_blas_threads`.
"""

import importlib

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

#: The version, bumped whenever results or the API change (CHANGELOG.md); the store key
#: includes it.
__version__ = "0.16.1"

#: The public names of the layers above the configuration -> the module that defines each.
_LAZY = {
    "solve_cycle": "awesopt.cycle.multistart", "CycleSolver": "awesopt.cycle.solver",
    "CycleResult": "awesopt.cycle.result", "NoCycleExists": "awesopt.model.feasibility",
    "sweep": "awesopt.curve.sweep", "SweepPolicy": "awesopt.curve.policy",
    "PowerCurve": "awesopt.curve.power_curve", "read_power_curve": "awesopt.curve.csv_reader",
    "assess": "awesopt.energy.assessment", "Assessment": "awesopt.energy.assessment",
    "power_curve": "awesopt.energy.assessment",
    "energy_yield": "awesopt.energy.aep", "iec_class": "awesopt.energy.wind_resource",
    "weibull": "awesopt.energy.wind_resource", "write_assessment": "awesopt.outputs.write",
}

__all__ = ["AwesoptWarning", "ConfigError", "Configuration", "DataError", "InputError",
           "Numerics", "System", "__version__", "load", "load_preset", "loads", "preset_names",
           *_LAZY]


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'awesopt' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
