"""Where a sweep's solves run: its setup (:class:`RunSetup`), one solve as a picklable request,
the function a worker runs for it (with this process's solvers, :data:`~awesopt.cycle.solvers.SOLVERS`),
and the executors (in this process, or none at all: a curve
rebuilt from its store; a pool of processes is :func:`awesopt.runtime.process_pool`; a Dask
cluster's, :func:`dask_client`, serves a study's cases and one curve's solves alike)."""

from __future__ import annotations

import concurrent.futures as futures
import dataclasses
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from awesopt.config import Configuration
from awesopt.cycle.result import CycleResult
from awesopt.cycle.solver import CycleSolver
from awesopt.cycle.solvers import SOLVERS
from awesopt.errors import InputError
from awesopt.ocp.guess import GUESSES
from awesopt.runtime import limit_blas_threads

#: Seconds to reach a Dask scheduler given by address.
CONNECT_TIMEOUT = 10
#: Where a local cluster's dashboard listens: this machine only (it has no authentication).
DASHBOARD_ADDRESS = "127.0.0.1:0"


if TYPE_CHECKING:
    from awesopt.curve.ledger import ProgressCallback

__all__ = ["SOLVERS", "InlineExecutor", "NotStored", "Request", "RunSetup", "StoredOnly",
           "dask_client", "solve_request"]


@dataclass(frozen=True)
class RunSetup:
    """Where and how a sweep runs; none of it changes the curve.

    Attributes
    ----------
    store : path, optional
        Folder of the solved points (locked for the run; a rerun resumes); none: in memory.
    workers : int, optional
        Processes that solve: 1 (in this process) or more (a pool of forked processes that
        inherit the built problem); :func:`awesopt.curve.sweep.sweep` takes none as the
        command line's, the cores up to 2 (:func:`awesopt.runtime.default_workers`), a
        :class:`~awesopt.curve.sweep.Sweep` as 1.
    executor : concurrent.futures.Executor, optional
        Run the solves there instead (e.g. a Dask client's executor).
    solver : CycleSolver, optional
        A solver already built for this configuration (reused in this process and, forked, by
        the workers).
    progress : callable, optional
        ``progress(step)`` after each step (:class:`~awesopt.curve.ledger.SweepProgress`): each
        cold start of the search, each point of a pass.
    ahead : bool
        Make the infill's first solves ahead on a worker that the continuation leaves idle
        (:class:`~awesopt.curve.infill.SolvesAhead`).
    """

    store: str | Path | None = None
    workers: int | None = None
    executor: futures.Executor | None = None
    solver: CycleSolver | None = None
    progress: ProgressCallback | None = None
    ahead: bool = True

    @classmethod
    def of(cls, setup: RunSetup | None = None, **options) -> RunSetup:
        """``setup`` (default: the defaults) with ``options`` (names of its fields) set.

        Raises
        ------
        TypeError
            For a name that is not a field.
        """
        unknown = sorted(set(options) - {f.name for f in dataclasses.fields(cls)})
        if unknown:
            raise TypeError(f"{unknown[0]!r}: not a setting of a sweep's run (RunSetup)")
        return dataclasses.replace(setup or cls(), **options)

    def replace(self, **changes) -> RunSetup:
        return dataclasses.replace(self, **changes)

    def checked(self) -> RunSetup:
        """This setup with its workers given (1 for none).

        Raises
        ------
        ValueError
            For workers that are not an integer >= 1.
        """
        workers = 1 if self.workers is None else self.workers
        if not (isinstance(workers, int) and workers >= 1):
            raise ValueError(f"workers = {workers!r}: must be an integer >= 1")
        return self.replace(workers=workers)


@dataclass(frozen=True)
class Request:
    """One solve: cold from a named guess, or warm from a cycle."""

    wind: float
    warm_start: CycleResult | None = None
    guess: str = ""
    intervals: int = 0                     # another grid than the configuration's (refinement)
    max_iterations: int | None = None      # a lower iteration limit for a warm start


def solve_request(configuration: Configuration, request: Request) -> CycleResult:
    """Run one solve in this process, with the configuration's solver from :data:`SOLVERS`.

    This is what a worker executes; it is a plain module-level function of picklable
    arguments, so any :class:`concurrent.futures.Executor` can run it (a Dask worker started
    by hand gets one BLAS thread here, before its first solver loads OpenBLAS).
    """
    limit_blas_threads()
    solver = SOLVERS.get(configuration)
    if request.intervals:
        solver = solver.refined(request.intervals)
    if request.warm_start is not None:
        return solver.warm(request.wind, request.warm_start, fallback=False,
                           max_iterations=request.max_iterations)
    return solver.cold(request.wind, GUESSES[request.guess])


class InlineExecutor(futures.Executor):
    """Runs each submitted call at once, in this process (the one-worker executor).

    An interrupt (Ctrl-C, SIGTERM) is delivered through its call's future, so that the solves
    finished before it are still read and stored; every later submission then fails at once with
    it, without starting (once, the next solve's build of several seconds ran first)."""

    def __init__(self):
        self._interrupt: KeyboardInterrupt | None = None

    def submit(self, fn, /, *args, **kwargs):
        future: futures.Future = futures.Future()
        if self._interrupt is not None:
            future.set_exception(self._interrupt)
            return future
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:                     # delivered through the future
            if isinstance(exc, KeyboardInterrupt):
                self._interrupt = exc
            future.set_exception(exc)
        return future


class NotStored(LookupError):
    """A sweep on :class:`StoredOnly` needed a solve that its store does not hold."""


class StoredOnly(futures.Executor):
    """An executor that runs nothing: a sweep on it rebuilds a finished curve from its store
    alone (a study's finished case, read back as data), and stops with :class:`NotStored` at
    the first solve the store does not hold."""

    def submit(self, fn, /, *args, **kwargs):
        future: futures.Future = futures.Future()
        request = next((a for a in args if isinstance(a, Request)), None)
        future.set_exception(NotStored(f"a solve at {request.wind:g} m/s is not in the store"
                                       if request else "a solve is not in the store"))
        return future


def dask_client(scheduler: str | None, workers: int | None = None,
                dashboard: str = DASHBOARD_ADDRESS):
    """A Dask client of the scheduler at ``scheduler`` (``tcp://host:8786``), or of a new local
    cluster of single-threaded worker processes (one per core unless ``workers``) whose
    dashboard listens at ``dashboard``: (client, the local cluster or None). A study runs its
    cases there; a sweep's solves run on ``client.get_executor()``.

    Raises
    ------
    InputError
        When the scheduler cannot be reached within :data:`CONNECT_TIMEOUT`, or is not Dask's.
    """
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
