"""Benchmark: the power step of the periodic OCP solved by Fatrop (CasADi's structure-exploiting
interior-point plugin) against IPOPT with MUMPS, on the same problem and the same start.

Fatrop needs a stage-wise NLP: variables ordered x_0, u_0, x_1, u_1, ..., x_N; the constraints of
stage k are the gap rows x_{k+1} - f_k(x_k, u_k) = 0 first, then the stage's own constraints,
which may depend on (x_k, u_k) only. The periodic problem is not stage-wise as transcribed in
:mod:`awesopt.ocp.transcription` (periodicity ties x_N to x_0; the free period T enters every interval), so it
is lifted here:

- stage k's state is [x(t_k) (24), copy of x(0) (24), T (1)] (stage 0: [x(0), T]); the copies and
  T are carried by the gap rows (x0_{k+1} = x0_k, T_{k+1} = T_k);
- stage k's controls are that interval's collocation states (24 d), lambdas (d) and controls (4);
  the gap row of x(t_{k+1}) is the last Radau point (it lies at the interval end);
- stage k's constraints: the algebraic equation and the path bounds at each collocation point,
  the collocation defects, and at stage 0 the consistency conditions of eq. 23k;
- stage N's constraints: periodicity (eq. 24) against the carried copy of x(0).

The power step only (relaxation 0, power weight 1): the warm steps of the sweep. Same scaling,
objective and bounds as :class:`awesopt.ocp.transcription.PeriodicOCP`; the start is IPOPT's cold optimum at
10 m/s (mapped onto the stage layout; its constraint violation there is printed).

Measured on 2026-12-15 (2 cores, CasADi 3.8.2, 40 x 4): Fatrop converges, from the 10 m/s optimum
in 117 iterations (IPOPT 114) and to 10.5 m/s in 142 (IPOPT 130), but its search direction alone
costs 0.18 s per iteration against about 0.09 s for a whole IPOPT iteration: the stages carry 49
states and 104 controls, 120 stage constraints, and the lifted copy of x(0) doubles the states.
Not adopted.

Run: python benchmarks/fatrop.py [--intervals 40] [--degree 4]
"""

import argparse
import time

import casadi as ca
import numpy as np

from awesopt import load_preset
from awesopt.config import replace
from awesopt.cycle.solver import CycleSolver
from awesopt.model.dynamics import rotation_matrix
from awesopt.model.variables import OUTPUTS, STATES
from awesopt.ocp.transcription import PATH_OUTPUTS, PERIODIC_STATES
from awesopt.runtime import limit_blas_threads


class StageProblem:
    """The power step of ``solver.ocp`` in Fatrop's stage-wise layout (see the module notes)."""

    def __init__(self, solver: CycleSolver):
        ocp, model, num = solver.ocp, solver.model, solver.numerics
        self.ocp = ocp
        env = model.system.envelope
        N, d, nx, nu = num.intervals, num.degree, ocp.nx, ocp.nu
        x_scale, u_scale, z_scale = ocp.x_scale, ocp.u_scale, float(ocp.z_scale[0])
        wind = ca.SX.sym("wind_speed_reference")
        weights = ocp.collocation.weights.reshape(-1)
        out = {name: i for i, name in enumerate(OUTPUTS)}
        u_range = np.array([env.deflection_rate_max] * 3 + [env.reel_jerk_max])
        length = num.guess_tether_length
        lbx, ubx = ocp.variable_bounds(0.0)
        L = ocp.layout
        x_lo, x_hi = lbx[L.XC][:nx], ubx[L.XC][:nx]
        u_lo, u_hi = lbx[L.U][:nu], ubx[L.U][:nu]
        T_lo, T_hi = lbx[L.T], ubx[L.T]
        path_lo = np.array([env.airspeed_min, env.alpha_min, env.beta_min, env.tension_min, 0.0])
        path_hi = np.array([env.airspeed_max, env.alpha_max, env.beta_max, env.tension_max,
                            env.speed_max])
        path_scale = np.array([10.0, 0.1, 0.1, 1000.0, 10.0])
        periodic = STATES.indices(PERIODIC_STATES)
        w, lbw, ubw, g, lbg, ubg = [], [], [], [], [], []

        def variable(name, n, lo, hi):
            v = ca.SX.sym(name, n)
            w.append(v)
            lbw.append(np.broadcast_to(lo, (n,)))
            ubw.append(np.broadcast_to(hi, (n,)))
            return v

        def constraint(expr, lo, hi) -> int:
            expr = ca.vec(expr)
            g.append(expr)
            lbg.append(np.broadcast_to(lo, (expr.numel(),)).astype(float))
            ubg.append(np.broadcast_to(hi, (expr.numel(),)).astype(float))
            return expr.numel()

        objective = 0
        ng = []
        x_k = variable("x_0", nx, lbx[L.X0], ubx[L.X0])
        T_k = variable("T_0", 1, T_lo, T_hi)
        copy_k = x_k
        for k in range(N):
            XC = ca.diag(x_scale) @ variable(f"XC_{k}", nx * d, np.tile(x_lo, d),
                                             np.tile(x_hi, d)).reshape((nx, d))
            ZC = variable(f"ZC_{k}", d, -np.inf, np.inf) * z_scale
            U = ca.diag(u_scale) @ variable(f"U_{k}", nu, u_lo, u_hi)
            T = ocp.t_scale * T_k
            start = ca.diag(x_scale) @ x_k
            x_next = variable(f"x_{k + 1}", nx, x_lo, x_hi)
            copy_next = variable(f"x0_{k + 1}", nx, -np.inf, np.inf)
            T_next = variable(f"T_{k + 1}", 1, T_lo, T_hi)
            constraint(ca.vertcat(x_next - ca.diag(1 / x_scale) @ XC[:, d - 1],
                                  copy_next - copy_k, T_next - T_k), 0.0, 0.0)
            rows, rates = 0, []
            for j in range(d):
                c = k * d + j
                xdot, alg = model.dae_relaxed(XC[:, j], ZC[j], U, wind, ca.DM.zeros(6))
                rates.append(T * xdot)
                rows += constraint(alg / 1e3, 0.0, 0.0)
                y = model.output(XC[:, j], ZC[j], U, wind)
                for i, name in enumerate(PATH_OUTPUTS):
                    rows += constraint(y[out[name]] / path_scale[i], path_lo[i] / path_scale[i],
                                       path_hi[i] / path_scale[i])
                objective += weights[c] * (
                    -y[out["power_electrical"]] / ocp.power_scale
                    + num.control_weight * ca.sumsqr(U / u_range)
                    + num.sideslip_weight * y[out["beta"]] ** 2)
            defect = ocp.collocation.defects(start, XC, ca.horzcat(*rates))
            rows += constraint(ca.diag(1.0 / x_scale) @ defect * ocp.collocation.step, 0.0, 0.0)
            if k == 0:
                p0, v0 = start[0:3], start[3:6]
                l0 = start[STATES.index("tether_length")]
                dl0 = start[STATES.index("reel_speed")]
                rows += constraint((0.5 * (ca.dot(p0, p0) - l0**2)) / length**2, 0.0, 0.0)
                rows += constraint((ca.dot(v0, p0) - l0 * dl0) / (30.0 * length), 0.0, 0.0)
                R0 = rotation_matrix(start)
                xi = R0.T @ R0 - ca.DM.eye(3)
                rows += constraint(ca.vertcat(xi[0, 0], xi[1, 1], xi[2, 2], xi[1, 0], xi[2, 0],
                                              xi[2, 1]), 0.0, 0.0)
            ng.append(rows)
            x_k, copy_k, T_k = x_next, copy_next, T_next
        x_end, x_start = ca.diag(x_scale) @ x_k, ca.diag(x_scale) @ copy_k
        rows = constraint((x_start[periodic] - x_end[periodic]) / x_scale[periodic], 0.0, 0.0)
        rel = rotation_matrix(x_start).T @ rotation_matrix(x_end) - ca.DM.eye(3)
        rows += constraint(ca.vertcat(rel[0, 1], rel[0, 2], rel[1, 2]), 0.0, 0.0)
        ng.append(rows)
        self.structure = {"N": N, "nx": [nx + 1] + [2 * nx + 1] * N,
                          "nu": [nx * d + d + nu] * N + [0], "ng": ng}
        self.nlp = {"x": ca.vertcat(*w), "p": wind, "f": objective, "g": ca.vertcat(*g)}
        self.bounds = {"lbx": np.concatenate(lbw), "ubx": np.concatenate(ubw),
                       "lbg": np.concatenate(lbg), "ubg": np.concatenate(ubg)}
        self.constraints = ca.Function("g", [self.nlp["x"], wind], [self.nlp["g"]])

    def lift(self, w: np.ndarray) -> np.ndarray:
        """The stage-wise vector of an NLP vector of :class:`awesopt.ocp.transcription.PeriodicOCP`."""
        ocp, L = self.ocp, self.ocp.layout
        N, d = ocp.numerics.intervals, ocp.numerics.degree
        X0 = w[L.X0]
        XC = w[L.XC].reshape(ocp.nx, N * d, order="F")
        U = w[L.U].reshape(ocp.nu, N, order="F")
        parts = [X0, [w[L.T]]]
        for k in range(N):
            cols = slice(k * d, (k + 1) * d)
            parts += [XC[:, cols].reshape(-1, order="F"), w[L.ZC][cols], U[:, k],
                      XC[:, (k + 1) * d - 1], X0, [w[L.T]]]
        return np.concatenate([np.asarray(p, float).ravel() for p in parts])

    def violation(self, v: np.ndarray, wind: float) -> float:
        g = np.asarray(self.constraints(v, wind)).ravel()
        b = self.bounds
        return float(max(np.max(b["lbg"] - g), np.max(g - b["ubg"]), 0.0))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--intervals", type=int, default=40)
    parser.add_argument("--degree", type=int, default=4)
    args = parser.parse_args()
    config = replace(load_preset("ap2"), numerics={"intervals": args.intervals,
                                                   "degree": args.degree})
    solver = CycleSolver(config)
    stage = StageProblem(solver)
    t = time.perf_counter()
    fatrop = ca.nlpsol("periodic_ocp_fatrop", "fatrop", stage.nlp, {
        "structure_detection": "manual", **stage.structure, "print_time": False,
        "fatrop": {"print_level": 0, "tol": config.numerics.tolerance,
                   "max_iter": config.numerics.max_iterations, "mu_init": 1e-4}})
    print(f"stage-wise NLP: {stage.nlp['x'].numel()} variables, {stage.nlp['g'].numel()} "
          f"constraints; stage states {stage.structure['nx'][1]}, controls "
          f"{stage.structure['nu'][0]}; Fatrop built in {time.perf_counter() - t:.1f} s")
    cold = solver.cold(10.0)
    w = solver._pack(cold)
    print(f"IPOPT cold at 10 m/s: {cold.iterations} iterations, {cold.average_power / 1e3:.3f} kW; "
          f"its optimum violates the stage-wise constraints by "
          f"{stage.violation(stage.lift(w), 10.0):.1e}")
    print(f"{'solve':<24} {'IPOPT it':>8} {'s':>6} {'s/it':>6} {'Fatrop it':>9} {'s':>6} {'s/it':>6}"
          f"  ratio s/it")
    for label, wind in (("re-solve at 10 m/s", 10.0), ("warm 10 -> 10.5 m/s", 10.5)):
        t = time.perf_counter()
        ipopt = solver.warm(wind, cold, fallback=False)
        t_ipopt = time.perf_counter() - t
        t = time.perf_counter()
        fatrop(x0=np.clip(stage.lift(w), stage.bounds["lbx"], stage.bounds["ubx"]), p=wind,
               **stage.bounds)
        t_fatrop = time.perf_counter() - t
        stats = fatrop.stats()
        it = max(int(stats["iter_count"]), 1)
        print(f"{label:<24} {ipopt.iterations:8d} {t_ipopt:6.1f} {t_ipopt / ipopt.iterations:6.3f} "
              f"{it:9d} {t_fatrop:6.1f} {t_fatrop / it:6.3f}  "
              f"{(t_ipopt / ipopt.iterations) / (t_fatrop / it):5.2f}x  "
              f"(Fatrop: {stats['return_status']})", flush=True)


if __name__ == "__main__":
    limit_blas_threads()
    main()
