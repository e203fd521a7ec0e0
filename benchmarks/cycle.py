"""Benchmark of one AP2 cycle at w_ref = 10 m/s: build time, solve time per homotopy step, IPOPT
iterations, NLP size and peak memory, for several grids; then a warm re-solve at 10.5 m/s.

Run: python benchmarks/cycle.py [--intervals 20 40 80] [--degree 4]
The anchor (AWEbox, same 2-core machines): about 130 s for one AP2 cycle of about 6000 NLP
variables (40 intervals, degree 4): about 90 s to build, 32 s in IPOPT.
"""

import argparse
import resource
import time

from awesopt import load_preset
from awesopt.config import replace
from awesopt.cycle.solver import CycleSolver
from awesopt.runtime import limit_blas_threads

ANCHOR_TOTAL_S = 130.0


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--intervals", type=int, nargs="+", default=[20, 30, 40, 80])
    parser.add_argument("--degree", type=int, default=4)
    parser.add_argument("--preset", default="ap2")
    args = parser.parse_args()
    print(f"{'N':>4} {'d':>2} {'vars':>6} {'build s':>8} {'cold s':>7} {'total s':>8} {'iters':>6} "
          f"{'warm s':>7} {'warm it':>7} {'P kW':>7} {'status':>10}  steps")
    for n in args.intervals:
        cfg = replace(load_preset(args.preset), numerics={"intervals": n, "degree": args.degree,
                                                          "max_step_seconds": 900.0})
        t = time.perf_counter()
        solver = CycleSolver(cfg)
        build = time.perf_counter() - t
        cold = solver.cold(10.0)
        warm = solver.warm(10.5, cold) if cold.verified else solver.cold(10.5)
        total = build + cold.solve_time
        steps = ", ".join(f"{s.name} {s.iterations} it {s.seconds:.1f} s" for s in cold.steps)
        print(f"{n:4d} {args.degree:2d} {solver.ocp.n_variables:6d} {build:8.2f} {cold.solve_time:7.2f} "
              f"{total:8.2f} {cold.iterations:6d} {warm.solve_time:7.2f} {warm.iterations:7d} "
              f"{cold.average_power / 1e3:7.2f} {cold.status:>10}  {steps}", flush=True)
        if cold.verified:
            print(f"      ratio to the anchor's 130 s: {ANCHOR_TOTAL_S / total:.1f}x faster")
        else:
            print(f"      no ratio: the cycle is {cold.status} ({cold.message})")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak memory (whole run): {peak:.0f} MB")


if __name__ == "__main__":
    limit_blas_threads()
    main()
