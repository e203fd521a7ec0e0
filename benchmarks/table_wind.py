"""What a tabulated wind profile costs a solve: the ``ap2`` log law, and the same law tabulated at
the preset's own reference height (``wind_profile = "table"``: the B-spline of
:mod:`awesopt.model.profile_table`), each solved warm at a wind speed from the shipped optimum
at 10 m/s, verification included.

Run: python benchmarks/table_wind.py [--wind 10.2] [--repeats 2]
Baseline: the log law, in the same run. It prints, for each wind, the status, iterations, the
solve's seconds and the seconds per iteration, and the table's ratio to the log law's.
"""

import argparse
import math
import time

import numpy as np

from awesopt import load_preset
from awesopt.config import replace
from awesopt.cycle.seeds import moved_seeds
from awesopt.cycle.solver import CycleSolver
from awesopt.runtime import limit_blas_threads

#: The altitudes of the table [m].
ALTITUDES = np.array([10, 20, 40, 60, 80, 100, 120, 150, 200, 250, 300, 400, 500, 600, 800,
                      1000.0])


def tabulated(configuration):
    """``configuration`` with its log law tabulated at its own reference height."""
    site = configuration.system.site
    u = (np.log(ALTITUDES / site.roughness_length)
         / math.log(site.reference_height / site.roughness_length))
    return replace(configuration, site={"wind_profile": "table",
                                        "profile_altitudes": ALTITUDES.tolist(),
                                        "profile_u": u.tolist(),
                                        "profile_v": [0.0] * ALTITUDES.size})


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--wind", type=float, default=10.2)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    base = load_preset("ap2")
    seed = moved_seeds(base, [10.0])[10.0]
    rows = {}
    for name, configuration in (("log law", base), ("table", tabulated(base))):
        solver = CycleSolver(configuration)
        solver.warm(10.0, seed, fallback=False)             # every instance built first
        best = None
        for _ in range(args.repeats):
            start = time.perf_counter()
            cycle = solver.warm(args.wind, seed, fallback=False)
            seconds = time.perf_counter() - start
            best = seconds if best is None else min(best, seconds)
        rows[name] = (cycle, best)
        print(f"{name:8s} {cycle.status:>9s} {cycle.iterations:4d} it  {best:6.2f} s  "
              f"{best / max(cycle.iterations, 1):.3f} s/it  {cycle.average_power:9.1f} W",
              flush=True)
    (log, t_log), (table, t_table) = rows["log law"], rows["table"]
    print(f"table / log law: {t_table / t_log:.2f} in seconds, "
          f"{(t_table / table.iterations) / (t_log / log.iterations):.2f} per iteration; "
          f"power {table.average_power / log.average_power - 1:+.1e}")


if __name__ == "__main__":
    limit_blas_threads()
    main()
