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
