"""Running a study: each case one Dask task (its assessment, the sweep in the worker's one
process, its points saved in the study's store as they are solved), a local cluster by default,
progress from the workers, and resuming: a case finished by an earlier run is read back from
its record and the store, solving nothing. Computing only: :func:`awesopt.outputs.write.run_study`
writes the outputs."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import logging
import os
import signal
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

from awesopt.curve.execution import DASHBOARD_ADDRESS, dask_client
from awesopt.curve.ledger import SweepProgress
from awesopt.energy.aep import HOUSEHOLD_ENERGY
from awesopt.energy.assessment import assess
from awesopt.errors import AwesoptWarning
from awesopt.files import parse_json, read_regular, write_atomically
from awesopt.study.result import CaseResult, StudyIncomplete, StudyResult
from awesopt.study.spec import Case, Study

#: Topic of the workers' progress events (one per solved point).
PROGRESS_TOPIC = "awesopt-study-progress"


def run_case(case: Case, resources, wind_speeds, store: str,
             household_energy: float = HOUSEHOLD_ENERGY, base: dict | None = None,
             families: dict | None = None) -> CaseResult:
    """One case, in a worker: its assessment, the sweep in this one process, every point saved
    in ``store`` as it is solved (a retried task resumes from there); ``base``: the base case's
    verified cycles to start from (:func:`base_cycles`), ``families`` its search's optima to
    carry (:func:`base_families`)."""
    from awesopt.runtime import limit_blas_threads

    limit_blas_threads()                  # a worker started by hand may lack it
    report = _worker_progress(case.key)
    start = time.perf_counter()
    study = assess(case.configuration, list(resources), store=store, wind_speeds=wind_speeds,
                   progress=report, household_energy=household_energy, workers=1, base=base,
                   base_families=families)
    return CaseResult(case, study, time.perf_counter() - start)


def base_cycles(result: CaseResult | None) -> dict | None:
    """The verified cycles of a finished base case by wind speed (None without one)."""
    if result is None:
        return None
    cycles = {w: c for w, c in result.assessment.power_curve.cycles.items() if c.verified}
    return cycles or None


def base_families(study: Study, result: CaseResult | None) -> dict | None:
    """With the study's ``families_from_base``, a finished base case's search optima by start
    (the other cases' searches carry them warm: a site's profiles), else None."""
    if result is None or not study.families_from_base:
        return None
    return dict(result.assessment.power_curve.search_cycles) or None


@dataclass(frozen=True)
class CaseProgress:
    """One step of one case's sweep, as a worker sends it to the client (a Dask event holds it
    as :meth:`to_event`'s plain dict)."""

    case: str            #: the case's key
    phase: str           #: the sweep's phase
    done: int            #: steps of the phase done ...
    total: int           #: ... of those it plans
    wind: float          #: the step's wind speed [m/s]
    power: float         #: its point's power [W]
    status: str          #: its point's status
    outcome: str         #: what happened (:class:`~awesopt.curve.ledger.SweepProgress`)
    resumed: bool        #: read back from the store

    @classmethod
    def of(cls, case: str, step: SweepProgress) -> CaseProgress:
        return cls(case, step.phase, step.done, step.total, step.point.wind_speed_reference,
                   step.point.power, step.point.status, step.outcome, step.resumed)

    def to_event(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_event(cls, event: dict) -> CaseProgress:
        """The step an event holds (the keys Dask adds, such as ``worker``, left out)."""
        return cls(**{f.name: event[f.name] for f in dataclasses.fields(cls)})

    def line(self, elapsed: float) -> str:
        """A progress line (at most 100 characters): the sweep phase, the position in the
        phase, speed, power and what happened (a consistency or refinement attempt says
        ``improved``, ``no better`` or ``kept``, never a failure of the curve's point), and the
        study's ``elapsed`` seconds."""
        power = (f"{self.power / 1e3:6.2f} kW" if self.status in ("verified", "unverified")
                 else "    --   ")
        line = (f"  {self.case:<28.28} {self.phase:<12} {self.done:3d}/{self.total:<3d} "
                f"w {self.wind:5.2f} m/s {power}  {self.outcome:<10}"
                f"{' resumed' if self.resumed else ''} ({elapsed:.0f} s)")
        return line[:100]


def _worker_progress(key: str):
    """A sweep progress callback that sends each solved point to the client as an event
    (:class:`CaseProgress`; a no-op outside a Dask worker)."""
    try:
        from distributed import get_worker

        worker = get_worker()
    except (ImportError, ValueError):
        return None

    def report(step: SweepProgress):
        worker.log_event(PROGRESS_TOPIC, CaseProgress.of(key, step).to_event())
    return report


#: The record of a finished case (its outputs are written before it).
CASE_RECORD = "case.json"


def _load_done(case: Case, folder: Path, resources, wind_speeds, store: str,
               base: dict | None = None, families: dict | None = None) -> CaseResult | None:
    """A case finished by an earlier run, for the same configuration, rebuilt from the study's
    point store alone (no solve, no code from the folder: records are data), or None."""
    from awesopt.curve.execution import NotStored, StoredOnly

    record = folder / CASE_RECORD
    if not record.exists():
        return None
    try:
        data = parse_json(read_regular(record, "record"))
        if not isinstance(data, dict) or data.get("digest") != case.digest:
            return None                                     # another configuration's: re-run
        seconds = float(data["seconds"])
        assessment = assess(case.configuration, list(resources), store=store,
                            wind_speeds=wind_speeds, executor=StoredOnly(), base=base,
                            base_families=families)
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
    first = first_base(study)
    for number, case in enumerate(study.cases):
        if number and study.from_base and study.cases[0].key not in results:
            continue                          # its base is to be solved first: so is the case
        based = number and study.from_base
        base = (base_cycles(results.get(study.cases[0].key)) if based
                else None if number else first)
        families = base_families(study, results.get(study.cases[0].key)) if based else None
        done = _load_done(case, out / "cases" / case.key, study.resources, study.wind_speeds,
                          store, base, families)
        if done is not None:
            results[case.key] = done
    pending = [c for c in study.cases if c.key not in results]
    print(f"study {study.name}: {len(study.cases)} cases ({len(results)} done before), "
          f"{study.kind}", file=stream, flush=True)
    failures = _run_pending(study, pending, out, store, results, scheduler, workers, dashboard,
                            stream, start, on_case, first) if pending else {}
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


def run_on_cluster(case: Case, resources, wind_speeds, store: str, client, progress=None,
                   base: dict | None = None, families: dict | None = None) -> CaseResult:
    """One case's sweep in this process, its solves on the cluster's workers, as many at once
    as the sweep has independent solves (as ``awesopt assess --scheduler`` runs one curve):
    a study's base case when the others start from its cycles, so that they wait for a curve
    on the whole cluster, not on one worker, and a case that is left alone, so that the other
    workers do not idle. ``base``: the base case's cycles (:func:`base_cycles`), ``families``
    its search's optima (:func:`base_families`). The curve is the one :func:`run_case` gives
    on one worker."""
    start = time.perf_counter()
    workers = max(1, len(client.scheduler_info()["workers"]))
    assessment = assess(case.configuration, list(resources), store=store,
                        wind_speeds=wind_speeds, progress=progress, workers=workers,
                        executor=client.get_executor(pure=False), base=base,
                        base_families=families)
    return CaseResult(case, assessment, time.perf_counter() - start)


def first_base(study: Study) -> dict | None:
    """The cycles the study's base case starts from: with ``base_from_seeds``, the shipped
    seeds moved to its site (:func:`awesopt.cycle.seeds.moved_seeds`), else None."""
    from awesopt.curve.grid import coarse_wind_speeds
    from awesopt.cycle.seeds import moved_seeds

    if not study.base_from_seeds:
        return None
    speeds = study.wind_speeds if study.wind_speeds is not None else coarse_wind_speeds()
    return moved_seeds(study.cases[0].configuration, speeds)


def _run_pending(study, pending, out, store, results, scheduler, workers, dashboard, stream,
                 start, on_case, first=None) -> dict[str, str]:
    """Run the pending cases on the cluster, saving each as it finishes; their failures. With
    ``from_base``, a pending base case runs first, on the whole cluster
    (:func:`run_on_cluster`; from ``first``, :func:`first_base`), then the others from its
    cycles, side by side; a case that is the only one left runs on the whole cluster too."""
    from distributed import as_completed

    failures: dict[str, str] = {}
    client, cluster = dask_client(scheduler, workers, dashboard)
    points = {"n": 0}

    def shown(step: CaseProgress):
        points["n"] += 1
        print(step.line(time.perf_counter() - start), file=stream, flush=True)

    def finished(case, result):
        if result is None:
            return
        if on_case is not None:
            on_case(result, out / "cases" / case.key)
        _save_record(result, out / "cases" / case.key)
        results[case.key] = result
        print(f"case {len(results)}/{len(study.cases)} done: {case.name} "
              f"({result.seconds:.0f} s; {points['n']} points so far, "
              f"{time.perf_counter() - start:.0f} s elapsed)", file=stream, flush=True)

    def submit(case, base=None, families=None):
        return client.submit(run_case, case, study.resources, study.wind_speeds, store,
                             base=base, families=families, key=f"awesopt-case-{case.key}-{case.digest}"
                             + ("-from-base" if base else ""), pure=False, retries=1)

    try:
        if client.dashboard_link:
            print(f"Dask dashboard: {client.dashboard_link}", file=stream, flush=True)
        client.subscribe_topic(PROGRESS_TOPIC,
                               lambda event: shown(CaseProgress.from_event(event[1])))

        def alone(case, base=None, families=None):   # a case on the whole cluster, here
            try:
                finished(case, run_on_cluster(
                    case, study.resources, study.wind_speeds, store, client,
                    lambda step: shown(CaseProgress.of(case.key, step)), base=base,
                    families=families))
            except Exception as exc:         # its own error: the others go on (cold if the base)
                failures[case.key] = f"{type(exc).__name__}: {exc}"
                print(f"case failed: {case.name}: {failures[case.key]}", file=stream,
                      flush=True)

        base_case, base, families = study.cases[0], None, None
        if study.from_base and base_case in pending:
            alone(base_case, first)
        if study.from_base:
            base = base_cycles(results.get(base_case.key))
            families = base_families(study, results.get(base_case.key))
        rest = [c for c in pending if c is not base_case or not study.from_base]
        if len(rest) == 1 and len(client.scheduler_info()["workers"]) > 1:
            alone(rest[0], *((base, families) if rest[0] is not base_case else (first,)))
            rest = []
        futures = {submit(c, *((base, families) if c is not base_case else (first,))): c
                   for c in rest}
        for future in as_completed(futures):
            case = futures[future]
            try:
                result = future.result()
            except Exception as exc:        # a case's own error: the others go on
                failures[case.key] = f"{type(exc).__name__}: {exc}"
                print(f"case failed: {case.name}: {failures[case.key]}", file=stream, flush=True)
                result = None
            finished(case, result)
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
    # an interrupt inside one of the client's calls leaves Dask's event loop cancelling it, which
    # logs a traceback of its own after awesopt's one line: not a failure of the run
    logging.getLogger("tornado.application").setLevel(logging.CRITICAL)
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
