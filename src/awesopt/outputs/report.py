"""The HTML report of an assessment (summary table, figures, assumptions) and of a study; each opens
offline, with plotly.js once per results folder or study (:data:`PLOTLY_SCRIPT`) beside it."""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path
from typing import TYPE_CHECKING

from awesopt import __version__
from awesopt.energy.aep import HOUSEHOLD_ENERGY
from awesopt.files import write_atomically
from awesopt.model.units import KWH, MWH

if TYPE_CHECKING:                            # annotations only: the study is computed elsewhere
    from awesopt.energy.assessment import Assessment
    from awesopt.energy.summary import AssessmentSummary
    from awesopt.study.result import StudyResult

#: The file of plotly.js that the reports' 3-D views load (about 4 MB; one copy a folder or study).
PLOTLY_SCRIPT = "plotly.min.js"

_STYLE = """body{font-family:sans-serif;max-width:60em;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:.3em .6em;text-align:right}
th{background:#eee}td:first-child,th:first-child{text-align:left}.bad{color:#a00}"""


def _fmt(value, digits=2):
    return "&ndash;" if value is None or (isinstance(value, float) and not math.isfinite(value)) \
        else f"{value:.{digits}f}"


def shown_speeds(curve) -> list[float]:
    """The wind speeds whose cycles a report shows [m/s]: the lowest verified speed of net
    positive power (cut-in), 10 m/s, the rated wind speed and the last verified speed (near
    cut-out), those that have a verified cycle, each once."""
    verified = [p.wind_speed_reference for p in curve.points
                if p.verified and p.wind_speed_reference in curve.cycles]
    if not verified:
        return []
    positive = [p.wind_speed_reference for p in curve.points
                if p.wind_speed_reference in verified and p.power > 0]
    wanted = [positive[0] if positive else verified[0], 10.0, curve.rated_wind_speed, verified[-1]]
    return sorted({w for w in wanted if w in verified})


def flight_path_3d(cycle) -> "object":
    """An interactive 3-D figure (plotly) of a cycle's flight path to scale: the path coloured
    by reel-out and reel-in, the tether at six instants, the ground station and the wind
    direction; x downwind (north), y east, z up [m]."""
    import numpy as np
    import plotly.graph_objects as go

    x, y, z = (np.asarray(cycle.states[n]) for n in ("p_x", "p_y", "p_z"))
    z = -z
    out = np.asarray(cycle.states["reel_speed"]) > 0
    traces = []
    for mask, name, color in ((out, "reel-out", "#1f77b4"), (~out, "reel-in", "#d62728")):
        keep = mask | np.roll(mask, 1)                # each phase's lines reach the next phase
        traces.append(go.Scatter3d(x=np.where(keep, x, np.nan), y=np.where(keep, y, np.nan),
                                   z=np.where(keep, z, np.nan), mode="lines", name=name,
                                   line={"color": color, "width": 5}))
    for k, i in enumerate(np.linspace(0, len(x) - 1, 6, endpoint=False).astype(int)):
        traces.append(go.Scatter3d(x=[0, x[i]], y=[0, y[i]], z=[0, z[i]], mode="lines",
                                   line={"color": "#888", "width": 2}, name="tether",
                                   legendgroup="tether", showlegend=k == 0))
    traces.append(go.Scatter3d(x=[0], y=[0], z=[0], mode="markers", name="ground station",
                               marker={"size": 6, "color": "black", "symbol": "square"}))
    reach = float(np.max(np.hypot(x, y)))
    traces.append(go.Cone(x=[0.15 * reach], y=[0], z=[0.9 * float(z.max())], u=[1], v=[0], w=[0],
                          sizemode="absolute", sizeref=0.08 * reach, showscale=False,
                          colorscale=[[0, "#2ca02c"], [1, "#2ca02c"]], name="wind",
                          showlegend=True))
    figure = go.Figure(traces)
    figure.update_layout(
        scene={"aspectmode": "data", "xaxis_title": "x, downwind [m]",
               "yaxis_title": "y, east [m]", "zaxis_title": "altitude [m]"},
        margin={"l": 0, "r": 0, "t": 30, "b": 0}, height=520,
        title=f"w_ref = {cycle.wind_speed_reference:g} m/s: "
              f"{cycle.average_power / 1e3:.2f} kW, period {cycle.period:.1f} s (drag to turn)")
    return figure


def write_plotly_script(folder: str | Path) -> Path:
    """plotly.js as :data:`PLOTLY_SCRIPT` in ``folder``, the copy that the reports there load
    (offline); not written again where it is the same."""
    from plotly.offline import get_plotlyjs

    path = Path(folder) / PLOTLY_SCRIPT
    text = get_plotlyjs()
    if path.is_file() and not path.is_symlink() and path.stat().st_size == len(text.encode()):
        return path
    return write_atomically(path, text)


def _cycles_section(curve, folder: Path | None) -> str:
    """The report's cycles: for each :func:`shown_speeds`, its interactive 3-D path (plotly.js
    from the page's script) and its two figures in ``folder/cycles/``, linked."""
    speeds = shown_speeds(curve)
    if not speeds:
        return "<p>No verified cycle to show.</p>"
    from awesopt.curve.power_curve import cycle_folder

    parts = []
    for w in speeds:
        view = flight_path_3d(curve.cycles[w]).to_html(full_html=False, include_plotlyjs=False)
        images = ""
        if folder is not None:
            images = "".join(
                f'<img alt="{name} at {w:g} m/s" style="max-width:49%" '
                f'src="{cycle_folder(w)}/{name}">' for name in ("path.png", "timeseries.png")
                if (folder / cycle_folder(w) / name).is_file())
        parts.append(f'<h3>{w:g} m/s</h3><div class="cycle3d">{view}</div>{images}'
                     f'<p>All files of this cycle: <code>{cycle_folder(w)}/</code>.</p>')
    return "".join(parts)


def _grid_line(s: AssessmentSummary) -> str:
    """What the report says of the curve's grid: adaptive (the infill) or as given."""
    if s.adaptive:
        return ("The wind speeds are an adaptive grid: 1 m/s apart, with midpoints (to 0.5 m/s) "
                "where that estimate asked for them (the points whose source says infill).")
    return "The wind speeds are the grid given."


def _profile_words(site) -> str:
    """The site's wind profile in the report's words."""
    if site.wind_profile != "table":
        return (f"{site.wind_profile} law, reference height {site.reference_height:g} m, "
                f"roughness {site.roughness_length:g} m")
    h, u, v = site.profile_altitudes, site.profile_u, site.profile_v
    turn = math.degrees(math.atan2(v[-1], u[-1]) - math.atan2(v[0], u[0]))
    return (f"tabulated at {len(h)} altitudes from {h[0]:g} to {h[-1]:g} m (its direction turning "
            f"{turn:+.1f} deg from the lowest to the highest, towards east positive), read as a "
            f"smooth monotone cubic, the log law below it and held above it; reference height "
            f"{site.reference_height:g} m")


def _assumptions(cfg, s: AssessmentSummary, household: float) -> str:
    """The report's list of what the numbers assume: model, profile, ground station, envelope,
    AEP ("s": the assessment's summary)."""
    env, site, gs = cfg.system.envelope, cfg.system.site, cfg.system.ground_station
    return f"""<h2>Assumptions</h2><ul>
<li>Power curve: average electrical power of the power-optimal periodic pumping cycle at each wind
speed (6-DOF tethered-aircraft DAE, Radau collocation with {s.grid.intervals if s.grid else '?'} intervals
of degree {s.grid.degree if s.grid else '?'}, IPOPT). Only cycles that passed verification (constraint
residuals, tether and attitude drift, re-simulation with an independent integrator) are used.</li>
<li>Wind profile: {_profile_words(site)}; air density {site.air_density:g} kg/m&sup3;
({site.density_model}).</li>
<li>Ground station: {gs.efficiency_model} efficiency {gs.efficiency:g} (generating; P<sub>m</sub>/&eta;
when motoring).</li>
<li>Envelope: airspeed {env.airspeed_min:g} to {env.airspeed_max:g} m/s, tension up to
{env.tension_max:g} N, reel speed {env.reel_speed_min:g} to {env.reel_speed_max:g} m/s, tether
{env.tether_length_min:g} to {env.tether_length_max:g} m, altitude from {env.altitude_min:g} m,
period {env.period_min:g} to {env.period_max:g} s.</li>
<li>AEP = 8760 h &times; &int; P(w) f(w) dw, exact for the shape-preserving cubic (PCHIP) through the
verified points; negative power counts; zero below the first point and beyond the last (cut-out).
Its interpolation error is estimated as the gap, interval by interval, between that reading and
the linear one. {_grid_line(s)} Capacity
factor c<sub>f</sub> = AEP / (8760 h P<sub>max</sub>); households at
{household / KWH:g} kWh per year.</li></ul>"""


def _points_rows(study: Assessment) -> str:
    """The rows of the report's table of points: speed, status, power, its ratio to the
    quasi-steady model's, period, tension, iterations, source, reason."""
    ratio = study.quasi_steady_ratio()
    return "".join(
        f"<tr><td>{p.wind_speed_reference:g}</td><td class=\"{'' if p.verified else 'bad'}\">"
        f"{p.status}</td><td>{_fmt(p.power / 1e3 if p.status in ('verified', 'unverified') else math.nan)}</td>"
        f"<td>{_fmt(ratio.get(p.wind_speed_reference, math.nan))}</td>"
        f"<td>{_fmt(p.summary.period, 1)}</td><td>{_fmt(p.summary.tension_max / 1e3)}</td>"
        f"<td>{p.iterations}</td><td>{html.escape(p.source)}</td>"
        f"<td style=\"text-align:left\">{html.escape(p.reason)}</td></tr>"
        for p in study.power_curve.points)


def _yield_rows(study: Assessment) -> str:
    """The rows of the report's table of energy yields, one per wind resource."""
    return "".join(
        f"<tr><td>{html.escape(y.resource.name)}</td><td>{_fmt(y.annual_energy / MWH, 1)}</td>"
        f"<td>&plusmn;{_fmt(y.interpolation_error / MWH, 2)}</td>"
        f"<td>{_fmt(y.annual_energy_bins / MWH, 1)}</td><td>{_fmt(100 * y.capacity_factor, 1)}</td>"
        f"<td>{_fmt(y.rated_power / 1e3)}</td><td>{int(y.households)}</td></tr>" for y in study.yields)


def _quasi_steady_line(study: Assessment) -> str:
    """What the report says of the ratios to the quasi-steady model: this system's range."""
    span = study.quasi_steady_range()
    if span is None:
        return "No point above a quarter of the maximum power has a quasi-steady cycle to compare."
    (low_w, low), (high_w, high) = span
    return (f"For {html.escape(study.configuration.name)} the ratio runs from {low:.2f} at "
            f"{low_w:g} m/s to {high:.2f} at {high_w:g} m/s over the points above a quarter of "
            "the maximum power.")


def write_report(study: Assessment, path: str | Path, figure: str | Path,
                 problem: str | None = None, cycles: str | Path | None = None,
                 script: str | None = None) -> list[Path]:
    """Write ``report.html``, the power-curve figure embedded, the shown cycles' figures linked
    from ``cycles`` (the results folder whose ``cycles/`` hold them); ``problem`` says why there
    is no energy yield, if there is none. The page loads plotly.js from ``script`` (a relative
    URL whose file the caller writes: a study's one copy), or by default from
    :data:`PLOTLY_SCRIPT` written beside it. Returns the files written."""
    from datetime import datetime, timezone

    from awesopt.config import dumps

    cfg, pc = study.configuration, study.power_curve
    s = study.summary()
    image = base64.b64encode(Path(figure).read_bytes()).decode()
    rows = _yield_rows(study)
    points = _points_rows(study)
    families = "".join(
        f"<tr><td>{html.escape(f.family)}</td><td>{html.escape(f.status)}</td>"
        f"<td>{_fmt(f.average_power_electrical / 1e3)}</td><td>{_fmt(f.period, 1)}</td>"
        f"<td>{_fmt(f.tether_length_min, 0)}&ndash;{_fmt(f.tether_length_max, 0)}</td>"
        f"<td>{f.strokes}</td><td>{f.winding:+d}</td><td>{f.curve_points}</td></tr>"
        for f in s.families)
    phases = ", ".join(f"{k} {v:.0f} s" for k, v in s.phases_s.items())
    counts = ", ".join(f"{v} {k}" for k, v in s.points.items())
    gaps = (" (the energy yield interpolates across " + ", ".join(f"{w:g}" for w in pc.gaps)
            + " m/s, not verified)") if pc.gaps else ""
    household = study.yields[0].household_energy if study.yields else HOUSEHOLD_ENERGY
    notice = (f'<p class="bad"><b>No energy yield:</b> {html.escape(problem)}</p>' if problem
              else "")
    text = f"""<!DOCTYPE html><html><head><meta charset="utf-8">
<title>awesopt assessment: {html.escape(cfg.name)}</title><style>{_STYLE}</style>
<script src="{html.escape(script or PLOTLY_SCRIPT)}"></script></head><body>
<h1>Viability assessment: {html.escape(cfg.name)}</h1>
<p>{html.escape(cfg.description)}. awesopt {__version__}, written
{datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")}.</p>{notice}
<h2>Summary</h2>
<table><tr><th>quantity</th><th>value</th></tr>
<tr><td>net cut-in wind speed (at {cfg.system.site.reference_height:g} m)</td><td>{_fmt(pc.cut_in)} m/s</td></tr>
<tr><td>power at 10 m/s</td><td>{_fmt(s.power_at_10_m_s / 1e3)} kW</td></tr>
<tr><td>rated power (curve maximum)</td><td>{_fmt(pc.rated_power / 1e3)} kW at {_fmt(pc.rated_wind_speed, 1)} m/s</td></tr>
<tr><td>cut-out wind speed (last verified point)</td><td>{_fmt(pc.cut_out, 1)} m/s{gaps}</td></tr>
<tr><td>power-curve points</td><td>{counts}</td></tr></table>
<table><tr><th>wind resource</th><th>AEP [MWh]</th><th>interpolation error [MWh]</th>
<th>AEP, IEC bin method [MWh]</th>
<th>capacity factor [%]</th><th>P_max [kW]</th><th>households</th></tr>{rows}</table>
<img alt="power curve, wind densities and energy per bin" style="max-width:100%"
 src="data:image/png;base64,{image}">
{_assumptions(cfg, s, household)}
<h2>Families of optima</h2>
<p>The problem is non-convex. The sweep's search started cold at anchor wind speeds from several
guesses; each optimum found is below with its features (reel-out strokes per period; winding 0
for a lemniscate, &plusmn;n for n loops), and how many points of the curve descend from it. Each
point below names its family and, where another family was found at the same speed, its power
(<code>power_curve.csv</code>). Sweep: {phases}.</p>
<table><tr><th>family (search start)</th><th>status</th><th>P [kW]</th><th>T [s]</th>
<th>tether [m]</th><th>strokes</th><th>winding</th><th>curve points</th></tr>{families}</table>
<h2>Cycles</h2>
<p>The power-optimal cycle at cut-in, at 10 m/s, at the rated wind speed and near cut-out (every
point's cycle is in <code>cycles/</code>).</p>
{_cycles_section(pc, Path(cycles) if cycles is not None else None)}
<h2>Points</h2>
<p>P / quasi-steady: the point's power over that of the quasi-steady model at its speed (a
massless wing in steady reel-out and reel-in, the same aerodynamics, tether and envelope;
<code>awesopt.qsm</code>), a second opinion in seconds. {_quasi_steady_line(study)} A point far
from its neighbours' ratio deserves a look.</p>
<table><tr><th>w<sub>ref</sub> [m/s]</th><th>status</th><th>P [kW]</th>
<th>P / quasi-steady</th><th>T [s]</th>
<th>max tension [kN]</th><th>iterations</th><th>source</th><th>reason</th></tr>{points}</table>
<h2>Configuration</h2>
<p>As <code>config.toml</code> beside this report (<code>awesopt assess --config config.toml</code>
runs it again):</p>
<pre>{html.escape(dumps(cfg))}</pre>
</body></html>
"""
    written = [write_atomically(path, text)]
    if script is None:
        written.append(write_plotly_script(Path(path).parent))
    return written


def write_study_report(result: StudyResult, path: str | Path, figures: list[Path],
                       section: str = "") -> list[Path]:
    """Write ``study.html`` (the table of cases, the study's figures embedded, and a link to
    each case's own report in ``cases/<key>/``) and the one copy of plotly.js that the cases'
    reports load; returns both."""
    table = result.table
    header = "".join(f"<th>{html.escape(str(c))}</th>" for c in table.columns)

    def cell(v):
        return _fmt(v, 4) if isinstance(v, float) else html.escape(str(v))

    rows = "".join("<tr>" + "".join(f"<td>{cell(v)}</td>" for v in row) + "</tr>"
                   for row in table.itertuples(index=False))
    images = "".join(
        f'<img alt="{html.escape(p.stem)}" style="max-width:100%" src="data:image/png;base64,'
        f'{base64.b64encode(Path(p).read_bytes()).decode()}">' for p in figures)
    links = "".join(f'<li><a href="cases/{c.key}/report.html">{html.escape(c.name)}</a></li>'
                    for c in result.study.cases)
    study = result.study
    text = f"""<!DOCTYPE html><html><head><meta charset="utf-8">
<title>awesopt study: {html.escape(study.name)}</title><style>{_STYLE}</style></head><body>
<h1>Study: {html.escape(study.name)} ({study.kind.replace("_", " ")})</h1>
<p>{len(study.cases)} cases, each a power curve and its energy yield for
{html.escape("; ".join(r.name for r in study.resources))}. Varied:
{html.escape(", ".join(study.fields))}.</p>
<table><tr>{header}</tr>{rows}</table>{images}{section}
<h2>Cases</h2><ul>{links}</ul></body></html>
"""
    return [write_atomically(path, text), write_plotly_script(Path(path).parent)]
