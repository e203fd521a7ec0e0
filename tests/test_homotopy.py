"""The homotopy (homotopy.py): its steps, the continuation speeds of a cold start, and the
generated guess as an NLP point."""

import numpy as np
import pytest

from awesopt import load_preset
from awesopt.config import replace
from awesopt.model.dynamics import TetheredAircraft
from awesopt.model.variables import STATES
from awesopt.ocp import homotopy
from awesopt.ocp.transcription import TRACKED_STATES, PeriodicOCP

N, D = 4, 2
AP2 = replace(load_preset("ap2"), numerics={"intervals": N, "degree": D})


def test_the_steps_move_from_tracking_with_fictitious_forces_to_power_without():
    assert (homotopy.TRACK.relaxation, homotopy.TRACK.power_weight) == (1.0, 0.0)
    assert (homotopy.POWER.relaxation, homotopy.POWER.power_weight) == (0.0, 1.0)
    assert [s.name for s in homotopy.LADDER] == ["release", "free", "power"]
    assert [s.relaxation for s in homotopy.LADDER] == [0.5, 0.0, 0.0]


@pytest.mark.parametrize("wind, speeds", [(10.0, [10.0]), (13.0, [13.0]), (14.0, [13.0, 14.0]),
                                          (16.0, [13.0, 14.5, 16.0]),
                                          (19.0, [13.0, 15.0, 17.0, 19.0])])
def test_continuation_speeds_end_exactly_at_the_target_in_steps_of_at_most_2(wind, speeds):
    assert homotopy.continuation_speeds(wind) == pytest.approx(speeds)


def test_the_continuation_starts_at_the_same_wind_at_the_guess_altitude_on_any_site():
    from awesopt.config import replace

    h = homotopy.guess_altitude(AP2.numerics)
    assert h == pytest.approx(420.0 * np.sin(0.45))                        # 182.6 m
    assert homotopy.continuation_start(AP2.system.site, h) == 13.0          # exactly: tuned there
    # the log law from 100 m over the same roughness: 13 ln(1000) / ln(100) at any altitude
    at_100 = replace(AP2, site={"reference_height": 100.0}).system.site
    for altitude in (h, 50.0, 400.0):
        assert homotopy.continuation_start(at_100, altitude) == pytest.approx(19.5, rel=1e-12)
    # a power law (exponent 0.143) from 10 m: 13 ln(h / 0.1) / ln(100) / (h / 10)^0.143
    power = replace(AP2, site={"wind_profile": "power", "shear_exponent": 0.143}).system.site
    expected = 13.0 * np.log(h / 0.1) / np.log(100.0) / (h / 10.0) ** 0.143   # 13.99 m/s
    assert homotopy.continuation_start(power, h) == pytest.approx(expected, abs=1e-9)
    assert 13.9 < expected < 14.1
    # a site's 15 m/s at 100 m is the AP2's 10 m/s at 10 m: solved directly, no continuation
    assert homotopy.continuation_speeds(15.0, homotopy.continuation_start(at_100, h)) == [15.0]


def test_the_initial_point_is_the_guess_at_the_collocation_points():
    ocp = PeriodicOCP(TetheredAircraft(AP2.system), AP2.numerics)
    w0, reference = homotopy.initial_point(ocp, 10.0)
    blocks = ocp.unpack(w0)
    assert reference.shape == (len(TRACKED_STATES), N * D)
    np.testing.assert_allclose(reference, blocks.XC[ocp.tracked], rtol=1e-12)
    length = blocks.XC[STATES.index("tether_length")]
    np.testing.assert_allclose(length, AP2.numerics.guess_tether_length)   # no stroke
    # lambda solves eq. 4b at each point: the guess's tension is positive (the tether pulls)
    assert np.all(blocks.ZC > 0)
    assert np.all(blocks.U == 0.0) and np.all(blocks.F == 0.0)
    assert 5.0 < blocks.T < 60.0
