"""Interrupts, hostile files, sizes and file-system faults (issue 18): each stops with one line and
its exit status, stores nothing half-done or changed, runs nothing a file says, and a rerun
resumes. The whole-command interrupt test, with the real solver at random moments, is in
test_store.py (benchmarks/kill_resume.py)."""

import errno
import json
import os
import pickle
import signal
import socket
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import pytest

from awesopt.ocp.guess import GUESSES
from awesopt import runtime
from awesopt import study as study_module
from awesopt.config import ConfigError
from awesopt.curve.power_curve import PowerCurvePoint, Provenance
from awesopt.curve.store import PointStore
from awesopt.curve.sweep import SweepPolicy, sweep
from awesopt.errors import AwesoptWarning
from awesopt.files import NotARegularFile, read_regular, write_atomically
from awesopt.outputs.write import run_study, write_study
from awesopt.curve import execution
from awesopt.study import spec as study_spec

from command import one_line, run
from stubs import CONFIG, FamilySolver

ROOT = Path(__file__).parent.parent
SRC = str(ROOT / "src")


# ---- interrupts ----------------------------------------------------------------------------

def test_sigint_and_sigterm_raise_interrupted_with_the_shells_exit_status():
    default = signal.getsignal(signal.SIGTERM)
    for signum, status in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
        with pytest.raises(runtime.Interrupted) as info:
            with runtime.interrupts_raise():
                os.kill(os.getpid(), signum)
                time.sleep(5)
        assert info.value.signum == signum and info.value.exit_status == status
        assert runtime.interrupted() is None              # forgotten once the block is left
    assert signal.getsignal(signal.SIGTERM) is default    # the handlers are given back


def test_an_interrupt_inside_a_deferred_block_is_remembered_then_raised_by_the_caller():
    with pytest.raises(runtime.Interrupted):
        with runtime.interrupts_raise():
            with runtime.interrupts_deferred():
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(0.2)                           # not raised in here
                assert runtime.interrupted().signum == signal.SIGINT
            raise runtime.interrupted()


def _interrupt_after(seconds: float) -> threading.Timer:
    timer = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    return timer


@pytest.mark.slow
@pytest.mark.parametrize("handler", ["awesopt", "python"])
def test_an_interrupted_ipopt_solve_is_raised_not_taken_for_a_failed_step(solver, handler):
    # CasADi turns a Ctrl-C inside IPOPT into NonIpopt_Exception_Thrown; the homotopy once took
    # that for a failed step, went on down its ladder and stored a worse optimum
    with runtime.interrupts_raise() if handler == "awesopt" else _nothing():
        timer = _interrupt_after(1.0)
        start = time.perf_counter()
        with pytest.raises(KeyboardInterrupt):
            solver.cold(10.0)
        timer.join()
    assert time.perf_counter() - start < 3.0             # measured: 1.02 s


def test_a_keyboard_interrupt_in_ipopts_own_callback_is_raised_not_taken_for_the_limit(
        solver, monkeypatch):
    # under Python's own handler the KeyboardInterrupt can land in the iteration callback's
    # Python code; CasADi then reports User_Requested_Stop, and the homotopy took that for a
    # step stopped at its iteration limit and returned a failed cycle (seen in CI, 2026-12-16)
    from awesopt.ocp.solver import IterationLimit
    plain = IterationLimit.eval

    def interrupted_at_the_fifth(self, arg):
        if self.count == 4:
            self.count += 1
            raise KeyboardInterrupt
        return plain(self, arg)

    monkeypatch.setattr(IterationLimit, "eval", interrupted_at_the_fifth)
    with pytest.raises(KeyboardInterrupt):
        solver.cold(10.0)


@pytest.mark.slow
def test_ctrl_c_during_a_solvers_build_stops_at_once(solver):
    # CasADi's nlpsol holds the main thread for 3 s (30 intervals; 3.5 s on the default grid);
    # a Ctrl-C in it once waited for the build, then for the next solve's build too. An
    # instance is built on its first solve
    from awesopt.ocp.solver import IpoptSolver
    fresh = IpoptSolver(solver.ocp._nlp, solver.numerics)
    with runtime.interrupts_raise():
        timer = _interrupt_after(0.3)
        start = time.perf_counter()
        with pytest.raises(runtime.Interrupted):
            fresh._built("_cold_solver", {})
        stopped = time.perf_counter() - start
        timer.join()
    assert stopped < 1.0, stopped                           # measured: 0.30 s (the build: 2.8 s)
    assert runtime.abandoned()                              # the build goes on in its helper


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


class _InterruptedAt(FamilySolver):
    """The stand-in, interrupted (as Ctrl-C under the CLI) at its ``at``-th solve."""

    def __init__(self, at, **kwargs):
        super().__init__(**kwargs)
        self.at = at

    def _solve(self, *args, **kwargs):
        if len(self.calls) + 1 == self.at:
            raise runtime.Interrupted(signal.SIGINT)
        return super()._solve(*args, **kwargs)


def _records(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.glob("*/*/w_*/point.json")}


SPEEDS = [9.0, 9.5, 10.0, 10.5, 11.0]


def test_an_interrupted_sweep_stores_nothing_of_the_interrupted_solve_and_resumes_exactly(
        tmp_path):
    reference = sweep(CONFIG, SPEEDS, store=tmp_path / "reference", solver=FamilySolver(),
                      policy=SweepPolicy(anchors=(10,)))
    for at in (1, 3, 6):
        folder = tmp_path / f"at-{at}"
        stub = _InterruptedAt(at)
        with pytest.raises(runtime.Interrupted):
            sweep(CONFIG, SPEEDS, store=folder, solver=stub, policy=SweepPolicy(anchors=(10,)))
        assert len(_records(folder)) == at - 1            # each finished solve, not the stopped one
        assert len(stub.calls) == at - 1                  # and no solve started after it (the
        # one-process executor once held the interrupt in its future and went on to the next)
        again = sweep(CONFIG, SPEEDS, store=folder, solver=FamilySolver(), policy=SweepPolicy(anchors=(10,)))
        assert [(p.status, p.power, p.source) for p in again.points] == \
            [(p.status, p.power, p.source) for p in reference.points]


def test_an_interrupt_kills_the_worker_processes_at_once(tmp_path):
    # two forked workers each in a 30 s solve; SIGINT in the sweep's process: it stops within
    # seconds and takes its workers with it (shutdown used to wait for the running solves)
    marker = tmp_path / "workers.txt"
    script = f"""
import os, sys, time
sys.path[:0] = [{SRC!r}, {str(Path(__file__).parent)!r}]
from stubs import CONFIG, FamilySolver
from awesopt.runtime import interrupts_raise
from awesopt.curve.sweep import SweepPolicy, sweep

class Slow(FamilySolver):
    def _solve(self, *args, **kwargs):
        with open({str(marker)!r}, "a") as fh:
            fh.write(f"{{os.getpid()}}\\n")
        time.sleep(30)
        return super()._solve(*args, **kwargs)

with interrupts_raise():
    sweep(CONFIG, [9.5, 10.0], solver=Slow(), workers=2, policy=SweepPolicy(anchors=(10,), starts=(('lemniscate', 0), ('circle', 0))))
"""
    process = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not marker.exists() or len(marker.read_text().split()) < 2:
        assert time.monotonic() < deadline and process.poll() is None
        time.sleep(0.1)
    workers = {int(w) for w in marker.read_text().split()}
    sent = time.perf_counter()
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=30)
    assert time.perf_counter() - sent < 5.0
    assert "Interrupted: SIGINT" in err
    assert not any(_alive(pid) for pid in workers)


@pytest.mark.parametrize("stuck", [True, False])
def test_a_stop_that_does_not_come_is_forced_within_the_deadline_with_its_one_line(tmp_path,
                                                                                    stuck):
    # the command's stop held up (here: a cleanup that sleeps; in the field, once, 8 s of a C++
    # call): stop_deadline kills the children, writes the line once and exits with 130 after
    # its 1 s; a stop that comes in time is the command's own, with the line once as well
    ready = tmp_path / "child.pid"
    script = f"""
import multiprocessing, os, sys, time
sys.path[:0] = [{SRC!r}]
from awesopt.cli.exits import INTERRUPTED_LINE
from awesopt.runtime import interrupts_raise, say_stopped, stop_deadline

def sleeper():
    time.sleep(60)

if __name__ == "__main__":
    child = multiprocessing.get_context("fork").Process(target=sleeper)
    child.start()
    with stop_deadline(INTERRUPTED_LINE, seconds=1.0):
        try:
            with interrupts_raise():
                open({str(ready)!r}, "w").write(str(child.pid))
                time.sleep(60)
        except KeyboardInterrupt:
            if {stuck!r}:
                time.sleep(60)
            child.kill()
            say_stopped(INTERRUPTED_LINE)
    sys.exit(5)
"""
    process = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not ready.exists() or not ready.read_text():
        assert time.monotonic() < deadline and process.poll() is None
        time.sleep(0.05)
    child = int(ready.read_text())
    sent = time.perf_counter()
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=30)
    seconds = time.perf_counter() - sent
    assert err.count("awesopt: interrupted; rerun the same command to resume") == 1, err
    if stuck:
        assert process.returncode == 130 and 1.0 <= seconds < 2.5
    else:
        assert process.returncode == 5 and seconds < 1.0
    time.sleep(0.2)
    assert not _alive(child)


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


# ---- legal inputs that crashed ---------------------------------------------------------------

@pytest.mark.parametrize("command", ["power-curve", "assess"])
def test_a_grid_wholly_above_the_envelope_limit_gives_every_point_infeasible(tmp_path, capsys,
                                                                             command):
    out = tmp_path / "out"
    code, _, err = run(capsys, command, "--wind-speeds", 22, 23, 0.5, "--out", out)
    assert code == 1 and "Traceback" not in err
    rows = (out / "power_curve.csv").read_text().splitlines()[1:]
    assert [r.split(",")[:2] for r in rows] == [["22.0", "infeasible"], ["22.5", "infeasible"],
                                                ["23.0", "infeasible"]]
    assert all("no periodic cycle exists at w_ref" in r for r in rows)
    names = ["power_curve.csv", "families.csv"] + (
        ["power_curve.awesio.yml", "summary.json", "assessment.png", "report.html"]
        if command == "assess" else ["power_curve.png"])
    assert all((out / n).stat().st_size > 0 for n in names)


def test_a_study_whose_every_case_failed_writes_its_table_and_figures(tmp_path):
    spec = study_module.loads('base = "ap2"\n[one_at_a_time]\n"envelope.altitude_min" = [130.0]\n')
    failed = study_module.StudyResult(spec, [], tmp_path, {c.key: "KilledWorker: gone"
                                                          for c in spec.cases})
    written = write_study(failed)
    assert {p.name for p in written} == {"study.csv", "study_aep.png", "study_power_curves.png",
                                         "study.html", "plotly.min.js", "config.toml",
                                         "manifest.json"}
    table = failed.table
    assert list(table["case"]) == ["base", "envelope.altitude_min = 130"]
    assert list(table["envelope.altitude_min"]) == [100.0, 130.0]
    assert list(table["error"]) == ["KilledWorker: gone"] * 2
    assert table["aep_class_I_MWh"].isna().all()


# ---- a real study: infeasible speeds (no solve), a planted pickle, the dashboard -------------

HOPELESS = 'base = "ap2"\nwind_resources = ["1A"]\nwind_speeds = [22.0, 23.0]\n' \
           '[one_at_a_time]\n"envelope.altitude_min" = [130.0]\n'


@pytest.fixture(scope="module")
def hopeless(tmp_path_factory):
    folder = tmp_path_factory.mktemp("hopeless")
    (folder / "hopeless.toml").write_text(HOPELESS)
    spec = study_module.load(folder / "hopeless.toml")
    with pytest.raises(study_module.StudyIncomplete) as info:
        run_study(spec, folder / "out", workers=1, stream=_Stream())
    assert str(info.value).startswith("2 of 2 cases have no energy yield (base: 0 of 2 wind "
                                      "speeds gave a verified cycle")
    return spec, info.value.result, folder / "out"


@pytest.mark.slow
def test_a_study_of_infeasible_speeds_ends_with_each_case_a_row_and_its_reason(hopeless):
    _, result, out = hopeless
    table = result.table
    assert list(table["points_verified"]) == [0, 0]
    assert table["error"].str.startswith("0 of 2 wind speeds gave a verified cycle").all()
    assert all((out / n).stat().st_size > 0 for n in ("study.csv", "study.html",
                                                       "study_aep.png", "study_power_curves.png"))


class _Payload:
    def __reduce__(self):
        return (os.system, (f"touch {Path(os.environ['AWESOPT_MARKER'])}",))


@pytest.mark.slow
def test_a_rerun_never_unpickles_what_lies_in_the_results_folder(hopeless, tmp_path, monkeypatch):
    spec, result, out = hopeless
    marker = tmp_path / "ran"
    monkeypatch.setenv("AWESOPT_MARKER", str(marker))
    for case in spec.cases:
        (out / "cases" / case.key / "assessment.pickle").write_bytes(pickle.dumps(_Payload()))
    stream = _Stream()
    with pytest.raises(study_module.StudyIncomplete) as info:
        run_study(spec, out, workers=1, stream=stream)
    again = info.value.result
    assert not marker.exists()
    assert "2 cases (2 done before)" in stream.text          # read back from the point store
    assert again.table.drop(columns="run_time_s").equals(result.table.drop(columns="run_time_s"))
    # a malformed record: a warning, and that case is run again
    (out / "cases" / spec.cases[1].key / "case.json").write_text('{"digest": ')
    with pytest.warns(AwesoptWarning, match="the finished case cannot be read back"):
        with pytest.raises(study_module.StudyIncomplete):
            run_study(spec, out, workers=1, stream=stream)
    assert "2 cases (1 done before)" in stream.text


class _Stream:
    def __init__(self):
        self.text = ""

    def write(self, text):
        self.text += text

    def flush(self):
        pass


def _listening(pid: int) -> set[tuple[str, int]]:
    """(address, port) of the TCP sockets process ``pid`` listens on (from /proc)."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = set()
    for table, family in (("tcp", socket.AF_INET), ("tcp6", socket.AF_INET6)):
        for line in Path(f"/proc/net/{table}").read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] != "0A" or fields[9] not in inodes:       # 0A: LISTEN
                continue
            address, port = fields[1].split(":")
            raw = bytes.fromhex(address)
            if family == socket.AF_INET:
                raw = raw[::-1]
            else:                                                  # four little-endian words
                raw = b"".join(raw[i:i + 4][::-1] for i in range(0, 16, 4))
            found.add((socket.inet_ntop(family, raw), int(port, 16)))
    return found


@pytest.mark.slow
def test_the_local_cluster_listens_on_this_machine_only():
    client, cluster = execution.dask_client(None, 1)
    try:
        pids = [os.getpid()] + [w.process.pid for w in cluster.workers.values()]
        sockets = set().union(*(_listening(pid) for pid in pids))
        dashboard = int(client.dashboard_link.split(":")[2].split("/")[0])
        assert dashboard in {port for _, port in sockets}
        assert sockets and {address for address, _ in sockets} <= {"127.0.0.1", "::1"}, sockets
    finally:
        client.close()
        cluster.close()


# ---- files that are not what they seem -------------------------------------------------------

@pytest.mark.parametrize("argv", [
    ["model", "info", "--config", "{path}"],
    ["aep", "--power-curve", "{path}", "--wind-class", "I"],
    ["aep", "--power-curve", str(ROOT / "tests/data/fig8_power_curve_digitized.csv"),
     "--wind-data", "{path}"],
    ["study", "{path}", "--out", "{out}"],
])
@pytest.mark.parametrize("kind", ["device", "fifo", "oversize", "folder"])
def test_only_regular_files_of_bounded_size_are_read(tmp_path, argv, kind):
    path = {"device": Path("/dev/zero"), "fifo": tmp_path / "pipe",
            "oversize": tmp_path / "big.csv", "folder": tmp_path}[kind]
    if kind == "fifo":
        os.mkfifo(path)
    if kind == "oversize":
        with open(path, "wb") as fh:
            fh.truncate(300 << 20)                  # a sparse file: larger than every limit
    command = [a.format(path=path, out=tmp_path / "out") for a in argv]
    result = subprocess.run([sys.executable, "-m", "awesopt.cli", *command], capture_output=True,
                            text=True, timeout=60)         # a FIFO once hung here
    assert result.returncode == 2, result.stderr
    line = one_line(result.stderr)
    expected = {"device": "is not a regular file", "fifo": "is not a regular file",
                "oversize": "MiB a", "folder": "is a folder, not a file"}[kind]
    assert line.startswith(f"awesopt: error: {path}: ") and expected in line, line


def test_read_regular_refuses_a_file_that_grows_past_its_limit(tmp_path, monkeypatch):
    from awesopt import files

    path = tmp_path / "c.toml"
    path.write_text("x" * 100)
    monkeypatch.setitem(files.SIZE_LIMITS, "configuration", 99)
    with pytest.raises(NotARegularFile, match="more than the"):
        read_regular(path, "configuration")


def _banner_server():
    """A TCP service on this machine that is not Dask: it greets with a banner and waits."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen()

    def serve():
        while True:
            try:
                connection, _ = server.accept()
            except OSError:
                return
            connection.sendall(b"SSH-2.0-OpenSSH_9.2p1 Debian\r\n" + b"\xff" * 64)

    threading.Thread(target=serve, daemon=True).start()
    return server


@pytest.mark.parametrize("command", [("study", ROOT / "examples/study-small.toml"),
                                     ("power-curve", "--wind-speeds", "9", "10", "1"),
                                     ("assess", "--wind-speeds", "9", "10", "1")])
def test_a_scheduler_address_that_is_not_dask_is_one_line(tmp_path, capsys, monkeypatch,
                                                          command):
    monkeypatch.setattr(execution, "CONNECT_TIMEOUT", 3)
    server = _banner_server()
    try:
        address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
        code, _, err = run(capsys, *command, "--out", tmp_path, "--scheduler", address)
    finally:
        server.close()
    assert code == 2 and "Traceback" not in err
    assert one_line(err).startswith(f"awesopt: error: --scheduler {address}: ")
    assert not (tmp_path / "points").exists() or not any((tmp_path / "points").rglob("*.json"))


def test_a_scheduler_with_the_quasi_steady_model_is_refused(tmp_path, capsys):
    code, _, err = run(capsys, "assess", "--model", "quasi-steady", "--out", tmp_path,
                       "--scheduler", "tcp://127.0.0.1:9")
    assert code == 2
    assert one_line(err) == ("awesopt: error: --scheduler: the quasi-steady model runs in this "
                             "process (seconds); a cluster serves the optimal-control curve")


# ---- sizes checked before anything is built --------------------------------------------------

@pytest.mark.parametrize("speeds, message", [
    ((1, 1e6, 1e-3), "need 0 <= START <= STOP <= 60 m/s"),
    ((1, 25, 1e-3), "24001 wind speeds; a sweep takes at most 1000"),
    ((1, "inf", 1), "need finite numbers"),
    ((30, 1000, 1), "need 0 <= START <= STOP <= 60 m/s"),
])
def test_a_wind_speed_range_is_bounded_before_the_grid_is_built(tmp_path, capsys, speeds,
                                                                message):
    code, _, err = run(capsys, "power-curve", "--wind-speeds", *speeds, "--out", tmp_path / "o")
    assert code == 2
    assert message in one_line(err)
    assert not (tmp_path / "o").exists()


def test_a_study_of_too_many_cases_is_refused_before_a_case_is_built(monkeypatch):
    values = ", ".join(str(100.0 + v) for v in range(1000))
    text = f'base = "ap2"\n[grid]\n"envelope.altitude_min" = [{values}]\n' \
           f'"envelope.tether_length_max" = [{values}]\n'
    built = []
    monkeypatch.setattr(study_spec, "_configure", lambda *a: built.append(a))
    with pytest.raises(ConfigError, match="1000001 cases .* at most 200 unless --max-cases"):
        study_module.loads(text)
    assert built == []
    small = 'base = "ap2"\n[one_at_a_time]\n"envelope.altitude_min" = [110.0, 120.0, 130.0]\n'
    with pytest.raises(ConfigError, match="4 cases"):
        study_module.loads(small, max_cases=3)
    monkeypatch.undo()
    assert len(study_module.loads(small, max_cases=4).cases) == 4


@pytest.mark.parametrize("argv, message", [
    (["--weibull", "1e-300", "8"], "wind resource shape = 1e-300: must be a number from 0.5 to 20"),
    (["--household-kwh", "1e-320"], "kWh per year: must be from 1 to 1e+06 kWh per year"),
])
def test_resource_and_household_values_that_overflow_are_refused_before_solving(tmp_path, capsys,
                                                                                argv, message):
    code, _, err = run(capsys, "assess", *argv, "--out", tmp_path / "o")
    assert code == 2
    assert message in one_line(err) and "assessing" not in err


@pytest.mark.parametrize("text, message", [
    ('[scale]\nspan_factors = [1e200]\nmass_exponent = 3\n', "numbers from 0.1 to 10"),
    ('[scale]\nspan_factors = [2.0]\nmass_exponent = 1e3\n', "must be a number > 0 and <= 5"),
    ('class_mean_height = true\n[one_at_a_time]\n"envelope.altitude_min" = [130.0]\n',
     "class mean height = True: must be a number > 0"),
])
def test_study_values_that_overflow_or_are_not_numbers_are_refused(text, message):
    with pytest.raises(ConfigError, match=message):
        study_module.loads('base = "ap2"\n' + text)


def test_names_with_dollar_signs_are_drawn_as_written(tmp_path):
    from stubs import stub_study

    spec = study_module.loads('base = "ap2"\n[one_at_a_time]\ndescription = ["$\\\\foo$"]\n')
    results = [study_module.CaseResult(c, stub_study(), 1.0) for c in spec.cases]
    written = write_study(study_module.StudyResult(spec, results, tmp_path))
    assert (tmp_path / "study_power_curves.png").stat().st_size > 0 and len(written) == 7


# ---- the file system -------------------------------------------------------------------------

def _failing_fsync(monkeypatch, fail_at: int, code=errno.ENOSPC):
    """os.fsync of regular files raises ``code`` at the ``fail_at``-th call (1-based)."""
    real, count = os.fsync, [0]

    def fsync(fd):
        if os.path.isfile(f"/proc/self/fd/{fd}") or not os.path.isdir(f"/proc/self/fd/{fd}"):
            count[0] += 1
            if count[0] == fail_at:
                raise OSError(code, os.strerror(code))
        return real(fd)

    monkeypatch.setattr(os, "fsync", fsync)
    return count


def test_a_full_disk_at_any_write_of_a_point_leaves_the_store_as_it_was(tmp_path, monkeypatch):
    stub = FamilySolver()
    cycle = stub.cold(10.0)
    point = PowerCurvePoint(10.0, "verified", "", Provenance("search", "cold"),
                            cycle.summary, 10, 0.1)
    store = PointStore(tmp_path, "k" * 64, PowerCurvePoint)
    store.save(point, cycle, "up")
    newer = PowerCurvePoint(10.0, "verified", "", Provenance("search", "cold"),
                            {k: 2 * v for k, v in cycle.summary.as_dict().items()}, 11, 0.2)
    for fail_at in (1, 2, 3):                 # cycle file, trajectory, record
        monkeypatch.undo()
        _failing_fsync(monkeypatch, fail_at)
        with pytest.raises(OSError, match="No space left"):
            store.save(newer, stub.cold(10.0, GUESSES["circle"]), "up")
        monkeypatch.undo()
        loaded, _ = store.load(10.0, "up")
        assert loaded == point                               # the old point, whole
        assert not list(tmp_path.rglob("*.tmp"))              # no temporary file is left


def test_a_write_fsyncs_the_folder_after_the_rename(tmp_path, monkeypatch):
    synced, real = [], os.fsync
    monkeypatch.setattr(os, "fsync", lambda fd: synced.append(
        os.path.isdir(f"/proc/self/fd/{fd}")) or real(fd))
    write_atomically(tmp_path / "a.txt", "text")
    assert synced == [False, True]                            # the file, then its folder


def test_a_full_disk_in_a_command_is_one_line_and_a_rerun_resumes(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    _failing_fsync(monkeypatch, 1)
    code, _, err = run(capsys, "power-curve", "--wind-speeds", 22, 23, 0.5, "--out", out)
    monkeypatch.undo()
    assert code == 2
    line = one_line(err)
    assert line.startswith(f"awesopt: error: {out}/") and line.endswith(
        "No space left on device; free some space, then rerun the same command to resume")
    code, _, _ = run(capsys, "power-curve", "--wind-speeds", 22, 23, 0.5, "--out", out)
    assert code == 1 and (out / "power_curve.csv").stat().st_size > 0


@pytest.mark.parametrize("code, advice", [(errno.EROFS, "the file system is read-only"),
                                          (errno.EACCES, "make it writable")])
def test_a_store_that_cannot_be_locked_is_one_line(tmp_path, capsys, monkeypatch, code, advice):
    import awesopt.curve.store as store

    real = os.open

    def refuse(path, *args, **kwargs):
        if Path(path).name == "lock":
            raise OSError(code, os.strerror(code), str(path))
        return real(path, *args, **kwargs)

    monkeypatch.setattr(store.os, "open", refuse)
    err = run(capsys, "power-curve", "--wind-speeds", 10, 10, 1, "--out", tmp_path)[2]
    line = one_line(err)
    assert line.startswith(f"awesopt: error: {tmp_path / 'points'}") and "lock: " in line
    assert advice in line


def test_the_store_lock_is_taken_before_a_solver_is_built(tmp_path, capsys, monkeypatch):
    import awesopt.curve.store as store
    import awesopt.cycle.solvers as solvers

    built = []
    monkeypatch.setattr(solvers, "CycleSolver", lambda *a: built.append(a))
    monkeypatch.setattr(store, "lock_file", lambda path: None)      # held by another process
    code, _, err = run(capsys, "power-curve", "--wind-speeds", 10, 10, 1, "--workers", 2,
                       "--out", tmp_path)
    assert code == 2 and "in use by" in one_line(err)
    assert built == []


def test_a_hand_edited_record_is_detected_and_solved_again(tmp_path):
    speeds = [10, 10.5, 11]
    stub = FamilySolver()
    first = sweep(CONFIG, speeds, store=tmp_path, solver=stub)
    records = sorted(tmp_path.glob("*/*/w_*/point.json"))       # 2 cold starts, 2 warm steps
    assert len(records) == 4
    edits = [lambda r: r["point"].update(wind_speed_reference=float("nan")),
             lambda r: r["point"]["summary"].update(average_power_electrical=1e9),
             lambda r: r.update(files=["cycle.json"])]
    for path, edit in zip(records, edits):
        record = json.loads(path.read_text())
        edit(record)
        path.write_text(json.dumps(record))
    stub.calls.clear()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        again = sweep(CONFIG, speeds, store=tmp_path, solver=stub)
    messages = [str(w.message) for w in caught if issubclass(w.category, AwesoptWarning)]
    assert len(messages) == len(edits)
    assert all("does not match its digest: edited after it was saved" in m for m in messages)
    assert len(stub.calls) == len(edits)                       # solved again, each
    assert [p.power for p in again.points] == [p.power for p in first.points]


def test_a_run_removes_the_outputs_of_its_own_earlier_run_it_does_not_write(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    for name in ("assessment.png", "report.html"):        # not a power-curve run's: untouched
        (out / name).write_text("the user's")
    (out / "notes.txt").write_text("the user's own")
    code, _, err = run(capsys, "power-curve", "--wind-speeds", 22, 23, 0.5, "--out", out)
    assert code == 1 and (out / "power_curve.png").stat().st_size > 0
    code, _, err = run(capsys, "power-curve", "--wind-speeds", 22, 23, 0.5, "--no-plots",
                       "--out", out)
    assert code == 1
    assert sorted(p.name for p in out.iterdir()) == [
        ".awesopt.lock", "assessment.png", "config.toml", "families.csv", "manifest.json",
        "notes.txt", "points", "power_curve.csv", "report.html"]
    assert all((out / n).read_text().startswith("the user's")
               for n in ("assessment.png", "report.html", "notes.txt"))
