"""Benchmark of the levers that could make one cycle solve cheaper, each measured on its own
against the same baseline (issue: a power curve in under 3 minutes).

For each lever: the cold homotopy at 10 m/s (iterations and seconds of each step, power), a
re-solve at 10 m/s from its own optimum, and a warm step 10 -> 10.5 m/s (iterations, seconds,
power). Iterations are deterministic; seconds depend on the machine's load (compare within one
run).

``--warm`` measures the warm-start variants instead, on the baseline problem, over several steps
of the curve (10 -> 10.5, 10 -> 9.5, 18 -> 18.5, 4 -> 4.5, 4 -> 3.5 m/s): the primal point alone
(what the sweep does), with the multipliers, with the algebraic variable recomputed for the new
wind, the secant predictor through the optima at w - 0.5 and w, and the tangent predictor: the
derivative of the NLP's primal-dual solution with respect to the wind speed (CasADi's parametric
sensitivity of the IPOPT solution, its KKT system solved by MUMPS), without and with the
predicted multipliers. Measured on 2026-12-15 (40 x 4): 10 -> 10.5 m/s primal 130 iterations,
tangent 112, tangent with multipliers 185; 10 -> 11: 101, 113, 265; 10 -> 9.5: 57, 60, 98. The
iterations are those of the interior point re-centering, not of the distance to the new optimum.

``--reverse`` measures what the consistency pass assumes when it skips a warm start back along a
regular continuation step: that it returns to the same optimum.

Run: python benchmarks/levers.py [--intervals 40] [--levers baseline ...] [--warm] [--reverse]
"""

import argparse
import time

import casadi as ca
import numpy as np

from awesopt import load_preset
from awesopt.config import replace
from awesopt.cycle.solver import CycleSolver
from awesopt.ocp.solver import WARM_START_OPTIONS
from awesopt.ocp.transcription import Parameters
from awesopt.runtime import limit_blas_threads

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
    "mumps ordering AMD": ({}, {"mumps_pivot_order": 0}, False),
    "mumps ordering AMF": ({}, {"mumps_pivot_order": 2}, False),
    "mumps ordering PORD": ({}, {"mumps_pivot_order": 4}, False),
    "mumps ordering METIS": ({}, {"mumps_pivot_order": 5}, False),
    "spral": ({}, {"linear_solver": "spral"}, False),
    "adaptive mu": ({}, {"mu_strategy": "adaptive", "mu_init": 0.1}, False),
    "monotone mu_init 1e-3": ({}, {"mu_init": 1e-3}, False),
    "tol 1e-6": ({"tolerance": 1e-6}, {}, False),
}

#: Warm steps of --warm: (from, to) [m/s].
WARM_STEPS = ((10.0, 10.5), (10.0, 9.5), (18.0, 18.5), (4.0, 4.5), (4.0, 3.5))


def steps(result):
    return " + ".join(f"{s.name} {s.iterations}" for s in result.steps)


def levers(args):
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
        cold = solver.cold(10.0)
        if cold.status == "failed":
            print(f"{name:<30} {build:7.1f} cold solve failed: {cold.message}")
            continue
        again = solver.warm(10.0, cold, fallback=False, multipliers=duals)
        warm = solver.warm(10.5, cold, fallback=False, multipliers=duals)
        if base is None:
            base = (cold.solve_time, warm.solve_time)
        print(f"{name:<30} {build:7.1f} {cold.iterations:8d} {cold.solve_time:7.1f} "
              f"{cold.average_power / 1e3:7.3f} {again.iterations:6d} {warm.iterations:8d} "
              f"{warm.solve_time:7.1f} {warm.average_power / 1e3:8.3f}  "
              f"{base[0] / cold.solve_time:5.2f}x {base[1] / warm.solve_time:5.2f}x  ({steps(cold)}; "
              f"{cold.status}, warm {warm.status})", flush=True)


def warm_variants(args):
    config = replace(load_preset("ap2"), numerics={"intervals": args.intervals,
                                                   "degree": args.degree})
    solver = CycleSolver(config)
    ocp, model = solver.ocp, solver.model
    N, d = args.intervals, args.degree
    optima = {}
    for start in sorted({a for a, _ in WARM_STEPS}):
        cold = solver.cold(start)
        before = solver.warm(start - 0.5 if start > 5 else start + 0.5, cold,
                              fallback=False)
        optima[start] = (cold, before)

    def consistent_lambda(w, wind):
        b = ocp.unpack(w)
        us = np.repeat(b.U, d, axis=1)
        z = np.array([float(model.algebraic_solution(b.XC[:, i], us[:, i], wind))
                      for i in range(N * d)])
        return ocp.pack(b.X0, b.XC, z, b.U, b.F, b.T)

    def run(w0, wind, multipliers=None):
        t = time.perf_counter()
        sol = ocp.solve(w0, Parameters(wind, 0.0, 1.0), multipliers)
        return sol, time.perf_counter() - t

    lbx, ubx = ocp.variable_bounds(0.0)
    options = {k: v for k, v in ocp.ipopt.options.items() if k != "iteration_callback"}
    sensitivity = ca.nlpsol("sensitivity", "ipopt", ocp.ipopt.nlp, {
        **options, **WARM_START_OPTIONS, "sens_linsol": "mumps", "error_on_fail": False})

    def tangent(result, wind):
        """Primal point and multipliers at ``wind`` and their derivatives in wind speed [per
        m/s], from the optimum ``result`` (re-solved from its primal-dual point: 0 iterations)."""
        p0 = ocp.parameter_vector(Parameters(wind, 0.0, 1.0))
        P = ca.MX.sym("p", p0.size)
        sol = sensitivity(x0=solver._pack(result), p=P, lbx=lbx, ubx=ubx, lbg=ocp.lbg,
                          ubg=ocp.ubg, lam_x0=result.multipliers[0], lam_g0=result.multipliers[1])
        seed = ca.DM.zeros(p0.size)
        seed[0] = 1.0
        keys = ("x", "lam_x", "lam_g")
        f = ca.Function("tangent", [P], [sol[k] for k in keys]
                        + [ca.jtimes(sol[k], P, seed) for k in keys])
        return [np.asarray(v).ravel() for v in f(p0)]

    print(f"AP2, {N} x {d}: warm steps, iterations (seconds) and power [kW]; the secant runs "
          "through the optimum at the start and its warm-started neighbour on the far side")
    for a, b in WARM_STEPS:
        cold, other = optima[a]
        x = solver._pack(cold)
        rows = {"primal": run(x, b), "primal + multipliers": run(x, b, cold.multipliers),
                "consistent lambda": run(consistent_lambda(x, b), b)}
        if other.verified:
            rows["secant"] = run(2 * x - solver._pack(other), b)
        x0, lx, lg, dx, dlx, dlg = tangent(cold, a)
        h = b - a
        rows["tangent"] = run(x0 + h * dx, b)
        rows["tangent + multipliers"] = run(x0 + h * dx, b, (lx + h * dlx, lg + h * dlg))
        text = " | ".join(f"{k} {s.iterations} ({sec:.1f} s) {-s.f * 10:.3f}"
                          f"{'' if s.success else ' ' + s.status}" for k, (s, sec) in rows.items())
        print(f"{a:g} -> {b:g} m/s: {text}", flush=True)


def reverse_steps(args):
    """The consistency pass skips the warm start back along a regular continuation step (the
    neighbour was warm-started from this very point and stayed in its family). Measured here:
    a chain up and down from a cold start, each step then taken backwards."""
    from awesopt.cycle.families import features

    config = replace(load_preset("ap2"), numerics={"intervals": args.intervals,
                                                   "degree": args.degree})
    solver = CycleSolver(config)
    for start, step in ((10.0, 0.5), (10.0, -0.5), (4.0, 0.5), (16.0, 0.5)):
        chain = [solver.cold(start)]
        for _ in range(3):
            chain.append(solver.warm(chain[-1].wind_speed_reference + step, chain[-1],
                                      fallback=False))
        for a, b in zip(chain, chain[1:]):
            if not (a.verified and b.verified):
                print(f"{a.wind_speed_reference:g} -> {b.wind_speed_reference:g}: not verified")
                continue
            back = solver.warm(a.wind_speed_reference, b, fallback=False)
            same = features(b).same_family(features(a))
            print(f"{a.wind_speed_reference:g} -> {b.wind_speed_reference:g} m/s (same family: "
                  f"{same}); back: {back.status}, {back.iterations} it, power "
                  f"{back.average_power / 1e3:.4f} against {a.average_power / 1e3:.4f} kW "
                  f"({100 * (back.average_power / a.average_power - 1):+.3f} %)", flush=True)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--intervals", type=int, default=40)
    parser.add_argument("--degree", type=int, default=4)
    parser.add_argument("--levers", nargs="+", default=list(LEVERS), choices=list(LEVERS))
    parser.add_argument("--warm", action="store_true", help="the warm-start variants instead")
    parser.add_argument("--reverse", action="store_true",
                        help="continuation steps taken backwards instead")
    args = parser.parse_args()
    if args.reverse:
        reverse_steps(args)
    elif args.warm:
        warm_variants(args)
    else:
        levers(args)


if __name__ == "__main__":
    limit_blas_threads()
    main()
