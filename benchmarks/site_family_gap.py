"""The family a site's first profile misses: the log law of the AP2's site tabulated as an awesIO
profile at a 100 m reference height (the wind field of the ``ap2`` preset, exactly), solved at
a reference wind speed there by awesopt's cold family search (what a site's first profile gets:
no shipped seed fits its system) and by one warm solve from the ``ap2`` optimum at the same wind.

Run: python benchmarks/site_family_gap.py [--wind 15] [--intervals 30]
Baseline: the cold family search (``solve_cycle`` on the tabulated profile). It prints each
route's status, power, seconds, and the ratio of the warm solve's power to the cold search's.
"""

import argparse
import math
import time

import numpy as np

from awesopt import load_preset, solve_cycle
from awesopt.config import replace
from awesopt.cycle.solver import CycleSolver
from awesopt.runtime import limit_blas_threads

#: The tabulated profile's reference height [m] and altitudes [m].
HEIGHT = 100.0
ALTITUDES = np.arange(10.0, 601.0, 10.0)


def tabulated(configuration):
    """``configuration`` with its log law tabulated at :data:`HEIGHT` (the same wind field)."""
    site = configuration.system.site
    u = np.log(ALTITUDES / site.roughness_length) / math.log(HEIGHT / site.roughness_length)
    return replace(configuration, site={"wind_profile": "table", "reference_height": HEIGHT,
                                        "profile_altitudes": ALTITUDES.tolist(),
                                        "profile_u": u.tolist(),
                                        "profile_v": [0.0] * ALTITUDES.size})


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--wind", type=float, default=15.0, help="at 100 m [m/s]")
    parser.add_argument("--intervals", type=int, default=30)
    args = parser.parse_args()
    limit_blas_threads()
    ap2 = replace(load_preset("ap2"), numerics={"intervals": args.intervals})
    site = ap2.system.site
    at_10 = args.wind * (math.log(site.reference_height / site.roughness_length)
                         / math.log(HEIGHT / site.roughness_length))
    table = tabulated(ap2)
    t = time.perf_counter()
    cold = solve_cycle(table, args.wind)
    cold_s = time.perf_counter() - t
    t = time.perf_counter()
    known = solve_cycle(ap2, at_10)
    warm = CycleSolver(table.system, table.numerics).warm(args.wind, known)
    warm_s = time.perf_counter() - t
    print(f"{args.wind:g} m/s at {HEIGHT:g} m = {at_10:.3f} m/s at {site.reference_height:g} m")
    print(f"cold family search on the table:   {cold.status:10s} {cold.average_power:9.2f} W "
          f"({cold_s:.0f} s)")
    print(f"ap2 optimum, warm on the table:    {warm.status:10s} {warm.average_power:9.2f} W "
          f"({warm_s:.0f} s); ap2 itself {known.average_power:.2f} W")
    print(f"ratio warm / cold: {warm.average_power / cold.average_power:.4f}")


if __name__ == "__main__":
    main()
