"""The outputs of ``awesopt validate``: ``validation.csv`` and ``validation.json`` (every check
and error figure), the figures, ``validation.html`` (opens offline, the figures embedded),
``refit.toml`` (the configuration with the refitted coefficients, never a preset), the optimum's
cycle in ``cycles/w_XX.XX/``, ``config.toml`` and ``manifest.json``."""

from __future__ import annotations

import base64
import csv
import html
import io
import json
import math
from datetime import datetime, timezone
from pathlib import Path

from awesopt import __version__
from awesopt.config import dumps
from awesopt.curve.power_curve import cycle_folder
from awesopt.cycle.families import features
from awesopt.cycle.serialization import CYCLE_JSON, TRAJECTORY_CSV, save_cycle
from awesopt.files import write_atomically
from awesopt.outputs.report import _STYLE
from awesopt.outputs.validation_figures import FIGURES, save_validation_figures
from awesopt.outputs.write import held, write_configuration
from awesopt.validation.validate import SECTIONS, FlightValidation

#: The kind of results folder (:data:`awesopt.outputs.folder.KIND_FILES`).
KIND = "validation"

#: The columns of ``validation.csv``.
COLUMNS = ("section", "name", "value", "unit", "bound", "passed", "note")

_HEADINGS = {"data": "The data, read and checked",
             "forces": "Forces and moments: the model along the measured flight",
             "prediction": "Short-horizon prediction from measured states",
             "optimum": "The flown cycle beside the optimum at the flight's wind",
             "envelope": "The flight against the configuration's envelope"}


def _number(value) -> str:
    if value is None:
        return ""
    return repr(float(value)) if math.isfinite(value) else "nan"


def validation_table(v: FlightValidation) -> str:
    """``validation.csv``: a row per check and error figure (:data:`COLUMNS`)."""
    out = io.StringIO(newline="")
    writer = csv.writer(out)
    writer.writerow(COLUMNS)
    for m in v.metrics:
        writer.writerow([m.section, m.name, _number(m.value), m.unit, _number(m.bound),
                         "" if m.passed is None else str(m.passed).lower(), m.note])
    return out.getvalue()


def validation_record(v: FlightValidation) -> dict:
    """``validation.json``: the flight, the wind, the refit, the optimum's summary and every
    row of the table."""
    f, w = v.flight, v.wind
    cycle = v.cycle
    return {
        "awesopt": __version__, "flight": f.source, "configuration": v.configuration.name,
        "samples": f.samples, "duration_s": f.duration, "winch_delay_s": f.delay.seconds,
        "failed_checks": [m.name for m in v.failed_checks()],
        "wind": {"speed_m_s": w.speed, "altitude_m": w.altitude,
                 "azimuth_deg": math.degrees(w.azimuth) % 360.0,
                 "fitted_shear_exponent": w.shear_exponent,
                 "fitted_shear_exponent_error": w.shear_error,
                 "model_shear_exponent": w.model_exponent,
                 "reference_wind_speed_m_s": w.reference_speed},
        "refit": [{"group": fit.group, "rms_before": fit.rms_before, "rms_after": fit.rms_after,
                   "coefficients": {p: {"preset": a, "refit": b}
                                    for p, (a, b) in fit.changes.items()}} for fit in v.fits],
        "optimum": (None if cycle is None else
                    {"status": cycle.status,
                     "family": features(cycle).describe() if cycle.verified else None,
                     "wind_speed_reference_m_s": cycle.wind_speed_reference,
                     "cycle": f"{cycle_folder(cycle.wind_speed_reference)}/{CYCLE_JSON}",
                     **({k: float(x) for k, x in cycle.summary.as_dict().items()}
                        if cycle.verified else {})}),
        "metrics": [m.as_dict() for m in v.metrics],
    }


def _rows(v: FlightValidation, section: str) -> str:
    cells = []
    for m in v.metrics:
        if m.section != section:
            continue
        mark = {True: "yes", False: '<span class="bad">no</span>', None: ""}[m.passed]
        bound = "" if m.bound is None else f"{m.bound:.4g}"
        cells.append(f"<tr><td>{html.escape(m.name)}</td><td>{m.value:.4g}</td>"
                     f"<td>{html.escape(m.unit)}</td><td>{bound}</td><td>{mark}</td>"
                     f"<td style='text-align:left'>{html.escape(m.note)}</td></tr>")
    return "".join(cells)


def write_validation_report(v: FlightValidation, path, figures: list[Path]) -> Path:
    """``validation.html``: the tables by section and the figures embedded (opens offline)."""
    f = v.flight
    images = "".join(
        f'<p><img alt="{html.escape(p.stem)}" style="max-width:100%" '
        f'src="data:image/png;base64,{base64.b64encode(p.read_bytes()).decode()}"></p>'
        for p in figures)
    failed = v.failed_checks()
    verdict = (f'<p class="bad"><b>{len(failed)} checks of the data failed:</b> '
               + html.escape("; ".join(m.name for m in failed)) + "</p>") if failed else \
        "<p>Every check of the data's reading passed.</p>"
    sections = "".join(
        f"<h2>{_HEADINGS[s]}</h2><table><tr><th>quantity</th><th>value</th><th>unit</th>"
        f"<th>bound</th><th>within</th><th>note</th></tr>{_rows(v, s)}</table>"
        for s in SECTIONS)
    text = f"""<!DOCTYPE html><html><head><meta charset="utf-8">
<title>awesopt validation: {html.escape(v.configuration.name)}</title><style>{_STYLE}</style>
</head><body>
<h1>{html.escape(v.configuration.name)} against a measured flight</h1>
<p><code>{html.escape(f.source)}</code>: {f.samples} samples at 50 Hz on the navigation's clock
({f.duration:.1f} s cycle; the winch's signals {f.delay.seconds:.2f} s late, found from the data
and removed). awesopt {__version__}, written
{datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")}.</p>
{verdict}
{sections}
<h2>Figures</h2>{images}
<h2>Refitted coefficients</h2>
<p><code>refit.toml</code> beside this report is the configuration with the coefficients of the
forces table refitted to this flight; the preset is unchanged. They hold over the angles of
attack flown (the forces table says which); an optimal cycle flies beyond them, so what
<code>awesopt cycle --config refit.toml --wind 10 --out DIR</code> gives is an extrapolation,
not a corrected curve.</p>
</body></html>
"""
    return write_atomically(path, text)


def write_validation(v: FlightValidation, out, figures: bool = True) -> list[Path]:
    """Every output of a validation into ``out`` (a path or a held results folder)."""
    cycle = v.cycle
    cycle_files = ([f"{cycle_folder(cycle.wind_speed_reference)}/{n}"
                    for n in (CYCLE_JSON, TRAJECTORY_CSV)] if cycle is not None else [])
    with held(out, KIND, v.configuration) as folder:
        root = folder.path
        names = ["validation.csv", "validation.json", "validation.html", "refit.toml",
                 "config.toml", *cycle_files, *(FIGURES if figures else ())]
        folder.claim(names)
        written = [write_atomically(root / "validation.csv", validation_table(v)),
                   write_atomically(root / "validation.json",
                                    json.dumps(validation_record(v), indent=2) + "\n"),
                   write_atomically(root / "refit.toml", dumps(v.refitted())),
                   write_configuration(root, v.configuration)]
        if cycle is not None:
            written += save_cycle(cycle, root / cycle_folder(cycle.wind_speed_reference))
        shown = save_validation_figures(v, root) if figures else []
        written += shown
        written.append(write_validation_report(v, root / "validation.html", shown))
        written.append(folder.finish(written))
    return written
