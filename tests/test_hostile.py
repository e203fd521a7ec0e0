"""Hostile files are bounded in memory and depth, not only in bytes; each ends in one line that
names the file and gives advice that fits (files.py, config/schema.py, the readers)."""

import json
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

from awesopt import runtime
from awesopt.cli.exits import file_system_message as _file_system_message
from awesopt.config import ConfigError, loads
from awesopt.errors import AwesoptWarning, DataError
from awesopt.files import NotARegularFile, parse_json, parse_yaml

from command import one_line, run
from stubs import CONFIG, FamilySolver

#: The command line in a process of its own that prints its peak memory [kB] last on stderr:
#: the high-water mark of its own memory map (VmHWM, which starts anew at exec; ru_maxrss keeps
#: the forking test process's, about 1 GB late in the suite), or ru_maxrss without /proc.
ENTRY = ("import resource, sys\nfrom awesopt.cli import main\ncode = main(sys.argv[1:])\n"
         "try:\n    peak = next(int(line.split()[1]) for line in open('/proc/self/status')\n"
         "                if line.startswith('VmHWM:'))\n"
         "except OSError:\n    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss\n"
         "print(peak, file=sys.stderr)\nsys.exit(code)")

#: A 593-byte "billion laughs": nine levels of aliases, 10^9 strings when expanded.
ALIAS_BOMB = "a: &a [" + ",".join(['"lol"'] * 10) + "]\n" + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [" + ",".join([f"*{chr(97 + i)}"] * 10) + "]\n"
    for i in range(8))


def bounded_run(*argv, cwd) -> tuple[subprocess.CompletedProcess, float, float]:
    """The command in a process of its own: its result (its peak memory line taken off
    stderr), seconds and peak memory [MB]."""
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", ENTRY, *map(str, argv)], capture_output=True,
                          text=True, timeout=60, cwd=cwd)
    seconds = time.perf_counter() - start
    *lines, peak = done.stderr.rstrip("\n").split("\n")
    done.stderr = "\n".join(lines) + "\n"
    return done, seconds, int(peak) / 1024


def test_a_yaml_alias_bomb_is_one_line_in_seconds_and_little_memory(tmp_path):
    assert len(ALIAS_BOMB) < 700
    (tmp_path / "bomb.yml").write_text(ALIAS_BOMB)
    (tmp_path / "curve.csv").write_text("wind_m_s,power_kW\n5,1\n10,8\n15,10\n")
    done, seconds, peak = bounded_run("aep", "--power-curve", "curve.csv", "--wind-resource",
                                      "bomb.yml", cwd=tmp_path)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert one_line(done.stderr) == ("awesopt: error: bomb.yml: not an awesIO wind resource (it "
                                       "uses a YAML alias (*name); awesopt reads documents "
                                       "without anchors and aliases)")
    assert seconds < 5 and peak < 500, (seconds, peak)


def test_a_numeric_alias_file_is_refused_before_it_is_expanded():
    text = "x: &x [" + ",".join(["1.0"] * 1000) + "]\n" + "y: [" + ",".join(["*x"] * 5000) + "]\n"
    with pytest.raises(ValueError, match="YAML alias"):
        parse_yaml(text)


def test_deeply_nested_documents_are_one_line_errors_not_recursion():
    deep = 100000
    with pytest.raises(ValueError, match="nested too deeply"):
        parse_json("[" * deep + "]" * deep)
    with pytest.raises(ConfigError, match="nested too deeply for a configuration"):
        loads("x = " + "[" * deep + "]" * deep)
    with pytest.raises(ValueError, match="exceeded maximum nesting depth|nests deeper than 32"):
        parse_yaml("[" * deep + "]" * deep)
    with pytest.raises(ValueError, match="it nests deeper than 32 levels"):
        parse_yaml("[" * 40 + "]" * 40)
    assert parse_yaml("a: [[[1]]]") == {"a": [[[1]]]}


def test_a_deeply_nested_point_record_is_named_and_solved_again(tmp_path):
    from awesopt.curve.sweep import sweep

    stub = FamilySolver()
    sweep(CONFIG, [10.0], store=tmp_path, solver=stub)
    record = next(tmp_path.glob("*/*/w_010.00/point.json"))
    record.write_text("[" * 5000 + "]" * 5000)
    stub.calls.clear()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sweep(CONFIG, [10.0], store=tmp_path, solver=stub)
    messages = [str(w.message) for w in caught if issubclass(w.category, AwesoptWarning)]
    assert any("unreadable record (nested too deeply" in m for m in messages)
    assert len(stub.calls) == 1


# ---- --curve DIR: the cycles of another folder ------------------------------------------------

def _curve_folder(tmp_path) -> Path:
    import shutil

    folder = tmp_path / "curve"
    shutil.copytree(Path(__file__).parent / "data" / "results-0.11.0", folder)
    return folder


def test_a_curve_folder_whose_cycle_is_a_link_out_of_it_is_one_line(tmp_path):
    from awesopt.cycle.seeds import folder_seeds

    folder = _curve_folder(tmp_path)
    target = folder / "cycles/w_10.00/cycle.json"
    target.unlink()
    target.symlink_to("/etc/passwd")
    with pytest.raises(DataError, match=rf"{target}: is a symbolic link, which awesopt does not "
                                        "follow here"):
        folder_seeds(folder, CONFIG)


def test_a_curve_folder_whose_cycle_lacks_a_key_or_is_huge_is_one_line(tmp_path, monkeypatch):
    from awesopt.cycle.seeds import folder_seeds

    folder = _curve_folder(tmp_path)
    path = folder / "cycles/w_10.00/cycle.json"
    doc = json.loads(path.read_text())
    del doc["status"]
    path.write_text(json.dumps(doc))
    with pytest.raises(DataError, match=r"cycles/w_10.00: not a cycle awesopt wrote \(KeyError: "
                                        "'status'\\)"):
        folder_seeds(folder, CONFIG)
    folder = _curve_folder(tmp_path / "again")
    big = folder / "cycles/w_09.50/trajectory.csv"
    with big.open("a") as fh:                            # over the 16 MiB of a cycle's file
        fh.truncate(17 << 20)
    with pytest.raises(DataError, match=r"trajectory.csv: is 17825792 bytes, more than the 16 MiB"):
        folder_seeds(folder, CONFIG)
    folder = _curve_folder(tmp_path / "links")            # hard links: bounded in all
    for w in ("10.00", "10.50"):
        target = folder / f"cycles/w_{w}/trajectory.csv"
        target.unlink()
        os.link(folder / "cycles/w_09.50/trajectory.csv", target)
    import awesopt.cycle.seeds as seeds

    monkeypatch.setattr(seeds, "CYCLES_LIMIT", 150_000)     # the first cycle's 106 kB fit
    with pytest.raises(DataError, match=r"cycles: more than 0.143 MiB of cycles, more than a "
                                        "curve of awesopt holds"):
        folder_seeds(folder, CONFIG)


# ---- text and numbers of a configuration ------------------------------------------------------

@pytest.mark.parametrize("char", ["\x1b", "\x07", "\r", "\u202e", "\u2066", "\n"])
def test_control_and_bidi_characters_in_a_configurations_text_are_refused(char):
    from awesopt.config import dumps

    text = dumps(CONFIG).replace('name = "ap2"', f'name = "ap2{json.dumps(char)[1:-1]}x"')
    assert text != dumps(CONFIG)
    with pytest.raises(ConfigError, match=rf"name: character 4 is U\+{ord(char):04X} \("):
        loads(text)


def test_an_absurd_magnitude_is_refused_by_the_validation():
    from awesopt.config import replace

    with pytest.raises(ConfigError, match=r"mass = 1e\+308 \[kg\]: beyond any physical system's"):
        replace(CONFIG, aircraft={"mass": 1e308})


def test_a_grid_of_an_absurd_step_is_refused_in_a_short_line(tmp_path, capsys):
    code, _, err = run(capsys, "power-curve", "--wind-speeds", 1, 25, 1e-300, "--out", tmp_path)
    assert code == 2
    line = one_line(err)
    assert line.endswith("more than 1000 wind speeds; a sweep takes at most 1000 (a larger STEP?)")
    assert len(line) < 200


# ---- advice that fits -------------------------------------------------------------------------

def test_a_refused_file_and_a_dangling_link_get_advice_that_fits(tmp_path):
    fifo = NotARegularFile(22, "is not a regular file (a device, pipe or socket)", "x/fifo")
    assert "resume" not in _file_system_message(fifo)
    assert _file_system_message(fifo).endswith("move it out of the way, or point awesopt to "
                                               "another file or folder")
    link = tmp_path / "link"
    link.symlink_to(tmp_path / "gone")
    message = _file_system_message(FileNotFoundError(2, "No such file or directory", str(link)))
    assert "removed while awesopt ran" not in message
    assert message.endswith(f"a symbolic link to {tmp_path / 'gone'}, which does not exist: "
                            "remove the link or restore its target")


def test_a_closed_terminal_stops_a_command_as_an_interrupt_does():
    assert signal.SIGHUP in runtime.STOP_SIGNALS
    with pytest.raises(runtime.Interrupted) as stopped:
        with runtime.interrupts_raise():
            os.kill(os.getpid(), signal.SIGHUP)
            time.sleep(5)
    assert stopped.value.exit_status == 129


def test_a_write_stopped_by_a_closed_terminal_leaves_no_temporary_file(tmp_path, monkeypatch):
    from awesopt import files

    def hang_up(fd, *args):
        os.kill(os.getpid(), signal.SIGHUP)
        time.sleep(5)

    monkeypatch.setattr(files.os, "fsync", hang_up)
    with pytest.raises(runtime.Interrupted):
        with runtime.interrupts_raise():
            files.write_atomically(tmp_path / "report.html", "x" * 1000)
    assert list(tmp_path.iterdir()) == []
