"""A study's outputs on disk (outputs.py), from the stand-in's power curve: no optimisation."""

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from stubs import CONFIG, STUDY_SPEEDS, stub_study

from awesopt.model.units import MWH
from awesopt.outputs.awesio import (
    PHASE_SAMPLES,
    TIME_HISTORY_CHANNELS,
    awesio_document,
    operational_constraints_document,
)
from awesopt.outputs.write import write_assessment


def test_every_output_is_written_and_agrees_with_the_study(tmp_path):
    study = stub_study()
    out = tmp_path / "new"
    written = write_assessment(study, out)
    assert {p.name for p in written if p.parent == out} == {
        "power_curve.csv", "families.csv", "summary.json", "power_curve.awesio.yml",
        "power_curve.awesio.npz", "operational_constraints.awesio.yml", "assessment.png",
        "report.html", "plotly.min.js", "config.toml", "manifest.json"}
    # the cycle behind each point, found by its wind speed, and named in power_curve.csv
    cycles = {p.relative_to(out).as_posix() for p in written if p.parent != out}
    assert cycles == {f"cycles/w_{w:05.2f}/{n}" for w in STUDY_SPEEDS
                      for n in ("cycle.json", "trajectory.csv", "path.png", "timeseries.png")}
    column = [row.split(",")[-1] for row in (out / "power_curve.csv").read_text().splitlines()]
    assert column == ["cycle"] + [f"cycles/w_{w:05.2f}" for w in STUDY_SPEEDS]
    summary = json.loads((tmp_path / "new" / "summary.json").read_text())
    first = summary["wind_resources"][0]
    assert first["annual_energy_MWh"] == pytest.approx(study.yields[0].annual_energy / MWH)
    doc = yaml.safe_load((tmp_path / "new" / "power_curve.awesio.yml").read_text())
    assert doc["reference_wind_speeds"] == STUDY_SPEEDS
    data = doc["power_curves"][0]["wind_speed_data"]
    assert [d["performance"]["electrical_power"]["average_cycle_power"] for d in data] == \
        pytest.approx([1e3 * w for w in STUDY_SPEEDS])
    assert doc["time_history"] == {"channels": list(TIME_HISTORY_CHANNELS),
                                   "filename": "power_curve.awesio.npz"}
    with np.load(out / "power_curve.awesio.npz") as history:        # arrays only: no pickle
        np.testing.assert_array_equal(history["wind_speed"], STUDY_SPEEDS)
        assert history["tension"].shape == (len(STUDY_SPEEDS), PHASE_SAMPLES)
        # the stand-in's power is constant over its cycle: every sample is the point's power
        np.testing.assert_allclose(history["power_electrical"],
                                   np.outer([1e3 * w for w in STUDY_SPEEDS], np.ones(PHASE_SAMPLES)))
        np.testing.assert_allclose(history["period"], 60.0)
    lines = (tmp_path / "new" / "power_curve.csv").read_text().splitlines()
    assert len(lines) == 1 + len(STUDY_SPEEDS)


def test_without_figures_only_the_tables_are_written(tmp_path):
    written = write_assessment(stub_study(), tmp_path, figures=False)
    assert {p.suffix for p in written} == {".csv", ".yml", ".json", ".toml", ".npz"}
    # a run with fewer points removes the cycles of the points it does not have
    write_assessment(stub_study(speeds=STUDY_SPEEDS[:2]), tmp_path, figures=False)
    assert sorted(p.name for p in (tmp_path / "cycles").iterdir()) == [
        f"w_{w:05.2f}" for w in STUDY_SPEEDS[:2]]


def test_the_awesio_profile_is_normalised_at_the_reference_height():
    doc = awesio_document(stub_study())
    profile = dict(zip(doc["altitudes"], doc["power_curves"][0]["wind_profile"]["u_normalized"]))
    assert profile[CONFIG.system.site.reference_height] == pytest.approx(1.0)
    # the log law, eq. 1: w(100) / w(10) = ln(100 / 0.1) / ln(10 / 0.1) = 1.5
    assert CONFIG.system.site.roughness_length == 0.1
    assert profile[100.0] == pytest.approx(1.5, rel=1e-12)
    assert doc["metadata"]["model_config"]["nominal_electrical_power"] == pytest.approx(12000.0)


def test_the_awesio_curve_lists_no_power_beyond_the_cut_out_and_reads_across_a_failed_point():
    from awesopt.outputs.awesio import curve_speeds

    study = stub_study(fails=lambda w: w in (8.0,), speeds=[6.0, 8.0, 10.0, 12.0, 22.0])
    speeds = [p.wind_speed_reference for p in curve_speeds(study.power_curve)]
    assert speeds == [6.0, 10.0, 12.0, 22.0]                # 8 m/s failed: read across it
    doc = awesio_document(study)
    beyond = doc["power_curves"][0]["wind_speed_data"][-1]
    assert beyond["wind_speed"] == 22.0 and beyond["successful"] is False      # above 21.33 m/s
    assert beyond["performance"]["electrical_power"]["average_cycle_power"] == 0.0


def test_a_results_folder_keeps_its_configuration_and_what_made_it(tmp_path):
    import casadi
    import numpy

    from awesopt import __version__, load

    study = stub_study()
    write_assessment(study, tmp_path, figures=False)
    assert load(tmp_path / "config.toml") == study.configuration        # loadable with --config
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["awesopt"] == __version__ and manifest["casadi"] == casadi.__version__
    assert manifest["numpy"] == numpy.__version__ and manifest["ipopt"].startswith("libipopt")
    assert manifest["date"].endswith("+00:00") and manifest["command"]
    commit = manifest["git_commit"]             # a checkout's commit, or None when installed
    assert commit is None or len(commit.split("+")[0]) == 40


def test_a_finished_assessment_is_read_back_from_its_folder_solving_nothing(tmp_path):
    from stubs import FamilySolver

    from awesopt.curve.sweep import sweep
    from awesopt.energy import wind_resource as wr
    from awesopt.energy.assessment import Assessment, yields_of

    curve = sweep(CONFIG, STUDY_SPEEDS, store=tmp_path / "points", solver=FamilySolver())
    measured = wr.HistogramResource("measured", (0.0, 5.0, 10.0, 15.0), (0.3, 0.5, 0.2))
    study = Assessment(CONFIG, curve, yields_of(curve, [wr.iec_class("I"), measured]))
    write_assessment(study, tmp_path, figures=False)
    again = Assessment.load(tmp_path)                   # no solver: StoredOnly would refuse
    assert again.power_curve.to_frame().equals(curve.to_frame())
    assert [y.annual_energy for y in again.yields] == [y.annual_energy for y in study.yields]
    assert again.yields[1].resource == measured
    assert sorted(again.power_curve.cycles) == STUDY_SPEEDS
    assert str(again.yields[0]).startswith(f"IEC class I (Rayleigh, mean 10 m/s): AEP "
                                           f"{study.yields[0].annual_energy_MWh:.2f} MWh")


def test_an_adaptive_assessment_is_read_back_with_its_infill_and_says_so(tmp_path):
    from stubs import FamilySolver

    from awesopt.curve.sweep import sweep
    from awesopt.energy import wind_resource as wr
    from awesopt.energy.aep import relative_interval_errors
    from awesopt.energy.assessment import Assessment, yields_of
    from awesopt.outputs.report import write_report

    resources = [wr.iec_class("I"), wr.iec_class("II")]
    knee = lambda f, w: min(1.0, 11.0 / w)  # noqa: E731
    curve = sweep(CONFIG, [4, 6, 8, 10, 12, 14], store=tmp_path / "points",
                  solver=FamilySolver(factor=knee),
                  interval_errors=relative_interval_errors(resources))
    assert len(curve.points) > 6                           # the infill added midpoints
    study = Assessment(CONFIG, curve, yields_of(curve, resources))
    write_assessment(study, tmp_path, figures=False)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["wind_speed_grid"] == {"adaptive": True,
                                          "asked_wind_speeds_m_s": [4.0, 6.0, 8.0, 10.0, 12.0, 14.0]}
    first = summary["wind_resources"][0]
    assert first["interpolation_error_J"] == pytest.approx(study.yields[0].interpolation_error)
    assert 0 < first["interpolation_error_MWh"] < 0.01 * first["annual_energy_MWh"]
    (tmp_path / "f.png").write_bytes(b"")
    page = write_report(study, tmp_path / "r.html", tmp_path / "f.png")[0].read_text()
    assert "adaptive grid" in page and "interpolation error [MWh]" in page
    again = Assessment.load(tmp_path)                      # the same decisions, solving nothing
    assert again.power_curve.to_frame().equals(curve.to_frame())
    assert [y.annual_energy for y in again.yields] == [y.annual_energy for y in study.yields]


def test_the_curve_and_a_cycle_as_dataframes_with_units(tmp_path):
    study = stub_study()
    frame = study.power_curve.to_frame()
    assert frame.index.name == "wind_speed_reference_m_s" and list(frame.index) == STUDY_SPEEDS
    assert frame["average_power_electrical_W"].tolist() == [1e3 * w for w in STUDY_SPEEDS]
    assert frame["cycle"].tolist() == [f"cycles/w_{w:05.2f}" for w in STUDY_SPEEDS]
    cycle = study.power_curve.cycles[10.0].to_frame()
    assert cycle.index.name == "time_s"
    assert {"tension_N", "reel_speed_m_s", "elevation_rad", "azimuth_rad", "roll_rad",
            "pitch_rad", "yaw_rad"} <= set(cycle.columns)


def test_a_study_case_draws_only_the_cycles_its_report_shows(tmp_path):
    from awesopt.outputs.report import shown_speeds

    study = stub_study()
    write_assessment(study, tmp_path, every_cycle_figure=False)
    drawn = sorted(float(p.parent.name[2:]) for p in (tmp_path / "cycles").glob("*/path.png"))
    assert drawn == shown_speeds(study.power_curve) == [6.0, 10.0, 12.0]
    assert len(list((tmp_path / "cycles").glob("*/trajectory.csv"))) == len(STUDY_SPEEDS)


def test_the_operational_constraints_are_the_envelope_in_awesios_schema(tmp_path):
    jsonschema = pytest.importorskip("jsonschema")
    study = stub_study()
    write_assessment(study, tmp_path, figures=False)
    doc = yaml.safe_load((tmp_path / "operational_constraints.awesio.yml").read_text())
    schema = Path(__file__).parent / "data" / "operational_constraints_schema.yml"
    jsonschema.validate(doc, yaml.safe_load(schema.read_text()))
    env = study.configuration.system.envelope
    assert doc["tether_constraints"]["max_tether_force"] == env.tension_max == 5000.0
    assert doc["tether_constraints"]["tether_length"] == {"min": 1.0, "max": 700.0}
    assert doc["cycle_constraints"]["reel_in_speed"] == {"max": 9.5}
    assert doc["safety_constraints"]["min_ground_clearance"] == 100.0
    pc = study.power_curve
    assert doc["wind_envelope"] == {"cut_in_wind_speed": pc.cut_in,
                                    "rated_wind_speed": pc.rated_wind_speed,
                                    "cut_out_wind_speed": pc.cut_out}
    # a curve without a verified point has no wind envelope: its NaNs are left out, not written
    empty = operational_constraints_document(stub_study(fails=lambda w: True))
    assert empty["wind_envelope"] == {}
    jsonschema.validate(empty, yaml.safe_load(schema.read_text()))



def test_the_manifest_names_a_commit_only_for_a_checkouts_own_source(tmp_path):
    import subprocess

    from awesopt.outputs.write import _git_commit

    def git(*args):
        return subprocess.run(["git", "-C", str(tmp_path), *args], check=True,
                              capture_output=True, text=True).stdout.strip()

    git("init", "-q")
    git("config", "user.email", "t@example.org")
    git("config", "user.name", "t")
    (tmp_path / "README").write_text("a clone\n")
    git("add", "README")
    git("commit", "-qm", "a clone")
    installed = tmp_path / ".venv" / "site-packages" / "awesopt"   # pip install . inside a clone
    installed.mkdir(parents=True)
    (installed / "__init__.py").write_text("")
    assert _git_commit(installed) is None
    source = tmp_path / "src" / "awesopt"                          # the checkout's own source
    source.mkdir(parents=True)
    (source / "__init__.py").write_text("")
    git("add", "src")
    git("commit", "-qm", "the source")
    assert _git_commit(source) == git("rev-parse", "HEAD")
    (source / "__init__.py").write_text("# changed\n")
    assert _git_commit(source) == git("rev-parse", "HEAD") + "+dirty"
