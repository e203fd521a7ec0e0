"""Studies (study.py): the study file and its validation, the scaling rules, and real runs on a
Dask LocalCluster of 2 worker processes: the default, a scheduler address, a killed worker."""

import io
import os
import shutil
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from awesopt import load_preset
from awesopt import study as study_module
from awesopt.cli import main
from awesopt.config import ConfigError
from awesopt.outputs.write import run_study, write_study
from awesopt.curve import execution
from awesopt.study import run as study_run

ROOT = Path(__file__).parent.parent
SMALL = ROOT / "examples" / "study-small.toml"
BASE = 'base = "ap2"\n'


@pytest.mark.parametrize("text, message", [
    (BASE + '[one_at_a_time]\n"envelope.tether_lenght_max" = [600.0]\n',
     "envelope.tether_lenght_max: unknown field 'envelope.tether_lenght_max' (did you mean "
     "'tether_length_max'?)"),
    (BASE + '[one_at_a_time]\n"envelope.tether_length_max" = []\n',
     "one_at_a_time.envelope.tether_length_max: expected a non-empty list"),
    (BASE + '[grid]\n"envelope.tether_length_max" = [-5.0]\n',
     "case envelope.tether_length_max = -5.0: envelope.tether_length_max = -5.0 [m]: allowed "
     "range is > 0"),
    (BASE + '[grid]\n"envelope" = [1.0]\n', "envelope: is a table, not a value"),
    (BASE + '[scale]\nspan_factors = [1.5]\n', "scale.mass_exponent: missing required key"),
    (BASE + '[scale]\nspan_factors = [0.0]\nmass_exponent = 3\n', "scale.span_factors"),
    (BASE + '[grid]\n"envelope.period_max" = [30.0]\n[scale]\nspan_factors = [1.0]\n',
     "study: needs exactly one of one_at_a_time, grid, scale (found grid, scale)"),
    ('base = "ap3"\n[grid]\n"envelope.period_max" = [30.0]\n', "base: 'ap3' is neither a preset"),
    (BASE + 'wind_speed = [10.0]\n[grid]\n"envelope.period_max" = [30.0]\n',
     "wind_speed: unknown key (did you mean 'wind_speeds'?)"),
    (BASE + 'wind_resources = ["4A"]\n[grid]\n"envelope.period_max" = [30.0]\n',
     "wind class '4A'"),
])
def test_a_bad_study_file_is_refused_with_the_field_named(text, message):
    with pytest.raises(ConfigError) as info:
        study_module.loads(text)
    assert str(info.value).startswith(message)


def test_the_cli_refuses_a_bad_study_in_one_line_before_any_work(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(BASE + '[one_at_a_time]\n"envelope.tether_length_max" = []\n')
    assert main(["study", str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["awesopt: error: one_at_a_time.envelope.tether_length_max: expected a "
                   "non-empty list of values, got []"]
    assert not (tmp_path / "out").exists()


def test_one_at_a_time_and_grid_cases():
    one = study_module.loads(BASE + '[one_at_a_time]\n"envelope.period_max" = [30.0, 64.0]\n'
                             '"envelope.altitude_min" = [130.0]\n')
    # the base first; 64 s is the base's own period bound: not a case of its own
    assert [c.name for c in one.cases] == ["base", "envelope.period_max = 30",
                                           "envelope.altitude_min = 130"]
    assert one.cases[1].configuration.system.envelope.period_max == 30.0
    assert one.cases[1].configuration.system.envelope.altitude_min == 100.0   # alone
    grid = study_module.loads(BASE + '[grid]\n"envelope.period_max" = [30.0, 45.0]\n'
                              '"envelope.altitude_min" = [130.0, 200.0]\n')
    assert len(grid.cases) == 1 + 4
    assert grid.cases[4].values == {"envelope.period_max": 45.0, "envelope.altitude_min": 200.0}
    assert [r.name for r in grid.resources] == ["IEC class I (Rayleigh, mean 10 m/s)",
                                                "IEC class II (Rayleigh, mean 8.5 m/s)"]


def test_the_class_mean_height_is_a_study_option():
    s = study_module.loads(BASE + 'wind_resources = ["1A"]\nclass_mean_height = 100.0\n'
                           '[grid]\n"envelope.period_max" = [30.0]\n')
    assert s.resources[0].mean == pytest.approx(10.0 * np.log(100.0) / np.log(1000.0))


def test_geometric_scaling_rules():
    base = load_preset("ap2")
    big = study_module.scaled(base, 2.0, 2.5)
    a0, a1 = base.system.aircraft, big.system.aircraft
    assert a1.wing_span == pytest.approx(2 * a0.wing_span) and a1.chord == pytest.approx(2 * a0.chord)
    assert a1.wing_area == pytest.approx(4 * a0.wing_area)
    assert a1.mass == pytest.approx(2**2.5 * a0.mass)
    assert a1.inertia_yy == pytest.approx(2**4.5 * a0.inertia_yy)     # m L^2
    # the wing loading m g / S grows as s^(kappa - 2)
    assert (a1.mass / a1.wing_area) / (a0.mass / a0.wing_area) == pytest.approx(2**0.5)
    t0, t1 = base.system.tether, big.system.tether
    assert t1.diameter == pytest.approx(2 * t0.diameter)
    assert t1.linear_density == pytest.approx(4 * t0.linear_density)
    e0, e1 = base.system.envelope, big.system.envelope
    assert e1.tension_max == pytest.approx(4 * e0.tension_max)
    assert e1.airspeed_max == e0.airspeed_max and e1.tether_length_max == e0.tether_length_max
    s = study_module.loads(BASE + '[scale]\nspan_factors = [0.8, 1.0, 1.5]\nmass_exponent = 3\n')
    assert [c.name for c in s.cases] == ["base", "span x 0.8", "span x 1.5"]   # 1.0 is the base


# ---- real runs on a LocalCluster -------------------------------------------------------------

@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """examples/study-small.toml on a local cluster of 2 worker processes."""
    out = tmp_path_factory.mktemp("study") / "small"
    stream = io.StringIO()
    result = run_study(study_module.load(SMALL), out, workers=2, stream=stream)
    (out / "progress.txt").write_text(stream.getvalue())
    return result, out


def comparable(table):
    return table.drop(columns=["run_time_s"]).to_dict("records")


@pytest.mark.slow
def test_a_small_study_runs_on_a_local_cluster_and_writes_every_output(small):
    result, out = small
    table = result.table
    assert list(table["case"]) == ["base", "envelope.altitude_min = 130"]
    assert list(table["envelope.altitude_min"]) == [100.0, 130.0]
    assert list(table["points_verified"]) == [2, 2]
    for name in ("study.csv", "study.html", "study_aep.png", "study_power_curves.png"):
        assert (out / name).stat().st_size > 0
    for case in result.study.cases:
        assert (out / "cases" / case.key / "report.html").is_file()
        assert (out / "cases" / case.key / "power_curve.csv").is_file()
    # the table's AEP is the case's own assessment's
    first = result.results[0].assessment.yields[0].annual_energy / 3.6e9
    assert table["aep_class_I_MWh"][0] == pytest.approx(first)
    # a higher altitude floor is a tighter bound: it cannot give more power at any speed
    # (checked, not assumed: both curves are in the same family of optima)
    base, higher = (r.assessment.power_curve.verified_curve()[1] for r in result.results)
    assert np.all(higher <= base * (1 + 1e-3))


def test_a_progress_line_names_case_phase_speed_power_and_outcome():
    message = {"case": "01-envelope-altitude-min-130", "phase": "continuation", "done": 3,
               "total": 41, "wind": 10.5, "power": 10460.0, "status": "verified",
               "outcome": "verified", "resumed": False}
    step = study_run.CaseProgress.from_event(message | {"worker": "tcp://127.0.0.1:4321"})
    assert step.to_event() == message                  # the event a worker sends, and back
    line = step.line(12.3)
    assert line.split() == ["01-envelope-altitude-min-130", "continuation", "3/41", "w",
                            "10.50", "m/s", "10.46", "kW", "verified", "(12", "s)"]
    worse = study_run.CaseProgress.from_event(message | {
        "phase": "consistency", "outcome": "no better", "resumed": True}).line(0.0)
    assert worse.split()[8:11] == ["no", "better", "resumed"]
    assert len(worse) <= 100


@pytest.mark.slow
def test_a_study_reports_the_dashboard_and_each_solved_point_of_each_case(small):
    result, out = small
    lines = (out / "progress.txt").read_text().splitlines()
    assert lines[0] == "study small: 2 cases (0 done before), one_at_a_time"
    assert lines[1].startswith("Dask dashboard: http")
    base, other = result.study.cases
    for case in result.study.cases:
        mine = [line.split() for line in lines if line.split()[0] == case.key]
        assert {w[4] for w in mine} == {"10.00", "10.50"}       # the study's two speeds
        phases = {w[1] for w in mine}
        # the base searches; the other case starts from the base's cycles (from_base), its
        # own search beside (here it finds nothing better: no continuation of its own)
        assert phases >= ({"search", "continuation"} if case is base else {"base", "search"})
        assert case is base or "continuation" not in phases
    assert sum(line.startswith("case ") for line in lines) == 2


@pytest.mark.slow
def test_a_rerun_solves_nothing(small, capsys):
    result, out = small
    t = time.perf_counter()
    again = run_study(study_module.load(SMALL), out, workers=2)
    assert time.perf_counter() - t < 10.0
    assert comparable(again.table) == comparable(result.table)


@pytest.mark.slow
def test_a_study_runs_on_a_scheduler_given_by_address(small, tmp_path):
    from distributed import LocalCluster

    result, out = small
    shutil.copytree(out / "points", tmp_path / "points")       # its points: no solve needed
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster:
        again = run_study(study_module.load(SMALL), tmp_path,
                                 scheduler=cluster.scheduler_address)
    assert comparable(again.table) == comparable(result.table)


@pytest.mark.slow
def test_a_worker_killed_mid_study_and_the_study_completes_with_identical_results(small,
                                                                                  tmp_path):
    from distributed import LocalCluster

    result, out = small
    # the small study's search points kept, its warm starts solved again: the base case runs,
    # then the other from its cycles, and the first new point kills both workers (the busy one
    # among them; the nannies restart them and the task is retried from its saved points)
    shutil.copytree(out / "points", tmp_path / "points")
    for warm in (tmp_path / "points").glob("*/warm-*"):
        shutil.rmtree(warm)
    kept = len(list((tmp_path / "points").glob("*/*/w_*/point.json")))
    assert kept >= 2                                # the base case's search at 10 m/s
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster:
        pids = [w.process.pid for w in cluster.workers.values()]
        killed, finished = [], threading.Event()

        def kill_after_the_first_saved_point():     # however long the first point takes
            while not finished.is_set():
                if len(list((tmp_path / "points").glob("*/*/w_*/point.json"))) > kept:
                    for pid in pids:
                        os.kill(pid, signal.SIGKILL)
                        killed.append(pid)
                    return
                time.sleep(0.1)

        killer = threading.Thread(target=kill_after_the_first_saved_point)
        killer.start()
        try:
            again = run_study(study_module.load(SMALL), tmp_path,
                                     scheduler=cluster.scheduler_address)
        finally:
            finished.set()
            killer.join()
    assert killed == pids
    assert comparable(again.table) == comparable(result.table)


def test_an_unreachable_scheduler_is_a_one_line_error(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(execution, "CONNECT_TIMEOUT", 1)
    code = main(["study", str(SMALL), "--out", str(tmp_path), "--scheduler", "tcp://127.0.0.1:9"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0].startswith("awesopt: error: --scheduler tcp://127.0.0.1:9: cannot connect")


@pytest.mark.parametrize("text", [
    BASE + '[grid]\n"envelope.period_max" = [30.0, 45.0]\n"envelope.altitude_min" = [130.0]\n',
    BASE + '[scale]\nspan_factors = [0.8, 1.25]\nmass_exponent = 2.5\n',
])
def test_the_table_figures_and_report_of_each_kind_of_study(text, tmp_path, monkeypatch):
    # the stand-in's power curve for every case (no optimisation): the outputs' layout only
    from awesopt.data import paper_power_curve
    from awesopt.outputs import plots

    from stubs import stub_study

    figures, save = {}, plots._save
    monkeypatch.setattr(plots, "_save", lambda fig, path, **o: figures.setdefault(
        Path(path).name, fig) and save(fig, path, **o))
    spec = study_module.loads(text)
    results = [study_module.CaseResult(c, stub_study(), 1.0) for c in spec.cases]
    done = study_module.StudyResult(spec, results, tmp_path)
    written = write_study(done)
    # each power-curve panel: every case's curve, then the paper's Fig. 8 curve for comparison
    wp, pp = paper_power_curve()
    for ax in figures["study_power_curves.png"].axes:
        lines = {line.get_label(): line for line in ax.lines}
        assert set(lines) == {r.case.name for r in results} | {"PC2017 Fig. 8 (digitized)"}
        np.testing.assert_allclose(lines["PC2017 Fig. 8 (digitized)"].get_ydata(), pp / 1e3)
    assert {p.name for p in written} == {"study.csv", "study_aep.png", "study_power_curves.png",
                                         "study.html", "plotly.min.js", "config.toml",
                                         "manifest.json"}
    table = done.table
    assert list(table.columns[:1 + len(spec.fields)]) == ["case", *spec.fields]
    assert len(table) == len(spec.cases) and table["aep_class_I_MWh"].gt(0).all()
    if spec.kind == "scale":
        assert list(table["span_factor"]) == [1.0, 0.8, 1.25]
    html = (tmp_path / "study.html").read_text()
    assert all(c.name in html for c in spec.cases)


def test_the_gap_studies_vary_what_they_say_and_their_fitted_case_is_the_variant_preset():
    # examples/study-wind.toml and study-tether.toml (issue 21): each case differs from ap2 in
    # its one varied field only, and the 43.9 m case is the ap2-pc2017-fig8 preset's system
    from awesopt.config import to_dict, value_at

    base = {k: v for k, v in to_dict(load_preset("ap2")).items() if isinstance(v, dict)}
    for name, fields in (("study-wind", {"site.reference_height", "site.roughness_length",
                                          "site.wind_profile"}),
                         ("study-tether", {"tether.drag_coefficient"})):
        study = study_module.load(ROOT / "examples" / f"{name}.toml")
        assert set(study.fields) == fields and study.wind_speeds is not None
        for case in study.cases:
            system = to_dict(case.configuration)
            changed = {f"{section}.{k}" for section in base for k in base[section]
                       if system[section][k] != base[section][k]}
            assert changed == set(case.values), case.name
    wind = study_module.load(ROOT / "examples" / "study-wind.toml")
    fitted = [c for c in wind.cases if c.values == {"site.reference_height": 43.9}]
    assert fitted[0].configuration.system == load_preset("ap2-pc2017-fig8").system
    assert value_at(load_preset("ap2"), "site.reference_height") == 10.0


def test_from_base_is_an_option_of_the_study_file_off_by_default():
    text = BASE + '[one_at_a_time]\n"envelope.period_max" = [30.0]\n'
    assert study_module.loads(text).from_base is False
    assert study_module.loads("from_base = true\n" + text).from_base is True
    assert study_module.load(SMALL).from_base is True          # the example shows it
    with pytest.raises(ConfigError, match=r"from_base: = 1: expected true or false"):
        study_module.loads("from_base = 1\n" + text)
