"""A study's results: each case's assessment, the cases that failed with their reasons, and the
table of cases (one row each: the varied values, AEP and capacity factor per resource, rated
power, cut-in and cut-out)."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from awesopt import config as config_module
from awesopt.energy.assessment import Assessment
from awesopt.model.units import MWH, column_name
from awesopt.study.spec import Case, Study, slug


@dataclass
class CaseResult:
    """A solved case: its assessment and how long the worker took [s]."""

    case: Case
    assessment: Assessment
    seconds: float


#: The curve's figures in the table (each column named with its unit: ``rated_power_W``).
FIGURES = ("rated_power", "rated_wind_speed", "cut_in_wind_speed", "cut_out_wind_speed")
#: The column of a case's wall time in its worker [s].
RUN_TIME = "run_time_s"


class StudyIncomplete(RuntimeError):
    """Some cases failed; ``result`` holds the others (their outputs are written)."""

    def __init__(self, message: str, result: "StudyResult"):
        super().__init__(message)
        self.result = result


@dataclass
class StudyResult:
    """A finished study: its cases' results (in the study's order), the cases that failed with
    their reasons, and the table of cases.

    Attributes
    ----------
    study : Study
    results : list of CaseResult
        The cases that finished, in the study's order.
    folder : Path
        Where its outputs are.
    failures : dict
        Case key -> why that case has no result (it is a row of the table all the same).
    """

    study: Study
    results: list[CaseResult]
    folder: Path
    failures: dict[str, str] = field(default_factory=dict)

    @property
    def table(self):
        """One row per case of the study (a pandas DataFrame): the varied values, AEP and
        capacity factor per resource, rated power and speed, cut-in, cut-out, points, run time,
        and for a failed case its reason in ``error`` (empty for the others)."""
        import pandas as pd

        done = {r.case.key: r for r in self.results}
        rows = [_row(self.study, done[c.key]) if c.key in done
                else _failed_row(self.study, c, self.failures.get(c.key, "not run"))
                for c in self.study.cases if c.key in done or c.key in self.failures]
        return pd.DataFrame(rows, columns=_columns(self.study))


def _columns(study: Study) -> list[str]:
    """The table's columns, in order (they exist whether or not any case finished)."""
    labels = [_resource_label(r.name) for r in study.resources]
    return ["case", *study.fields,
            *(c for label in labels for c in (f"aep_{label}_MWh", f"capacity_factor_{label}")),
            *map(column_name, FIGURES), "points_verified", "points_failed", RUN_TIME, "error"]


def _varied(study: Study, case: Case) -> dict:
    return {f: case.values[f] if f in case.values else _base_value(study, f)
            for f in study.fields}


def _row(study: Study, result: CaseResult) -> dict:
    pc = result.assessment.power_curve
    row = {"case": result.case.name, **_varied(study, result.case)}
    for y in result.assessment.yields:
        label = _resource_label(y.resource.name)
        row[f"aep_{label}_MWh"] = y.annual_energy / MWH
        row[f"capacity_factor_{label}"] = y.capacity_factor
    counts = pc.status_counts
    figures = (pc.rated_power, pc.rated_wind_speed, pc.cut_in, pc.cut_out)
    row.update({column_name(name): value for name, value in zip(FIGURES, figures)})
    row.update({"points_verified": counts["verified"],
                "points_failed": counts["failed"] + counts["unverified"],
                RUN_TIME: result.seconds, "error": result.assessment.problem or ""})
    return row


def _failed_row(study: Study, case: Case, reason: str) -> dict:
    """The row of a case without a result: its values and the reason, no figures."""
    return {"case": case.name, **_varied(study, case), "error": reason}


def _base_value(study: Study, field: str):
    """A varied field's value in the base (the span factor of the base is 1)."""
    if field == "span_factor":
        return 1.0
    return config_module.value_at(study.cases[0].configuration, field)


def _resource_label(name: str) -> str:
    match = re.match(r"IEC class (I+)", name)
    return f"class_{match.group(1)}" if match else slug(name).replace(".", "_")
