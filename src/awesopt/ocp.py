"""The periodic power-optimal control problem of eqs. 23 and 24, transcribed by Radau collocation
and built once as an NLP whose parameters are the wind speed and the homotopy parameters.

Decision variables (each scaled by a declared nominal value):
  X_0 (24)           state at t = 0 (each later interval starts at the previous one's last
                     collocation point, which Radau places at the interval end)
  XC_kj (24 x N d)   states at the collocation points
  ZC_kj (1 x N d)    lambda at the collocation points
  U_k (4 x N)        controls, constant on each interval
  F_k (6 x N)        fictitious force and moment of the homotopy
  T                  period
NLP parameters: wind speed w_ref, relaxation r (fictitious forces enter the dynamics times r),
power weight psi (objective psi * power + (1 - psi) * tracking), and the tracking reference.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import casadi as ca
import numpy as np

from awesopt.collocation import RadauCollocation
from awesopt.config import Numerics
from awesopt.dynamics import FICTITIOUS, TetheredAircraft, rotation_matrix

# IPOPT's MUMPS calls the OpenBLAS bundled with CasADi, whose threads on small dense fronts
# mostly contend: on a 2-core machine they added about 10 s of system time to a 12 s solve.
# One thread, unless the user chose otherwise; it must be set before the first solver loads it.
os.environ.setdefault("OMP_NUM_THREADS", "1")

#: Indices of the states that periodicity eq. 24 ties together (p_x and v_x are left free).
PERIODIC_STATES = ("p_y", "p_z", "v_y", "v_z", "omega_x", "omega_y", "omega_z",
                   "tether_length", "reel_speed", "reel_acceleration", "aileron", "elevator", "rudder")
#: States tracked during the first homotopy steps.
TRACKED_STATES = ("p_x", "p_y", "p_z", "v_x", "v_y", "v_z",
                  "R_11", "R_12", "R_13", "R_21", "R_22", "R_23", "R_31", "R_32", "R_33")
#: Outputs bounded along the path (eq. 23e, 23f, 23h).
PATH_OUTPUTS = ("airspeed", "alpha", "beta", "tension", "speed")


@dataclass(frozen=True)
class Layout:
    """Where each block of variables sits in the NLP vector (used only by this module)."""

    X0: slice
    XC: slice
    ZC: slice
    U: slice
    F: slice
    T: int
    size: int


class IterationLimit(ca.Callback):
    """IPOPT's iteration callback that stops a solve after :attr:`limit` iterations (None: no
    limit beyond the solver's ``max_iter``). IPOPT's own ``max_iter`` is fixed when the solver
    is built (about 8 s for the default grid); this limit can change from one solve to the next.
    A stopped solve returns the status ``User_Requested_Stop``."""

    def __init__(self, n_variables: int, n_constraints: int):
        ca.Callback.__init__(self)
        self._sizes = {"f": (1, 1), "x": (n_variables, 1), "lam_x": (n_variables, 1),
                       "g": (n_constraints, 1), "lam_g": (n_constraints, 1)}
        self.limit: int | None = None
        self.count = 0
        self.construct("iteration_limit", {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "stop"

    def get_sparsity_in(self, i):
        size = self._sizes.get(ca.nlpsol_out(i))
        return ca.Sparsity.dense(*size) if size else ca.Sparsity(0, 0)

    def eval(self, arg):
        self.count += 1                       # called at iteration 0 too
        return [1 if self.limit is not None and self.count > self.limit else 0]


class PeriodicOCP:
    """The NLP of eq. 23 for one system and one set of numerics, built once.

    Parameters
    ----------
    model : TetheredAircraft
        The DAE.
    numerics : Numerics
        Grid, weights and solver options.
    ipopt_options : dict, optional
        Further IPOPT options (names without the ``ipopt.`` prefix), e.g. for diagnostics.
    """

    def __init__(self, model: TetheredAircraft, numerics: Numerics,
                 ipopt_options: dict | None = None):
        self.model = model
        self.numerics = numerics
        self.collocation = RadauCollocation(numerics.degree, numerics.intervals)
        env = model.system.envelope
        N, d = numerics.intervals, numerics.degree
        nx, nu, nf = len(model.states), len(model.controls), len(FICTITIOUS)
        self.nx, self.nu, self.nf = nx, nu, nf

        # ---- scaling, declared with each variable block -------------------------------------
        length = numerics.guess_tether_length
        self.x_scale = np.array([length] * 3 + [30.0] * 3 + [1.0] * 9 + [1.0] * 3
                                + [length, 10.0, 2.0] + [0.3] * 3)
        self.z_scale = np.array([10.0])
        self.u_scale = np.array([1.0, 1.0, 1.0, 10.0])
        self.f_scale = np.array([200.0] * 3 + [100.0] * 3)
        self.t_scale = 30.0
        self.power_scale = numerics.power_scale

        # ---- variables ---------------------------------------------------------------------
        Xs = ca.SX.sym("X0", nx, 1)
        XCs = ca.SX.sym("XC", nx, N * d)
        ZCs = ca.SX.sym("ZC", 1, N * d)
        Us = ca.SX.sym("U", nu, N)
        Fs = ca.SX.sym("F", nf, N)
        Ts = ca.SX.sym("T")
        blocks = [Xs, XCs, ZCs, Us, Fs, Ts]
        sizes = np.cumsum([0] + [b.numel() for b in blocks])
        self.layout = Layout(*(slice(int(a), int(b)) for a, b in zip(sizes[:-2], sizes[1:-1])),
                             T=int(sizes[-2]), size=int(sizes[-1]))
        w = ca.veccat(*blocks)
        XC = ca.diag(self.x_scale) @ XCs
        x0 = ca.diag(self.x_scale) @ Xs
        starts = [x0] + [XC[:, k * d - 1] for k in range(1, N)]
        ZC = ZCs * float(self.z_scale[0])
        U = ca.diag(self.u_scale) @ Us
        F = ca.diag(self.f_scale) @ Fs
        T = self.t_scale * Ts

        # ---- parameters --------------------------------------------------------------------
        wind = ca.SX.sym("wind_speed_reference")
        relax = ca.SX.sym("relaxation")
        psi = ca.SX.sym("power_weight")
        ntr = len(TRACKED_STATES)
        ref = ca.SX.sym("reference", ntr, N * d)
        params = ca.veccat(wind, relax, psi, ref)
        tracked = [model.index("states", n) for n in TRACKED_STATES]

        # ---- dynamics: collocation and continuity ------------------------------------------
        out_index = {v.name: i for i, v in enumerate(model.outputs)}
        constraints: list[tuple[ca.SX, np.ndarray, np.ndarray]] = []

        def add(expr, lower, upper):
            expr = ca.vec(expr)
            n = expr.numel()
            constraints.append((expr, np.broadcast_to(lower, (n,)).astype(float),
                                np.broadcast_to(upper, (n,)).astype(float)))

        weights = self.collocation.weights.reshape(-1)       # (N d,) quadrature over [0, 1]
        power_terms, track_terms, reg_terms = 0, 0, 0
        u_range = np.array([env.deflection_rate_max] * 3 + [env.reel_jerk_max])
        path = []
        for k in range(N):
            cols = slice(k * d, (k + 1) * d)
            rates = []
            for j in range(d):
                c = k * d + j
                xdot, g = model.dae_relaxed(XC[:, c], ZC[c], U[:, k], wind, relax * F[:, k])
                rates.append(T * xdot)
                add(g / 1e3, 0.0, 0.0)                          # eq. 5b at each point
                y = model.output(XC[:, c], ZC[c], U[:, k], wind)
                path.append(ca.vertcat(*[y[out_index[n]] for n in PATH_OUTPUTS]))
                power_terms += weights[c] * (-y[out_index["power_electrical"]] / self.power_scale)
                reg_terms += weights[c] * (
                    numerics.control_weight * ca.sumsqr(U[:, k] / u_range)
                    + numerics.sideslip_weight * y[out_index["beta"]] ** 2)
                track_terms += weights[c] * ca.sumsqr(
                    (XC[tracked, c] - ref[:, c]) / self.x_scale[tracked])
            defect = self.collocation.defects(starts[k], XC[:, cols], ca.horzcat(*rates))
            add(ca.diag(1.0 / self.x_scale) @ defect * self.collocation.step, 0.0, 0.0)

        # ---- path constraints (eqs. 23e, 23f, 23h) ------------------------------------------
        path = ca.horzcat(*path)
        lower = np.array([env.airspeed_min, env.alpha_min, env.beta_min, env.tension_min, 0.0])
        upper = np.array([env.airspeed_max, env.alpha_max, env.beta_max, env.tension_max,
                          env.speed_max])
        path_scale = np.array([10.0, 0.1, 0.1, 1000.0, 10.0])
        for i in range(len(PATH_OUTPUTS)):
            add(path[i, :] / path_scale[i], lower[i] / path_scale[i], upper[i] / path_scale[i])

        # ---- consistency at t = 0 (eq. 23k) ------------------------------------------------
        p0, v0 = x0[0:3], x0[3:6]
        l0, dl0 = x0[model.index("states", "tether_length")], x0[model.index("states", "reel_speed")]
        add((0.5 * (ca.dot(p0, p0) - l0**2)) / length**2, 0.0, 0.0)
        add((ca.dot(v0, p0) - l0 * dl0) / (30.0 * length), 0.0, 0.0)
        R0 = rotation_matrix(x0)
        xi0 = R0.T @ R0 - ca.DM.eye(3)
        add(ca.vertcat(xi0[0, 0], xi0[1, 1], xi0[2, 2], xi0[1, 0], xi0[2, 0], xi0[2, 1]), 0.0, 0.0)

        # ---- periodicity (eq. 24) -----------------------------------------------------------
        xT = XC[:, N * d - 1]
        periodic = [model.index("states", n) for n in PERIODIC_STATES]
        add((x0[periodic] - xT[periodic]) / self.x_scale[periodic], 0.0, 0.0)
        RT = rotation_matrix(xT)
        rel = R0.T @ RT - ca.DM.eye(3)
        add(ca.vertcat(rel[0, 1], rel[0, 2], rel[1, 2]), 0.0, 0.0)

        # ---- phase condition (optional): a time shift of a periodic optimum is (up to the grid)
        # optimal too; the integral condition removes that direction against the reference
        if numerics.phase_condition == "integral":
            shift = ca.sum1((XC[0:3, :] - ref[0:3, :]) * ref[3:6, :])          # (1, N d)
            add(ca.mtimes(shift, ca.DM(weights)) / (30.0 * length), 0.0, 0.0)

        # ---- objective (eq. 23a) with the homotopy terms ------------------------------------
        fictitious = ca.sumsqr(Fs) / N
        objective = psi * power_terms + (1 - psi) * 10.0 * track_terms + reg_terms + fictitious

        g = ca.vertcat(*[e for e, _, _ in constraints])
        self.lbg = np.concatenate([lo for _, lo, _ in constraints])
        self.ubg = np.concatenate([hi for _, _, hi in constraints])
        self.n_variables = w.numel()
        self.n_constraints = g.numel()
        self.n_parameters = params.numel()
        self.tracked = tracked
        opts = {
            "ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.max_iter": numerics.max_iterations, "ipopt.tol": numerics.tolerance,
            "ipopt.max_wall_time": numerics.max_step_seconds,
            "ipopt.linear_solver": numerics.linear_solver,
            # a small initial barrier keeps a warm start near its active bounds: measured at
            # 18 -> 18.5 m/s, the adaptive strategy (mu_init 0.1) drove mu up to 1e3 and stalled;
            # monotone from 1e-4 converged, and the cold homotopy got faster too (6.7 against 8.2 s)
            "ipopt.mu_strategy": "monotone", "ipopt.mu_init": 1e-4,
        }
        opts.update({f"ipopt.{k}": v for k, v in (ipopt_options or {}).items()})
        self._limit = IterationLimit(self.n_variables, self.n_constraints)
        opts["iteration_callback"] = self._limit
        self._nlp = {"x": w, "p": params, "f": objective, "g": g}
        self._options = opts
        self.solver = ca.nlpsol("periodic_ocp", "ipopt", self._nlp, opts)
        self._warm_solver = None
        self._bounds()

    # ------------------------------------------------------------------------------------------
    def _bounds(self) -> None:
        """Simple bounds on the scaled variables (eqs. 23d, 23f, 23g, 23i, 23j)."""
        env = self.model.system.envelope
        N, d = self.numerics.intervals, self.numerics.degree
        lo = np.full(self.nx, -np.inf)
        hi = np.full(self.nx, np.inf)

        def state(name, a, b):
            i = self.model.index("states", name)
            lo[i], hi[i] = a, b

        state("p_z", -env.altitude_max, -env.altitude_min)
        for n in ("v_x", "v_y", "v_z"):
            state(n, -env.speed_max, env.speed_max)
        for n in ("R_11", "R_12", "R_13", "R_21", "R_22", "R_23", "R_31", "R_32", "R_33"):
            state(n, -1.05, 1.05)
        for n in ("omega_x", "omega_y", "omega_z"):
            state(n, env.body_rate_min, env.body_rate_max)
        state("tether_length", env.tether_length_min, env.tether_length_max)
        state("reel_speed", env.reel_speed_min, env.reel_speed_max)
        state("reel_acceleration", env.reel_acceleration_min, env.reel_acceleration_max)
        state("aileron", env.aileron_min, env.aileron_max)
        state("elevator", env.elevator_min, env.elevator_max)
        state("rudder", env.rudder_min, env.rudder_max)
        u_lo = np.array([env.deflection_rate_min] * 3 + [env.reel_jerk_min])
        u_hi = np.array([env.deflection_rate_max] * 3 + [env.reel_jerk_max])
        L = self.layout
        self.lbx = np.zeros(L.size)
        self.ubx = np.zeros(L.size)
        # p_x(0) >= 0: periodicity leaves p_x free (it follows from |p| = l), but only up to its
        # sign; without this a "cycle" may end at the mirror image of its start (measured at
        # 15 to 21 m/s before the bound: p_x(0) = -p_x(T), about 10 % spurious power)
        lo0, hi0 = lo.copy(), hi.copy()
        lo0[self.model.index("states", "p_x")] = 0.0
        if self.numerics.phase_condition == "reel_start":     # t = 0 where reel-out begins
            lo0[self.model.index("states", "reel_speed")] = 0.0
            hi0[self.model.index("states", "reel_speed")] = 0.0
            lo0[self.model.index("states", "reel_acceleration")] = 0.0
        self.lbx[L.X0] = lo0 / self.x_scale
        self.ubx[L.X0] = hi0 / self.x_scale
        self.lbx[L.XC] = np.tile(lo / self.x_scale, N * d)
        self.ubx[L.XC] = np.tile(hi / self.x_scale, N * d)
        self.lbx[L.ZC], self.ubx[L.ZC] = -np.inf, np.inf
        self.lbx[L.U] = np.tile(u_lo / self.u_scale, N)
        self.ubx[L.U] = np.tile(u_hi / self.u_scale, N)
        self.lbx[L.F], self.ubx[L.F] = -np.inf, np.inf
        self.lbx[L.T] = env.period_min / self.t_scale
        self.ubx[L.T] = env.period_max / self.t_scale

    # ------------------------------------------------------------------------------------------
    def pack(self, X0, XC, ZC, U, F, T) -> np.ndarray:
        """NLP vector (scaled) from physical blocks: X0 (24,), XC (24, N d), ZC (N d,),
        U (4, N), F (6, N), T."""
        L = self.layout
        w = np.zeros(L.size)
        w[L.X0] = np.asarray(X0).ravel() / self.x_scale
        w[L.XC] = (np.asarray(XC) / self.x_scale[:, None]).reshape(-1, order="F")
        w[L.ZC] = np.asarray(ZC).reshape(-1) / self.z_scale[0]
        w[L.U] = (np.asarray(U) / self.u_scale[:, None]).reshape(-1, order="F")
        w[L.F] = (np.asarray(F) / self.f_scale[:, None]).reshape(-1, order="F")
        w[L.T] = T / self.t_scale
        return w

    def unpack(self, w) -> dict[str, np.ndarray | float]:
        """Physical blocks from an NLP vector (the inverse of :meth:`pack`)."""
        w = np.asarray(w).ravel()
        L = self.layout
        N, d = self.numerics.intervals, self.numerics.degree
        return {
            "X0": w[L.X0] * self.x_scale,
            "XC": w[L.XC].reshape(self.nx, N * d, order="F") * self.x_scale[:, None],
            "ZC": w[L.ZC] * self.z_scale[0],
            "U": w[L.U].reshape(self.nu, N, order="F") * self.u_scale[:, None],
            "F": w[L.F].reshape(self.nf, N, order="F") * self.f_scale[:, None],
            "T": float(w[L.T]) * self.t_scale,
        }

    def parameters(self, wind_speed_reference, relaxation, power_weight, reference) -> np.ndarray:
        """NLP parameter vector; ``reference`` holds the tracked states (15, N d), or None when
        the tracking term is off (power_weight = 1)."""
        if reference is None:
            if power_weight != 1.0:
                raise ValueError("a tracking reference is needed unless power_weight = 1")
            reference = np.zeros((len(TRACKED_STATES), self.numerics.intervals * self.numerics.degree))
        return np.concatenate([[wind_speed_reference, relaxation, power_weight],
                               np.asarray(reference).reshape(-1, order="F")])

    def variable_bounds(self, relaxation: float) -> tuple[np.ndarray, np.ndarray]:
        """Bounds on the scaled NLP vector; the fictitious forces are fixed at zero without
        relaxation."""
        lbx, ubx = self.lbx.copy(), self.ubx.copy()
        if relaxation == 0.0:
            lbx[self.layout.F] = ubx[self.layout.F] = 0.0
        return lbx, ubx

    #: IPOPT options of a solve that starts from a previous solution's primal and dual point.
    WARM_START_OPTIONS = {"ipopt.warm_start_init_point": "yes", "ipopt.warm_start_bound_push": 1e-9,
                          "ipopt.warm_start_slack_bound_push": 1e-9,
                          "ipopt.warm_start_mult_bound_push": 1e-9, "ipopt.mu_init": 1e-6}

    def solve(self, w0, params, multipliers=None, max_iterations: int | None = None) -> dict:
        """One IPOPT solve from ``w0``; returns the solution, its multipliers and IPOPT's
        statistics.

        Without relaxation (params[1] == 0) the fictitious forces are fixed at zero, and IPOPT
        removes them from the problem. With ``multipliers`` (``lam_x``, ``lam_g`` of a previous
        solution) the solve starts from that primal-dual point with IPOPT's warm-start options
        (a second solver of the same NLP, built on first use). ``max_iterations``: stop after
        that many iterations (status ``User_Requested_Stop``) if it is below the numerics'
        ``max_iterations``.
        """
        lbx, ubx = self.variable_bounds(params[1])
        args = dict(x0=np.clip(w0, lbx, ubx) if params[1] == 0.0 else w0, p=params,
                    lbx=lbx, ubx=ubx, lbg=self.lbg, ubg=self.ubg)
        solver = self.solver
        if multipliers is not None:
            if self._warm_solver is None:
                self._warm_solver = ca.nlpsol("periodic_ocp_warm", "ipopt", self._nlp,
                                              {**self._options, **self.WARM_START_OPTIONS})
            solver = self._warm_solver
            args.update(lam_x0=multipliers[0], lam_g0=multipliers[1])
        self._limit.limit, self._limit.count = max_iterations, 0
        try:
            sol = solver(**args)
        finally:
            self._limit.limit = None
        stats = solver.stats()
        return {"w": np.asarray(sol["x"]).ravel(), "f": float(sol["f"]),
                "g": np.asarray(sol["g"]).ravel(),
                "lam_x": np.asarray(sol["lam_x"]).ravel(), "lam_g": np.asarray(sol["lam_g"]).ravel(),
                "success": bool(stats["success"]), "status": stats["return_status"],
                "iterations": int(stats["iter_count"])}
