"""The test suite is an entry point like the CLI: one BLAS thread (awesopt.runtime) before any
solver is built, so that iteration counts are reproducible. The solved AP2 cycle that several
modules' tests read is solved once per session here. The user's cache of solved points is off
(every test solves what it asks, and nothing is written outside its folders); the cache's tests
turn it on in a folder of their own."""

import os

import pytest

from awesopt.runtime import limit_blas_threads

limit_blas_threads()
os.environ["AWESOPT_CACHE"] = "off"


@pytest.fixture(autouse=True)
def one_process_by_default(monkeypatch):
    """The tests' stand-in solvers record their calls in this process: a sweep or a search that
    a test runs without naming its workers runs in it (the API's default is the command line's,
    the cores up to 2: tests/test_api.py checks that default with the real one)."""
    from awesopt import runtime

    monkeypatch.setattr(runtime, "default_workers", lambda: 1)


@pytest.fixture(scope="session")
def solver():
    """The AP2 on 30 intervals of degree 4 (a coarser grid than the default, for speed)."""
    from awesopt import load_preset
    from awesopt.config import replace
    from awesopt.cycle.solver import CycleSolver

    return CycleSolver(replace(load_preset("ap2"), numerics={"intervals": 30, "degree": 4}))


@pytest.fixture(scope="session")
def cycle10(solver):
    """The cold-started power-optimal cycle at 10 m/s."""
    return solver.cold(10.0)
