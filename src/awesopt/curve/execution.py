"""Where a sweep's solves run: one solve as a picklable request, the function a worker runs
for it, this process's solver cache, and the executors (in this process, or none at all: a curve
rebuilt from its store; a pool of processes is :func:`awesopt.runtime.process_pool`; a Dask
cluster's, :func:`dask_client`, serves a study's cases and one curve's solves alike)."""

from __future__ import annotations

import concurrent.futures as futures
import contextlib
import hashlib
import os
from dataclasses import dataclass

from awesopt.config import Configuration, dumps
from awesopt.cycle.result import CycleResult
from awesopt.cycle.solver import CycleSolver
from awesopt.errors import InputError
from awesopt.ocp.guess import GUESSES
from awesopt.runtime import limit_blas_threads

#: Seconds to reach a Dask scheduler given by address.
CONNECT_TIMEOUT = 10
#: Where a local cluster's dashboard listens: this machine only (it has no authentication).
DASHBOARD_ADDRESS = "127.0.0.1:0"


@dataclass(frozen=True)
class Request:
    """One solve: cold from a named guess, or warm from a cycle."""

    wind: float
    warm_start: CycleResult | None = None
    guess: str = ""
    intervals: int = 0                     # another grid than the configuration's (refinement)
    max_iterations: int | None = None      # a lower iteration limit for a warm start


class SolverCache:
    """The solvers of this process, one per configuration (by its digest), built on first use.

    A solver costs seconds to build, so it is built once per process and configuration. The
    cache of a process is :data:`SOLVERS`: a sweep's forked workers inherit their parent's (the
    built problem, not rebuilt), and a sweep given a solver lends it there for its duration
    (:meth:`lent`)."""

    def __init__(self):
        self._solvers: dict[str, CycleSolver] = {}

    @staticmethod
    def key(configuration: Configuration) -> str:
        return hashlib.sha256(dumps(configuration).encode()).hexdigest()

    def get(self, configuration: Configuration) -> CycleSolver:
        """The configuration's solver, built on first use."""
        key = self.key(configuration)
        if key not in self._solvers:
            self._solvers[key] = CycleSolver(configuration)
        return self._solvers[key]

    @contextlib.contextmanager
    def lent(self, configuration: Configuration, solver: CycleSolver | None = None):
        """For the block: ``solver`` (or the one cached, or a new one) is the configuration's;
        after it, the cache is as before."""
        key = self.key(configuration)
        previous = self._solvers.get(key)
        self._solvers[key] = solver or previous or CycleSolver(configuration)
        try:
            yield self._solvers[key]
        finally:
            if previous is None:
                self._solvers.pop(key, None)
            else:
                self._solvers[key] = previous


#: This process's solvers (forked workers inherit the parent's).
SOLVERS = SolverCache()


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
