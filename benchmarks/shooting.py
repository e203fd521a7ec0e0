"""Benchmark (issue 22, lever 5): the periodic OCP as multiple shooting with a per-interval
implicit Radau integrator, against today's transcription (:mod:`awesopt.ocp.transcription`, all
collocation points as NLP variables), from the same start, with IPOPT.

The shooting form (the one that suits a Riccati solver: stage states nx = 24, controls nu = 4):

- NLP variables: the states x_k at the mesh points k = 0..N, the controls u_k (constant on an
  interval, as today) and the period T, on the scales of :class:`PeriodicOCP`;
- interval k is one CasADi function Phi(x_k, u_k, T, w): its collocation states are solved from
  the collocation equations of eq. 5 (the ODE with lambda eliminated,
  ``TetheredAircraft.ode``) by Newton's method (CasADi's ``rootfinder``, which also gives the
  derivatives, to second order, by the implicit function theorem), started from x_k at every
  point; it returns the interval's end state, its path outputs (eqs. 23e, 23f, 23h) and its
  bounded states at each collocation point, and its share of the objective (23a);
- constraints: x_{k+1} = Phi_x(x_k, u_k, T, w), the path and state bounds at every collocation
  point as today, consistency at t = 0 (23k) and periodicity (24) as today.

What it measures, on the default grid (40 x 4) at 10 m/s:

1. the cost of one evaluation of each function an IPOPT iteration needs (objective, its gradient,
   constraints, their Jacobian, the Lagrangian's Hessian) in both forms, at the shipped 10 m/s
   optimum: the floor of an iteration's cost without the linear algebra;
2. the warm step 10 -> 10.5 m/s from that optimum in both forms: iterations, seconds, seconds an
   iteration, power; the shooting optimum's collocation states are recovered and its cycle
   verified by the project's verification like any other.

Measured on 2026-12-22 (2 cores, CasADi 3.8, 40 x 4, ``--repeat 5``, two runs): the shooting NLP has
1145 variables against 4425 and converges from the same start to the same optimum (10.314 kW,
verified, all checks passed) in 44 iterations against 48, but at 1.22 and 1.51 s an iteration
against 0.10 and 0.13 s. One evaluation of its objective, gradient, constraints, Jacobian and
Hessian takes 1215 to 1280 ms against 20 to 21 ms (each interval's Newton solve and its first- and
second-order sensitivities, in CasADi's MX virtual machine). Even without that overhead its floor is
not lower: each interval's Newton step factors the 96 x 96 collocation Jacobian (2/3 96^3 = 0.6
Mflop), 40 intervals and two Newton steps at least make 47 Mflop an evaluation, about what MUMPS
spends on the whole KKT matrix of today's transcription (70 to 107 Mflop a factorisation, issue 22).
A Riccati solver (Fatrop) would factor only 29-dimensional stages, but it would call the same
functions, whose evaluation alone costs 12 times today's whole iteration: no 3x to be had, and the
form is not adopted (docs/tuning.md).

Run: python benchmarks/shooting.py [--repeat 20] [--target 10.5] [--newton-iterations 30]
"""

import argparse
import time

import casadi as ca
import numpy as np

from awesopt import load_preset
from awesopt.cycle.seeds import shipped_seeds
from awesopt.cycle.solver import CycleSolver
from awesopt.model.dynamics import rotation_matrix
from awesopt.model.variables import CONTROLS, OUTPUTS, STATES
from awesopt.ocp.solver import WARM_STEP_OPTIONS, Solution, ipopt_options, nlp_derivatives
from awesopt.ocp.transcription import PATH_OUTPUTS, PERIODIC_STATES, Parameters
from awesopt.runtime import limit_blas_threads


class ShootingProblem:
    """The power step (relaxation 0, power weight 1) of ``solver.ocp`` as multiple shooting
    (module notes)."""

    def __init__(self, solver: CycleSolver, newton_iterations: int = 30):
        ocp, model, num = solver.ocp, solver.model, solver.numerics
        self.ocp, self.model = ocp, model
        N, d, nx, nu = num.intervals, num.degree, ocp.nx, ocp.nu
        self.N, self.d, self.nx, self.nu = N, d, nx, nu
        xs, us, Ts, wind = (ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("T"),
                            ca.SX.sym("w"))
        p = ca.vertcat(xs, us, Ts, wind)
        V = ca.SX.sym("V", nx * d)                          # scaled collocation states
        XC = ca.diag(ocp.x_scale) @ ca.reshape(V, nx, d)
        x0, U, T = ca.diag(ocp.x_scale) @ xs, ca.diag(ocp.u_scale) @ us, ocp.t_scale * Ts
        rates = ca.horzcat(*[T * model.ode(XC[:, j], U, wind) for j in range(d)])
        defect = ca.diag(1.0 / ocp.x_scale) @ ocp.collocation.defects(x0, XC, rates)
        G = ca.Function("G", [V, p], [ca.vec(defect * ocp.collocation.step)])
        self.rootfinder = ca.rootfinder("collocation", "newton", G, {
            "abstol": 1e-12, "max_iter": newton_iterations, "error_on_fail": False})

        env = model.system.envelope
        lo, hi = STATES.bounds(env)
        self.bounded = [i for i in range(nx) if np.isfinite(lo[i]) or np.isfinite(hi[i])]
        out_lo, out_hi = OUTPUTS.bounds(env)
        path_index = OUTPUTS.indices(PATH_OUTPUTS)
        path_scale = OUTPUTS.scales()[path_index]
        u_range = CONTROLS.bounds(env)[1]
        power, beta = OUTPUTS.index("power_electrical"), OUTPUTS.index("beta")
        quadrature = ocp.collocation.step * ocp.collocation.quadrature[1:]
        path, states, objective = [], [], 0
        for j in range(d):
            z = model.algebraic_solution(XC[:, j], U, wind)
            y = model.output(XC[:, j], z, U, wind)
            path.append(ca.vertcat(*[y[i] for i in path_index]) / path_scale)
            states.append(XC[self.bounded, j] / ocp.x_scale[self.bounded])
            objective += quadrature[j] * (-y[power] / ocp.power_scale
                                          + num.control_weight * ca.sumsqr(U / u_range)
                                          + num.sideslip_weight * y[beta] ** 2)
        self.interval_outputs = ca.Function("outputs", [V, p], [
            XC[:, d - 1] / ocp.x_scale, ca.vertcat(*path, *states), objective])
        # bounds of one interval's path rows, in the order of ``interval_outputs``
        row_lo = np.concatenate([np.tile(np.array(out_lo)[path_index] / path_scale, d),
                                 np.tile(lo[self.bounded] / ocp.x_scale[self.bounded], d)])
        row_hi = np.concatenate([np.tile(np.array(out_hi)[path_index] / path_scale, d),
                                 np.tile(hi[self.bounded] / ocp.x_scale[self.bounded], d)])

        # one interval: Newton from x_k at every collocation point
        pm = ca.MX.sym("p", p.numel())
        Vm = self.rootfinder(ca.repmat(pm[:nx], d, 1), pm)
        end, rows, share = self.interval_outputs(Vm, pm)
        self.interval = ca.Function("interval", [pm], [end, rows, share, Vm])

        X = ca.MX.sym("X", nx, N + 1)
        Um = ca.MX.sym("U", nu, N)
        Tm, wm = ca.MX.sym("T"), ca.MX.sym("w")
        ends, rows, shares, self._V = self.interval.map(N)(ca.vertcat(
            X[:, :N], Um, ca.repmat(Tm, 1, N), ca.repmat(wm, 1, N)))
        x0 = ca.diag(ocp.x_scale) @ X[:, 0]
        xT = ca.diag(ocp.x_scale) @ X[:, N]
        length = ocp.x_scale[STATES.index("tether_length")]
        speed = ocp.x_scale[STATES.index("v_x")]
        p0, v0 = x0[STATES.block("position")], x0[STATES.block("velocity")]
        l0, dl0 = x0[STATES.index("tether_length")], x0[STATES.index("reel_speed")]
        R0 = rotation_matrix(x0)
        xi0 = R0.T @ R0 - ca.DM.eye(3)
        periodic = STATES.indices(PERIODIC_STATES)
        rel = rotation_matrix(x0).T @ rotation_matrix(xT) - ca.DM.eye(3)
        g = [ca.vec(X[:, 1:] - ends), ca.vec(rows),
             (0.5 * (ca.dot(p0, p0) - l0**2)) / length**2,
             (ca.dot(v0, p0) - l0 * dl0) / (speed * length),
             ca.vertcat(xi0[0, 0], xi0[1, 1], xi0[2, 2], xi0[1, 0], xi0[2, 0], xi0[2, 1]),
             (x0[periodic] - xT[periodic]) / ocp.x_scale[periodic],
             ca.vertcat(rel[0, 1], rel[0, 2], rel[1, 2])]
        n_end = 8 + len(periodic) + 3
        self.lbg = np.concatenate([np.zeros(nx * N), np.tile(row_lo, N), np.zeros(n_end)])
        self.ubg = np.concatenate([np.zeros(nx * N), np.tile(row_hi, N), np.zeros(n_end)])
        w = ca.veccat(X, Um, Tm)
        self.nlp = {"x": w, "p": wm, "f": ca.sum2(shares), "g": ca.vertcat(*g)}
        self.collocation_states = ca.Function("V", [w, wm], [self._V])

        lbx, ubx = ocp.variable_bounds(0.0)
        L = ocp.layout
        x_lo, x_hi = lbx[L.XC][:nx], ubx[L.XC][:nx]
        self.lbx = np.concatenate([lbx[L.X0], np.tile(x_lo, N), lbx[L.U], [lbx[L.T]]])
        self.ubx = np.concatenate([ubx[L.X0], np.tile(x_hi, N), ubx[L.U], [ubx[L.T]]])

    def lift(self, w: np.ndarray) -> np.ndarray:
        """The shooting vector of a vector of :class:`PeriodicOCP`: its mesh states, controls
        and period."""
        L, N, d, nx = self.ocp.layout, self.N, self.d, self.nx
        XC = w[L.XC].reshape(nx, N * d, order="F")
        X = np.column_stack([w[L.X0]] + [XC[:, (k + 1) * d - 1] for k in range(N)])
        return np.concatenate([X.reshape(-1, order="F"), w[L.U], [w[L.T]]])

    def lower(self, v: np.ndarray, wind: float) -> np.ndarray:
        """The vector of :class:`PeriodicOCP` of a shooting vector: the collocation states
        recovered by each interval's Newton solve, lambda from the states (index 1)."""
        ocp, L, N, d, nx, nu = self.ocp, self.ocp.layout, self.N, self.d, self.nx, self.nu
        V = np.asarray(self.collocation_states(v, wind)).reshape(nx, N * d, order="F")
        X = v[:nx * (N + 1)].reshape(nx, N + 1, order="F")
        U = v[nx * (N + 1):nx * (N + 1) + nu * N].reshape(nu, N, order="F")
        T = v[-1]
        w = np.zeros(L.size)
        w[L.X0], w[L.XC], w[L.U], w[L.T] = X[:, 0], V.reshape(-1, order="F"), U.reshape(
            -1, order="F"), T
        XC, Uphys = V * ocp.x_scale[:, None], U * ocp.u_scale[:, None]
        z = [float(self.model.algebraic_solution(XC[:, c], Uphys[:, c // d], wind))
             for c in range(N * d)]
        w[L.ZC] = np.array(z) / ocp.z_scale[0]
        return w

    def violation(self, v, wind) -> float:
        g = np.asarray(ca.Function("g", [self.nlp["x"], self.nlp["p"]], [self.nlp["g"]])(
            v, wind)).ravel()
        return float(max(np.max(self.lbg - g), np.max(g - self.ubg), 0.0))


def evaluation_seconds(nlp: dict, x: np.ndarray, wind, repeat: int) -> dict[str, float]:
    """Seconds of one evaluation of each function an IPOPT iteration needs, at ``x``."""
    made = nlp_derivatives(nlp)
    oracle = ca.Function("nlp", [nlp["x"], nlp["p"]], [nlp["f"], nlp["g"]])
    ng = nlp["g"].numel()
    lam = np.ones(ng) * 1e-2
    calls = {"f and g": lambda: oracle(x, wind), "grad f": lambda: made["grad_f"](x, wind),
             "jac g": lambda: made["jac_g"](x, wind),
             "hess lag": lambda: made["hess_lag"](x, wind, 1.0, lam)}
    seconds = {}
    for name, call in calls.items():
        call()
        t = time.perf_counter()
        for _ in range(repeat):
            call()
        seconds[name] = (time.perf_counter() - t) / repeat
    return seconds


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=20)
    parser.add_argument("--target", type=float, default=10.5)
    parser.add_argument("--newton-iterations", type=int, default=30)
    args = parser.parse_args()
    config = load_preset("ap2")
    solver = CycleSolver(config)
    ocp = solver.ocp
    start = shipped_seeds(config).starts(10.0, solver.numerics)[0]
    w = np.clip(solver._pack(start), *ocp.variable_bounds(0.0))
    t = time.perf_counter()
    shooting = ShootingProblem(solver, args.newton_iterations)
    v = shooting.lift(w)
    print(f"today: {ocp.n_variables} variables, {ocp.n_constraints} constraints; shooting: "
          f"{shooting.nlp['x'].numel()} variables, {shooting.nlp['g'].numel()} constraints "
          f"(built in {time.perf_counter() - t:.1f} s)")
    print(f"the 10 m/s optimum violates the shooting constraints by "
          f"{shooting.violation(v, 10.0):.1e}")

    params = ocp.parameter_vector(Parameters(10.0, 0.0, 1.0))
    a = evaluation_seconds(ocp._nlp, w, params, args.repeat)
    b = evaluation_seconds(shooting.nlp, v, 10.0, args.repeat)
    print(f"{'one evaluation [ms]':<20} {'today':>8} {'shooting':>9} {'ratio':>6}")
    for name in a:
        print(f"{name:<20} {a[name] * 1e3:8.2f} {b[name] * 1e3:9.2f} {b[name] / a[name]:6.2f}")
    print(f"{'sum':<20} {sum(a.values()) * 1e3:8.2f} {sum(b.values()) * 1e3:9.2f} "
          f"{sum(b.values()) / sum(a.values()):6.2f}", flush=True)

    today = solver.warm(args.target, start, fallback=False)
    t_today = today.solve_time                  # without building the warm step's instance
    print(f"today    10 -> {args.target:g} m/s: {today.status}, {today.iterations} iterations, "
          f"{t_today:.1f} s, {t_today / max(today.iterations, 1):.3f} s an iteration, "
          f"{today.average_power / 1e3:.3f} kW", flush=True)

    # the warm step's settings, as the sweep's (no time limit: an iteration is slower here)
    nlpsol = ca.nlpsol("shooting", "ipopt", shooting.nlp, {
        **ipopt_options(solver.numerics), **WARM_STEP_OPTIONS, "ipopt.max_wall_time": 1e6})
    t = time.perf_counter()
    sol = nlpsol(x0=np.clip(v, shooting.lbx, shooting.ubx), p=args.target, lbx=shooting.lbx,
                 ubx=shooting.ubx, lbg=shooting.lbg, ubg=shooting.ubg)
    t_shoot = time.perf_counter() - t
    stats = nlpsol.stats()
    it = max(int(stats["iter_count"]), 1)
    print(f"shooting 10 -> {args.target:g} m/s: {stats['return_status']}, {it} iterations, "
          f"{t_shoot:.1f} s, {t_shoot / it:.3f} s an iteration", flush=True)
    if stats["success"]:
        lowered = shooting.lower(np.asarray(sol["x"]).ravel(), args.target)
        g = ca.Function("g", [ocp._nlp["x"], ocp._nlp["p"]], [ocp._nlp["g"]])
        p_target = ocp.parameter_vector(Parameters(args.target, 0.0, 1.0))
        result = solver._result(args.target, Solution(
            lowered, float(sol["f"]), np.asarray(g(lowered, p_target)).ravel(),
            np.zeros(lowered.size),
            np.zeros(ocp.n_constraints), True, stats["return_status"], it), [], t_shoot)
        print(f"shooting optimum: {result.status}, {result.average_power / 1e3:.3f} kW against "
              f"{today.average_power / 1e3:.3f} kW today; checks: "
              f"{'; '.join(result.checks.failures) or 'all passed'}")


if __name__ == "__main__":
    limit_blas_threads()
    main()
