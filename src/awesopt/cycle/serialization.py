"""Results on disk: a cycle as JSON (summary, status, checks) and CSV (trajectories), units in the
names (read and written by the store and the outputs alike)."""

from __future__ import annotations

import csv
import io as _io
import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from awesopt import __version__
from awesopt.cycle.families import SAME_POWER, features
from awesopt.cycle.result import CycleResult, StepReport
from awesopt.cycle.summary import CycleSummary, Grid
from awesopt.cycle.verification import Checks
from awesopt.files import parse_json, read_regular, write_atomically
from awesopt.model.units import column_name
from awesopt.model.variables import ALGEBRAIC, CONTROLS, OUTPUTS, STATES

CYCLE_JSON = "cycle.json"
TRAJECTORY_CSV = "trajectory.csv"


def cycle_to_dict(result: CycleResult) -> dict:
    """The JSON document of a cycle: status, summary with units in the key names, checks."""
    doc = {
        "awesopt_version": __version__,
        "status": result.status,
        "message": result.message,
        column_name("wind_speed_reference"): result.wind_speed_reference,
    }
    doc.update({column_name(k): v for k, v in result.summary.as_dict().items()})
    doc.update({
        "iterations": result.iterations,
        column_name("build_time"): result.build_time,
        column_name("solve_time"): result.solve_time,
        "steps": [asdict(s) for s in result.steps],
        "numerics": asdict(result.grid) if result.grid else {},
        "checks": result.checks.to_dict() if result.checks else None,
    })
    if result.guess:                          # a searched cycle: its start and the others found
        doc["guess"] = result.guess
        doc["others"] = {name: {"status": o.status, column_name("average_power_electrical"):
                                o.average_power} for name, o in result.others.items()}
    return doc


def cycle_texts(result: CycleResult) -> tuple[str, str]:
    """The two files of a cycle as text: the JSON document and the trajectory CSV."""
    columns = [("time", result.time)]
    columns += [(n, result.states[n]) for n in STATES]
    columns += [(n, result.algebraic[n]) for n in ALGEBRAIC]
    columns += [(n, result.controls[n]) for n in CONTROLS]
    columns += [(n, result.outputs[n]) for n in OUTPUTS]
    table = _io.StringIO(newline="")
    writer = csv.writer(table)
    writer.writerow([column_name(n) for n, _ in columns])
    for row in zip(*[values for _, values in columns]):
        writer.writerow([repr(float(v)) for v in row])
    return json.dumps(cycle_to_dict(result), indent=2) + "\n", table.getvalue()


def save_cycle(result: CycleResult, directory: str | Path) -> tuple[Path, Path]:
    """Write ``cycle.json`` and ``trajectory.csv`` into ``directory`` (created if needed), each
    atomically."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    document, trajectory = cycle_texts(result)
    return (write_atomically(directory / CYCLE_JSON, document),
            write_atomically(directory / TRAJECTORY_CSV, trajectory))


def load_cycle(directory: str | Path, cycle_file: str = CYCLE_JSON,
               trajectory_file: str = TRAJECTORY_CSV) -> CycleResult:
    """Load a cycle written by :func:`save_cycle` (or stored under other file names); each file
    must be a regular file (not a link) within :data:`awesopt.files.SIZE_LIMITS` ``["cycle"]``."""
    directory = Path(directory)
    return cycle_from_texts(*(read_regular(directory / name, "cycle", follow_links=False)
                              .decode("utf-8") for name in (cycle_file, trajectory_file)))


def cycle_from_texts(document: str, trajectory: str) -> CycleResult:
    """The cycle of the two texts :func:`cycle_texts` made (``cycle.json``, ``trajectory.csv``)."""
    doc = parse_json(document)
    rows = list(csv.reader(_io.StringIO(trajectory, newline="")))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    column = {name: data[:, i] for i, name in enumerate(header)}

    def pick(names):
        return {n: column[column_name(n)] for n in names}

    return CycleResult(
        wind_speed_reference=doc[column_name("wind_speed_reference")],
        status=doc["status"], message=doc["message"],
        steps=[StepReport(**s) for s in doc["steps"]],
        build_time=doc[column_name("build_time")], solve_time=doc[column_name("solve_time")],
        time=column[column_name("time")], states=pick(STATES), controls=pick(CONTROLS),
        algebraic=pick(ALGEBRAIC), outputs=pick(OUTPUTS),
        summary=CycleSummary(*[doc[column_name(k)] for k in CycleSummary.names()]),
        checks=Checks.from_dict(doc["checks"]) if doc["checks"] else None,
        grid=Grid(**doc["numerics"]) if doc["numerics"] else None)


def summary_table(result: CycleResult) -> str:
    """A human-readable summary of a cycle (kW and kN where that reads better)."""
    s = result.summary.as_dict()
    lines = [
        f"reference wind speed              {result.wind_speed_reference:8.2f} m/s",
        f"status                            {result.status} ({result.message})",
        f"average electrical power          {s['average_power_electrical'] / 1e3:8.2f} kW",
        f"average mechanical power          {s['average_power_mechanical'] / 1e3:8.2f} kW",
        f"period                            {s['period']:8.2f} s",
        f"energy per cycle                  {s['energy_per_cycle'] / 3600.0:8.2f} Wh",
        f"reel-out: power, time             {s['reel_out_power'] / 1e3:8.2f} kW, {s['reel_out_time']:.1f} s",
        f"reel-in: power, time              {s['reel_in_power'] / 1e3:8.2f} kW, {s['reel_in_time']:.1f} s",
        f"maximum tension                   {s['tension_max'] / 1e3:8.2f} kN",
        f"tether length                     {s['tether_length_min']:8.1f} to {s['tether_length_max']:.1f} m",
        f"altitude                          {s['altitude_min']:8.1f} to {s['altitude_max']:.1f} m",
        f"IPOPT iterations                  {result.iterations:8d} "
        + "(" + ", ".join(f"{st.name} {st.iterations}" for st in result.steps) + ")",
        f"build / solve time                {result.build_time:8.2f} s / {result.solve_time:.2f} s",
    ]
    if result.checks is not None:
        c = result.checks
        lines.append(f"checks                            {'passed' if c.passed else 'FAILED'}: "
                     f"re-simulated power {c.resimulated_average_power / 1e3:.2f} kW "
                     f"({100 * c.value('power'):.2f} %), interval position "
                     f"{100 * c.value('interval_position'):.2f} %, path bounds "
                     f"{c.value('path_bounds'):.2f} of their allowance")
        lines.extend(f"  failed: {f}" for f in c.failures)
    if result.guess:
        lines.append(f"start, family                     {result.guess}: {_family(result)}")
    for name, other in result.others.items():
        label = "another start, no optimum  "
        if other.status in ("verified", "unverified"):
            label = ("the same optimum, again    " if _same_optimum(result, other)
                     else "another optimum at this speed")
        lines.append(f"  {label}   {name}: {_family(other)}")
    return "\n".join(lines)


def _same_optimum(a: CycleResult, b: CycleResult) -> bool:
    """Two converged cycles of one family and (within :data:`~awesopt.cycle.families.SAME_POWER`)
    one power."""
    return (features(a).same_family(features(b)) and abs(a.average_power - b.average_power)
            <= SAME_POWER * abs(a.average_power))


def _family(result: CycleResult) -> str:
    """A result's power, status and family features, in one phrase."""
    if result.status not in ("verified", "unverified"):
        return result.message
    text = f"{result.average_power / 1e3:.2f} kW, {features(result).describe()}"
    return text if result.verified else f"{text} ({result.status})"



