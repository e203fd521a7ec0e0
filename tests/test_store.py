"""The store of solved points survives crashes, corruption and a second process (issue: no crash
loses or corrupts a result)."""

import json
import multiprocessing
import os
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path

import pytest

from awesopt import load_preset
from awesopt.config import replace
from awesopt.curve.power_curve import PowerCurvePoint, Provenance
from awesopt.curve.store import (
    PointStore,
    StoreLocked,
    fingerprint,
    point_name,
    solver_identity,
)
from awesopt.curve.sweep import sweep
from awesopt.cycle.summary import CycleSummary
from awesopt.errors import AwesoptWarning
from awesopt.files import write_atomically

from stubs import FamilySolver

CONFIG = replace(load_preset("ap2"), numerics={"intervals": 30, "degree": 4})
SRC = str(Path(__file__).parent.parent / "src")


def _hammer(path, text, count, errors):
    for _ in range(count):
        try:
            write_atomically(path, text)
        except OSError:
            errors.value += 1


def test_two_writers_never_interleave_and_a_reader_never_sees_half_a_file(tmp_path):
    # the same file written 2 x 3000 times by two processes while this one reads it
    path = tmp_path / "point.json"
    texts = [json.dumps({"writer": i, "payload": [i] * 20000}) for i in (1, 2)]
    write_atomically(path, texts[0])
    context = multiprocessing.get_context("fork")
    errors = context.Value("i", 0)
    writers = [context.Process(target=_hammer, args=(path, t, 3000, errors)) for t in texts]
    for w in writers:
        w.start()
    reads, bad = 0, 0
    while any(w.is_alive() for w in writers):
        bad += path.read_text() not in texts
        reads += 1
    for w in writers:
        w.join()
    assert errors.value == 0 and bad == 0 and reads > 100
    assert sorted(p.name for p in tmp_path.iterdir()) == ["point.json"]    # no temporary left


def test_a_second_process_on_the_same_store_is_refused_naming_the_holder(tmp_path):
    key = fingerprint(CONFIG, {"wind_speeds": [10.0]})
    holder = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(f"""
            import sys, time
            sys.path.insert(0, {SRC!r})
            from awesopt.curve.power_curve import PowerCurvePoint
            from awesopt.curve.store import PointStore
            with PointStore({str(tmp_path)!r}, {key!r}, PowerCurvePoint):
                print("holding", flush=True)
                time.sleep(60)
            """)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "holding"
        with pytest.raises(StoreLocked, match=rf"in use by process {holder.pid} on "):
            with PointStore(tmp_path, key, PowerCurvePoint):
                pass
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    # killed with SIGKILL, the holder's lock went with it
    with PointStore(tmp_path, key, PowerCurvePoint):
        pass


def test_the_key_covers_the_solver_and_the_code():
    identity = solver_identity()
    assert set(identity) == {"awesopt", "source", "casadi", "ipopt", "numpy", "scipy"}
    assert identity["ipopt"].startswith("libipopt")
    assert len(identity["source"]) == 64
    plan = {"wind_speeds": [10.0]}
    assert fingerprint(CONFIG, plan) == fingerprint(CONFIG, dict(plan))
    assert fingerprint(CONFIG, plan) != fingerprint(CONFIG, {"wind_speeds": [10.5]})


def test_a_store_of_an_earlier_format_is_named_and_never_read(tmp_path):
    from awesopt.curve.store import STORE_FORMAT

    old = tmp_path / "0123456789abcdef"                      # awesopt 0.3: no format in it
    (old / "up" / point_name(10.0)).mkdir(parents=True)
    (old / "inputs.json").write_text('{"fingerprint": "0123456789abcdef", "plan": {}}')
    with pytest.warns(AwesoptWarning, match=r"1 store\(s\) of another awesopt version are not "
                      r"read \(0123456789abcdef \(format 1\); this version writes format "
                      f"{STORE_FORMAT}\\)"):
        store = PointStore(tmp_path, "k" * 64, PowerCurvePoint)
    assert store.root.name == "k" * 16 and store.load(10.0, "up") is None
    with warnings.catch_warnings():                          # a store of this format: silent
        warnings.simplefilter("error")
        PointStore(tmp_path / "fresh", "k" * 64, PowerCurvePoint)
        PointStore(tmp_path / "fresh", "j" * 64, PowerCurvePoint)


def test_the_source_digest_follows_the_solving_modules(monkeypatch):
    import awesopt.curve.store as store

    before = store._source_digest()
    monkeypatch.setattr(store, "SOLVING_PACKAGES", tuple(p for p in store.SOLVING_PACKAGES
                                                         if p != "cycle"))
    assert store._source_digest() != before          # the cycle's verification decides a result
    monkeypatch.undo()
    assert store._source_digest() == before


SPEEDS = [10, 10.5, 11, 11.5]


def test_corrupt_truncated_or_incomplete_points_are_named_and_solved_again(tmp_path):
    stub = FamilySolver()
    first = sweep(CONFIG, SPEEDS, store=tmp_path, solver=stub)
    root = next(p for p in tmp_path.iterdir() if p.is_dir())

    def folder(wind):       # where the up pass's warm solve at ``wind`` is
        return next(p.parent for p in root.glob(f"warm-from-*/{point_name(wind)}/point.json")
                    if json.loads(p.read_text())["point"]["provenance"]["origin"] == wind - 0.5)

    def files(wind):
        return json.loads((folder(wind) / "point.json").read_text())["files"]

    trajectory = next(n for n in files(11) if n.startswith("trajectory"))
    cycle = next(n for n in files(11.5) if n.startswith("cycle"))
    broken = [folder(w) for w in (10.5, 11, 11.5)]
    (broken[0] / "point.json").write_text('{"point": {"wind_sp')              # truncated
    with (broken[1] / trajectory).open("a") as fh:                          # not what was saved
        fh.write("1.0\n")
    (broken[2] / cycle).unlink()                                            # a file is gone
    stub.calls.clear()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        again = sweep(CONFIG, SPEEDS, store=tmp_path, solver=stub)
    messages = [str(w.message) for w in caught if issubclass(w.category, AwesoptWarning)]
    assert len(messages) == 3
    assert any(f"{broken[0].parent.name}/w_010.50/point.json: unreadable record" in m
               for m in messages)
    assert any(f"w_011.00/point.json: incomplete point ({trajectory} does not match" in m
               for m in messages)
    assert any("w_011.50/point.json: incomplete point ([Errno 2] No such file" in m
               for m in messages)
    assert all(m.endswith("this point is solved again") for m in messages)
    assert sorted(w for w, _ in stub.calls) == [10.5, 11, 11.5]
    assert [p.power for p in again.points] == [p.power for p in first.points]


def test_worker_processes_stop_when_the_sweep_process_is_killed(tmp_path):
    # kill -9 of the main process alone: its worker processes notice within a second and exit
    # (they hold no lock and write nothing: only the main process writes the store)
    speeds = [round(8 + 0.5 * i, 2) for i in range(13)]
    marker = tmp_path / "workers.txt"
    sweeper = subprocess.Popen([sys.executable, "-c", textwrap.dedent(f"""
        import os, sys, time
        sys.path[:0] = [{SRC!r}, {str(Path(__file__).parent)!r}]
        from stubs import CONFIG, FamilySolver

        class Slow(FamilySolver):
            def _solve(self, *args, **kwargs):
                with open({str(marker)!r}, "a") as fh:
                    fh.write(f"{{os.getpid()}}\\n")
                time.sleep(0.4)
                return super()._solve(*args, **kwargs)

        from awesopt.curve.sweep import SweepPolicy, sweep
        sweep(CONFIG, {speeds!r}, store={str(tmp_path / "store")!r}, solver=Slow(), workers=2,
              policy=SweepPolicy(anchors=(10,)), progress=lambda step: print(step.done, flush=True))
        """)], stdout=subprocess.PIPE, text=True)
    for _ in range(4):                         # the two cold starts, then a point of each pass
        sweeper.stdout.readline()
    sweeper.send_signal(signal.SIGKILL)
    sweeper.wait()
    workers = {int(line) for line in marker.read_text().split()}
    assert len(workers) == 2 and sweeper.pid not in workers
    deadline = time.monotonic() + 20.0
    while any(_alive(pid) for pid in workers):
        assert time.monotonic() < deadline, "the worker processes outlived the sweep"
        time.sleep(0.2)
    root = next((tmp_path / "store").iterdir())
    with PointStore(tmp_path / "store", root.name + "0" * 48, PowerCurvePoint):
        pass                                    # the lock went with the sweep


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:                                        # a zombie (exited, not yet reaped) is not alive
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return True


def test_a_point_record_round_trips_with_its_provenance(tmp_path):
    store = PointStore(tmp_path, "k" * 64, PowerCurvePoint)
    provenance = Provenance("continuation", "warm", 9.5, "ab" * 8, (9.75,), "circle at 10 m/s")
    summary = CycleSummary(*[float(i) for i in range(len(CycleSummary.names()))])
    point = PowerCurvePoint(10.0, "failed", "why", provenance, summary, 3, 0.1)
    store.save(point, None, "up")
    loaded = store.load(10.0, "up")[0]
    assert loaded == point and loaded.provenance.via == (9.75,)
    assert store.load(10.0) is None and store.load(10.0, "down") is None


def _benchmark(name):
    """A module of benchmarks/ (its harness is shared with the test suite)."""
    import importlib.util

    path = Path(__file__).parent.parent / "benchmarks" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"benchmark_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_a_sweep_stopped_by_ctrl_c_and_term_at_random_moments_resumes_to_the_same_curve(tmp_path):
    # the real CLI: SIGINT to the process group of a 1-worker run, SIGTERM to a 2-worker one
    # (benchmarks/kill_resume.py --kills 6 adds SIGKILL and every pairing: 0 lost, identical,
    # 2026-12-16; the suite keeps two stops for its time)
    bench = _benchmark("kill_resume")
    stats = bench.interrupt_and_resume(tmp_path, kills=2, seed=20261216, speeds=(10.0, 10.5, 0.5),
                                       signals=("INT", "TERM"))
    assert stats["lost"] == 0 and stats["corrupt"] == 0
    assert stats["identical"]           # every resumed curve equals the uninterrupted one exactly
    stops = stats["stops"]
    assert [(s["signal"], s["workers"]) for s in stops] == [("INT", 1), ("TERM", 2)]
    for s in stops:
        assert s["status"] == 128 + getattr(signal, f"SIG{s['signal']}"), s
        assert s["last_line"] == bench.INTERRUPTED and s["said"] == 1 and not s["traceback"], s
        # measured: 0.01 to 0.12 s in a build, 0.4 to 1.1 s in a solve; once in ten stops 8 s
        # (CI, 2026-12-24; cause not found), since bounded by runtime.STOP_DEADLINE (2 s)
        assert s["seconds"] < 3.0, s
