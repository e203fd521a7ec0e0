"""Seeds: the verified optima of a solved power curve, kept to start a single cycle from.

A power curve's sweep finds, at each wind speed, the best optimum of the families it follows,
at a cost of minutes per speed; the family search of one cold cycle
(:func:`awesopt.cycle.multistart.solve_cycle`) costs as much and can end in a worse family
(docs/tuning.md). Started from the curve's optimum at that speed, or
from both neighbours of a speed between two of the curve's, one warm solve of seconds returns
the optimum the sweep knows, re-solved and verified on the caller's numerics.

Two sources, each used only for the system it was solved for (:func:`system_key`: the
aircraft, aerodynamics, tether, ground station, envelope and site; the numerics may differ, a
seed being only a start):

- the curves shipped with awesopt for its presets, ``awesopt/data/seeds/<preset>.npz``
  (:func:`shipped_seeds`), written by ``benchmarks/power_curve.py --record`` from the record
  run of the default curve (:func:`write_seeds`);
- the ``cycles/`` folder of an earlier ``awesopt assess`` or ``awesopt power-curve`` run, with
  its ``config.toml`` (:func:`folder_seeds`).

A seed written from a solve of this process also keeps IPOPT's multipliers (the shipped seeds
do), with the numerics they belong to: at the seed's own speed, on the same numerics, the
solve then starts from the optimum's primal and dual point and ends at once, in no iteration
(:func:`Seeds.starts`).

Seed files hold arrays only, read without pickle: no seed file can run code.
"""

from __future__ import annotations

import dataclasses
import io
import json
import zipfile
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from awesopt.config import (Configuration, Numerics, System, load, load_preset, preset_names,
                            to_dict)
from awesopt.cycle.integrity import CYCLES_LIMIT, CycleReader
from awesopt.cycle.result import CycleResult
from awesopt.cycle.summary import CycleSummary, Grid
from awesopt.errors import InputError
from awesopt.files import read_regular, write_atomically
from awesopt.model.variables import ALGEBRAIC, CONTROLS, STATES
from awesopt.ocp.collocation import RadauCollocation

#: Version of the seed file's layout.
SEED_FORMAT = 1
#: The configuration's sections that decide the optimum of a cycle (numerics aside).
SYSTEM_SECTIONS = ("aircraft", "aerodynamics", "tether", "ground_station", "envelope", "site")
#: The message of a seed read from a seed file (a shipped curve's optimum), to start from.
SEED = "seed"
#: Two wind speeds closer than this are the same seed [m/s] (the curve's resolution is 0.01).
SAME_SPEED = 1e-6


def numerics_key(numerics: Numerics) -> str:
    """Numerics as canonical JSON: equal for two numerics of the same NLP and IPOPT options."""
    return json.dumps(dataclasses.asdict(numerics), sort_keys=True, default=float)


def system_key(system: System | Configuration, sections=SYSTEM_SECTIONS) -> str:
    """A system (or a configuration's) as canonical JSON: equal for two systems whose cycles
    have the same optima on the same grid (``sections``: of :data:`SYSTEM_SECTIONS`, those
    compared)."""
    if isinstance(system, System):
        system = Configuration(name="system", description="", system=system)
    document = to_dict(system)
    return json.dumps({k: document[k] for k in sections}, sort_keys=True, default=float)


@dataclass(frozen=True)
class Seeds:
    """Verified optima of one system, by wind speed.

    Attributes
    ----------
    system : str
        :func:`system_key` of the system they were solved for.
    source : str
        Where they come from, in words (printed by the cycle command).
    cycles : tuple of CycleResult
        The optima, by increasing wind speed; only their trajectories, period, power and grid
        are kept (enough to start from).
    """

    system: str
    source: str
    cycles: tuple[CycleResult, ...]
    #: :func:`numerics_key` of the numerics the cycles' multipliers belong to ("" without them).
    numerics: str = ""

    @property
    def wind_speeds(self) -> np.ndarray:
        """[m/s]"""
        return np.array([c.wind_speed_reference for c in self.cycles])

    def neighbours(self, wind_speed_reference: float) -> list[CycleResult]:
        """The seed at ``wind_speed_reference`` [m/s] if there is one; otherwise the nearest
        below and the nearest above (one of them beyond the seeds' range)."""
        w = float(wind_speed_reference)
        speeds = self.wind_speeds
        same = np.flatnonzero(np.abs(speeds - w) < SAME_SPEED)
        if same.size:
            return [self.cycles[int(same[0])]]
        below, above = np.flatnonzero(speeds < w), np.flatnonzero(speeds > w)
        return ([self.cycles[int(below[-1])]] if below.size else []) + (
            [self.cycles[int(above[0])]] if above.size else [])

    def starts(self, wind_speed_reference: float, numerics: Numerics) -> list[CycleResult]:
        """The :meth:`neighbours` to start a solve on ``numerics`` from: each with its
        multipliers only where it is at this very speed and they belong to these numerics
        (elsewhere they would start IPOPT's duals away from the optimum sought)."""
        same = self.numerics and self.numerics == numerics_key(numerics)
        w = float(wind_speed_reference)
        return [c if same and abs(c.wind_speed_reference - w) < SAME_SPEED
                else dataclasses.replace(c, multipliers=None) for c in self.neighbours(w)]

    def applies_to(self, system: System | Configuration) -> bool:
        """Solved for ``system`` (or a configuration's)."""
        return self.system == system_key(system)


def _start(wind: float, period: float, power: float, states: np.ndarray, algebraic: np.ndarray,
           controls: np.ndarray, grid: Grid, tau: np.ndarray, multipliers=None) -> CycleResult:
    """A seed as a :class:`CycleResult` to start from: trajectories on the time grid of
    ``grid`` (``tau``: normalised times), controls given per interval; ``multipliers``: IPOPT's
    (lam_x, lam_g), or None."""
    per_point = np.concatenate([controls[:, :1], np.repeat(controls, grid.degree, axis=1)], axis=1)
    summary = CycleSummary(**{**CycleSummary.missing().as_dict(),
                              "average_power_electrical": power, "period": period})
    return CycleResult(
        wind_speed_reference=wind, status="verified", message=SEED, steps=[], build_time=0.0,
        solve_time=0.0, time=tau * period,
        states={n: states[i].astype(float) for i, n in enumerate(STATES)},
        controls={n: per_point[i].astype(float) for i, n in enumerate(CONTROLS)},
        algebraic={n: algebraic.astype(float) for n in ALGEBRAIC}, outputs={},
        summary=summary, checks=None, grid=grid, multipliers=multipliers)


def write_seeds(cycles, configuration: Configuration, path: str | Path, source: str) -> Path:
    """Write the verified ones of ``cycles`` (e.g. a curve's ``cycles.values()``) on the grid of
    ``configuration``'s numerics (a refined point's is left out) as the seeds of its system to
    ``path`` (``.npz``), atomically, with their multipliers where every one has them (a
    cycle read from disk has none). Returns the path."""
    grid = Grid(configuration.numerics.intervals, configuration.numerics.degree)
    kept = sorted((c for c in cycles if c.verified and c.grid == grid),
                  key=lambda c: c.wind_speed_reference)
    if not kept:
        raise ValueError(f"no verified cycle on the grid {grid} to keep as a seed")
    arrays = {
        "format": np.array(SEED_FORMAT),
        "system": np.array(system_key(configuration)),
        "source": np.array(source),
        "intervals": np.array(grid.intervals), "degree": np.array(grid.degree),
        "wind_speeds": np.array([c.wind_speed_reference for c in kept]),
        "periods": np.array([c.period for c in kept]),
        "powers": np.array([c.average_power for c in kept]),
        "states": np.array([[c.states[n] for n in STATES] for c in kept]),
        "algebraic": np.array([c.algebraic["lambda"] for c in kept]),
        "controls": np.array([[np.asarray(c.controls[n])[1::grid.degree] for n in CONTROLS]
                              for c in kept]),
    }
    if all(c.multipliers is not None for c in kept):
        arrays["numerics"] = np.array(numerics_key(configuration.numerics))
        arrays["lam_x"] = np.array([c.multipliers[0] for c in kept])
        arrays["lam_g"] = np.array([c.multipliers[1] for c in kept])
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    return write_atomically(Path(path), buffer.getvalue())


def read_seeds(path: str | Path) -> Seeds:
    """The seeds of a file :func:`write_seeds` wrote.

    Raises
    ------
    InputError
        For a file that is not a seed file of this format.
    """
    path = Path(path)
    try:
        with np.load(io.BytesIO(read_regular(path, "cycle")), allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
        version = int(arrays["format"])
        if version != SEED_FORMAT:
            raise InputError(f"{path}: seed format {version}; this awesopt reads {SEED_FORMAT}")
        grid = Grid(int(arrays["intervals"]), int(arrays["degree"]))
        tau = np.concatenate([[0.0], RadauCollocation(grid.degree, grid.intervals)
                              .collocation_times.reshape(-1)])
        n = len(arrays["wind_speeds"])
        duals = (list(zip(arrays["lam_x"].astype(float), arrays["lam_g"].astype(float)))
                 if "lam_x" in arrays else [None] * n)
        if len(duals) != n:
            raise ValueError(f"{len(duals)} multipliers for {n} seeds")
        cycles = tuple(_start(float(w), float(T), float(P), x, z, u, grid, tau, m)
                       for w, T, P, x, z, u, m in zip(arrays["wind_speeds"], arrays["periods"],
                                                      arrays["powers"], arrays["states"],
                                                      arrays["algebraic"], arrays["controls"],
                                                      duals))
        return Seeds(str(arrays["system"]), str(arrays["source"]), cycles,
                     str(arrays["numerics"]) if "numerics" in arrays else "")
    except InputError:
        raise
    except (KeyError, ValueError, IndexError, OSError, zipfile.BadZipFile) as error:
        raise InputError(f"{path}: not a seed file ({error})") from error


def shipped_path(preset: str):
    """The seed file shipped for ``preset`` (a Traversable; it may not exist)."""
    return resources.files("awesopt.data").joinpath("seeds", f"{preset}.npz")


def shipped_seeds(system: System | Configuration) -> Seeds | None:
    """The shipped seeds of the preset whose system is ``system`` (or a configuration's), or
    None."""
    key = system_key(system)
    for name in preset_names():
        path = shipped_path(name)
        if path.is_file() and system_key(load_preset(name)) == key:
            with resources.as_file(path) as file:
                return read_seeds(file)
    return None


def folder_seeds(folder: str | Path, configuration: Configuration) -> Seeds:
    """The verified cycles of an earlier run's results folder (``cycles/w_*/`` and its
    ``config.toml``) as seeds for ``configuration``.

    Raises
    ------
    InputError
        When the folder holds no cycles or no configuration, or the curve of another system
        (the first section that differs is named), or no verified cycle.
    """
    folder = Path(folder)
    config_file = folder / "config.toml"
    if not (folder / "cycles").is_dir() or not config_file.is_file():
        raise InputError(f"{folder}: no curve to start from (expected cycles/ and config.toml "
                         "of an `awesopt assess` or `awesopt power-curve` run)")
    theirs = load(config_file)
    if system_key(theirs) != system_key(configuration):
        a, b = to_dict(theirs), to_dict(configuration)
        differs = next(s for s in SYSTEM_SECTIONS if a[s] != b[s])
        raise InputError(f"{folder}: a curve of another system ([{differs}] differs from this "
                         "configuration's); its cycles would start another problem")
    cycles, read = [], CycleReader(CYCLES_LIMIT)
    for sub in sorted((folder / "cycles").glob("w_*")):
        if sub.is_symlink():
            raise InputError(f"{sub}: a symbolic link; a curve's cycles are folders of its own")
        if sub.is_dir():
            cycle = read(sub)
            if cycle.verified:
                cycles.append(cycle)
    if not cycles:
        raise InputError(f"{folder}: no verified cycle in cycles/")
    cycles.sort(key=lambda c: c.wind_speed_reference)
    return Seeds(system_key(configuration), f"the verified cycles of {folder}", tuple(cycles))


def moved_seeds(configuration: Configuration, wind_speeds) -> dict[float, CycleResult] | None:
    """Starts for a configuration of a preset's system on another site (a site's wind
    profile): the preset's shipped seeds, by wind speed of ``wind_speeds`` [m/s] on the
    configuration's site. Each seed is moved to the reference wind speed that gives its own
    wind at its cycle's mean altitude on the configuration's site; each speed takes the seed
    moved nearest to it. None where no preset has the same aircraft, aerodynamics, tether,
    ground station and envelope, or where its seeds are not shipped.

    A seed is only a start: the sweep's warm solve from it finds the optimum of the new site
    (docs/tuning.md: on a site's first profile the cold family search alone can end in a
    worse family).
    """
    from awesopt.model.atmosphere import wind_speed

    machine = tuple(s for s in SYSTEM_SECTIONS if s != "site")
    key = system_key(configuration, machine)
    name = next((n for n in preset_names() if shipped_path(n).is_file()
                 and system_key(load_preset(n), machine) == key), None)
    if name is None:
        return None
    with resources.as_file(shipped_path(name)) as file:
        seeds = read_seeds(file).cycles
    theirs, ours = load_preset(name).system.site, configuration.system.site
    moved = []
    for c in seeds:
        h = float(np.mean(-np.asarray(c.states["p_z"])))
        moved.append(c.wind_speed_reference * float(wind_speed(theirs, h, 1.0))
                     / float(wind_speed(ours, h, 1.0)))
    moved = np.array(moved)
    return {float(w): seeds[int(np.argmin(np.abs(moved - float(w))))] for w in wind_speeds}
