import casadi as ca
import numpy as np
import pytest

from awesopt import load_preset
from awesopt.model import atmosphere
from awesopt.model.dynamics import numpy_on_casadi


def test_log_law_at_200m_hand_value():
    # w(200) = 10 * ln(200 / 0.1) / ln(10 / 0.1) = 10 * 7.6009 / 4.6052
    assert atmosphere.wind_log(200.0, 10.0) == pytest.approx(16.5051, abs=1e-4)


def test_log_law_returns_reference_speed_at_reference_height():
    assert atmosphere.wind_log(10.0, 7.3) == pytest.approx(7.3, rel=1e-12)


def test_power_law_hand_value():
    # 10 * (200 / 10) ** 0.2 = 18.2056
    assert atmosphere.wind_power_law(200.0, 10.0, 10.0, 0.2) == pytest.approx(18.2056, abs=1e-4)


def test_isa_density_at_1000m_matches_standard_table():
    # ISO 2533 / US standard atmosphere: 1.1117 kg/m^3 at 1000 m
    assert atmosphere.density_isa(1000.0) == pytest.approx(1.1117, abs=2e-4)
    assert atmosphere.density_isa(0.0) == pytest.approx(1.225)


def test_functions_work_on_arrays_and_casadi_symbols():
    h = np.array([50.0, 200.0])
    np.testing.assert_allclose(atmosphere.wind_log(h, 10.0),
                               [atmosphere.wind_log(50.0, 10.0), atmosphere.wind_log(200.0, 10.0)])
    hs = ca.SX.sym("h")
    with numpy_on_casadi():                  # how the model build calls them
        f = ca.Function("f", [hs], [atmosphere.wind_log(hs, 10.0) + atmosphere.density_isa(hs)])
    assert float(f(200.0)) == pytest.approx(atmosphere.wind_log(200.0, 10.0)
                                            + atmosphere.density_isa(200.0))


def test_site_dispatch_and_inverse():
    site = load_preset("ap2").system.site
    assert atmosphere.wind_speed(site, 200.0, 10.0) == pytest.approx(16.5051, abs=1e-4)
    assert atmosphere.reference_wind_speed(site, 200.0, 16.5051) == pytest.approx(10.0, abs=1e-4)
    assert atmosphere.density(site, 500.0) == pytest.approx(1.225)
