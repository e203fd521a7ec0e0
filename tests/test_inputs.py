"""Every bad input gets one line naming what is wrong and what is allowed, a non-zero exit and no
traceback, before any expensive work (issue: the main job works out of the box)."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from awesopt.cli import main

DATA = Path(__file__).parent / "data"
FIG8 = DATA / "fig8_power_curve_digitized.csv"


def run(capsys, *argv):
    """Exit code, standard output and error of the command line, argparse errors included."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:          # argparse's own usage errors
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def curve_file(tmp_path, text, name="curve.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


AWESOPT_HEADER = "wind_speed_reference_m_s,status,average_power_electrical_W\n"

#: (file text, expected message) of power curves `awesopt aep` must refuse with exit status 2.
BAD_CURVES = [
    ("wind_m_s,power_kW\n5,1\n4,2\n6,3\n", "wind speeds must increase strictly: 4 m/s is below 5 m/s "
                                           "(lines 2 and 3)"),
    ("wind_m_s,power_kW\n5,1\n5,2\n6,3\n", "5 m/s repeats 5 m/s (lines 2 and 3)"),
    ("wind_m_s,power_kW\n5,1\n6,nan\n", "line 3: power nan is not a finite number"),
    ("wind_m_s,power_kW\n5,1\n6,inf\n", "line 3: power inf is not a finite number"),
    ("wind_m_s,power_kW\n-1,0\n6,2\n", "line 2: wind speed -1.0 must be a finite number >= 0"),
    ("wind_m_s,power_kW\n5,1\n", "1 row; a power curve needs at least two"),
    ("wind_m_s,power_kW\n", "0 rows; a power curve needs at least two"),
    ("wind,power_kW\n5,1\n6,2\n", "the wind-speed column 'wind' must name its unit"),
    ("wind_m_s,power\n5,1\n6,2\n", "the power column 'power' must name its unit"),
    ("wind_m_s,power_kW\n5,one\n6,2\n", "line 2 is not numbers in the columns 'wind_m_s' and 'power_kW'"),
    (AWESOPT_HEADER + "9.5,verified,9000.0\n10.0,failed,nan\n", "1 verified row; a power curve needs "
                                                                 "at least two"),
    ("", "no header and no rows"),
]


@pytest.mark.parametrize("text, message", BAD_CURVES)
def test_aep_refuses_a_bad_power_curve(tmp_path, capsys, text, message):
    code, _, err = run(capsys, "aep", "--power-curve", curve_file(tmp_path, text), "--wind-class", "I")
    assert code == 2
    assert message in err
    assert err.startswith("awesopt: error: ") and err.count("\n") == 1


def test_aep_refuses_a_file_that_is_not_utf8(tmp_path, capsys):
    path = tmp_path / "latin1.csv"
    path.write_bytes("wind_m_s,puissance_kW\n5,1\n6,2\n# \u00e9t\u00e9\n".encode("latin-1"))
    code, _, err = run(capsys, "aep", "--power-curve", path, "--wind-class", "I")
    assert code == 2
    assert "latin1.csv: the power curve is not UTF-8 text (byte 0xe9 at offset" in err


def test_aep_refuses_a_missing_file(tmp_path, capsys):
    code, _, err = run(capsys, "aep", "--power-curve", tmp_path / "missing.csv", "--wind-class", "I")
    assert code == 2
    assert "missing.csv: cannot read the power curve (No such file or directory)" in err
    code, _, err = run(capsys, "aep", "--power-curve", FIG8, "--wind-data", tmp_path / "none.csv")
    assert code == 2
    assert "none.csv: cannot read the wind data (No such file or directory)" in err


def test_aep_reads_units_from_the_header(tmp_path, capsys):
    w, p = np.array([4.0, 8.0, 12.0, 16.0]), np.array([1.0, 5.0, 9.0, 9.5])
    results = []
    for unit, scale in (("W", 1e3), ("kW", 1.0), ("MW", 1e-3)):
        text = "wind_speed [m/s],power_" + unit + "\n" + "".join(
            f"{a},{b * scale}\n" for a, b in zip(w, p))
        code, out, err = run(capsys, "aep", "--power-curve", curve_file(tmp_path, text), "--weibull",
                             "2", "8")
        assert code == 0 and err == ""
        results.append(out.splitlines()[1].split()[-5])
    assert results[0] == results[1] == results[2]     # the same AEP whatever the declared unit


def test_aep_warns_when_the_magnitude_does_not_fit_the_unit(tmp_path, capsys):
    text = "wind_m_s,power_W\n4,1.0\n8,5.0\n12,9.0\n"          # kW values under a W header
    code, out, err = run(capsys, "aep", "--power-curve", curve_file(tmp_path, text), "--wind-class", "I")
    assert code == 0
    assert err.startswith("awesopt: warning: ") and "column 'power_W'" in err
    assert "the largest |power| is 9 W" in err
    assert "IEC class I" in out


@pytest.mark.parametrize("value", ["0", "-5", "nan", "inf"])
def test_rated_power_must_be_positive(capsys, value):
    code, _, err = run(capsys, "aep", "--power-curve", FIG8, "--wind-class", "I", "--rated-power", value)
    assert code == 2
    assert f"--rated-power: {value!r}: must be a finite number > 0" in err


def test_a_rated_power_below_the_curve_maximum_warns(capsys):
    code, out, err = run(capsys, "aep", "--power-curve", FIG8, "--wind-class", "I", "--rated-power", "1")
    assert code == 0
    assert "awesopt: warning: rated power 1 W is more than 1 % below the power curve's maximum" in err


def test_the_paper_rating_does_not_warn(capsys):
    # PC2017 rates its 10.31 kW curve at 10.3 kW: within the 1 % slack
    code, _, err = run(capsys, "aep", "--power-curve", FIG8, "--wind-class", "I", "--rated-power", "10300")
    assert code == 0 and err == ""


def test_wind_speeds_that_collide_at_the_store_resolution(tmp_path, capsys):
    code, _, err = run(capsys, "assess", "--wind-speeds", "22", "22.01", "0.005", "--out", tmp_path)
    assert code == 2
    assert "both round to 22.00 m/s" in err or "both round to 22.01 m/s" in err
    assert list(tmp_path.iterdir()) == []                     # refused before anything was made


def test_a_wind_speed_above_the_envelope_limit_is_refused_before_solving(tmp_path, capsys):
    code, out, err = run(capsys, "cycle", "--wind", "23", "--out", tmp_path / "c")
    assert code == 1
    assert err.startswith("awesopt: no periodic cycle exists at w_ref = 23 m/s")
    assert "solving" not in err and out == ""
    assert not (tmp_path / "c").exists()


@pytest.mark.parametrize("command", [["cycle", "--wind", "10"], ["power-curve"], ["assess"]])
def test_an_unwritable_output_folder_is_refused_before_solving(tmp_path, capsys, command):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    code, _, err = run(capsys, *command, "--out", blocker / "sub")
    assert code == 2
    assert f"--out {blocker / 'sub'}: cannot write there (Not a directory)" in err
    code, _, err = run(capsys, *command, "--out", blocker)
    assert code == 2
    assert f"--out {blocker}: is a file, not a folder" in err
    assert "solving" not in err and "assessing" not in err


@pytest.mark.parametrize("argv, message", [
    (["--wind", "-3"], "outside the allowed range 0 to 60 m/s"),
    (["--wind", "ten"], "'ten' is not a number"),
])
def test_cli_bad_wind_option(tmp_path, capsys, argv, message):
    with pytest.raises(SystemExit) as exc:
        main(["cycle", *argv, "--out", str(tmp_path)])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err


def test_cli_bad_grid_option(tmp_path, capsys):
    code = main(["cycle", "--wind", "10", "--out", str(tmp_path), "--intervals", "2"])
    assert code == 2
    assert "numerics.intervals = 2: allowed range is >= 4" in capsys.readouterr().err


BAD_CONFIGS = [
    ("[envelope]\ntether_length_min = 50.0\ntether_length_max = 90.0",
     "envelope.tether_length_max = 90.0 [m] must be above altitude_min = 100.0 [m]"),
    ('[numerics]\nlinear_solver = "ma57"',
     "numerics.linear_solver = 'ma57': IPOPT cannot load it (Invalid_Option)"),
    ('[numerics]\nlinear_solver = "pardiso"', "numerics.linear_solver = 'pardiso': allowed values are"),
]


@pytest.mark.parametrize("text, message", BAD_CONFIGS)
def test_a_configuration_that_cannot_work_is_refused_at_load_time(tmp_path, capsys, text, message):
    path = tmp_path / "bad.toml"
    path.write_text('preset = "ap2"\n' + text + "\n")
    code, _, err = run(capsys, "cycle", "--config", path, "--wind", "10", "--out", tmp_path / "o")
    assert code == 2
    assert message in err
    assert not (tmp_path / "o").exists()


def test_a_configuration_that_is_not_utf8(tmp_path, capsys):
    path = tmp_path / "latin1.toml"
    path.write_bytes('preset = "ap2"\nname = "\u00e9olienne"\n'.encode("latin-1"))
    code, _, err = run(capsys, "model", "info", "--config", path)
    assert code == 2
    assert "latin1.toml: the configuration is not UTF-8 text (byte 0xe9 at offset 23)" in err


def test_no_traceback_for_user_mistakes_in_a_real_process(tmp_path):
    path = curve_file(tmp_path, "wind_m_s,power_kW\n5,1\n5,2\n")
    result = subprocess.run([sys.executable, "-m", "awesopt.cli", "aep", "--power-curve", str(path),
                             "--wind-class", "I"], capture_output=True, text=True)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr and "repeats" in result.stderr


@pytest.mark.slow
def test_assess_with_no_verified_point_writes_what_it_can_and_fails(tmp_path, capsys):
    config = tmp_path / "hopeless.toml"
    config.write_text('preset = "ap2"\nname = "hopeless"\n[numerics]\nmax_iterations = 2\n'
                      "intervals = 10\n")
    out = tmp_path / "results"
    code, _, err = run(capsys, "assess", "--config", config, "--wind-speeds", "9", "10", "1",
                       "--out", out, "--workers", "1")
    assert code == 1
    assert "no energy yield: 0 of 2 wind speeds gave a verified cycle; an energy yield needs at " \
           "least 2 (first reason: IPOPT did not converge: Maximum_Iterations_Exceeded" in err
    for name in ("power_curve.csv", "power_curve.awesio.yml", "summary.json", "assessment.png",
                 "report.html"):
        assert (out / name).stat().st_size > 0, name
    rows = (out / "power_curve.csv").read_text().splitlines()
    assert len(rows) == 3 and all(",failed," in r for r in rows[1:])
    summary = json.loads((out / "summary.json").read_text())
    assert summary["points"]["failed"] == 2 and summary["wind_resources"] == []
    assert math.isnan(summary["rated_power_W"])
    assert "No energy yield" in (out / "report.html").read_text()
    # the power-curve command on the same case, in a folder of its own (an assessment's folder
    # refuses another kind of run) with the same solved points: non-zero too
    import shutil

    shutil.copytree(out / "points", tmp_path / "curve" / "points")
    code, _, err = run(capsys, "power-curve", "--config", config, "--wind-speeds", "9", "10", "1",
                       "--out", tmp_path / "curve", "--workers", "1")
    assert code == 1 and "no verified cycle at any of the 2 wind speeds" in err
