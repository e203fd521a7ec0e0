"""Figures from result objects (matplotlib; each function takes ``ax=None`` and returns its axes).

Labels come from the unit registry; values are converted to kW, kN or deg only here.
"""

from __future__ import annotations

import functools
import io
import textwrap
from pathlib import Path

import numpy as np

from awesopt.model.units import MWH, QUANTITIES

#: The text of a saved figure: read in a report at print size (no label under 9 pt), and shown
#: as written (names from a user's files, a case ``$\\foo$``, are no matplotlib math text, which
#: could fail to parse after all the work is done).
REPORT_STYLE = {"text.parse_math": False, "font.size": 10, "axes.labelsize": 10,
                "axes.titlesize": 10, "legend.fontsize": 9, "xtick.labelsize": 9,
                "ytick.labelsize": 9}


def _plain_text(save):
    """A figure-saving function drawn in :data:`REPORT_STYLE`."""

    @functools.wraps(save)
    def wrapped(*args, **kwargs):
        import matplotlib

        with matplotlib.rc_context(REPORT_STYLE):
            return save(*args, **kwargs)

    return wrapped


def _wind_label(reference_height: float | None) -> str:
    """The wind axis' label, with the height its speeds stand for."""
    at = f" ({reference_height:g} m)" if reference_height is not None else ""
    return QUANTITIES["wind_speed_reference"].description + at + " [m/s]"


def _figure(**options):
    """A matplotlib Figure of its own, outside pyplot: no backend is chosen or switched (a
    notebook's stays as it is), and nothing needs closing."""
    from matplotlib.figure import Figure

    return Figure(**options)


def _subplots(*shape, figsize, **options):
    figure = _figure(figsize=figsize)
    return figure, figure.subplots(*shape, **options)


def _save(figure, path, **options) -> Path:
    """Save a figure atomically (rendered in memory, then written in one replace)."""
    from awesopt.files import write_atomically

    buffer = io.BytesIO()
    figure.savefig(buffer, format=Path(path).suffix.lstrip(".") or "png", **options)
    return write_atomically(path, buffer.getvalue())


#: Display conversions: quantity -> (factor, unit shown).
_DISPLAY = {"power_electrical": (1e-3, "kW"), "power_mechanical": (1e-3, "kW"),
            "tension": (1e-3, "kN"), "alpha": (180 / np.pi, "deg"), "beta": (180 / np.pi, "deg")}


def _label(name: str) -> str:
    factor_unit = _DISPLAY.get(name)
    unit = factor_unit[1] if factor_unit else QUANTITIES[name].unit
    return f"{QUANTITIES[name].description} [{unit}]"


def _display(name: str, values):
    return np.asarray(values) * _DISPLAY.get(name, (1.0, ""))[0]


def plot_path(result, ax=None):
    """3D flight path coloured by electrical power (as Figs. 6 and 7 of the reference paper).

    Axes: north (downwind), east, altitude [m], to scale.
    """
    if ax is None:
        ax = _figure(figsize=(7, 5.5)).add_subplot(projection="3d")
    x, y, h = result.states["p_x"], result.states["p_y"], -result.states["p_z"]
    power = _display("power_electrical", result.outputs["power_electrical"])
    sc = ax.scatter(x, y, h, c=power, cmap="coolwarm", s=8)
    ax.plot(x, y, h, color="0.6", lw=0.6)
    spans = [float(np.ptp(v)) or 1.0 for v in (x, y, h)]
    ax.set_box_aspect(spans)            # to scale: a metre is as long on every axis
    ax.view_init(elev=20, azim=-135)    # from behind the ground station, looking downwind
    ax.set_xlabel("north, downwind [m]")
    ax.set_ylabel("east [m]")
    ax.set_zlabel("altitude [m]")
    ax.figure.colorbar(sc, ax=ax, shrink=0.5, pad=0.12, label=_label("power_electrical"))
    s = result.summary
    ax.set_title(f"w_ref = {result.wind_speed_reference:g} m/s: P = "
                 f"{s.average_power_electrical / 1e3:.2f} kW, T = {s.period:.1f} s "
                 f"({result.status}; axes to scale)")
    return ax


TIMESERIES = ("power_electrical", "tension", "reel_speed", "tether_length", "airspeed", "alpha",
              "beta", "altitude")


#: The envelope's bounds of each time series: (lower, upper) field of Envelope, or None.
ENVELOPE_BOUNDS = {"tension": ("tension_min", "tension_max"),
                   "reel_speed": ("reel_speed_min", "reel_speed_max"),
                   "tether_length": ("tether_length_min", "tether_length_max"),
                   "airspeed": ("airspeed_min", "airspeed_max"), "alpha": ("alpha_min", "alpha_max"),
                   "beta": ("beta_min", "beta_max"), "altitude": ("altitude_min", None)}


def plot_timeseries(result, axes=None, envelope=None):
    """Time series of power, tension, reel speed, tether length, airspeed, alpha, beta, altitude,
    reel-out shaded, and (with ``envelope``, an :class:`awesopt.config.Envelope`) the bounds
    dashed."""
    if axes is None:
        fig, axes = _subplots(4, 2, figsize=(10, 10), sharex=True)
        axes = axes.ravel()
    t = np.asarray(result.time)
    out = np.asarray(result.states["reel_speed"]) > 0
    for ax, name in zip(axes, TIMESERIES):
        values = result.outputs.get(name, result.states.get(name))
        ax.plot(t, _display(name, values), lw=1.2)
        ax.set_ylabel(textwrap.fill(_label(name), 26))    # two lines, not over the next panel
        ax.grid(alpha=0.3)
        for start, stop in _runs(t, out):
            ax.axvspan(start, stop, color="tab:blue", alpha=0.08, lw=0)
        for field in ENVELOPE_BOUNDS.get(name, ()) if envelope is not None else ():
            if field is not None:
                ax.axhline(float(_display(name, getattr(envelope, field))), color="0.3",
                           ls=":", lw=1)
        if name == "power_electrical":
            ax.axhline(result.summary.average_power_electrical / 1e3, color="g", ls="--", lw=1,
                       label="average")
            ax.legend()
    for ax in axes[-2:]:
        ax.set_xlabel("time [s]")
    axes[0].set_title("shaded: reel-out" + ("; dotted: the envelope's bounds"
                                            if envelope is not None else ""), loc="left")
    return axes


def _runs(t, mask):
    """(start, end) times of the runs where ``mask`` holds."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    return [(t[a], t[min(b, len(t) - 1)]) for a, b in zip(edges[::2], edges[1::2])]


@_plain_text
def save_cycle_figures(result, directory, envelope=None) -> list[Path]:
    """Write ``path.png`` and ``timeseries.png`` for a cycle (``envelope``: its bounds dashed on
    the time series); return their paths."""
    directory = Path(directory)
    paths = []
    ax = plot_path(result)
    paths.append(directory / "path.png")
    _save(ax.figure, paths[-1], dpi=120, bbox_inches="tight")
    axes = plot_timeseries(result, envelope=envelope)
    paths.append(directory / "timeseries.png")
    axes[0].figure.tight_layout()
    _save(axes[0].figure, paths[-1], dpi=120)
    return paths


def is_paper_system(system) -> bool:
    """Whether ``system`` is the reference paper's AP2 (the ``ap2`` preset's system): the only
    one whose figures show the paper's Fig. 8 curve beside awesopt's."""
    from awesopt.config import load_preset

    return system == load_preset("ap2").system


def plot_power_curve(power_curve, ax=None, paper=False, reference_height=None):
    """Power curve [kW] against the reference wind speed, by point status, with cut-in, rated
    and cut-out marked; with ``paper``, the reference paper's Fig. 8 curve beside it (for the
    paper's system only: :func:`is_paper_system`).
    ``reference_height`` [m]: named in the wind axis' label."""
    if ax is None:
        _, ax = _subplots(figsize=(7, 3.5))
    w, p = power_curve.verified_curve()
    ax.plot(w, p / 1e3, "o-", ms=3, label="awesopt (verified cycles)")
    for status, marker in (("unverified", "x"), ("failed", "v"), ("infeasible", "s")):
        pts = [q for q in power_curve.points if q.status == status]
        if pts:
            ax.plot([q.wind_speed_reference for q in pts],
                    [q.power / 1e3 if status == "unverified" else 0.0 for q in pts],
                    marker, ls="none", label=status)
    if paper:
        from awesopt.data import paper_power_curve

        wp, pp = paper_power_curve()
        ax.plot(wp, pp / 1e3, "--", color="0.4", label="PC2017 Fig. 8 (digitized)")
    ax.axhline(0, color="k", lw=0.6)
    marks: dict[float, list[str]] = {}                   # one mark a speed, every name on it
    for name, speed in (("cut-in", power_curve.cut_in), ("rated", power_curve.rated_wind_speed),
                        ("cut-out", power_curve.cut_out)):
        if np.isfinite(speed):
            marks.setdefault(float(speed), []).append(name)
    for speed, names in marks.items():
        ax.axvline(speed, color="0.5", ls=":", lw=1)
        ax.annotate(f"{', '.join(names)} {speed:.1f}", (speed, 1.0),
                    xycoords=("data", "axes fraction"), rotation=90, va="top", ha="right",
                    fontsize=9, color="0.3")
    ax.set_xlabel(_wind_label(reference_height))
    ax.set_ylabel("average electrical power [kW]")
    ax.grid(alpha=0.3)
    ax.legend()
    return ax


def plot_wind_densities(resources, wind_max=30.0, ax=None, reference_height=None):
    """Probability densities of the wind resources [s/m]."""
    if ax is None:
        _, ax = _subplots(figsize=(7, 3))
    w = np.linspace(0, wind_max, 301)
    for r in resources:
        ax.plot(w, r.pdf(w), label=r.name)
    ax.set_xlabel(_wind_label(reference_height))
    ax.set_ylabel("probability density [s/m]")
    ax.grid(alpha=0.3)
    ax.legend()
    return ax


def plot_energy_per_bin(power_curve, resources, ax=None, reference_height=None):
    """Annual energy of each wind-speed bin [MWh] for each resource (as Fig. 8, bottom)."""
    from awesopt.energy.aep import energy_per_bin

    if ax is None:
        _, ax = _subplots(figsize=(7, 3))
    w, p = power_curve.verified_curve()
    centres = 0.5 * (w[1:] + w[:-1])
    width = np.diff(w) / (len(resources) + 0.5)
    for i, r in enumerate(resources):
        ax.bar(centres + (i - (len(resources) - 1) / 2) * width, energy_per_bin(w, p, r) / MWH,
               width=width, label=r.name)
    ax.set_xlabel(_wind_label(reference_height))
    ax.set_ylabel("annual energy per bin [MWh]")
    ax.grid(alpha=0.3)
    ax.legend()
    return ax


@_plain_text
def save_assessment_figure(study, path) -> Path:
    """The three panels of Fig. 8: power curve, wind densities, annual energy per bin (the power
    curve alone, with the status of each point, when there is no energy yield)."""
    height = study.configuration.system.site.reference_height
    paper = is_paper_system(study.configuration.system)
    if not study.yields:
        fig, ax = _subplots(figsize=(7.5, 3.5))
        plot_power_curve(study.power_curve, ax, paper, reference_height=height)
    else:
        fig, axes = _subplots(3, 1, figsize=(7.5, 9.5), sharex=True)
        resources = [y.resource for y in study.yields]
        plot_power_curve(study.power_curve, axes[0], paper, reference_height=height)
        plot_wind_densities(resources, axes[0].get_xlim()[1], axes[1], height)
        plot_energy_per_bin(study.power_curve, resources, axes[2], height)
        for ax in axes[:-1]:
            ax.set_xlabel("")
    fig.tight_layout()
    _save(fig, path, dpi=120)
    return Path(path)


@_plain_text
def save_power_curve_figure(power_curve, path, reference_height=None, paper=False) -> Path:
    """The power curve alone (with ``paper``, the reference paper's beside it)."""
    ax = plot_power_curve(power_curve, paper=paper, reference_height=reference_height)
    ax.figure.tight_layout()
    _save(ax.figure, path, dpi=120)
    return Path(path)


def _cases_of_field(result, field):
    """The cases that vary ``field`` alone (and the base), in the study's order."""
    cases = result.results
    if result.study.kind != "one_at_a_time":
        return cases
    return [r for r in cases if not r.case.values or set(r.case.values) == {field}]


@_plain_text
def save_study_figures(result, folder) -> list[Path]:
    """A study's figures: ``study_aep.png`` (AEP per resource against each varied field, the
    base marked; for a scaling study also the rated power against the span factor) and
    ``study_power_curves.png`` (the power curves of each field's cases overlaid, with the
    reference paper's Fig. 8 curve where the base is the paper's system)."""
    from awesopt.data import paper_power_curve

    folder = Path(folder)
    fields = list(result.study.fields)
    table = result.table
    aep_columns = [c for c in table.columns if c.startswith("aep_")]
    extra = result.study.kind == "scale"
    fig, axes = _subplots(len(fields) + extra, 1, figsize=(7, 3.2 * (len(fields) + extra)),
                          squeeze=False)
    for ax, field in zip(axes[:, 0], fields):
        rows = table[table["case"].isin([r.case.name for r in _cases_of_field(result, field)])]
        rows = rows.sort_values(field)
        style = "o" if result.study.kind == "grid" else "o-"   # a grid's points: no line
        for column in aep_columns:
            ax.plot(rows[field], rows[column], style, label=column[4:-4].replace("_", " "))
        base = table.iloc[0]
        ax.plot([base[field]] * len(aep_columns), [base[c] for c in aep_columns], "k*", ms=10,
                label="base")
        ax.set_xlabel(field)
        ax.set_ylabel("AEP [MWh]")
        ax.grid(alpha=0.3)
        ax.legend()
    if extra:
        ax = axes[-1, 0]
        rows = table.sort_values("span_factor")
        ax.plot(rows["span_factor"], rows["rated_power_W"] / 1e3, "o-")
        ax.plot([1.0], [table.iloc[0]["rated_power_W"] / 1e3], "k*", ms=10, label="base")
        ax.set_xlabel("span factor s")
        ax.set_ylabel("rated power [kW]")
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    paths = [_save(fig, folder / "study_aep.png", dpi=110)]
    fig, axes = _subplots(len(fields), 1, figsize=(7, 3.2 * len(fields)), squeeze=False)
    paper = is_paper_system(result.study.cases[0].configuration.system)
    for ax, field in zip(axes[:, 0], fields):
        for r in _cases_of_field(result, field):
            w, p = r.assessment.power_curve.verified_curve()
            ax.plot(w, p / 1e3, "o-", ms=2, label=r.case.name,
                    color="k" if not r.case.values else None)
        if paper:
            wp, pp = paper_power_curve()
            ax.plot(wp, pp / 1e3, "--", color="0.4", label="PC2017 Fig. 8 (digitized)")
        ax.set_xlabel(_wind_label(result.study.cases[0].configuration.system.site.reference_height))
        ax.set_ylabel("average electrical power [kW]")
        ax.set_title(field)
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    paths.append(_save(fig, folder / "study_power_curves.png", dpi=110))
    return paths


@_plain_text
def save_site_figure(site, path) -> Path:
    """``site.png``: each profile's wind speed and direction over altitude (per unit reference
    speed), each profile's power curve, and the annual energy by profile and by direction."""
    resource, energy = site.resource, site.energy
    fig, ((shape, turn), (curves, parts)) = _subplots(2, 2, figsize=(11, 8))
    for profile in resource.profiles:
        label = f"profile {profile.id}"
        speed = np.hypot(profile.u, profile.v)
        shape.plot(speed, profile.altitudes, label=label)
        turn.plot(np.degrees(np.arctan2(profile.v, profile.u)), profile.altitudes, label=label)
    for curve in site.curves:
        curves.plot(curve.wind_speeds, curve.power / 1e3, ".-", label=f"profile {curve.profile_id}")
    ids = list(energy.by_profile)
    parts.bar([str(i) for i in ids], [energy.by_profile[i] / MWH for i in ids])
    sectors = 0.5 * (energy.direction_edges[:-1] + energy.direction_edges[1:])
    inset = parts.twiny()
    inset.plot(sectors, energy.by_direction / MWH, "k.-", label="by direction")
    shape.set(xlabel="wind speed / reference wind speed [-]", ylabel="altitude [m]",
              title="profiles")
    turn.set(xlabel="direction from the profile's x, towards east [deg]", ylabel="altitude [m]")
    curves.set(xlabel=f"wind speed at {resource.reference_height:g} m [m/s]",
               ylabel="power [kW]", title="power curves")
    parts.set(xlabel="profile (bars)", ylabel="AEP [MWh]", title="contributions")
    inset.set_xlabel("direction [deg] (line)")
    for ax in (shape, turn, curves):
        ax.grid(alpha=0.3)
    shape.legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, path)
