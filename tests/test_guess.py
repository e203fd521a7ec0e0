"""The generated initial guess (guess.py): a closed pattern on the tether sphere, with or without
a reel-out stroke."""

import dataclasses

import numpy as np
import pytest

from awesopt import load_preset
from awesopt.model.variables import STATES
from awesopt.ocp.guess import generate

CONFIG = load_preset("ap2")
I = {name: i for i, name in enumerate(STATES)}


@pytest.mark.parametrize("shape", ["lemniscate", "circle"])
@pytest.mark.parametrize("stroke", [0.0, 260.0])
def test_the_guess_satisfies_the_consistency_conditions_and_closes(shape, stroke):
    numerics = dataclasses.replace(CONFIG.numerics, guess_shape=shape, guess_stroke=stroke,
                                   guess_tether_length=440.0)
    tau = np.linspace(0.0, 1.0, 161)
    g = generate(CONFIG.system, numerics, 12.0, tau)
    x = g.states
    p, v = x[:, 0:3], x[:, 3:6]
    length, speed = x[:, I["tether_length"]], x[:, I["reel_speed"]]
    # eq. 23k along the whole guess: |p| = l and p . v = l dl/dt
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), length, rtol=1e-12)
    np.testing.assert_allclose(np.sum(p * v, axis=1), length * speed, atol=1e-6 * 440.0 * 30.0)
    # periodic: the last sample is the first
    np.testing.assert_allclose(x[-1], x[0], atol=1e-6)
    # the stroke: l from 440 m up to 440 + stroke at mid-period and back; reel speed dl/dt
    assert length.min() == pytest.approx(440.0) and length.max() == pytest.approx(440.0 + stroke)
    assert length[80] == pytest.approx(440.0 + stroke)
    dl_dt = np.gradient(length, tau * g.period)
    np.testing.assert_allclose(speed[1:-1], dl_dt[1:-1], atol=0.01 * (1 + stroke / g.period * 4))
    dv_dt = np.gradient(speed, tau * g.period)
    np.testing.assert_allclose(x[1:-1, I["reel_acceleration"]], dv_dt[1:-1],
                               atol=0.01 * (1 + stroke / g.period**2 * 40))
    # reel-out (dl/dt > 0) over the first half of the period exactly
    assert np.all(speed[1:80] > 0) == (stroke > 0) and np.all(speed[81:-1] < 0) == (stroke > 0)
    # the attitude is a rotation
    R = x[:, 6:15].reshape(-1, 3, 3)
    np.testing.assert_allclose(np.einsum("nji,njk->nik", R, R), np.broadcast_to(np.eye(3), R.shape),
                               atol=1e-9)


def test_the_pattern_centre_moves_to_the_guess_azimuth():
    # the azimuth atan2(p_y, p_x) of a circle of half-width a about a0 spans a0 - a to a0 + a
    tau = np.linspace(0.0, 1.0, 401)
    for a0 in (0.0, 0.78, -0.5):
        numerics = dataclasses.replace(CONFIG.numerics, guess_shape="circle", guess_azimuth=a0,
                                       guess_azimuth_amplitude=0.3)
        p = generate(CONFIG.system, numerics, 15.0, tau).states[:, 0:3]
        azimuth = np.arctan2(p[:, 1], p[:, 0])
        assert azimuth.min() == pytest.approx(a0 - 0.3, abs=1e-4)
        assert azimuth.max() == pytest.approx(a0 + 0.3, abs=1e-4)
        np.testing.assert_allclose(np.linalg.norm(p, axis=1), numerics.guess_tether_length,
                                   rtol=1e-12)
