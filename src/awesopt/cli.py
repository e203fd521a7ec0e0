"""Command line: a thin layer over the public API.

Every user mistake (bad configuration, bad option, unreadable file) prints one clear message and
exits with status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import math
import os
import sys
import tempfile
import warnings
from pathlib import Path

from awesopt import __version__
from awesopt import config as cfg
from awesopt.errors import AwesoptWarning, InputError
from awesopt.model.units import KWH, MWH
from awesopt.runtime import (
    Interrupted,
    abandoned,
    default_workers,
    interrupts_raise,
    limit_blas_threads,
)

#: Processes of a sweep: its two passes at once where there are two cores (the API's default).
DEFAULT_WORKERS = default_workers()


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
    from awesopt.curve.grid import MAX_WIND_SPEED

    try:
        wind = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{value!r} is not a number") from None
    if not (0.0 <= wind <= MAX_WIND_SPEED):
        raise argparse.ArgumentTypeError(f"{wind:g} m/s is outside the allowed range 0 to "
                                         f"{MAX_WIND_SPEED:g} m/s")
    return wind


def _positive(value: str) -> float:
    try:
        number = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{value!r} is not a number") from None
    if not (math.isfinite(number) and number > 0):
        raise argparse.ArgumentTypeError(f"{value!r}: must be a finite number > 0")
    return number


def _at_least_one(value: str) -> int:
    try:
        number = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{value!r} is not a whole number") from None
    if number < 1:
        raise argparse.ArgumentTypeError(f"{value!r}: must be at least 1")
    return number


def _output_folder(path: str) -> Path:
    """The --out folder, created and proved writable before any work is done."""
    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"--out {folder}: is a file, not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise UsageError(f"--out {folder}: cannot write there ({exc.strerror})") from None
    return folder


def _results(args, kind: str, configuration: cfg.Configuration):
    """The --out folder as this run's results folder, to be entered before any expensive work:
    locked, refused when it holds another run's results (unless --force moves them aside)."""
    from awesopt.outputs.write import open_results

    return open_results(_output_folder(args.out), kind, configuration,
                        force=getattr(args, "force", False))


def _add_force_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--force", action="store_true",
                        help="into a folder of another run's results (another command or "
                             "configuration) or holding files of an output's name that no run "
                             "wrote: move those aside into superseded-<time>/ (nothing is "
                             "deleted) instead of refusing")


# ------------------------------------------------------------------------------------------------
def _preset_list(args) -> None:
    for name in cfg.preset_names():
        print(f"{name:<16} {cfg.load_preset(name).description}")


def _preset_show(args) -> None:
    print(cfg.preset_text(args.name), end="")


def _model_info(args) -> None:
    from awesopt.model.dynamics import TetheredAircraft
    from awesopt.model.variables import dimensions

    configuration = _configuration(args)
    model = TetheredAircraft(configuration.system)
    dims = dimensions()
    print(f"{configuration.name}: {configuration.description}")
    print(f"aerodynamic model: {configuration.system.aerodynamics.model}")
    print("dimensions: " + ", ".join(f"{k} {v}" for k, v in dims.items()))
    print(model.describe())


def _cycle(args) -> None:
    from awesopt.cycle.seeds import folder_seeds, shipped_seeds
    from awesopt.model.feasibility import infeasibility

    configuration = _numerics_configuration(args)
    reason = infeasibility(configuration.system, args.wind)
    if reason is not None:
        raise SolveFailure(reason)
    seeds = None
    if args.guess is None:
        seeds = (folder_seeds(args.curve, configuration) if args.curve
                 else shipped_seeds(configuration))
    with _results(args, "cycle", configuration) as folder:
        _solve_and_write_cycle(args, configuration, seeds, folder)


def _solve_and_write_cycle(args, configuration, seeds, folder) -> None:
    """``awesopt cycle`` in its held results folder."""
    from awesopt.cycle.serialization import summary_table
    from awesopt.cycle.multistart import DESCENT, solve_cycle
    from awesopt.ocp.guess import GUESSES
    from awesopt.outputs.write import write_cycle

    grid = (f"{configuration.numerics.intervals} intervals, degree "
            f"{configuration.numerics.degree}")
    starts = seeds.neighbours(args.wind) if seeds is not None else []
    if starts:
        print(f"solving the power-optimal cycle of {configuration.name} at w_ref = {args.wind:g} "
              f"m/s ({grid}) from the optima at "
              + " and ".join(f"{s.wind_speed_reference:g}" for s in starts)
              + f" m/s of {seeds.source}"
              + ("; and the family search" if args.search else
                 " (--search: the family search too)"), file=sys.stderr)
    if args.search or not starts:
        guesses = [args.guess] if args.guess else list(GUESSES)
        print(f"{'and' if starts else 'solving the power-optimal cycle of ' + configuration.name}"
              f" at w_ref = {args.wind:g} m/s ({grid}), cold from {len(guesses)} "
              f"guess{'es' if len(guesses) > 1 else ''}: " + ", ".join(guesses)
              + (f"; and the {DESCENT[0]} at {DESCENT[1]:g} m/s continued down"
                 if not args.guess and args.wind < DESCENT[1] else ""), file=sys.stderr)

    def report(name, result):
        power = f"{result.average_power / 1e3:.2f} kW " if result.status != "failed" else ""
        print(f"  {name:<12} {power}{result.status} ({result.solve_time:.0f} s)", file=sys.stderr)

    result = solve_cycle(configuration, args.wind, guess=args.guess, progress=report,
                         workers=args.workers, seeds=seeds or False, search=args.search)
    print(summary_table(result))
    paths = write_cycle(result, folder, configuration, not args.no_plots)
    print("wrote " + ", ".join(str(p) for p in paths), file=sys.stderr)
    if not result.verified:
        raise SolveFailure(f"the cycle at {args.wind:g} m/s is {result.status}: {result.message}"
                           + ("; " + "; ".join(result.checks.failures) if result.checks else ""))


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
                        "(wind_resource_schema.yml) at the reference height")
    parser.add_argument("--measurement-height", type=float, default=None, metavar="H",
                        help="height of the measured wind speeds [m] (default: the reference height)")
    parser.add_argument("--column", metavar="NAME", help="wind-speed column of --wind-data")
    parser.add_argument("--household-kwh", type=_positive, default=3500.0, metavar="E",
                        help="consumption per household [kWh per year] (default 3500)")
    parser.add_argument("--rated-power", type=_positive, metavar="P",
                        help="P_max of the capacity factor [W] (default: the curve's maximum)")


def _resources(args, site, default_classes):
    from awesopt.energy import wind_resource as wr

    resources = []
    classes = args.wind_class
    measured = (args.weibull, args.wind_data, args.wind_histogram, args.wind_resource)
    if classes is None and args.mean_wind is None and all(m is None for m in measured):
        classes = default_classes
    for name in classes or []:
        resources.append(wr.iec_class(name, args.mean_wind, args.class_mean_height, site))
    if args.mean_wind is not None and not classes:
        resources.append(wr.rayleigh(args.mean_wind))
    if args.weibull is not None:
        resources.append(wr.weibull(*args.weibull))
    if args.wind_data is not None:
        height = args.measurement_height if args.measurement_height is not None else site.reference_height
        resources.append(wr.from_measurements(args.wind_data, height, site, args.column,
                                              args.wind_distribution))
    if args.wind_histogram is not None:
        resources.append(wr.read_histogram(args.wind_histogram))
    if args.wind_resource is not None:
        from awesopt.energy.site import read_awesio

        resources.append(read_awesio(args.wind_resource, site))
    if not resources:
        raise UsageError("no wind resource: give --wind-class, --mean-wind, --weibull, --wind-data, "
                         "--wind-histogram or --wind-resource")
    return resources


def _wind_speeds(args):
    from awesopt.curve.grid import grid_from_range

    if args.wind_speeds is None:
        return None
    start, stop, step = args.wind_speeds
    try:
        return grid_from_range(start, stop, step)
    except InputError as exc:
        raise UsageError(f"--wind-speeds {start:g} {stop:g} {step:g}: {exc}") from None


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


@contextlib.contextmanager
def _sweep_executor(args):
    """The executor of a sweep's solves: None (this machine's processes, ``--workers``), or
    with ``--scheduler`` that Dask cluster's, for the duration of the block."""
    if not args.scheduler:
        yield None
        return
    from awesopt.curve.execution import dask_client

    client, _ = dask_client(args.scheduler)
    try:
        print(f"solving on the Dask cluster at {args.scheduler} "
              f"({len(client.scheduler_info()['workers'])} workers now)", file=sys.stderr)
        yield client.get_executor(pure=False)
    finally:
        client.close()


def _rated(curve) -> str:
    """The rated power said as what it is: the curve's maximum, where it lies, and where 99 % of
    it is first reached (the rated wind speed)."""
    return (f"maximum (rated) power {curve.rated_power / 1e3:.2f} kW at "
            f"{curve.peak_wind_speed:.1f} m/s, 99 % of it from {curve.rated_wind_speed:.1f} m/s")


def _print_sweep(curve) -> None:
    """Seconds per phase of the sweep, and the families its search found."""
    meta = curve.meta
    print("sweep: " + ", ".join(f"{name} {seconds:.0f} s" for name, seconds in meta.phases_s.items())
          + f" ({meta.consistency_rounds} consistency rounds)")
    for row in meta.families:
        text = (f"{row.average_power_electrical / 1e3:6.2f} kW" if row.status == "verified"
                else f"{row.status:>9}")
        print(f"  family {row.family:<24} {text}, {row.strokes} stroke(s), winding "
              f"{row.winding:+d}, tether {row.tether_length_min:.0f}-"
              f"{row.tether_length_max:.0f} m; followed by {row.curve_points} points")


def _print_yields(yields) -> None:
    print(f"{'wind resource':<52} {'AEP [MWh]':>10} {'+-interp.':>9} {'bins [MWh]':>10} "
          f"{'c_f [%]':>8} {'P_max [kW]':>10} {'households':>10}")
    for y in yields:
        print(f"{y.resource.name:<52} {y.annual_energy / MWH:10.2f} "
              f"{y.interpolation_error / MWH:9.2f} {y.annual_energy_bins / MWH:10.2f} "
              f"{100 * y.capacity_factor:8.1f} {y.rated_power / 1e3:10.2f} {int(y.households):10d}")


def _power_curve(args) -> None:
    from awesopt.energy.assessment import power_curve
    from awesopt.outputs.progress import progress_display
    from awesopt.outputs.write import write_power_curve

    configuration = _numerics_configuration(args)
    speeds = _wind_speeds(args)
    with _results(args, "power-curve", configuration) as folder:
        display = progress_display(sys.stderr)
        try:
            with _sweep_executor(args) as executor:
                curve = power_curve(configuration, speeds, store=folder.path / "points",
                                    progress=display, workers=args.workers, executor=executor)
        finally:
            display.close()
        write_power_curve(curve, folder, configuration, not args.no_plots)
    out = folder.path
    print(f"wrote {out / 'power_curve.csv'}", file=sys.stderr)
    counts = curve.status_counts
    if counts["verified"] == 0:
        raise SolveFailure(f"no verified cycle at any of the {len(curve.points)} wind speeds; the "
                           f"reasons are in {out / 'power_curve.csv'}")
    print(f"cut-in {curve.cut_in:.2f} m/s, {_rated(curve)}, cut-out {curve.cut_out:.1f} m/s")
    _print_sweep(curve)


def _aep(args) -> None:
    from awesopt.curve.csv_reader import read_power_curve
    from awesopt.energy.aep import energy_yield

    if Path(args.power_curve).suffix in (".yml", ".yaml"):
        return _aep_of_profiles(args)
    configuration = _configuration(args)
    resources = _resources(args, configuration.system.site, None)
    w, p = read_power_curve(args.power_curve)
    _print_yields([energy_yield(w, p, r, args.rated_power, args.household_kwh * KWH)
                   for r in resources])


def _aep_of_profiles(args) -> None:
    """``awesopt aep --power-curve FILE.yml --wind-resource FILE.yml``: awesIO power curves, one
    per wind profile, at an awesIO site: the AEP in total, by profile and by direction."""
    from awesopt.energy.site import read_power_curves, read_profiled_resource, site_yield

    if args.wind_resource is None:
        raise UsageError("--power-curve of awesIO power curves (one per wind profile): give the "
                         "site as --wind-resource FILE.yml (awesIO), whose profiles they are")
    height, curves = read_power_curves(args.power_curve)
    resource = read_profiled_resource(args.wind_resource)
    if height is not None and abs(height - resource.reference_height) > 1e-9:
        raise UsageError(f"--power-curve {args.power_curve}: its reference height is {height:g} "
                         f"m, the wind resource's {resource.reference_height:g} m")
    result = site_yield(curves, resource)
    print(f"{'profile':<10} {'probability':>11} {'AEP [MWh]':>10}")
    for i, (profile, energy) in enumerate(result.by_profile.items()):
        print(f"{profile:<10} {resource.weight(i):11.4f} {energy / MWH:10.2f}")
    print(f"{'total':<10} {1.0:11.4f} {result.total / MWH:10.2f}")
    edges = result.direction_edges
    print("by direction [MWh]: " + ", ".join(
        f"{a:g}-{b:g} deg {e / MWH:.2f}" for a, b, e in zip(edges[:-1], edges[1:],
                                                           result.by_direction)))


def _assess(args) -> None:
    from awesopt.energy.aep import check_household_energy
    from awesopt.energy.assessment import assess
    from awesopt.outputs.progress import progress_display
    from awesopt.outputs.write import write_assessment

    configuration = _numerics_configuration(args)
    from awesopt.energy.wind_resource import DEFAULT_CLASSES

    resources = _resources(args, configuration.system.site, DEFAULT_CLASSES)
    check_household_energy(args.household_kwh * KWH)
    speeds = _wind_speeds(args)
    if args.model == "quasi-steady":
        if args.scheduler:
            raise UsageError("--scheduler: the quasi-steady model runs in this process "
                             "(seconds); a cluster serves the optimal-control curve")
        with _results(args, "quasi-steady", configuration) as folder:
            return _assess_quasi_steady(args, configuration, resources, speeds, folder)
    with _results(args, "assess", configuration) as folder:
        out = folder.path
        display = progress_display(sys.stderr)
        try:
            with _sweep_executor(args) as executor:
                print(f"assessing {configuration.name}: power curve, then AEP for "
                      + "; ".join(r.name for r in resources), file=sys.stderr)
                study = assess(configuration, resources, store=out / "points",
                               wind_speeds=speeds, progress=display,
                               rated_power=args.rated_power,
                               household_energy=args.household_kwh * KWH, workers=args.workers,
                               executor=executor)
        finally:
            display.close()
        write_assessment(study, folder)
    if study.problem:
        raise SolveFailure(f"no energy yield: {study.problem}; the points and their reasons are "
                           f"in {out / 'power_curve.csv'} and {out / 'report.html'}")
    pc = study.power_curve
    print(f"cut-in {pc.cut_in:.2f} m/s, power at 10 m/s {study.summary()['power_at_10_m_s_W'] / 1e3:.2f} kW, "
          f"{_rated(pc)}, cut-out {pc.cut_out:.1f} m/s"
          + (f" (interpolated across {', '.join(f'{w:g}' for w in pc.gaps)} m/s: not verified)"
             if pc.gaps else ""))
    _print_sweep(pc)
    span = study.quasi_steady_range()
    if span is not None:
        (low_w, low), (high_w, high) = span
        print(f"power / quasi-steady: {low:.2f} at {low_w:g} m/s to {high:.2f} at {high_w:g} m/s "
              "(points over P_max / 4; each in the report)")
    _print_yields(study.yields)
    print(f"report: {Path(args.out) / 'report.html'}")


def _assess_quasi_steady(args, configuration, resources, speeds, folder) -> None:
    """``awesopt assess --model quasi-steady``: the quasi-steady curve and its yields."""
    import time

    from awesopt.energy.quasi_steady import assess_quasi_steady
    from awesopt.outputs.write import write_quasi_steady

    start = time.perf_counter()
    print(f"assessing {configuration.name} with the quasi-steady model (an estimate: massless "
          "wing, no gravity, no transitions; not verified cycles)", file=sys.stderr)
    result = assess_quasi_steady(configuration, resources, speeds, rated_power=args.rated_power,
                                 household_energy=args.household_kwh * KWH)
    paths = write_quasi_steady(result, folder)
    if result.problem:
        raise SolveFailure(f"no energy yield: {result.problem}; see {paths[0]}")
    w, p = result.curve()
    best = max(range(len(p)), key=lambda i: p[i])
    print(f"quasi-steady: net power from {w[p > 0][0]:g} m/s, maximum {p[best] / 1e3:.2f} kW at "
          f"{w[best]:g} m/s, last cycle at {w[-1]:g} m/s ({time.perf_counter() - start:.1f} s)")
    _print_yields(result.yields)
    print("wrote " + ", ".join(str(p) for p in paths[:2]))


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
    cycle.set_defaults(func=_cycle)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="awesopt",
        description="Viability assessment of rigid-wing pumping-mode airborne wind energy systems.")
    parser.add_argument("--version", action="version", version=f"awesopt {__version__}")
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

    _add_cycle_command(sub)

    curve = sub.add_parser("power-curve", help="the power curve alone (resumable sweep)")
    _add_system_options(curve)
    _add_sweep_options(curve, None)
    curve.add_argument("--no-plots", action="store_true", help="skip the figure")
    curve.set_defaults(func=_power_curve)

    aep = sub.add_parser("aep", help="AEP and capacity factor of a saved power curve (any CSV)")
    aep.add_argument("--power-curve", required=True, metavar="FILE",
                     help="power_curve.csv of awesopt, two columns (wind speed, power_W/_kW/_MW), "
                          "or awesIO power curves (.yml, one per wind profile of the "
                          "--wind-resource)")
    _add_system_options(aep)
    _add_resource_options(aep, None)
    aep.set_defaults(func=_aep)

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
    assess.set_defaults(func=_assess)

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
    study.set_defaults(func=_study)
    return parser


def _study(args) -> None:
    from awesopt import study as study_module
    from awesopt.outputs.write import run_study

    spec = study_module.load(args.file, args.max_cases or study_module.MAX_CASES)
    # every case validated before any work
    with _results(args, "study", spec.cases[0].configuration) as folder:
        out = folder.path
        try:
            result = run_study(spec, folder, scheduler=args.scheduler, workers=args.workers,
                               dashboard=args.dashboard or study_module.DASHBOARD_ADDRESS)
        except study_module.StudyIncomplete as exc:
            raise SolveFailure(str(exc)) from None
    table = result.table
    aep = [c for c in table.columns if c.startswith("aep_")]
    for _, row in table.iterrows():
        print(f"{row['case']:<48} " + "  ".join(f"{c[4:-4]} {row[c]:7.2f} MWh" for c in aep)
              + f"  rated {row['rated_power_W'] / 1e3:6.2f} kW")
    print(f"study: {out / 'study.csv'}, {out / 'study.html'}")


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """awesopt's own warnings as one line each, ``awesopt: warning: ...``; others as usual."""
    if issubclass(category, AwesoptWarning):
        print(f"awesopt: warning: {message}", file=sys.stderr)
    else:
        _default_show_warning(message, category, filename, lineno, file, line)


_default_show_warning = warnings.showwarning


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``awesopt`` command."""
    limit_blas_threads()
    # from the first step: a Ctrl-C while the parser's imports load is one line too
    return _run(lambda: build_parser().parse_args(argv))


#: What to do about a file-system error, by errno (the message names the path and the error).
FILE_SYSTEM_ADVICE = {
    errno.ENOSPC: "free some space, then rerun the same command to resume",
    errno.EDQUOT: "free some space, then rerun the same command to resume",
    errno.EROFS: "the file system is read-only: choose another --out",
    errno.EACCES: "make it writable or choose another --out",
    errno.EPERM: "make it writable or choose another --out",
    errno.ENOENT: "it was removed while awesopt ran: rerun the same command to resume",
}


def _file_system_message(exc: OSError) -> str:
    """One line for a file-system error: the path, the error, what to do (a file awesopt
    refuses to read is not a reason to resume; a dangling link is not a removed file)."""
    from awesopt.files import NotARegularFile

    where = exc.filename if exc.filename is not None else "a file"
    advice = FILE_SYSTEM_ADVICE.get(exc.errno, "rerun the same command to resume")
    if isinstance(exc, NotARegularFile):
        advice = "move it out of the way, or point awesopt to another file or folder"
    elif exc.errno == errno.ENOENT and exc.filename is not None and os.path.islink(exc.filename):
        advice = (f"a symbolic link to {os.readlink(exc.filename)}, which does not exist: "
                  "remove the link or restore its target")
    return f"{where}: {exc.strerror or exc}; {advice}"


def _run(parse) -> int:
    """Parse the command line (``parse()``) and run its command; map each kind of failure to
    its exit status and one line."""
    try:
        with interrupts_raise(), warnings.catch_warnings():
            args = parse()
            warnings.showwarning = _show_warning
            warnings.simplefilter("always", AwesoptWarning)
            args.func(args)
    except (InputError, UsageError) as exc:
        print(f"awesopt: error: {exc}", file=sys.stderr)
        return 2
    except SolveFailure as exc:
        print(f"awesopt: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:                  # Interrupted (SIGINT, SIGTERM) included
        print("awesopt: interrupted; rerun the same command to resume", file=sys.stderr)
        return exc.exit_status if isinstance(exc, Interrupted) else 130
    except OSError as exc:                            # disk full, read-only, removed folder
        print(f"awesopt: error: {_file_system_message(exc)}", file=sys.stderr)
        return 2
    return 0


def entry() -> None:
    """The ``awesopt`` command: :func:`main`, then the process's exit with its status. After an
    interrupt during a solver's build, which goes on in a helper thread, the process leaves at
    once (``os._exit``, its output flushed) instead of waiting seconds for the build or
    tearing the interpreter down under it."""
    status = main()
    if abandoned():
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    sys.exit(status)


if __name__ == "__main__":
    entry()
