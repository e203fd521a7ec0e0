"""A tabulated wind profile (awesopt.model.profile_table): equal to its table, the log law when
tabulated from it, its stated rules below and above the table, twice continuously
differentiable, monotone where the table is; the envelope's proved wind limit with veer; and its
configuration checked in one line and written only when it is used."""

from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import yaml

from awesopt import load_preset
from awesopt.config import ConfigError, dumps, loads, replace
from awesopt.cycle.seeds import shipped_seeds, system_key
from awesopt.model import atmosphere
from awesopt.model.feasibility import highest_feasible_wind_speed, infeasibility, table_bound
from awesopt.model.profile_table import table_wind

AP2 = load_preset("ap2")
AWESPA = Path(__file__).resolve().parents[2] / "shared" / "reference" / "awespa"


def tabulated(altitudes, u, v=None, configuration=AP2):
    """``configuration`` with the wind tabulated at ``altitudes`` [m]."""
    v = [0.0] * len(altitudes) if v is None else v
    return replace(configuration, site={"wind_profile": "table",
                                        "profile_altitudes": list(map(float, altitudes)),
                                        "profile_u": list(map(float, u)),
                                        "profile_v": list(map(float, v))})


#: The AP2's log law (h_r 0.1 m, h_ref 10 m) tabulated every 10 m from 10 to 1000 m.
HEIGHTS = np.arange(10.0, 1001.0, 10.0)
LOG = tabulated(HEIGHTS, np.log(HEIGHTS / 0.1) / np.log(10.0 / 0.1))


def log_law(h):
    return np.log(h / 0.1) / np.log(10.0 / 0.1)


def test_the_reading_is_the_table_at_its_altitudes_scaled_to_one_at_the_reference_height():
    h, u, v = [20.0, 50.0, 100.0, 200.0, 400.0], [3.0, 4.0, 5.0, 6.0, 6.5], [0.0, 0.5, 1.0, 1.5, 3.0]
    site = tabulated(h, u, v, replace(AP2, site={"reference_height": 100.0})).system.site
    x, y = table_wind(site, np.array(h))
    scale = np.hypot(5.0, 1.0)                            # |(u, v)| at the reference height
    np.testing.assert_allclose(x, np.array(u) / scale, rtol=1e-12)
    np.testing.assert_allclose(y, np.array(v) / scale, rtol=1e-12, atol=1e-13)
    wx, wy = atmosphere.wind_vector(site, 100.0, 8.0)
    assert float(np.hypot(wx, wy)) == pytest.approx(8.0, rel=1e-12)   # w_ref: the speed there
    assert float(atmosphere.wind_speed(site, 100.0, 8.0)) == pytest.approx(8.0, rel=1e-12)


def test_a_table_of_the_log_law_is_the_log_law_where_the_aircraft_flies():
    site = LOG.system.site
    z = np.linspace(50.0, 1000.0, 20001)
    u, v = table_wind(site, z)
    np.testing.assert_allclose(u, log_law(z), rtol=5e-5)        # measured: 1.4e-5 at most
    assert np.all(v == 0.0)
    # eq. 1 itself at 100 m: ln(1000) / ln(100) = 1.5
    assert float(atmosphere.wind_speed(site, 100.0, 1.0)) == pytest.approx(1.5, rel=1e-6)


def test_below_the_table_the_log_law_through_its_lowest_point_and_above_it_its_highest_point():
    h = [30.0, 60.0, 120.0, 240.0, 480.0]
    u = [0.8, 0.9, 1.0, 1.1, 1.3]
    site = tabulated(h, u, configuration=replace(AP2, site={"reference_height": 120.0})).system.site
    (low,), _ = table_wind(site, np.array([15.0]))
    # h_r = 0.1 m: u(15) = u(30) ln(150) / ln(300), the direction held
    assert low == pytest.approx(0.8 * np.log(150.0) / np.log(300.0), rel=2e-3)
    high, _ = table_wind(site, np.array([800.0, 1500.0, 2500.0]))
    np.testing.assert_allclose(high, 1.3, rtol=1e-4)


def test_the_profile_is_twice_continuously_differentiable_for_the_ocp():
    h = ca.SX.sym("h")
    u = table_wind(LOG.system.site, h)[0]
    curvature = ca.Function("d2u", [h], [ca.hessian(u, h)[0]])
    for knot in (100.0, 101.0, 102.0, 250.0, 500.0):       # sample points of the B-spline
        left, right = (float(curvature(knot + s)) for s in (-1e-7, 1e-7))
        assert left == pytest.approx(right, rel=1e-4, abs=1e-12)
        # near the log law's -1 / (h^2 ln 100): the cubic through the table bends a little
        # otherwise (its second derivative is not the law's; measured within 5 %)
        assert left == pytest.approx(-1.0 / knot**2 / np.log(100.0), rel=0.1)


def test_the_profile_is_monotone_where_the_table_is_and_keeps_to_its_range_at_a_maximum():
    h = [10.0, 50.0, 100.0, 150.0, 200.0, 300.0, 500.0]
    u = [0.5, 0.95, 1.0, 1.01, 1.2, 1.1, 1.05]     # a knee at 100 m, a maximum at 200 m
    site = tabulated(h, u).system.site
    z = np.linspace(10.0, 200.0, 40001)
    x, _ = table_wind(site, z)
    assert np.all(np.diff(x) >= -1e-9)               # increasing up to the maximum ...
    z = np.linspace(200.0, 500.0, 40001)
    x, _ = table_wind(site, z)
    assert x.max() <= 1.2 / 0.5 + 1e-4               # ... no overshoot past it (u / u(10 m))


@pytest.mark.skipif(not AWESPA.is_dir(), reason="../shared/reference/awespa absent")
def test_every_awespa_profile_is_read_monotone_where_its_table_is():
    doc = yaml.safe_load((AWESPA / "wind_resource.yml").read_text())
    h = doc["altitudes"]
    config = replace(AP2, site={"reference_height": float(doc["metadata"]["reference_height"])})
    for profile in doc["profiles"]:
        u, v = (np.array(profile[k]) for k in ("u_normalized", "v_normalized"))
        site = tabulated(h, u, v, config).system.site
        z = np.linspace(h[0], h[-1], 49001)
        x, y = table_wind(site, z)
        for data, read in ((u, x), (v, y)):
            for a, b, da, db in zip(h, h[1:], data, data[1:]):
                inside = (z >= a) & (z <= b)
                steps = np.diff(read[inside]) * np.sign(db - da)
                assert np.all(steps >= -1e-6 * np.ptp(data)), (profile["id"], a, b)


def test_the_wind_limit_of_a_log_table_is_the_log_laws_and_veer_raises_it():
    assert highest_feasible_wind_speed(LOG.system) == pytest.approx(
        highest_feasible_wind_speed(AP2.system), rel=1e-9)                  # 21.33 m/s
    # one speed at every altitude whose direction turns by 60 deg from 100 to 700 m: along
    # the middle direction each altitude's wind is at least cos 30 deg of it
    h = np.arange(10.0, 1001.0, 10.0)
    turn = np.radians(np.clip((h - 100.0) / 600.0, 0.0, 1.0) * 60.0)
    veer = tabulated(h, np.cos(turn), np.sin(turn))
    bound, angle = table_bound(veer.system)
    assert np.degrees(angle) == pytest.approx(30.0, abs=0.2)
    assert bound == pytest.approx(np.cos(np.radians(30.0)), rel=1e-3)
    limit = highest_feasible_wind_speed(veer.system)
    assert limit == pytest.approx(32.0 / np.cos(np.radians(30.0)), rel=1e-3)   # 36.95 m/s
    assert infeasibility(veer.system, limit - 0.01) is None
    assert "projected on the direction 30" in infeasibility(veer.system, limit + 0.01)


def test_a_table_is_checked_in_one_line_and_written_only_when_it_is_used():
    with pytest.raises(ConfigError, match="given, but wind_profile = 'log'"):
        replace(AP2, site={"profile_altitudes": [10.0, 20.0, 30.0, 40.0]})
    with pytest.raises(ConfigError, match="the same length, at least 4"):
        tabulated([10.0, 20.0, 30.0], [1.0, 1.1, 1.2])
    with pytest.raises(ConfigError, match="must increase strictly"):
        tabulated([10.0, 30.0, 20.0, 40.0], [1.0, 1.1, 1.2, 1.3])
    with pytest.raises(ConfigError, match="reference_height = 10.0 .m.: outside"):
        tabulated([20.0, 30.0, 40.0, 50.0], [1.0, 1.1, 1.2, 1.3])
    with pytest.raises(ConfigError, match="must not vanish"):
        tabulated([10.0, 20.0, 30.0, 40.0], [1.0, 0.0, 1.2, 1.3])
    assert loads(dumps(LOG)) == LOG and "profile_u" in dumps(LOG)
    # a configuration without a table is written and keyed as before: the shipped seeds apply
    assert "profile_" not in dumps(AP2) and shipped_seeds(AP2) is not None
    assert system_key(LOG) != system_key(AP2)


@pytest.fixture(scope="module")
def optimum_10():
    from awesopt.cycle.multistart import solve_cycle

    return solve_cycle(AP2, 10.0)               # from the shipped seed: the curve's optimum


def _azimuth(cycle) -> float:
    """The path's mean azimuth [deg], from north (x) towards east (y)."""
    return float(np.degrees(np.arctan2(np.mean(cycle.states["p_y"]),
                                       np.mean(cycle.states["p_x"]))))


@pytest.mark.slow
def test_a_table_of_the_log_law_gives_the_log_laws_cycle(optimum_10):
    from awesopt.cycle.solver import CycleSolver

    table = CycleSolver(LOG).warm(10.0, optimum_10, fallback=False)
    assert optimum_10.verified and table.verified
    # the same optimum: measured 7e-8 apart in power (28 iterations from the log law's)
    assert table.average_power == pytest.approx(optimum_10.average_power, rel=1e-5)
    assert table.period == pytest.approx(optimum_10.period, rel=1e-3)
    assert _azimuth(table) == pytest.approx(_azimuth(optimum_10), abs=0.05)


@pytest.mark.slow
def test_a_veering_profile_turns_the_optimum_with_the_wind_and_it_still_verifies(optimum_10):
    from awesopt.cycle.solver import CycleSolver

    # the log law's speed, its direction turning from north at 100 m to 20 deg east at 500 m
    turn = np.radians(np.clip((HEIGHTS - 100.0) / 400.0, 0.0, 1.0) * 20.0)
    veer = tabulated(HEIGHTS, log_law(HEIGHTS) * np.cos(turn), log_law(HEIGHTS) * np.sin(turn))
    turned = CycleSolver(veer).warm(10.0, optimum_10, fallback=False)
    assert turned.verified, turned.message
    shift = _azimuth(turned) - _azimuth(optimum_10)
    # towards the veer (east), by less than the wind turns at the highest altitude it flies:
    # measured +2.4 deg, flying from 100 m (the floor) up
    top = turned.summary.altitude_max
    assert 0.5 < shift < 20.0 * (min(top, 500.0) - 100.0) / 400.0
    # the same speeds: the power within the log law's by the wind's turn alone, measured -0.007 %
    assert turned.average_power == pytest.approx(optimum_10.average_power, rel=2e-3)


def test_the_quasi_steady_model_reads_a_table_as_its_law():
    from awesopt.qsm.cycle import optimal_curve

    (table,), (law,) = optimal_curve(LOG.system, [10.0]), optimal_curve(AP2.system, [10.0])
    assert table.average_power == pytest.approx(law.average_power, rel=1e-6)   # measured 7e-9
