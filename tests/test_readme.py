"""The README's Python example and its main command run as documented."""

import json
import re
from pathlib import Path

import pytest

from awesopt.cli import main

ROOT = Path(__file__).parent.parent
README = ROOT / "README.md"

MAIN_JOB = "pip install . && awesopt assess"
TESTS = 'pip install ".[test]" && python -m pytest -q'


def test_ci_runs_the_readme_quick_start_in_order():
    blocks = re.findall(r"```\n(.*?)```", README.read_text(), re.S)
    assert MAIN_JOB + "\n" in blocks and TESTS + "\n" in blocks
    # CI runs the same two commands, the main job first (from the base install, on a small case)
    lines = [ln.strip() for ln in (ROOT / ".ci" / "run").read_text().splitlines()]
    main_job = [i for i, ln in enumerate(lines) if ln.startswith(MAIN_JOB + " ")]
    tests = [i for i, ln in enumerate(lines) if ln == TESTS]
    assert len(main_job) == 1 and len(tests) == 1 and main_job[0] < tests[0]
    # and nothing installs an extra before the main job has run
    assert not any("[" in ln and "pip install" in ln for ln in lines[:main_job[0]])


def test_the_readme_is_an_entry_point_of_at_most_150_lines():
    assert len(README.read_text().splitlines()) <= 150
    assert "Process Control (PC 2017)" in README.read_text()


@pytest.mark.slow
def test_assess_command_on_a_short_range(tmp_path, capsys):
    out = tmp_path / "results"
    # the CI's main job on a coarser grid (.ci/run), here with what it prints
    code = main(["assess", "--wind-speeds", "9.5", "10.5", "0.5", "--intervals", "30",
                 "--out", str(out), "--wind-class", "1A", "2A"])
    printed = capsys.readouterr()
    assert code == 0, printed.err
    assert "IEC class I (Rayleigh, mean 10 m/s)" in printed.out
    for name in ("power_curve.csv", "families.csv", "power_curve.awesio.yml", "summary.json",
                 "report.html", "assessment.png"):
        assert (out / name).exists()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["points"]["verified"] == 3
    assert set(summary["sweep_phases_s"]) == {"search", "continuation", "consistency",
                                              "refinement"}
    assert [f["family"] for f in summary["families"]] == ["lemniscate at 10 m/s", "stroke at 10 m/s"]
    assert "w 10.00 m/s" in printed.err  # progress with the current wind speed
    assert "sweep: search " in printed.out and "family lemniscate at 10 m/s" in printed.out
    # the quasi-steady model beside the points (0.8 to 0.86 near 10 m/s on the AP2)
    line = next(ln for ln in printed.out.splitlines() if "quasi-steady" in ln)
    low = float(line.split("quasi-steady: ")[1].split(" at ")[0])
    assert 0.7 < low < 0.9 and len(line) <= 100
    assert "interpolation error" not in printed.out and "+-interp." in printed.out


def test_the_readme_states_the_run_time_the_last_benchmark_measured():
    record = json.loads((ROOT / "benchmarks" / "records" / "power_curve.json").read_text())
    text = README.read_text()
    quick_start = text[text.index("## Quick start"):text.index("## Python API")]
    # the whole job: the curve, and the outputs at the README's time a point
    per_point = float(re.search(r"add about ([\d.]+) s a point", quick_start).group(1))
    job = record["seconds"] + per_point * record["points"]["verified"]
    assert f"about {round(job / 60)} minutes" in quick_start
    assert f"{record['seconds']:.0f} s in\n`benchmarks/power_curve.py`" in quick_start
    assert record["preset"] == "ap2" and record["workers"] == 2 and record["cores"] == 2
