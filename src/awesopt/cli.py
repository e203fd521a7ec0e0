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


def _configuration(args) -> cfg.Configuration:
    """The configuration named by --config FILE or --preset NAME (default ap2)."""
    if getattr(args, "config", None):
        return cfg.load(args.config)
    return cfg.load_preset(getattr(args, "preset", None) or "ap2")


def _add_system_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--preset", metavar="NAME", help="a shipped preset (default: ap2)")
    group.add_argument("--config", metavar="FILE", help="a TOML configuration file")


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
    except KeyboardInterrupt:
        print("awesopt: interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
