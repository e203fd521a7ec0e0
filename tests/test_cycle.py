"""The power-optimal cycle of the AP2 (issue: periodic OCP of eqs. 23-24)."""

import json

import numpy as np
import pytest

from awesopt import aerodynamics, atmosphere, load_preset
from awesopt.cli import main
from awesopt.config import replace
from awesopt.cycle import CycleSolver
from awesopt.io import load_cycle, save_cycle

pytestmark = pytest.mark.slow

AP2 = replace(load_preset("ap2"), numerics={"intervals": 30, "degree": 4})


@pytest.fixture(scope="module")
def solver():
    return CycleSolver(AP2)


@pytest.fixture(scope="module")
def cycle10(solver):
    return solver.solve(10.0)


def test_converges_from_the_generated_guess_and_is_verified(cycle10):
    assert cycle10.status == "verified", cycle10.checks.failures if cycle10.checks else cycle10.message
    assert [s.name for s in cycle10.steps] == ["track", "power"]
    assert cycle10.checks.power_relative_deviation < 0.02
    assert cycle10.checks.max_constraint_violation < 1e-5
    # regression guard on solver effort (measured: 135 iterations)
    assert cycle10.iterations < 250


def within(values, lower, upper):
    """All values in [lower, upper], to IPOPT's bound relaxation (1e-6 of the bounds' size)."""
    tol = 1e-6 * max(1.0, abs(lower), abs(upper))
    return bool(np.all(values >= lower - tol) and np.all(values <= upper + tol))


def test_every_bound_holds_at_the_collocation_points(cycle10):
    env = AP2.system.envelope
    out, st = cycle10.outputs, cycle10.states
    assert within(out["airspeed"], env.airspeed_min, env.airspeed_max)
    assert within(out["alpha"], env.alpha_min, env.alpha_max)
    assert within(out["beta"], env.beta_min, env.beta_max)
    assert within(out["tension"], env.tension_min, env.tension_max)
    assert within(out["altitude"], env.altitude_min, env.altitude_max)
    assert within(out["speed"], 0.0, env.speed_max)
    assert within(st["reel_speed"], env.reel_speed_min, env.reel_speed_max)
    assert within(st["reel_acceleration"], env.reel_acceleration_min, env.reel_acceleration_max)
    assert within(st["tether_length"], env.tether_length_min, env.tether_length_max)
    for name in ("omega_x", "omega_y", "omega_z"):
        assert within(st[name], env.body_rate_min, env.body_rate_max)
    for name in ("aileron", "elevator", "rudder"):
        assert within(st[name], getattr(env, f"{name}_min"), getattr(env, f"{name}_max"))
    for name in ("aileron_rate", "elevator_rate", "rudder_rate"):
        assert within(cycle10.controls[name], env.deflection_rate_min, env.deflection_rate_max)
    assert within(np.array([cycle10.period]), env.period_min, env.period_max)


def test_periodicity_eq24(cycle10):
    st = cycle10.states
    for name in ("p_y", "p_z", "v_y", "v_z", "omega_x", "omega_y", "omega_z", "tether_length",
                 "reel_speed", "reel_acceleration", "aileron", "elevator", "rudder"):
        assert st[name][-1] == pytest.approx(st[name][0], abs=1e-6 * max(1.0, abs(st[name][0])))
    R0 = np.array([st[f"R_{i}{j}"][0] for i in (1, 2, 3) for j in (1, 2, 3)]).reshape(3, 3)
    RT = np.array([st[f"R_{i}{j}"][-1] for i in (1, 2, 3) for j in (1, 2, 3)]).reshape(3, 3)
    rel = R0.T @ RT - np.eye(3)
    # eq. 24 constrains exactly the three upper off-diagonal entries
    np.testing.assert_allclose([rel[0, 1], rel[0, 2], rel[1, 2]], 0.0, atol=1e-7)
    # the rest follows up to the attitude drift at T (measured 3e-4)
    assert np.abs(rel).max() < 2e-3
    # p_x and v_x are free in eq. 24 but follow from |p| = l and p.v = l dl/dt, with the sign
    # fixed by p_x(0) >= 0: the path closes
    length = st["tether_length"].max()
    assert st["p_x"][-1] == pytest.approx(st["p_x"][0], abs=1e-3 * length)
    assert st["v_x"][-1] == pytest.approx(st["v_x"][0], abs=0.05)
    assert cycle10.checks.closure < 1e-3 * length


def test_a_path_that_ends_at_the_mirror_image_of_its_start_fails_verification(solver, cycle10):
    from awesopt import checks

    model, n = solver.model, solver.numerics
    names = [v.name for v in model.states]
    xs = np.array([cycle10.states[k] for k in names]).T
    xs[0, 0], xs[0, 3] = -xs[0, 0], -xs[0, 3]          # p_x(0) -> -p_x(0), v_x(0) likewise
    mesh = np.vstack([xs[0], xs[n.degree::n.degree]])
    u = np.array([cycle10.controls[v.name][1::n.degree] for v in model.controls]).T
    c = checks.verify(model, 10.0, cycle10.period, mesh, u, xs, cycle10.average_power, 0.0, 0.02)
    assert not c.passed and any("does not close" in f for f in c.failures)


def test_power_is_positive_and_below_loyds_limit(cycle10):
    s = AP2.system
    # Loyd: 2/27 rho S w^3 max(C_L^3 / C_D^2), wind at the highest point of the cycle
    # (C_L^3 / C_D^2 = 394 at alpha = 8.5 deg; w(h_max) = 16 m/s gives about 1.5e5 W)
    wind = atmosphere.wind_speed(s.site, cycle10.summary["altitude_max"], 10.0)
    limit = aerodynamics.loyd_power_limit(1.225, 3.0, wind, aerodynamics.glide_figure_of_merit(
        s.aerodynamics, s.envelope.alpha_min, s.envelope.alpha_max))
    assert 0 < cycle10.average_power < limit
    # two production and two retraction phases, like Fig. 6 of the paper
    reel = np.sign(cycle10.states["reel_speed"])
    assert np.count_nonzero(np.diff(reel) > 0) + (reel[0] > reel[-1]) == 2
    # electrical below mechanical power (losses), both positive on average
    assert 0 < cycle10.summary["average_power_electrical"] < cycle10.summary["average_power_mechanical"]


def test_warm_start_at_a_neighbouring_wind_speed_takes_fewer_iterations(solver, cycle10):
    warm = solver.solve(10.5, warm_start=cycle10)
    assert warm.verified
    assert [s.name for s in warm.steps] == ["power"]
    assert warm.iterations < 0.6 * cycle10.iterations


def test_saved_result_loads_back(cycle10, tmp_path):
    save_cycle(cycle10, tmp_path)
    back = load_cycle(tmp_path)
    assert back.status == cycle10.status and back.summary == pytest.approx(cycle10.summary)
    np.testing.assert_allclose(back.states["p_x"], cycle10.states["p_x"])
    assert back.checks == cycle10.checks
    doc = json.loads((tmp_path / "cycle.json").read_text())
    assert doc["average_power_electrical_W"] == pytest.approx(cycle10.average_power)
    assert doc["period_s"] == pytest.approx(cycle10.period)


def test_loaded_result_warm_starts(solver, cycle10, tmp_path):
    save_cycle(cycle10, tmp_path)
    again = solver.solve(10.0, warm_start=load_cycle(tmp_path))
    # primal warm start only (no multipliers on disk): measured 25 iterations against 135 cold
    assert again.verified and again.iterations < 0.4 * cycle10.iterations
    assert again.average_power == pytest.approx(cycle10.average_power, rel=1e-4)


def test_cli_end_to_end(tmp_path, capsys):
    code = main(["cycle", "--preset", "ap2", "--wind", "10", "--out", str(tmp_path),
                 "--intervals", "30", "--degree", "4"])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "average electrical power" in out and "verified" in out
    for name in ("cycle.json", "trajectory.csv", "path.png", "timeseries.png"):
        assert (tmp_path / name).stat().st_size > 0
    header = (tmp_path / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert {"time_s", "tension_N", "reel_speed_m_s", "power_electrical_W", "alpha_rad"} <= set(header)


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


def test_a_re_simulation_that_cannot_finish_fails_the_check(solver, cycle10, monkeypatch):
    from awesopt import checks

    monkeypatch.setattr(checks, "RESIMULATION_BUDGET", 2)     # 60 evaluations on 30 intervals
    again = solver.solve(10.0, warm_start=cycle10)
    assert again.status == "unverified"
    assert "did not finish within 60 evaluations" in again.checks.failures[0]
