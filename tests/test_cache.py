"""The user's cache of solved points (awesopt.curve.cache): a system solved in one folder is a
read in another, the folder then stands alone, a forged record is solved again, two runs on one
system wait for each other, the size limit removes the oldest stores and nothing else, and a
cache that cannot be written never fails a run."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path

import pytest

from awesopt.cli import main
from awesopt.curve import cache
from awesopt.curve.power_curve import PowerCurvePoint
from awesopt.curve.store import fingerprint
from awesopt.curve.sweep import sweep
from awesopt.errors import AwesoptWarning, InputError

from stubs import CONFIG, FamilySolver

SPEEDS = [10, 10.5, 11, 11.5]
SRC = str(Path(__file__).parent.parent / "src")


@pytest.fixture
def cache_at(tmp_path, monkeypatch):
    """The cache on, in ``tmp_path/cache``."""
    folder = tmp_path / "cache"
    monkeypatch.setenv("AWESOPT_CACHE", str(folder))
    return folder


def records(folder: Path) -> list[Path]:
    return sorted(p.relative_to(folder) for p in folder.rglob("point.json"))


def test_the_cache_folder_and_limit_come_from_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("AWESOPT_CACHE", "off")
    assert cache.cache_folder() is None
    monkeypatch.setenv("AWESOPT_CACHE", str(tmp_path))
    assert cache.cache_folder() == tmp_path
    monkeypatch.delenv("AWESOPT_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    if sys.platform.startswith("linux"):
        assert cache.cache_folder() == tmp_path / "xdg" / "awesopt" / "points"
    for text, size in (("", 2 << 30), ("1500000", 1500000), ("500M", 500 << 20),
                       ("2G", 2 << 30), ("1.5 kB", 1536)):
        monkeypatch.setenv("AWESOPT_CACHE_SIZE", text)
        assert cache.cache_limit() == size
    monkeypatch.setenv("AWESOPT_CACHE_SIZE", "lots")
    with pytest.raises(InputError, match="AWESOPT_CACHE_SIZE='lots': expected a size in bytes"):
        cache.cache_limit()


def test_a_system_solved_in_one_folder_is_a_read_in_another_which_then_stands_alone(
        tmp_path, cache_at, monkeypatch):
    stub = FamilySolver(cold=lambda g, w: "A" if g == "lemniscate" else "B",
                        factor=lambda f, w: 1.0 if f == "A" else 0.9)
    first = sweep(CONFIG, SPEEDS, store=tmp_path / "a", solver=stub)
    solves = len(stub.calls)
    assert solves > len(SPEEDS)
    # every record of the folder is in the cache, with the same point and files
    assert records(cache_at) == records(tmp_path / "a")
    for name in records(cache_at):
        saved = [json.loads((root / name).read_text()) for root in (cache_at, tmp_path / "a")]
        assert [(r["point"], r["files"], r["digest"]) for r in saved][0] == \
            [(r["point"], r["files"], r["digest"]) for r in saved][1]
    stub.calls.clear()
    second = sweep(CONFIG, SPEEDS, store=tmp_path / "b", solver=stub)
    assert stub.calls == []
    assert second.points == first.points
    # the second folder holds every point it read, so it stands alone without the cache
    assert records(tmp_path / "b") == records(tmp_path / "a")
    monkeypatch.setenv("AWESOPT_CACHE", "off")
    assert sweep(CONFIG, SPEEDS, store=tmp_path / "b", solver=stub).points == first.points
    assert stub.calls == []
    # another system is not read from it
    other = sweep(CONFIG, [10, 10.5], store=tmp_path / "c", solver=stub)
    assert stub.calls and other.points[0].power == first.points[0].power


def test_a_forged_record_in_the_cache_is_named_and_solved_again(tmp_path, cache_at):
    stub = FamilySolver()
    first = sweep(CONFIG, SPEEDS, store=tmp_path / "a", solver=stub)
    forged = next(p for p in cache_at.rglob("warm-from-*/w_011.00/point.json"))
    record = json.loads(forged.read_text())
    record["point"]["summary"]["average_power_electrical"] *= 1.5
    forged.write_text(json.dumps(record))
    stub.calls.clear()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        again = sweep(CONFIG, SPEEDS, store=tmp_path / "b", solver=stub)
    messages = [str(w.message) for w in caught if issubclass(w.category, AwesoptWarning)]
    assert len(messages) == 1 and f"{forged}: unreadable record (its content does not match " \
        "its digest" in messages[0]
    assert [w for w, _ in stub.calls] == [11]
    assert again.points == first.points


def _fake_store(folder: Path, name: str, size: int, used: float) -> Path:
    store = folder / name
    (store / "up").mkdir(parents=True)
    (store / "inputs.json").write_text(json.dumps({"fingerprint": name + "0" * 48,
                                                   "identity": {"awesopt": "0.14.0"}}))
    (store / "up" / "point.json").write_bytes(b"x" * size)
    (store / cache.USED).touch()
    os.utime(store / cache.USED, (used, used))
    return store


def test_beyond_its_limit_the_stores_used_longest_ago_go_and_nothing_else(tmp_path, capsys):
    now = time.time()
    old, middle, new = (_fake_store(tmp_path, f"{i:016x}", 1000, now - 3600 * (3 - i))
                        for i in range(3))
    (tmp_path / "notes.txt").write_text("the user's own file")
    (tmp_path / "0123456789abcdef").mkdir()          # named like a store, but none
    removed = cache.evict(tmp_path, limit=2500)
    assert [s.path for s in removed] == [old]
    assert not old.exists() and middle.exists() and new.exists()
    # a store in use is kept, and so is the one being opened
    held = cache.lock_file(middle / "lock")
    try:
        assert cache.evict(tmp_path, limit=0, keep=new.name) == []
    finally:
        os.close(held)
    assert middle.exists() and new.exists()
    assert (tmp_path / "notes.txt").exists() and (tmp_path / "0123456789abcdef").is_dir()
    lines = cache.describe(tmp_path).splitlines()
    assert lines[0] == f"cache: {tmp_path}"
    size = sum(f.stat().st_size for f in tmp_path.rglob("*") if f.is_file()) - len("the user's own file")
    assert lines[1] == (f"size: {cache.size_text(size)} of 2.0 GB (AWESOPT_CACHE_SIZE), 2 store(s) "
                        "of format 2")
    assert lines[2].split()[:3] == [new.name, "1", "points"]


def test_cache_info_and_clear_on_the_command_line(tmp_path, cache_at, capsys):
    _fake_store(cache_at, "0" * 16, 100, time.time())
    (cache_at / "keep.txt").write_text("not the cache's")
    main(["cache", "info"])
    assert f"cache: {cache_at}" in capsys.readouterr().out
    size = sum(f.stat().st_size for f in (cache_at / ("0" * 16)).rglob("*") if f.is_file())
    main(["cache", "clear"])
    assert capsys.readouterr().out.strip() == f"{cache_at}: removed 1 store(s), {size} B"
    assert sorted(p.name for p in cache_at.iterdir()) == ["keep.txt"]


def test_a_second_run_on_the_same_system_waits_for_the_first(tmp_path, cache_at, capsys):
    key = fingerprint(CONFIG, {"wind_speeds": [10.0]})
    holder = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(f"""
            import sys, time
            sys.path.insert(0, {SRC!r})
            from awesopt.curve.cache import UserCache
            from awesopt.curve.power_curve import PowerCurvePoint
            held = UserCache.open({key!r}, PowerCurvePoint)
            print("holding", flush=True)
            time.sleep(1.5)
            """)], stdout=subprocess.PIPE, text=True, env=os.environ)
    try:
        assert holder.stdout.readline().strip() == "holding"
        t = time.perf_counter()
        opened = cache.UserCache.open(key, PowerCurvePoint)
        waited = time.perf_counter() - t
        opened.close()
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    assert 0.5 < waited < 30
    said = capsys.readouterr().err
    assert said.count("awesopt: waiting for process ") == 1
    assert "which is solving the same system" in said


def test_a_cache_that_cannot_be_written_is_named_and_the_run_goes_on(tmp_path, monkeypatch):
    (tmp_path / "a file").write_text("")
    monkeypatch.setenv("AWESOPT_CACHE", str(tmp_path / "a file"))
    stub = FamilySolver()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        curve = sweep(CONFIG, SPEEDS, store=tmp_path / "a", solver=stub)
    messages = [str(w.message) for w in caught if issubclass(w.category, AwesoptWarning)]
    assert len(messages) == 1
    assert messages[0].startswith(f"{tmp_path / 'a file'}: the cache of solved points cannot "
                                  "be used (")
    assert messages[0].endswith("this run goes on without it (AWESOPT_CACHE sets its folder, "
                                "off turns it off)")
    assert all(p.verified for p in curve.points)
    # the cache as the results folder's own store is no cache: the run neither waits nor copies
    monkeypatch.setenv("AWESOPT_CACHE", str(tmp_path / "a"))
    stub.calls.clear()
    sweep(CONFIG, SPEEDS, store=tmp_path / "a", solver=stub)
    assert stub.calls == []


def test_a_curves_figures_are_kept_beside_its_points_and_copied_by_the_next_run(
        tmp_path, cache_at, monkeypatch):
    from awesopt.outputs import write
    from awesopt.outputs.write import write_cycles

    curve = sweep(CONFIG, [10, 10.5], store=tmp_path / "a" / "points", solver=FamilySolver())
    first = write_cycles(curve, tmp_path / "a", envelope=CONFIG.system.envelope)
    kept = sorted((cache_at / curve.fingerprint[:16] / "figures").iterdir())
    assert len([p for p in kept if p.suffix == ".png"]) == 4      # two figures of two cycles

    def drawn(cycles, folders, envelope):         # what would draw (in the pool or here)
        if cycles:
            raise AssertionError(f"drawn again: {len(cycles)} cycle(s)")
        return []

    monkeypatch.setattr(write, "_drawn", drawn)
    second = write_cycles(curve, tmp_path / "b", envelope=CONFIG.system.envelope)
    assert [p.relative_to(tmp_path / "b") for p in second] == \
        [p.relative_to(tmp_path / "a") for p in first]
    for a, b in zip(first, second):
        assert a.read_bytes() == b.read_bytes()
    # a kept figure that is not what was drawn is drawn again
    png = next(p for p in kept if p.suffix == ".png")
    png.write_bytes(b"not a figure")
    with pytest.raises(AssertionError, match="drawn again: 1 cycle"):
        write_cycles(curve, tmp_path / "c", envelope=CONFIG.system.envelope)
    # figures without the envelope's bounds are others
    with pytest.raises(AssertionError, match="drawn again: 2 cycle"):
        write_cycles(curve, tmp_path / "d")
