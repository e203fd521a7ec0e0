"""Every output of an assessment on disk, written after the computation: ``power_curve.csv``,
``families.csv`` (the optima of the family search), ``power_curve.awesio.yml`` (awesIO),
``summary.json``, the figure ``assessment.png``, ``report.html``, the cycle behind each point in
``cycles/w_XX.XX/``, and what made the folder (``config.toml``, ``manifest.json``); and those of a
study (``study.csv``, its figures, ``study.html``, each case's assessment)."""

from __future__ import annotations

import csv
import io
import json
import platform
import shlex
import shutil
import subprocess
import sys
import warnings
from datetime import datetime, timezone
from pathlib import Path

from awesopt import study as studies
from awesopt.study.run import run as run_cases
from awesopt.config import Configuration, dumps
from awesopt.curve.power_curve import PowerCurve, cycle_folder
from awesopt.curve.store import solver_identity
from awesopt.cycle.serialization import save_cycle
from awesopt.energy.assessment import Assessment, resource_record
from awesopt.energy.quasi_steady import MODEL, QuasiSteadyAssessment
from awesopt.errors import AwesoptWarning
from awesopt.files import write_atomically
from awesopt.model.units import MWH, column_name
from awesopt.outputs import plots, report
from awesopt.outputs.awesio import write_awesio, write_operational_constraints

#: Every file an awesopt command writes into its output folder (``points/`` aside): a run's
#: outputs are one set, and those of an earlier run that this one does not write are removed
#: (:func:`remove_stale`), so no figure of another configuration stays beside new tables.
OUTPUT_FILES = ("power_curve.csv", "families.csv", "power_curve.awesio.yml",
                "operational_constraints.awesio.yml", "summary.json",
                "assessment.png", "report.html", "power_curve.png", "cycle.json",
                "trajectory.csv", "path.png", "timeseries.png", "study.csv", "study_aep.png",
                "study_power_curves.png", "study.html", "config.toml", "manifest.json")


def manifest() -> dict:
    """What made a results folder: the versions that decide a result (awesopt, its solving
    code's digest, CasADi, IPOPT, NumPy, SciPy), awesopt's git commit where it runs from a
    checkout, Python, the platform, the date (UTC) and the command line."""
    return {**solver_identity(), "git_commit": _git_commit(),
            "python": platform.python_version(), "platform": platform.platform(),
            "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "command": shlex.join([Path(sys.argv[0]).name, *sys.argv[1:]])}


def _git_commit() -> str | None:
    """The commit of the checkout awesopt runs from (``+dirty`` with changes), or None (an
    installed package, or no git)."""
    folder = str(Path(__file__).resolve().parents[1])   # the package
    try:
        head = subprocess.run(["git", "-C", folder, "rev-parse", "HEAD"], capture_output=True,
                              text=True, timeout=10)
        if head.returncode != 0:
            return None
        changes = subprocess.run(["git", "-C", folder, "status", "--porcelain", "--", "."],
                                 capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("+dirty" if changes.stdout.strip() else "")


def write_provenance(folder: str | Path, configuration: Configuration) -> list[Path]:
    """``config.toml`` (the configuration, loadable with ``--config``) and ``manifest.json``
    (:func:`manifest`) in ``folder``."""
    folder = Path(folder)
    return [write_atomically(folder / "config.toml", dumps(configuration)),
            write_atomically(folder / "manifest.json", json.dumps(manifest(), indent=2) + "\n")]


def remove_stale(folder: str | Path, written: list[Path]) -> list[Path]:
    """Remove from ``folder`` the files of :data:`OUTPUT_FILES` that are not in ``written``
    (an earlier run's), saying so in a warning; return what was removed."""
    folder = Path(folder)
    kept = {Path(p).name for p in written if Path(p).parent == folder}
    removed = []
    for name in OUTPUT_FILES:
        path = folder / name
        if name not in kept and path.is_file():
            path.unlink()
            removed.append(path)
    if removed:
        warnings.warn(f"{folder}: removed {', '.join(p.name for p in removed)}, the outputs of "
                      "an earlier run that this run does not write", AwesoptWarning, stacklevel=2)
    return removed


def write_cycles(curve: PowerCurve, out: str | Path, figures: bool = True,
                 envelope=None, figure_speeds=None) -> list[Path]:
    """The cycle behind each point of ``curve`` in ``out/cycles/w_XX.XX/`` (``cycle.json``,
    ``trajectory.csv`` and, with ``figures``, ``path.png`` and ``timeseries.png``, the
    ``envelope``'s bounds on it; ``figure_speeds``: figures at these speeds only [m/s], about
    1.2 s a cycle saved); the folders of an earlier run's points that this curve does not have
    are removed. Returns the files."""
    out = Path(out)
    written = []
    for wind, cycle in sorted(curve.cycles.items()):
        folder = out / cycle_folder(wind)
        written += save_cycle(cycle, folder)
        if figures and (figure_speeds is None or wind in figure_speeds):
            written += plots.save_cycle_figures(cycle, folder, envelope)
    kept = {out / cycle_folder(w) for w in curve.cycles}
    for stale in sorted((out / "cycles").glob("w_*")) if (out / "cycles").is_dir() else []:
        if stale.is_dir() and stale not in kept:
            shutil.rmtree(stale)
    return written


def write_assessment(study: Assessment, out: str | Path, figures: bool = True,
                     every_cycle_figure: bool = True) -> list[Path]:
    """Write every output of ``study`` into the folder ``out`` (created if needed).

    Parameters
    ----------
    study : Assessment
        The computed study (:func:`awesopt.energy.assessment.assess`).
    out : path
        Output folder.
    figures : bool
        Write the figure and the report too.
    every_cycle_figure : bool
        The figures of every point's cycle; otherwise those of the cycles the report shows
        only (:func:`awesopt.outputs.report.shown_speeds`: a study's cases).

    Returns
    -------
    list of Path
        The files written; the outputs of an earlier run there that this one does not write are
        removed (:func:`remove_stale`).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    curve = study.power_curve
    written = [curve.to_csv(out / "power_curve.csv"), curve.families_to_csv(out / "families.csv"),
               write_awesio(study, out / "power_curve.awesio.yml"),
               write_operational_constraints(study, out / "operational_constraints.awesio.yml"),
               write_atomically(out / "summary.json", json.dumps(study.summary(), indent=2) + "\n"),
               *write_provenance(out, study.configuration)]
    cycles = write_cycles(curve, out, figures, study.configuration.system.envelope,
                          None if every_cycle_figure else report.shown_speeds(curve))
    if figures:
        written.append(plots.save_assessment_figure(study, out / "assessment.png"))
        written.append(report.write_report(study, out / "report.html", out / "assessment.png",
                                           study.problem, cycles=out))
    remove_stale(out, written)
    written += cycles
    return written


# --------------------------------------------------------------------------------------------
# The quasi-steady model
# --------------------------------------------------------------------------------------------

def write_quasi_steady(result: QuasiSteadyAssessment, out: str | Path) -> list[Path]:
    """``power_curve_quasi_steady.csv`` (a row per wind speed, ``model`` first) and
    ``summary_quasi_steady.json`` (the model named, its yields), with ``config.toml`` and
    ``manifest.json``; the outputs of an optimal-control run in the same folder stay."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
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
    return [write_atomically(out / "power_curve_quasi_steady.csv", table.getvalue()),
            write_atomically(out / "summary_quasi_steady.json",
                             json.dumps(summary, indent=2) + "\n"),
            *write_provenance(out, result.configuration)]


# --------------------------------------------------------------------------------------------
# Studies
# --------------------------------------------------------------------------------------------

def write_study_case(result: studies.CaseResult, folder: Path) -> list[Path]:
    """A finished case's assessment, with the figures of the cycles its report shows (about 1.2 s
    a cycle)."""
    return write_assessment(result.assessment, folder, every_cycle_figure=False)


def write_study(result: studies.StudyResult) -> list[Path]:
    """``study.csv``, the figures and ``study.html`` of a finished (or incomplete) study."""
    out = result.folder
    written = [write_atomically(out / "study.csv", result.table.to_csv(index=False)),
               *write_provenance(out, result.study.cases[0].configuration)]
    written += plots.save_study_figures(result, out)
    written.append(report.write_study_report(result, out / "study.html",
                                             [p for p in written if p.suffix == ".png"]))
    remove_stale(out, written)
    return written


def run_study(study: studies.Study, out: str | Path, **options) -> studies.StudyResult:
    """Run a study (:func:`awesopt.study.run.run`, with its ``options``), writing each case's
    outputs as it finishes, then the study's: also when it ends incomplete, before
    :class:`~awesopt.study.result.StudyIncomplete` is raised again."""
    try:
        result = run_cases(study, out, on_case=write_study_case, **options)
    except studies.StudyIncomplete as incomplete:
        write_study(incomplete.result)
        raise
    write_study(result)
    return result
