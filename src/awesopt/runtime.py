"""What a process that runs awesopt's solvers should set, and when: its entry points (the CLI,
the benchmarks, the test suite) call :func:`limit_blas_threads` before the first solver is built,
and the CLI turns SIGINT and SIGTERM into :class:`Interrupted` (:func:`interrupts_raise`); a
long build runs where a signal can reach it (:func:`interruptible`); solves spread over worker
processes that die with their parent (:func:`process_pool`). The library itself changes nothing
in the process at import; building a solver keeps the C library's freed memory for reuse
(:func:`reuse_freed_memory`).
"""

from __future__ import annotations

import atexit
import concurrent.futures as futures
import contextlib
import ctypes
import functools
import multiprocessing
import os
import select
import signal
import sys
import threading
import time
import warnings

from awesopt.errors import AwesoptWarning

#: The variable that sets the threads of the OpenBLAS bundled with CasADi (an OpenMP build).
BLAS_THREADS = "OMP_NUM_THREADS"
#: glibc's ``mallopt`` parameter M_TOP_PAD, and the padding :func:`reuse_freed_memory` sets [B].
_M_TOP_PAD, TOP_PAD = -2, 128 * 2**20


def default_workers() -> int:
    """The processes that solve by default, in the command line and the API alike: the cores, up
    to 2 (a sweep has two continuation passes at a time; the family search's cold starts)."""
    return min(2, os.cpu_count() or 1)


def solving_workers(workers: int | None) -> int:
    """What a solving call of the API does first, as the command line does: one BLAS thread
    (:func:`limit_blas_threads`); returns its processes, ``workers`` or by default
    :func:`default_workers`."""
    limit_blas_threads()
    return default_workers() if workers is None else workers


def limit_blas_threads() -> None:
    """One BLAS thread for this process and the processes it starts, unless the user chose
    otherwise (``OMP_NUM_THREADS`` already set).

    IPOPT's MUMPS calls the OpenBLAS bundled with CasADi, whose threads on the NLP's small dense
    fronts mostly contend (docs/tuning.md), and whose parallel sums make iteration counts differ
    in the last digits from run to run.
    OpenBLAS reads the variable once, when the first solver loads it: the command line, a
    sweep and :func:`awesopt.cycle.solver.solve_cycle` call this first, so a script need not.
    """
    os.environ.setdefault(BLAS_THREADS, "1")


@functools.cache
def reuse_freed_memory() -> bool:
    """Keep freed memory in this process for reuse rather than give it back to the system at
    once (glibc's M_TOP_PAD, :data:`TOP_PAD`), where the C library is glibc; returns whether
    it was set. Each :class:`~awesopt.cycle.solver.CycleSolver` calls it when built (once a
    process: a forked worker inherits it).

    Every factorisation of IPOPT's KKT matrix allocates MUMPS's work arrays anew and frees them;
    without the padding glibc returns that memory to the system each time and the next
    factorisation faults it back in, page by page (``benchmarks/memory_reuse.py``,
    docs/tuning.md). The iterates are the same to the bit.
    """
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):               # not glibc (macOS, Windows)
        return False
    return bool(mallopt(_M_TOP_PAD, TOP_PAD))


def warn_if_blas_threads_unset() -> None:
    """A warning, at a solver's build, when nothing limited the BLAS threads (see
    :func:`limit_blas_threads`): the results stay valid but slower and not reproducible to the
    iteration."""
    if BLAS_THREADS not in os.environ:
        warnings.warn(f"{BLAS_THREADS} is not set: IPOPT's linear algebra may run several "
                      "OpenBLAS threads, slower on small machines and not reproducible to the "
                      f"iteration; set {BLAS_THREADS}=1 (awesopt.runtime.limit_blas_threads()) "
                      "before the first solve", AwesoptWarning, stacklevel=3)


class Interrupted(KeyboardInterrupt):
    """The process was asked to stop (SIGINT, Ctrl-C, or SIGTERM) while awesopt worked.

    A solve that it stops is discarded, never taken for a failed step: nothing of it is stored.

    Attributes
    ----------
    signum : int
        The signal (``signal.SIGINT``, ``signal.SIGTERM`` or ``signal.SIGHUP``).
    """

    def __init__(self, signum: int = signal.SIGINT):
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)

    @property
    def exit_status(self) -> int:
        """The shell's status of a process ended by this signal: 128 + its number (130, 143)."""
        return 128 + self.signum


#: The signal that interrupted this process, once one has (see :func:`interrupts_raise`).
_received: list[int] = []
#: How many blocks defer an interrupt (:func:`interrupts_deferred`) now.
_deferring: list[int] = [0]


def interrupted() -> Interrupted | None:
    """The interrupt this process received under :func:`interrupts_raise`, or None.

    The solver reads it after each IPOPT call: CasADi turns an exception raised inside IPOPT's
    callbacks into the return status ``NonIpopt_Exception_Thrown``, which must not pass for an
    ordinary failed homotopy step.
    """
    return Interrupted(_received[0]) if _received else None


def _raise(signum, frame) -> None:
    if not _received:
        _received.append(signum)
    if not _deferring[0]:
        raise Interrupted(signum)


@contextlib.contextmanager
def interrupts_deferred():
    """Around a call into a solver: an interrupt under :func:`interrupts_raise` is only
    remembered, not raised, inside it. IPOPT's iteration callback then stops the solve at the
    next iteration (:class:`awesopt.ocp.solver.IterationLimit`), and the caller raises
    :func:`interrupted` after it, once the solver has returned cleanly.

    Under Python's own SIGINT handler (a library's caller, a notebook), Ctrl-C is remembered in
    the same way for the block's duration, in the main thread, and raised as :class:`Interrupted`
    (a KeyboardInterrupt) when it ends: no KeyboardInterrupt is then raised inside CasADi's
    calls back into Python, where one has been lost (the solve ran to its end, CHANGELOG
    0.16.1)."""
    claimed, caught = False, None
    _deferring[0] += 1
    try:
        if (threading.current_thread() is threading.main_thread()
                and signal.getsignal(signal.SIGINT) is signal.default_int_handler):
            signal.signal(signal.SIGINT, _raise)
            claimed = True
        yield
    finally:
        if claimed:
            signal.signal(signal.SIGINT, signal.default_int_handler)
            caught = _received[0] if _received else None
            _received.clear()
        _deferring[0] -= 1
    if caught is not None:
        raise Interrupted(caught)


#: The signals that stop a command: Ctrl-C, a kill, and a closed terminal (SIGHUP, POSIX only).
STOP_SIGNALS = tuple(s for s in (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGHUP", None))
                     if s is not None)


@contextlib.contextmanager
def interrupts_raise(signals=STOP_SIGNALS):
    """For its duration, SIGINT, SIGTERM and SIGHUP raise :class:`Interrupted` in the main thread (and
    are remembered, :func:`interrupted`), so that a command stops within an IPOPT iteration with
    its store intact; the previous handlers come back on exit. Outside the main thread it does
    nothing (Python delivers signals to the main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _said[0] = False
    previous = {s: signal.signal(s, _raise) for s in signals}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        _received.clear()


#: Seconds a command may take to stop after an interrupt before :func:`stop_deadline` ends it.
STOP_DEADLINE = 2.0
#: Whether the interrupted command's line has been written (:func:`say_stopped`), and its lock.
_said: list[bool] = [False]
_said_lock = threading.Lock()


def say_stopped(line: str) -> None:
    """Write an interrupted command's one line to stderr, once in the process, whoever gets
    there first: the command's own exit or :func:`stop_deadline`'s."""
    with _said_lock:
        if not _said[0]:
            _said[0] = True
            print(line, file=sys.stderr, flush=True)


@contextlib.contextmanager
def stop_deadline(line: str, seconds: float = STOP_DEADLINE, signals=STOP_SIGNALS):
    """For its duration, a stop signal (Ctrl-C, SIGTERM, SIGHUP) ends the process within
    ``seconds`` whatever the main thread is doing: if the command has not left by then, its
    child processes are killed, ``line`` is written (:func:`say_stopped`) and the process exits
    with the signal's status (128 + its number) at once.

    The command's own stop (an :class:`Interrupted` at the next IPOPT iteration, the helper of
    a build abandoned) takes well under a second; this is the bound on it, for a main thread
    held where no Python handler can run (in a C++ call). The C-level handler writes each
    signal to a wake-up pipe (:func:`signal.set_wakeup_fd`) that a daemon thread watches, so
    the bound holds however long that call is. Ending there is no worse than a kill: every
    piece of work is stored atomically the moment it ends. For an entry point (the command
    line), not for a library's caller: outside the main thread it does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    numbers = {int(s) for s in signals}
    read, write = os.pipe()
    os.set_blocking(write, False)
    previous = signal.set_wakeup_fd(write, warn_on_full_buffer=False)
    left = threading.Event()

    def watch():
        while not left.is_set():
            select.select([read], [], [])
            stops = [b for b in os.read(read, 64) if b in numbers]
            if stops and not left.is_set():
                if not left.wait(seconds):
                    _end_now(stops[0], line)
                return

    watcher = threading.Thread(target=watch, name="awesopt-stop-deadline", daemon=True)
    watcher.start()
    try:
        yield
    finally:
        left.set()
        signal.set_wakeup_fd(previous)
        os.write(write, b"\0")                    # wakes the watcher, which then returns
        watcher.join()
        os.close(read)
        os.close(write)


def _end_now(signum: int, line: str) -> None:
    """The end :func:`stop_deadline` forces: the children killed, the line, the exit."""
    for child in multiprocessing.active_children():
        child.kill()
    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        pass
    say_stopped(line)
    os._exit(128 + signum)


def interruptible(build, /, *args, **kwargs):
    """``build(*args, **kwargs)``, run in a helper thread while the main thread waits for it in
    short waits that a signal interrupts: for a long call into C++ that holds no Python state
    and releases the GIL, such as CasADi's ``nlpsol`` (3 to 8 s), during which the main thread
    could not otherwise run a signal handler. Under :func:`interrupts_raise`, Ctrl-C then stops
    the command at once, not at the end of the call (the helper, a daemon thread, is abandoned:
    :func:`abandoned`). Outside the main thread the call runs in place.
    """
    if threading.current_thread() is not threading.main_thread():
        return build(*args, **kwargs)
    outcome: dict = {}
    done = threading.Event()

    def target():
        try:
            outcome["value"] = build(*args, **kwargs)
        except BaseException as exc:                    # handed to the waiting thread
            outcome["error"] = exc
        finally:
            done.set()

    threading.Thread(target=target, name=f"awesopt-{getattr(build, '__name__', 'build')}",
                     daemon=True).start()
    # an Event, not Thread.join: a join that a signal interrupts marks the running thread as
    # stopped (CPython 3.11), and the interpreter's exit would then tear down under it
    try:
        while not done.wait(0.05):
            pass
    except BaseException:
        _abandon(done)
        raise
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]


#: The "finished" events of :func:`interruptible` helpers whose caller was interrupted.
_abandoned: list[threading.Event] = []


def _abandon(done: threading.Event) -> None:
    """Remember an abandoned helper; the first time, make the interpreter's exit wait for such
    helpers: a thread still inside CasADi while the interpreter tears down aborts the process
    (seen: SIGABRT, "pure virtual method called"). The command line leaves at once instead
    (:func:`abandoned`)."""
    if not _abandoned:
        atexit.register(lambda: [d.wait() for d in _abandoned])
    _abandoned.append(done)


def abandoned() -> bool:
    """Whether an interrupted :func:`interruptible` call still runs in its helper thread: a
    command line that ends then should leave with ``os._exit`` (its output flushed)."""
    return not all(d.is_set() for d in _abandoned)


def ignore_interrupts() -> None:
    """In a worker process of a sweep: SIGINT and SIGTERM ignored. A Ctrl-C reaches the whole
    process group; the sweep's process alone decides, and it kills its workers at once
    (:func:`process_pool`), so a worker never reports a half-done solve."""
    for s in STOP_SIGNALS:
        signal.signal(s, signal.SIG_IGN)


def _start_worker() -> None:
    """In a worker: leave interrupts to the sweep's process (:func:`ignore_interrupts`), and
    exit as soon as that process is gone (killed, even with -9), instead of solving on for
    nobody."""
    ignore_interrupts()
    parent = multiprocessing.parent_process()

    def watch():
        while parent is None or parent.is_alive():
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


class _Pool(futures.ProcessPoolExecutor):
    """A process pool whose workers die with the block that uses it when that block ends on an
    exception (an interrupt above all): their half-done solves are of no use, and waiting for
    them took minutes."""

    def __exit__(self, kind, value, traceback):
        if kind is None:
            return super().__exit__(kind, value, traceback)
        processes = list((self._processes or {}).values())   # the executor's own table
        self.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.kill()
        for process in processes:
            process.join()
        return False


def process_pool(workers: int) -> futures.Executor:
    """A pool of ``workers`` processes, forked where the platform can (each inherits the built
    problem), spawned elsewhere (each builds its own). Used as a context manager, it waits for
    its workers on a normal exit and kills them on an exception."""
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
    return _Pool(max_workers=workers, mp_context=context, initializer=_start_worker)
