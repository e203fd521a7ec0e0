"""The commands: each reads its inputs, checks them, runs the public API and prints what it
found; no domain computation lives here (the API's records say what is printed)."""

from __future__ import annotations

import contextlib
import sys
import tempfile
from pathlib import Path

from awesopt import config as cfg
from awesopt.cli.console import (
    print_profile_yields,
    print_sweep,
    print_yields,
    rated_power_text,
)
from awesopt.cli.exits import SolveFailure, UsageError
from awesopt.errors import InputError
from awesopt.model.units import KWH


def _configuration(args) -> cfg.Configuration:
    """The configuration named by --config FILE or --preset NAME (default ap2)."""
    if getattr(args, "config", None):
        return cfg.load(args.config)
    return cfg.load_preset(getattr(args, "preset", None) or "ap2")


def _numerics_configuration(args) -> cfg.Configuration:
    """The configuration with the command line's grid options applied (validated)."""
    configuration = _configuration(args)
    changes = {k: getattr(args, k) for k in ("intervals", "degree") if getattr(args, k) is not None}
    return cfg.replace(configuration, numerics=changes) if changes else configuration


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


def preset_list_command(args) -> None:
    for name in cfg.preset_names():
        print(f"{name:<16} {cfg.load_preset(name).description}")


def preset_show_command(args) -> None:
    print(cfg.preset_text(args.name), end="")


def cache_info_command(args) -> None:
    from awesopt.curve import cache

    print(cache.describe(cache.cache_folder()))


def cache_clear_command(args) -> None:
    from awesopt.curve import cache

    folder = cache.cache_folder()
    if folder is None:
        print(cache.describe(folder))
        return
    found = cache.stores(folder)
    kept = [s for s in found if not cache.remove(s)]
    freed = sum(s.size for s in found if s not in kept)
    print(f"{folder}: removed {len(found) - len(kept)} store(s), {cache.size_text(freed)}"
          + (f"; {len(kept)} in use by a run, kept" if kept else ""))


def model_info_command(args) -> None:
    from awesopt.model.dynamics import TetheredAircraft
    from awesopt.model.variables import dimensions

    configuration = _configuration(args)
    model = TetheredAircraft(configuration.system)
    dims = dimensions()
    print(f"{configuration.name}: {configuration.description}")
    print(f"aerodynamic model: {configuration.system.aerodynamics.model}")
    print("dimensions: " + ", ".join(f"{k} {v}" for k, v in dims.items()))
    print(model.describe())


def cycle_command(args) -> None:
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
    from awesopt.cycle.multistart import DESCENT, solve_cycle
    from awesopt.cycle.serialization import summary_table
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


def power_curve_command(args) -> None:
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
    print(f"cut-in {curve.cut_in:.2f} m/s, {rated_power_text(curve)}, cut-out {curve.cut_out:.1f} m/s")
    print_sweep(curve)


def aep_command(args) -> None:
    from awesopt.curve.csv_reader import read_power_curve
    from awesopt.energy.aep import energy_yield

    if Path(args.power_curve).suffix in (".yml", ".yaml"):
        return _aep_of_profiles(args)
    configuration = _configuration(args)
    resources = _resources(args, configuration.system.site, None)
    w, p = read_power_curve(args.power_curve)
    print_yields([energy_yield(w, p, r, args.rated_power, args.household_kwh * KWH)
                   for r in resources])


def _aep_of_profiles(args) -> None:
    """``awesopt aep --power-curve FILE.yml --wind-resource FILE.yml``: awesIO power curves, one
    per wind profile, at an awesIO site: the AEP in total, by profile and by direction."""
    from awesopt.energy.site import (
        read_power_curves,
        read_profiled_resource,
        site_yield,
    )

    if args.wind_resource is None:
        raise UsageError("--power-curve of awesIO power curves (one per wind profile): give the "
                         "site as --wind-resource FILE.yml (awesIO), whose profiles they are")
    height, curves = read_power_curves(args.power_curve)
    resource = read_profiled_resource(args.wind_resource)
    if height is not None and abs(height - resource.reference_height) > 1e-9:
        raise UsageError(f"--power-curve {args.power_curve}: its reference height is {height:g} "
                         f"m, the wind resource's {resource.reference_height:g} m")
    print_profile_yields(site_yield(curves, resource), resource)


def assess_command(args) -> None:
    from awesopt.energy.aep import check_household_energy
    from awesopt.energy.assessment import assess
    from awesopt.outputs.progress import progress_display
    from awesopt.outputs.write import write_assessment

    configuration = _numerics_configuration(args)
    from awesopt.energy.wind_resource import DEFAULT_CLASSES

    if args.wind_resource is not None and args.model == "optimal-control":
        return _assess_site(args, configuration)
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
    print(f"cut-in {pc.cut_in:.2f} m/s, power at 10 m/s {study.summary().power_at_10_m_s / 1e3:.2f} kW, "
          f"{rated_power_text(pc)}, cut-out {pc.cut_out:.1f} m/s"
          + (f" (interpolated across {', '.join(f'{w:g}' for w in pc.gaps)} m/s: not verified)"
             if pc.gaps else ""))
    print_sweep(pc)
    span = study.quasi_steady_range()
    if span is not None:
        (low_w, low), (high_w, high) = span
        print(f"power / quasi-steady: {low:.2f} at {low_w:g} m/s to {high:.2f} at {high_w:g} m/s "
              "(points over P_max / 4; each in the report)")
    print_yields(study.yields)
    print(f"report: {Path(args.out) / 'report.html'}")


def _assess_site(args, configuration) -> None:
    """``awesopt assess --wind-resource FILE.yml``: a power curve per wind profile of the awesIO
    site, the profiles on Dask (the first from its own search, the others from its cycles), and
    the site's annual energy by profile, direction and wind speed."""
    from awesopt import study as study_module
    from awesopt.energy.site import read_profiled_resource
    from awesopt.outputs.site import run_site
    from awesopt.study.site import site_study, site_wind_speeds

    others = [name for name, value in (("--wind-class", args.wind_class),
                                       ("--mean-wind", args.mean_wind),
                                       ("--weibull", args.weibull), ("--wind-data", args.wind_data),
                                       ("--wind-histogram", args.wind_histogram))
              if value is not None]
    if others:
        raise UsageError(f"--wind-resource: a site's own wind (its profiles and their "
                         f"probabilities); {', '.join(others)} cannot be added to it")
    resource = read_profiled_resource(args.wind_resource)
    speeds = _wind_speeds(args)
    study = site_study(configuration, resource, speeds if speeds is not None
                       else site_wind_speeds(resource))
    print(f"assessing {configuration.name} at the site {resource.name}: a power curve for each "
          f"of its {len(resource.profiles)} wind profiles at {resource.reference_height:g} m, "
          "then the AEP", file=sys.stderr)
    try:
        with _results(args, "site", study.cases[0].configuration) as folder:
            site = run_site(study, resource, folder, scheduler=args.scheduler,
                            workers=args.workers)
    except study_module.StudyIncomplete as exc:
        raise SolveFailure(str(exc)) from None
    print_profile_yields(site.energy, resource)
    print(f"capacity factor {100 * site.capacity_factor:.1f} % at "
          f"{site.rated_power / 1e3:.2f} kW; report: {Path(args.out) / 'study.html'}")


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
    net_from, (peak_w, peak), last = result.headline()
    print(f"quasi-steady: net power from {net_from:g} m/s, maximum {peak / 1e3:.2f} kW at "
          f"{peak_w:g} m/s, last cycle at {last:g} m/s ({time.perf_counter() - start:.1f} s)")
    print_yields(result.yields)
    print("wrote " + ", ".join(str(p) for p in paths[:2]))


def validate_command(args) -> None:
    """``awesopt validate FLIGHT.mat``: the configuration's model against a measured flight."""
    from awesopt.cycle.seeds import shipped_seeds
    from awesopt.outputs.validation import KIND, write_validation
    from awesopt.validation.flight import read_flight
    from awesopt.validation.validate import check_aircraft, validate, validation_of

    configuration = _configuration(args)
    check_aircraft(configuration)
    flight = read_flight(args.flight)                 # a bad file: one line, before any work
    with _results(args, KIND, configuration) as folder:
        cost = ("tens of seconds, from the preset's shipped optima"
                if shipped_seeds(configuration) is not None else "minutes: the family search")
        print(f"validating {configuration.name} against {validation_of(flight)}"
              + ("" if args.no_optimum else f"; and the optimum at the flight's wind ({cost})"),
              file=sys.stderr)
        result = validate(flight, configuration, solve_optimum=not args.no_optimum,
                          workers=args.workers)
        for m in result.metrics:
            mark = {True: "ok  ", False: "NO  ", None: "    "}[m.passed]
            print(f"{mark}{m.section:<10} {m.name:<78} {m.value:>11.4g} {m.unit}")
        paths = write_validation(result, folder, figures=not args.no_plots)
        print(f"wrote {len(paths)} files in {folder.path} (validation.html, validation.csv, "
              "validation.json, refit.toml)", file=sys.stderr)
    failed = result.failed_checks()
    if failed:
        raise SolveFailure(f"{len(failed)} checks of the flight data failed: "
                           + "; ".join(m.name for m in failed))


def study_command(args) -> None:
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
