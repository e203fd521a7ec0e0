"""A power curve against another on a stretched wind axis: the wind scale k that makes ``P(k w)``
closest to a reference curve (how far the paper's Fig. 8 is from a curve, in wind: docs/results.md)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

@dataclass(frozen=True)
class WindScaleFit:
    """The wind scale k that makes ``P(k w)`` closest to a reference curve ``P_ref(w)``."""

    scale: float                   #: k [-]
    wind_speeds: np.ndarray        #: the reference points fitted [m/s]
    residuals: np.ndarray          #: P(k w) - P_ref(w) at them [W]

    @property
    def mean_abs(self) -> float:
        """Mean |P(k w) - P_ref(w)| [W]."""
        return float(np.mean(np.abs(self.residuals)))

    @property
    def max_abs(self) -> float:
        """Largest |P(k w) - P_ref(w)| [W]."""
        return float(np.max(np.abs(self.residuals)))


def fit_wind_scale(wind_speeds, power, reference_wind_speeds, reference_power,
                   scale_range: tuple[float, float] = (0.5, 2.0)) -> WindScaleFit:
    """The scale k in ``scale_range`` that minimises the squared difference between the curve
    at k w and the reference at w, over the reference points that k w keeps inside the curve for
    every k of the range (a fixed set: the objective is smooth in k).

    Parameters
    ----------
    wind_speeds, power : array
        The curve [m/s], [W], interpolated shape-preserving (PCHIP).
    reference_wind_speeds, reference_power : array
        The reference curve's points [m/s], [W].
    scale_range : (float, float)
        The k searched [-].

    Raises
    ------
    ValueError
        Where fewer than two reference points stay inside the curve over the whole range.
    """
    from scipy.interpolate import PchipInterpolator
    from scipy.optimize import minimize_scalar

    w, p = (np.asarray(v, dtype=float) for v in (wind_speeds, power))
    w_ref, p_ref = (np.asarray(v, dtype=float) for v in (reference_wind_speeds, reference_power))
    low, high = scale_range
    inside = (w_ref * low >= w.min()) & (w_ref * high <= w.max())
    if inside.sum() < 2:
        raise ValueError(f"{int(inside.sum())} reference points stay within the curve's "
                         f"{w.min():g} to {w.max():g} m/s for k from {low:g} to {high:g}: at "
                         "least two are needed")
    curve = PchipInterpolator(w, p)
    w_fit, p_fit = w_ref[inside], p_ref[inside]
    best = minimize_scalar(lambda k: float(np.sum((curve(k * w_fit) - p_fit) ** 2)),
                           bounds=scale_range, method="bounded", options={"xatol": 1e-7})
    k = float(best.x)
    return WindScaleFit(k, w_fit, curve(k * w_fit) - p_fit)

