"""The envelope bound on the wind speed: above it no periodic cycle exists (proved, not solved)."""

import math

import pytest

from awesopt import load_preset
from awesopt.cli import main
from awesopt.config import replace
from awesopt.cycle.multistart import solve_cycle
from awesopt.model.feasibility import NoCycleExists, highest_feasible_wind_speed, infeasibility

AP2 = load_preset("ap2")


def test_ap2_bound_is_where_the_wind_at_100_m_reaches_32_m_per_s():
    # log profile, h_ref 10 m, h_r 0.1 m: w(100 m) = w_ref ln(1000) / ln(100) = 1.5 w_ref
    assert highest_feasible_wind_speed(AP2.system) == pytest.approx(32.0 / 1.5, rel=1e-12)
    assert infeasibility(AP2.system, 21.3) is None
    reason = infeasibility(AP2.system, 22.0)
    assert "33.00 m/s" in reason and "airspeed_max = 32" in reason and "21.33" in reason


def test_bound_follows_the_envelope_and_the_shear_law():
    lower = replace(AP2, envelope={"altitude_min": 50.0})
    assert highest_feasible_wind_speed(lower.system) == pytest.approx(
        32.0 * math.log(100.0) / math.log(500.0), rel=1e-12)
    power = replace(AP2, site={"wind_profile": "power", "shear_exponent": 0.2})
    assert highest_feasible_wind_speed(power.system) == pytest.approx(32.0 / 10.0 ** 0.2, rel=1e-12)


def test_solve_refuses_before_building_anything():
    with pytest.raises(NoCycleExists, match="no periodic cycle exists at w_ref = 23 m/s"):
        solve_cycle(AP2, 23.0)


def test_cli_names_the_bound(tmp_path, capsys):
    assert main(["cycle", "--wind", "23", "--out", str(tmp_path)]) == 1
    assert "feasible only up to w_ref = 21.33 m/s" in capsys.readouterr().err
