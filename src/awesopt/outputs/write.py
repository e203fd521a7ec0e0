"""Every output of an assessment on disk, written after the computation: ``power_curve.csv``,
``families.csv`` (the optima of the family search), ``power_curve.awesio.yml`` (awesIO),
``summary.json``, the figure ``assessment.png``, ``report.html``, the cycle behind each point in
``cycles/w_XX.XX/``, and what made the folder (``config.toml``, ``manifest.json``); and those of a
study (``study.csv``, its figures, ``study.html``, each case's assessment)."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import multiprocessing
import platform
import shlex
import subprocess
import sys
from datetime import datetime, timezone
from pathlib import Path

from awesopt import study as studies
from awesopt.study.run import run as run_cases
from awesopt.config import Configuration, dumps
from awesopt.curve.power_curve import PowerCurve, cycle_folder
from awesopt.curve.store import solver_identity
from awesopt.cycle.serialization import CYCLE_JSON, TRAJECTORY_CSV, save_cycle
from awesopt.energy.assessment import Assessment
from awesopt.energy.wind_resource import resource_record
from awesopt.energy.quasi_steady import MODEL, QuasiSteadyAssessment
from awesopt.files import write_atomically
from awesopt.model.units import MWH, column_name
from awesopt.outputs import plots, report
from awesopt.outputs.awesio import write_awesio, write_operational_constraints
from awesopt.outputs.figure_cache import FigureCache
from awesopt.outputs.folder import ResultsFolder, owner_of
from awesopt.runtime import default_workers, process_pool

#: The figures of a cycle (:func:`awesopt.outputs.plots.save_cycle_figures`).
CYCLE_FIGURES = ("path.png", "timeseries.png")


def manifest() -> dict:
    """What made a results folder: the versions that decide a result (awesopt, its solving
    code's digest, CasADi, IPOPT, NumPy, SciPy), awesopt's git commit where it runs from a
    checkout of its own source, Python, the platform, the date (UTC) and the command line."""
    return {**solver_identity(), "git_commit": _git_commit(),
            "python": platform.python_version(), "platform": platform.platform(),
            "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "command": shlex.join([Path(sys.argv[0]).name, *sys.argv[1:]])}


def _git_commit(package: Path | None = None) -> str | None:
    """The commit of the checkout awesopt runs from (``+dirty`` with changes to the package),
    or None: an installed package (its files are not those of any checkout that encloses it,
    such as a clone whose ``.venv`` holds it), or no git. ``package``: the package's folder
    (default: this awesopt's)."""
    package = package or Path(__file__).resolve().parents[1]
    try:
        tracked = subprocess.run(["git", "-C", str(package), "ls-files", "--error-unmatch",
                                  "__init__.py"], capture_output=True, text=True, timeout=10)
        if tracked.returncode != 0:                  # not this checkout's own source
            return None
        head = subprocess.run(["git", "-C", str(package), "rev-parse", "HEAD"],
                              capture_output=True, text=True, timeout=10)
        if head.returncode != 0:
            return None
        changes = subprocess.run(["git", "-C", str(package), "status", "--porcelain", "--", "."],
                                 capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("+dirty" if changes.stdout.strip() else "")


def open_results(out: str | Path, kind: str, configuration: Configuration,
                 force: bool = False) -> ResultsFolder:
    """The results folder ``out`` for a run of ``kind`` on ``configuration``, to be entered
    (``with``): locked, checked and claimed (:class:`~awesopt.outputs.folder.ResultsFolder`)."""
    return ResultsFolder(out, owner_of(kind, configuration), force, provenance=manifest())


@contextlib.contextmanager
def held(out, kind: str, configuration: Configuration):
    """``out`` as a held results folder: as it is if the caller holds it, else held for the
    block."""
    if isinstance(out, ResultsFolder):
        yield out
        return
    with open_results(out, kind, configuration) as folder:
        yield folder


def _cycle_names(curve: PowerCurve, figures: bool, figure_speeds) -> list[str]:
    """The files :func:`write_cycles` writes, relative to the results folder."""
    names = []
    for wind in sorted(curve.cycles):
        names += [f"{cycle_folder(wind)}/{n}" for n in (CYCLE_JSON, TRAJECTORY_CSV)]
        if figures and (figure_speeds is None or wind in figure_speeds):
            names += [f"{cycle_folder(wind)}/{n}" for n in CYCLE_FIGURES]
    return names


def write_cycles(curve: PowerCurve, out: str | Path, figures: bool = True,
                 envelope=None, figure_speeds=None) -> list[Path]:
    """The cycle behind each point of ``curve`` in ``out/cycles/w_XX.XX/`` (``cycle.json``,
    ``trajectory.csv`` and, with ``figures``, ``path.png`` and ``timeseries.png``, the
    ``envelope``'s bounds on it; ``figure_speeds``: figures at these speeds only [m/s], about
    1.2 s a cycle saved). The figures are copied from the user's cache where an earlier run
    drew them (:mod:`~awesopt.outputs.figure_cache`), and drawn on two processes where the
    machine has two cores. Returns the files; the folders of an earlier run's points are
    removed by the results folder, only where that run wrote them
    (:meth:`ResultsFolder.finish`)."""
    out = Path(out)
    files, drawn = {}, []
    for wind, cycle in sorted(curve.cycles.items()):
        files[wind] = list(save_cycle(cycle, out / cycle_folder(wind)))
        if figures and (figure_speeds is None or wind in figure_speeds):
            drawn.append(wind)
    kept = FigureCache(curve.fingerprint, envelope is not None)
    copied = {w: kept.copy(curve.cycles[w], out / cycle_folder(w)) for w in drawn}
    missing = [w for w in drawn if copied[w] is None]
    folders = [out / cycle_folder(w) for w in missing]
    for wind, paths in zip(missing, _drawn([curve.cycles[w] for w in missing], folders, envelope)):
        kept.keep(curve.cycles[wind], paths)
        copied[wind] = paths
    for wind in drawn:
        files[wind] += copied[wind]
    return [path for wind in sorted(files) for path in files[wind]]


def _drawn(cycles: list, folders: list[Path], envelope) -> list[list[Path]]:
    """:func:`~awesopt.outputs.plots.save_cycle_figures` of each cycle in its folder, in the
    order given: on the solving workers' processes (forked, the cores up to 2) where there are
    several and this process may have children (a Dask worker's may not), else here."""
    workers = min(default_workers(), len(cycles))
    if workers < 2 or multiprocessing.current_process().daemon:
        return [plots.save_cycle_figures(c, f, envelope) for c, f in zip(cycles, folders)]
    with process_pool(workers) as pool:
        return list(pool.map(plots.save_cycle_figures, cycles, folders,
                             [envelope] * len(cycles)))


def write_assessment(study: Assessment, out, figures: bool = True,
                     every_cycle_figure: bool = True, script: str | None = None) -> list[Path]:
    """Write every output of ``study`` into the folder ``out``.

    Parameters
    ----------
    study : Assessment
        The computed study (:func:`awesopt.energy.assessment.assess`).
    out : path or ResultsFolder
        Output folder (created if needed), or one the caller holds (:func:`open_results`): a
        folder of another kind of run or configuration is refused
        (:class:`~awesopt.outputs.folder.FolderRefused`).
    figures : bool
        Write the figure and the report too.
    every_cycle_figure : bool
        The figures of every point's cycle; otherwise those of the cycles the report shows
        only (:func:`awesopt.outputs.report.shown_speeds`: a study's cases).
    script : str, optional
        Where the report loads plotly.js from, a URL relative to it whose file the caller
        writes (a study's cases share the study's copy); by default the copy beside it.

    Returns
    -------
    list of Path
        The files written; those of an earlier run of the same owner there that this one does
        not write are removed (:meth:`~awesopt.outputs.folder.ResultsFolder.finish`).
    """
    with held(out, "assess", study.configuration) as folder:
        root = folder.path
        curve = study.power_curve
        speeds = None if every_cycle_figure else report.shown_speeds(curve)
        top = ["power_curve.csv", "families.csv", "power_curve.awesio.yml",
               "power_curve.awesio.npz", "operational_constraints.awesio.yml", "summary.json",
               "config.toml"]
        top += ["assessment.png", "report.html"] if figures else []
        top += [report.PLOTLY_SCRIPT] if figures and script is None else []
        folder.claim(top + _cycle_names(curve, figures, speeds))
        written = [curve.to_csv(root / "power_curve.csv"),
                   curve.families_to_csv(root / "families.csv"),
                   *write_awesio(study, root / "power_curve.awesio.yml"),
                   write_operational_constraints(study, root / "operational_constraints.awesio.yml"),
                   write_atomically(root / "summary.json",
                                    json.dumps(study.summary().to_json(), indent=2) + "\n"),
                   write_configuration(root, study.configuration)]
        written += write_cycles(curve, root, figures, study.configuration.system.envelope, speeds)
        if figures:
            written.append(plots.save_assessment_figure(study, root / "assessment.png"))
            written += report.write_report(study, root / "report.html", root / "assessment.png",
                                           study.problem, cycles=root, script=script)
        written.append(folder.finish(written))
    return written


def write_configuration(folder: str | Path, configuration: Configuration) -> Path:
    """``config.toml`` in ``folder``: the configuration, loadable with ``--config``."""
    return write_atomically(Path(folder) / "config.toml", dumps(configuration))


def write_power_curve(curve: PowerCurve, out, configuration: Configuration,
                      figures: bool = True) -> list[Path]:
    """``awesopt power-curve``'s outputs: ``power_curve.csv``, ``families.csv``, the figure
    ``power_curve.png`` (with ``figures``), the cycles and ``config.toml``."""
    with held(out, "power-curve", configuration) as folder:
        root = folder.path
        top = ["power_curve.csv", "families.csv", "config.toml"]
        folder.claim(top + (["power_curve.png"] if figures else [])
                     + _cycle_names(curve, figures, None))
        written = [curve.to_csv(root / "power_curve.csv"),
                   curve.families_to_csv(root / "families.csv"),
                   write_configuration(root, configuration)]
        if figures:
            written.append(plots.save_power_curve_figure(
                curve, root / "power_curve.png", configuration.system.site.reference_height,
                plots.is_paper_system(configuration.system)))
        written += write_cycles(curve, root, figures, configuration.system.envelope)
        written.append(folder.finish(written))
    return written


def write_cycle(result, out, configuration: Configuration, figures: bool = True) -> list[Path]:
    """``awesopt cycle``'s outputs: ``cycle.json``, ``trajectory.csv``, the figures ``path.png``
    and ``timeseries.png`` (with ``figures``) and ``config.toml``."""
    with held(out, "cycle", configuration) as folder:
        root = folder.path
        folder.claim([CYCLE_JSON, TRAJECTORY_CSV, "config.toml"]
                     + (list(CYCLE_FIGURES) if figures else []))
        written = list(save_cycle(result, root))
        if figures:
            written += plots.save_cycle_figures(result, root, configuration.system.envelope)
        written.append(write_configuration(root, configuration))
        written.append(folder.finish(written))
    return written


# --------------------------------------------------------------------------------------------
# The quasi-steady model
# --------------------------------------------------------------------------------------------

def write_quasi_steady(result: QuasiSteadyAssessment, out) -> list[Path]:
    """``power_curve_quasi_steady.csv`` (a row per wind speed, ``model`` first) and
    ``summary_quasi_steady.json`` (the model named, its yields), with ``config.toml`` and
    ``manifest.json``, in a folder of its own (a folder of another kind of run is refused)."""
    rows = result.rows()
    table = io.StringIO(newline="")
    writer = csv.DictWriter(table, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows({k: repr(v) if isinstance(v, float) else v for k, v in row.items()}
                     for row in rows)
    summary = {"model": MODEL, "note": ("quasi-steady estimate (massless wing in steady flight, "
                                        "no gravity, no transitions): not verified cycles"),
               "system": result.configuration.name, "problem": result.problem,
               "wind_resources": [{**resource_record(y.resource),
                                   "annual_energy_MWh": y.annual_energy / MWH,
                                   "capacity_factor": y.capacity_factor,
                                   column_name("rated_power"): y.rated_power}
                                  for y in result.yields]}
    with held(out, "quasi-steady", result.configuration) as folder:
        root = folder.path
        folder.claim(["power_curve_quasi_steady.csv", "summary_quasi_steady.json", "config.toml"])
        written = [write_atomically(root / "power_curve_quasi_steady.csv", table.getvalue()),
                   write_atomically(root / "summary_quasi_steady.json",
                                    json.dumps(summary, indent=2) + "\n"),
                   write_configuration(root, result.configuration)]
        written.append(folder.finish(written))
    return written


# --------------------------------------------------------------------------------------------
# Studies
# --------------------------------------------------------------------------------------------

def write_study_case(result: studies.CaseResult, folder: Path) -> list[Path]:
    """A finished case's assessment, with the figures of the cycles its report shows only (each
    figure costs about a second)."""
    return write_assessment(result.assessment, folder, every_cycle_figure=False,
                            script=f"../../{report.PLOTLY_SCRIPT}")


#: The files of a study's own (beside its cases').
STUDY_FILES = ["study.csv", "config.toml", "study_aep.png", "study_power_curves.png",
               "study.html", report.PLOTLY_SCRIPT]


def write_study(result: studies.StudyResult, folder=None) -> list[Path]:
    """``study.csv``, the figures and ``study.html`` of a finished (or incomplete) study, in
    ``folder`` (a held :class:`ResultsFolder`; default: the study's folder)."""
    with held(folder if folder is not None else result.folder, "study",
              result.study.cases[0].configuration) as folder:
        folder.claim(STUDY_FILES)
        written = study_files(result, folder.path)
        written.append(folder.finish(written))
    return written


def study_files(result: studies.StudyResult, out: Path, section: str = "") -> list[Path]:
    """Write :data:`STUDY_FILES` into ``out`` (claimed by the caller), with ``section`` (HTML)
    in ``study.html``; the files written."""
    written = [write_atomically(out / "study.csv", result.table.to_csv(index=False)),
               write_configuration(out, result.study.cases[0].configuration)]
    written += plots.save_study_figures(result, out)
    written += report.write_study_report(result, out / "study.html",
                                         [p for p in written if p.suffix == ".png"], section)
    return written


def run_study_cases(study: studies.Study, folder: ResultsFolder,
                    **options) -> studies.StudyResult:
    """Run a study's cases (:func:`awesopt.study.run.run`, with its ``options``) into the held
    ``folder``, writing each case's outputs as it finishes; when the study ends incomplete, its
    own outputs are written before :class:`~awesopt.study.result.StudyIncomplete` is raised
    again."""
    try:
        return run_cases(study, folder.path, on_case=write_study_case, **options)
    except studies.StudyIncomplete as incomplete:
        write_study(incomplete.result, folder)
        raise


def run_study(study: studies.Study, out, **options) -> studies.StudyResult:
    """Run a study (:func:`run_study_cases`) into ``out`` (a path, or a :class:`ResultsFolder`
    the caller holds), then write the study's outputs."""
    with held(out, "study", study.cases[0].configuration) as folder:
        result = run_study_cases(study, folder, **options)
        write_study(result, folder)
    return result
