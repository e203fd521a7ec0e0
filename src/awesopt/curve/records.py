"""A power curve read back from what a run wrote, solving nothing: its points from
``summary.json``'s records (results schema 2) or from the rows of ``power_curve.csv`` (any
release), its families from ``summary.json``. The inverse of
:meth:`awesopt.curve.power_curve.PowerCurve.to_csv` and of
:meth:`~awesopt.curve.power_curve.FamilyRow.as_record`.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
import re

from awesopt.curve.power_curve import (
    FAMILY_COLUMNS,
    PHASES,
    Alternative,
    FamilyRow,
    PowerCurvePoint,
    Provenance,
)
from awesopt.cycle.summary import CycleSummary
from awesopt.errors import DataError
from awesopt.model.units import column_name

#: The columns of ``power_curve.csv`` this reader needs (every release since 0.4.0 writes them).
COLUMNS = ([column_name("wind_speed_reference"), "status"]
           + [column_name(c) for c in CycleSummary.names()]
           + ["strokes", "winding", "family", "other_family", column_name("other_family_power"),
              "iterations", column_name("solve_time"), "source", "reason", "cycle"])

_WARM = re.compile(r"warm from (?P<origin>\S+) m/s(?: via (?P<via>[^\[]+?) m/s)?"
                   r"(?: on (?P<intervals>\d+) intervals)?$")


def provenance_from_text(text: str) -> Provenance:
    """The :class:`Provenance` whose text (:meth:`Provenance.__str__`, the ``source`` column) is
    ``text``; the warm start's cycle digest is not in the text and stays empty.

    Raises
    ------
    DataError
        Where the text is not one a provenance writes.
    """
    family = ""
    if text.endswith("]") and " [" in text:
        text, family = text[:text.rindex(" [")], text[text.rindex(" [") + 2:-1]
    phase, _, rest = text.partition(": ")
    if not rest:                                  # a point without a start: "envelope"
        if phase not in PHASES:
            raise DataError(f"source {text!r}: not a phase of a sweep")
        return Provenance(phase, "none", family=family)
    if phase not in PHASES:
        raise DataError(f"source {text!r}: not a phase of a sweep")
    if rest == "cold":
        return Provenance(phase, "cold", family=family)
    warm = _WARM.fullmatch(rest)
    if warm is None:
        if rest == phase:
            return Provenance(phase, "given", family=family)
        raise DataError(f"source {text!r}: not a provenance awesopt writes")
    via = tuple(float(v) for v in warm["via"].split(", ")) if warm["via"] else ()
    return Provenance(phase, "warm", float(warm["origin"]), "", via, family,
                      int(warm["intervals"] or 0))


def points_from_csv(text: str, where: str) -> list[PowerCurvePoint]:
    """The points of a ``power_curve.csv`` awesopt wrote (``where`` names it in messages).

    Raises
    ------
    DataError
        Naming the line and column that is not what awesopt writes.
    """
    rows = list(csv.reader(io.StringIO(text, newline="")))
    if not rows or rows[0] != COLUMNS:
        missing = [c for c in COLUMNS if not rows or c not in rows[0]]
        raise DataError(f"{where}: not a power_curve.csv of awesopt (columns "
                        f"{', '.join(missing[:3]) or 'in another order'} expected)")
    points = []
    for line, row in enumerate(rows[1:], 2):
        if len(row) != len(COLUMNS):
            raise DataError(f"{where}: line {line} has {len(row)} columns, expected {len(COLUMNS)}")
        try:
            points.append(_point(dict(zip(COLUMNS, row))))
        except (ValueError, TypeError) as exc:
            raise DataError(f"{where}: line {line}: {str(exc)[:200]}") from None
    return points


def _point(row: dict[str, str]) -> PowerCurvePoint:
    summary = CycleSummary(*[float(row[column_name(c)]) for c in CycleSummary.names()])
    other = row["other_family"]
    alternative = Alternative(other, float(row[column_name("other_family_power")])) if other else None
    wind = float(row[column_name("wind_speed_reference")])
    if not (math.isfinite(wind) and wind >= 0):
        raise ValueError(f"wind speed {wind!r} is not a number >= 0")
    return PowerCurvePoint(wind, row["status"], row["reason"], provenance_from_text(row["source"]),
                           summary, int(row["iterations"]), float(row[column_name("solve_time")]),
                           int(row["strokes"]), int(row["winding"]), alternative)


def point_from_record(record: dict) -> PowerCurvePoint:
    """A point from its record in ``summary.json`` (:func:`dataclasses.asdict` of it).

    Raises
    ------
    DataError
        Where the record's fields are not those of a point.
    """
    names = {f.name for f in dataclasses.fields(PowerCurvePoint)}
    if not isinstance(record, dict) or set(record) != names:
        raise DataError("a point's record does not have the fields of a point")
    try:
        return PowerCurvePoint(**record)
    except (TypeError, ValueError, KeyError) as exc:
        raise DataError(f"a point's record is not a point ({str(exc)[:200]})") from None


def families_from_records(records) -> list[FamilyRow]:
    """The search's families from ``summary.json``'s ``families`` (their ``families.csv`` names).

    Raises
    ------
    DataError
        Where a record does not have a family's fields.
    """
    names = {FAMILY_COLUMNS.get(f.name, f.name): f.name for f in dataclasses.fields(FamilyRow)}
    rows = []
    for record in records if isinstance(records, list) else []:
        if not isinstance(record, dict) or set(record) != set(names):
            raise DataError("a family's record does not have the fields of a family")
        try:
            rows.append(FamilyRow(**{names[k]: v for k, v in record.items()}))
        except TypeError as exc:
            raise DataError(f"a family's record is not a family ({exc})") from None
    return rows
