"""Annual energy production, capacity factor and households from a power curve and a wind resource
(section IV and eq. 25 of the reference paper; bin method of IEC 61400-12-1)."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PchipInterpolator

from awesopt.energy.wind_resource import WindResource
from awesopt.errors import AwesoptWarning, InputError
from awesopt.model.units import KWH, MWH

HOURS_PER_YEAR = 8760.0
#: Household consumption used by the reference paper [J per year] (3500 kWh).
HOUSEHOLD_ENERGY = 3500.0 * KWH
#: The household consumption a count of households may be made from [J per year]: 1 kWh to
#: 1 GWh a year covers any household (and any other unit of consumption) without the count
#: overflowing to infinity.
HOUSEHOLD_ENERGY_RANGE = (1.0 * KWH, 1e6 * KWH)
#: A rated power below this fraction of the curve's maximum gets a warning (ratings are rounded:
#: the paper rates its 10.31 kW curve at 10.3 kW).
RATED_POWER_SLACK = 0.99


def _curve(wind_speeds, power):
    w = np.asarray(wind_speeds, dtype=float)
    p = np.asarray(power, dtype=float)
    if w.ndim != 1 or w.shape != p.shape or w.size < 2:
        raise ValueError("the power curve needs at least two points, wind speeds and powers of "
                         f"equal length (got {w.shape} and {p.shape})")
    if np.any(np.diff(w) <= 0):
        raise ValueError("the power curve's wind speeds must increase strictly")
    if np.any(~np.isfinite(p)):
        raise ValueError("the power curve has non-finite powers: drop failed points first")
    return w, p


#: How the AEP reads a power curve between its points: ``"pchip"``, the shape-preserving cubic
#: of Fritsch and Carlson (SciPy's ``PchipInterpolator``: monotone where the points are, no
#: overshoot at the knee or at cut-out: the closer reading, docs/tuning.md), or ``"linear"``.
INTERPOLATIONS = ("pchip", "linear")


def segment_polynomials(wind_speeds, power, interpolation: str = "pchip") -> np.ndarray:
    """The curve on each segment as a cubic in (w - w_i): coefficients, highest power first, of
    shape (4, n - 1) [W/(m/s)^3, W/(m/s)^2, W/(m/s), W]."""
    w, p = _curve(wind_speeds, power)
    if interpolation == "pchip":
        return PchipInterpolator(w, p).c
    if interpolation == "linear":
        zero = np.zeros(w.size - 1)
        return np.vstack([zero, zero, np.diff(p) / np.diff(w), p[:-1]])
    raise ValueError(f"interpolation {interpolation!r}: expected one of {INTERPOLATIONS}")


def _segment_means(wind_speeds, power, resource: WindResource, interpolation: str = "pchip"):
    """integral of P(w) f(w) dw over each segment of the interpolated curve [W], exact: with
    P = sum_m c_m (w - w_i)^m, each (w - w_i)^m is expanded in the resource's partial moments
    integral of w^j f dw (closed form for both kinds of resource)."""
    coefficients = segment_polynomials(wind_speeds, power, interpolation)
    w = np.asarray(wind_speeds, dtype=float)
    lower, upper = w[:-1], w[1:]
    moments = [resource.partial_moment(lower, upper, j) for j in range(4)]
    total = np.zeros(lower.size)
    for m in range(4):
        about_lower = sum(math.comb(m, j) * (-lower) ** (m - j) * moments[j] for j in range(m + 1))
        total += coefficients[3 - m] * about_lower
    return total


def mean_power(wind_speeds, power, resource: WindResource, interpolation: str = "pchip") -> float:
    """Expected power integral of P(w) f(w) dw [W], exact for the interpolated curve.

    Parameters
    ----------
    wind_speeds : array
        Increasing wind speeds at the reference height [m/s].
    power : array
        Average electrical power at those speeds [W]; negative values count.
    resource : WindResource or HistogramResource
        Distribution of the reference-height wind.
    interpolation : {"pchip", "linear"}
        How the curve is read between its points (:data:`INTERPOLATIONS`).

    Notes
    -----
    Outside [w_0, w_n] the power is zero (parked below the first point, nothing beyond the last,
    i.e. beyond cut-out). On each segment the curve is a polynomial, and for a Weibull resource
    integral w^j f dw = A^j Gamma(1 + j/k) [P(1 + j/k, (w/A)^k)], with P the regularised lower
    incomplete gamma function.
    """
    return float(np.sum(_segment_means(wind_speeds, power, resource, interpolation)))


def annual_energy(wind_speeds, power, resource: WindResource, interpolation: str = "pchip") -> float:
    """AEP = 8760 h * integral of P(w) f(w) dw [J] (see :func:`mean_power`)."""
    return HOURS_PER_YEAR * 3600.0 * mean_power(wind_speeds, power, resource, interpolation)


def interpolation_errors(wind_speeds, power, resource: WindResource) -> np.ndarray:
    """An estimate of each segment's error in the AEP from reading the curve between its points
    [J]: the AEP of the segment read linearly minus read by the cubic, in absolute value. The
    difference of the two readings is an estimate of the linear reading's error, and so (the
    cubic being the closer) an overestimate of the cubic's (docs/tuning.md)."""
    segments = [_segment_means(wind_speeds, power, resource, kind) for kind in INTERPOLATIONS]
    return HOURS_PER_YEAR * 3600.0 * np.abs(segments[0] - segments[1])


def relative_interval_errors(resources):
    """The sweep's error estimate for an adaptive grid (:data:`awesopt.curve.sweep.IntervalErrors`):
    ``errors(w, p)`` -> each interval's :func:`interpolation_errors` as a fraction of the AEP,
    the largest over ``resources`` [-] (zero for a resource without a positive AEP: nothing to
    refine for)."""
    resources = tuple(resources)

    def errors(wind_speeds, power):
        shares = []
        for resource in resources:
            total = abs(annual_energy(wind_speeds, power, resource))
            segments = interpolation_errors(wind_speeds, power, resource)
            shares.append(segments / total if total > 0 else np.zeros(segments.shape))
        return np.max(shares, axis=0)

    return errors


def annual_energy_bins(wind_speeds, power, resource: WindResource) -> float:
    """AEP by the bin method of IEC 61400-12-1 [J]:
    N_h sum_i [F(V_i) - F(V_i-1)] (P_i-1 + P_i) / 2 over the curve's points."""
    w, p = _curve(wind_speeds, power)
    prob = resource.cdf(w[1:]) - resource.cdf(w[:-1])
    return float(HOURS_PER_YEAR * 3600.0 * np.sum(prob * 0.5 * (p[1:] + p[:-1])))


def energy_per_bin(wind_speeds, power, resource: WindResource):
    """Annual energy of each segment of the curve [J] (for Fig. 8-style bar charts), exact for
    the shape-preserving reading (:func:`annual_energy`)."""
    return HOURS_PER_YEAR * 3600.0 * _segment_means(wind_speeds, power, resource)


def capacity_factor(annual_energy_j: float, rated_power: float) -> float:
    """c_f = E_AEP / (8760 h P_max), eq. 25 [-]."""
    if not rated_power > 0:
        raise ValueError(f"rated power = {rated_power!r} W: must be > 0 for a capacity factor")
    return annual_energy_j / (HOURS_PER_YEAR * 3600.0 * rated_power)


@dataclass(frozen=True)
class EnergyYield:
    """AEP and what follows from it, for one wind resource.

    Attributes
    ----------
    resource : WindResource
    annual_energy : float
        Exact integral of the shape-preserving curve [J].
    annual_energy_bins : float
        IEC 61400-12-1 bin method on the curve's points [J].
    interpolation_error : float
        Estimated error of ``annual_energy`` from reading the curve between its points
        (:func:`interpolation_errors`, summed) [J].
    rated_power : float
        P_max used in the capacity factor [W].
    capacity_factor : float
        Eq. 25 [-].
    households : float
        annual_energy / household_energy [-].
    household_energy : float
        Consumption per household [J per year].
    """

    resource: WindResource
    annual_energy: float
    annual_energy_bins: float
    interpolation_error: float
    rated_power: float
    capacity_factor: float
    households: float
    household_energy: float

    @property
    def annual_energy_MWh(self) -> float:
        """The AEP in MWh, as it is read [MWh]."""
        return self.annual_energy / MWH

    def __str__(self) -> str:
        return (f"{self.resource.name}: AEP {self.annual_energy_MWh:.2f} MWh (bin method "
                f"{self.annual_energy_bins / MWH:.2f}; interpolation within "
                f"{self.interpolation_error / MWH:.2f}), capacity factor "
                f"{100 * self.capacity_factor:.1f} % of {self.rated_power / 1e3:.2f} kW, "
                f"{self.households:.1f} households of {self.household_energy / KWH:g} kWh")


def check_household_energy(household_energy: float) -> float:
    """``household_energy`` [J per year] if it lies in :data:`HOUSEHOLD_ENERGY_RANGE`, else an
    :class:`InputError` naming the range in kWh per year (checked before a sweep, too)."""
    low, high = HOUSEHOLD_ENERGY_RANGE
    if not (isinstance(household_energy, (int, float)) and low <= household_energy <= high):
        raise InputError(f"household energy = {household_energy / KWH:g} kWh per year: must be "
                         f"from {low / KWH:g} to {high / KWH:g} kWh per year")
    return float(household_energy)


def energy_yield(wind_speeds, power, resource: WindResource, rated_power: float | None = None,
                 household_energy: float = HOUSEHOLD_ENERGY) -> EnergyYield:
    """AEP (exact and bin method), capacity factor and households.

    ``rated_power`` [W] defaults to the curve's maximum; one more than 1 % below it gets a warning (the capacity
    factor then exceeds what the system can deliver at its rating).
    """
    check_household_energy(household_energy)
    w, p = _curve(wind_speeds, power)
    rated = float(np.max(p)) if rated_power is None else float(rated_power)
    if rated_power is None and not rated > 0:
        raise InputError(f"the power curve's maximum is {rated:g} W: with no net power anywhere "
                         "there is no rating for a capacity factor (give one)")
    if not (math.isfinite(rated) and rated > 0):
        raise InputError(f"rated power = {rated_power!r} W: must be a finite number > 0")
    if rated < RATED_POWER_SLACK * float(np.max(p)):
        warnings.warn(f"rated power {rated:g} W is more than 1 % below the power curve's maximum "
                      f"{float(np.max(p)):g} W: the capacity factor is relative to that smaller "
                      "rating", AwesoptWarning, stacklevel=2)
    aep = annual_energy(w, p, resource)
    return EnergyYield(resource=resource, annual_energy=aep,
                       annual_energy_bins=annual_energy_bins(w, p, resource),
                       interpolation_error=float(np.sum(interpolation_errors(w, p, resource))),
                       rated_power=rated,
                       capacity_factor=capacity_factor(aep, rated), households=aep / household_energy,
                       household_energy=household_energy)
