"""What an entry point sets (runtime.py)."""

import os
import platform
import subprocess
import sys
import warnings

import pytest

from awesopt import load_preset, runtime
from awesopt.cycle.solver import CycleSolver
from awesopt.errors import AwesoptWarning


def test_one_blas_thread_unless_the_user_chose(monkeypatch):
    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    runtime.limit_blas_threads()
    assert os.environ["OMP_NUM_THREADS"] == "1"
    monkeypatch.setenv("OMP_NUM_THREADS", "4")
    runtime.limit_blas_threads()
    assert os.environ["OMP_NUM_THREADS"] == "4"


def test_a_solver_build_warns_when_nothing_limited_the_threads(monkeypatch):
    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    with pytest.warns(AwesoptWarning, match="OMP_NUM_THREADS is not set"):
        runtime.warn_if_blas_threads_unset()
    monkeypatch.setenv("OMP_NUM_THREADS", "1")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        runtime.warn_if_blas_threads_unset()


CHURN = """
import resource, sys
from awesopt import runtime
set_ = runtime.reuse_freed_memory() if sys.argv[1] == "reuse" else False
def churn():                  # 32 MB in 64 kB blocks from the heap, written, freed, ten times
    for _ in range(10):
        blocks = [bytearray(64 * 2**10) for _ in range(500)]
        del blocks
churn()
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
churn()
print(set_, resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
"""


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="M_TOP_PAD is glibc's")
def test_freed_memory_is_reused_instead_of_faulted_back_in():
    def faults(mode):
        out = subprocess.run([sys.executable, "-c", CHURN, mode], capture_output=True,
                             text=True, check=True).stdout.split()
        return out[0] == "True", int(out[1])
    set_, faulted = faults("default")
    assert not set_ and faulted > 20000           # measured about 80000: 8192 pages x 10
    set_, reused = faults("reuse")
    assert set_ and reused < 100                  # measured 0


def test_a_solver_build_keeps_freed_memory(monkeypatch):
    calls = []
    monkeypatch.setattr("awesopt.cycle.solver.reuse_freed_memory", lambda: calls.append(1))

    def stop(*args, **kwargs):                     # before the model: nothing more to build
        raise LookupError("stopped")
    monkeypatch.setattr("awesopt.cycle.solver.TetheredAircraft", stop)
    with pytest.raises(LookupError, match="stopped"):
        CycleSolver(load_preset("ap2"))
    assert calls == [1]


def test_under_pythons_own_handler_a_ctrl_c_in_a_solver_call_is_raised_when_the_call_ends():
    # a KeyboardInterrupt raised inside CasADi's calls back into Python can be lost there (the
    # suite's test of an interrupted cold solve ran it to its end twice, under load): inside
    # the call Ctrl-C is only remembered, so IPOPT's callback can stop the solve, then raised
    import signal
    import time

    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    reached_the_end = False
    with pytest.raises(KeyboardInterrupt) as info:
        with runtime.interrupts_deferred():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.2)                                   # not raised in here
            assert runtime.interrupted().signum == signal.SIGINT   # what the callback reads
            reached_the_end = True
    assert reached_the_end and isinstance(info.value, runtime.Interrupted)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler   # given back
    assert runtime.interrupted() is None                                   # and forgotten
    with runtime.interrupts_deferred():                       # the next call starts clean
        pass
