"""Family features of optima: strokes, winding number, and the cycle digest."""

import math

import numpy as np
import pytest

from awesopt.config import Numerics, replace
from awesopt.cycle.families import Features, reel_out_strokes, winding_number
from awesopt.cycle.result import cycle_digest
from awesopt.cycle.serialization import load_cycle, save_cycle
from awesopt.ocp.guess import generate

from stubs import CONFIG, FamilySolver


def pattern(shape, loops=1.0):
    numerics = replace(CONFIG, numerics={"guess_shape": shape}).numerics
    tau = np.linspace(0.0, loops, int(400 * loops) + 1)
    return generate(CONFIG.system, numerics, 10.0, tau).states[:, 0:3]


def test_a_lemniscate_winds_zero_times_and_a_circle_once():
    assert winding_number(pattern("lemniscate")) == 0
    assert abs(winding_number(pattern("circle"))) == 1
    # twice around the same circle: twice the winding number, same sign
    assert winding_number(pattern("circle", 2.0)) == 2 * winding_number(pattern("circle"))


def test_the_winding_sign_follows_the_direction_of_flight():
    circle = pattern("circle")
    assert winding_number(circle[::-1]) == -winding_number(circle)


def test_a_hand_made_circle_seen_from_the_ground_station():
    # a circle of 10 deg radius around the direction 30 deg up, downwind (north, z down)
    t = np.linspace(0, 2 * math.pi, 200)
    elevation = math.radians(30) + math.radians(10) * np.cos(t)
    azimuth = math.radians(10) * np.sin(t)
    r = 400.0
    p = r * np.column_stack([np.cos(elevation) * np.cos(azimuth), np.cos(elevation) * np.sin(azimuth),
                             -np.sin(elevation)])
    assert abs(winding_number(p)) == 1


def test_reel_out_strokes_on_a_closed_cycle():
    assert reel_out_strokes(np.array([-1.0, 1.0, 2.0, -1.0, 1.0, -1.0])) == 2
    # a run across the end of the period is one stroke
    assert reel_out_strokes(np.array([1.0, -1.0, -2.0, 1.0])) == 1
    assert reel_out_strokes(np.array([1.0, 2.0])) == 1
    assert reel_out_strokes(np.array([-1.0, -2.0])) == 0


def test_same_family_needs_the_same_integers_and_a_close_stroke():
    a = Features(9000.0, 64.0, 446.0, 700.0, 1, 0)
    assert a.same_family(Features(9100.0, 62.0, 470.0, 690.0, 1, 0))
    assert not a.same_family(Features(9000.0, 64.0, 571.0, 700.0, 1, 0))    # another stroke
    assert not a.same_family(Features(9000.0, 64.0, 446.0, 700.0, 2, 0))
    assert not a.same_family(Features(9000.0, 64.0, 446.0, 700.0, 1, 1))
    assert a.describe() == "lemniscate, 1 stroke, tether 446-700 m, period 64.0 s"
    assert Features(1.0, 30.0, 1.0, 2.0, 3, -2).pattern == "2 loops cw"


def test_the_cycle_digest_survives_the_disk_and_tells_solves_apart(tmp_path):
    stub = FamilySolver()
    cycle = stub.cold(10.0)
    save_cycle(cycle, tmp_path)
    assert cycle_digest(load_cycle(tmp_path)) == cycle_digest(cycle)
    assert cycle_digest(stub.cold(10.5)) != cycle_digest(cycle)
    assert Numerics().guess_shape == "lemniscate"


@pytest.mark.slow
def test_the_family_search_finds_two_families_at_4_m_s_on_a_coarse_grid():
    # measured on 20 x 3: the lemniscate guess gives a 3-stroke lemniscate (2.55 kW, period 29 s),
    # the circle guess a 2-stroke single loop (2.60 kW, period 25 s); both verified. (With the
    # 10 N tension floor of the preset before, the loop had 1 stroke, period 23 s, 2.60 kW.)
    from awesopt.curve.sweep import SweepPolicy, sweep

    coarse = replace(CONFIG, numerics={"intervals": 20, "degree": 3})
    curve = sweep(coarse, [4.0], policy=SweepPolicy(anchors=(4,), starts=(('lemniscate', 0), ('circle', 0))),
                  workers=2)                            # the two starts side by side
    rows = {row.guess: row for row in curve.meta.families}
    assert rows["lemniscate"].status == rows["circle"].status == "verified"
    assert (rows["lemniscate"].strokes, rows["lemniscate"].winding) == (3, 0)
    assert rows["circle"].strokes == 2 and abs(rows["circle"].winding) == 1
    assert rows["circle"].average_power_electrical == pytest.approx(2604, rel=0.01)
    # the curve follows the better one and names the other
    point = curve.points[0]
    assert point.provenance.family == "circle at 4 m/s"
    assert point.alternative.family == "lemniscate at 4 m/s"
