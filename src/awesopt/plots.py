"""Figures from result objects (matplotlib; each function takes ``ax=None`` and returns its axes).

Labels come from the unit registry; values are converted to kW, kN or deg only here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from awesopt.units import QUANTITIES


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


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

    Axes: north (downwind), east, altitude [m].
    """
    plt = _pyplot()
    if ax is None:
        fig = plt.figure(figsize=(7, 5.5))
        ax = fig.add_subplot(projection="3d")
    x, y, h = result.states["p_x"], result.states["p_y"], -result.states["p_z"]
    power = _display("power_electrical", result.outputs["power_electrical"])
    sc = ax.scatter(x, y, h, c=power, cmap="coolwarm", s=8)
    ax.plot(x, y, h, color="0.6", lw=0.6)
    ax.set_box_aspect((1.0, 1.6, 0.9))   # readable proportions, not to scale
    ax.view_init(elev=20, azim=-135)    # from behind the ground station, looking downwind
    ax.set_xlabel("north, downwind [m]")
    ax.set_ylabel("east [m]")
    ax.set_zlabel("altitude [m]")
    ax.figure.colorbar(sc, ax=ax, shrink=0.5, pad=0.12, label=_label("power_electrical"))
    s = result.summary
    ax.set_title(f"w_ref = {result.wind_speed_reference:g} m/s: P = "
                 f"{s['average_power_electrical'] / 1e3:.2f} kW, T = {s['period']:.1f} s "
                 f"({result.status})")
    return ax


TIMESERIES = ("power_electrical", "tension", "reel_speed", "tether_length", "airspeed", "alpha",
              "beta", "altitude")


def plot_timeseries(result, axes=None):
    """Time series of power, tension, reel speed, tether length, airspeed, alpha, beta, altitude."""
    plt = _pyplot()
    if axes is None:
        fig, axes = plt.subplots(4, 2, figsize=(10, 9), sharex=True)
        axes = axes.ravel()
    for ax, name in zip(axes, TIMESERIES):
        values = result.outputs.get(name, result.states.get(name))
        ax.plot(result.time, _display(name, values), lw=1.2)
        ax.set_ylabel(_label(name), fontsize=8)
        ax.grid(alpha=0.3)
        if name == "power_electrical":
            ax.axhline(result.summary["average_power_electrical"] / 1e3, color="g", ls="--", lw=1,
                       label="average")
            ax.legend(fontsize=8)
    for ax in axes[-2:]:
        ax.set_xlabel("time [s]")
    return axes


def save_cycle_figures(result, directory) -> list[Path]:
    """Write ``path.png`` and ``timeseries.png`` for a cycle; return their paths."""
    plt = _pyplot()
    directory = Path(directory)
    paths = []
    ax = plot_path(result)
    paths.append(directory / "path.png")
    ax.figure.savefig(paths[-1], dpi=120, bbox_inches="tight")
    plt.close(ax.figure)
    axes = plot_timeseries(result)
    paths.append(directory / "timeseries.png")
    axes[0].figure.tight_layout()
    axes[0].figure.savefig(paths[-1], dpi=120)
    plt.close(axes[0].figure)
    return paths
