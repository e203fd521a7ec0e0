"""Initialisation of the periodic OCP: the generated guess as an NLP point, and the named homotopy
steps that lead from it to the power-optimal cycle (after Gros, Zanon and Diehl 2013, "A
relaxation strategy for the optimization of airborne wind energy systems", ECC).

Steps (each one IPOPT solve of the same NLP with other parameter values):

1. ``track``: follow the generated pattern, with fictitious forces and moments allowed (they make
   any pattern feasible; their square is penalised);
2. ``power``: fictitious forces removed, maximise average electrical power.

If ``power`` fails from ``track``, a slower ladder is tried: ``release`` (fictitious forces
halved, still tracking), ``free`` (no fictitious forces, still tracking), then ``power``.

Above :data:`CONTINUATION_START` the jump from tracking to the power objective is too large (the
optimal cycle is strongly depowered; docs/tuning.md): a cold start then solves the two steps at
that wind speed and follows the power optimum in wind-speed steps of :data:`CONTINUATION_STEP`
(the wind speed is an NLP parameter). The threshold is a wind the aircraft meets, not a number
of the site's reference height: on a site of another profile or reference height it is the
reference speed that gives the same wind at the guess's altitude (:func:`continuation_start`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from awesopt.config import Numerics, Site
from awesopt.model.atmosphere import reference_wind_speed, wind_log
from awesopt.model.variables import CONTROLS
from awesopt.ocp import guess as guess_module
from awesopt.ocp.transcription import PeriodicOCP


@dataclass(frozen=True)
class Step:
    """One homotopy step: relaxation r (fictitious forces times r) and power weight psi."""

    name: str
    relaxation: float
    power_weight: float


#: Highest wind speed solved directly from the generated guess [m/s], and the continuation step,
#: on the site where they were tuned: the log law from a 10 m reference over a roughness of 0.1 m.
CONTINUATION_START = 13.0
CONTINUATION_STEP = 2.0

TRACK = Step("track", 1.0, 0.0)
POWER = Step("power", 0.0, 1.0)
LADDER = (Step("release", 0.5, 0.0), Step("free", 0.0, 0.0), POWER)


def initial_point(ocp: PeriodicOCP, wind_speed_reference: float, numerics: Numerics | None = None):
    """The generated guess as a scaled NLP vector and the tracking reference.

    ``numerics`` (default: the OCP's) shapes the guess: its ``guess_*`` fields.

    Returns
    -------
    w0 : ndarray
        NLP vector.
    reference : ndarray, shape (15, N d)
        Tracked states (position, velocity, attitude) of the guess at the collocation points.
    """
    model, col = ocp.model, ocp.collocation
    tau = np.concatenate([[0.0], col.collocation_times.reshape(-1)])
    g = guess_module.generate(model.system, numerics or ocp.numerics, wind_speed_reference, tau)
    x0, xc = g.states[0], g.states[1:].T
    u0 = np.zeros(len(CONTROLS))
    zc = np.array([float(model.algebraic_solution(x, u0, wind_speed_reference)) for x in xc.T])
    N = ocp.numerics.intervals
    w0 = ocp.pack(x0, xc, zc, np.zeros((ocp.nu, N)), np.zeros((ocp.nf, N)), g.period)
    return w0, xc[ocp.tracked]


def continuation_start(site: Site, altitude: float) -> float:
    """:data:`CONTINUATION_START` as a reference speed of ``site`` [m/s]: the one that gives, at
    ``altitude`` [m] (the guess's), the wind that 13 m/s gives on the log law from 10 m over
    0.1 m. 13 m/s on that site itself; 19.5 m/s for the log law from a 100 m reference (the
    ratio ln(1000) / ln(100) at any altitude)."""
    start = reference_wind_speed(site, altitude, wind_log(altitude, CONTINUATION_START))
    return round(float(start), 9)          # 13.0 on the tuned site, not 12.999999999999998


def guess_altitude(numerics: Numerics) -> float:
    """The altitude of the generated guess's centre [m]: L sin(elevation)."""
    return numerics.guess_tether_length * float(np.sin(numerics.guess_elevation))


def continuation_speeds(wind_speed_reference: float,
                        start: float = CONTINUATION_START) -> list[float]:
    """Wind speeds of a cold start: [w] up to ``start`` (:func:`continuation_start`), else
    ``start``, then steps of :data:`CONTINUATION_STEP` ending exactly at
    ``wind_speed_reference`` [m/s]."""
    w = float(wind_speed_reference)
    if w <= start:
        return [w]
    n = int(np.ceil((w - start) / CONTINUATION_STEP))
    return [float(v) for v in np.linspace(start, w, n + 1)]
