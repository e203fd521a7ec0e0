"""The quasi-steady assessment (awesopt.energy.quasi_steady): its curve is the model's optima, its
yield the AEP of that curve by the same integral as any curve's, and where no yield exists it
says why; labelled an estimate in every row."""

import numpy as np
import pytest

from awesopt import load_preset
from awesopt.energy import wind_resource as wr
from awesopt.energy.aep import energy_yield
from awesopt.energy.quasi_steady import MODEL, assess_quasi_steady
from awesopt.qsm.cycle import optimal_curve

AP2 = load_preset("ap2")


def test_the_yield_is_the_aep_of_the_models_own_optima_and_beyond_the_envelope_no_cycle():
    speeds = [8.0, 10.0, 12.0, 30.0]
    classes = [wr.iec_class("I"), wr.iec_class("II")]
    result = assess_quasi_steady(AP2, classes, speeds, rated_power=20e3)
    direct = optimal_curve(AP2.system, speeds)                     # the model, called itself
    w, p = result.curve()
    np.testing.assert_array_equal(w, [8.0, 10.0, 12.0])             # 30 m/s: above 21.33 m/s
    np.testing.assert_allclose(p, [c.average_power for c in direct[:3]], rtol=1e-12)
    for y, resource in zip(result.yields, classes):
        same = energy_yield(w, p, resource, 20e3)
        assert y.annual_energy == pytest.approx(same.annual_energy, rel=1e-12)
        assert y.capacity_factor == pytest.approx(same.annual_energy / (8760 * 3600 * 20e3))
    rows = result.rows()
    assert [r["model"] for r in rows] == [MODEL] * 4 and MODEL == "quasi-steady"
    assert [r["status"] for r in rows] == ["estimated"] * 3 + ["infeasible"]
    assert "feasible only up to w_ref = 21.33 m/s" in rows[-1]["reason"]
    assert np.isnan(rows[-1]["altitude_m"]) and result.problem is None
    net_from, (peak_w, peak), last = result.headline()
    assert (net_from, peak_w, peak, last) == (8.0, 10.0, p[1], 12.0)    # p: 10.6, 12.6, 12.4 kW


def test_fewer_than_two_cycles_is_a_named_problem_not_a_number():
    none = assess_quasi_steady(AP2, [wr.iec_class("I")], [30.0, 40.0])
    assert none.problem == ("the quasi-steady model has a cycle at 0 of 2 wind speeds: at least "
                            "two are needed for an energy yield") and none.yields == []
    one = assess_quasi_steady(AP2, [wr.iec_class("I")], [1.0, 1.5])      # 1 m/s: no cycle
    assert one.problem.startswith("the quasi-steady model has a cycle at 1 of 2 wind speeds")
