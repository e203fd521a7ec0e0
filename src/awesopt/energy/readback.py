"""A finished assessment read back from its results folder: from the results alone
(``power_curve.csv``, ``cycles/``, ``summary.json``, ``config.toml``, ``manifest.json``), without
the point store (a cache, keyed by the versions that solved it), without solving and without
writing, so that a folder reads back read-only and with any later version.

Every cycle read is held against the point that names it and against its own trajectory
(:func:`awesopt.curve.store.point_disagreement`); a file that disagrees is refused, named.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from awesopt.config import Configuration
from awesopt.curve.power_curve import CurveMeta, PowerCurve, cycle_folder
from awesopt.curve.records import families_from_records, point_from_record, points_from_csv
from awesopt.curve.store import point_disagreement
from awesopt.cycle.integrity import CYCLES_LIMIT, CycleReader
from awesopt.cycle.summary import Grid
from awesopt.errors import DataError, read_user_text
from awesopt.files import parse_json
from awesopt.model.units import KWH, column_name

#: The results schemas this version reads (:data:`awesopt.outputs.folder.RESULTS_SCHEMA`; 1:
#: awesopt 0.11.0 and earlier, whose ``summary.json`` has no schema and no point records).
READABLE_SCHEMAS = (1, 2)


def read_json_object(path: Path, what: str) -> dict:
    """A JSON object from a results file (``summary.json``, ``manifest.json``).

    Raises
    ------
    DataError
        Missing, unreadable, too large, nested too deep, not JSON or not an object.
    """
    text = read_user_text(path, what, DataError, "record")
    try:
        document = parse_json(text)
    except ValueError as exc:
        raise DataError(f"{path}: {what} is not JSON ({str(exc)[:120]})") from None
    if not isinstance(document, dict):
        raise DataError(f"{path}: {what} is not a JSON object")
    return document


def _schema(folder: Path, summary: dict) -> int:
    """The folder's results schema (1 where ``summary.json`` names none)."""
    schema = summary.get("results_schema", 1)
    if schema not in READABLE_SCHEMAS:
        raise DataError(f"{folder}: results schema {schema!r}; this awesopt reads "
                        f"{', '.join(map(str, READABLE_SCHEMAS))} (a newer awesopt wrote it)")
    return schema


def read_curve(folder: Path, summary: dict, configuration: Configuration) -> PowerCurve:
    """The power curve of a finished results folder, its cycles checked (module description);
    ``configuration``: the folder's (its grid, where the summary names none)."""
    schema = _schema(folder, summary)
    csv_points = points_from_csv(read_user_text(folder / "power_curve.csv", "the power curve",
                                                DataError, "power curve"),
                                 str(folder / "power_curve.csv"))
    if schema >= 2:
        records = summary.get("point_records")
        if not isinstance(records, list):
            raise DataError(f"{folder / 'summary.json'}: no point records (results schema 2)")
        points = [point_from_record(r) for r in records]
        if [p.wind_speed_reference for p in points] != [p.wind_speed_reference for p in csv_points]:
            raise DataError(f"{folder}: summary.json and power_curve.csv name other wind speeds")
    else:
        points = csv_points
    grid = summary.get("numerics") or {}
    asked = summary.get("wind_speed_grid", {})
    numerics = configuration.numerics
    meta = CurveMeta(Grid(**grid) if grid else Grid(numerics.intervals, numerics.degree), dict(summary.get("sweep_phases_s", {})),
                     int(summary.get("consistency_rounds") or 0),
                     families_from_records(summary.get("families", [])),
                     tuple(asked.get(column_name("asked_wind_speeds"), ())),
                     bool(asked.get("adaptive", False)))
    curve = PowerCurve(points, meta=meta)
    curve.cycles = _cycles(folder, curve)
    return curve


def _cycles(folder: Path, curve: PowerCurve) -> dict:
    """The cycles ``power_curve.csv`` names, each checked against its point and itself."""
    cycles, read = {}, CycleReader(CYCLES_LIMIT)
    for point in curve.points:
        if point.status not in ("verified", "unverified"):
            continue
        where = folder / cycle_folder(point.wind_speed_reference)
        cycle = read(where)
        why = point_disagreement(point, cycle)
        if why is None and cycle.wind_speed_reference != point.wind_speed_reference:
            why = f"its wind speed is {cycle.wind_speed_reference!r}"
        if why is not None:
            raise DataError(f"{where}: the cycle disagrees with power_curve.csv ({why})")
        cycles[point.wind_speed_reference] = cycle
    return cycles


@dataclass(frozen=True)
class FinishedFolder:
    """What a finished assessment's folder holds, as read (:func:`read_folder`)."""

    configuration: Configuration
    curve: PowerCurve
    resources: list                      #: the wind resources of ``summary.json``
    rated_power: float | None            #: P_max of the capacity factor [W]
    household_energy: float              #: [J per year]
    quasi_steady: dict[float, float]     #: the quasi-steady model's power at the points [W]


def read_folder(folder: str | Path) -> FinishedFolder:
    """A finished assessment's folder (module description); the assessment is made from it by
    :meth:`awesopt.energy.assessment.Assessment.load`.

    Raises
    ------
    DataError
        A file missing, unreadable, of a newer schema, or disagreeing with another (named), or
        a folder whose run did not finish.
    """
    from awesopt.config import load
    from awesopt.energy.wind_resource import resource_from_record

    folder = Path(folder)
    manifest = read_json_object(folder / "manifest.json", "the manifest")
    if manifest.get("state", "complete") != "complete":
        raise DataError(f"{folder}: the run that writes it has not finished; rerun it to finish")
    summary = read_json_object(folder / "summary.json", "the summary")
    configuration = load(folder / "config.toml")
    curve = read_curve(folder, summary, configuration)
    try:
        resources = [resource_from_record(r) for r in summary["wind_resources"]]
        first = summary["wind_resources"][0] if summary["wind_resources"] else {}
        return FinishedFolder(configuration, curve, resources,
                              first.get(column_name("rated_power")),
                              first.get("household_energy_kWh", 3500.0) * KWH,
                              _quasi_steady(summary, curve))
    except (KeyError, TypeError, ValueError, AttributeError, IndexError) as exc:
        raise DataError(f"{folder / 'summary.json'}: not an assessment's summary "
                        f"({type(exc).__name__}: {str(exc)[:120]})") from None


def _quasi_steady(summary: dict, curve: PowerCurve) -> dict[float, float]:
    """The quasi-steady model's power at the verified points [W]: as written (schema 2), or
    from the ratios of schema 1."""
    if "quasi_steady_power_W" in summary:
        return {float(r[column_name("wind_speed_reference")]): float(r["power_W"])
                for r in summary["quasi_steady_power_W"]}
    power = {p.wind_speed_reference: p.power for p in curve.points}
    return {float(r[column_name("wind_speed_reference")]):
            power[float(r[column_name("wind_speed_reference")])] / float(r["ratio"])
            for r in summary.get("quasi_steady_ratio", []) if float(r["ratio"]) != 0
            and math.isfinite(float(r["ratio"]))}
