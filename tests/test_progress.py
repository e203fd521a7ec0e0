"""A sweep's progress (progress.py, and the steps the sweep reports): one count per phase that
ends at its total, one plan for the whole sweep that the last step reaches, words that say what
happened, lines that fit 100 columns in a pipe, a live bar on a terminal."""

import io
import json
from pathlib import Path

import pytest

from awesopt.curve.sweep import SweepPolicy, sweep
from awesopt.outputs.progress import TextProgress, clock, progress_display

from stubs import CONFIG, FamilySolver

SPEEDS = [6.0, 6.5, 7.0, 7.5, 8.0, 8.5, 9.0, 9.5, 10.0, 10.5]


@pytest.fixture(scope="module")
def steps():
    seen = []
    # two families, B better than A from 9 m/s on, and one speed that fails: every kind of step
    solver = FamilySolver(factor=lambda f, w: 1.1 if f == "B" and w >= 9 else 1.0,
                          cold=lambda g, w: "B" if g == "circle" else "A",
                          fails=lambda w: w == 7.0)
    sweep(CONFIG, SPEEDS, solver=solver, policy=SweepPolicy(anchors=(10, 6), starts=(('lemniscate', 0), ('circle', 1))), progress=seen.append, workers=1)
    return seen


def test_each_phase_counts_to_its_total_and_the_sweep_to_its_plan(steps):
    phases = [s.phase for s in steps]
    assert phases[:2] == ["search", "search"]
    for phase in set(phases):
        mine = [s for s in steps if s.phase == phase]
        totals = {s.total for s in mine}
        ends = [s for s in mine if s.done == s.total]
        assert len(totals) == 1 and ends, phase           # each phase (round) reaches its total
    assert [s.finished for s in steps] == list(range(1, len(steps) + 1))
    assert steps[-1].finished == steps[-1].planned       # the plan was the work done
    assert all(s.planned >= s.finished for s in steps)


def test_a_consistency_step_says_improved_no_better_or_kept(steps):
    words = {s.outcome for s in steps if s.phase == "consistency"}
    assert words <= {"improved", "no better", "kept"} and words
    assert {s.outcome for s in steps if s.phase == "continuation"} <= {
        "verified", "unverified", "failed", "infeasible"}


def test_plain_lines_fit_100_columns_and_carry_an_estimate(steps):
    stream = io.StringIO()
    display = progress_display(stream)
    assert isinstance(display, TextProgress)
    for s in steps:
        display(s)
    lines = stream.getvalue().splitlines()
    assert len(lines) == len(steps) and all(len(line) <= 100 for line in lines)
    assert lines[0].startswith("search         1/2   w 10.00 m/s  10.00 kW  verified")
    assert f"all {len(steps)}/{len(steps)}" in lines[-1] and "left" in lines[-1]


def test_a_terminal_gets_one_live_bar(steps):
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    stream = Terminal()
    display = progress_display(stream)
    for s in steps:
        display(s)
    display.close()
    text = stream.getvalue()
    assert "\r" in text and text.count("\n") <= 2         # redrawn in place, not a line a step
    assert f"{len(steps)}/{len(steps)}" in text and "elapsed" in text


def test_clock():
    assert (clock(59.6), clock(61), clock(3600)) == ("1:00", "1:01", "1:00:00")


# ---- the time left, on a whole curve's timeline --------------------------------------------

#: The ``ap2`` curve's steps as `benchmarks/power_curve.py --runs 1 --workers 2 --timeline`
#: recorded them on a 2-core machine (tests/data/README.md).
TIMELINE = Path(__file__).parent / "data" / "timeline_ap2.jsonl"


def _replay(estimate_class, start: float):
    """The total time each step's estimate predicts [s], from ``start`` (a fraction of the run)
    on, and the run's own total."""
    from awesopt.curve.ledger import SweepProgress

    from stubs import stub_study

    point = stub_study().power_curve.points[0]
    steps = [json.loads(line) for line in TIMELINE.read_text().splitlines()]
    total, predicted = steps[-1]["t"], []
    estimate = estimate_class()
    estimate.start = estimate._last = 0.0
    for s in steps:
        step = SweepProgress(s["phase"], s["done"], s["total"], s["finished"], s["planned"],
                             point, s["outcome"], s["resumed"])
        estimate.update(step, now=s["t"])
        if s["t"] >= start * total:
            predicted.append(s["t"] + estimate.left(step))
    return predicted, total


def _worst(estimate_class, start: float) -> float:
    predicted, total = _replay(estimate_class, start)
    assert len(predicted) > 50
    return max(abs(p - total) / total for p in predicted)


def test_the_time_left_of_a_real_run_holds_from_a_third_of_it_on():
    from awesopt.outputs.progress import Estimate

    # measured on the timeline: 42 % at worst from a quarter on (the search ends there, and the
    # continuation's second half costs four times its first), 30 % from a third on
    assert _worst(Estimate, 1 / 3) <= 0.31
    assert _worst(Estimate, 1 / 4) <= 0.43

    class MeanStep(Estimate):            # 0.11.0's: the mean step's time, the steps planned
        def left(self, step):
            steps = sum(self.solved.values())
            return sum(self.seconds.values()) / steps * max(step.planned - step.finished, 0)

    assert _worst(MeanStep, 1 / 3) > 0.7 and _worst(MeanStep, 1 / 4) > 0.7
