"""Wind resource at the reference height: Weibull and Rayleigh distributions, the IEC 61400-1
classes, and a maximum-likelihood Weibull fit to measured wind speeds."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import special, stats

from awesopt import atmosphere
from awesopt.config import ConfigError, Site
from awesopt.errors import DataError, read_user_text

#: Annual mean wind speed V_ave of the IEC 61400-1 classes at hub height [m/s]
#: (V_ave = 0.2 V_ref with V_ref = 50, 42.5, 37.5 m/s), Rayleigh distributed.
IEC_CLASS_MEAN = {"I": 10.0, "II": 8.5, "III": 7.5}


#: The Weibull parameters a wind resource may have: shape k [-] and scale A [m/s]. Measured
#: sites lie well inside (k about 1.2 to 4, A 3 to 15 m/s); far outside, the distribution's
#: moments overflow (k = 1e-300) and the result would be a silent wrong number.
RESOURCE_RANGE = {"shape": (0.5, 20.0, ""), "scale": (0.1, 100.0, " m/s")}


def _number(value) -> bool:
    """A finite int or float, not a bool (TOML's ``true`` is no height)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


@dataclass(frozen=True)
class WindResource:
    """A Weibull distribution of the wind speed at the reference height.

    Attributes
    ----------
    name : str
        Label, e.g. ``"IEC class I (Rayleigh, mean 10 m/s)"``.
    shape : float
        Weibull shape k [-] (2 for Rayleigh).
    scale : float
        Weibull scale A [m/s].
    """

    name: str
    shape: float
    scale: float

    def __post_init__(self):
        for field_name, (low, high, unit) in RESOURCE_RANGE.items():
            value = getattr(self, field_name)
            if not (_number(value) and low <= value <= high):
                raise ConfigError(f"wind resource {field_name} = {value!r}: must be a number "
                                  f"from {low:g} to {high:g}{unit}")

    @property
    def mean(self) -> float:
        """Mean wind speed A Gamma(1 + 1/k) [m/s]."""
        return self.scale * math.gamma(1.0 + 1.0 / self.shape)

    def pdf(self, wind_speed):
        """Probability density f(w) [s/m]."""
        return weibull_pdf(wind_speed, self.shape, self.scale)

    def cdf(self, wind_speed):
        """Cumulative probability F(w) [-]."""
        return weibull_cdf(wind_speed, self.shape, self.scale)

    def partial_mean(self, lower, upper):
        """integral of w f(w) dw from ``lower`` to ``upper`` [m/s] (closed form)."""
        a = 1.0 + 1.0 / self.shape
        return self.scale * math.gamma(a) * (
            special.gammainc(a, (np.asarray(upper) / self.scale) ** self.shape)
            - special.gammainc(a, (np.asarray(lower) / self.scale) ** self.shape))


def weibull_pdf(wind_speed, shape, scale):
    """Weibull density f(w) = (k/A) (w/A)^(k-1) exp(-(w/A)^k) [s/m], zero for w < 0."""
    w = np.maximum(np.asarray(wind_speed, dtype=float), 0.0)
    return np.where(np.asarray(wind_speed) >= 0,
                    shape / scale * (w / scale) ** (shape - 1) * np.exp(-((w / scale) ** shape)), 0.0)


def weibull_cdf(wind_speed, shape, scale):
    """Weibull distribution F(w) = 1 - exp(-(w/A)^k) [-]."""
    w = np.maximum(np.asarray(wind_speed, dtype=float), 0.0)
    return 1.0 - np.exp(-((w / scale) ** shape))


def weibull(shape: float, scale: float, name: str | None = None) -> WindResource:
    """A Weibull resource with shape k [-] and scale A [m/s]."""
    return WindResource(name or f"Weibull (k = {shape:g}, A = {scale:g} m/s)", shape, scale)


def rayleigh(mean: float, name: str | None = None) -> WindResource:
    """A Rayleigh resource of mean speed [m/s]: Weibull with k = 2, A = 2 mean / sqrt(pi)."""
    if not (_number(mean) and mean > 0):
        raise ConfigError(f"mean wind speed = {mean!r}: must be a number > 0 [m/s]")
    return WindResource(name or f"Rayleigh (mean {mean:g} m/s)", 2.0, 2.0 * mean / math.sqrt(math.pi))


def iec_class(wind_class: str, mean: float | None = None, height: float | None = None,
              site: Site | None = None) -> WindResource:
    """The Rayleigh distribution of an IEC 61400-1 wind class (I, II, III) at the reference
    height, optionally with another mean [m/s].

    ``height``: where the class mean applies [m]. None (the default) reads it at the reference
    height, which is what the reference paper did (its Table I reproduces only so); IEC 61400-1
    defines it at hub height, and with ``height`` (e.g. the operating altitude) the mean is
    moved to the reference height along ``site``'s wind profile, which is then needed.
    """
    key = wind_class.strip().upper()
    if len(key) > 1 and key[-1] in "ABC":  # turbulence category: 1A, IIB, ...
        key = key[:-1]
    key = {"1": "I", "2": "II", "3": "III"}.get(key, key)
    if key not in IEC_CLASS_MEAN:
        raise ConfigError(f"wind class {wind_class!r}: allowed values are I, II, III "
                          "(or 1A, 2A, 3A: the turbulence letter does not change the distribution)")
    v = IEC_CLASS_MEAN[key] if mean is None else mean
    note = "" if mean is None else ", mean overridden"
    if height is None:
        return rayleigh(v, f"IEC class {key} (Rayleigh, mean {v:g} m/s{note})")
    if site is None:
        raise ValueError("a class mean at a height needs the site's wind profile")
    if not (_number(height) and height > 0):
        raise ConfigError(f"class mean height = {height!r}: must be a number > 0 [m]")
    at_reference = float(atmosphere.reference_wind_speed(site, height, v))
    return rayleigh(at_reference, f"IEC class {key} (Rayleigh, mean {v:g} m/s at {height:g} m"
                                  f"{note}; {at_reference:.3g} m/s at {site.reference_height:g} m)")


def fit_weibull(samples) -> tuple[float, float]:
    """Maximum-likelihood Weibull fit (location fixed at 0).

    Parameters
    ----------
    samples : array
        Wind speeds [m/s]; values <= 0 (calms) are excluded from the fit.

    Returns
    -------
    shape k [-], scale A [m/s]
    """
    data = np.asarray(samples, dtype=float)
    data = data[np.isfinite(data) & (data > 0)]
    if data.size < 10:
        raise DataError(f"wind data: {data.size} positive wind speeds; at least 10 are needed "
                          "for a Weibull fit")
    shape, _, scale = stats.weibull_min.fit(data, floc=0.0)
    return float(shape), float(scale)


def read_wind_speeds(path: str | Path, column: str | None = None) -> np.ndarray:
    """Wind speeds [m/s] from a CSV file: the named column, or the only numeric column."""
    path = Path(path)
    text = read_user_text(path, "the wind data", DataError, "wind data")
    rows = [r for r in csv.reader(text.splitlines()) if r and not r[0].lstrip().startswith("#")]
    if len(rows) < 2:
        raise DataError(f"{path}: expected a header line and wind speeds, found {len(rows)} lines")
    header = [h.strip() for h in rows[0]]

    def numeric(i):
        try:
            return np.array([float(r[i]) for r in rows[1:]])
        except (ValueError, IndexError):
            return None

    if column is not None:
        if column not in header:
            raise DataError(f"{path}: no column {column!r}; columns are {', '.join(header)}")
        values = numeric(header.index(column))
        if values is None:
            raise DataError(f"{path}: column {column!r} is not all numbers")
        return values
    candidates = [(h, v) for h, v in ((h, numeric(i)) for i, h in enumerate(header)) if v is not None]
    if len(candidates) != 1:
        raise DataError(f"{path}: found {len(candidates)} numeric columns "
                          f"({', '.join(h for h, _ in candidates) or 'none'}); name the wind-speed "
                          "column")
    return candidates[0][1]


def from_measurements(path: str | Path, measurement_height: float, site: Site,
                      column: str | None = None) -> WindResource:
    """Weibull resource at the reference height from a measured time series.

    The speeds measured at ``measurement_height`` [m] are converted to the site's reference height
    with its shear law, then fitted by maximum likelihood.
    """
    if not (measurement_height > site.roughness_length):
        raise ConfigError(f"measurement height = {measurement_height!r} m: must be above the "
                          f"roughness length {site.roughness_length} m")
    speeds = read_wind_speeds(path, column)
    reference = atmosphere.reference_wind_speed(site, measurement_height, speeds)
    k, a = fit_weibull(reference)
    return WindResource(f"measured ({Path(path).name}, {speeds.size} samples at "
                        f"{measurement_height:g} m): Weibull k = {k:.2f}, A = {a:.2f} m/s", k, a)
