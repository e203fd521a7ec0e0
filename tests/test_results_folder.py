"""A results folder is owned by one run at a time and knows what wrote it: no run deletes or
overwrites what it did not write, follows a link out of its folder, or mixes two runs' results
(outputs/folder.py; the stand-in's assessment: no optimisation)."""

import dataclasses
import hashlib
import json
import os
import threading
from pathlib import Path

import pytest

from awesopt.config import replace
from awesopt.outputs.folder import FolderRefused
from awesopt.outputs.write import open_results, write_assessment

from command import one_line, run
from stubs import CONFIG, STUDY_SPEEDS, stub_study


def tree(folder: Path) -> dict[str, str]:
    """Every file and link below ``folder`` (links not followed): its digest, or its target; the
    folder's empty lock file aside (a refused run may leave it)."""
    found = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            if name == ".awesopt.lock":
                continue
            path = Path(root) / name
            key = path.relative_to(folder).as_posix()
            if path.is_symlink():
                found[key] = "-> " + os.readlink(path)
            elif path.is_file():
                found[key] = hashlib.sha256(path.read_bytes()).hexdigest()
    return found


@pytest.fixture(scope="module")
def study():
    return stub_study()


# ---- links out of the folder ------------------------------------------------------------------

@pytest.mark.parametrize("link", ["cycles", "cycles/w_10.00"])
def test_a_linked_cycles_folder_is_refused_and_what_it_points_to_stays(tmp_path, study, link):
    out, outside = tmp_path / "out", tmp_path / "V"
    write_assessment(study, out, figures=False)
    (outside / "w_important").mkdir(parents=True)
    (outside / "w_important" / "f").write_text("the user's")
    (outside / "cycle.json").write_text("the user's too")
    target = out / link
    for path in sorted(target.rglob("*"), reverse=True):
        path.unlink() if path.is_file() else path.rmdir()
    target.rmdir()
    target.symlink_to(outside, target_is_directory=True)
    before, inside = tree(outside), tree(out)
    with pytest.raises(FolderRefused, match=rf"{target}: a symbolic link \(to {outside}\); "
                                            "awesopt writes only inside its results folder"):
        write_assessment(study, out, figures=False)
    assert tree(outside) == before and tree(out) == inside


def test_a_linked_point_folder_in_the_store_is_refused_before_any_file_there_is_removed(tmp_path):
    from awesopt.curve.store import LinkInStore
    from awesopt.curve.sweep import sweep

    from stubs import FamilySolver

    store, outside = tmp_path / "points", tmp_path / "V"
    sweep(CONFIG, [10.0], store=store, solver=FamilySolver())
    point = next(store.glob("*/*/w_010.00"))
    outside.mkdir()
    (outside / "precious.txt").write_text("the user's")
    for f in point.iterdir():
        f.unlink()
    point.rmdir()
    point.symlink_to(outside, target_is_directory=True)
    with pytest.raises(LinkInStore, match=f"{point}: a symbolic link in the point store"):
        sweep(CONFIG, [10.0], store=store, solver=FamilySolver())
    assert [p.name for p in outside.iterdir()] == ["precious.txt"]


# ---- another run's results --------------------------------------------------------------------

def test_a_cycle_run_into_an_assessments_folder_changes_nothing_and_says_why(tmp_path, capsys,
                                                                            study):
    out = tmp_path / "assessment"
    write_assessment(study, out)
    before = tree(out)
    code, _, err = run(capsys, "cycle", "--wind", 10, "--out", out, "--preset", "ap2",
                       "--intervals", 30)
    assert code == 2
    assert one_line(err) == (f"awesopt: error: {out}: holds the results of an `awesopt "
                               f"assess` run of {CONFIG.name!r}; choose another --out, or --force "
                               "to move them aside (nothing is deleted)")
    assert tree(out) == before


def test_a_quasi_steady_run_into_an_assessments_folder_changes_nothing(tmp_path, capsys, study):
    out = tmp_path / "assessment"
    write_assessment(study, out, figures=False)
    before = tree(out)
    code, _, err = run(capsys, "assess", "--model", "quasi-steady", "--intervals", 30,
                       "--wind-speeds", 8, 10, 1, "--out", out)
    assert code == 2 and "holds the results of an `awesopt assess` run" in one_line(err)
    assert tree(out) == before


def test_another_configuration_is_refused_and_force_moves_the_old_results_aside(tmp_path, study):
    out = tmp_path / "out"
    write_assessment(study, out, figures=False)
    before = tree(out)
    other = replace(CONFIG, numerics={"intervals": 40})
    moved = dataclasses.replace(study, configuration=other)
    with pytest.raises(FolderRefused, match="holds the results of another configuration"):
        write_assessment(moved, out, figures=False)
    assert tree(out) == before
    with open_results(out, "assess", other, force=True) as folder:
        write_assessment(moved, folder, figures=False)
    aside = folder.superseded
    assert aside is not None and aside.parent == out and aside.name.startswith("superseded-")
    kept = {k.removeprefix(f"{aside.name}/"): v for k, v in tree(out).items()
            if k.startswith(aside.name + "/")}
    # every file of the first run, as it was, beside the new run's
    assert kept == {k: v for k, v in before.items() if not k.startswith("points/")}
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["owner"]["configuration"] != json.loads(
        (aside / "manifest.json").read_text())["owner"]["configuration"]


def test_a_users_own_files_of_an_outputs_name_are_never_overwritten(tmp_path, study):
    out = tmp_path / "out"
    out.mkdir()
    (out / "config.toml").write_text("# the user's own configuration\n")
    (out / "report.html").write_text("the user's page")
    before = tree(out)
    with pytest.raises(FolderRefused, match=rf"{out / 'report.html'}: not written by an awesopt "
                                            r"run into this folder \(2 such files\)"):
        write_assessment(study, out)
    assert tree(out) == before
    with open_results(out, "assess", CONFIG, force=True) as folder:
        write_assessment(study, folder, figures=False)
    assert (folder.superseded / "config.toml").read_text() == "# the user's own configuration\n"
    assert (folder.superseded / "report.html").read_text() == "the user's page"


def test_a_rerun_removes_only_what_its_own_earlier_run_wrote(tmp_path, study):
    out = tmp_path / "out"
    write_assessment(study, out)
    (out / "cycles" / "w_backup").mkdir()
    (out / "cycles" / "w_backup" / "cycle.json").write_text("the user's copy")
    (out / "notes.txt").write_text("the user's notes")
    write_assessment(stub_study(speeds=STUDY_SPEEDS[:2]), out, figures=False)
    assert (out / "cycles" / "w_backup" / "cycle.json").read_text() == "the user's copy"
    assert (out / "notes.txt").read_text() == "the user's notes"
    assert sorted(p.name for p in (out / "cycles").iterdir()) == [
        *(f"w_{w:05.2f}" for w in STUDY_SPEEDS[:2]), "w_backup"]
    assert not (out / "report.html").exists() and not (out / "plotly.min.js").exists()
    listed = json.loads((out / "manifest.json").read_text())["files"]
    assert listed == sorted(tree(out).keys() - {"cycles/w_backup/cycle.json", "notes.txt"})


def test_a_folder_of_an_earlier_release_is_taken_as_its_own_by_the_same_run(tmp_path, study):
    out = tmp_path / "out"
    write_assessment(study, out, figures=False)
    manifest = json.loads((out / "manifest.json").read_text())
    legacy = {k: v for k, v in manifest.items() if k not in ("owner", "files", "state",
                                                             "results_schema")}
    legacy["command"] = "awesopt assess --wind-speeds 6 12 2"     # 0.11.0's manifest
    (out / "manifest.json").write_text(json.dumps(legacy))
    write_assessment(stub_study(speeds=STUDY_SPEEDS[:2]), out, figures=False)
    assert sorted(p.name for p in (out / "cycles").iterdir()) == [
        f"w_{w:05.2f}" for w in STUDY_SPEEDS[:2]]


# ---- one run at a time ------------------------------------------------------------------------

def test_a_second_run_into_a_folder_in_use_is_refused_whatever_its_inputs(tmp_path, capsys):
    out = tmp_path / "out"
    with open_results(out, "assess", CONFIG):
        code, _, err = run(capsys, "assess", "--wind-speeds", 10, 11, 0.5, "--intervals", 30,
                           "--out", out)
    assert code == 2
    assert one_line(err) == (f"awesopt: error: {out}: another awesopt run is writing this "
                               "folder; wait for it to finish or choose another --out")
    assert not (out / "power_curve.csv").exists()


def test_two_writers_of_one_folder_at_once_one_is_refused(tmp_path, study):
    out, outcomes = tmp_path / "out", []
    inside, release = threading.Event(), threading.Event()

    def first():
        with open_results(out, "assess", CONFIG) as folder:
            inside.set()
            release.wait(10)
            write_assessment(study, folder, figures=False)
            outcomes.append("written")

    thread = threading.Thread(target=first)
    thread.start()
    inside.wait(10)
    with pytest.raises(FolderRefused, match="another awesopt run is writing this folder"):
        write_assessment(stub_study(speeds=STUDY_SPEEDS[:2]), out, figures=False)
    release.set()
    thread.join()
    assert outcomes == ["written"]
    rows = (out / "power_curve.csv").read_text().splitlines()[1:]
    assert len(rows) == len(STUDY_SPEEDS) == len(list((out / "cycles").iterdir()))


@pytest.mark.parametrize("manifest", ['{"command": "make all"}', "not json"])
def test_a_manifest_no_awesopt_run_wrote_is_refused_and_force_moves_it_aside(tmp_path, study,
                                                                               manifest):
    out = tmp_path / "out"
    out.mkdir()
    (out / "manifest.json").write_text(manifest)
    with pytest.raises(FolderRefused, match="manifest.json: not a manifest"):
        write_assessment(study, out, figures=False)
    assert (out / "manifest.json").read_text() == manifest
    with open_results(out, "assess", CONFIG, force=True) as folder:
        write_assessment(study, folder, figures=False)
    assert (folder.superseded / "manifest.json").read_text() == manifest
    assert json.loads((out / "manifest.json").read_text())["owner"]["kind"] == "assess"
