"""A tabulated wind profile: the wind over altitude as a site gives it (an awesIO profile shape,
``u`` along x and ``v`` along y at a list of altitudes), read as a smooth function for the
optimal control problem.

The reading, in three steps:

1. between the tabulated altitudes, the shape-preserving cubic of Fritsch and Carlson (SciPy's
   ``PchipInterpolator``), each component on its own: monotone where the table is, no
   overshoot at an extremum;
2. below the lowest altitude h_0, the log law through the lowest point with the site's
   roughness length h_r, each component scaled by ln(h / h_r) / ln(h_0 / h_r) (the direction
   held); above the highest altitude, the highest point held;
3. that reading sampled every :data:`FINE_STEP` metres (and at every tabulated altitude) from
   :data:`BOTTOM` to :data:`TOP`, and a cubic B-spline through the samples (CasADi's
   ``bspline`` interpolant): twice continuously differentiable, as IPOPT's exact Hessian needs,
   equal to the table at its altitudes, and within a fraction of a per cent of step 1 between
   them (tests/test_profile_table.py).

Both components are scaled so that the wind's magnitude is 1 at the site's reference height: a
sweep's reference wind speed keeps its meaning, the speed at that height.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.interpolate import PchipInterpolator

from awesopt.config import Site

#: Spacing of the samples the B-spline goes through [m].
FINE_STEP = 2.0
#: The samples' range [m]: below it, or above, the B-spline's end pieces continue (no flight
#: of the envelopes here reaches either).
BOTTOM, TOP = 1.0, 3000.0


def _reading(site: Site):
    """Steps 1 and 2 of the module notes: (h [m] -> (u, v)) on NumPy arrays, unscaled."""
    h, u, v = (np.asarray(x, dtype=float) for x in (site.profile_altitudes, site.profile_u,
                                                    site.profile_v))
    cubic = PchipInterpolator(h, np.vstack([u, v]), axis=1, extrapolate=False)
    low = np.log(h[0] / site.roughness_length)

    def read(z):
        z = np.asarray(z, dtype=float)
        inside = cubic(np.clip(z, h[0], h[-1]))
        below = np.log(np.maximum(z, site.roughness_length) / site.roughness_length) / low
        return np.where(z < h[0], np.outer([u[0], v[0]], np.ones(z.size)).reshape(2, *z.shape)
                        * below, inside)
    return read


@functools.lru_cache(maxsize=16)
def profile_functions(site: Site):
    """The site's tabulated profile as two CasADi functions of the altitude [m], the wind's x and
    y components per unit reference wind speed (the module notes). (CasADi is imported here, on
    a table's first use: reading a curve and its energy loads no solver.)"""
    import casadi as ca

    read = _reading(site)
    fine = np.union1d(np.arange(BOTTOM, TOP + FINE_STEP / 2, FINE_STEP),
                      np.asarray(site.profile_altitudes, dtype=float))
    u, v = read(fine)
    at_reference = float(np.hypot(*read(np.array([site.reference_height]))[:, 0]))
    grid = [fine.tolist()]
    return (ca.interpolant("profile_u", "bspline", grid, (u / at_reference).tolist()),
            ca.interpolant("profile_v", "bspline", grid, (v / at_reference).tolist()))


def table_wind(site: Site, altitude):
    """The tabulated wind's components (u, v) at ``altitude`` [m] per unit reference wind speed
    [-]: on CasADi symbols, CasADi expressions; on floats or arrays, arrays of their shape (a
    float's: 0-d)."""
    import casadi as ca

    u, v = profile_functions(site)
    if isinstance(altitude, (ca.SX, ca.MX, ca.ArrayInterface)):   # the latter: NumPy on CasADi
        return u(altitude), v(altitude)
    z = np.asarray(altitude, dtype=float)
    row = ca.DM(z.reshape(1, -1))
    return (np.asarray(u(row)).reshape(z.shape), np.asarray(v(row)).reshape(z.shape))
