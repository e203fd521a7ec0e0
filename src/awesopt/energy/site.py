"""A site as the field describes it: an awesIO wind resource (IEA Wind Task 48; the files that
AWESPA's ERA5 clustering writes) of wind-profile shapes over altitude and the probability of
each shape at each wind speed and direction, at the file's reference height (Schelbergen et al.,
Wind Energ. Sci. 5, 2020, "Clustering wind profile shapes to estimate airborne wind energy
production").

The reader takes the layouts in use: ``profiles`` (AWESPA 1.0.0) or ``clusters`` (awesIO's
schema), plain keys (``reference_height``, ``bin_edges``) or unit-suffixed ones
(``reference_height_m``, ``bin_edges_m_s``), a probability matrix in percent or in fractions of
all samples. Every failure is one line naming the key and what was expected.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from awesopt.energy.wind_resource import HistogramResource
from awesopt.errors import DataError, read_user_text
from awesopt.files import parse_yaml

#: How far the probability matrix may sum from 1 or from 100 (percent) [-, relative].
SUM_TOLERANCE = 1e-3


@dataclass(frozen=True)
class WindProfile:
    """One wind-profile shape: the wind's components over altitude, normalised so that the
    speed at the reference height is 1 (u along the mean direction, v across it)."""

    id: int
    altitudes: np.ndarray        #: [m]
    u: np.ndarray                #: [-]
    v: np.ndarray                #: [-]


@dataclass(frozen=True)
class ProfiledResource:
    """An awesIO wind resource: profiles, bins and their probabilities (fractions of all
    samples, summing to 1)."""

    name: str
    reference_height: float            #: [m]
    profiles: tuple[WindProfile, ...]
    speed_edges: np.ndarray            #: wind-speed bin edges at the reference height [m/s]
    direction_edges: np.ndarray        #: wind-direction bin edges [deg]
    probability: np.ndarray            #: [profiles x speed bins x direction bins], sums to 1

    def weight(self, index: int) -> float:
        """The probability of profile ``index`` (its share of all samples) [-]."""
        return float(self.probability[index].sum())

    def speed_resource(self, index: int | None = None) -> HistogramResource:
        """The wind-speed distribution of profile ``index`` (all profiles: None) over every
        direction, as a histogram resource (normalised: the profile's weight is
        :meth:`weight`)."""
        matrix = self.probability if index is None else self.probability[index:index + 1]
        label = "all profiles" if index is None else f"profile {self.profiles[index].id}"
        return HistogramResource(f"{self.name}, {label}", tuple(map(float, self.speed_edges)),
                                 tuple(map(float, matrix.sum(axis=(0, 2)))))


def _key(mapping: dict, where: str, *names: str):
    """The value of the first of ``names`` that ``mapping`` has."""
    if not isinstance(mapping, dict):
        raise DataError(f"{where}: expected a mapping")
    for name in names:
        if name in mapping:
            return mapping[name]
    raise DataError(f"{where}: no key {' or '.join(repr(n) for n in names)}")


def _document(path: Path, schema: str, what: str) -> tuple[dict, dict]:
    """An awesIO file of ``schema`` (``wind_resource_schema.yml``, ...): its document and its
    metadata, bounded in size and depth (:func:`awesopt.files.parse_yaml`)."""
    try:
        doc = parse_yaml(read_user_text(path, what, DataError, "awesio"))
    except ValueError as exc:
        if isinstance(exc, DataError):
            raise
        raise DataError(f"{path}: not {what} ({str(exc)[:200]})") from None
    meta = _key(doc, str(path), "metadata")
    if _key(meta, f"{path}: metadata", "schema") != schema:
        raise DataError(f"{path}: metadata.schema: expected {schema}")
    return doc, meta


def _numbers(value, where: str, ndim: int = 1) -> np.ndarray:
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise DataError(f"{where}: expected {'a list' if ndim == 1 else 'nested lists'} of "
                        "numbers") from None
    if array.ndim != ndim or not np.all(np.isfinite(array)):
        raise DataError(f"{where}: expected {ndim}-dimensional finite numbers, got shape "
                        f"{array.shape}")
    return array


def _edges(doc: dict, key: str, where: str) -> np.ndarray:
    bins = _key(doc, where, key)
    edges = _numbers(_key(bins, f"{where}: {key}", "bin_edges", "bin_edges_m_s", "bin_edges_deg"),
                     f"{where}: {key}.bin_edges")
    if edges.size < 2 or np.any(np.diff(edges) <= 0):
        raise DataError(f"{where}: {key}.bin_edges must be at least two increasing numbers")
    return edges


def _profiles(doc: dict, altitudes: np.ndarray, where: str) -> tuple[WindProfile, ...]:
    entries = _key(doc, where, "profiles", "clusters")
    if not isinstance(entries, list) or not entries:
        raise DataError(f"{where}: profiles: expected a non-empty list")
    profiles = []
    for i, entry in enumerate(entries):
        at = f"{where}: profiles[{i}]"
        u = _numbers(_key(entry, at, "u_normalized"), f"{at}.u_normalized")
        v = _numbers(_key(entry, at, "v_normalized"), f"{at}.v_normalized")
        if not (u.size == v.size == altitudes.size):
            raise DataError(f"{at}: {u.size} u and {v.size} v values for {altitudes.size} "
                            "altitudes")
        profiles.append(WindProfile(int(_key(entry, at, "id")), altitudes, u, v))
    return tuple(profiles)


def read_profiled_resource(path: str | Path) -> ProfiledResource:
    """An awesIO wind-resource file (module description).

    Raises
    ------
    DataError
        Naming the key: a missing key, a profile with fewer values than altitudes, a matrix
        whose shape is not profiles x speed bins x direction bins, a negative probability or
        one that does not sum to 1 or 100, a negative wind speed, a file over 16 MiB.
    """
    path = Path(path)
    where = str(path)
    doc, meta = _document(path, "wind_resource_schema.yml", "an awesIO wind resource")
    height = float(_numbers([_key(meta, f"{where}: metadata", "reference_height",
                                  "reference_height_m")], f"{where}: metadata.reference_height")[0])
    if not height > 0:
        raise DataError(f"{where}: metadata.reference_height: expected a height > 0 m")
    altitudes = _numbers(_key(doc, where, "altitudes", "altitudes_m"), f"{where}: altitudes")
    profiles = _profiles(doc, altitudes, where)
    speeds = _edges(doc, "wind_speed_bins", where)
    if speeds[0] < 0:
        raise DataError(f"{where}: wind_speed_bins.bin_edges: a negative wind speed, "
                        f"{speeds[0]:g} m/s")
    data = _key(_key(doc, where, "probability_matrix"), f"{where}: probability_matrix", "data")
    matrix = _numbers(data, f"{where}: probability_matrix.data",
                      ndim=2 if np.ndim(data) == 2 else 3)
    matrix = matrix if matrix.ndim == 3 else matrix[:, :, None]
    directions = (_edges(doc, "wind_direction_bins", where) if "wind_direction_bins" in doc
                  else np.linspace(0.0, 360.0, matrix.shape[2] + 1))   # equal sectors
    expected = (len(profiles), speeds.size - 1, directions.size - 1)
    if matrix.shape != expected:
        raise DataError(f"{where}: probability_matrix.data has shape {matrix.shape}, expected "
                        f"{expected} (profiles x wind-speed bins x direction bins)")
    if np.any(matrix < 0):
        raise DataError(f"{where}: probability_matrix.data: a negative probability")
    total = float(matrix.sum())
    scale = next((s for s in (1.0, 100.0) if abs(total / s - 1) <= SUM_TOLERANCE), None)
    if scale is None:
        raise DataError(f"{where}: probability_matrix.data sums to {total:.6g}, expected 1 "
                        "(fractions) or 100 (percent)")
    name = str(meta.get("name", path.stem))[:80]
    return ProfiledResource(name, height, profiles, speeds, directions, matrix / scale)



def read_awesio(path: str | Path, site) -> HistogramResource:
    """The wind-speed distribution of an awesIO wind-resource file over all its profiles and
    directions, as a resource at the ``site``'s reference height (the file's must be the same:
    awesopt's model has one wind profile, the site's; :mod:`awesopt.model.atmosphere`).

    Raises
    ------
    DataError
        As :func:`read_profiled_resource`, or for another reference height.
    """
    resource = read_profiled_resource(path)
    if abs(resource.reference_height - site.reference_height) > 1e-9:
        raise DataError(f"{path}: not an awesIO wind resource at this site's height (its "
                        f"reference height is {resource.reference_height:g} m, the site's "
                        f"{site.reference_height:g} m)")
    total = resource.speed_resource()
    return HistogramResource(f"awesIO {resource.name} ({Path(path).name})", total.edges,
                             total.probabilities)


# --------------------------------------------------------------------------------------------
# Power curves per profile (awesIO power_curves_schema.yml), and their yield at a site
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class ProfileCurve:
    """One power curve of an awesIO power-curve file: a wind profile's."""

    profile_id: int
    probability_weight: float          #: the profile's share of the site's samples [-]
    wind_speeds: np.ndarray            #: at the reference height [m/s]
    power: np.ndarray                  #: cycle-average electrical power [W]


def read_power_curves(path: str | Path) -> tuple[float | None, tuple[ProfileCurve, ...]]:
    """The reference height [m] (None where the file names none) and the power curves of an
    awesIO power-curve file (the current layout: ``reference_wind_speeds`` and
    ``power_curves[].wind_speed_data[].performance.electrical_power.average_cycle_power``).

    Raises
    ------
    DataError
        Naming the key that is missing or not what the layout has.
    """
    path = Path(path)
    where = str(path)
    doc, meta = _document(path, "power_curves_schema.yml", "an awesIO power-curve file")
    site = meta.get("wind_resource") if isinstance(meta.get("wind_resource"), dict) else {}
    height = site.get("reference_height", meta.get("reference_height"))
    speeds = _numbers(_key(doc, where, "reference_wind_speeds"), f"{where}: reference_wind_speeds")
    if speeds.size < 2 or np.any(np.diff(speeds) <= 0) or speeds[0] < 0:
        raise DataError(f"{where}: reference_wind_speeds: expected at least two increasing wind "
                        "speeds >= 0")
    entries = _key(doc, where, "power_curves")
    if not isinstance(entries, list) or not entries:
        raise DataError(f"{where}: power_curves: expected a non-empty list")
    curves = []
    for i, entry in enumerate(entries):
        at = f"{where}: power_curves[{i}]"
        data = _key(entry, at, "wind_speed_data")
        if not isinstance(data, list) or len(data) != speeds.size:
            raise DataError(f"{at}.wind_speed_data: expected {speeds.size} entries, one per "
                            "reference wind speed")
        try:
            power = [float(d["performance"]["electrical_power"]["average_cycle_power"])
                     for d in data]
        except (KeyError, TypeError, ValueError):
            raise DataError(f"{at}.wind_speed_data: expected performance.electrical_power."
                            "average_cycle_power in every entry") from None
        curves.append(ProfileCurve(int(entry.get("profile_id", i + 1)),
                                   float(entry.get("probability_weight", math.nan)), speeds,
                                   _numbers(power, f"{at} power")))
    return (float(height) if height is not None else None), tuple(curves)


@dataclass(frozen=True)
class SiteYield:
    """The annual energy of a site's power curves (one per profile) [J], in total, by profile,
    by wind-direction bin and by wind-speed bin (each sums to the total)."""

    total: float
    by_profile: dict[int, float]
    by_direction: np.ndarray
    by_speed: np.ndarray
    direction_edges: np.ndarray        #: [deg]
    speed_edges: np.ndarray            #: [m/s]


def _energy(curve: ProfileCurve, edges, probabilities) -> float:
    """The annual energy of ``curve`` over the histogram (``probabilities``, absolute shares of
    the year) [J]: awesopt's reading (:func:`awesopt.energy.aep.annual_energy`)."""
    from awesopt.energy.aep import annual_energy

    weight = float(np.sum(probabilities))
    if weight <= 0:
        return 0.0
    resource = HistogramResource("bin", tuple(map(float, edges)), tuple(map(float, probabilities)))
    return weight * annual_energy(curve.wind_speeds, curve.power, resource)


def site_yield(curves, resource: ProfiledResource) -> SiteYield:
    """The annual energy of ``curves`` (one per profile of ``resource``, in its order) at the
    site: each profile's curve over its own wind-speed distribution in each direction sector.

    Raises
    ------
    DataError
        Where the curves are not one per profile.
    """
    if len(curves) != len(resource.profiles):
        raise DataError(f"{len(curves)} power curves for the {len(resource.profiles)} profiles of "
                        f"the wind resource {resource.name!r}: expected one per profile")
    p = resource.probability
    edges = resource.speed_edges
    by_direction = np.zeros(p.shape[2])
    by_speed = np.zeros(p.shape[1])
    by_profile = {}
    for i, curve in enumerate(curves):
        for k in range(p.shape[2]):
            by_direction[k] += _energy(curve, edges, p[i, :, k])
        for j in range(p.shape[1]):
            masked = np.zeros(p.shape[1])
            masked[j] = p[i, j].sum()
            by_speed[j] += _energy(curve, edges, masked)
        by_profile[resource.profiles[i].id] = _energy(curve, edges, p[i].sum(axis=1))
    return SiteYield(float(sum(by_profile.values())), by_profile, by_direction, by_speed,
                     resource.direction_edges, edges)
