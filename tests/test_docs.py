"""The documentation: the generated references are those of the code (every command, option,
configuration field and output listed), the worked examples are what runs, and the paper is
cited right everywhere."""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import os
import re
import runpy
import subprocess
import sys
import typing
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _generator():
    spec = importlib.util.spec_from_file_location("docs_generate", ROOT / "docs" / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_generated_pages_are_those_of_the_code():
    gen = _generator()
    for name, generate in gen.GENERATORS.items():
        assert gen.PAGES[name].read_text() == generate() + "\n", \
            f"{gen.PAGES[name]} is stale: run python docs/generate.py"


def test_every_command_and_option_is_in_the_command_line_reference():
    from awesopt.cli.parser import build_parser

    page = (ROOT / "docs" / "reference" / "cli.md").read_text()
    seen = 0
    for line, parser in _generator()._commands(build_parser()):
        assert f"## `{line}`" in page
        for action in parser._actions:
            for option in action.option_strings:
                if option not in ("-h", "--help"):
                    assert f"`{option}`" in page.split(f"## `{line}`")[1].split("\n## ")[0], \
                        (line, option)
                    seen += 1
    assert seen > 60


def _fields(cls, prefix):
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        path = f"{prefix}.{f.name}"
        if dataclasses.is_dataclass(hints[f.name]):
            yield from _fields(hints[f.name], path)
        else:
            yield path


def test_every_configuration_field_is_in_the_configuration_reference():
    from awesopt.config import system
    from awesopt.config.numerics import Numerics

    page = (ROOT / "docs" / "reference" / "configuration.md").read_text()
    sections = {"aircraft": system.Aircraft, "aerodynamics": system.PolynomialAerodynamics,
                "tether": system.Tether, "ground_station": system.GroundStation,
                "envelope": system.Envelope, "site": system.Site, "numerics": Numerics}
    paths = [p for key, cls in sections.items() for p in _fields(cls, key)]
    paths += list(_fields(system.BodyTableAerodynamics, "aerodynamics"))
    missing = [p for p in paths if f"| `{p}` |" not in page]
    assert missing == [] and len(paths) > 100
    # with the preset's values and their sources: the mass of the AP2, from its papers
    assert "| `aircraft.mass` | kg | mass m | float | > 0 | required | `36.8` | OCAM2019" in page


def test_every_output_file_is_described():
    from awesopt.outputs.folder import KIND_FILES

    files = _generator().FILES
    assert {n for names in KIND_FILES.values() for n in names} <= set(files)


def test_the_python_api_page_shows_the_example_as_it_is():
    page = (ROOT / "docs" / "guide" / "python-api.md").read_text()
    shown = re.search(r"```python\n(.*?)```", page, re.S).group(1)
    assert shown == (ROOT / "examples" / "api_example.py").read_text()


@pytest.mark.slow
def test_the_python_api_example_runs(tmp_path, capsys, monkeypatch):
    from awesopt import runtime

    monkeypatch.setattr(sys, "argv", ["api_example.py", str(tmp_path / "out")])
    # as a user runs it: the API's default workers, the cores up to 2 (no stand-in solver here)
    monkeypatch.setattr(runtime, "default_workers", lambda: min(2, os.cpu_count() or 1))
    runpy.run_path(str(ROOT / "examples" / "api_example.py"), run_name="__main__")
    printed = capsys.readouterr().out
    assert printed.startswith("verified 10.29 kW")
    assert "IEC class I (Rayleigh, mean 10 m/s): AEP " in printed
    assert (tmp_path / "out" / "power_curve.png").stat().st_size > 10_000


def test_the_example_aircraft_is_the_preset_scaled_by_the_study_rules():
    import awesopt
    from awesopt.study.spec import scaled

    mine = awesopt.load(ROOT / "examples" / "ap2-twice.toml")
    rule = scaled(awesopt.load_preset("ap2"), 2.0, 2.5)
    for section in ("aircraft", "tether", "envelope"):
        a, b = getattr(mine.system, section), getattr(rule.system, section)
        for f in dataclasses.fields(a):
            x, y = getattr(a, f.name), getattr(b, f.name)
            assert x == pytest.approx(y, rel=1e-6), (section, f.name)
    assert mine.system.aerodynamics == rule.system.aerodynamics


def test_the_paper_is_cited_right_everywhere():
    tracked = subprocess.run(["git", "-C", str(ROOT), "ls-files"], capture_output=True,
                             text=True)
    if tracked.returncode != 0:
        pytest.skip("not a git checkout")
    wrong = []
    for name in tracked.stdout.split():
        path = ROOT / name
        if path.suffix in (".md", ".py", ".toml", ".cff", ".txt", ".yml", ".cfg") and path.is_file():
            if "Power" + "Tech" in path.read_text(errors="replace"):
                wrong.append(name)
    assert wrong == []
    assert "21st International Conference on Process Control" in (ROOT / "CITATION.cff").read_text()
