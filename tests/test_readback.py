"""Results are facts: a finished folder reads back from its results alone, read-only, with a later
version; and a record is trusted only where it agrees with the cycle it names (energy/readback.py,
cycle/integrity.py, the store's cross-check)."""

import json
import os
import shutil
import stat
import warnings
from pathlib import Path

import pytest

from awesopt.curve.power_curve import PowerCurve
from awesopt.energy.assessment import Assessment
from awesopt.errors import AwesoptWarning, DataError
from awesopt.outputs.write import write_assessment

from stubs import CONFIG, FamilySolver, STUDY_SPEEDS, stub_study

#: A folder that awesopt 0.11.0 wrote (`awesopt assess --wind-speeds 9.5 10.5 0.5 --intervals 30`,
#: tests/data/README.md), without its figures, report and point store.
EARLIER = Path(__file__).parent / "data" / "results-0.11.0"


def read_only_copy(source: Path, target: Path) -> Path:
    shutil.copytree(source, target)
    for root, dirs, files in os.walk(target):
        for name in files:
            os.chmod(Path(root) / name, stat.S_IRUSR)
    for root, dirs, files in sorted(os.walk(target), reverse=True):
        os.chmod(root, stat.S_IRUSR | stat.S_IXUSR)
    return target


def listing(folder: Path) -> dict:
    return {p.relative_to(folder).as_posix(): p.stat().st_mtime_ns for p in folder.rglob("*")}


@pytest.fixture
def earlier(tmp_path):
    folder = read_only_copy(EARLIER, tmp_path / "earlier")
    yield folder
    for root, dirs, files in os.walk(folder):
        os.chmod(root, stat.S_IRWXU)


def test_a_folder_of_an_earlier_release_reads_back_read_only_to_its_curve_and_aep(earlier,
                                                                                 tmp_path):
    before = listing(earlier)
    study = Assessment.load(earlier)
    assert listing(earlier) == before                          # nothing written, not even a lock
    assert not (earlier / "points").exists()
    # the same curve: written again, power_curve.csv is the earlier release's to the byte
    again = study.power_curve.to_csv(tmp_path / "again.csv")
    assert again.read_bytes() == (earlier / "power_curve.csv").read_bytes()
    summary = json.loads((earlier / "summary.json").read_text())
    assert [y.annual_energy for y in study.yields] == pytest.approx(
        [r["annual_energy_J"] for r in summary["wind_resources"]], rel=1e-12)
    assert [y.resource.name for y in study.yields] == [r["name"] for r in summary["wind_resources"]]
    assert sorted(study.power_curve.cycles) == [9.5, 10.0, 10.5]
    assert study.power_curve.cycles[10.0].average_power == pytest.approx(10150.184012215544)
    assert [f.family for f in study.power_curve.meta.families] == ["lemniscate at 10 m/s",
                                                                   "stroke at 10 m/s"]
    assert study.quasi_steady_ratio() == pytest.approx(
        {r["wind_speed_reference_m_s"]: r["ratio"] for r in summary["quasi_steady_ratio"]},
        rel=1e-12)


def test_a_folder_without_its_point_store_reads_back_read_only(tmp_path):
    study = stub_study()
    out = tmp_path / "out"
    write_assessment(study, out, figures=False)
    shutil.rmtree(out / "points", ignore_errors=True)
    folder = read_only_copy(out, tmp_path / "copy")
    before = listing(folder)
    again = Assessment.load(folder)
    assert listing(folder) == before
    assert again.power_curve.to_frame().equals(study.power_curve.to_frame())
    assert again.power_curve.points == study.power_curve.points         # provenance included
    assert [y.annual_energy for y in again.yields] == [y.annual_energy for y in study.yields]
    assert again.quasi_steady == study.quasi_steady
    assert again.summary().to_json() == study.summary().to_json()


def _copy(tmp_path) -> Path:
    folder = tmp_path / "copy"
    shutil.copytree(EARLIER, folder)
    return folder


def test_a_curve_whose_power_disagrees_with_its_cycle_is_refused_naming_it(tmp_path):
    folder = _copy(tmp_path)
    path = folder / "power_curve.csv"
    path.write_text(path.read_text().replace("10150.184012215544", "20300.36802443109", 1))
    with pytest.raises(DataError, match=r"cycles/w_10.00: the cycle disagrees with "
                                        r"power_curve.csv \(the point's average_power_electrical "
                                        r"is 20300.36802443109, its cycle's 10150.184012215544\)"):
        Assessment.load(folder)


def test_a_cycle_whose_record_disagrees_with_its_trajectory_is_refused(tmp_path):
    folder = _copy(tmp_path)
    for name in ("power_curve.csv", "cycles/w_10.00/cycle.json"):   # both forged alike
        path = folder / name
        path.write_text(path.read_text().replace("10150.184012215544", "20300.36802443109"))
    with pytest.raises(DataError, match=r"its average_power_electrical is 20300.36802443109, "
                                        r"its trajectory's 10150.18"):
        Assessment.load(folder)
    path = folder / "cycles/w_10.00/trajectory.csv"             # a row repeated
    shutil.copy(EARLIER / "cycles/w_10.00/cycle.json", folder / "cycles/w_10.00/cycle.json")
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[:2] + [lines[1]] * 4000 + lines[2:]))
    shutil.copy(EARLIER / "power_curve.csv", folder / "power_curve.csv")
    with pytest.raises(DataError, match=r"4121 trajectory rows, where its grid of 30 x 4 has 121"):
        Assessment.load(folder)


@pytest.mark.parametrize("summary", ["[1, 2]", "[" * 100000 + "]" * 100000, "{",
                                     '{"results_schema": 99}'])
def test_a_summary_that_is_not_an_assessments_is_one_line(tmp_path, summary):
    folder = _copy(tmp_path)
    (folder / "summary.json").write_text(summary)
    with pytest.raises(DataError, match=r"summary.json: the summary is (not a JSON object|nested "
                                        r"too deeply|not JSON)|results schema 99; this awesopt "
                                        r"reads 1, 2"):
        Assessment.load(folder)


def test_an_unfinished_run_is_not_read_as_a_finished_one(tmp_path):
    folder = _copy(tmp_path)
    manifest = json.loads((folder / "manifest.json").read_text())
    (folder / "manifest.json").write_text(json.dumps({**manifest, "state": "running"}))
    with pytest.raises(DataError, match="has not finished; rerun it to finish"):
        Assessment.load(folder)


# ---- the point store: a record with its digest recomputed ---------------------------------

def test_a_stored_point_whose_power_was_forged_with_its_digest_is_solved_again(tmp_path):
    from awesopt.curve.store import _record_digest
    from awesopt.curve.sweep import sweep

    stub = FamilySolver()
    first = sweep(CONFIG, STUDY_SPEEDS, store=tmp_path, solver=stub)
    path = next(p for p in sorted(tmp_path.glob("*/*/w_010.00/point.json")))
    record = json.loads(path.read_text())
    record["point"]["summary"]["average_power_electrical"] *= 2
    record["digest"] = _record_digest(record)
    path.write_text(json.dumps(record))
    stub.calls.clear()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        again = sweep(CONFIG, STUDY_SPEEDS, store=tmp_path, solver=stub)
    messages = [str(w.message) for w in caught if issubclass(w.category, AwesoptWarning)]
    assert len(messages) == 1 and "its record disagrees with its cycle (the point's " \
        "average_power_electrical is 20000.0, its cycle's 10000.0); this point is solved " \
        "again" in messages[0]
    assert [w for w, _ in stub.calls] == [10.0]
    assert [p.power for p in again.points] == [p.power for p in first.points]
    assert isinstance(again, PowerCurve)
