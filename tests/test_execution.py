"""Where a sweep's solves run (awesopt.curve.execution, awesopt.cycle.solvers): its setup record,
the solve a worker runs for a request with the solver its process holds, the lending of a built
solver, and the two executors of this process."""

import pytest
from stubs import CONFIG, FamilySolver

from awesopt.curve.execution import (
    InlineExecutor,
    NotStored,
    Request,
    RunSetup,
    StoredOnly,
    solve_request,
)
from awesopt.cycle.solvers import SOLVERS


def test_a_run_setup_names_a_wrong_setting_and_wrong_workers_in_one_line():
    assert RunSetup.of(workers=2).workers == 2 and RunSetup.of().ahead is True
    assert RunSetup.of(RunSetup(store="x"), ahead=False) == RunSetup(store="x", ahead=False)
    with pytest.raises(TypeError, match="'worker': not a setting of a sweep's run"):
        RunSetup.of(worker=2)
    assert RunSetup().checked().workers == 1                  # a Sweep's default
    for bad in (0, 1.5, "2"):
        with pytest.raises(ValueError, match=f"workers = {bad!r}: must be an integer >= 1"):
            RunSetup(workers=bad).checked()


def test_a_request_runs_on_the_solver_lent_to_this_process_and_the_lending_ends_with_the_block():
    stub = FamilySolver(factor=lambda f, w: 2.0, cold=lambda g, w: "B")
    key = SOLVERS.key(CONFIG)
    assert key not in SOLVERS._solvers
    with SOLVERS.lent(CONFIG, stub) as lent:
        assert lent is stub and SOLVERS.get(CONFIG) is stub
        cold = solve_request(CONFIG, Request(10.0, guess="circle"))
        assert cold.message == "B" and cold.average_power == pytest.approx(20000.0)
        warm = solve_request(CONFIG, Request(11.0, warm_start=cold, max_iterations=77))
        assert warm.message == "B" and stub.limits == [(11.0, 77)]      # the limit handed on
        refined = solve_request(CONFIG, Request(11.0, warm_start=cold, intervals=45))
        assert stub.calls[-1] == (11.0, "B@45")                          # on the finer grid
        assert refined.verified
    assert key not in SOLVERS._solvers                                  # as before the block


def test_the_inline_executor_delivers_an_interrupt_through_its_future_and_starts_nothing_after():
    ran = []

    def solve(n):
        ran.append(n)
        if n == 2:
            raise KeyboardInterrupt
        return n

    executor = InlineExecutor()
    assert executor.submit(solve, 1).result() == 1
    stopped = executor.submit(solve, 2)
    with pytest.raises(KeyboardInterrupt):
        stopped.result()
    later = executor.submit(solve, 3)
    with pytest.raises(KeyboardInterrupt):
        later.result()
    assert ran == [1, 2]                                               # 3 never started
    failing = InlineExecutor().submit(lambda: 1 / 0)
    assert isinstance(failing.exception(), ZeroDivisionError)          # an error: its future's


def test_stored_only_runs_nothing_and_names_the_speed_it_lacks():
    future = StoredOnly().submit(solve_request, CONFIG, Request(12.5, guess="circle"))
    assert future.done()
    with pytest.raises(NotStored, match="a solve at 12.5 m/s is not in the store"):
        future.result()
    assert str(StoredOnly().submit(print).exception()) == "a solve is not in the store"
