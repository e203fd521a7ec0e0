"""A row of a validation's table: a check of the data or an error figure of the model."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Metric:
    """One row of a validation's table: a check of the data or an error figure of the model.

    Attributes
    ----------
    section : str
        ``data``, ``forces``, ``prediction``, ``optimum`` or ``envelope``.
    name : str
        What is measured, in words.
    value : float
        Its value, in ``unit``.
    unit : str
    bound : float or None
        The check's limit (a check passes when ``value`` is within it), or None for a figure.
    passed : bool or None
        The check's outcome (None for a figure).
    note : str
        What it means, or how it is computed.
    """

    section: str
    name: str
    value: float
    unit: str
    bound: float | None = None
    passed: bool | None = None
    note: str = ""

    def as_dict(self) -> dict:
        return {"section": self.section, "name": self.name, "value": self.value,
                "unit": self.unit, "bound": self.bound, "passed": self.passed, "note": self.note}


def check(section: str, name: str, value: float, unit: str, bound: float, note: str = "",
          below: bool = True) -> Metric:
    """A :class:`Metric` that passes when ``value`` <= ``bound`` (or >= with ``below=False``)."""
    value = float(value)
    return Metric(section, name, value, unit, float(bound),
                  bool(value <= bound if below else value >= bound), note)
