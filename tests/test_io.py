"""Cycles on disk (io.py) and atomic files (files.py)."""

import json
import os

import numpy as np
import pytest

from awesopt.cycle.serialization import cycle_to_dict, load_cycle, save_cycle, summary_table
from awesopt.files import write_atomically

slow = pytest.mark.slow


def test_an_atomic_write_replaces_whole_and_leaves_no_temporary_file(tmp_path):
    path = tmp_path / "a.txt"
    write_atomically(path, "first")
    write_atomically(path, b"second")
    assert path.read_text() == "second" and os.listdir(tmp_path) == ["a.txt"]


def test_a_failed_atomic_write_keeps_the_old_file(tmp_path, monkeypatch):
    path = tmp_path / "a.txt"
    write_atomically(path, "old")

    def broken(*_):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken)
    with pytest.raises(OSError, match="disk full"):
        write_atomically(path, "new")
    assert path.read_text() == "old" and os.listdir(tmp_path) == ["a.txt"]


@slow
def test_saved_result_loads_back(cycle10, tmp_path):
    save_cycle(cycle10, tmp_path)
    back = load_cycle(tmp_path)
    assert back.status == cycle10.status and back.summary.as_dict() == pytest.approx(cycle10.summary.as_dict())
    np.testing.assert_allclose(back.states["p_x"], cycle10.states["p_x"])
    assert back.checks == cycle10.checks
    doc = json.loads((tmp_path / "cycle.json").read_text())
    assert doc["average_power_electrical_W"] == pytest.approx(cycle10.average_power)
    assert doc["period_s"] == pytest.approx(cycle10.period)


@slow
def test_loaded_result_warm_starts(solver, cycle10, tmp_path):
    save_cycle(cycle10, tmp_path)
    again = solver.warm(10.0, load_cycle(tmp_path))
    # primal warm start only (no multipliers on disk): measured 25 iterations against 135 cold
    assert again.verified and again.iterations < 0.4 * cycle10.iterations
    assert again.average_power == pytest.approx(cycle10.average_power, rel=1e-4)


@slow
def test_the_cycle_document_and_the_summary_table_carry_units(cycle10):
    doc = cycle_to_dict(cycle10)
    assert doc["status"] == "verified" and doc["wind_speed_reference_m_s"] == 10.0
    assert doc["tension_max_N"] == pytest.approx(cycle10.summary.tension_max)
    table = summary_table(cycle10)
    assert f"{cycle10.average_power / 1e3:.2f}" in table and "kW" in table


def test_the_summary_table_names_a_failed_start_as_such_not_as_another_optimum():
    # `awesopt cycle --wind 20` listed four failed starts as "another optimum at this speed"
    import dataclasses

    from stubs import FamilySolver

    from awesopt.cycle.serialization import summary_table

    best = FamilySolver().cold(10.0)
    other = FamilySolver().cold(11.0)
    failed = FamilySolver(fails=lambda w: True).cold(10.0)
    again = FamilySolver().cold(10.0)         # the same family and power: found twice
    best = dataclasses.replace(best, guess="stroke",
                               others={"side": other, "wide": failed, "seed 11 m/s": again})
    lines = summary_table(best).splitlines()
    assert any(ln.startswith("  the same optimum, again       seed 11 m/s: 10.00 kW")
               for ln in lines)
    assert any(ln.startswith("  another optimum at this speed   side: 11.00 kW")
               for ln in lines)
    assert any(ln.startswith("  another start, no optimum     wide: IPOPT did not converge")
               for ln in lines)
