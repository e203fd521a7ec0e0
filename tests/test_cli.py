import subprocess
import sys
from pathlib import Path

import pytest

from awesopt import config as cfg
from awesopt.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_preset_list(capsys):
    code, out, _ = run(capsys, "preset", "list")
    assert code == 0
    assert "ap2 " in out and "ap2-malz2019" in out


def test_preset_export_is_an_editable_file_with_the_published_values(capsys, tmp_path):
    code, out, _ = run(capsys, "preset", "export", "ap2")
    assert code == 0
    # the AP2's published mass and geometry (AP2.md: OCAM2019 Table A1, Malz2019 Table 1)
    for line in ("mass = 36.8 ", "wing_area = 3.0 ", "wing_span = 5.5 ", "chord = 0.55 "):
        assert line in out
    # a user edits one value of the exported file: that value changes, nothing else does
    path = tmp_path / "my.toml"
    path.write_text(out.replace("mass = 36.8 ", "mass = 40.0 "))
    edited = cfg.load(path)
    assert edited.system.aircraft.mass == 40.0
    assert edited == cfg.replace(cfg.load_preset("ap2"), aircraft={"mass": 40.0})


def test_preset_show_unknown_name(capsys):
    code, _, err = run(capsys, "preset", "show", "ap9")
    assert code == 2
    assert "preset 'ap9': unknown (did you mean 'ap2'?)" in err
    assert "Traceback" not in err


def test_model_info(capsys):
    code, out, _ = run(capsys, "model", "info", "--preset", "ap2-malz2019")
    assert code == 0
    assert "states 24, algebraic 1, controls 4" in out
    assert "body_table" in out and "tension" in out


@pytest.mark.parametrize("text, message", [
    ("[aircraft]\nmass = -2", "aircraft.mass = -2.0 [kg]: allowed range is > 0"),
    ("[aircraft]\nspan = 5", "aircraft.span: unknown key (did you mean"),
    ("[envelope]\nairspeed_min = 40.0", "envelope.airspeed_min = 40.0 must be below airspeed_max"),
    ("[aircraft\n", "not valid TOML"),
    ("[aircraft]\nmass = [1]", "expected a number, got list"),
])
def test_bad_config_through_the_cli_exits_2_without_traceback(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text('preset = "ap2"\n' + text)
    result = subprocess.run([sys.executable, "-m", "awesopt.cli", "model", "info", "--config", str(path)],
                            capture_output=True, text=True)
    assert result.returncode == 2
    assert message in result.stderr
    assert "Traceback" not in result.stderr


def test_modified_config_through_the_cli(tmp_path, capsys):
    path = tmp_path / "heavy.toml"
    path.write_text('preset = "ap2"\nname = "heavy"\n[aircraft]\nmass = 45.0\n')
    code, out, _ = run(capsys, "model", "info", "--config", str(path))
    assert code == 0 and out.startswith("heavy:")


def test_version_is_one_fact_in_the_cli_the_citation_and_the_changelog(capsys):
    from awesopt import __version__

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"awesopt {__version__}"
    root = Path(__file__).parent.parent
    assert f"\nversion: {__version__}\n" in (root / "CITATION.cff").read_text()
    changelog = (root / "CHANGELOG.md").read_text()
    assert changelog.split("\n## ")[1].startswith(f"{__version__} (")      # the newest entry
    assert "MIT License" in (root / "LICENSE").read_text()
