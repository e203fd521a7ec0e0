"""The rules that decide the curve (awesopt.curve.candidates) and the one rule of which optimum is
better (awesopt.cycle.ranking), which the starts at one speed (awesopt.cycle.multistart) follow
too: each on candidates whose answer is worked out by hand."""

import dataclasses

import pytest
from stubs import FamilySolver

from awesopt.curve.candidates import (
    Cost,
    best_of,
    continues,
    curve_reading,
    jumped,
    outcome_of,
    runners_up,
    same_optimum,
    without_cycle,
)
from awesopt.curve.policy import SweepPolicy
from awesopt.curve.power_curve import Provenance
from awesopt.cycle.multistart import BETTER, best_start
from awesopt.cycle.ranking import best_index, rank, replaces
from awesopt.cycle.result import cycle_digest

POLICY = SweepPolicy()            # improvement 1e-3, branch_margin 0.02, max_branches 2, jump 3 %


def _outcome(wind=10.0, family="A", factor=1.0, fails=False, unverified=False, start=None,
             via=()):
    """A candidate from the stand-in: power 1000 w factor [W] in ``family`` (C: another tether
    range, so another family by its features), warm from ``start`` where given."""
    solver = FamilySolver(factor=lambda f, w: factor, cold=lambda g, w: family,
                          fails=lambda w: fails, unverified=lambda w: unverified)
    result = solver.cold(wind) if start is None else solver.warm(wind, start.cycle)
    origin = None if start is None else start.point.wind_speed_reference
    digest = None if start is None else cycle_digest(start.cycle)
    provenance = Provenance("continuation" if start else "search", "warm" if start else "cold",
                            origin, digest, tuple(via), family)
    return outcome_of(wind, result, provenance, Cost())


def test_one_rule_ranks_verified_over_converged_over_failed_and_asks_for_a_margin_of_power():
    assert [rank(s) for s in ("verified", "unverified", "failed", "infeasible")] == [2, 1, 0, 0]
    assert replaces(2, 1.0, 1, 5.0, 1e-3)                   # verified beats more power unverified
    assert not replaces(1, 9.0, 2, 5.0, 1e-3)
    assert replaces(2, 1001.1, 2, 1000.0, 1e-3)             # 0.11 % more: replaces
    assert not replaces(2, 1000.9, 2, 1000.0, 1e-3)         # 0.09 % more: the first stays
    assert replaces(1, 1001.1, 1, 1000.0, 1e-3)             # converged ones by power too
    assert not replaces(0, 9.0, 0, 1.0, 1e-3)               # failed ones never: the first stays
    assert replaces(2, -998.9, 2, -1000.0, 1e-3)            # the margin of |P|: 1 W here
    assert not replaces(2, -999.0, 2, -1000.0, 1e-3)
    assert best_index([2, 2, 2], [1000.0, 1000.5, 1002.0], 1e-3) == 2
    assert best_index([2, 2, 2], [1000.0, 1002.0, 1002.5], 1e-3) == 1   # within 1e-3 of the best
    assert best_index([0, 1, 2, 1], [0.0, 9.0, 1.0, 99.0], 1e-3) == 2


def test_best_of_the_curve_and_best_start_of_one_speed_pick_by_the_same_rule():
    assert POLICY.improvement == BETTER == 1e-3
    factors = {"lemniscate": 1.0, "circle": 1.0009, "wide": 1.0021, "stroke": 1.0015}
    stub = FamilySolver(factor=lambda f, w: factors[f], cold=lambda g, w: stub.current)
    order = ["lemniscate", "circle", "wide", "stroke"]
    results = []
    for name in order:
        stub.current = name
        results.append(stub.cold(10.0))
    outcomes = [outcome_of(10.0, r, Provenance("search", "cold", family=r.message), Cost())
                for r in results]
    by_curve = best_of(outcomes, POLICY)
    assert by_curve.point.power == pytest.approx(10021.0)       # wide: 0.21 % over the first

    class Named(FamilySolver):
        def cold(self, wind, guess=None):
            self.current = next(n for n in order if n not in self.done)
            self.done.append(self.current)
            return super().cold(wind, guess)

    named = Named(factor=lambda f, w: factors[f], cold=lambda g, w: named.current)
    named.done = []
    by_start = best_start(named, 10.0, order)
    assert by_start.guess == "wide" and by_start.average_power == by_curve.point.power


def test_best_of_keeps_the_first_of_equals_and_prefers_a_verified_candidate():
    first, second = _outcome(factor=1.0), _outcome(factor=1.0005)
    assert best_of([first, second], POLICY) is first                 # 0.05 %: not better
    assert best_of([first, _outcome(factor=1.002)], POLICY) is not first
    unverified = _outcome(factor=1.5, unverified=True)
    failed = _outcome(fails=True)
    assert best_of([unverified, first], POLICY) is first
    assert best_of([failed, unverified], POLICY) is unverified
    assert best_of([failed], POLICY) is failed and not failed.converged and failed.rank == 0


def test_runners_up_are_other_optima_within_the_branch_margin_best_first():
    best = _outcome(factor=1.0)
    near_c = _outcome(family="C", factor=0.985)                 # 1.5 % below, another family
    far_c = _outcome(family="C", factor=0.97)                    # 3 % below: beyond the margin
    same = _outcome(factor=1.0)                                  # the same optimum again
    assert same_optimum(best, same) and not same_optimum(best, near_c)
    assert runners_up(best, [best, far_c, same, near_c], POLICY) == [near_c]
    assert runners_up(best, [best, near_c], dataclasses.replace(POLICY, max_branches=1)) == []
    assert runners_up(best, [best, _outcome(family="C", unverified=True)], POLICY) == []


def test_a_jump_is_a_step_up_into_another_family_more_than_jump_drop_below_what_was_expected():
    start = _outcome(wind=10.0, factor=1.0)                       # 10 kW
    # family C at 11 m/s with 11 kW x factor: 9.6 kW is 4 % below the start's 10 kW
    lower_c = _outcome(wind=11.0, family="C", factor=9600 / 11000)
    assert jumped(start.cycle, lower_c.cycle, POLICY)
    slightly_c = _outcome(wind=11.0, family="C", factor=9800 / 11000)    # 2 % below: no jump
    assert not jumped(start.cycle, slightly_c.cycle, POLICY)
    same_family = _outcome(wind=11.0, family="A", factor=9000 / 11000)   # 10 % below, same family
    assert not jumped(start.cycle, same_family.cycle, POLICY)
    down = _outcome(wind=9.0, family="C", factor=0.5)                    # steps down never jump
    assert not jumped(start.cycle, down.cycle, POLICY)
    # where the curve around 11 m/s reads 9.7 kW, 9.6 kW is 1 % below the reading: no jump
    points = [_outcome(wind=w, factor=f).point for w, f in ((10.0, 1.0), (12.0, 0.75),
                                                             (13.0, 0.7))]
    reading = curve_reading(points)
    assert float(reading(11.0)) < 9600 / (1 - POLICY.jump_drop)
    assert not jumped(start.cycle, lower_c.cycle, POLICY, reading)


def test_a_plain_step_continues_its_start_and_a_subdivided_one_does_not():
    point = _outcome(wind=10.0)
    plain = _outcome(wind=11.0, start=point)
    assert continues(plain, point, POLICY)
    routed = _outcome(wind=11.0, start=point, via=(10.5,))
    assert not continues(routed, point, POLICY)
    other = _outcome(wind=11.0, start=_outcome(wind=10.0, family="B"))
    assert not continues(other, point, POLICY)                    # from another cycle
    # a plain step from the point that landed in family C, half the power: a jump
    jump = _outcome(wind=11.0, family="C", factor=0.5)
    jump = dataclasses.replace(jump, point=dataclasses.replace(
        jump.point, provenance=plain.point.provenance))
    assert jump.point.provenance.origin_cycle == cycle_digest(point.cycle)
    assert not continues(jump, point, POLICY)                     # a jump is no plain step


def test_a_point_without_a_cycle_is_named_with_its_reason():
    skipped = without_cycle(7.0, "failed", "not attempted", Provenance("skipped", "none"))
    assert skipped.point.status == "failed" and skipped.point.reason == "not attempted"
    assert skipped.rank == 0 and not skipped.converged and skipped.point.power != skipped.point.power
    failed = _outcome(wind=15.0, fails=True)               # the stand-in proves infeasibility >= 14
    assert failed.point.status == "infeasible" and "no periodic cycle" in failed.point.reason
