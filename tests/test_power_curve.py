"""Power-curve sweep (durable, resumable) and the assessment outputs, on a short sweep."""

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from awesopt import load_preset, wind_resource as wr
from awesopt.assessment import assess
from awesopt.config import replace
from awesopt.cycle import CycleSolver
from awesopt.power_curve import PowerCurve, PowerCurvePoint, read_power_curve, sweep

slow = pytest.mark.slow

CONFIG = replace(load_preset("ap2"), numerics={"intervals": 30, "degree": 4})
SPEEDS = [9.5, 10.0, 10.5]
SCHEMA = Path(__file__).parent / "data" / "power_curves_schema.yml"


class Interrupt(Exception):
    pass


class CountingSolver(CycleSolver):
    """A CycleSolver that counts its solves per wind speed."""

    calls: list

    def solve(self, wind_speed_reference, *args, **kwargs):
        self.calls.append(float(wind_speed_reference))
        return super().solve(wind_speed_reference, *args, **kwargs)


@pytest.fixture(scope="module")
def solver():
    s = CountingSolver(CONFIG)
    s.calls = []
    return s


@pytest.fixture(scope="module")
def study(solver, tmp_path_factory):
    """Interrupt a sweep after two points, then resume it inside a full assessment."""
    out = tmp_path_factory.mktemp("study")
    seen = []

    def stop_after_two(done, total, point, resumed):
        seen.append((point.wind_speed_reference, resumed))
        if done == 2:
            raise Interrupt

    with pytest.raises(Interrupt):
        sweep(CONFIG, SPEEDS, store=out / "points", guard_speeds=[10.0], progress=stop_after_two,
              solver=solver)
    before = list(solver.calls)
    resumed = []
    import awesopt.assessment as assessment_module

    original = assessment_module.sweep
    assessment_module.sweep = lambda *a, **k: original(
        *a, **{**k, "solver": solver, "guard_speeds": [10.0], "workers": 1,
               "progress": lambda d, t, p, r: resumed.append((p.wind_speed_reference, r))})
    try:
        result = assess(CONFIG, [wr.iec_class("I"), wr.iec_class("II")], out, SPEEDS)
    finally:
        assessment_module.sweep = original
    return {"out": out, "result": result, "first": seen, "before": before,
            "after": solver.calls[len(before):], "resumed": resumed}


@slow
def test_sweep_starts_cold_near_10_and_walks_outwards(study):
    assert [w for w, _ in study["first"]] == [10.0, 10.5]
    points = {p.wind_speed_reference: p for p in study["result"].power_curve.points}
    assert points[10.0].source == "cold"
    assert points[9.5].source.startswith("warm from 10")
    assert all(p.verified for p in points.values())


@slow
def test_resume_re_solves_nothing_already_saved(study):
    # the two saved points come back from disk; only 9.5 m/s is solved after the interruption
    assert study["resumed"][:2] == [(10.0, True), (10.5, True)]
    assert study["resumed"][2] == (9.5, False)
    assert set(study["after"]) == {9.5}


@slow
def test_each_point_is_on_disk_the_moment_it_is_solved(study):
    root = next((study["out"] / "points").iterdir())
    names = sorted(p.name for p in root.iterdir() if p.is_dir())
    assert names == ["w_009.50", "w_010.00", "w_010.50"]
    record = json.loads((root / "w_010.00" / "point.json").read_text())
    assert record["point"]["status"] == "verified"
    # the record names its cycle files by their content's digest, and nothing else is there
    assert sorted(record["files"]) == sorted(p.name for p in (root / "w_010.00").iterdir()
                                             if p.name != "point.json")
    assert all(name.split("-")[1].split(".")[0] == digest[:16]
               for name, digest in record["files"].items())


@slow
def test_other_inputs_never_reuse_stale_points(study):
    # the same store folder, another mass: nothing saved is reused, every speed is solved again
    other = replace(CONFIG, aircraft={"mass": 40.0})
    stub = TwoFamilySolver()
    sweep(other, SPEEDS, store=study["out"] / "points", guard_speeds=[10.0], solver=stub)
    assert sorted({w for w, _ in stub.calls}) == SPEEDS
    # and the original inputs still find all their points without solving
    again = TwoFamilySolver()
    curve = sweep(CONFIG, SPEEDS, store=study["out"] / "points", guard_speeds=[10.0], solver=again)
    assert again.calls == []
    assert [p.power for p in curve.points] == [p.power for p in study["result"].power_curve.points]


@slow
def test_power_curve_csv_round_trip(study):
    w, p = read_power_curve(study["out"] / "power_curve.csv")
    np.testing.assert_allclose(w, SPEEDS)
    np.testing.assert_allclose(p, study["result"].power_curve.power)
    header = (study["out"] / "power_curve.csv").read_text().splitlines()[0]
    for column in ("wind_speed_reference_m_s", "status", "average_power_electrical_W",
                   "average_power_mechanical_W", "period_s", "reel_out_power_W", "reel_in_time_s",
                   "tension_max_N", "tether_length_min_m", "tether_length_max_m"):
        assert column in header


@slow
def test_awesio_export_validates_against_the_schema(study):
    jsonschema = pytest.importorskip("jsonschema")
    doc = yaml.safe_load((study["out"] / "power_curve.awesio.yml").read_text())
    jsonschema.validate(doc, yaml.safe_load(SCHEMA.read_text()))
    assert doc["reference_wind_speeds_m_s"] == SPEEDS
    assert doc["power_curves"][0]["cycle_power_w"] == pytest.approx(
        list(study["result"].power_curve.power))


@slow
def test_summary_and_report(study):
    s = json.loads((study["out"] / "summary.json").read_text())
    assert s["points"]["verified"] == 3
    assert [r["name"][:14] for r in s["wind_resources"]] == ["IEC class I (R", "IEC class II ("]
    # each AEP equals 8760 h times an independent quadrature of the verified curve
    from scipy import integrate

    w, p = study["result"].power_curve.verified_curve()
    for entry, resource in zip(s["wind_resources"], (wr.iec_class("I"), wr.iec_class("II"))):
        expected = 8760 * integrate.quad(lambda x: np.interp(x, w, p) * resource.pdf(x), w[0], w[-1])[0]
        assert entry["annual_energy_MWh"] == pytest.approx(expected / 1e6, rel=1e-6)
    report = (study["out"] / "report.html").read_text()
    assert "data:image/png;base64," in report and "Assumptions" in report
    assert (study["out"] / "assessment.png").stat().st_size > 10000


def point(w, status, power):
    return PowerCurvePoint(w, status, "", "", {"average_power_electrical": power}, 0, 0.0)


def test_cut_in_rated_cut_out_from_classified_points():
    curve = PowerCurve([point(1, "verified", -500), point(2, "verified", -100), point(3, "verified", 300),
                        point(10, "verified", 9000), point(11, "verified", 10000),
                        point(20, "verified", 9990), point(21, "failed", np.nan),
                        point(22, "infeasible", np.nan)])
    assert curve.cut_in == pytest.approx(2.25)       # -100 -> 300 between 2 and 3 m/s
    assert curve.rated_power == 10000 and curve.rated_wind_speed == 11
    assert curve.cut_out == 20


class StubSolver:
    """Verified cycles up to 12 m/s, IPOPT failures above (no optimisation is run)."""

    from awesopt.config import Numerics

    numerics = Numerics()
    system = CONFIG.system

    def __init__(self):
        self.calls = []

    def solve(self, wind, warm_start=None, fallback=True):
        from awesopt.cycle import SUMMARY, CycleResult, StepReport

        self.calls.append(wind)
        ok = wind <= 12.0
        status = "Solve_Succeeded" if ok else ("Infeasible_Problem_Detected" if wind >= 14 else
                                               "Maximum_Iterations_Exceeded")
        return CycleResult(wind, "verified" if ok else "failed", status,
                           [StepReport("power", status, 10, 0.1)], 0.0, 0.1, np.zeros(1), {}, {},
                           {}, {}, {k: 1000.0 * wind for k in SUMMARY}, None)



def test_a_side_stops_after_two_consecutive_failures_and_says_so():
    stub = StubSolver()
    curve = sweep(CONFIG, [10, 11, 12, 13, 14, 15, 16], guard_speeds=[], solver=stub)
    status = {p.wind_speed_reference: (p.status, p.reason) for p in curve.points}
    assert [status[w][0] for w in (10, 11, 12)] == ["verified"] * 3
    assert status[13][0] == "failed" and "Maximum_Iterations_Exceeded" in status[13][1]
    assert status[14][0] == "infeasible" and "no periodic cycle" in status[14][1]
    assert status[15] == ("failed", "not attempted: the 2 preceding wind speeds on this side gave "
                                    "no verified cycle")
    assert 15 not in stub.calls and 16 not in stub.calls
    assert curve.cut_out == 12


class TwoFamilySolver:
    """Two families of local optima (no optimisation is run): warm starts stay in the family of
    their start; a cold solve finds family B at 11 m/s and above, A below. B is 10 % better than
    A from 11 m/s up and 10 % worse below."""

    from awesopt.config import Numerics

    numerics = Numerics()
    system = CONFIG.system

    def __init__(self, better_from=11.0, log=None):
        self.calls = []
        self.better_from = better_from
        self.log = log           # a file that also collects the calls of forked processes

    def solve(self, wind, warm_start=None, fallback=True):
        from awesopt.cycle import SUMMARY, CycleResult, StepReport
        from awesopt.dynamics import ALGEBRAIC, CONTROLS, OUTPUTS, STATES

        self.calls.append((wind, None if warm_start is None else warm_start.message))
        if self.log is not None:
            with open(self.log, "a") as fh:
                fh.write(f"{wind}\n")
        family = warm_start.message if warm_start is not None else ("B" if wind >= 11 else "A")
        factor = 1.0 if family == "A" else (1.1 if wind >= self.better_from else 0.9)
        one = {n: np.zeros(1) for n in (*STATES, *CONTROLS, *OUTPUTS, *ALGEBRAIC)}
        return CycleResult(wind, "verified", family, [StepReport("power", "Solve_Succeeded", 10, 0.1)],
                           0.0, 0.1, np.zeros(1), one, one, one, one,
                           {k: 1000.0 * wind * factor for k in SUMMARY}, None)


def test_a_better_guard_optimum_is_carried_back_until_it_stops_improving(tmp_path):
    stub = TwoFamilySolver()
    speeds = [10, 10.5, 11, 11.5, 12, 12.5]
    curve = sweep(CONFIG, speeds, store=tmp_path, guard_speeds=[12], solver=stub)
    by_speed = {p.wind_speed_reference: p for p in curve.points}
    assert by_speed[12].source == "cold (guard: better than warm)"
    for w in (11.5, 11):       # B carried back: 10 % more power
        assert by_speed[w].power == pytest.approx(1100 * w)
        assert "carried back from 12 m/s" in by_speed[w].source
    for w in (10.5, 10):       # B is worse there: the attempt at 10.5 is declined, and it stops
        assert by_speed[w].power == pytest.approx(1000 * w)
    assert by_speed[12.5].power == pytest.approx(1100 * 12.5)   # warm from the better 12 m/s
    assert (10, "B") not in stub.calls and (10.5, "B") in stub.calls
    # a rerun resumes everything: neither the carried-back points nor the declined attempt again
    stub.calls.clear()
    again = sweep(CONFIG, speeds, store=tmp_path, guard_speeds=[12], solver=stub)
    assert stub.calls == []
    assert [p.power for p in again.points] == [p.power for p in curve.points]


@pytest.mark.parametrize("workers", [1, 2])
def test_an_improvement_is_carried_across_the_start(tmp_path, workers):
    log = tmp_path / "calls.txt"
    stub = TwoFamilySolver(better_from=9.5, log=log)
    speeds = [9, 9.5, 10, 10.5, 11]
    seen = []
    curve = sweep(CONFIG, speeds, store=tmp_path / "points", guard_speeds=[11], solver=stub,
                  workers=workers, progress=lambda d, t, p, r: seen.append(p.wind_speed_reference))
    power = {p.wind_speed_reference: p.power for p in curve.points}
    # B from the guard at 11, carried back to 10.5 on its side, then across the start to 10 and
    # on to 9.5; at 9 m/s B is worse, so that attempt is declined
    assert power == pytest.approx({9: 9000, 9.5: 10450, 10: 11000, 10.5: 11550, 11: 12100})
    assert set(seen) == set(speeds)                 # every point reported once at least
    log.write_text("")
    again = sweep(CONFIG, speeds, store=tmp_path / "points", guard_speeds=[11], solver=stub,
                  workers=workers)
    assert log.read_text() == ""                    # a rerun solves nothing, in no process
    assert [p.power for p in again.points] == [p.power for p in curve.points]
