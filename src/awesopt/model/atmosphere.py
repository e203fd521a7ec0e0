"""Air density (constant or ISA troposphere) and wind shear (logarithmic and power law, or a
tabulated profile: :mod:`awesopt.model.profile_table`).

Every function works on floats, NumPy arrays and CasADi symbols alike.
"""

from __future__ import annotations

import numpy as np

from awesopt.config import Site
from awesopt.model.profile_table import table_wind

#: ISA troposphere constants: lapse rate [K/m], sea-level temperature [K], gas constant of dry air
#: [J/(kg K)] and standard gravity [m/s^2] (ISO 2533:1975).
ISA_LAPSE_RATE = 0.0065
ISA_TEMPERATURE = 288.15
GAS_CONSTANT_AIR = 287.05
STANDARD_GRAVITY = 9.80665


def density_isa(altitude, density_ground=1.225):
    """Air density of the ISA troposphere.

    Parameters
    ----------
    altitude : float, array or CasADi symbol
        Altitude above the ground station [m], below 11 km.
    density_ground : float
        Density at altitude 0 [kg/m^3].

    Returns
    -------
    Density [kg/m^3].

    Notes
    -----
    rho(h) = rho_0 (1 - L h / T_0)^(g / (R L) - 1), with L, T_0, R, g of ISO 2533.
    """
    exponent = STANDARD_GRAVITY / (GAS_CONSTANT_AIR * ISA_LAPSE_RATE) - 1.0
    return density_ground * (1.0 - ISA_LAPSE_RATE * altitude / ISA_TEMPERATURE) ** exponent


def density(site: Site, altitude):
    """Air density at ``altitude`` [m] for the site's density model [kg/m^3]."""
    if site.density_model == "isa":
        return density_isa(altitude, site.air_density)
    return site.air_density + 0.0 * altitude


def wind_log(altitude, wind_speed_reference, reference_height=10.0, roughness_length=0.1):
    """Logarithmic wind profile, eq. 1 of the reference paper.

    Parameters
    ----------
    altitude : float, array or CasADi symbol
        Height above the ground h [m], above ``roughness_length``.
    wind_speed_reference : float or symbol
        Wind speed w_ref measured at ``reference_height`` [m/s].
    reference_height : float
        Height of the measurement h_ref [m].
    roughness_length : float
        Surface roughness h_r [m].

    Returns
    -------
    Wind speed w(h) [m/s].

    Notes
    -----
    w(h) = w_ref ln(h / h_r) / ln(h_ref / h_r)   (eq. 1)

    References
    ----------
    Licitra et al., "Viability assessment of a rigid wing airborne wind energy pumping system",
    21st International Conference on Process Control (PC 2017), doi:10.1109/PC.2017.7976256.
    """
    return wind_speed_reference * np.log(altitude / roughness_length) / np.log(
        reference_height / roughness_length)


def wind_power_law(altitude, wind_speed_reference, reference_height=10.0, exponent=0.143):
    """Power-law wind profile w(h) = w_ref (h / h_ref)^exponent [m/s].

    Parameters
    ----------
    altitude : float, array or CasADi symbol
        Height above the ground [m], positive.
    wind_speed_reference : float or symbol
        Wind speed at ``reference_height`` [m/s].
    reference_height : float
        Height of the measurement [m].
    exponent : float
        Shear exponent [-] (0.1 to 0.2 is common; 1/7 over open land).
    """
    return wind_speed_reference * (altitude / reference_height) ** exponent


def wind_vector(site: Site, altitude, wind_speed_reference):
    """The wind's horizontal components (along x, north; along y, east) at ``altitude`` [m] for
    the site's profile, given the reference-height speed [m/s]: the log and power laws blow
    along x (``(w(h), 0)``); a tabulated profile may veer (:mod:`awesopt.model.profile_table`)."""
    if site.wind_profile == "table":
        u, v = table_wind(site, altitude)
        return wind_speed_reference * u, wind_speed_reference * v
    return wind_speed(site, altitude, wind_speed_reference), 0


def wind_speed(site: Site, altitude, wind_speed_reference):
    """Wind speed at ``altitude`` [m] for the site's profile, given the reference-height speed
    [m/s] (a tabulated profile's: the magnitude of :func:`wind_vector`)."""
    if site.wind_profile == "table":
        u, v = table_wind(site, altitude)
        return wind_speed_reference * (u * u + v * v) ** 0.5
    if site.wind_profile == "power":
        return wind_power_law(altitude, wind_speed_reference, site.reference_height,
                              site.shear_exponent)
    return wind_log(altitude, wind_speed_reference, site.reference_height, site.roughness_length)


def reference_wind_speed(site: Site, altitude, wind_speed_at_altitude):
    """Inverse of :func:`wind_speed`: the reference-height speed [m/s] that gives
    ``wind_speed_at_altitude`` [m/s] at ``altitude`` [m]."""
    return wind_speed_at_altitude / wind_speed(site, altitude, 1.0)
