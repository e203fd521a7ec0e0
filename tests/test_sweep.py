"""The sweep's phases (search, continuation, consistency) on stand-in solvers with known families
of optima, and on the real solver on a coarse grid."""

import math

import numpy as np
import pytest

from awesopt.curve.policy import SweepPolicy, anchor_speeds
from awesopt.curve.power_curve import Alternative
from awesopt.curve.sweep import sweep

CONTINUATION_ITERATIONS = SweepPolicy().continuation_iterations
IMPROVEMENT = SweepPolicy().improvement

from stubs import CONFIG, FamilySolver


def b_better_from(speed, margin=0.1):
    """Family B: ``margin`` above A from ``speed`` up, ``margin`` below it under ``speed``."""
    return lambda family, w: 1.0 if family == "A" else (1 + margin if w >= speed else 1 - margin)


def by_speed(curve):
    return {p.wind_speed_reference: p for p in curve.points}


def test_anchors_move_to_the_grid_and_keep_their_distance():
    assert anchor_speeds([9.5, 10.0, 10.5]) == {10.0: 10.0}
    assert anchor_speeds([float(w) for w in range(1, 22)]) == {10.0: 10.0, 4.0: 4.0, 16.0: 16.0,
                                                               7.0: 7.0}
    assert anchor_speeds([2.0, 3.0, 12.0], SweepPolicy(anchors=(10.0, 4.0))) == {10.0: 12.0, 4.0: 3.0}
    assert anchor_speeds([]) == {}


def test_the_curve_follows_the_better_family_where_they_cross_and_names_the_other():
    # the stroke guess (a circle) finds B at 10 m/s, 1 % below A there, but 1 % above it from 11 m/s: B
    # stays a branch of the continuation (within the branch margin) and wins from 11 m/s
    stub = FamilySolver(factor=b_better_from(11, 0.01),
                        cold=lambda g, w: "B" if g == "circle" else "A")
    curve = sweep(CONFIG, [8, 9, 10, 11, 12, 13], policy=SweepPolicy(anchors=(10,)), solver=stub)
    points = by_speed(curve)
    for w in (8, 9, 10):
        assert points[w].power == pytest.approx(1000 * w)
        assert points[w].provenance.family == "lemniscate at 10 m/s"
        assert points[w].alternative == Alternative("stroke at 10 m/s", pytest.approx(990 * w))
    for w in (11, 12, 13):
        assert points[w].power == pytest.approx(1010 * w)
        assert points[w].provenance.family == "stroke at 10 m/s"
        assert points[w].alternative == Alternative("lemniscate at 10 m/s",
                                                    pytest.approx(1000 * w))
    assert points[10].provenance.phase == "search" and points[10].provenance.start == "cold"
    assert points[12].provenance.phase == "continuation"
    assert points[12].provenance.origin == 11
    families = {row.family: row for row in curve.meta.families}
    assert families["stroke at 10 m/s"].curve_points == 3
    assert families["lemniscate at 10 m/s"].curve_points == 3
    assert set(curve.meta.phases_s) == {"search", "continuation", "consistency", "refinement"}


def test_a_family_far_below_the_best_is_not_followed():
    # B is 10 % below A at the anchor: outside the branch margin, so it is not continued
    stub = FamilySolver(factor=b_better_from(11), cold=lambda g, w: "B" if g == "circle" else "A")
    curve = sweep(CONFIG, [9, 10, 11, 12], policy=SweepPolicy(anchors=(10,)), solver=stub)
    assert all(p.provenance.family == "lemniscate at 10 m/s" for p in curve.points)
    assert not any(tag == "B" for _, tag in stub.calls)


def test_an_optimum_found_at_a_high_anchor_is_carried_down_to_where_it_stops_winning():
    # B exists only from a cold start at 16 m/s; the down pass carries it to 12 m/s, where it
    # stops being better (a warm start keeps its family whatever the speed)
    stub = FamilySolver(factor=b_better_from(12), cold=lambda g, w: "B" if w >= 16 else "A")
    speeds = [float(w) for w in range(4, 19)]
    curve = sweep(CONFIG, speeds, solver=stub)
    power = {p.wind_speed_reference: p.power for p in curve.points}
    assert power == pytest.approx({w: 1000 * w * (1.1 if w >= 12 else 1.0) for w in speeds})
    assert by_speed(curve)[17].provenance.family == "side at 16 m/s"


def test_a_failed_warm_step_is_subdivided_and_says_through_where():
    stub = FamilySolver(max_step=0.3)
    curve = sweep(CONFIG, [10, 10.5, 11], policy=SweepPolicy(anchors=(10,)), solver=stub)
    points = by_speed(curve)
    assert all(p.verified for p in curve.points)
    assert points[10.5].provenance.via == (10.25,)
    assert points[11].provenance.origin == 10.5 and points[11].provenance.via == (10.75,)
    assert "via 10.25 m/s" in points[10.5].source


def test_a_runner_up_branch_ends_where_its_step_fails_without_a_subdivision():
    # B is 1 % below A at the anchor, so the passes follow it as a branch; its step to 12 m/s
    # fails: the branch ends there (no midpoint, no B beyond), while A's chain goes on
    stub = FamilySolver(factor=b_better_from(14, 0.01),
                        cold=lambda g, w: "B" if g == "circle" else "A",
                        family_fails=lambda f, w: f == "B" and w == 12)
    curve = sweep(CONFIG, [10, 11, 12, 13], policy=SweepPolicy(anchors=(10,)), solver=stub)
    b_steps = sorted(w for w, tag in stub.calls if tag == "B")
    assert b_steps == [11, 12]                     # up from the anchor; not 11.5, 11.75 or 13
    assert all(p.verified and p.provenance.family == "lemniscate at 10 m/s"
               for p in curve.points)
    # the same failure on the curve's own chain is subdivided
    main = FamilySolver(family_fails=lambda f, w: f == "A" and w == 12)
    sweep(CONFIG, [10, 11, 12, 13], policy=SweepPolicy(anchors=(10,)), solver=main)
    assert 11.5 in {w for w, _ in main.calls}


def test_the_consistency_pass_skips_the_step_back_along_a_plain_step_even_into_another_family():
    # a step up of 0.5 m/s lands in family C (another tether range, the same power): a plain
    # step, not a jump. The warm start back from it would return to the point it came from, so
    # the consistency pass does not make it; no warm start at all is made from C's optima
    stub = FamilySolver(jump_beyond=0.3)
    curve = sweep(CONFIG, [10, 10.5, 11], policy=SweepPolicy(anchors=(10,), starts=(
        ("lemniscate", 0),)), solver=stub)
    points = by_speed(curve)
    assert points[10.5].provenance.via == () and points[10.5].power == pytest.approx(10500)
    assert [(w, tag) for w, tag in stub.calls if tag != "cold:lemniscate"] == \
        [(10.5, "A"), (11, "C")]


def test_a_jump_to_a_worse_family_is_avoided_by_smaller_steps():
    # a 0.5 m/s step up lands in family C, 20 % worse; a 0.25 m/s step stays in A
    factor = lambda f, w: 0.8 if f == "C" else 1.0  # noqa: E731
    stub = FamilySolver(factor=factor, jump_beyond=0.3)
    curve = sweep(CONFIG, [10, 10.5, 11], policy=SweepPolicy(anchors=(10,), starts=(('lemniscate', 0),)), solver=stub)
    points = by_speed(curve)
    assert points[10.5].power == pytest.approx(10500) and points[10.5].provenance.via == (10.25,)
    assert points[11].power == pytest.approx(11000)
    # a jump that loses less than the margin is accepted as it is
    mild = FamilySolver(factor=lambda f, w: 0.99 if f == "C" else 1.0, jump_beyond=0.3)
    curve = sweep(CONFIG, [10, 10.5], policy=SweepPolicy(anchors=(10,), starts=(('lemniscate', 0),)), solver=mild)
    assert by_speed(curve)[10.5].provenance.via == ()
    assert by_speed(curve)[10.5].power == pytest.approx(0.99 * 10500)


def test_unverified_optima_carry_the_chain_but_are_not_quoted():
    stub = FamilySolver(unverified=lambda w: w in (11, 11.5),
                        unverified_refined=lambda w: w in (11, 11.5))
    curve = sweep(CONFIG, [10, 10.5, 11, 11.5, 12, 12.5], policy=SweepPolicy(anchors=(10,)), solver=stub)
    points = by_speed(curve)
    assert points[11].status == points[11.5].status == "unverified"
    assert "re-simulated position deviates" in points[11].reason
    assert points[12].verified and points[12].provenance.origin == 11.5
    assert points[12.5].verified
    w, _ = curve.verified_curve()
    assert list(w) == [10, 10.5, 12, 12.5]


def test_points_the_grid_cannot_verify_are_solved_again_on_a_finer_one():
    # 11 and 11.5 m/s fail a check on the 30-interval grid, not on 45 intervals (1.5 x)
    stub = FamilySolver(unverified=lambda w: w in (11, 11.5))
    curve = sweep(CONFIG, [10, 10.5, 11, 11.5, 12], policy=SweepPolicy(anchors=(10,), starts=(('lemniscate', 0),)),
                  solver=stub)
    points = by_speed(curve)
    assert all(p.verified for p in curve.points)
    for w in (11, 11.5):
        assert points[w].provenance.phase == "refinement"
        assert points[w].provenance.intervals == 45
        assert "on 45 intervals" in points[w].source
    assert points[12].provenance.phase == "continuation"        # verified on the default grid
    refined = sorted(w for w, tag in stub.calls if tag.endswith("@45"))
    # at 11: its own optimum (from 10.5, a refined start is resampled) and the warm start from the
    # verified 10.5; at 11.5: its own optimum and the warm start from the refined 11
    assert refined == [11, 11, 11.5, 11.5]
    assert "refinement" in curve.meta.phases_s


def test_a_consistency_warm_start_stops_at_its_iteration_limit_and_is_not_subdivided():
    # B wins from 11 m/s, so the consistency pass warm-starts 10 m/s (A, the search's) from B's
    # optimum at 11; every warm start at 10 m/s needs 300 iterations, above the limit of 150
    stub = FamilySolver(factor=b_better_from(11, 0.01), slow=lambda w: w == 10,
                        cold=lambda g, w: "B" if g == "circle" else "A")
    curve = sweep(CONFIG, [10, 11, 12, 13], policy=SweepPolicy(anchors=(10,)), solver=stub)
    assert stub.limits.count((10, 150)) == 1              # stopped, and not retried
    assert {limit for w, limit in stub.limits if w != 10} == {CONTINUATION_ITERATIONS}
    assert {w for w, _ in stub.calls} == {10, 11, 12, 13}  # no midpoint: not subdivided
    point = by_speed(curve)[10]
    assert point.verified and point.provenance.phase == "search"


def test_a_continuation_step_stops_at_its_iteration_limit_and_is_subdivided():
    # every solve at 12 m/s needs 300 iterations, above the continuation's limit of 250; the
    # refinement, which has no such limit, then solves it
    stub = FamilySolver(slow=lambda w: w == 12)
    curve = sweep(CONFIG, [10, 11, 12], policy=SweepPolicy(anchors=(10,)), solver=stub)
    assert CONTINUATION_ITERATIONS == 250
    assert stub.limits.count((12, CONTINUATION_ITERATIONS)) == 3   # from 11, 11.5 and 11.75
    assert {11.5, 11.75} <= {w for w, _ in stub.calls}         # the step was halved twice
    assert (12, None) in stub.limits
    point = by_speed(curve)[12]
    assert point.verified and point.provenance.phase == "refinement"


def test_a_pass_stops_after_two_consecutive_failures_and_says_so():
    stub = FamilySolver(fails=lambda w: w >= 13)
    curve = sweep(CONFIG, [10, 11, 12, 13, 14, 15, 16], policy=SweepPolicy(anchors=(10,)), solver=stub)
    status = {p.wind_speed_reference: (p.status, p.reason) for p in curve.points}
    assert [status[w][0] for w in (10, 11, 12)] == ["verified"] * 3
    assert status[13][0] == "failed" and "Maximum_Iterations_Exceeded" in status[13][1]
    assert status[14][0] == "infeasible" and "no periodic cycle" in status[14][1]
    assert status[15][0] == "failed" and status[15][1].startswith("not attempted")
    assert 15 not in {w for w, _ in stub.calls} and 16 not in {w for w, _ in stub.calls}
    assert curve.cut_out == 12


def test_the_finished_curve_is_a_fixed_point_of_warm_starts_from_its_neighbours():
    factor = b_better_from(11, 0.01)
    stub = FamilySolver(factor=factor, cold=lambda g, w: "B" if g == "circle" else "A")
    curve = sweep(CONFIG, [8, 9, 10, 11, 12, 13], policy=SweepPolicy(anchors=(10,)), solver=stub)
    points = curve.points

    def family(p):       # the stand-in's family, read back from its power
        return "A" if p.power == pytest.approx(1000 * p.wind_speed_reference) else "B"

    for i, p in enumerate(points):
        for j in (i - 1, i + 1):
            if 0 <= j < len(points):
                # a warm start keeps the neighbour's family: its power at this speed
                from_neighbour = 1000 * p.wind_speed_reference * factor(family(points[j]),
                                                                        p.wind_speed_reference)
                assert from_neighbour <= p.power * (1 + 0.005)


@pytest.mark.parametrize("workers", [1, 2])
def test_the_same_curve_with_one_or_two_workers_and_a_rerun_solves_nothing(tmp_path, workers):
    log = tmp_path / "calls.txt"
    stub = FamilySolver(factor=b_better_from(9.5), cold=lambda g, w: "B" if g == "circle" else "A",
                        log=log)
    speeds = [8, 8.5, 9, 9.5, 10, 10.5, 11]
    reference = sweep(CONFIG, speeds, policy=SweepPolicy(anchors=(10,)), solver=FamilySolver(
        factor=b_better_from(9.5), cold=lambda g, w: "B" if g == "circle" else "A"))
    curve = sweep(CONFIG, speeds, policy=SweepPolicy(anchors=(10,)), store=tmp_path / "points", solver=stub,
                  workers=workers)
    assert [(p.status, p.power, p.source) for p in curve.points] == \
        [(p.status, p.power, p.source) for p in reference.points]
    assert len(log.read_text().splitlines()) > 0
    log.write_text("")
    again = sweep(CONFIG, speeds, policy=SweepPolicy(anchors=(10,)), store=tmp_path / "points", solver=stub,
                  workers=workers)
    assert log.read_text() == ""                    # resumed whole, in no process a solve
    assert [p.power for p in again.points] == [p.power for p in curve.points]


def test_a_candidate_must_beat_a_point_by_the_improvement_margin():
    # B is better than A by less than the margin: the curve keeps the chain's family
    factor = lambda f, w: 1.0 if f == "A" else 1.0 + 0.5 * IMPROVEMENT  # noqa: E731
    stub = FamilySolver(factor=factor, cold=lambda g, w: "B" if g == "circle" else "A")
    curve = sweep(CONFIG, [9, 10, 11], policy=SweepPolicy(anchors=(10,)), solver=stub)
    assert all(p.provenance.family == "lemniscate at 10 m/s" for p in curve.points)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="workers"):
        sweep(CONFIG, [10], workers=0, solver=FamilySolver())
    with pytest.raises(ValueError, match="guess 'spiral'"):
        sweep(CONFIG, [10], policy=SweepPolicy(starts=(("spiral", 0),)), solver=FamilySolver())


def test_speeds_above_the_envelope_are_classified_without_a_solve():
    stub = FamilySolver()
    curve = sweep(CONFIG, [20, 21, 22, 23], policy=SweepPolicy(anchors=(20,)), solver=stub)
    status = {p.wind_speed_reference: p.status for p in curve.points}
    assert status[22] == status[23] == "infeasible"
    assert by_speed(curve)[22].provenance.phase == "envelope"
    assert {w for w, _ in stub.calls} <= {20, 20.5, 21}       # 21 m/s through 20.5 (below)
    assert math.isnan(by_speed(curve)[23].power)
    assert np.isfinite(by_speed(curve)[21].power)



def test_a_step_up_that_ends_near_the_envelopes_wind_limit_goes_through_its_midpoint_first():
    # the AP2's proved limit is 21.33 m/s: the step 20 -> 21 m/s ends 0.33 m/s from it, closer
    # than it is long. It goes through 20.5 m/s first, and the direct step is never solved;
    # on that route the jump test is off: each leg lands in C, 20 % below A, and is kept
    policy = SweepPolicy(anchors=(20,), starts=(("lemniscate", 0),))
    stub = FamilySolver(factor=lambda f, w: 0.8 if f == "C" else 1.0, jump_beyond=0.3)
    points = by_speed(sweep(CONFIG, [20, 21], policy=policy, solver=stub))
    assert points[21].provenance.via == (20.5,)
    assert points[21].power == pytest.approx(0.8 * 21000)
    assert [(w, tag) for w, tag in stub.calls if w > 20] == [(20.5, "A"), (21, "C")]
    # far from the limit the same fall is a jump, retried through the midpoint and avoided
    stub = FamilySolver(factor=lambda f, w: 0.8 if f == "C" else 1.0, jump_beyond=0.3)
    points = by_speed(sweep(CONFIG, [18, 19], policy=SweepPolicy(
        anchors=(18,), starts=(("lemniscate", 0),)), solver=stub))
    assert points[19].power == pytest.approx(19000) and points[19].provenance.via != ()
    assert stub.calls[1] == (19, "A") and (18.5, "A") in stub.calls    # the direct step first
    # where the route through the midpoint fails (its leg subdivided in turn), the direct step
    # is solved
    stub = FamilySolver(fails=lambda w: w == 20.5)
    points = by_speed(sweep(CONFIG, [20, 21], policy=policy, solver=stub))
    assert points[21].verified and points[21].provenance.via == ()
    assert [w for w, _ in stub.calls if w > 20] == [20.5, 20.25, 20.5, 21]


# ---- the infill (an adaptive grid) -------------------------------------------------------------

def knee(f, w):
    """A curve 1000 w [W] up to 11.25 m/s, flat at 11.25 kW above: a knee between points."""
    return min(1.0, 11.25 / w)


def test_the_infill_solves_midpoints_where_the_curve_bends_from_both_neighbours(tmp_path):
    from awesopt.energy import wind_resource as wr
    from awesopt.energy.aep import annual_energy, relative_interval_errors

    errors = relative_interval_errors([wr.rayleigh(8.0)])
    stub = FamilySolver(factor=knee, log=tmp_path / "calls.txt")
    coarse = [4, 6, 8, 10, 12, 14, 16, 18]
    curve = sweep(CONFIG, coarse, policy=SweepPolicy(anchors=(10,)), solver=stub,
                  interval_errors=errors, store=tmp_path / "points")
    points = by_speed(curve)
    added = sorted(set(points) - set(coarse))
    # the straight parts need nothing; the knee's intervals are halved down to 0.5 m/s
    assert added == [9.0, 10.5, 11.0, 11.5]
    assert all(type(w) is float for w in points)
    for w in added:
        assert points[w].provenance.phase == "infill" and points[w].verified
        assert points[w].power == pytest.approx(1000 * w * knee("A", w))
    # one family: each midpoint is warm-started once, from the neighbour of more power
    warm = [w for w, tag in stub.calls if not tag.startswith("cold")]
    assert warm.count(11.0) == warm.count(10.5) == warm.count(9.0) == warm.count(11.5) == 1
    assert [points[w].provenance.origin for w in added] == [10.0, 11.0, 12.0, 12.0]
    assert curve.meta.adaptive and curve.meta.asked == tuple(float(w) for w in coarse)
    assert "infill" in curve.meta.phases_s
    # what is left is within the tolerance: the estimates of the intervals longer than the
    # finest step sum to less than it, and the AEP is that of the fine grid to 0.05 %
    w, p = curve.verified_curve()
    long = np.diff(w) > 0.5 + 1e-9
    assert np.sum(errors(w, p)[long]) < SweepPolicy().grid_tolerance
    # and the estimate is not below the error made: the kink between points is seen (two
    # cubics would agree there and miss it: measured 0.007 % estimated for 0.17 % made)
    fine = np.arange(4.0, 18.0 + 1e-9, 0.01)
    r = wr.rayleigh(8.0)
    truth = annual_energy(fine, [1000 * v * knee("A", v) for v in fine], r)
    assert abs(annual_energy(w, p, r) / truth - 1) < min(np.sum(errors(w, p)),
                                                         SweepPolicy().grid_tolerance)
    # a rerun with the store makes the same decisions and solves nothing
    (tmp_path / "calls.txt").write_text("")
    again = sweep(CONFIG, coarse, policy=SweepPolicy(anchors=(10,)), solver=stub,
                  interval_errors=errors, store=tmp_path / "points")
    assert (tmp_path / "calls.txt").read_text() == ""
    assert [(p.wind_speed_reference, p.power) for p in again.points] == \
        [(p.wind_speed_reference, p.power) for p in curve.points]


def test_an_infill_midpoint_between_two_families_starts_from_both():
    from awesopt.energy import wind_resource as wr
    from awesopt.energy.aep import relative_interval_errors

    # B (the stroke guess at 10 m/s) is 1 % better from 11 m/s: 10 and 12 m/s are of two
    # families, and the midpoint 11 m/s is solved from both; B's step wins
    factor = lambda f, w: knee(f, w) * b_better_from(11, 0.01)(f, w)  # noqa: E731
    stub = FamilySolver(factor=factor, cold=lambda g, w: "B" if g == "circle" else "A")
    curve = sweep(CONFIG, [8, 10, 12, 14], policy=SweepPolicy(anchors=(10,)), solver=stub,
                  interval_errors=relative_interval_errors([wr.rayleigh(8.0)]))
    points = by_speed(curve)
    assert points[10].provenance.family != points[12].provenance.family
    assert sorted(tag for w, tag in stub.calls if w == 11.0) == ["A", "B"]
    assert points[11.0].provenance.family == points[12].provenance.family
    assert points[11.0].power == pytest.approx(1000 * 11 * 1.01)


def test_without_an_error_estimate_the_grid_is_solved_exactly():
    stub = FamilySolver(factor=knee)
    curve = sweep(CONFIG, [8, 10, 12, 14], policy=SweepPolicy(anchors=(10,)), solver=stub)
    assert [p.wind_speed_reference for p in curve.points] == [8, 10, 12, 14]
    assert not curve.meta.adaptive and "infill" not in curve.meta.phases_s


def test_an_infill_midpoint_that_fails_stays_a_failed_point_and_the_aep_reads_across_it():
    from awesopt.energy import wind_resource as wr
    from awesopt.energy.aep import relative_interval_errors

    stub = FamilySolver(factor=knee, fails=lambda w: w == 11.0)
    curve = sweep(CONFIG, [8, 10, 12, 14], policy=SweepPolicy(anchors=(10,)), solver=stub,
                  interval_errors=relative_interval_errors([wr.rayleigh(8.0)]))
    points = by_speed(curve)
    # the start of more power (12 m/s) failed, so the other (10 m/s) was tried too: three
    # solves at 11 m/s from each (the step, and its retries after two halvings)
    assert [w for w, tag in stub.calls if tag == "A"].count(11.0) == 2 * 3
    assert points[11.0].status == "failed" and points[11.0].provenance.phase == "infill"
    assert 11.0 in curve.gaps
    assert 11.0 not in curve.verified_curve()[0]


def test_the_infill_makes_the_same_curve_with_two_workers(tmp_path):
    from awesopt.energy import wind_resource as wr
    from awesopt.energy.aep import relative_interval_errors

    errors = relative_interval_errors([wr.rayleigh(8.0)])
    curves = [sweep(CONFIG, [4, 6, 8, 10, 12, 14, 16, 18], policy=SweepPolicy(anchors=(10,)),
                    solver=FamilySolver(factor=knee), interval_errors=errors, workers=workers,
                    store=tmp_path / f"points-{workers}")
              for workers in (1, 2)]
    one, two = ([(p.wind_speed_reference, p.status, p.power, p.source) for p in c.points]
                for c in curves)
    assert one == two and len(one) == 12


def test_a_worker_the_continuation_leaves_idle_solves_infill_midpoints_ahead(tmp_path):
    from awesopt.energy import wind_resource as wr
    from awesopt.energy.aep import relative_interval_errors

    # the down pass's steps below 8 m/s are slow: the up pass (8 -> 18 m/s) ends first, and
    # its idle worker solves the midpoint 11 m/s of the knee ahead (between speeds both passes
    # reach), from 12 m/s, as the infill will ask for it; the infill takes that very solve, and
    # the curve is the one-worker curve
    errors = relative_interval_errors([wr.rayleigh(8.0)])
    speeds, policy = [4, 6, 8, 10, 12, 14, 16, 18], SweepPolicy(anchors=(8, 14))
    slow = lambda w0, w: 1.0 if w < 8 else 0.0  # noqa: E731
    log = tmp_path / "calls.txt"
    two = sweep(CONFIG, speeds, policy=policy, solver=FamilySolver(factor=knee, log=log,
                                                                    delay=slow),
                interval_errors=errors, workers=2)
    one = sweep(CONFIG, speeds, policy=policy, solver=FamilySolver(factor=knee),
                interval_errors=errors)
    assert ([(p.wind_speed_reference, p.status, p.power, p.source) for p in two.points]
            == [(p.wind_speed_reference, p.status, p.power, p.source) for p in one.points])
    calls = log.read_text().split()[::2]
    assert calls.count("11.0") == 1 and by_speed(two)[11].provenance.origin == 12
    assert calls.index("11.0") < calls.index("4.0")        # before the down pass's last step


def _base_cycles(speeds, family="B"):
    """A base case's verified cycles of ``family`` at ``speeds`` (the stand-in keeps a warm
    start's family by its message)."""
    cycles = {}
    for w in speeds:
        cycle = FamilySolver().cold(float(w))
        cycle.message = family
        cycles[float(w)] = cycle
    return cycles


#: From a base without the family search beside it (the route as it was before 0.14.0).
NO_SEARCH = SweepPolicy(base_search=False)


def test_a_curve_from_a_base_starts_every_speed_from_the_base_and_searches_nothing(tmp_path):
    # issue 22: a study case from its base case's cycles, each speed independent; the base's
    # family (B, 10 % above A) is kept, and no cold start runs
    stub = FamilySolver(factor=lambda f, w: 1.1 if f == "B" else 1.0)
    speeds = [8, 9, 10, 11, 12]
    curve = sweep(CONFIG, speeds, solver=stub, store=tmp_path / "points",
                  base=_base_cycles(speeds), policy=NO_SEARCH)
    assert not any(tag.startswith("cold") for _, tag in stub.calls)
    for p in curve.points:
        assert p.verified and p.power == pytest.approx(1100 * p.wind_speed_reference)
        assert p.provenance.phase == "base" and p.provenance.origin == p.wind_speed_reference
        assert p.provenance.family == f"the base case at {p.wind_speed_reference:g} m/s"
    assert set(curve.meta.phases_s) == {"base", "consistency", "refinement"}
    assert curve.meta.families == []
    # the base phase's solves are all: between two points from the base's neighbouring cycles
    # the consistency pass warm-starts nothing (the base's curve was its fixed point)
    assert sorted(stub.calls) == [(float(w), "B") for w in speeds]
    stub.calls.clear()                        # the base is part of the store's key: a rerun
    again = sweep(CONFIG, speeds, solver=stub, store=tmp_path / "points",
                  base=_base_cycles(speeds), policy=NO_SEARCH)
    assert stub.calls == [] and [p.power for p in again.points] == [p.power for p in curve.points]
    cold = sweep(CONFIG, speeds, solver=stub, store=tmp_path / "points", policy=NO_SEARCH)
    assert any(tag.startswith("cold") for _, tag in stub.calls)     # another key: solved
    assert cold.points[0].power == pytest.approx(8000)


def test_from_a_base_an_adaptive_grid_begins_with_the_bases_speeds_solved_from_the_base():
    # issue 22: the base's infill midpoints (here 9, 10.5, 11, 11.5 m/s) are solved in the
    # base phase, at once with the rest, each from the base's own cycle there; the case's infill
    # then has nothing left to add, where without them it adds exactly those
    from awesopt.energy import wind_resource as wr
    from awesopt.energy.aep import relative_interval_errors

    errors = relative_interval_errors([wr.rayleigh(8.0)])
    coarse = [4, 6, 8, 10, 12, 14, 16, 18]
    base = _base_cycles(coarse + [9.0, 10.5, 11.0, 11.5, 25.0])   # 25 m/s: beyond the grid
    stub = FamilySolver(factor=knee)
    curve = sweep(CONFIG, coarse, solver=stub, interval_errors=errors, base=base)
    points = by_speed(curve)
    assert sorted(points) == sorted(coarse + [9.0, 10.5, 11.0, 11.5])
    for w, p in points.items():
        assert p.verified and p.provenance.phase == "base" and p.provenance.origin == w
        assert p.power == pytest.approx(1000 * w * knee("B", w))
    assert curve.meta.asked == tuple(map(float, coarse))
    assert 25.0 not in {w for w, _ in stub.calls}
    stub = FamilySolver(factor=knee)
    alone = by_speed(sweep(CONFIG, coarse, solver=stub, interval_errors=errors,
                           base=_base_cycles(coarse)))
    assert sorted(set(alone) - set(coarse)) == [9.0, 10.5, 11.0, 11.5]
    assert all(alone[w].provenance.phase == "infill" for w in (9.0, 10.5, 11.0, 11.5))
    # the first round's midpoints (9 and 11 m/s) lie between points from the base's
    # neighbouring cycles, one family though each is named after its speed: each is solved
    # once, from the neighbour of more power (10.5 m/s, between 10 m/s and the infill's 11, is
    # solved from both)
    midpoints = [w for w, _ in stub.calls if w in (9.0, 10.5, 11.0, 11.5)]
    assert midpoints.count(9.0) == midpoints.count(11.0) == 1 and midpoints.count(10.5) == 2
    # a speed only the base brought is left out where its base solve fails: no repair, no
    # fallback search; here the infill asks for it again (and fails: every warm start at
    # 10.5 m/s runs past its limit), and the refinement solves it
    stub = FamilySolver(factor=knee, slow=lambda w: w == 10.5)
    curve = sweep(CONFIG, coarse, solver=stub, interval_errors=errors, base=base,
                  policy=NO_SEARCH)
    assert not any(tag.startswith("cold") for _, tag in stub.calls)
    assert "continuation" not in curve.meta.phases_s
    assert by_speed(curve)[10.5].provenance.phase == "refinement"
    # nor does a speed of the base that the case's envelope rules out (here above 21 m/s)
    beyond = sweep(CONFIG, coarse + [22.0, 24.0], solver=FamilySolver(factor=knee),
                   interval_errors=errors, base=_base_cycles(coarse + [23.0]))
    assert [p.wind_speed_reference for p in beyond.points][-2:] == [22.0, 24.0]
    # an exact grid is solved as given: the base's other speeds do not join it
    exact = sweep(CONFIG, coarse, solver=FamilySolver(factor=knee), base=base)
    assert [p.wind_speed_reference for p in exact.points] == coarse


def test_from_a_base_a_failed_speed_is_filled_by_its_neighbour_or_by_the_cases_own_sweep():
    # the base has cycles at 8 and 12 m/s only; a warm solve over more than 1.5 m/s fails
    stub = FamilySolver(factor=lambda f, w: 1.1 if f == "B" else 1.0, max_step=1.5)
    curve = sweep(CONFIG, [8, 9, 10, 11, 12], solver=stub, base=_base_cycles([8, 12]),
                  policy=NO_SEARCH)
    points = by_speed(curve)
    assert all(p.verified for p in curve.points)
    assert points[10].provenance.phase == "continuation"     # from 9 m/s, 2 m/s from the base
    assert points[10].provenance.origin == 9
    # 9 and 11 m/s started from the base's cycles at 8 and 12 m/s, not their own, and 10 m/s
    # from 9 m/s: the consistency pass warm-starts each point from its neighbours on the curve
    # (after the 5 base solves and 10 m/s from 9: 11 m/s from 10 and from 12; 9 from 10 is
    # skipped, the step back along the plain step 9 -> 10)
    assert len(stub.calls) == 12
    assert sorted(w for w, _ in stub.calls[6:]) == [8.0, 9.0, 10.0, 11.0, 11.0, 12.0]
    assert "search" not in curve.meta.phases_s
    # steps over 0.5 m/s fail: 9 to 11 m/s fail from the base, and the neighbours' steps are
    # subdivided (8 -> 8.5 -> 9, ...)
    stub = FamilySolver(factor=lambda f, w: 1.1 if f == "B" else 1.0, max_step=0.5)
    curve = sweep(CONFIG, [8, 9, 10, 11, 12], solver=stub, base=_base_cycles([8, 12]),
                  policy=NO_SEARCH)
    assert all(p.verified for p in curve.points) and "search" not in curve.meta.phases_s
    assert by_speed(curve)[9].provenance.via == (8.5,)
    # a speed no neighbour reaches: the case's own search and continuation run, and the curve
    # takes the better at each speed (the base's family where both exist)
    stub = FamilySolver(factor=lambda f, w: 1.1 if f == "B" else 1.0, fails=lambda w: w == 10)
    curve = sweep(CONFIG, [8, 9, 10, 11, 12], solver=stub,
                  policy=SweepPolicy(anchors=(11,), base_search=False),
                  base=_base_cycles([8, 12]))
    assert {"base", "search", "continuation"} <= set(curve.meta.phases_s)
    assert [p.status for p in curve.points] == ["verified"] * 2 + ["failed"] + ["verified"] * 2
    assert by_speed(curve)[12].power == pytest.approx(1100 * 12)


def test_from_a_base_the_search_runs_beside_and_a_better_family_takes_over():
    # issue 33: the base's family B is 10 % above A, and A is the family of every cold start:
    # the search runs beside the base phase and changes nothing (its optima are below)
    speeds = [8, 9, 10, 11, 12]
    stub = FamilySolver(factor=lambda f, w: 1.1 if f == "B" else 1.0)
    curve = sweep(CONFIG, speeds, solver=stub, base=_base_cycles(speeds))
    assert "search" in curve.meta.phases_s and "continuation" not in curve.meta.phases_s
    assert all(p.provenance.phase == "base" for p in curve.points)
    assert {f.family for f in curve.meta.families} >= {"lemniscate at 10 m/s"}
    # the design change makes the cold family A 0.6 % better than B from 10 m/s up: the
    # search at its 10 m/s anchor lands above the curve by more than the 0.5 % margin, the
    # case's own continuation runs from it, and the curve takes A where A is better
    better = lambda f, w: (1.006 if f == "A" else 1.0) if w >= 10 else (1.1 if f == "B" else 1.0)  # noqa: E731
    stub = FamilySolver(factor=better)
    curve = sweep(CONFIG, speeds, solver=stub, base=_base_cycles(speeds))
    points = by_speed(curve)
    assert "continuation" in curve.meta.phases_s
    for w in (10, 11, 12):
        assert points[w].power == pytest.approx(1006 * w)
    for w in (8, 9):
        assert points[w].power == pytest.approx(1100 * w) and points[w].provenance.phase == "base"
    # within the margin (0.3 % better) no continuation runs: the search's optimum is taken at
    # its anchor (the ranking rule prefers it), the consistency pass carries it to a neighbour
    # where it is better there too, and elsewhere the base's curve stands
    stub = FamilySolver(factor=lambda f, w: (1.003 if f == "A" else 1.0) if w >= 10 else 1.0)
    curve = sweep(CONFIG, speeds, solver=stub, base=_base_cycles(speeds))
    points = by_speed(curve)
    assert "continuation" not in curve.meta.phases_s
    assert points[10].power == pytest.approx(10030) and points[10].provenance.phase == "search"
    assert points[11].power == pytest.approx(11033)                # A from 10 m/s
    assert points[9].power == pytest.approx(9000)                  # B: A is no better there
    # on this grid the one anchor is 10 m/s, with two cold starts (lemniscate, stroke): the
    # continuation takes their optima, solving no start again
    stub = FamilySolver(factor=better)
    sweep(CONFIG, speeds, solver=stub, base=_base_cycles(speeds))
    assert sorted(w for w, tag in stub.calls if tag.startswith("cold")) == [10.0, 10.0]


def test_from_a_base_with_its_families_the_search_carries_them_warm_and_starts_nothing_cold():
    # issue 33: a site's profile searches from the first profile's optima, one warm solve a
    # start: the base's curve is family B, its search found A at 10 m/s (its stroke start did
    # not converge, so it is not made); here A is 0.6 % above B from 10 m/s up, and the carried
    # A takes over there as the cold search's would (the test above), without a cold solve
    better = lambda f, w: (1.006 if f == "A" else 1.0) if w >= 10 else (1.1 if f == "B" else 1.0)  # noqa: E731
    speeds = [8, 9, 10, 11, 12]
    families = {("lemniscate", 10.0): _base_cycles([10], family="A")[10.0]}
    stub = FamilySolver(factor=better)
    curve = sweep(CONFIG, speeds, solver=stub, base=_base_cycles(speeds),
                  base_families=families)
    assert not any(tag.startswith("cold") for _, tag in stub.calls)
    assert stub.calls.count((10.0, "A")) >= 1
    points = by_speed(curve)
    for w in (10, 11, 12):
        assert points[w].power == pytest.approx(1006 * w)
    for w in (8, 9):
        assert points[w].power == pytest.approx(1100 * w) and points[w].provenance.phase == "base"
    (row,) = curve.meta.families
    assert (row.family, row.status, row.curve_points) == ("lemniscate at 10 m/s", "verified", 3)
    assert set(curve.search_cycles) == {("lemniscate", 10.0)}
    # the carried optima are part of the store's key; without a base they are not used
    plain = sweep(CONFIG, speeds, solver=FamilySolver(factor=better), base=_base_cycles(speeds))
    assert plain.fingerprint != curve.fingerprint
    cold = FamilySolver(factor=better)
    sweep(CONFIG, speeds, solver=cold, base_families=families)
    assert sorted(w for w, tag in cold.calls if tag.startswith("cold")) == [10.0, 10.0]


def test_from_a_base_each_solve_is_stored_as_it_ends_not_when_the_last_does(tmp_path):
    # the base phase's solves are independent: one interrupted at 10 m/s loses only itself
    # (before 0.16.0 the phase's solves were stored together, once all had ended)
    class Interrupted(FamilySolver):
        def warm(self, wind, start, **options):
            if wind == 10.0:
                raise KeyboardInterrupt
            return super().warm(wind, start, **options)

    speeds = [8, 9, 10, 11, 12]
    with pytest.raises(KeyboardInterrupt):
        sweep(CONFIG, speeds, solver=Interrupted(), store=tmp_path / "points",
              base=_base_cycles(speeds), policy=NO_SEARCH)
    again = FamilySolver()
    curve = sweep(CONFIG, speeds, solver=again, store=tmp_path / "points",
                  base=_base_cycles(speeds), policy=NO_SEARCH)
    assert sorted(w for w, _ in again.calls) == [10.0, 11.0, 12.0]      # 8 and 9 were kept
    assert all(p.verified for p in curve.points)


def test_a_cold_start_that_has_ended_is_taken_when_the_sweep_notices_it():
    # beside a base phase no pass waits for the search: a start is taken (and stored) the
    # next time the driver wakes, not only when the search finishes
    import concurrent.futures as futures

    from awesopt.curve.ledger import Ledger
    from awesopt.curve.search import FamilySearch

    pending = []

    def submit(request):
        pending.append(futures.Future())
        return pending[-1]

    ledger = Ledger(None)
    ledger.begin("search", 2)
    search = FamilySearch([("lemniscate", 10.0), ("stroke", 10.0)], ledger)
    search.start(submit)
    search.collect()
    assert search.found == {}
    pending[1].set_result(FamilySolver().cold(10.0))
    search.collect()
    assert list(search.found) == [("stroke", 10.0)]
    assert search.found[("stroke", 10.0)].point.provenance.start == "cold"


def test_the_driver_wakes_when_a_search_start_no_pass_waits_for_ends():
    # a start that ends while every pass waits on something else is stored (woken) and its
    # worker refilled at once, not when the next awaited solve ends (before 0.16.1: up to 60 s
    # later in the main job)
    import concurrent.futures as futures
    import threading

    from awesopt.curve.driver import drive

    start, gate, woken = futures.Future(), threading.Event(), []
    start.set_result("a search start's optimum")

    def wake():
        woken.append(start.done())
        gate.set()                          # the awaited solve ends only once the driver woke

    def one_pass():
        (opened,) = yield [pool.submit(gate.wait, 5.0)]
        return opened

    with futures.ThreadPoolExecutor(1) as pool:
        results = drive({"pass": one_pass()}, pool.submit, running=lambda: {start}, woken=wake)
    assert results == {"pass": True} and woken[0] is True


def test_a_carried_family_far_below_the_bases_curve_is_solved_only_for_the_cases_own_sweep():
    # the base's curve (B) is 10 % above its search's optimum A at 10 m/s: A is no contender
    # (more than base_contenders, 3 %, below), so it is not solved beside the base phase ...
    speeds = [8, 9, 10, 11, 12]
    base = {}
    for w in speeds:
        base[float(w)] = FamilySolver(factor=lambda f, w: 1.1).cold(float(w))
        base[float(w)].message = "B"
    families = {("lemniscate", 10.0): _base_cycles([10], family="A")[10.0]}
    stub = FamilySolver(factor=lambda f, w: 1.1 if f == "B" else 1.0)
    curve = sweep(CONFIG, speeds, solver=stub, base=base, base_families=families)
    assert (10.0, "A") not in stub.calls and curve.meta.families == []
    assert all(p.provenance.phase == "base" for p in curve.points)
    # ... but where a speed fails and the case's own continuation runs, it is
    stub = FamilySolver(factor=lambda f, w: 1.1 if f == "B" else 1.0,
                        family_fails=lambda f, w: f == "B" and w == 11)
    curve = sweep(CONFIG, speeds, solver=stub, base=base, base_families=families)
    assert (10.0, "A") in stub.calls and "continuation" in curve.meta.phases_s
    assert [r.family for r in curve.meta.families] == ["lemniscate at 10 m/s"]
    # within the margin it is a contender, solved beside
    from awesopt.curve.search import contenders
    assert contenders(families, {10.0: 10300.0}, 0.03) == {("lemniscate", 10.0)}
    assert contenders(families, {10.0: 10400.0}, 0.03) == set()
    assert contenders(families, {}, 0.03) == {("lemniscate", 10.0)}


def test_a_carried_start_takes_the_same_guess_at_the_nearest_anchor():
    from awesopt.curve.search import carried_starts

    optima = {("circle", 7.0): "c7", ("circle", 9.0): "c9", ("side", 16.0): "s16"}
    starts = [("circle", 8.0), ("side", 15.0), ("stroke", 10.0)]
    # 8 m/s is as near 7 as 9: the lower; no stroke optimum, no stroke start
    assert carried_starts(starts, optima) == {("circle", 8.0): "c7", ("side", 15.0): "s16"}


def test_the_continuation_begins_before_the_search_has_ended():
    # the cold starts at 16 and 7 m/s are held until a continuation step from the 4 m/s
    # anchor has been submitted: the passes take each anchor's optima when they reach it, so
    # the up pass starts as soon as the starts at 4 m/s are done
    import concurrent.futures as futures
    import threading

    from awesopt.curve.execution import Request

    submitted = threading.Event()

    class Held(FamilySolver):
        def cold(self, wind, guess=None):
            if wind in (7, 16):
                assert submitted.wait(timeout=30), "no step was submitted before the search ended"
            return super().cold(wind, guess)

    class Watching(futures.ThreadPoolExecutor):
        def submit(self, fn, /, *args, **kwargs):
            request = next((a for a in args if isinstance(a, Request)), None)
            if request is not None and request.warm_start is not None and request.wind == 5:
                submitted.set()
            return super().submit(fn, *args, **kwargs)

    stub = Held()
    with Watching(max_workers=2) as pool:
        curve = sweep(CONFIG, [float(w) for w in range(3, 18)], solver=stub, executor=pool)
    assert all(p.verified for p in curve.points)
    reference = sweep(CONFIG, [float(w) for w in range(3, 18)], solver=FamilySolver())
    assert [(p.power, p.source) for p in curve.points] == \
        [(p.power, p.source) for p in reference.points]


def test_an_infill_midpoint_that_a_continuation_step_bridged_is_not_solved_again(tmp_path):
    from awesopt.energy import wind_resource as wr
    from awesopt.energy.aep import relative_interval_errors

    # one anchor at 18 m/s: the down pass's 2 m/s steps fail and are bridged through their
    # midpoints, from the point above; the infill's midpoints of the knee start from the point
    # above too (the curve rises): the same solve, made once
    stub = FamilySolver(factor=knee, max_step=1.5)
    curve = sweep(CONFIG, [4, 6, 8, 10, 12, 14, 16, 18], policy=SweepPolicy(anchors=(18,)),
                  solver=stub, interval_errors=relative_interval_errors([wr.rayleigh(8.0)]))
    points = by_speed(curve)
    assert points[9].provenance.phase == "infill" and points[9].provenance.origin == 10
    assert points[8].provenance.via == (9,)
    assert [w for w, _ in stub.calls].count(9) == 1


def test_a_curve_on_a_dask_clusters_executor_is_the_curve_solved_in_this_process():
    # what `--scheduler` runs: the sweep's solves on a Dask client's executor (its futures,
    # done-callbacks and waits; here a cluster of two worker threads in this process, so that
    # they see the stand-in solver lent to it), with the search, both passes, branches and the
    # consistency pass: the same points, sources and families as one process's
    from distributed import Client, LocalCluster

    speeds = [float(w) for w in range(3, 18)]
    stub = FamilySolver(factor=b_better_from(11, 0.01),
                        cold=lambda g, w: "B" if g in ("stroke", "side") else "A")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        curve = sweep(CONFIG, speeds, solver=stub, executor=client.get_executor(pure=False))
    reference = sweep(CONFIG, speeds, solver=FamilySolver(
        factor=b_better_from(11, 0.01), cold=lambda g, w: "B" if g in ("stroke", "side") else "A"))
    assert [(p.power, p.source, p.provenance.family) for p in curve.points] == \
        [(p.power, p.source, p.provenance.family) for p in reference.points]
    assert len({p.provenance.family for p in curve.points}) >= 2     # it changes family


def falling(c_factor):
    """Flat at 10 kW up to 12 m/s, then a concave fall (8 kW at 13, 2 kW at 14 m/s); family C
    (a long step up lands there) has ``c_factor`` of the power."""
    def factor(f, w):
        power = 10000.0 if w <= 12 else 10000.0 * (1 - 0.2 * (w - 12) ** 2)
        return power / (1000 * w) * (c_factor if f == "C" else 1.0)
    return factor


def test_an_infill_step_into_another_family_on_a_steep_fall_is_a_jump_only_below_the_reading():
    from awesopt.energy import wind_resource as wr
    from awesopt.energy.aep import relative_interval_errors

    errors = relative_interval_errors([wr.rayleigh(8.0)])
    policy = SweepPolicy(anchors=(10, 14), starts=(("lemniscate", 0), ("lemniscate", 1)))
    # the midpoint 13.5 m/s starts from 13 m/s (8 kW), and its half step up lands in C, 0.5 %
    # below A's 5.5 kW there: 31 % below its start, but above the curve's reading (5.6 kW
    # between 13 and 14 m/s) less 3 %: the natural fall, accepted without retries
    stub = FamilySolver(factor=falling(0.995), jump_beyond=0.3)
    points = by_speed(sweep(CONFIG, [10, 12, 13, 14], policy=policy, solver=stub,
                            interval_errors=errors))
    assert points[13.5].provenance.phase == "infill" and points[13.5].provenance.via == ()
    assert points[13.5].power == pytest.approx(0.995 * 5500)
    assert [w for w, tag in stub.calls if 13 < w < 13.5] == []
    # 5 % below A is below the reading less 3 %: a jump, retried through 13.25 m/s, where A's
    # half steps keep to A
    stub = FamilySolver(factor=falling(0.95), jump_beyond=0.3)
    points = by_speed(sweep(CONFIG, [10, 12, 13, 14], policy=policy, solver=stub,
                            interval_errors=errors))
    assert points[13.5].provenance.via == (13.25,)
    assert points[13.5].power == pytest.approx(5500)
