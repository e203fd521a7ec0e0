"""This process's solvers, one per configuration, built on first use and lent to the worker
processes forked from it: the one lending of a built problem, for a sweep's solves
(:mod:`awesopt.curve.execution`) and for the starts of a search at one speed
(:mod:`awesopt.cycle.multistart`)."""

from __future__ import annotations

import contextlib
import hashlib

from awesopt.config import Configuration, dumps
from awesopt.cycle.solver import CycleSolver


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
