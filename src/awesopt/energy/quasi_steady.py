"""The quasi-steady assessment: the power curve of the quasi-steady model (:mod:`awesopt.qsm`) and
its energy yield, in seconds. An estimate, labelled as such in every output (``model`` is
``"quasi-steady"``); never verified cycles, and not the optimal-control curve, which lies well
below it (docs/results.md)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from awesopt.config import Configuration
from awesopt.curve.grid import default_wind_speeds, wind_speed_grid
from awesopt.energy.aep import HOUSEHOLD_ENERGY, EnergyYield, energy_yield
from awesopt.energy.wind_resource import WindResource
from awesopt.model.units import column_name
from awesopt.qsm.cycle import QuasiSteadyCycle, optimal_curve

#: The name of the model in every output of this assessment.
MODEL = "quasi-steady"


@dataclass(frozen=True)
class QuasiSteadyAssessment:
    """The quasi-steady model's curve and its yield per resource (empty, with ``problem``, where
    fewer than two wind speeds have a cycle with net power)."""

    configuration: Configuration
    cycles: list[QuasiSteadyCycle]
    yields: list[EnergyYield]
    problem: str | None = None

    def curve(self) -> tuple[np.ndarray, np.ndarray]:
        """The wind speeds with a cycle [m/s] and its average electrical power [W]."""
        points = [(c.wind_speed_reference, c.average_power) for c in self.cycles if c.feasible]
        return tuple(np.array(v, dtype=float) for v in zip(*points)) if points else (
            np.zeros(0), np.zeros(0))

    def headline(self) -> tuple[float, tuple[float, float], float]:
        """The lowest wind speed of net power [m/s] (NaN: none), the maximum power with its wind
        speed ((w [m/s], P [W])), and the highest wind speed with a cycle [m/s]."""
        w, p = self.curve()
        if w.size == 0:
            return math.nan, (math.nan, math.nan), math.nan
        net = w[p > 0]
        best = int(np.argmax(p))
        return (float(net[0]) if net.size else math.nan, (float(w[best]), float(p[best])),
                float(w[-1]))

    def rows(self) -> list[dict]:
        """One row per wind speed, the column names with their units, ``model`` first."""
        rows = []
        for c in self.cycles:
            out, back = c.reel_out, c.reel_in
            rows.append({
                "model": MODEL, column_name("wind_speed_reference"): c.wind_speed_reference,
                "status": "estimated" if c.feasible else "infeasible",
                column_name("average_power_electrical"): c.average_power,
                column_name("elevation"): c.elevation, "tether_length_m": c.tether_length,
                "altitude_m": c.altitude if c.feasible else math.nan,
                "reel_out_alpha_rad": out.alpha if out else math.nan,
                "reel_in_alpha_rad": back.alpha if back else math.nan,
                "reel_out_speed_m_s": out.reel_speed if out else math.nan,
                "reel_in_speed_m_s": back.reel_speed if back else math.nan,
                "reel_out_tension_N": out.tension if out else math.nan,
                "reel_in_tension_N": back.tension if back else math.nan,
                "reel_out_fraction": c.reel_out_fraction if c.feasible else math.nan,
                "reason": c.reason})
        return rows


def assess_quasi_steady(configuration: Configuration, resources: list[WindResource],
                        wind_speeds=None, rated_power: float | None = None,
                        household_energy: float = HOUSEHOLD_ENERGY) -> QuasiSteadyAssessment:
    """The quasi-steady curve over ``wind_speeds`` [m/s] (default: the sweep's grid) and its
    energy yield for each resource (the arguments as in :func:`awesopt.energy.assessment.assess`)."""
    speeds = default_wind_speeds() if wind_speeds is None else wind_speed_grid(wind_speeds)
    cycles = optimal_curve(configuration.system, speeds)
    partial = QuasiSteadyAssessment(configuration, cycles, [])
    w, p = partial.curve()
    problem = None
    if w.size < 2:
        problem = (f"the quasi-steady model has a cycle at {w.size} of {len(cycles)} wind "
                   "speeds: at least two are needed for an energy yield")
    elif not np.any(p > 0):
        problem = "the quasi-steady model has no net power at any wind speed"
    if problem:
        return QuasiSteadyAssessment(configuration, cycles, [], problem)
    return QuasiSteadyAssessment(configuration, cycles, [
        energy_yield(w, p, r, rated_power, household_energy) for r in resources])
