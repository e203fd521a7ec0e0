"""The power-optimal cycle of the AP2 (issue: periodic OCP of eqs. 23-24)."""

import dataclasses
import json

import numpy as np
import pytest

from awesopt import load_preset
from awesopt.cli import main
from awesopt.config import replace
from awesopt.cycle.families import features
from awesopt.cycle.result import resample
from awesopt.cycle.solver import CycleSolver
from awesopt.cycle.summary import Grid
from awesopt.model import aerodynamics, atmosphere
from awesopt.ocp.collocation import RadauCollocation

pytestmark = pytest.mark.slow

AP2 = replace(load_preset("ap2"), numerics={"intervals": 30, "degree": 4})


def test_converges_from_the_generated_guess_and_is_verified(cycle10):
    assert cycle10.status == "verified", cycle10.checks.failures if cycle10.checks else cycle10.message
    assert [s.name for s in cycle10.steps] == ["track", "power"]
    assert cycle10.checks.value("power") < 5e-3
    assert cycle10.checks.value("constraint_violation") < 1e-5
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
    assert cycle10.checks.value("closure") < 1e-3


def test_power_is_positive_and_below_loyds_limit(cycle10):
    s = AP2.system
    # Loyd: 2/27 rho S w^3 max(C_L^3 / C_D^2), wind at the highest point of the cycle
    # (C_L^3 / C_D^2 = 394 at alpha = 8.5 deg; w(h_max) = 16 m/s gives about 1.5e5 W)
    wind = atmosphere.wind_speed(s.site, cycle10.summary.altitude_max, 10.0)
    limit = aerodynamics.loyd_power_limit(1.225, 3.0, wind, aerodynamics.glide_figure_of_merit(
        s.aerodynamics, s.envelope.alpha_min, s.envelope.alpha_max))
    assert 0 < cycle10.average_power < limit
    # two production and two retraction phases, like Fig. 6 of the paper
    reel = np.sign(cycle10.states["reel_speed"])
    assert np.count_nonzero(np.diff(reel) > 0) + (reel[0] > reel[-1]) == 2
    # electrical below mechanical power (losses), both positive on average
    assert 0 < cycle10.summary.average_power_electrical < cycle10.summary.average_power_mechanical


def test_warm_start_at_a_neighbouring_wind_speed_takes_fewer_iterations(solver, cycle10):
    warm = solver.warm(10.5, cycle10)
    assert warm.verified
    assert [s.name for s in warm.steps] == ["power"]
    assert warm.iterations < 0.6 * cycle10.iterations


def test_a_primal_dual_warm_start_from_the_optimum_needs_no_iterations(solver, cycle10):
    # the same point with its multipliers and IPOPT's warm-start options: already optimal
    # (measured 0 iterations, against 51 from the primal point alone on this grid)
    again = solver.warm(10.0, cycle10, fallback=False, multipliers=True)
    assert again.verified and again.iterations <= 2
    assert again.average_power == pytest.approx(cycle10.average_power, rel=1e-6)
    primal = solver.warm(10.0, cycle10, fallback=False)
    assert primal.iterations > 10 * max(again.iterations, 1)


def test_the_reel_start_phase_condition_puts_t0_where_reel_out_begins():
    fixed = CycleSolver(replace(AP2, numerics={"phase_condition": "reel_start"})).cold(10.0)
    assert fixed.verified
    assert fixed.states["reel_speed"][0] == pytest.approx(0.0, abs=1e-9)
    assert fixed.states["reel_acceleration"][0] >= -1e-9


def test_cli_end_to_end(tmp_path, capsys):
    code = main(["cycle", "--preset", "ap2", "--wind", "10", "--out", str(tmp_path),
                 "--intervals", "30", "--degree", "4", "--guess", "stroke"])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "average electrical power" in out and "verified" in out
    assert "start, family                     stroke: 10.15 kW, 1 loop" in out
    for name in ("cycle.json", "trajectory.csv", "path.png", "timeseries.png"):
        assert (tmp_path / name).stat().st_size > 0
    header = (tmp_path / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert {"time_s", "tension_N", "reel_speed_m_s", "power_electrical_W", "alpha_rad"} <= set(header)


def test_resampling_onto_its_own_grid_changes_nothing_and_onto_another_interpolates(cycle10):
    states, controls, _ = resample(cycle10, 30, 4)
    assert states is cycle10.states and controls is cycle10.controls
    # a state linear in t / T is reproduced exactly on the new points (45 intervals)
    tau = cycle10.time / cycle10.period
    linear = dataclasses.replace(cycle10, states={**cycle10.states, "p_x": 3.0 * tau + 1.0})
    fine_states, fine_controls, fine_lam = resample(linear, 45, 4)
    fine_tau = np.concatenate([[0.0], RadauCollocation(4, 45).collocation_times.reshape(-1)])
    np.testing.assert_allclose(fine_states["p_x"], 3.0 * fine_tau + 1.0, rtol=1e-12)
    assert fine_lam.size == fine_states["v_x"].size == 45 * 4 + 1
    for name, values in linear.states.items():
        assert fine_states[name][0] == values[0]          # t = 0 exactly: eq. 23k holds there
    # controls: constant on each new interval, the old interval's value at its midpoint
    for name, values in cycle10.controls.items():
        old, new = values[1::4], fine_controls[name][1::4]
        np.testing.assert_array_equal(new, old[((np.arange(45) + 0.5) / 45 * 30).astype(int)])
        assert np.all(fine_controls[name][1:].reshape(45, 4) == new[:, None])


def test_a_finer_grid_warm_starts_from_a_coarser_optimum(solver, cycle10):
    # the refinement of the sweep: 45 intervals from the 30-interval optimum, the same family
    fine = solver.refined(45)
    assert fine is solver.refined(45) and solver.refined(30) is solver
    result = fine.warm(10.0, cycle10, fallback=False)
    assert result.verified and result.grid == Grid(45, 4)
    assert [s.name for s in result.steps] == ["power"]
    assert result.iterations < cycle10.iterations
    assert features(result).same_family(features(cycle10))
    # the finer grid's optimum has a little more power: measured 9.015 against 8.833 kW (+2.1 %)
    assert 1.0 < result.average_power / cycle10.average_power < 1.03


def test_the_search_keeps_the_best_verified_start_and_names_the_others():
    from awesopt.cycle.multistart import best_start
    from awesopt.ocp.guess import GUESSES

    from stubs import FamilySolver

    class ByGuess(FamilySolver):
        """The stand-in, each guess landing in a family of its own name."""

        def cold(self, wind, guess=None):
            self.current = next(n for n, g in GUESSES.items() if g == (guess or GUESSES["lemniscate"]))
            return super().cold(wind, guess)

    power = {"lemniscate": 1.0, "circle": 1.05, "wide": 1.3, "stroke": 1.2, "side": 1.2004}
    stub = ByGuess(factor=lambda f, w: power[f], cold=lambda g, w: stub.current,
                   fails=lambda w: stub.current == "wide")
    best = best_start(stub, 10.0, ["lemniscate", "circle", "wide", "stroke"])
    assert best.guess == "stroke" and best.average_power == pytest.approx(12000.0)
    assert list(best.others) == ["circle", "lemniscate", "wide"]      # the most powerful first
    assert best.others["wide"].status == "failed"
    # a later start within 0.1 % of the best does not replace it: the guesses' order decides
    assert best_start(stub, 10.0, ["stroke", "side"]).guess == "stroke"
    assert best_start(stub, 10.0, ["side", "stroke"]).guess == "side"


def test_flight_angles_by_hand():
    from awesopt.cycle.result import flight_angles

    # 100 m north, 100 m east, 100 sqrt(2) m up: elevation 45 deg, azimuth 45 deg; the body
    # rolled by 30 deg about x, then pitched by 10 deg, then yawed by 20 deg (R = Rz Ry Rx)
    phi, theta, psi = np.radians([30.0, 10.0, 20.0])
    cz, sz, cy, sy, cx, sx = np.cos(psi), np.sin(psi), np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
    R = (np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @ np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
         @ np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]]))
    states = {"p_x": 100.0, "p_y": 100.0, "p_z": -100.0 * np.sqrt(2.0)}
    states.update({f"R_{i + 1}{j + 1}": R[i, j] for i in range(3) for j in range(3)})
    angles = flight_angles(states)
    assert np.degrees(angles["elevation"]) == pytest.approx(45.0)
    assert np.degrees(angles["azimuth"]) == pytest.approx(45.0)
    assert np.degrees([angles["roll"], angles["pitch"], angles["yaw"]]) == pytest.approx([30, 10, 20])


def _record_curve():
    """The recorded ap2 curve (benchmarks/records/, 40 x 4): verified power by wind speed [W]."""
    import csv
    from pathlib import Path

    record = Path(__file__).parent.parent / "benchmarks" / "records" / "power_curve_ap2.csv"
    with open(record, newline="") as fh:
        return {float(r["wind_speed_reference_m_s"]): float(r["average_power_electrical_W"])
                for r in csv.DictReader(fh) if r["status"] == "verified"}


def test_the_cycle_command_returns_the_power_curves_optimum_at_10_m_s(tmp_path, capsys):
    # issue 20: the single-cycle command gave the lemniscate family (8.86 kW) while the curve
    # holds 10.29 kW. It starts from the shipped curve's optimum at that speed, its primal and
    # dual point (0.8.0), and re-solves it: IPOPT ends at once, on the curve's very optimum
    # (28 iterations from the primal point alone, to the solver's tolerance)
    curve = _record_curve()
    assert main(["cycle", "--wind", "10", "--out", str(tmp_path), "--no-plots"]) == 0
    doc = json.loads((tmp_path / "cycle.json").read_text())
    assert doc["status"] == "verified" and doc["guess"] == "seed 10 m/s"
    assert doc["average_power_electrical_W"] == pytest.approx(curve[10.0], rel=1e-12)
    assert sum(step["iterations"] for step in doc["steps"]) <= 2
    assert doc["others"] == {}
    assert "from the optima at 10 m/s of the ap2 curve" in capsys.readouterr().err
    # between two of the curve's speeds, from an earlier run's folder (--curve): a warm solve
    # from its one verified cycle, 0.3 m/s away
    folder = tmp_path / "run"
    (folder / "cycles" / "w_10.00").mkdir(parents=True)
    for name in ("cycle.json", "trajectory.csv"):
        (folder / "cycles" / "w_10.00" / name).write_bytes((tmp_path / name).read_bytes())
    (folder / "config.toml").write_bytes((tmp_path / "config.toml").read_bytes())
    out = tmp_path / "near"
    assert main(["cycle", "--wind", "10.3", "--out", str(out), "--no-plots", "--curve",
                 str(folder)]) == 0
    near = json.loads((out / "cycle.json").read_text())
    assert near["status"] == "verified" and near["guess"] == "seed 10 m/s"
    # the curve's family rises from 10.29 to 10.30 kW at 11 m/s (10.32 kW measured at 10.3)
    assert curve[10.0] < near["average_power_electrical_W"] < 1.005 * curve[11.0]


def test_at_20_m_s_the_cycle_is_the_curves_not_the_searchs(capsys):
    # issue 20: the family search's best cold start at 20 m/s gave 8.35 kW, 1.8 % below the
    # curve's 8.51 kW (which a consistency pass found, warm from 21 m/s)
    from awesopt.cycle.multistart import solve_cycle

    result = solve_cycle(load_preset("ap2"), 20.0)
    assert result.verified and result.guess == "seed 20 m/s"
    assert result.average_power == pytest.approx(_record_curve()[20.0], rel=1e-3)


def test_below_the_descents_speed_the_search_continues_its_start_down_and_keeps_the_best():
    from stubs import FamilySolver

    from awesopt.cycle.multistart import DESCENT, best_start, descent

    assert DESCENT == ("circle", 7.0)
    # the circle at 7 m/s lands in family B, 10 % above A (every other start) where both exist
    stub = FamilySolver(factor=lambda f, w: 1.1 if f == "B" else 1.0,
                        cold=lambda g, w: "B" if (g, w) == ("circle", 7.0) else "A")
    assert descent(stub, 7.0) is None and stub.calls == []
    down = descent(stub, 5.2)
    assert [w for w, _ in stub.calls] == [7.0, 6.5, 6.0, 5.5, 5.2]
    assert stub.calls[0][1] == "cold:circle" and {f for _, f in stub.calls[1:]} == {"B"}
    assert down.verified and down.wind_speed_reference == 5.2
    assert down.guess == "circle at 7 m/s, continued down"
    assert len(down.steps) == 5 and down.solve_time == pytest.approx(0.5)   # the whole route
    stub.calls.clear()
    best = best_start(stub, 5.2, ["lemniscate", "circle"], descend=True)
    assert best.guess == "circle at 7 m/s, continued down"
    assert best.average_power == pytest.approx(1.1 * 5200)
    assert list(best.others) == ["lemniscate", "circle"]
    # in two worker processes (the descent, the longest, first): the same answer and others
    both = best_start(stub, 5.2, ["lemniscate", "circle"], descend=True, workers=2)
    assert (both.guess, both.average_power, list(both.others)) == \
        (best.guess, best.average_power, list(best.others))
    # a route that breaks off above the speed is a failed candidate, never the answer
    broken = FamilySolver(fails=lambda w: w == 6.0)
    failed = descent(broken, 5.0)
    assert failed.status == "failed" and "stopped at 6 m/s" in failed.message


def test_only_a_warm_step_gets_the_warm_step_options_never_a_homotopy_step():
    # CycleSolver._run passes warm_step to each IPOPT solve of its sequence (a homotopy step's
    # loop variable once shadowed the flag, and every cold solve ran with the warm options)
    from types import SimpleNamespace

    from awesopt.cycle.solver import CycleSolver
    from awesopt.ocp import homotopy

    seen = []

    def solve(w0, parameters, multipliers, max_iterations, step):
        seen.append(step)
        return SimpleNamespace(w=w0, success=True, status="Solve_Succeeded", iterations=1)

    solver = CycleSolver.__new__(CycleSolver)
    solver.ocp = SimpleNamespace(solve=solve, ipopt=SimpleNamespace(build_seconds=0.0))
    solver._run(np.zeros(3), None, 10.0, homotopy.LADDER, [])
    assert seen and not any(seen)
    seen.clear()
    solver._run(np.zeros(3), None, 10.0, (homotopy.POWER,), [], warm_step=True)
    assert seen == [True]
