"""A power curve read from a CSV file: awesopt's own ``power_curve.csv`` (its verified rows), or
any curve, a wind turbine's say, whose columns name their units. What a run wrote is read back
whole (points, provenance, families) by :mod:`awesopt.curve.records`."""

from __future__ import annotations

import csv
import math
import warnings
from pathlib import Path

import numpy as np

from awesopt.errors import AwesoptWarning, DataError, read_user_text
from awesopt.model.units import column_name

#: Units a power column may declare (suffix ``_W``, ``_kW``, ``_MW`` or ``[kW]``...) -> factor to W.
POWER_UNITS = {"W": 1.0, "kW": 1e3, "MW": 1e6}
#: Spellings of m/s a wind-speed column may declare.
WIND_UNITS = ("m_s", "m/s", "mps")
#: A power curve whose largest |P| in W lies outside this range gets a warning: its declared unit
#: is probably wrong (a kW curve under _W, say) [W].
PLAUSIBLE_POWER = (100.0, 2e10)


def _declared_unit(name: str) -> str | None:
    """The unit a column name declares: ``power_kW`` -> ``kW``, ``power [kW]`` -> ``kW``."""
    name = name.strip()
    if name.endswith("]") and "[" in name:
        return name[name.rindex("[") + 1:-1].strip()
    for unit in (*WIND_UNITS, *POWER_UNITS):
        if name.endswith("_" + unit):
            return unit
    return None


def _kept_status(path: Path, header: list[str], rows: list) -> str:
    """The status of the rows of awesopt's own curve file that make the curve: ``verified``, or
    ``estimated`` for a quasi-steady curve (with a warning that says what it is)."""
    if "model" not in header:
        return "verified"
    i = header.index("model")
    if not any(len(r) > i and r[i] == "quasi-steady" for _, r in rows):
        return "verified"
    warnings.warn(f"{path}: a quasi-steady estimate (awesopt assess --model quasi-steady), not "
                  "verified cycles", AwesoptWarning, stacklevel=3)
    return "estimated"


def read_power_curve(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Wind speeds [m/s] and power [W] from a CSV power curve.

    Either awesopt's own ``power_curve.csv`` (verified rows only; of a quasi-steady curve, its
    estimated rows, with a warning that says so) or any curve, e.g. a wind
    turbine's, whose first two columns are the wind speed and the power, each naming its unit in
    the header: ``wind_m_s`` (or ``[m/s]``, ``_mps``) and ``power_W``, ``_kW`` or ``_MW`` (or
    ``[kW]``...). Lines starting with ``#`` are comments.

    Raises
    ------
    DataError
        Unreadable or non-UTF-8 file, a header without units, a row that is not numbers, a
        non-finite or negative wind speed, non-finite power, wind speeds that do not increase
        strictly, or fewer than two usable rows.

    Warns
    -----
    AwesoptWarning
        When the largest |P| does not fit the declared unit (outside :data:`PLAUSIBLE_POWER`).
    """
    path = Path(path)
    text = read_user_text(path, "the power curve", DataError, "power curve")
    numbered = [(n, ln) for n, ln in enumerate(text.splitlines(), 1)
                if ln.strip() and not ln.lstrip().startswith("#")]
    if not numbered:
        raise DataError(f"{path}: no header and no rows; expected a wind-speed and a power column")
    header = [h.strip() for h in next(csv.reader([numbered[0][1]]))]
    rows = [(n, next(csv.reader([ln]))) for n, ln in numbered[1:]]
    own_w, own_p = column_name("wind_speed_reference"), column_name("average_power_electrical")
    if own_w in header and own_p in header and "status" in header:
        iw, ip, ist = header.index(own_w), header.index(own_p), header.index("status")
        kept = _kept_status(path, header, rows)
        body = [(n, r) for n, r in rows if len(r) > ist and r[ist] == kept]
        scale, what = 1.0, f"{kept} row"
    else:
        if len(header) < 2:
            raise DataError(f"{path}: expected two columns, wind speed [m/s] and power [W, kW or MW]")
        iw, ip = 0, 1
        if _declared_unit(header[0]) not in WIND_UNITS:
            raise DataError(f"{path}: the wind-speed column {header[0]!r} must name its unit, "
                            "e.g. wind_speed_m_s or 'wind speed [m/s]'")
        unit = _declared_unit(header[1])
        if unit not in POWER_UNITS:
            raise DataError(f"{path}: the power column {header[1]!r} must name its unit as a "
                            "suffix _W, _kW or _MW (or [W], [kW], [MW])")
        body, scale, what = rows, POWER_UNITS[unit], "row"
    data, lines = [], []
    for line, row in body:
        try:
            w, p = float(row[iw]), float(row[ip])
        except (ValueError, IndexError):
            raise DataError(f"{path}: line {line} is not numbers in the columns "
                            f"{header[iw]!r} and {header[ip]!r}: {','.join(row)!r}") from None
        if not (math.isfinite(w) and w >= 0):
            raise DataError(f"{path}: line {line}: wind speed {w!r} must be a finite number >= 0")
        if not math.isfinite(p):
            raise DataError(f"{path}: line {line}: power {p!r} is not a finite number")
        data.append((w, p * scale))
        lines.append(line)
    if len(data) < 2:
        raise DataError(f"{path}: {len(data)} {what}{'' if len(data) == 1 else 's'}; a power curve "
                        "needs at least two")
    w, p = np.array(data).T
    steps = np.flatnonzero(np.diff(w) <= 0)
    if steps.size:
        i = int(steps[0])
        kind = "repeats" if w[i + 1] == w[i] else "is below"
        raise DataError(f"{path}: wind speeds must increase strictly: {w[i + 1]:g} m/s {kind} "
                        f"{w[i]:g} m/s (lines {lines[i]} and {lines[i + 1]})")
    peak = float(np.max(np.abs(p)))
    if not (PLAUSIBLE_POWER[0] <= peak <= PLAUSIBLE_POWER[1]):
        warnings.warn(f"{path}: column {header[ip]!r}: the largest |power| is {peak:.4g} W, "
                      f"outside {PLAUSIBLE_POWER[0]:g} W to {PLAUSIBLE_POWER[1]:.0e} W for a "
                      "power curve: is the unit in the header right?", AwesoptWarning, stacklevel=2)
    return w, p


