import numpy as np
import pytest
from scipy.integrate import solve_ivp

from awesopt import load_preset
from awesopt.config import replace
from awesopt.model.dynamics import TetheredAircraft, rotation_matrix, state_vector

AP2 = load_preset("ap2")


@pytest.fixture(scope="module")
def model():
    return TetheredAircraft(AP2.system)


@pytest.fixture(scope="module")
def pendulum():
    """The AP2 with every aerodynamic coefficient and the tether drag set to zero."""
    zero = {k: 0.0 for k in ("CY_beta", "Cl_beta", "Cl_aileron", "Cl_rudder", "Cl_p", "Cl_r",
                             "Cm_0", "Cm_alpha", "Cm_elevator", "Cm_q", "Cn_beta", "Cn_aileron",
                             "Cn_rudder", "Cn_p", "Cn_r")}
    cfg = replace(AP2, aerodynamics={**zero, "lift_coefficients": [0.0] * 4,
                                     "drag_coefficients": [0.0] * 5},
                  tether={"drag_coefficient": 0.0})
    return TetheredAircraft(cfg.system)


def pitched(theta):
    """R for a nose-up pitch theta, heading north, wings level (columns: body axes in NED)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def test_dimensions():
    from awesopt.model.variables import dimensions

    assert dimensions() == {"states": 24, "algebraic": 1, "controls": 4, "parameters": 1,
                                "outputs": 13}


def test_rotation_matrix_storage_is_row_by_row(model):
    R = np.arange(9.0).reshape(3, 3)
    x = state_vector([100.0, 0, -100.0], [0, 0, 0], R)
    np.testing.assert_array_equal(np.asarray(rotation_matrix(x)), R)


def test_body_frame_is_R_transpose_times_earth(model):
    # nose pitched up 5 deg, flying level north in still air: alpha = +5 deg
    x = state_vector([-300.0, 0.0, -200.0], [30.0, 0.0, 0.0], pitched(np.radians(5.0)))
    out = model.evaluate(x, np.zeros(4), 0.0)
    assert out["alpha"] == pytest.approx(np.radians(5.0))
    assert out["beta"] == pytest.approx(0.0, abs=1e-12)
    assert out["airspeed"] == pytest.approx(30.0)
    assert out["altitude"] == pytest.approx(200.0)


def test_wind_blows_towards_north(model):
    # hovering at 200 m in a wind blowing towards north: an aircraft facing south meets it
    # head-on (alpha = 0) at airspeed w(200 m)
    R_south = np.diag([-1.0, -1.0, 1.0])
    x = state_vector([300.0, 0.0, -200.0], [0.0, 0.0, 0.0], R_south)
    out = model.evaluate(x, np.zeros(4), 10.0)
    assert out["wind_speed"] == pytest.approx(16.5051, abs=1e-4)
    assert out["airspeed"] == pytest.approx(16.5051, abs=1e-4)
    assert out["alpha"] == pytest.approx(0.0, abs=1e-12)


def test_lift_accelerates_upwards_in_wings_level_flight_into_the_wind(model):
    R_south = np.diag([-1.0, -1.0, 1.0])
    x = state_vector([300.0, 0.0, -200.0], [-15.0, 0.0, 0.0], R_south)
    xdot = model.evaluate(x, np.zeros(4), 10.0, z=0.0)["xdot"]
    # lift at C_L0 = 0.5156, airspeed 31.5 m/s: 0.5 * 1.225 * 31.5^2 * 3 * 0.5156 / 36.8 = 25.5 m/s^2
    # against 9.81 of gravity: net upward acceleration (negative z in NED)
    assert xdot[5] == pytest.approx(9.81 - 0.5 * 1.225 * 31.5051**2 * 3.0 * 0.5156 / 36.8, rel=1e-3)
    assert xdot[5] < 0


def test_tether_pulls_towards_the_ground_station_for_positive_lambda(pendulum):
    x = state_vector([300.0, 0.0, -200.0], [0.0, 0.0, 0.0], np.eye(3))
    a0 = pendulum.evaluate(x, np.zeros(4), 0.0, z=0.0)["xdot"][3:6]
    a1 = pendulum.evaluate(x, np.zeros(4), 0.0, z=1.0)["xdot"][3:6]
    np.testing.assert_allclose(a1 - a0, -np.array([300.0, 0.0, -200.0]) / 36.8)
    assert pendulum.evaluate(x, np.zeros(4), 0.0, z=2.0)["tension"] == pytest.approx(2.0 * np.sqrt(130000.0))


def test_positive_yaw_rate_turns_the_nose_right(model):
    x = state_vector([300.0, 0.0, -200.0], [0, 0, 0], np.eye(3), body_rates=(0.0, 0.0, 0.3))
    rdot = model.evaluate(x, np.zeros(4), 0.0, z=0.0)["xdot"][6:15].reshape(3, 3)
    np.testing.assert_allclose(rdot[:, 0], [0.0, 0.3, 0.0])  # e_x turns towards east


def test_mechanical_and_electrical_power_signs(model):
    x = state_vector([300.0, 0.0, -200.0], [0.0, 20.0, 0.0], np.eye(3), reel_speed=5.0)
    out = model.evaluate(x, np.zeros(4), 10.0, z=5.0)
    assert out["power_mechanical"] == pytest.approx(out["tension"] * 5.0)
    assert out["power_electrical"] == pytest.approx(0.94 * out["power_mechanical"], abs=1.0)


def random_state(rng):
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))
    direction = np.array([rng.uniform(100, 400), rng.uniform(-200, 200), -rng.uniform(100, 300)])
    p = direction
    v = rng.normal(size=3) * 20 + np.array([0, 25, 0])
    return state_vector(p, v, q, rng.normal(size=3) * 0.3, np.linalg.norm(p), rng.normal() * 5,
                        rng.normal(), rng.normal(size=3) * 0.1)


@pytest.mark.parametrize("seed", range(5))
def test_dae_and_ode_forms_agree_at_random_states(model, seed):
    rng = np.random.default_rng(seed)
    x, u, w = random_state(rng), rng.normal(size=4), rng.uniform(3, 20)
    lam = float(model.algebraic_solution(x, u, w))
    xdot_dae, g = model.dae(x, lam, u, w)
    assert abs(float(g)) < 1e-9 * max(1.0, abs(lam))
    np.testing.assert_allclose(np.asarray(xdot_dae).ravel(), np.asarray(model.ode(x, u, w)).ravel(),
                               rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("seed", range(3))
def test_algebraic_equation_is_the_second_derivative_of_the_tether_constraint(model, seed):
    rng = np.random.default_rng(10 + seed)
    x, u, w = random_state(rng), rng.normal(size=4), 8.0
    f = lambda xx: np.asarray(model.ode(xx, u, w)).ravel()
    c = lambda xx: 0.5 * (xx[0:3] @ xx[0:3] - xx[18] ** 2)
    cdot = lambda xx: xx[3:6] @ xx[0:3] - xx[18] * xx[19]
    # along the ODE, d/dt cdot = 0 (eq. 4b), checked by a central difference in time
    h = 1e-5
    assert (cdot(x + h * f(x)) - cdot(x - h * f(x))) / (2 * h) == pytest.approx(0.0, abs=1e-4)
    # and d/dt c equals cdot (eq. 4a)
    assert (c(x + h * f(x)) - c(x - h * f(x))) / (2 * h) == pytest.approx(cdot(x), rel=1e-6, abs=1e-6)


def test_pendulum_conserves_energy_and_the_constraints_for_ten_seconds(pendulum):
    m, g = 36.8, 9.81
    J = np.array(AP2.system.aircraft.inertia)
    x0 = state_vector([300.0, 0.0, -200.0], [0.0, 25.0, 0.0], np.eye(3), body_rates=(0.2, -0.1, 0.3))
    u = np.zeros(4)

    def energy(x):
        return 0.5 * m * x[3:6] @ x[3:6] - m * g * x[2] + 0.5 * x[15:18] @ J @ x[15:18]

    sol = solve_ivp(lambda t, x: np.asarray(pendulum.ode(x, u, 0.0)).ravel(), (0.0, 10.0), x0,
                    method="DOP853", rtol=1e-11, atol=1e-11, dense_output=False,
                    t_eval=np.linspace(0, 10, 101))
    assert sol.success
    e0 = energy(x0)
    drift_e = max(abs(energy(x) - e0) / abs(e0) for x in sol.y.T)
    drift_c = max(abs(np.linalg.norm(x[0:3]) - x[18]) for x in sol.y.T)
    drift_r = max(np.abs(x[6:15].reshape(3, 3).T @ x[6:15].reshape(3, 3) - np.eye(3)).max()
                  for x in sol.y.T)
    assert drift_e < 1e-8
    assert drift_c < 1e-6
    assert drift_r < 1e-6
    # the pendulum really swung: it moved far from its start
    assert np.linalg.norm(sol.y[0:3, -1] - x0[0:3]) > 50.0


def test_describe_lists_every_variable_with_its_unit(model):
    text = model.describe()
    for name in ("p_x", "R_33", "lambda", "reel_jerk", "power_electrical"):
        assert name in text
    assert "[N/m]" in text


def test_attitude_stabilisation_vanishes_on_so3_and_damps_drift():
    plain = TetheredAircraft(AP2.system)
    stabilised = TetheredAircraft(AP2.system, orthonormality_gain=2.0)
    rng = np.random.default_rng(4)
    x = random_state(rng)
    u = np.zeros(4)
    # on SO(3) the term is zero: both models agree exactly
    np.testing.assert_allclose(np.asarray(stabilised.ode(x, u, 8.0)), np.asarray(plain.ode(x, u, 8.0)),
                               rtol=1e-12, atol=1e-12)
    # a drifted attitude, R (1 + e): d/dt (R^T R - I) = -kappa (R^T R - I) to first order
    e = 1e-3
    drifted = x.copy()
    drifted[6:15] *= 1.0 + e
    R = drifted[6:15].reshape(3, 3)
    rdot_s = np.asarray(stabilised.ode(drifted, u, 8.0)).ravel()[6:15].reshape(3, 3)
    rdot_p = np.asarray(plain.ode(drifted, u, 8.0)).ravel()[6:15].reshape(3, 3)
    extra = rdot_s - rdot_p
    d_error = extra.T @ R + R.T @ extra
    error = R.T @ R - np.eye(3)
    np.testing.assert_allclose(d_error, -2.0 * error, rtol=1e-2, atol=1e-9)
    with pytest.raises(ValueError, match="orthonormality_gain"):
        TetheredAircraft(AP2.system, orthonormality_gain=-1.0)


def test_optional_tether_weight_pulls_down_by_half_the_tether_weight():
    with_weight = TetheredAircraft(replace(AP2, tether={"include_weight": True}).system)
    plain = TetheredAircraft(AP2.system)
    x = state_vector([300.0, 0.0, -200.0], [0.0, 25.0, 0.0], np.eye(3))
    a1 = with_weight.evaluate(x, np.zeros(4), 8.0, z=1.0)["xdot"][3:6]
    a0 = plain.evaluate(x, np.zeros(4), 8.0, z=1.0)["xdot"][3:6]
    # 0.5 * 0.0046 kg/m * 360.6 m * 9.81 m/s^2 / 36.8 kg, downwards (+z in NED)
    np.testing.assert_allclose(a1 - a0, [0.0, 0.0, 0.5 * 0.0046 * np.sqrt(130000.0) * 9.81 / 36.8],
                               atol=1e-12)


def mirrored(x=None, u=None):
    """The mirror image in the vertical plane of the wind (y -> -y) of a state or a control.

    Positions and velocities: M a with M = diag(1, -1, 1); attitude M R M (the body y axis is
    mirrored too); body rates, a pseudo-vector: -M omega = (-p, q, -r); aileron and rudder
    deflections and rates change sign, elevator and reel do not."""
    M = np.diag([1.0, -1.0, 1.0])
    if x is not None:
        x = np.array(x, dtype=float)
        x[0:3], x[3:6] = M @ x[0:3], M @ x[3:6]
        x[6:15] = (M @ x[6:15].reshape(3, 3) @ M).reshape(9)
        x[15:18] = -M @ x[15:18]
        x[21], x[23] = -x[21], -x[23]
        return x
    u = np.array(u, dtype=float)
    u[0], u[2] = -u[0], -u[2]
    return u


def test_the_model_is_symmetric_under_the_mirror_of_the_wind_plane(model):
    # the AP2 is laterally symmetric and the wind blows along x: the mirror image of any motion is
    # a motion. A sign error in any lateral term (C_Y, C_l, C_n, a body rate, the attitude) breaks
    # this at a generic state, where every lateral term is non-zero.
    rng = np.random.default_rng(3)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    R = q * np.sign(np.linalg.det(q))
    p = np.array([300.0, 120.0, -150.0])
    x = state_vector(p, [-4.0, 25.0, -6.0], R, body_rates=(0.3, -0.2, 0.4), reel_speed=2.0,
                     reel_acceleration=0.1, deflections=(0.05, -0.03, 0.04))
    u = np.array([0.2, -0.1, 0.3, 0.5])
    out = model.evaluate(x, u, 10.0)
    image = model.evaluate(mirrored(x), mirrored(u=u), 10.0)
    assert abs(out["beta"]) > 0.05 and abs(out["tension"]) > 100.0       # a generic point
    assert image["lambda"] == pytest.approx(out["lambda"], rel=1e-12)
    np.testing.assert_allclose(image["xdot"], mirrored(out["xdot"]), rtol=1e-10, atol=1e-9)
    assert image["beta"] == pytest.approx(-out["beta"], rel=1e-12)
    for name in ("tension", "airspeed", "alpha", "power_electrical"):
        assert image[name] == pytest.approx(out[name], rel=1e-12)
