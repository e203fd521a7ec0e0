"""Verification of a solved cycle (checks.py): each check's arithmetic on hand-made inputs, and
on the solved AP2 cycle with a planted error, which the right check must catch."""

import math

import numpy as np
import pytest

from awesopt import load_preset
from awesopt.config import replace
from awesopt.cycle import verification as checks
from awesopt.cycle.verification import (
    MAX_INTERVAL_DEVIATION,
    MAX_INTERVAL_VELOCITY_DEVIATION,
    Check,
    Checks,
    Collocated,
    Verifier,
    _check,
    constraint_violation,
    project_to_rotation,
    rotation_angle,
)
from awesopt.model.dynamics import TetheredAircraft
from awesopt.model.variables import CONTROLS, STATES

AP2 = replace(load_preset("ap2"), numerics={"intervals": 30, "degree": 4})
slow = pytest.mark.slow


def rotation(axis, angle):
    """The rotation by ``angle`` [rad] about a unit ``axis`` (Rodrigues)."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def test_rotation_angle_of_a_known_rotation():
    R0 = rotation([1.0, 2.0, 3.0], 0.4)
    assert rotation_angle(R0, R0 @ rotation([0.0, 0.0, 1.0], 0.3)) == pytest.approx(0.3, abs=1e-12)
    assert rotation_angle(R0, R0 @ np.diag([1.0, -1.0, -1.0])) == pytest.approx(math.pi)


def test_projection_onto_rotations_recovers_a_rotation_from_a_drifted_matrix():
    R = rotation([0.3, -1.0, 0.5], 1.1)
    drifted = R + 1e-3 * np.arange(9.0).reshape(3, 3)
    P = project_to_rotation(drifted)
    np.testing.assert_allclose(P.T @ P, np.eye(3), atol=1e-12)
    assert np.linalg.det(P) == pytest.approx(1.0)
    assert rotation_angle(P, R) < 1e-2
    np.testing.assert_allclose(project_to_rotation(R), R, atol=1e-12)


def test_constraint_violation_is_the_largest_excess_of_any_bound():
    g, w = np.array([0.0, 2.0, -1.0]), np.array([5.0, 0.5])
    assert constraint_violation(g, np.zeros(3) - 1, np.ones(3), w, np.zeros(2),
                                np.array([5.5, 0.4])) == pytest.approx(1.0)   # g[1] = 2 > 1
    assert constraint_violation(g, g, g, w, w, w) == 0.0


def test_a_check_passes_up_to_its_limit_and_nan_fails():
    assert _check("x", 1.0, 1.0, "-", "too big").passed
    failing = _check("x", 1.5, 1.0, "-", "too big")
    assert not failing.passed and failing.detail == "too big"
    assert not _check("x", math.nan, 1.0, "-", "not measured").passed


def test_checks_name_their_failures_and_round_trip_through_a_dict():
    items = (Check("power", 0.001, 0.005, "-", True), Check("closure", 0.01, 0.001, "-", False,
                                                             "the path does not close"))
    c = Checks(items, 9000.0, 12.0, 64.0)
    assert not c.passed and c.failures == ("the path does not close",)
    assert c.value("power") == 0.001 and c["closure"].limit == 0.001
    assert Checks.from_dict(c.to_dict()) == c
    with pytest.raises(KeyError):
        c["mass"]


def collocated(cycle, solver, states=None, jerk_offset=0.0):
    """The verification input of a solved cycle, optionally with its states or controls altered."""
    d = solver.numerics.degree
    xs = np.array([cycle.states[n] for n in STATES]).T if states is None else states
    u = np.array([cycle.controls[n][1::d] for n in CONTROLS]).T
    u[:, CONTROLS.index("reel_jerk")] += jerk_offset
    return Collocated(cycle.wind_speed_reference, cycle.period, np.vstack([xs[0], xs[d::d]]), u, xs,
                      cycle.average_power)


def states_of(cycle, solver):
    return np.array([cycle.states[n] for n in STATES]).T


def failed(checks):
    return {c.name for c in checks.items if not c.passed}


@slow
def test_the_unaltered_cycle_passes_every_check_with_a_margin(solver, cycle10):
    checks = solver.verifier.verify(collocated(cycle10, solver), 0.0, 5e-3)
    assert failed(checks) == set()
    # measured on this cycle (30 x 4, 10 m/s): power 0.10 %, interval position 0.7 %, velocity 1.3 %
    assert checks.value("power") < 2.5e-3
    assert checks.value("interval_position") < 0.5 * MAX_INTERVAL_DEVIATION
    assert checks.value("interval_velocity") < 0.5 * MAX_INTERVAL_VELOCITY_DEVIATION


@slow
def test_a_path_that_ends_at_the_mirror_image_of_its_start_fails_verification(solver, cycle10):
    xs = states_of(cycle10, solver)
    px, vx = STATES.index("p_x"), STATES.index("v_x")
    xs[0, px], xs[0, vx] = -xs[0, px], -xs[0, vx]          # p_x(0) -> -p_x(0), v_x(0) likewise
    c = solver.verifier.verify(collocated(cycle10, solver, xs), 0.0, 5e-3)
    assert "closure" in failed(c) and any("does not close" in f for f in c.failures)


@slow
def test_a_reel_jerk_error_fails_verification(solver, cycle10):
    # +0.5 m/s^3 on every reel-jerk control: passed the 2 % power and 5 % position checks before
    c = solver.verifier.verify(collocated(cycle10, solver, jerk_offset=0.5), 0.0, 5e-3)
    assert {"power", "interval_velocity"} <= failed(c)
    assert c.value("power") > 0.01


@slow
def test_an_attitude_turned_by_pi_fails_verification(solver, cycle10):
    # R(T) = R(0) diag(1, -1, -1) satisfies eq. 24's three entries of R(0)^T R(T) - I = 0
    xs = states_of(cycle10, solver)
    R = STATES.block("attitude")
    xs[-1, R] = (xs[0, R].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])).reshape(9)
    rel = xs[0, R].reshape(3, 3).T @ xs[-1, R].reshape(3, 3) - np.eye(3)
    assert abs(rel[0, 1]) + abs(rel[0, 2]) + abs(rel[1, 2]) < 1e-8    # to R(0)'s own drift
    c = solver.verifier.verify(collocated(cycle10, solver, xs), 0.0, 5e-3)
    assert failed(c) == {"attitude_closure"}
    assert c.value("attitude_closure") == pytest.approx(np.pi, abs=0.01)


@slow
def test_a_mass_error_fails_verification(solver, cycle10):
    heavier = replace(AP2, aircraft={"mass": AP2.system.aircraft.mass * 1.05}).system
    c = Verifier(TetheredAircraft(heavier, AP2.numerics.orthonormality_gain)).verify(
        collocated(cycle10, solver), 0.0, 5e-3)
    assert {"interval_position", "interval_velocity"} <= failed(c)


@slow
def test_a_re_simulation_that_cannot_finish_fails_the_check(solver, cycle10, monkeypatch):
    monkeypatch.setattr(checks, "RESIMULATION_BUDGET", 2)     # 60 evaluations on 30 intervals
    again = solver.warm(10.0, cycle10)
    assert again.status == "unverified"
    assert again.checks.failures == ("the re-simulation of interval 0 did not finish within 60 "
                                     "evaluations (stiff or diverging dynamics)",)


def test_the_buffered_right_hand_side_is_the_python_call_to_the_last_bit():
    """The re-simulation evaluates the model through a CasADi buffer (issue 22: 6 times
    faster verification, benchmarks/verification.py): the same numbers as the ordinary call,
    and a new array each call (the integrator keeps earlier ones)."""
    verifier = Verifier(TetheredAircraft(AP2.system))
    rng = np.random.default_rng(3)
    evaluate = verifier._evaluator(9.5)
    for _ in range(5):
        y = np.concatenate([rng.normal(size=len(STATES)) * 10 + 100, [0.0]])
        u = rng.normal(size=len(CONTROLS))
        out = evaluate(y, u)
        expected = np.asarray(verifier.power_ode(y[:-1], u, 9.5)).ravel()
        assert out.shape == (len(STATES) + 1,)
        np.testing.assert_array_equal(out, expected)
    assert not np.shares_memory(evaluate(y, u), evaluate(y, u))
