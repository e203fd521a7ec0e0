"""The README's Python example and its main command run as documented."""

import json
import re
from pathlib import Path

import pytest

from awesopt.cli import main

README = Path(__file__).parent.parent / "README.md"

pytestmark = pytest.mark.slow


def test_readme_quick_start_names_the_real_commands():
    text = README.read_text()
    blocks = re.findall(r"```\n(.*?)```", text, re.S)
    assert "pip install . && awesopt assess\n" in blocks
    assert 'pip install ".[test]" && python -m pytest -q\n' in blocks


def test_readme_python_example_runs(capsys):
    code = re.search(r"```python\n(.*?)```", README.read_text(), re.S).group(1)
    exec(compile(code, "README.md", "exec"), {})
    assert "EnergyYield(" in capsys.readouterr().out


def test_assess_command_on_a_short_range(tmp_path, capsys):
    out = tmp_path / "results"
    code = main(["assess", "--wind-speeds", "9.5", "10.5", "0.5", "--out", str(out),
                 "--wind-class", "1A", "2A"])
    printed = capsys.readouterr()
    assert code == 0, printed.err
    assert "IEC class I (Rayleigh, mean 10 m/s)" in printed.out
    for name in ("power_curve.csv", "power_curve.awesio.yml", "summary.json", "report.html",
                 "assessment.png"):
        assert (out / name).exists()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["points"]["verified"] == 3
    assert "w = 10.00 m/s" in printed.err  # progress with the current wind speed
