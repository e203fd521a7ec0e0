"""Command line: a thin layer over the public API.

Every user mistake (bad configuration, bad option, unreadable file) prints one clear message and
exits with status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import sys

from awesopt import config as cfg


class UsageError(Exception):
    """A mistake in the command line (reported without a traceback)."""


class SolveFailure(Exception):
    """A computation that ran but gave no trustworthy result (exit status 1)."""


def _configuration(args) -> cfg.Configuration:
    """The configuration named by --config FILE or --preset NAME (default ap2)."""
    if getattr(args, "config", None):
        return cfg.load(args.config)
    return cfg.load_preset(getattr(args, "preset", None) or "ap2")


def _add_system_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--preset", metavar="NAME", help="a shipped preset (default: ap2)")
    group.add_argument("--config", metavar="FILE", help="a TOML configuration file")


def _add_numerics_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--intervals", type=int, metavar="N", help="collocation intervals")
    parser.add_argument("--degree", type=int, metavar="D", help="collocation degree")


def _numerics_configuration(args) -> cfg.Configuration:
    """The configuration with the command line's grid options applied (validated)."""
    configuration = _configuration(args)
    changes = {k: getattr(args, k) for k in ("intervals", "degree") if getattr(args, k) is not None}
    return cfg.replace(configuration, numerics=changes) if changes else configuration


def _wind(value: str) -> float:
    try:
        wind = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{value!r} is not a number") from None
    if not (0.0 <= wind <= 60.0):
        raise argparse.ArgumentTypeError(f"{wind:g} m/s is outside the allowed range 0 to 60 m/s")
    return wind


# ------------------------------------------------------------------------------------------------
def _preset_list(args) -> None:
    for name in cfg.preset_names():
        print(f"{name:<16} {cfg.load_preset(name).description}")


def _preset_show(args) -> None:
    print(cfg.preset_text(args.name), end="")


def _model_info(args) -> None:
    from awesopt.dynamics import TetheredAircraft

    configuration = _configuration(args)
    model = TetheredAircraft(configuration.system)
    dims = model.dimensions
    print(f"{configuration.name}: {configuration.description}")
    print(f"aerodynamic model: {configuration.system.aerodynamics.model}")
    print("dimensions: " + ", ".join(f"{k} {v}" for k, v in dims.items()))
    print(model.describe())


def _cycle(args) -> None:
    from awesopt.cycle import solve_cycle
    from awesopt.io import save_cycle, summary_table

    configuration = _numerics_configuration(args)
    print(f"solving the power-optimal cycle of {configuration.name} at w_ref = {args.wind:g} m/s "
          f"({configuration.numerics.intervals} intervals, degree {configuration.numerics.degree})",
          file=sys.stderr)
    result = solve_cycle(configuration, args.wind)
    print(summary_table(result))
    paths = list(save_cycle(result, args.out))
    if not args.no_plots:
        from awesopt.plots import save_cycle_figures

        paths += save_cycle_figures(result, args.out)
    print("wrote " + ", ".join(str(p) for p in paths), file=sys.stderr)
    if not result.verified:
        raise SolveFailure(f"the cycle at {args.wind:g} m/s is {result.status}: {result.message}"
                           + ("; " + "; ".join(result.checks.failures) if result.checks else ""))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="awesopt",
        description="Viability assessment of rigid-wing pumping-mode airborne wind energy systems.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    preset = sub.add_parser("preset", help="list, show or export the shipped presets")
    preset_sub = preset.add_subparsers(dest="action", required=True, metavar="ACTION")
    preset_sub.add_parser("list", help="list the presets").set_defaults(func=_preset_list)
    for action, text in (("show", "print a preset with its sources"),
                         ("export", "write a preset as TOML to standard output")):
        p = preset_sub.add_parser(action, help=text)
        p.add_argument("name")
        p.set_defaults(func=_preset_show)

    model = sub.add_parser("model", help="describe the dynamic model")
    model_sub = model.add_subparsers(dest="action", required=True, metavar="ACTION")
    info = model_sub.add_parser("info", help="states, controls, outputs and dimensions")
    _add_system_options(info)
    info.set_defaults(func=_model_info)

    cycle = sub.add_parser("cycle", help="the power-optimal pumping cycle at one wind speed")
    _add_system_options(cycle)
    cycle.add_argument("--wind", type=_wind, required=True, metavar="W",
                       help="wind speed at the reference height [m/s]")
    cycle.add_argument("--out", required=True, metavar="DIR", help="output folder")
    _add_numerics_options(cycle)
    cycle.add_argument("--no-plots", action="store_true", help="skip the figures")
    cycle.set_defaults(func=_cycle)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``awesopt`` command."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        args.func(args)
    except (cfg.ConfigError, UsageError) as exc:
        print(f"awesopt: error: {exc}", file=sys.stderr)
        return 2
    except SolveFailure as exc:
        print(f"awesopt: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("awesopt: interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
