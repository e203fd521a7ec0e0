"""Benchmark of the levers that could make one cycle solve cheaper, each measured on its own
against the same baseline (issue: a power curve in under 3 minutes).

For each lever: the cold homotopy at 10 m/s (iterations and seconds of each step, power), a
re-solve at 10 m/s from its own optimum, and a warm step 10 -> 10.5 m/s (iterations, seconds,
power). Iterations are deterministic; seconds depend on the machine's load (compare within one
run).

Run: python benchmarks/levers.py [--intervals 40] [--levers baseline multipliers ...]
"""

import argparse
import time

from awesopt import load_preset
from awesopt.config import replace
from awesopt.cycle import CycleSolver

#: name -> (numerics changes, IPOPT options, primal-dual warm start)
LEVERS = {
    "baseline": ({}, {}, False),
    "multipliers": ({}, {}, True),
    "phase reel_start": ({"phase_condition": "reel_start"}, {}, False),
    "phase integral": ({"phase_condition": "integral"}, {}, False),
    "phase integral + multipliers": ({"phase_condition": "integral"}, {}, True),
    "no NLP scaling": ({}, {"nlp_scaling_method": "none"}, False),
    "perturb_always_cd": ({}, {"perturb_always_cd": "yes"}, False),
    "mumps_pivtol 1e-4": ({}, {"mumps_pivtol": 1e-4}, False),
    "adaptive mu": ({}, {"mu_strategy": "adaptive", "mu_init": 0.1}, False),
}


def steps(result):
    return " + ".join(f"{s.name} {s.iterations}" for s in result.steps)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--intervals", type=int, default=40)
    parser.add_argument("--degree", type=int, default=4)
    parser.add_argument("--levers", nargs="+", default=list(LEVERS), choices=list(LEVERS))
    args = parser.parse_args()
    print(f"AP2, {args.intervals} x {args.degree}; cold at 10 m/s, re-solve at 10 from its optimum, "
          "warm 10 -> 10.5 m/s")
    print(f"{'lever':<30} {'build s':>7} {'cold it':>8} {'cold s':>7} {'P10 kW':>7} {'re it':>6} "
          f"{'warm it':>8} {'warm s':>7} {'P10.5 kW':>8}  ratio cold s, warm s  (cold steps)")
    base = None
    for name in args.levers:
        numerics, ipopt, duals = LEVERS[name]
        config = replace(load_preset("ap2"), numerics={"intervals": args.intervals,
                                                       "degree": args.degree, **numerics})
        t = time.perf_counter()
        solver = CycleSolver(config, ipopt_options=ipopt)
        build = time.perf_counter() - t
        cold = solver.solve(10.0)
        if cold.status == "failed":
            print(f"{name:<30} {build:7.1f} cold solve failed: {cold.message}")
            continue
        again = solver.solve(10.0, warm_start=cold, fallback=False, multipliers=duals)
        warm = solver.solve(10.5, warm_start=cold, fallback=False, multipliers=duals)
        if base is None:
            base = (cold.solve_time, warm.solve_time)
        print(f"{name:<30} {build:7.1f} {cold.iterations:8d} {cold.solve_time:7.1f} "
              f"{cold.average_power / 1e3:7.3f} {again.iterations:6d} {warm.iterations:8d} "
              f"{warm.solve_time:7.1f} {warm.average_power / 1e3:8.3f}  "
              f"{base[0] / cold.solve_time:5.2f}x {base[1] / warm.solve_time:5.2f}x  ({steps(cold)}; "
              f"{cold.status}, warm {warm.status})", flush=True)


if __name__ == "__main__":
    main()
