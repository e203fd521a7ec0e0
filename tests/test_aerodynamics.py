import casadi as ca
import numpy as np
import pytest

from awesopt import load_preset
from awesopt.model import aerodynamics as aero
from awesopt.model.dynamics import numpy_on_casadi

AP2 = load_preset("ap2").system
MALZ = load_preset("ap2-malz2019").system

# AP2.md: fit of the "curve fit" lines of PC2017 Fig. 3
CL = (0.5156, 5.0555, 1.4078, -24.937)
CD = (0.0414, 0.0978, 0.1004, 2.9071, -0.2585)


def test_angles_hand_values():
    va, alpha, beta = aero.aerodynamic_angles(30.0, 3.0, 4.0)
    assert va == pytest.approx(np.sqrt(925.0))
    assert alpha == pytest.approx(np.arctan(4.0 / 30.0))
    assert beta == pytest.approx(np.arcsin(3.0 / np.sqrt(925.0)))


def test_normalised_rates_eq13():
    ph, qh, rh = aero.normalised_rates(AP2.aircraft, 25.0, 0.2, 0.4, -0.1)
    assert (ph, qh, rh) == pytest.approx((5.5 * 0.2 / 50, 0.55 * 0.4 / 50, -5.5 * 0.1 / 50))


def test_preset_polynomials_are_those_of_ap2_md():
    assert AP2.aerodynamics.lift_coefficients == CL
    assert aero.lift_coefficient(AP2.aerodynamics, np.radians(16.0)) == pytest.approx(1.50, abs=0.01)


@pytest.mark.parametrize("system", [AP2, MALZ], ids=["polynomial", "body_table"])
def test_lift_points_up_and_drag_back_in_wings_level_flight(system):
    # body axes = earth axes (flying north, wings level), air from ahead at alpha = 4 deg
    alpha = np.radians(4.0)
    v_b = (30.0 * np.cos(alpha), 0.0, 30.0 * np.sin(alpha))
    force, moment = aero.forces_and_moments(system.aerodynamics, system.aircraft, 1.225, v_b,
                                            (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    q_s = 0.5 * 1.225 * 900 * 3.0
    lift_dir = np.array([np.sin(alpha), 0.0, -np.cos(alpha)])   # e_y x v_hat
    drag_dir = -np.array([np.cos(alpha), 0.0, np.sin(alpha)])
    lift = np.dot(force, lift_dir) / q_s
    drag = np.dot(force, drag_dir) / q_s
    assert force[2] < 0  # up in NED
    assert 0.7 < lift < 1.0 and 0.0 < drag < 0.1
    assert force[1] == pytest.approx(0.0, abs=1e-9)
    if system is AP2:  # the paper's model: exactly the polynomials
        assert lift == pytest.approx(aero.polynomial(CL, alpha), rel=1e-12)
        assert drag == pytest.approx(aero.polynomial(CD, alpha), rel=1e-12)


def test_tether_drag_adds_along_the_air_velocity():
    v_b = (30.0, 0.0, 0.0)
    f0, _ = aero.forces_and_moments(AP2.aerodynamics, AP2.aircraft, 1.225, v_b, (0, 0, 0), (0, 0, 0))
    f1, _ = aero.forces_and_moments(AP2.aerodynamics, AP2.aircraft, 1.225, v_b, (0, 0, 0), (0, 0, 0), 0.1)
    assert f1[0] - f0[0] == pytest.approx(-0.1 * 0.5 * 1.225 * 900 * 3.0)
    assert f1[2] == pytest.approx(f0[2])


@pytest.mark.parametrize("system", [AP2, MALZ], ids=["polynomial", "body_table"])
def test_pitch_moment_restores_alpha_above_trim(system):
    def cm(alpha):
        v_b = (30.0 * np.cos(alpha), 0.0, 30.0 * np.sin(alpha))
        return aero.coefficients(system.aerodynamics, system.aircraft, v_b, (0, 0, 0), (0, 0, 0))[1][1]
    # trim without elevator: C_m0 + C_malpha alpha = 0 -> alpha = -0.0307 / 0.6027 = -2.92 deg
    trim = -0.0307 / 0.6027
    assert cm(trim) == pytest.approx(0.0, abs=1e-3)
    assert cm(trim + 0.05) < 0 < cm(trim - 0.05)


@pytest.mark.parametrize("system", [AP2, MALZ], ids=["polynomial", "body_table"])
def test_control_and_stability_signs(system):
    base = (30.0, 0.0, 1.5)

    def cmom(v_b=base, rates=(0, 0, 0), defl=(0, 0, 0)):
        return np.array(aero.coefficients(system.aerodynamics, system.aircraft, v_b, rates, defl)[1])
    # positive aileron (right trailing edge up) rolls left; positive elevator (TE down) pitches down
    assert cmom(defl=(0.1, 0, 0))[0] < cmom()[0]
    assert cmom(defl=(0, 0.1, 0))[1] < cmom()[1]
    # side slip from the right (v > 0) yaws the nose into the wind (weathercock, C_nbeta > 0)
    assert cmom(v_b=(30.0, 2.0, 1.5))[2] > cmom()[2]
    # roll and pitch damping
    assert cmom(rates=(0.5, 0, 0))[0] < 0
    assert cmom(rates=(0, 0.5, 0))[1] < cmom()[1]


def test_side_force_opposes_side_slip():
    f, _ = aero.forces_and_moments(AP2.aerodynamics, AP2.aircraft, 1.225, (30.0, 3.0, 0.0),
                                   (0, 0, 0), (0, 0, 0))
    assert f[1] < 0


def test_wind_axis_coefficients_recover_lift_and_drag():
    alpha = 0.1
    v_b = (np.cos(alpha), 0.0, np.sin(alpha))
    cl, cd = 1.1, 0.08
    cx = cl * np.sin(alpha) - cd * np.cos(alpha)
    cz = -cl * np.cos(alpha) - cd * np.sin(alpha)
    assert aero.wind_axis_coefficients((cx, 0.0, cz), v_b) == pytest.approx((cl, cd))


def test_fit_returns_the_polynomials_it_was_sampled_from():
    alpha = np.radians(np.linspace(-8, 22, 31))
    fit = aero.fit_polynomials(alpha, aero.polynomial(CL, alpha), aero.polynomial(CD, alpha))
    np.testing.assert_allclose(fit.lift_coefficients, CL, rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(fit.drag_coefficients, CD, rtol=1e-8, atol=1e-8)
    assert fit.alpha_min == pytest.approx(np.radians(-8)) and fit.alpha_max == pytest.approx(np.radians(22))
    assert fit.lift_residual < 1e-10 and fit.drag_residual < 1e-10


def test_fit_of_a_noisy_table_reports_its_residual():
    rng = np.random.default_rng(1)
    alpha = np.radians(np.linspace(-8, 22, 61))
    noise = rng.normal(0.0, 0.001, alpha.size)
    fit = aero.fit_polynomials(alpha, aero.polynomial(CL, alpha) + noise, aero.polynomial(CD, alpha))
    np.testing.assert_allclose(fit.lift_coefficients[:2], CL[:2], atol=0.01)
    assert 0.001 < fit.lift_residual < 0.005


def test_fit_rejects_too_small_a_table():
    with pytest.raises(ValueError, match="at least 5 distinct"):
        aero.fit_polynomials([0.0, 0.1, 0.2], [0.5, 1.0, 1.4], [0.04, 0.05, 0.07])


def test_forces_work_on_casadi_symbols():
    v = ca.SX.sym("v", 3)
    with numpy_on_casadi():                  # how the model build calls them
        force, moment = aero.forces_and_moments(MALZ.aerodynamics, MALZ.aircraft, 1.225,
                                                ca.vertsplit(v), (0, 0, 0), (0, 0, 0))
    f = ca.Function("f", [v], [ca.vertcat(*force, *moment)])
    expected = aero.forces_and_moments(MALZ.aerodynamics, MALZ.aircraft, 1.225, (30.0, 1.0, 2.0),
                                       (0, 0, 0), (0, 0, 0))
    np.testing.assert_allclose(np.asarray(f([30.0, 1.0, 2.0])).ravel(),
                               np.concatenate(expected), rtol=1e-12)


def test_loyd_limit_hand_value():
    # 2/27 * 1.225 * 3 * 10^3 * 100 = 27222 W
    assert aero.loyd_power_limit(1.225, 3.0, 10.0, 100.0) == pytest.approx(27222.2, rel=1e-4)


def test_glide_figure_of_merit_of_the_paper_polynomials():
    # brute force over the Fig. 3 range directly from the polynomials of AP2.md
    alpha = np.linspace(np.radians(-8), np.radians(22), 30001)
    cl, cd = aero.polynomial(CL, alpha), aero.polynomial(CD, alpha)
    expected = np.max(np.where(cl > 0, cl**3 / cd**2, 0))
    got = aero.glide_figure_of_merit(AP2.aerodynamics, np.radians(-8), np.radians(22))
    assert got == pytest.approx(expected, rel=1e-4)
    # maximum at alpha = 8.5 deg: C_L = 1.218, C_D = 0.0677 -> 1.218^3 / 0.0677^2 = 394
    assert got == pytest.approx(394.0, abs=0.5)
