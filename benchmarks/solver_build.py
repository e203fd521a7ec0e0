"""Benchmark of building the IPOPT instances of one NLP: each instance making its own
derivatives (CasADi's default) against the derivatives made once and shared
(:func:`awesopt.ocp.solver.nlp_derivatives`), for
the three instances a sweep's worker uses (cold solves, warm steps, primal-dual warm starts),
alternately, in one process; and one warm step solved on both, which must agree to the bit.

Run: python benchmarks/solver_build.py [--preset ap2] [--rounds 2]
Baseline: CasADi's own derivatives, an instance at a time (awesopt 0.7.0).
"""

import argparse
import time

import casadi as ca
import numpy as np

from awesopt import load_preset
from awesopt.cycle.seeds import shipped_seeds
from awesopt.cycle.solver import CycleSolver
from awesopt.ocp.solver import WARM_START_OPTIONS, WARM_STEP_OPTIONS, nlp_derivatives
from awesopt.ocp.transcription import Parameters
from awesopt.runtime import limit_blas_threads

INSTANCES = {"cold": {}, "step": WARM_STEP_OPTIONS, "warm": WARM_START_OPTIONS}


def build(nlp, options, shared: bool):
    """Seconds to the first instance and to all three, and the step instance."""
    start = time.perf_counter()
    derivatives = nlp_derivatives(nlp) if shared else {}
    built, first = {}, None
    for name, extra in INSTANCES.items():
        built[name] = ca.nlpsol(f"bench_{name}", "ipopt", nlp, {**options, **extra, **derivatives})
        first = first or time.perf_counter() - start
    return first, time.perf_counter() - start, built["step"]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--preset", default="ap2")
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    config = load_preset(args.preset)
    solver = CycleSolver(config)
    ocp = solver.ocp
    options = {k: v for k, v in ocp.ipopt.options.items() if k != "iteration_callback"}
    seed = shipped_seeds(config).neighbours(9.0)[0]
    lbx, ubx = ocp.variable_bounds(0.0)
    step = dict(x0=np.clip(solver._pack(seed), lbx, ubx),
                p=ocp.parameter_vector(Parameters(9.5, 0.0, 1.0)), lbx=lbx, ubx=ubx,
                lbg=ocp.lbg, ubg=ocp.ubg)
    print(f"{args.preset}, {ocp.n_variables} variables: seconds to build, the first instance "
          f"and all three (cold, step, warm)")
    times = {False: [], True: []}
    solutions = {}
    for _ in range(args.rounds):
        for shared in (False, True):
            first, total, instance = build(ocp._nlp, options, shared)
            times[shared].append((first, total))
            print(f"  {'shared' if shared else 'own   '}  first {first:5.2f} s  all three "
                  f"{total:5.2f} s", flush=True)
            if shared not in solutions:
                sol = instance(**step)
                solutions[shared] = (np.asarray(sol["x"]).ravel(), instance.stats()["iter_count"])
    mean = {k: np.mean(v, axis=0) for k, v in times.items()}
    print(f"mean: own {mean[False][0]:.2f} / {mean[False][1]:.2f} s, shared {mean[True][0]:.2f} /"
          f" {mean[True][1]:.2f} s; ratio to the baseline: first "
          f"{mean[False][0] / mean[True][0]:.2f}x, all three {mean[False][1] / mean[True][1]:.2f}x")
    same = np.array_equal(solutions[False][0], solutions[True][0])
    print(f"warm step 9 -> 9.5 m/s: {solutions[False][1]} and {solutions[True][1]} iterations, "
          f"the same optimum to the bit: {same}")


if __name__ == "__main__":
    limit_blas_threads()
    main()
