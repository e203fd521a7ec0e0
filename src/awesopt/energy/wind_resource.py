"""Wind resource at the reference height: Weibull and Rayleigh distributions, the IEC 61400-1
classes, a maximum-likelihood Weibull fit to measured wind speeds, and measured distributions
used as they are (a histogram: from a time series, a CSV of bins, or an awesIO wind-resource
file)."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import special, stats

from awesopt.config import ConfigError, Site
from awesopt.errors import DataError, read_user_text
from awesopt.model import atmosphere
from awesopt.model.units import column_name

#: The wind classes an assessment uses by default, and an adaptive power curve refines for
#: (the reference paper's Table I: IEC classes I and II); the command line's too.
DEFAULT_CLASSES = ("I", "II")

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
        return self.partial_moment(lower, upper, 1)

    def partial_moment(self, lower, upper, order: int):
        """integral of w^n f(w) dw from ``lower`` to ``upper`` [m^n/s^n], n = ``order`` >= 0:
        A^n Gamma(1 + n/k) [P(1 + n/k, (w/A)^k)] with P the regularised lower incomplete gamma
        function (closed form)."""
        a = 1.0 + order / self.shape
        return self.scale ** order * math.gamma(a) * (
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
                      column: str | None = None, distribution: str = "weibull"):
    """The wind resource at the reference height of a measured time series.

    The speeds measured at ``measurement_height`` [m] are converted to the site's reference height
    with its shear law, then either fitted by maximum likelihood (``distribution="weibull"``,
    a :class:`WindResource`) or used as they are (``"measured"``: their histogram in bins of
    :data:`SAMPLE_BIN_WIDTH`, a :class:`HistogramResource`).
    """
    if distribution not in ("weibull", "measured"):
        raise ConfigError(f"distribution = {distribution!r}: allowed values are weibull, measured")
    if not (measurement_height > site.roughness_length):
        raise ConfigError(f"measurement height = {measurement_height!r} m: must be above the "
                          f"roughness length {site.roughness_length} m")
    speeds = read_wind_speeds(path, column)
    reference = atmosphere.reference_wind_speed(site, measurement_height, speeds)
    if distribution == "measured":
        return histogram_of(reference, f"measured ({Path(path).name}, {speeds.size} samples at "
                                       f"{measurement_height:g} m, used as measured)")
    k, a = fit_weibull(reference)
    return WindResource(f"measured ({Path(path).name}, {speeds.size} samples at "
                        f"{measurement_height:g} m): Weibull k = {k:.2f}, A = {a:.2f} m/s", k, a)


# --------------------------------------------------------------------------------------------
# Measured distributions, used as they are
# --------------------------------------------------------------------------------------------

#: Bin width of the histogram a measured time series is used as [m/s]: fine against the power
#: curve's 0.5 m/s steps (the density is uniform within a bin).
SAMPLE_BIN_WIDTH = 0.1


@dataclass(frozen=True)
class HistogramResource:
    """A measured distribution of the reference-height wind speed: the probability of each
    wind-speed bin, uniform within the bin.

    Attributes
    ----------
    name : str
    edges : tuple of float
        Bin edges [m/s], increasing from >= 0.
    probabilities : tuple of float
        The probability of each bin [-] (normalised to sum 1).
    """

    name: str
    edges: tuple[float, ...]
    probabilities: tuple[float, ...]

    def __post_init__(self):
        e = np.asarray(self.edges, dtype=float)
        p = np.asarray(self.probabilities, dtype=float)
        if e.ndim != 1 or e.size < 2 or p.shape != (e.size - 1,):
            raise DataError(f"{self.name}: {e.size} bin edges and {p.size} probabilities; "
                            "expected one probability per bin (edges one more)")
        if not (np.all(np.isfinite(e)) and e[0] >= 0 and np.all(np.diff(e) > 0)):
            raise DataError(f"{self.name}: bin edges must be finite, >= 0 and increasing")
        if not (np.all(np.isfinite(p)) and np.all(p >= 0) and p.sum() > 0):
            raise DataError(f"{self.name}: probabilities must be finite, >= 0, not all zero")
        object.__setattr__(self, "edges", tuple(float(v) for v in e))
        object.__setattr__(self, "probabilities", tuple(float(v) for v in p / p.sum()))

    @property
    def mean(self) -> float:
        """Mean wind speed [m/s]."""
        e = np.asarray(self.edges)
        return float(np.dot(self.probabilities, 0.5 * (e[1:] + e[:-1])))

    def pdf(self, wind_speed):
        """Probability density f(w) [s/m]: each bin's probability over its width."""
        e, p = np.asarray(self.edges), np.asarray(self.probabilities)
        w = np.asarray(wind_speed, dtype=float)
        i = np.searchsorted(e, w, side="right") - 1
        inside = (i >= 0) & (i < p.size)
        return np.where(inside, p[np.clip(i, 0, p.size - 1)] / np.diff(e)[np.clip(i, 0, p.size - 1)],
                        0.0)

    def cdf(self, wind_speed):
        """Cumulative probability F(w) [-], linear within each bin."""
        e = np.asarray(self.edges)
        return np.interp(wind_speed, e, np.concatenate([[0.0], np.cumsum(self.probabilities)]))

    def partial_mean(self, lower, upper):
        """integral of w f(w) dw from ``lower`` to ``upper`` [m/s] (closed form)."""
        return self.partial_moment(lower, upper, 1)

    def partial_moment(self, lower, upper, order: int):
        """integral of w^n f(w) dw from ``lower`` to ``upper`` [m^n/s^n], n = ``order`` >= 0
        (closed form: within a bin of density d, d (w^(n+1) - e^(n+1)) / (n + 1))."""
        return self._moment(upper, order) - self._moment(lower, order)

    def _moment(self, wind_speed, order: int):
        """integral of w^n f(w) dw from 0 to ``wind_speed``."""
        e, p = np.asarray(self.edges), np.asarray(self.probabilities)
        density = p / np.diff(e)
        n = order + 1
        at_edges = np.concatenate([[0.0], np.cumsum(density * (e[1:] ** n - e[:-1] ** n) / n)])
        w = np.clip(np.asarray(wind_speed, dtype=float), e[0], e[-1])
        i = np.clip(np.searchsorted(e, w, side="right") - 1, 0, p.size - 1)
        return at_edges[i] + density[i] * (w ** n - e[i] ** n) / n


def histogram_of(samples, name: str, width: float = SAMPLE_BIN_WIDTH) -> HistogramResource:
    """A time series of wind speeds [m/s] as its histogram of bins ``width`` wide, from 0."""
    data = np.asarray(samples, dtype=float)
    data = data[np.isfinite(data) & (data >= 0)]
    if data.size < 10:
        raise DataError(f"wind data: {data.size} wind speeds >= 0; at least 10 are needed")
    edges = width * np.arange(0, math.floor(data.max() / width) + 2)
    counts, _ = np.histogram(data, bins=edges)
    return HistogramResource(name, tuple(edges), tuple(counts.astype(float)))


def read_histogram(path: str | Path) -> HistogramResource:
    """A measured histogram from a CSV file of two columns: the bin centres [m/s] (a header
    naming the unit, ``wind_m_s``) and each bin's frequency (hours, counts or fractions: it is
    normalised). The bins' edges lie halfway between the centres."""
    path = Path(path)
    text = read_user_text(path, "the wind histogram", DataError, "wind data")
    rows = [r for r in csv.reader(text.splitlines()) if r and not r[0].lstrip().startswith("#")]
    try:
        values = np.array([[float(r[0]), float(r[1])] for r in rows[1:]])
    except (ValueError, IndexError):
        raise DataError(f"{path}: expected a header and rows of two numbers: bin centre [m/s], "
                        "frequency") from None
    if values.shape[0] < 2:
        raise DataError(f"{path}: {values.shape[0]} bins; a histogram needs at least two")
    centres, frequency = values[:, 0], values[:, 1]
    if np.any(np.diff(centres) <= 0):
        raise DataError(f"{path}: the bin centres must increase")
    middle = 0.5 * (centres[1:] + centres[:-1])
    edges = np.concatenate([[max(0.0, centres[0] - (middle[0] - centres[0]))], middle,
                            [centres[-1] + (centres[-1] - middle[-1])]])
    return HistogramResource(f"measured histogram ({path.name})", tuple(edges), tuple(frequency))


def resource_record(resource) -> dict:
    """A wind resource as the data of ``summary.json``: its name and distribution."""
    if isinstance(resource, HistogramResource):
        return {"name": resource.name, "distribution": "histogram",
                column_name("bin_edges"): list(resource.edges),
                "probabilities": list(resource.probabilities)}
    return {"name": resource.name, "distribution": "weibull", "weibull_shape": resource.shape,
            column_name("weibull_scale"): resource.scale}


def resource_from_record(record: dict):
    """The wind resource of a :func:`resource_record`."""
    if record.get("distribution") == "histogram":
        return HistogramResource(record["name"], tuple(record[column_name("bin_edges")]),
                                 tuple(record["probabilities"]))
    return WindResource(record["name"], record["weibull_shape"],
                        record[column_name("weibull_scale")])
