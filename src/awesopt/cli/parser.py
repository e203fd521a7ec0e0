"""The command line's parser: the commands, their options, and the checks of each value as it
is parsed (a bad value is one line, before any work)."""

from __future__ import annotations

import argparse
import math

from awesopt import __version__
from awesopt.cli import commands
from awesopt.runtime import default_workers

#: Processes of a sweep: its two passes at once where there are two cores (the API's default).
DEFAULT_WORKERS = default_workers()


def _add_system_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--preset", metavar="NAME", help="a shipped preset (default: ap2)")
    group.add_argument("--config", metavar="FILE", help="a TOML configuration file")


def _add_numerics_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--intervals", type=int, metavar="N", help="collocation intervals")
    parser.add_argument("--degree", type=int, metavar="D", help="collocation degree")


def _number(value: str, kind: type = float):
    """``value`` as a ``kind`` (float or int), or the parser's one-line error."""
    try:
        return kind(value)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{value!r} is not a {'number' if kind is float else 'whole number'}") from None


def _wind(value: str) -> float:
    from awesopt.curve.grid import MAX_WIND_SPEED

    wind = _number(value)
    if not (0.0 <= wind <= MAX_WIND_SPEED):
        raise argparse.ArgumentTypeError(f"{wind:g} m/s is outside the allowed range 0 to "
                                         f"{MAX_WIND_SPEED:g} m/s")
    return wind


def _positive(value: str) -> float:
    number = _number(value)
    if not (math.isfinite(number) and number > 0):
        raise argparse.ArgumentTypeError(f"{value!r}: must be a finite number > 0")
    return number


def _at_least_one(value: str) -> int:
    number = _number(value, int)
    if number < 1:
        raise argparse.ArgumentTypeError(f"{value!r}: must be at least 1")
    return number


def _add_force_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--force", action="store_true",
                        help="into a folder of another run's results (another command or "
                             "configuration) or holding files of an output's name that no run "
                             "wrote: move those aside into superseded-<time>/ (nothing is "
                             "deleted) instead of refusing")


def _add_resource_options(parser: argparse.ArgumentParser, default_classes) -> None:
    parser.add_argument("--wind-class", nargs="+", metavar="CLASS", default=None,
                        help="IEC 61400-1 classes I, II, III (1A, 2A accepted; Rayleigh)"
                             + (f" (default: {' '.join(default_classes)})" if default_classes else ""))
    parser.add_argument("--mean-wind", type=float, metavar="V",
                        help="mean wind speed at the reference height [m/s]: overrides the classes' "
                             "means, or a Rayleigh distribution on its own")
    parser.add_argument("--class-mean-height", type=_positive, default=None, metavar="H",
                        help="height at which a class mean applies [m] (default: the reference "
                             "height, as the reference paper; IEC 61400-1 means hub height)")
    parser.add_argument("--weibull", nargs=2, type=float, metavar=("K", "A"),
                        help="a Weibull distribution, shape K and scale A [m/s]")
    parser.add_argument("--wind-data", metavar="FILE", help="measured wind speeds (CSV): fitted "
                        "by maximum likelihood, or used as measured (--wind-distribution)")
    parser.add_argument("--wind-distribution", choices=("weibull", "measured"), default="weibull",
                        help="--wind-data as a Weibull fit (default) or its own histogram")
    parser.add_argument("--wind-histogram", metavar="FILE", help="a measured histogram (CSV: bin "
                        "centre [m/s], frequency) at the reference height, used as it is")
    parser.add_argument("--wind-resource", metavar="FILE", help="an awesIO wind-resource file "
                        "(wind_resource_schema.yml, e.g. AWESPA's ERA5 profiles): assess solves "
                        "a power curve for each of its wind profiles, on Dask, and the site's "
                        "AEP by profile, direction and wind speed; aep reads it with awesIO "
                        "power curves (--power-curve FILE.yml), or as one distribution at the "
                        "reference height")
    parser.add_argument("--measurement-height", type=float, default=None, metavar="H",
                        help="height of the measured wind speeds [m] (default: the reference height)")
    parser.add_argument("--column", metavar="NAME", help="wind-speed column of --wind-data")
    parser.add_argument("--household-kwh", type=_positive, default=3500.0, metavar="E",
                        help="consumption per household [kWh per year] (default 3500)")
    parser.add_argument("--rated-power", type=_positive, metavar="P",
                        help="P_max of the capacity factor [W] (default: the curve's maximum)")


def _add_sweep_options(parser: argparse.ArgumentParser, out_default) -> None:
    parser.add_argument("--wind-speeds", nargs=3, type=float, metavar=("START", "STOP", "STEP"),
                        help="reference wind speeds of the power curve [m/s], solved exactly "
                             "(default: adaptive, 1 to 25 by 1 and the midpoints, down to 0.5 "
                             "m/s apart, where the AEP's interpolation needs them)")
    parser.add_argument("--out", default=out_default, required=out_default is None, metavar="DIR",
                        help="output folder" + (f" (default {out_default})" if out_default else ""))
    parser.add_argument("--workers", type=_at_least_one, default=DEFAULT_WORKERS,
                        help="processes that solve (the curve is the same for any number; "
                             f"default {DEFAULT_WORKERS}, the cores up to 2: a sweep has two "
                             "passes at a time)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="a running Dask scheduler (tcp://host:8786): the curve's solves "
                             "run on its workers, as many at once as the sweep has independent "
                             "solves (its cold starts, passes and branches), and --workers is "
                             "unused; the curve is the same")
    _add_numerics_options(parser)
    _add_force_option(parser)


def _add_cycle_command(sub) -> None:
    from awesopt.ocp.guess import GUESSES

    cycle = sub.add_parser("cycle", help="the power-optimal pumping cycle at one wind speed")
    _add_system_options(cycle)
    cycle.add_argument("--wind", type=_wind, required=True, metavar="W",
                       help="wind speed at the reference height [m/s]")
    cycle.add_argument("--out", required=True, metavar="DIR", help="output folder")
    cycle.add_argument("--guess", choices=list(GUESSES), metavar="NAME",
                       help="one cold start from this guess (" + ", ".join(GUESSES) + ") "
                            "instead of the curve's optima")
    cycle.add_argument("--curve", metavar="DIR",
                       help="start from the verified cycles of an earlier assess or power-curve "
                            "run of this system (its results folder); by default from the "
                            "curve shipped for the preset, if the system is a preset's")
    cycle.add_argument("--search", action="store_true",
                       help="run the family search (a cold start from every guess; minutes) "
                            "beside the curve's optima; without a curve it always runs")
    _add_numerics_options(cycle)
    cycle.add_argument("--workers", type=_at_least_one, default=DEFAULT_WORKERS, metavar="N",
                       help="processes of the search's starts, the same result for any number "
                            f"(default {DEFAULT_WORKERS})")
    cycle.add_argument("--no-plots", action="store_true", help="skip the figures")
    _add_force_option(cycle)
    cycle.set_defaults(func=commands.cycle_command)


def _add_validate_command(sub) -> None:
    validate = sub.add_parser("validate", help="the model against a measured flight (the AP2's "
                              "power cycle of 3 October 2017): checks, forces, prediction, the "
                              "optimum beside it")
    validate.add_argument("flight", metavar="FLIGHT.mat",
                          help="the flight data (the layout of validationDataFC114_1_v2_pc.mat)")
    _add_system_options(validate)
    validate.add_argument("--out", default="awesopt-validation", metavar="DIR",
                          help="output folder (default awesopt-validation)")
    validate.add_argument("--no-optimum", action="store_true",
                          help="skip the power-optimal cycle at the flight's wind")
    validate.add_argument("--workers", type=_at_least_one, default=1, metavar="N",
                          help="processes of the optimum's search, where it runs (default 1)")
    validate.add_argument("--no-plots", action="store_true", help="skip the figures")
    _add_force_option(validate)
    validate.set_defaults(func=commands.validate_command)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="awesopt",
        description="Viability assessment of rigid-wing pumping-mode airborne wind energy systems.")
    parser.add_argument("--version", action="version", version=f"awesopt {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    preset = sub.add_parser("preset", help="list, show or export the shipped presets")
    preset_sub = preset.add_subparsers(dest="action", required=True, metavar="ACTION")
    preset_sub.add_parser("list", help="list the presets").set_defaults(func=commands.preset_list_command)
    for action, text in (("show", "print a preset with its sources"),
                         ("export", "write a preset as TOML to standard output")):
        p = preset_sub.add_parser(action, help=text)
        p.add_argument("name")
        p.set_defaults(func=commands.preset_show_command)

    model = sub.add_parser("model", help="describe the dynamic model")
    model_sub = model.add_subparsers(dest="action", required=True, metavar="ACTION")
    info = model_sub.add_parser("info", help="states, controls, outputs and dimensions")
    _add_system_options(info)
    info.set_defaults(func=commands.model_info_command)

    cache = sub.add_parser("cache", help="the user's cache of solved points (folder: AWESOPT_CACHE, "
                                         "size: AWESOPT_CACHE_SIZE)")
    cache_sub = cache.add_subparsers(dest="action", required=True, metavar="ACTION")
    cache_sub.add_parser("info", help="where it is, its size, and the systems in it"
                         ).set_defaults(func=commands.cache_info_command)
    cache_sub.add_parser("clear", help="remove every store in it that no run holds"
                         ).set_defaults(func=commands.cache_clear_command)

    _add_cycle_command(sub)

    curve = sub.add_parser("power-curve", help="the power curve alone (resumable sweep)")
    _add_system_options(curve)
    _add_sweep_options(curve, None)
    curve.add_argument("--no-plots", action="store_true", help="skip the figure")
    curve.set_defaults(func=commands.power_curve_command)

    aep = sub.add_parser("aep", help="AEP and capacity factor of a saved power curve (any CSV)")
    aep.add_argument("--power-curve", required=True, metavar="FILE",
                     help="power_curve.csv of awesopt, two columns (wind speed, power_W/_kW/_MW), "
                          "or awesIO power curves (.yml, one per wind profile of the "
                          "--wind-resource)")
    _add_system_options(aep)
    _add_resource_options(aep, None)
    aep.set_defaults(func=commands.aep_command)

    assess = sub.add_parser("assess", help="the viability assessment: power curve, AEP, capacity "
                            "factor, households, report (default: AP2, classes 1A and 2A)")
    _add_system_options(assess)
    _add_resource_options(assess, ["I", "II"])
    _add_sweep_options(assess, "awesopt-results")
    assess.add_argument("--model", choices=("optimal-control", "quasi-steady"),
                        default="optimal-control",
                        help="optimal-control: verified 6-DOF optimal cycles (default, minutes); "
                        "quasi-steady: a quasi-steady estimate in seconds (massless wing, not "
                        "verified cycles; writes power_curve_quasi_steady.csv and "
                        "summary_quasi_steady.json)")
    assess.set_defaults(func=commands.assess_command)

    _add_validate_command(sub)

    study = sub.add_parser("study", help="a design, scaling or sensitivity study: a power curve "
                           "and AEP per case, the cases on Dask")
    study.add_argument("file", metavar="STUDY.toml", help="the study file (see examples/)")
    study.add_argument("--out", required=True, metavar="DIR", help="output folder (a rerun "
                       "solves nothing that is done)")
    study.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler, "
                       "tcp://host:8786 (default: a local cluster)")
    study.add_argument("--workers", type=_at_least_one, default=None, metavar="N",
                       help="worker processes of the local cluster (default: one per core)")
    study.add_argument("--dashboard", metavar="ADDRESS", default=None,
                       help="where the local cluster's Dask dashboard listens (default "
                            "127.0.0.1 on a free port, this machine only; :8787 opens it to "
                            "the network, unauthenticated)")
    study.add_argument("--max-cases", type=_at_least_one, default=None, metavar="N",
                       help="run a study of more cases than the limit (default 200)")
    _add_force_option(study)
    study.set_defaults(func=commands.study_command)
    return parser
