import numpy as np
import pytest

from awesopt.model import tether


def test_tether_drag_coefficient_order_of_magnitude_from_model_md():
    # d = 2.5 mm, l = 400 m, S = 3 m^2, cos^2 = 1: C_Dt = 1.2 * 0.0025 * 400 / 12 = 0.1
    assert tether.tether_drag_coefficient(400.0, 0.0025, 1.2, 3.0, 1.0) == pytest.approx(0.1)


def test_tether_drag_scales_with_cos2_of_flight_path_plus_zenith():
    # gamma + psi = 60 deg -> cos^2 = 0.25
    cos2 = tether.cos2_from_angles(np.radians(10.0), np.radians(50.0))
    assert cos2 == pytest.approx(0.25)
    assert tether.tether_drag_coefficient(400.0, 0.0025, 1.2, 3.0, cos2) == pytest.approx(0.025)


@pytest.mark.parametrize("gamma_deg, psi_deg", [(0.0, 60.0), (-15.0, 45.0), (20.0, 30.0)])
def test_vector_form_equals_angle_form_in_the_longitudinal_plane(gamma_deg, psi_deg):
    gamma, psi = np.radians(gamma_deg), np.radians(psi_deg)
    # NED, wind plane: aircraft downwind (north) at zenith angle psi; air path at flight path angle
    # gamma above the horizontal, heading downwind (Fig. 4 of the paper)
    position = 400.0 * np.array([np.sin(psi), 0.0, -np.cos(psi)])
    air_velocity = 30.0 * np.array([np.cos(gamma), 0.0, -np.sin(gamma)])
    assert tether.cos2_from_vectors(air_velocity, position) == pytest.approx(
        tether.cos2_from_angles(gamma, psi), abs=1e-12)


def test_crosswind_flight_perpendicular_to_tether_has_full_drag():
    assert tether.cos2_from_vectors([0.0, 30.0, 0.0], [300.0, 0.0, -200.0]) == pytest.approx(1.0)
    assert tether.cos2_from_vectors([3.0, 0.0, -2.0], [300.0, 0.0, -200.0]) == pytest.approx(0.0)


def test_tether_weight_half_carried_by_aircraft():
    assert tether.tether_weight_at_aircraft(400.0, 0.0046, 9.81) == pytest.approx(0.5 * 400 * 0.0046 * 9.81)
