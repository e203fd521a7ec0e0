"""The viability study: the power curve and the energy yield per wind resource (section IV of the
reference paper). It computes; :mod:`awesopt.outputs.write` writes the results afterwards."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path


from awesopt.config import Configuration
from awesopt.curve.power_curve import PowerCurve
from awesopt.curve.execution import RunSetup
from awesopt.curve.sweep import sweep
from awesopt.energy.aep import (
    HOUSEHOLD_ENERGY,
    EnergyYield,
    check_household_energy,
    energy_yield,
    relative_interval_errors,
)
from awesopt.energy.summary import AssessmentSummary
from awesopt.energy.wind_resource import (
    DEFAULT_CLASSES,
    WindResource,
    iec_class,
)

from awesopt.qsm.cycle import optimal_curve


@dataclass
class Assessment:
    """A finished study.

    Attributes
    ----------
    configuration : Configuration
    power_curve : PowerCurve
    yields : list of EnergyYield
        One per wind resource (empty when the curve has fewer than two verified points).
    problem : str or None
        Why there is no energy yield (None when there is one).
    quasi_steady : dict
        The quasi-steady model's power at each verified point's wind speed [m/s] -> [W] (NaN
        where it has no cycle): a sanity check beside each point (:meth:`quasi_steady_ratio`).
    """

    configuration: Configuration
    power_curve: PowerCurve
    yields: list[EnergyYield]
    problem: str | None = None
    quasi_steady: dict[float, float] = field(default_factory=dict)

    def quasi_steady_ratio(self) -> dict[float, float]:
        """Each verified point's power over the quasi-steady model's at its wind speed [-]
        (docs/results.md gives the AP2's); a point far outside its neighbours' ratios deserves
        a look."""
        return {p.wind_speed_reference: p.power / self.quasi_steady[p.wind_speed_reference]
                for p in self.power_curve.points
                if p.verified and self.quasi_steady.get(p.wind_speed_reference, 0.0) > 0}

    def quasi_steady_range(self) -> tuple[tuple[float, float], tuple[float, float]] | None:
        """The lowest and the highest :meth:`quasi_steady_ratio`, each as (wind speed [m/s],
        ratio [-]), over the points above a quarter of the rated power (near zero power the
        ratio says nothing); None where no such point has one."""
        power = {p.wind_speed_reference: p.power for p in self.power_curve.points}
        ratio = {w: r for w, r in self.quasi_steady_ratio().items()
                 if power[w] >= 0.25 * self.power_curve.rated_power}
        if not ratio:
            return None
        low, high = min(ratio, key=ratio.get), max(ratio, key=ratio.get)
        return (low, ratio[low]), (high, ratio[high])

    @classmethod
    def load(cls, folder: str | Path) -> "Assessment":
        """A finished assessment read back from its results folder (``awesopt assess --out
        FOLDER``), from its results alone, solving nothing and writing nothing, with this or any
        later version (:func:`awesopt.energy.readback.read_assessment`).

        Raises
        ------
        DataError
            When a file is missing, unreadable, of a newer schema or disagrees with another.
        """
        from awesopt.energy.readback import read_folder

        found = read_folder(folder)
        curve = found.curve
        problem = _too_few_points(curve)
        yields = ([] if problem else yields_of(curve, found.resources, found.rated_power,
                                                found.household_energy))
        return cls(found.configuration, curve, yields, problem, found.quasi_steady)

    def summary(self) -> AssessmentSummary:
        """The study's figures (``summary.json``: :meth:`AssessmentSummary.to_json`)."""
        return AssessmentSummary.of(self.configuration.name, self.configuration.description,
                                    self.power_curve, self.yields, self.quasi_steady_ratio(),
                                    self.quasi_steady)


def yields_of(power_curve: PowerCurve, resources: list[WindResource], rated_power=None,
              household_energy=HOUSEHOLD_ENERGY) -> list[EnergyYield]:
    """Energy yield of a power curve's verified points for each resource."""
    w, p = power_curve.verified_curve()
    if w.size < 2:
        raise ValueError(f"the power curve has {w.size} verified points: at least 2 are needed for "
                         "an energy yield")
    return [energy_yield(w, p, r, rated_power, household_energy) for r in resources]


def _too_few_points(curve: PowerCurve) -> str | None:
    """Why the curve cannot give an energy yield, or None."""
    verified = curve.status_counts["verified"]
    if verified >= 2:
        return None
    reasons = sorted({p.reason for p in curve.points if not p.verified and p.reason})
    return (f"{verified} of {len(curve.points)} wind speeds gave a verified cycle; an energy yield "
            "needs at least 2" + (f" (first reason: {reasons[0]})" if reasons else ""))


def default_resources(configuration: Configuration) -> list[WindResource]:
    """The wind resources of an assessment by default: :data:`DEFAULT_CLASSES` at the site."""
    return [iec_class(c, site=configuration.system.site) for c in DEFAULT_CLASSES]


def power_curve(configuration: Configuration, wind_speeds=None, setup: RunSetup | None = None,
                **options) -> PowerCurve:
    """The power curve as ``awesopt power-curve`` makes it: by default on the adaptive grid
    that :func:`assess` uses for :func:`default_resources` (1 to 25 m/s by 1 and the midpoints
    the AEP's interpolation needs), or exactly ``wind_speeds``; ``setup`` (or its fields as
    keywords: ``store``, ``progress``, ``workers``, ``executor``, ...) as
    :func:`awesopt.curve.sweep.sweep`'s."""
    errors = (relative_interval_errors(default_resources(configuration)) if wind_speeds is None
              else None)
    return sweep(configuration, wind_speeds, interval_errors=errors,
                 setup=RunSetup.of(setup, **options))


def assess(configuration: Configuration, resources: list[WindResource] | None = None,
           wind_speeds=None, rated_power=None, household_energy: float = HOUSEHOLD_ENERGY,
           adaptive: bool | None = None, base: dict | None = None,
           setup: RunSetup | None = None, base_families: dict | None = None,
           **options) -> Assessment:
    """Run the whole study: the power curve, then the energy yield for each resource.

    Parameters
    ----------
    configuration : Configuration
        System and numerics.
    resources : list of WindResource, optional
        Wind distributions at the reference height (default, as ``awesopt assess``: IEC classes
        I and II at the site, :func:`default_resources`).
    wind_speeds : array, optional
        Reference wind speeds of the power curve [m/s] (default: an adaptive grid, 1 to 25 by
        1 and the midpoints the AEP's interpolation needs for ``resources``, down to 0.5 m/s;
        see :meth:`awesopt.curve.sweep.Sweep.infill`).
    rated_power : float, optional
        P_max of the capacity factor [W] (default: the curve's maximum).
    household_energy : float
        Consumption per household [J per year] (default 3500 kWh).
    adaptive : bool, optional
        Add midpoints to the grid where the AEP needs them (default: only when ``wind_speeds``
        is not given; given, exactly that grid is solved).
    base : dict of float -> CycleResult, optional
        Another system's verified cycles to start the sweep from (a study case from its base
        case's curve: :meth:`awesopt.curve.sweep.Sweep.from_base`).
    base_families : dict of (str, float) -> CycleResult, optional
        With ``base``, that system's search optima by start, carried warm instead of the cold
        starts (a site's profiles from its first: :class:`awesopt.curve.sweep.Sweep`).
    setup : RunSetup, optional
        Where and how the sweep runs (:class:`~awesopt.curve.execution.RunSetup`), or its fields
        as keywords: ``store`` (the folder of the solved points; a rerun resumes),
        ``progress``, ``workers`` (default, as ``awesopt assess``: the cores up to 2),
        ``executor`` (e.g. a Dask client's), ``solver``, ``ahead``.

    Returns
    -------
    Assessment
        With no yields and the reason in ``problem`` when fewer than two points verified, and
        the quasi-steady model's power at the verified points (a second opinion, seconds).
        :func:`awesopt.outputs.write.write_assessment` writes it to disk.
    """
    check_household_energy(household_energy)
    resources = default_resources(configuration) if resources is None else resources
    adaptive = wind_speeds is None if adaptive is None else adaptive
    curve = sweep(configuration, wind_speeds, base=base, base_families=base_families,
                  interval_errors=relative_interval_errors(resources) if adaptive else None,
                  setup=RunSetup.of(setup, **options))
    problem = _too_few_points(curve)
    speeds = [p.wind_speed_reference for p in curve.points if p.verified]
    quasi_steady = {c.wind_speed_reference: c.average_power
                    for c in optimal_curve(configuration.system, speeds)}
    yields = [] if problem else yields_of(curve, resources, rated_power, household_energy)
    return Assessment(configuration, curve, yields, problem, quasi_steady)
