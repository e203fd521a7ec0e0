"""Power-curve sweep (durable, resumable) and the assessment outputs, on a short sweep."""

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from awesopt import load_preset
from awesopt.config import replace
from awesopt.curve.power_curve import PowerCurve, PowerCurvePoint, Provenance
from awesopt.curve.csv_reader import read_power_curve
from awesopt.curve.sweep import sweep
from awesopt.cycle.solver import CycleSolver
from awesopt.energy import wind_resource as wr
from awesopt.energy.assessment import assess
from awesopt.outputs.write import write_assessment

from stubs import FamilySolver

slow = pytest.mark.slow

CONFIG = replace(load_preset("ap2"), numerics={"intervals": 30, "degree": 4})
SPEEDS = [9.5, 10.0, 10.5]
SCHEMA = Path(__file__).parent / "data" / "power_curves_schema.yml"


class Interrupt(Exception):
    pass


class CountingSolver(CycleSolver):
    """A CycleSolver that counts its solves per wind speed."""

    calls: list

    def _solve(self, wind_speed_reference, warm_start, *args):
        self.calls.append((float(wind_speed_reference), "cold" if warm_start is None else "warm"))
        return super()._solve(wind_speed_reference, warm_start, *args)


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

    def stop_after_two(step):
        seen.append((step.point.wind_speed_reference, step.phase, step.resumed))
        if len(seen) == 2:
            raise Interrupt

    with pytest.raises(Interrupt):
        sweep(CONFIG, SPEEDS, store=out / "points", progress=stop_after_two, solver=solver,
              workers=1)
    before = list(solver.calls)
    resumed = []
    import awesopt.energy.assessment as assessment_module

    original = assessment_module.sweep
    assessment_module.sweep = lambda *a, **k: original(
        *a, **{**k, "solver": solver, "workers": 1,
               "progress": lambda step: resumed.append((step.point.wind_speed_reference,
                                                        step.resumed))})
    try:
        result = assess(CONFIG, [wr.iec_class("I"), wr.iec_class("II")], store=out / "points",
                        wind_speeds=SPEEDS)
        write_assessment(result, out)
    finally:
        assessment_module.sweep = original
    return {"out": out, "result": result, "first": seen, "before": before,
            "after": solver.calls[len(before):], "resumed": resumed}


@slow
def test_sweep_starts_cold_at_10_and_continues_both_ways(study):
    # the short grid has one anchor, 10 m/s: the search's two cold starts, then the passes
    assert study["first"] == [(10.0, "search", False), (10.0, "search", False)]
    points = {p.wind_speed_reference: p for p in study["result"].power_curve.points}
    assert points[10.0].provenance.phase == "search" and points[10.0].provenance.start == "cold"
    for w in (9.5, 10.5):
        assert points[w].provenance.start == "warm" and points[w].provenance.origin == 10.0
    assert all(p.verified for p in points.values())
    families = study["result"].power_curve.meta.families
    assert [(r.guess, r.anchor) for r in families] == [("lemniscate", 10.0),
                                                                 ("stroke", 10.0)]


@slow
def test_resume_re_solves_nothing_already_saved(study):
    # the two cold starts come back from disk; only the passes' warm starts are solved
    assert study["resumed"][:2] == [(10.0, True), (10.0, True)]
    assert all(not r for _, r in study["resumed"][2:])
    assert [c for c in study["before"] if c[1] == "cold"] == [(10.0, "cold")] * 2
    assert all(kind == "warm" for _, kind in study["after"])


@slow
def test_each_solve_is_on_disk_the_moment_it_ends(study):
    root = next((study["out"] / "points").iterdir())
    sections = sorted(p.name for p in root.iterdir() if p.is_dir())
    assert sections[:2] == ["search-lemniscate", "search-stroke"]
    assert all(name.startswith("warm-from-") for name in sections[2:])
    warm = sorted(p.name for name in sections[2:] for p in (root / name).iterdir())
    assert {"w_009.50", "w_010.50"} <= set(warm)
    folder = root / "search-lemniscate" / "w_010.00"
    record = json.loads((folder / "point.json").read_text())
    assert record["point"]["status"] == "verified"
    # the record names its cycle files by their content's digest, and nothing else is there
    assert sorted(record["files"]) == sorted(p.name for p in folder.iterdir()
                                             if p.name != "point.json")
    assert all(name.split("-")[1].split(".")[0] == digest[:16]
               for name, digest in record["files"].items())


@slow
def test_other_inputs_never_reuse_stale_points(study):
    # the same store folder, another mass: nothing saved is reused, every speed is solved again
    other = replace(CONFIG, aircraft={"mass": 40.0})
    stub = FamilySolver()
    sweep(other, SPEEDS, store=study["out"] / "points", solver=stub)
    assert sorted({w for w, _ in stub.calls}) == SPEEDS
    # and the original inputs still find all their points without solving
    again = FamilySolver()
    curve = sweep(CONFIG, SPEEDS, store=study["out"] / "points", solver=again)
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
    assert doc["reference_wind_speeds"] == SPEEDS
    data = doc["power_curves"][0]["wind_speed_data"]
    assert [d["performance"]["electrical_power"]["average_cycle_power"] for d in data] == \
        pytest.approx(list(study["result"].power_curve.power))


@slow
def test_summary_and_report(study):
    s = json.loads((study["out"] / "summary.json").read_text())
    assert s["points"]["verified"] == 3
    assert [r["name"][:14] for r in s["wind_resources"]] == ["IEC class I (R", "IEC class II ("]
    # each AEP equals 8760 h times an independent quadrature of the verified curve, read by
    # the shape-preserving cubic
    from scipy import integrate
    from scipy.interpolate import PchipInterpolator

    w, p = study["result"].power_curve.verified_curve()
    cubic = PchipInterpolator(w, p)
    for entry, resource in zip(s["wind_resources"], (wr.iec_class("I"), wr.iec_class("II"))):
        expected = 8760 * integrate.quad(lambda x: cubic(x) * resource.pdf(x), w[0], w[-1])[0]
        assert entry["annual_energy_MWh"] == pytest.approx(expected / 1e6, rel=1e-6)
    report = (study["out"] / "report.html").read_text()
    assert "data:image/png;base64," in report and "Assumptions" in report
    assert (study["out"] / "assessment.png").stat().st_size > 10000


def point(w, status, power):
    return PowerCurvePoint(w, status, "", Provenance("search", "cold"),
                           {"average_power_electrical": power}, 0, 0.0)


def test_cut_in_rated_cut_out_from_classified_points():
    curve = PowerCurve([point(1, "verified", -500), point(2, "verified", -100), point(3, "verified", 300),
                        point(10, "verified", 9000), point(11, "verified", 10000),
                        point(20, "verified", 9990), point(21, "failed", np.nan),
                        point(22, "infeasible", np.nan)])
    assert curve.cut_in == pytest.approx(2.25)       # -100 -> 300 between 2 and 3 m/s
    assert curve.rated_power == 10000 and curve.rated_wind_speed == 11
    assert curve.cut_out == 20
    assert curve.gaps == []


def test_cut_out_is_the_last_verified_speed_and_a_gap_before_it_is_named():
    # 18 m/s converged but failed a check: the energy yield bridges it, cut-out is 19 m/s
    curve = PowerCurve([point(10, "verified", 9000), point(11, "verified", 10000),
                        point(17, "verified", 9200), point(18, "unverified", 9000),
                        point(19, "verified", 7700), point(20, "failed", np.nan)])
    assert curve.cut_out == 19
    assert curve.gaps == [18]


def _stored_cycles(store_root: Path, curve: PowerCurve):
    """The cycle of each verified point of ``curve``, found in its store by record."""
    from awesopt.cycle.serialization import load_cycle

    cycles = {}
    for record_path in store_root.glob("*/*/w_*/point.json"):
        record = json.loads(record_path.read_text())
        for p in curve.points:
            if p.verified and record["point"]["wind_speed_reference"] == p.wind_speed_reference \
                    and record["point"]["summary"]["average_power_electrical"] == p.power:
                names = sorted(record["files"], key=lambda n: not n.endswith(".json"))
                cycles[p.wind_speed_reference] = load_cycle(record_path.parent, *names)
    return cycles


@slow
def test_two_workers_give_the_same_curve_as_one_after_an_interruption(study, tmp_path):
    # the study's curve: one worker, interrupted after two points and resumed; two workers from
    # its search's points (the same cold starts), their two passes and consistency at once
    import shutil

    shutil.copytree(study["out"] / "points", tmp_path / "points")
    for warm in (tmp_path / "points").glob("*/warm-*"):
        shutil.rmtree(warm)
    assert list((tmp_path / "points").glob("*/search-*/w_*/point.json"))
    steps = []
    curve = sweep(CONFIG, SPEEDS, store=tmp_path / "points", workers=2, progress=steps.append)
    assert {s.resumed for s in steps if s.phase == "search"} == {True}
    assert not any(s.resumed for s in steps if s.phase == "continuation")
    first = study["result"].power_curve
    assert [(p.status, p.power) for p in curve.points] == [(p.status, p.power) for p in first.points]


@slow
def test_no_neighbour_improves_a_point_of_the_finished_curve(study, solver):
    curve = study["result"].power_curve
    cycles = _stored_cycles(study["out"] / "points", curve)
    assert set(cycles) == set(SPEEDS)
    for i, p in enumerate(curve.points):
        for j in (i - 1, i + 1):
            if 0 <= j < len(curve.points):
                again = solver.warm(p.wind_speed_reference, cycles[SPEEDS[j]],
                                     fallback=False)
                assert not again.verified or again.average_power <= p.power * (1 + 0.005)


def test_the_wind_scale_of_a_curve_stretched_by_a_known_factor_is_found():
    from awesopt.curve.wind_scale import fit_wind_scale

    # a curve with a cut-in, a cubic rise and a plateau; the reference is it at 1.3 times the wind
    w = np.linspace(1.0, 25.0, 49)
    def curve(v):
        return np.clip(80.0 * (v - 2.0) ** 3, -500.0, 10e3)
    w_ref = np.linspace(1.0, 12.0, 23)
    fit = fit_wind_scale(w, curve(w), w_ref, curve(1.3 * w_ref), scale_range=(1.0, 1.8))
    assert fit.scale == pytest.approx(1.3, abs=2e-3)        # PCHIP of a 0.5 m/s grid
    assert fit.max_abs < 0.01 * 10e3
    assert fit.wind_speeds.min() >= 1.0 and fit.wind_speeds.max() * 1.8 <= 25.0
    # the same curve is its own reference at k = 1, to the grid's interpolation error
    assert fit_wind_scale(w, curve(w), w, curve(w), (0.9, 1.1)).scale == pytest.approx(1.0, abs=1e-6)
    with pytest.raises(ValueError, match="reference points stay within"):
        fit_wind_scale(w, curve(w), [20.0, 24.0], [1.0, 2.0], (1.0, 1.8))


@slow
def test_each_verified_point_has_its_quasi_steady_ratio_in_the_summary_and_the_report(study):
    # the quasi-steady model's power beside each point: on the AP2 the optimal-control curve
    # lies at 0.80 to 0.86 of it from 7 m/s (tests/test_qsm.py, 40 x 4; here 30 x 4)
    result = study["result"]
    ratio = result.quasi_steady_ratio()
    assert sorted(ratio) == [9.5, 10.0, 10.5]
    assert all(0.7 <= r <= 0.9 for r in ratio.values()), ratio
    summary = json.loads((study["out"] / "summary.json").read_text())
    assert [row["ratio"] for row in summary["quasi_steady_ratio"]] == list(ratio.values())
    page = (study["out"] / "report.html").read_text()
    assert "P / quasi-steady" in page and f"<td>{ratio[10.0]:.2f}</td>" in page
