"""The one declaration of the model's vectors (variables.py): layout, blocks, scales, bounds."""

import casadi as ca
import numpy as np
import pytest

from awesopt import load_preset
from awesopt.model.dynamics import rotation_matrix, state_vector
from awesopt.model.variables import (
    ALGEBRAIC,
    CONTROLS,
    FICTITIOUS,
    OUTPUTS,
    ROTATION_ENTRY_BOUND,
    STATES,
    Group,
    Variable,
)

AP2 = load_preset("ap2")


def test_the_state_vector_layout():
    assert len(STATES) == 24 and len(ALGEBRAIC) == 1 and len(CONTROLS) == 4
    assert len(FICTITIOUS) == 6 and len(OUTPUTS) == 13
    blocks = {b: STATES.block(b) for b in ("position", "velocity", "attitude", "body_rates",
                                          "reel", "deflections")}
    assert [(s.start, s.stop) for s in blocks.values()] == [(0, 3), (3, 6), (6, 15), (15, 18),
                                                           (18, 21), (21, 24)]
    assert STATES.names[blocks["attitude"]] == tuple(f"R_{i}{j}" for i in (1, 2, 3)
                                                    for j in (1, 2, 3))
    assert list(STATES) == list(STATES.names) and STATES["reel_speed"].unit == "m/s"


def test_R_is_stored_row_by_row():
    R = np.arange(9.0).reshape(3, 3)
    x = state_vector([1.0, 2.0, 3.0], [0.0, 0.0, 0.0], R)
    assert x[STATES.index("R_12")] == R[0, 1] and x[STATES.index("R_31")] == R[2, 0]
    np.testing.assert_array_equal(np.asarray(rotation_matrix(ca.DM(x))), R)


def test_scales_and_bounds_resolve_their_sources():
    numerics, env = AP2.numerics, AP2.system.envelope
    scale = STATES.scales(numerics)
    assert scale[STATES.index("p_x")] == numerics.guess_tether_length
    assert scale[STATES.index("tether_length")] == numerics.guess_tether_length
    assert scale[STATES.index("v_y")] == 30.0 and scale[STATES.index("aileron")] == 0.3
    lo, hi = STATES.bounds(env)
    i = STATES.index("p_z")                               # down: altitude bounds negated
    assert (lo[i], hi[i]) == (-env.altitude_max, -env.altitude_min)
    assert (lo[0], hi[0]) == (-np.inf, np.inf)            # p_x is free
    j = STATES.index("R_23")
    assert (lo[j], hi[j]) == (-ROTATION_ENTRY_BOUND, ROTATION_ENTRY_BOUND)
    k = OUTPUTS.index("speed")
    assert OUTPUTS.bounds(env)[0][k] == 0.0 and OUTPUTS.bounds(env)[1][k] == env.speed_max
    _, u_hi = CONTROLS.bounds(env)
    assert u_hi[CONTROLS.index("reel_jerk")] == env.reel_jerk_max


def test_stack_places_parts_by_block_or_name_and_refuses_gaps_and_repeats():
    parts = {"deflections": [7.0, 8.0, 9.0], "position": [1.0, 2.0, 3.0],
             "velocity": [4.0, 5.0, 6.0], "attitude": np.eye(3).ravel(),
             "body_rates": [0.1, 0.2, 0.3], "tether_length": 400.0, "reel_speed": 2.0,
             "reel_acceleration": 0.5}
    x = STATES.stack(parts)
    assert x[STATES.index("rudder")] == 9.0 and x[STATES.index("reel_speed")] == 2.0
    assert x[STATES.index("p_y")] == 2.0 and x.shape == (24,)
    symbolic = STATES.stack(parts, ca.vertcat)
    np.testing.assert_array_equal(np.asarray(ca.DM(symbolic)).ravel(), x)
    with pytest.raises(ValueError, match="missing"):
        STATES.stack({k: v for k, v in parts.items() if k != "position"})
    with pytest.raises(ValueError, match="given twice"):
        STATES.stack({**parts, "reel": [1.0, 2.0, 3.0]})
    with pytest.raises(KeyError, match="neither"):
        STATES.stack({**parts, "wing": 1.0})


def test_a_block_must_be_contiguous():
    with pytest.raises(ValueError, match="not contiguous"):
        Group(Variable("m", "a", "a", "one"), Variable("m", "b", "b", "two"),
              Variable("m", "c", "c", "one"))
