"""The figures of a flight validation (:func:`save_validation_figures`): tension, forces and
moments, lift and drag against the angle of attack, the prediction's error growth, the cycle's
phase and the two paths in 3-D; each a PNG beside ``validation.html``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from awesopt.model.aerodynamics import wind_axis_coefficients
from awesopt.outputs.plots import _save, _subplots

MEASURED, MODEL, OPTIMUM, BASELINE = "#333333", "#d62728", "#1f77b4", "#7f7f7f"


def plot_tension(v, axes=None):
    """Measured and modelled tension over the flight, and the reel speed."""
    f = v.flight
    if axes is None:
        _, axes = _subplots(2, 1, figsize=(9, 5.5), sharex=True)
    axes[0].plot(f.time, f.tension / 1e3, color=MEASURED, lw=1, label="measured (winch)")
    axes[0].plot(f.time, v.model.tension / 1e3, color=MODEL, lw=1,
                 label="model: force balance along the tether")
    axes[0].set_ylabel("tension [kN]")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(f"{v.configuration.name} along the flight (winch delay "
                      f"{f.delay.seconds:.2f} s removed)", fontsize=10)
    axes[1].plot(f.time, f.reel_speed, color=MEASURED, lw=1, label="reel speed")
    axes[1].plot(f.time, f.derivative(f.tether_length), color=OPTIMUM, lw=0.8,
                 label="d|p|/dt (navigation)")
    axes[1].set_ylabel("[m/s]")
    axes[1].set_xlabel("time [s]")
    axes[1].legend(loc="upper right", fontsize=8)
    return axes


def plot_loads(v, axes=None):
    """Force and moment per body axis: the model's against the implied."""
    if axes is None:
        _, axes = _subplots(2, 3, figsize=(12, 6), sharex=True)
    t = v.flight.time
    for i, axis in enumerate("xyz"):
        for row, (model, implied, unit, what) in enumerate((
                (v.model.force[i], v.implied.force[i], "N", "force"),
                (v.model.moment[i], v.implied.moment[i], "N m", "moment"))):
            ax = axes[row][i]
            ax.plot(t, implied, color=MEASURED, lw=0.8, label="implied by the motion")
            ax.plot(t, model, color=MODEL, lw=0.8, label="model")
            ax.set_title(f"{what} {axis} (body) [{unit}]", fontsize=9)
    axes[0][0].legend(fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    return axes


def plot_coefficients(v, axes=None):
    """Lift and drag coefficients (tether drag included) against the angle of attack: the
    implied and the model's at the same flight states."""
    if axes is None:
        _, axes = _subplots(1, 2, figsize=(10, 4))
    va = v.flight.air_velocity_body
    alpha = np.degrees(np.arctan2(va[2], va[0]))
    qs = v.implied.pressure_area
    for loads, color, label in ((v.implied, MEASURED, "implied"), (v.model, MODEL, "model")):
        lift, drag = wind_axis_coefficients(tuple(loads.force / qs), tuple(va))
        axes[0].scatter(alpha, lift, s=2, color=color, label=label, alpha=0.5)
        axes[1].scatter(alpha, drag, s=2, color=color, label=label, alpha=0.5)
    axes[0].set_ylabel("C_L [-]")
    axes[1].set_ylabel("C_D with tether [-]")
    for ax in axes:
        ax.set_xlabel("angle of attack [deg]")
    axes[0].legend(markerscale=5, fontsize=8)
    return axes


def plot_prediction(v, axes=None):
    """Median error over the windows against the time since the window's start: the model's
    and the constant-velocity baseline's."""
    p = v.prediction
    ok = ~p.diverged()
    if axes is None:
        _, axes = _subplots(1, 3, figsize=(12, 3.8))
    for ax, name, unit in zip(axes, ("position", "attitude", "airspeed"), ("m", "deg", "m/s")):
        model, base = getattr(p, name)[ok], getattr(p, f"baseline_{name}")[ok]
        ax.plot(p.horizon, np.median(model, axis=0), color=MODEL, label="model, median")
        ax.fill_between(p.horizon, *np.percentile(model, [25, 75], axis=0), color=MODEL,
                        alpha=0.15, lw=0, label="model, 25-75 %")
        ax.plot(p.horizon, np.median(base, axis=0), color=BASELINE, ls="--",
                label="constant velocity")
        ax.set_title(f"{name} error [{unit}]", fontsize=9)
        ax.set_xlabel("horizon [s]")
    axes[0].legend(fontsize=8)
    return axes


def plot_phase(v, axes=None):
    """Tension and reel speed over the cycle's phase: the flight's and the optimum's."""
    if axes is None:
        _, axes = _subplots(2, 1, figsize=(9, 5.5), sharex=True)
    f = v.flight
    axes[0].plot((f.time - f.time[0]) / f.duration, f.tension / 1e3, color=MEASURED, lw=1,
                 label=f"flight ({f.duration:.1f} s)")
    axes[1].plot((f.time - f.time[0]) / f.duration, f.reel_speed, color=MEASURED, lw=1)
    c = v.cycle
    if c is not None and c.verified:
        phase = (c.time - c.time[0]) / (c.time[-1] - c.time[0])
        axes[0].plot(phase, c.outputs["tension"] / 1e3, color=OPTIMUM, lw=1.2,
                     label=f"optimum ({c.summary.period:.1f} s)")
        axes[1].plot(phase, c.states["reel_speed"], color=OPTIMUM, lw=1.2)
    axes[0].set_ylabel("tension [kN]")
    axes[1].set_ylabel("reel speed [m/s]")
    axes[1].set_xlabel("phase of the cycle [-]")
    axes[0].legend(fontsize=8)
    return axes


def plot_paths(v, figure=None):
    """The flown path and the optimum's in 3-D, side by side at one scale: x downwind, y across,
    z up [m], the ground station at the origin."""
    from matplotlib.figure import Figure

    figure = figure or Figure(figsize=(12, 5.5))
    f = v.flight.rotated(v.flight.wind_azimuth)
    paths = [("flight", f.position, MEASURED)]
    c = v.cycle
    if c is not None and c.verified:
        paths.append(("optimum", np.vstack([c.states[n] for n in ("p_x", "p_y", "p_z")]),
                      OPTIMUM))
    reach = max(float(np.max(np.abs(p))) for _, p, _ in paths)
    for k, (name, p, color) in enumerate(paths):
        ax = figure.add_subplot(1, len(paths), k + 1, projection="3d")
        ax.plot(p[0], p[1], -p[2], color=color, lw=1.2)
        for i in np.linspace(0, p.shape[1] - 1, 5, endpoint=False).astype(int):
            ax.plot([0, p[0, i]], [0, p[1, i]], [0, -p[2, i]], color="#999999", lw=0.6)
        ax.set_xlim(0, reach)
        ax.set_ylim(-reach / 2, reach / 2)
        ax.set_zlim(0, reach / 2)
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("x downwind [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("altitude [m]")
    return figure


#: The figures, by file name.
FIGURES = {"validation_tension.png": plot_tension, "validation_loads.png": plot_loads,
           "validation_coefficients.png": plot_coefficients,
           "validation_prediction.png": plot_prediction, "validation_phase.png": plot_phase,
           "validation_paths.png": plot_paths}


def save_validation_figures(v, folder) -> list[Path]:
    """Every figure of :data:`FIGURES` in ``folder``; the files."""
    folder = Path(folder)
    written = []
    for name, plot in FIGURES.items():
        drawn = plot(v)
        figure = drawn if hasattr(drawn, "savefig") else np.ravel(drawn)[0].figure
        figure.tight_layout()
        written.append(_save(figure, folder / name, dpi=110))
    return written
