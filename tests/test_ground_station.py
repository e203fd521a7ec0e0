import casadi as ca
import numpy as np
import pytest

from awesopt import load_preset
from awesopt.model import ground_station as gs
from awesopt.model.dynamics import numpy_on_casadi


def test_mechanical_power_is_tension_times_reel_speed():
    assert gs.mechanical_power(2000.0, 5.0) == 10000.0


@pytest.mark.parametrize("p_m", [10000.0, 2500.0])
def test_constant_efficiency_generating(p_m):
    # eta P_m, within eps (1/eta - eta) / 2 = 0.62 W of the exact branch
    assert gs.electrical_power_constant(p_m, 0.94, 10.0) == pytest.approx(0.94 * p_m, abs=0.7)


@pytest.mark.parametrize("p_m", [-10000.0, -2500.0])
def test_constant_efficiency_motoring_costs_more_than_the_mechanical_work(p_m):
    p_e = gs.electrical_power_constant(p_m, 0.94, 10.0)
    assert p_e == pytest.approx(p_m / 0.94, abs=0.7)
    assert p_e < p_m


def test_constant_efficiency_is_exactly_zero_at_zero_and_smooth():
    assert gs.electrical_power_constant(0.0, 0.94) == 0.0
    x = ca.SX.sym("x")
    with numpy_on_casadi():                  # how the model build calls it
        d = ca.Function("d", [x], [ca.jacobian(gs.electrical_power_constant(x, 0.94, 10.0), x)])
    slopes = [float(d(v)) for v in (-1e4, -1.0, 0.0, 1.0, 1e4)]
    assert slopes[0] == pytest.approx(1 / 0.94, rel=1e-6)
    assert slopes[-1] == pytest.approx(0.94, rel=1e-6)
    assert slopes[2] == pytest.approx((0.94 + 1 / 0.94) / 2)
    assert np.all(np.diff(slopes) < 0)  # monotone transition


def test_loss_map_hand_value():
    # tau = 2000 * 0.15 = 300 N m, omega = 6 / 0.15 = 40 rad/s
    # P_e = -100 + (-0.5) 40^2 + (-0.01) 300^2 + 0.97 * 40 * 300 = -100 - 800 - 900 + 11640
    value = gs.electrical_power_loss_map(2000.0, 6.0, 0.15, (-100.0, -0.5, -0.01, 0.97))
    assert value == pytest.approx(9840.0)


def test_loss_map_with_unit_coupling_is_the_mechanical_power():
    assert gs.electrical_power_loss_map(1500.0, -4.0, 0.2, (0, 0, 0, 1.0)) == pytest.approx(-6000.0)


def test_dispatch_on_the_configured_model():
    station = load_preset("ap2").system.ground_station
    assert gs.electrical_power(station, 2000.0, 5.0) == pytest.approx(9400.0, abs=0.7)
