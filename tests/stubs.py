"""Stand-ins for the cycle solver, for tests of the sweep's logic (no optimisation is run)."""

from __future__ import annotations

import time

import numpy as np

from awesopt import load_preset
from awesopt.config import Numerics, replace
from awesopt.cycle.result import CycleResult, StepReport
from awesopt.cycle.summary import CycleSummary, Grid
from awesopt.cycle.verification import Check, Checks
from awesopt.model.variables import ALGEBRAIC, CONTROLS, OUTPUTS, STATES

CONFIG = replace(load_preset("ap2"), numerics={"intervals": 30, "degree": 4})


class FamilySolver:
    """Local optima in named families. A cold start from guess ``g`` at wind ``w`` lands in
    family ``cold(g, w)``; a warm start stays in its start's family; the power of family ``f`` at
    ``w`` is ``1000 w factor(f, w)`` [W]. A solve fails where ``fails(w)`` holds, and a warm step
    longer than ``max_step`` [m/s] fails too, and a warm step up longer than ``jump_beyond``
    lands in family "C" (tether range 600-700 m, the others 400-700 m). Where ``unverified(w)``
    holds, a converged solve fails a check; on a refined grid (:meth:`refined`) it fails where
    ``unverified_refined(w)`` holds. A warm start that ``slow(w)`` marks needs 300 iterations:
    it fails under a lower ``max_iterations``. A warm start of family ``f`` fails at ``w`` where
    ``family_fails(f, w)`` holds. A warm start to ``w`` from a start at ``w0`` takes
    ``delay(w0, w)`` seconds.

    ``calls`` lists (wind, family of the warm start or "cold:<guess>"); ``log``, a file, also
    collects the calls made in forked worker processes.
    """

    numerics = Numerics()
    system = CONFIG.system
    ipopt_options = None

    def __init__(self, factor=lambda f, w: 1.0, cold=lambda g, w: "A", fails=lambda w: False,
                 max_step=10.0, log=None, jump_beyond=None, unverified=lambda w: False,
                 unverified_refined=lambda w: False, slow=lambda w: False,
                 family_fails=lambda f, w: False, delay=lambda w0, w: 0.0):
        self.factor, self.cold_family, self.fails = factor, cold, fails
        self.max_step = max_step
        self.jump_beyond, self.unverified = jump_beyond, unverified
        self.unverified_refined, self.slow = unverified_refined, slow
        self.family_fails = family_fails
        self.delay = delay
        self.calls = []
        self.limits = []                 # (wind, max_iterations) of each warm start
        self.log = log
        self.intervals = 0
        self._grids = {}

    def refined(self, intervals):
        """The same stand-in on a finer grid (its calls are tagged ``@<intervals>``)."""
        if intervals not in self._grids:
            fine = FamilySolver(self.factor, self.cold_family, self.fails, self.max_step, self.log,
                                self.jump_beyond, self.unverified_refined,
                                family_fails=self.family_fails)
            fine.intervals, fine.calls, fine.limits = intervals, self.calls, self.limits
            self._grids[intervals] = fine
        return self._grids[intervals]

    def cold(self, wind, guess=None):
        return self._solve(wind, None, guess, None)

    def warm(self, wind, start, fallback=True, multipliers=False, max_iterations=None):
        return self._solve(wind, start, None, max_iterations)

    def _solve(self, wind, warm_start, guess, max_iterations):
        if warm_start is None:
            name = ("lemniscate" if guess is None or not guess.as_dict()
                    else guess.shape or "other")
            family, tag = self.cold_family(name, wind), f"cold:{name}"
        else:
            family = tag = warm_start.message
            tag += f"@{self.intervals}" if self.intervals else ""
            if self.jump_beyond is not None and wind - warm_start.wind_speed_reference > self.jump_beyond:
                family = "C"                 # a long step up lands in family C
        self.calls.append((wind, tag))
        if warm_start is not None:
            time.sleep(self.delay(warm_start.wind_speed_reference, wind))
        if warm_start is not None:
            self.limits.append((wind, max_iterations))
        if self.log is not None:
            with open(self.log, "a") as fh:
                fh.write(f"{wind} {tag}\n")
        too_far = warm_start is not None and abs(wind - warm_start.wind_speed_reference) > self.max_step
        stopped = (warm_start is not None and self.slow(wind) and max_iterations is not None
                   and max_iterations < 300)
        branch_fails = warm_start is not None and self.family_fails(warm_start.message, wind)
        if self.fails(wind) or too_far or stopped or branch_fails:
            status = "Infeasible_Problem_Detected" if wind >= 14 else "Maximum_Iterations_Exceeded"
            status = "User_Requested_Stop" if stopped and not self.fails(wind) else status
            return CycleResult(wind, "failed", f"IPOPT did not converge: {status}",
                               [StepReport("power", status, 400, 0.1)], 0.0, 0.1, np.zeros(3),
                               {}, {}, {}, {}, CycleSummary.missing(), None)
        code = float(sum(map(ord, family)))
        power = 1000.0 * wind * self.factor(family, wind)
        length = (600.0 if family == "C" else 400.0, 700.0)
        # a cycle on the grid of one Radau interval of degree 2 (t = 0, T/3, T) whose record
        # is what its trajectory says (awesopt.cycle.integrity)
        series = {n: np.array([1.0, 0.5, 1.0]) for n in (*STATES, *CONTROLS, *OUTPUTS, *ALGEBRAIC)}
        series["p_y"] = np.array([0.0, wind, code])        # every cycle is its own
        series["reel_speed"] = np.array([1.0, -1.0, 1.0])
        for name in ("power_electrical", "power_mechanical", "tension", "altitude"):
            series[name] = np.full(3, power)
        series["tether_length"] = np.array([length[0], length[1], length[0]])
        summary = CycleSummary(**{**{k: power for k in CycleSummary.names()}, "period": 60.0,
                                  "energy_per_cycle": 60.0 * power,
                                  "tether_length_min": length[0],
                                  "tether_length_max": length[1]})
        checks = Checks(tuple(Check(name, 0.0, 0.035, "-", True, "")
                              for name in ("power", "interval_position", "path_bounds")),
                        power, 0.0, 0.0)
        if self.unverified(wind):
            checks = Checks((Check("interval_position", 0.05, 0.035, "-", False,
                                   "re-simulated position deviates by 5 %"),), power, 0.0, 0.0)
        return CycleResult(wind, "verified" if checks.passed else "unverified", family,
                           [StepReport("power", "Solve_Succeeded", 10, 0.1)], 0.0, 0.1,
                           np.array([0.0, 20.0, 60.0]), series, series, series, series, summary,
                           checks, grid=Grid(1, 2))


#: The stand-in study's wind speeds and resources (tests of the outputs).
STUDY_SPEEDS = [6.0, 8.0, 10.0, 12.0]


def stub_study(fails=lambda w: False, speeds=STUDY_SPEEDS):
    """An assessment of the stand-in's power curve (1 kW per m/s) for IEC classes I and II;
    with no yield and its reason where fewer than two points verify."""
    from awesopt.curve.sweep import SweepPolicy, sweep
    from awesopt.energy import wind_resource as wr
    from awesopt.energy.assessment import Assessment, _too_few_points, yields_of

    curve = sweep(CONFIG, speeds, policy=SweepPolicy(anchors=(10,)), solver=FamilySolver(fails=fails))
    problem = _too_few_points(curve)
    yields = [] if problem else yields_of(curve, [wr.iec_class("I"), wr.iec_class("II")])
    return Assessment(CONFIG, curve, yields, problem)
