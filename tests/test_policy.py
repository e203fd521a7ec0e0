"""The sweep's policy: one frozen record of its knobs, validated, placed on a grid, and part of
the store key as data."""

import dataclasses

import pytest
from stubs import CONFIG, FamilySolver

from awesopt.curve.policy import SweepPolicy, anchor_speeds, placed_starts
from awesopt.curve.store import fingerprint
from awesopt.curve.sweep import Sweep

GRID = [float(w) for w in range(1, 22)]


def test_the_default_starts_fall_on_the_anchors_in_order_of_priority():
    assert placed_starts(GRID, SweepPolicy()) == [("lemniscate", 10.0), ("stroke", 10.0),
                                                  ("lemniscate", 4.0), ("wide", 4.0),
                                                  ("side", 16.0), ("circle", 7.0)]
    # a short grid keeps one anchor (the others fall within anchor_gap of it) and its starts
    assert anchor_speeds([9.5, 10.0, 10.5]) == {10.0: 10.0}
    assert placed_starts([9.5, 10.0, 10.5], SweepPolicy()) == [("lemniscate", 10.0),
                                                               ("stroke", 10.0)]
    # an anchor moves to the nearest feasible speed, the first of two equally near
    assert anchor_speeds([9.0, 11.0], SweepPolicy(anchors=(10.0,))) == {10.0: 9.0}


def test_starts_by_speed_name_their_anchor_and_a_bad_one_is_refused():
    policy = SweepPolicy(anchors=(10.0, 6.0)).with_starts_at([("circle", 6.0), ("wide", 10)])
    assert policy.starts == (("circle", 1), ("wide", 0))
    with pytest.raises(ValueError, match=r"start \('circle', 7 m/s\): not at an anchor \(10, 6 m/s\)"):
        SweepPolicy(anchors=(10.0, 6.0)).with_starts_at([("circle", 7.0)])
    with pytest.raises(ValueError, match="guess 'spiral': expected one of"):
        SweepPolicy(starts=(("spiral", 0),))


def test_the_policy_is_frozen_and_goes_into_the_store_key():
    policy = SweepPolicy()
    with pytest.raises(dataclasses.FrozenInstanceError):
        policy.improvement = 0.0
    speeds = [9.5, 10.0, 10.5]
    keys = {fingerprint(CONFIG, Sweep(CONFIG, speeds, p).plan) for p in (
        policy, SweepPolicy(), dataclasses.replace(policy, consistency_iterations=151),
        dataclasses.replace(policy, improvement=2e-3))}
    assert len(keys) == 3                  # equal policies, one key; each change, its own
    plan = Sweep(CONFIG, speeds, policy).plan
    # without a base the base's knobs decide nothing, and are left out of the key (a cold
    # sweep's store stays valid when they change); from a base every knob is in it
    mine = {k: v for k, v in dataclasses.asdict(policy).items() if not k.startswith("base_")}
    assert plan["policy"] == mine and len(mine) == len(dataclasses.asdict(policy)) - 3
    assert fingerprint(CONFIG, plan) == fingerprint(CONFIG, Sweep(
        CONFIG, speeds, dataclasses.replace(policy, base_margin=0.01)).plan)
    base = {10.0: FamilySolver().cold(10.0)}
    from_base = [Sweep(CONFIG, speeds, p, base=base).plan for p in (
        policy, dataclasses.replace(policy, base_margin=0.01))]
    assert from_base[0]["policy"] == dataclasses.asdict(policy)
    assert fingerprint(CONFIG, from_base[0]) != fingerprint(CONFIG, from_base[1])
    assert plan["starts"] == [["lemniscate", 10.0], ["stroke", 10.0]]
