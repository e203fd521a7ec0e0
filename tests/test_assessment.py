"""The study's computation (assessment.py) on the stand-in's power curve: no optimisation."""

import numpy as np
import pytest

from awesopt.energy import wind_resource as wr
from awesopt.energy.aep import energy_yield
from awesopt.energy.assessment import yields_of

from stubs import STUDY_SPEEDS, stub_study


def test_the_yields_are_those_of_the_verified_curve():
    study = stub_study()
    w, p = study.power_curve.verified_curve()
    np.testing.assert_allclose(w, STUDY_SPEEDS)
    np.testing.assert_allclose(p, 1000.0 * np.array(STUDY_SPEEDS))    # the stand-in's power
    direct = energy_yield(w, p, wr.iec_class("I")).annual_energy
    assert study.yields[0].annual_energy == pytest.approx(direct, rel=1e-12)
    assert study.problem is None
    summary = study.summary()
    assert summary.rated_power == pytest.approx(12000.0)
    assert summary.power_at_10_m_s == pytest.approx(10000.0)
    assert summary.points["verified"] == 4
    record = summary.to_json()                          # summary.json, units in the key names
    assert record["rated_power_W"] == summary.rated_power
    assert record["power_at_10_m_s_W"] == summary.power_at_10_m_s
    assert record["points"] == {**summary.points}
    assert len(record["point_records"]) == len(study.power_curve.points)


def test_too_few_verified_points_is_named_not_a_number():
    study = stub_study(fails=lambda w: w > 10, speeds=[10.0, 11.0])
    assert study.yields == []
    assert study.problem.startswith("1 of 2 wind speeds gave a verified cycle")
    with pytest.raises(ValueError, match="1 verified points"):
        yields_of(study.power_curve, [wr.iec_class("I")])
