"""Design, scaling and sensitivity studies: one power curve per case, the cases on Dask.

A study file (TOML) names a base (a preset or a configuration file), the wind resources, the
wind speeds, optional numerics for every case, and its cases in one of three kinds:

``one_at_a_time``
    each listed field (a dotted path into the configuration, e.g.
    ``"envelope.tether_length_max" = [465.0, 600.0]``) varied alone from the base;
``grid``
    the full product of the listed fields;
``scale``
    the aircraft scaled geometrically by span factors s (:func:`scaled`).

The base is always the first case. Every case is built and validated before any solve, with the
configuration's one-line errors naming the field. Each case is one Dask task
(:func:`run_case`: the case's assessment, its sweep in the worker's one process, its points saved
in the study's store as they are solved, so a task retried after its worker died resumes). By
default the cases run on a :class:`distributed.LocalCluster` of one single-threaded worker
process per core (IPOPT and MUMPS are not thread-safe); ``scheduler`` connects to an existing
cluster instead. The results travel back to the client, which writes every output: a cluster
whose workers share no file system with the client works too (their points are then saved on
the worker's machine).
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import math
import os
import re
import signal
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from awesopt import config as config_module
from awesopt.energy.aep import HOUSEHOLD_ENERGY
from awesopt.energy.assessment import Assessment, assess
from awesopt.config import ConfigError, Configuration, dumps
from awesopt.errors import AwesoptWarning, InputError, read_user_text
from awesopt.files import read_regular, write_atomically
from awesopt.curve.power_curve import wind_speed_grid
from awesopt.model.units import MWH
from awesopt.energy.wind_resource import WindResource, iec_class

KINDS = ("one_at_a_time", "grid", "scale")
#: Seconds to reach a scheduler given by address.
CONNECT_TIMEOUT = 10
#: The most cases a study file may make unless the caller raises it (``--max-cases``): each
#: case is a whole power curve (minutes to an hour), so a 1000 x 1000 grid is a slip.
MAX_CASES = 200
#: The span factors a scaling study takes: a tenth to ten times the base aircraft (beyond,
#: the scaled masses and inertias leave any physical range and overflow at 1e200).
SPAN_FACTOR_RANGE = (0.1, 10.0)
#: Where the local cluster's dashboard listens: this machine only (it has no authentication).
DASHBOARD_ADDRESS = "127.0.0.1:0"
#: The largest mass exponent kappa of a scaling study (mass ~ s^kappa): measured aircraft
#: families lie between 2 and 3 (3 is geometric similarity at constant density).
MAX_MASS_EXPONENT = 5.0
#: Topic of the workers' progress events (one per solved point).
PROGRESS_TOPIC = "awesopt-study-progress"


# --------------------------------------------------------------------------------------------
# The study file
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Case:
    """One configuration of a study.

    Attributes
    ----------
    name : str
        ``"base"``, or the varied values, e.g. ``"envelope.tether_length_max = 600"``.
    key : str
        Its folder name under ``cases/`` (position and a slug of the name).
    values : dict
        The varied fields (dotted paths, or ``span_factor``) and their values for this case.
    configuration : Configuration
    """

    name: str
    key: str
    values: dict
    configuration: Configuration

    @property
    def digest(self) -> str:
        """What the case's results depend on (its configuration): a changed case is re-solved."""
        return hashlib.sha256(dumps(self.configuration).encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Study:
    """A parsed and validated study file.

    Attributes
    ----------
    name : str
    kind : str
        One of :data:`KINDS`.
    fields : tuple of str
        The varied fields, in the file's order.
    cases : tuple of Case
        The base first.
    resources : tuple of WindResource
    wind_speeds : ndarray or None
        Reference wind speeds of every power curve [m/s] (None: the default grid).
    """

    name: str
    kind: str
    fields: tuple[str, ...]
    cases: tuple[Case, ...]
    resources: tuple[WindResource, ...]
    wind_speeds: np.ndarray | None


def _error(where: str, what: str) -> ConfigError:
    return ConfigError(f"{where}: {what}")


def _field_value(configuration: Configuration, path: str):
    """The value at dotted ``path`` of a configuration, or a one-line error naming the path."""
    parts = path.split(".")
    node = config_module.to_dict(configuration)
    for i, part in enumerate(parts):
        if not isinstance(node, dict) or part not in node:
            hint = config_module._suggest(part, list(node)) if isinstance(node, dict) else ""
            raise _error(path, f"unknown field {'.'.join(parts[:i + 1])!r}{hint}")
        node = node[part]
    if isinstance(node, dict):
        raise _error(path, "is a table, not a value")
    return node


def _override(base: Configuration, path: str, value) -> dict:
    """The nested table that sets dotted ``path`` to ``value`` (checked against the base)."""
    _field_value(base, path)
    table = value
    for part in reversed(path.split(".")):
        table = {part: table}
    return table


def _configure(base: Configuration, values: dict) -> Configuration:
    """The base with the dotted-path ``values`` set, validated like a file."""
    merged: dict = {}
    for path, value in values.items():
        merged = config_module._merge(merged, _override(base, path, value))
    try:
        return config_module.replace(base, **merged)
    except ConfigError as exc:
        shown = ", ".join(f"{k} = {v!r}" for k, v in values.items())
        raise ConfigError(f"case {shown}: {exc}") from None


def scaled(base: Configuration, span_factor: float, mass_exponent: float) -> Configuration:
    """The base aircraft scaled geometrically by the span factor s.

    Rules: spans and chords times s, wing area times s^2, mass times s^kappa, every moment of
    inertia times s^(kappa + 2) (mass times a length squared); the tether sized for the same
    stress under loads that grow with the wing area: diameter times s, mass per length times s^2;
    the tension bounds times s^2. Non-dimensional aerodynamics, speeds, angles, rates, the
    tether-length, altitude and period bounds, the ground station and the site are unchanged
    (vary them with ``grid`` or ``one_at_a_time`` where they should move too).
    """
    s, kappa = float(span_factor), float(mass_exponent)
    a, t, e = base.system.aircraft, base.system.tether, base.system.envelope
    inertia = s ** (kappa + 2.0)
    return config_module.replace(
        base,
        aircraft={"wing_span": a.wing_span * s, "chord": a.chord * s,
                  "wing_area": a.wing_area * s**2, "mass": a.mass * s**kappa,
                  "inertia_xx": a.inertia_xx * inertia, "inertia_yy": a.inertia_yy * inertia,
                  "inertia_zz": a.inertia_zz * inertia, "inertia_xz": a.inertia_xz * inertia},
        tether={"diameter": t.diameter * s, "linear_density": t.linear_density * s**2},
        envelope={"tension_min": e.tension_min * s**2, "tension_max": e.tension_max * s**2})


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9.]+", "-", text).strip("-")[:60] or "case"


def _values_table(doc: dict, kind: str) -> dict[str, list]:
    """The varied fields of a one_at_a_time or grid table: non-empty lists of numbers."""
    table = doc[kind]
    if not isinstance(table, dict) or not table:
        raise _error(kind, "expected a table of fields, each with a list of values")
    out = {}
    for path, values in table.items():
        if not isinstance(values, list) or not values:
            raise _error(f"{kind}.{path}", f"expected a non-empty list of values, got {values!r}")
        out[path] = values
    return out


def _check_count(count: int, max_cases: int) -> None:
    """Refuse a study of more than ``max_cases`` cases, before any case is built."""
    if count > max_cases:
        raise _error("study", f"{count} cases (the base included); a study runs at most "
                     f"{max_cases} unless --max-cases (max_cases=) raises the limit")


def _cases(base: Configuration, kind: str, doc: dict,
           max_cases: int) -> tuple[tuple[str, ...], list[Case]]:
    """The study's fields and cases (the base first), each validated."""
    specs: list[tuple[str, dict, Configuration]] = [("base", {}, base)]
    if kind == "scale":
        table = doc["scale"]
        unknown = set(table) - {"span_factors", "mass_exponent"}
        if unknown:
            raise _error(f"scale.{sorted(unknown)[0]}", "unknown key; allowed keys are "
                         "span_factors, mass_exponent")
        if "mass_exponent" not in table:
            raise _error("scale.mass_exponent", "missing required key (mass grows as "
                         "span^mass_exponent; 3 is geometric similarity at constant density)")
        kappa = table["mass_exponent"]
        if not (isinstance(kappa, (int, float)) and not isinstance(kappa, bool)
                and 0 < kappa <= MAX_MASS_EXPONENT):
            raise _error("scale.mass_exponent", f"= {kappa!r}: must be a number > 0 and <= "
                         f"{MAX_MASS_EXPONENT:g}")
        factors = table.get("span_factors")
        low, high = SPAN_FACTOR_RANGE
        if not isinstance(factors, list) or not factors or not all(
                isinstance(f, (int, float)) and not isinstance(f, bool) and low <= f <= high
                for f in factors):
            raise _error("scale.span_factors", f"= {factors!r}: expected a non-empty list of "
                         f"numbers from {low:g} to {high:g}")
        _check_count(len(factors) + 1, max_cases)
        fields = ("span_factor",)
        for f in factors:
            try:
                configuration = scaled(base, f, kappa)
            except (ConfigError, OverflowError) as exc:
                raise ConfigError(f"scale, span factor {f!r}: {exc}") from None
            specs.append((f"span x {f:g}", {"span_factor": float(f)}, configuration))
    else:
        table = _values_table(doc, kind)
        fields = tuple(table)
        counts = [len(values) for values in table.values()]
        _check_count(1 + (sum(counts) if kind == "one_at_a_time" else math.prod(counts)),
                     max_cases)
        if kind == "one_at_a_time":
            combos = [{path: v} for path, values in table.items() for v in values]
        else:
            combos = [dict(zip(fields, vs)) for vs in itertools.product(*table.values())]
        for values in combos:
            name = ", ".join(f"{k} = {v:g}" if isinstance(v, (int, float)) else f"{k} = {v}"
                             for k, v in values.items())
            specs.append((name, values, _configure(base, values)))
    cases, seen = [], {}
    for name, values, configuration in specs:
        digest = dumps(configuration)
        if digest in seen:               # a listed value equal to the base's: the base's case
            continue
        seen[digest] = name
        cases.append(Case(name, f"{len(cases):02d}-{_slug(name)}", values, configuration))
    return fields, cases


def _resources(doc: dict, base: Configuration) -> tuple[WindResource, ...]:
    names = doc.get("wind_resources", ["1A", "2A"])
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise _error("wind_resources", f"= {names!r}: expected a non-empty list of IEC classes "
                     "such as \"1A\", \"II\"")
    height = doc.get("class_mean_height")
    return tuple(iec_class(n, None, height, base.system.site) for n in names)


def _base(doc: dict, root: Path) -> Configuration:
    base = doc.get("base")
    if not isinstance(base, str) or not base:
        raise _error("base", "missing: a preset name (" + ", ".join(config_module.preset_names())
                     + ") or a configuration file")
    if base in config_module.preset_names():
        configuration = config_module.load_preset(base)
    else:
        path = Path(base) if Path(base).is_absolute() else root / base
        if not path.is_file():
            raise _error("base", f"{base!r} is neither a preset ("
                         + ", ".join(config_module.preset_names()) + f") nor a file ({path})")
        configuration = config_module.load(path)
    if "numerics" in doc:
        if not isinstance(doc["numerics"], dict):
            raise _error("numerics", "expected a table")
        configuration = config_module.replace(configuration, numerics=doc["numerics"])
    return configuration


def loads(text: str, source: str = "<string>", root: str | Path = ".",
          max_cases: int = MAX_CASES) -> Study:
    """Parse and validate a study file's text (``root``: where a relative base file lives; at
    most ``max_cases`` cases)."""
    try:
        doc = config_module._parse(text, source)
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None
    allowed = ("name", "description", "base", "wind_resources", "class_mean_height",
               "wind_speeds", "numerics", *KINDS)
    for key in doc:
        if key not in allowed:
            raise _error(key, f"unknown key{config_module._suggest(key, list(allowed))}; "
                         f"allowed top-level keys are {', '.join(allowed)}")
    kinds = [k for k in KINDS if k in doc]
    if len(kinds) != 1:
        raise _error("study", f"needs exactly one of {', '.join(KINDS)} (found "
                     f"{', '.join(kinds) or 'none'})")
    base = _base(doc, Path(root))
    speeds = doc.get("wind_speeds")
    if speeds is not None:
        if not isinstance(speeds, list) or not speeds:
            raise _error("wind_speeds", f"= {speeds!r}: expected a non-empty list [m/s]")
        try:
            speeds = wind_speed_grid(speeds)
        except (ValueError, TypeError) as exc:
            raise _error("wind_speeds", str(exc)) from None
    fields, cases = _cases(base, kinds[0], doc, max_cases)
    name = doc.get("name", Path(source).stem)
    return Study(str(name), kinds[0], fields, tuple(cases), _resources(doc, base), speeds)


def load(path: str | Path, max_cases: int = MAX_CASES) -> Study:
    """Read, parse and validate a study file (at most ``max_cases`` cases)."""
    path = Path(path)
    return loads(read_user_text(path, "the study file", ConfigError, "study"), str(path),
                 path.parent, max_cases)


# --------------------------------------------------------------------------------------------
# Running the cases
# --------------------------------------------------------------------------------------------

@dataclass
class CaseResult:
    """A solved case: its assessment and how long the worker took [s]."""

    case: Case
    assessment: Assessment
    seconds: float


def run_case(case: Case, resources, wind_speeds, store: str,
             household_energy: float = HOUSEHOLD_ENERGY) -> CaseResult:
    """One case, in a worker: its assessment, the sweep in this one process, every point saved
    in ``store`` as it is solved (a retried task resumes from there)."""
    from awesopt.runtime import limit_blas_threads

    limit_blas_threads()                  # a worker started by hand may lack it
    report = _worker_progress(case.key)
    start = time.perf_counter()
    study = assess(case.configuration, list(resources), store=store, wind_speeds=wind_speeds,
                   progress=report, household_energy=household_energy, workers=1)
    return CaseResult(case, study, time.perf_counter() - start)


def _worker_progress(key: str):
    """A sweep progress callback that sends each solved point to the client as an event (a
    no-op outside a Dask worker)."""
    try:
        from distributed import get_worker

        worker = get_worker()
    except (ImportError, ValueError):
        return None

    def report(step):
        worker.log_event(PROGRESS_TOPIC, {"case": key, "done": step.done, "total": step.total,
                                          "phase": step.phase,
                                          "wind": step.point.wind_speed_reference,
                                          "power": step.point.power,
                                          "status": step.point.status, "outcome": step.outcome,
                                          "resumed": step.resumed})
    return report


def _point_line(message: dict, elapsed: float) -> str:
    """A progress line (at most 100 characters) of one step of one case: the sweep phase, its
    position in the phase, speed, power and what happened (a consistency or refinement attempt
    says ``improved``, ``no better`` or ``kept``, never a failure of the curve's point)."""
    power = (f"{message['power'] / 1e3:6.2f} kW" if message["status"] in ("verified", "unverified")
             else "    --   ")
    line = (f"  {message['case']:<28.28} {message['phase']:<12} {message['done']:3d}/"
            f"{message['total']:<3d} w {message['wind']:5.2f} m/s {power}  "
            f"{message['outcome']:<10}{' resumed' if message['resumed'] else ''} "
            f"({elapsed:.0f} s)")
    return line[:100]


class StudyIncomplete(RuntimeError):
    """Some cases failed; ``result`` holds the others (their outputs are written)."""

    def __init__(self, message: str, result: "StudyResult"):
        super().__init__(message)
        self.result = result


@dataclass
class StudyResult:
    """A finished study: its cases' results (in the study's order), the cases that failed with
    their reasons, and the table of cases.

    Attributes
    ----------
    study : Study
    results : list of CaseResult
        The cases that finished, in the study's order.
    folder : Path
        Where its outputs are.
    failures : dict
        Case key -> why that case has no result (it is a row of the table all the same).
    """

    study: Study
    results: list[CaseResult]
    folder: Path
    failures: dict[str, str] = field(default_factory=dict)

    @property
    def table(self):
        """One row per case of the study (a pandas DataFrame): the varied values, AEP and
        capacity factor per resource, rated power and speed, cut-in, cut-out, points, run time,
        and for a failed case its reason in ``error`` (empty for the others)."""
        import pandas as pd

        done = {r.case.key: r for r in self.results}
        rows = [_row(self.study, done[c.key]) if c.key in done
                else _failed_row(self.study, c, self.failures.get(c.key, "not run"))
                for c in self.study.cases if c.key in done or c.key in self.failures]
        return pd.DataFrame(rows, columns=_columns(self.study))


def _columns(study: Study) -> list[str]:
    """The table's columns, in order (they exist whether or not any case finished)."""
    labels = [_resource_label(r.name) for r in study.resources]
    return ["case", *study.fields,
            *(c for label in labels for c in (f"aep_{label}_MWh", f"capacity_factor_{label}")),
            "rated_power_W", "rated_wind_speed_m_s", "cut_in_m_s", "cut_out_m_s",
            "points_verified", "points_failed", "run_time_s", "error"]


def _varied(study: Study, case: Case) -> dict:
    return {f: case.values[f] if f in case.values else _base_value(study, f)
            for f in study.fields}


def _row(study: Study, result: CaseResult) -> dict:
    pc = result.assessment.power_curve
    row = {"case": result.case.name, **_varied(study, result.case)}
    for y in result.assessment.yields:
        label = _resource_label(y.resource.name)
        row[f"aep_{label}_MWh"] = y.annual_energy / MWH
        row[f"capacity_factor_{label}"] = y.capacity_factor
    counts = pc.status_counts
    row.update({"rated_power_W": pc.rated_power, "rated_wind_speed_m_s": pc.rated_wind_speed,
                "cut_in_m_s": pc.cut_in, "cut_out_m_s": pc.cut_out,
                "points_verified": counts["verified"],
                "points_failed": counts["failed"] + counts["unverified"],
                "run_time_s": result.seconds, "error": result.assessment.problem or ""})
    return row


def _failed_row(study: Study, case: Case, reason: str) -> dict:
    """The row of a case without a result: its values and the reason, no figures."""
    return {"case": case.name, **_varied(study, case), "error": reason}


def _base_value(study: Study, field: str):
    """A varied field's value in the base (the span factor of the base is 1)."""
    if field == "span_factor":
        return 1.0
    return _field_value(study.cases[0].configuration, field)


def _resource_label(name: str) -> str:
    match = re.match(r"IEC class (I+)", name)
    return f"class_{match.group(1)}" if match else _slug(name).replace(".", "_")


def _cluster(scheduler: str | None, workers: int | None, dashboard: str = DASHBOARD_ADDRESS):
    """A client of the given scheduler, or of a new local cluster of single-threaded worker
    processes (one per core unless ``workers``) whose dashboard listens at ``dashboard``."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout=CONNECT_TIMEOUT), None
        except (OSError, TimeoutError) as exc:
            raise InputError(f"--scheduler {scheduler}: cannot connect within "
                             f"{CONNECT_TIMEOUT} s ({exc})") from None
        except (Exception, MemoryError) as exc:   # a service that is not Dask, a bad address
            raise InputError(f"--scheduler {scheduler}: not a Dask scheduler, or not an "
                             f"address of one ({type(exc).__name__})") from None
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=dashboard)
    return Client(cluster), cluster


#: The record of a finished case (its outputs are written before it).
CASE_RECORD = "case.json"


def _load_done(case: Case, folder: Path, resources, wind_speeds, store: str) -> CaseResult | None:
    """A case finished by an earlier run, for the same configuration, rebuilt from the study's
    point store alone (no solve, no code from the folder: records are data), or None."""
    from awesopt.curve.sweep import NotStored, StoredOnly

    record = folder / CASE_RECORD
    if not record.exists():
        return None
    try:
        data = json.loads(read_regular(record, "record"))
        if not isinstance(data, dict) or data.get("digest") != case.digest:
            return None                                     # another configuration's: re-run
        seconds = float(data["seconds"])
        assessment = assess(case.configuration, list(resources), store=store,
                            wind_speeds=wind_speeds, executor=StoredOnly())
    except (OSError, ValueError, KeyError, TypeError, NotStored) as exc:
        warnings.warn(f"{record}: the finished case cannot be read back ({exc}); it is run "
                      "again", AwesoptWarning, stacklevel=2)
        return None
    return CaseResult(case, assessment, seconds)


def _save_record(result: CaseResult, folder: Path) -> None:
    """A finished case's record, written after its outputs: a crash leaves the case unfinished."""
    folder.mkdir(parents=True, exist_ok=True)
    write_atomically(folder / CASE_RECORD, json.dumps({
        "name": result.case.name, "values": result.case.values, "digest": result.case.digest,
        "seconds": result.seconds}, indent=2) + "\n")


def run(study: Study, out: str | Path, scheduler: str | None = None, workers: int | None = None,
        stream=sys.stderr, dashboard: str = DASHBOARD_ADDRESS, on_case=None) -> StudyResult:
    """Run every case not already done in ``out``. It computes and writes no output:
    :func:`awesopt.outputs.write.run_study` runs it and writes the study's outputs.

    Parameters
    ----------
    study : Study
        From :func:`load`.
    out : path
        Output folder: ``study.csv``, ``study.html``, the figures, and each case's outputs in
        ``cases/<key>/``; the solved points in ``points/`` (a rerun solves nothing that is done).
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``); default: a local cluster.
    workers : int, optional
        Worker processes of the local cluster (default: one per core).
    stream : file
        Where progress goes (cases and points done, elapsed time).
    dashboard : str
        Address of the local cluster's dashboard (default: this machine only, a free port;
        ``":8787"`` opens it to the network).
    on_case : callable, optional
        ``on_case(case_result, folder)`` as each case finishes, before its record is written
        (the outputs of the case, so that a finished case always has them).

    Raises
    ------
    StudyIncomplete
        When a case failed, or has no energy yield (fewer than two verified points); its
        ``result`` holds every case that finished.
    """
    out = Path(out)
    (out / "cases").mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    store = str((out / "points").resolve())
    results: dict[str, CaseResult] = {}
    for case in study.cases:
        done = _load_done(case, out / "cases" / case.key, study.resources, study.wind_speeds,
                          store)
        if done is not None:
            results[case.key] = done
    pending = [c for c in study.cases if c.key not in results]
    print(f"study {study.name}: {len(study.cases)} cases ({len(results)} done before), "
          f"{study.kind}", file=stream, flush=True)
    failures = _run_pending(study, pending, out, store, results, scheduler, workers, dashboard,
                            stream, start, on_case) if pending else {}
    finished = StudyResult(study, [results[c.key] for c in study.cases if c.key in results], out,
                           failures)
    names = {c.key: c.name for c in study.cases}
    if failures:
        raise StudyIncomplete(f"{len(failures)} of {len(study.cases)} cases failed ("
                              + "; ".join(f"{names[k]}: {v}" for k, v in failures.items())
                              + f"); the others are in {out / 'study.csv'}; rerun to retry", finished)
    unyielding = {r.case.key: r.assessment.problem for r in finished.results if r.assessment.problem}
    if unyielding:
        raise StudyIncomplete(f"{len(unyielding)} of {len(study.cases)} cases have no energy "
                              "yield (" + "; ".join(f"{names[k]}: {v}" for k, v in
                                                    unyielding.items())
                              + f"); their points and reasons are in {out / 'cases'}", finished)
    return finished


def _run_pending(study, pending, out, store, results, scheduler, workers, dashboard, stream,
                 start, on_case) -> dict[str, str]:
    """Run the pending cases on the cluster, saving each as it finishes; their failures."""
    from distributed import as_completed

    failures: dict[str, str] = {}
    client, cluster = _cluster(scheduler, workers, dashboard)
    try:
        if client.dashboard_link:
            print(f"Dask dashboard: {client.dashboard_link}", file=stream, flush=True)
        points = {"n": 0}

        def on_point(event):
            _, message = event
            points["n"] += 1
            print(_point_line(message, time.perf_counter() - start), file=stream, flush=True)

        client.subscribe_topic(PROGRESS_TOPIC, on_point)
        futures = {client.submit(run_case, case, study.resources, study.wind_speeds, store,
                                 key=f"awesopt-case-{case.key}-{case.digest}", pure=False,
                                 retries=1): case for case in pending}
        for future in as_completed(futures):
            case = futures[future]
            try:
                result = future.result()
            except Exception as exc:        # a case's own error: the others go on
                failures[case.key] = f"{type(exc).__name__}: {exc}"
                print(f"case failed: {case.name}: {failures[case.key]}", file=stream, flush=True)
                continue
            if on_case is not None:
                on_case(result, out / "cases" / case.key)
            _save_record(result, out / "cases" / case.key)
            results[case.key] = result
            print(f"case {len(results)}/{len(study.cases)} done: {case.name} "
                  f"({result.seconds:.0f} s; {points['n']} points so far, "
                  f"{time.perf_counter() - start:.0f} s elapsed)", file=stream, flush=True)
    except BaseException:                   # an interrupt: stop the workers now, not politely
        _stop(client, cluster)
        raise
    client.close()
    if cluster is not None:
        cluster.close()
    return failures


def _stop(client, cluster) -> None:
    """End a cluster at once: its worker processes killed (their solves are of no use: nothing
    of a case is stored but its points, each whole), then the client and scheduler closed."""
    if cluster is not None:
        for worker in list(cluster.workers.values()):
            process = getattr(getattr(worker, "process", None), "pid", None)
            if process is not None:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(process, signal.SIGKILL)
    with contextlib.suppress(Exception):
        client.close(timeout=2)
    if cluster is not None:
        with contextlib.suppress(Exception):
            cluster.close(timeout=2)
