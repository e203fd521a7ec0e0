"""The periodic power-optimal control problem of eqs. 23 and 24, transcribed by Radau collocation
and built once as an NLP whose parameters are the wind speed and the homotopy parameters.

Decision variables (each over the nominal scale its variable declares, :mod:`awesopt.model.variables`):
  X_0 (nx)           state at t = 0 (each later interval starts at the previous one's last
                     collocation point, which Radau places at the interval end)
  XC_kj (nx x N d)   states at the collocation points
  ZC_kj (1 x N d)    lambda at the collocation points
  U_k (nu x N)       controls, constant on each interval
  F_k (6 x N)        fictitious force and moment of the homotopy
  T                  period
NLP parameters (:class:`Parameters`): wind speed w_ref, relaxation r (fictitious forces enter the
dynamics times r), power weight psi (objective psi * power + (1 - psi) * tracking), and the
tracking reference.

The constructor builds the NLP in named steps, one per equation: :meth:`PeriodicOCP._collocation`
(eqs. 5 and 6), :meth:`~PeriodicOCP._path_constraints` (23e, 23f, 23h),
:meth:`~PeriodicOCP._consistency_at_start` (23k), :meth:`~PeriodicOCP._periodicity` (24), the
optional phase condition, :meth:`~PeriodicOCP._objective` (23a) and :meth:`~PeriodicOCP._bounds`
(23d, 23f, 23g, 23i, 23j).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from awesopt.config import Numerics
from awesopt.model.dynamics import TetheredAircraft, rotation_matrix
from awesopt.model.variables import ALGEBRAIC, CONTROLS, FICTITIOUS, OUTPUTS, STATES
from awesopt.ocp.collocation import RadauCollocation
from awesopt.ocp.solver import IpoptSolver, Solution

#: The states that periodicity eq. 24 ties together: all but p_x and v_x (they follow from
#: |p| = l and p . v = l dl/dt, up to the sign that the bound p_x(0) >= 0 fixes) and the attitude
#: (three entries of R(0)^T R(T) = I instead).
PERIODIC_STATES = tuple(n for n in STATES
                        if n not in ("p_x", "v_x") and STATES[n].block != "attitude")
#: States tracked during the first homotopy steps: position, velocity and attitude.
TRACKED_STATES = tuple(n for n in STATES
                       if STATES[n].block in ("position", "velocity", "attitude"))
#: Outputs bounded along the path (eq. 23e, 23f, 23h), in this order.
PATH_OUTPUTS = ("airspeed", "alpha", "beta", "tension", "speed")
#: Nominal period [s]: the NLP's variable is T over it.
PERIOD_SCALE = 30.0
#: Nominal residual of eq. 5b [m^2/s^2]: the constraint is the residual over it.
ALGEBRAIC_SCALE = 1e3
#: Weight of the tracking term against the power term in the homotopy's objective.
TRACKING_WEIGHT = 10.0


@dataclass
class _Terms:
    """The objective's quadrature sums and the path outputs, collected along the collocation."""

    power: object = 0
    tracking: object = 0
    regularisation: object = 0
    path: list = field(default_factory=list)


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


@dataclass(frozen=True)
class Parameters:
    """The NLP's parameters, by name.

    Attributes
    ----------
    wind_speed_reference : float
        [m/s]
    relaxation : float
        r: the fictitious forces enter the dynamics times r (0: the true model) [-].
    power_weight : float
        psi: the objective is psi * power + (1 - psi) * tracking [-].
    reference : ndarray, shape (len(TRACKED_STATES), N d), or None
        Tracked states at the collocation points (None: no tracking, power_weight = 1).
    """

    wind_speed_reference: float
    relaxation: float
    power_weight: float
    reference: np.ndarray | None = None


@dataclass(frozen=True)
class Blocks:
    """An NLP vector's physical blocks (:meth:`PeriodicOCP.unpack`; :meth:`PeriodicOCP.pack`
    takes them back as keywords)."""

    X0: np.ndarray      #: the states at t = 0, (nx,)
    XC: np.ndarray      #: the states at the collocation points, (nx, N d)
    ZC: np.ndarray      #: the algebraic variable (lambda) at the collocation points, (N d,)
    U: np.ndarray       #: the controls, piecewise constant, (nu, N)
    F: np.ndarray       #: the homotopy's fictitious forces and moments, (nf, N)
    T: float            #: the period [s]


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
        self.nx, self.nu, self.nf = len(STATES), len(CONTROLS), len(FICTITIOUS)
        self.x_scale = STATES.scales(numerics)
        self.z_scale = ALGEBRAIC.scales(numerics)
        self.u_scale = CONTROLS.scales(numerics)
        self.f_scale = FICTITIOUS.scales(numerics)
        self.t_scale = PERIOD_SCALE
        self.power_scale = numerics.power_scale
        self.tracked = STATES.indices(TRACKED_STATES)
        self._constraints: list[tuple[ca.SX, np.ndarray, np.ndarray]] = []

        w = self._declare_variables()
        params = self._declare_parameters()
        terms = self._collocation()                                   # eqs. 5, 6 and 23b
        self._path_constraints(terms.path)                            # eqs. 23e, 23f, 23h
        self._consistency_at_start()                                  # eq. 23k
        self._periodicity()                                           # eq. 24
        if numerics.phase_condition == "integral":
            self._integral_phase_condition()
        objective = self._objective(terms)                            # eq. 23a + homotopy

        g = ca.vertcat(*[e for e, _, _ in self._constraints])
        self.lbg = np.concatenate([lo for _, lo, _ in self._constraints])
        self.ubg = np.concatenate([hi for _, _, hi in self._constraints])
        self.n_variables, self.n_constraints = w.numel(), g.numel()
        self.n_parameters = params.numel()
        self._nlp = {"x": w, "p": params, "f": objective, "g": g}
        self.ipopt = IpoptSolver(self._nlp, numerics, ipopt_options)
        self._bounds()

    # ---- the transcription, one step per equation ---------------------------------------------
    def _declare_variables(self) -> ca.SX:
        """The scaled decision variables (module notes) and their physical values."""
        N, d = self.numerics.intervals, self.numerics.degree
        Xs = ca.SX.sym("X0", self.nx, 1)
        XCs = ca.SX.sym("XC", self.nx, N * d)
        ZCs = ca.SX.sym("ZC", 1, N * d)
        Us = ca.SX.sym("U", self.nu, N)
        self._Fs = ca.SX.sym("F", self.nf, N)
        Ts = ca.SX.sym("T")
        blocks = [Xs, XCs, ZCs, Us, self._Fs, Ts]
        sizes = np.cumsum([0] + [b.numel() for b in blocks])
        self.layout = Layout(*(slice(int(a), int(b)) for a, b in zip(sizes[:-2], sizes[1:-1])),
                             T=int(sizes[-2]), size=int(sizes[-1]))
        self._XC = ca.diag(self.x_scale) @ XCs
        self._x0 = ca.diag(self.x_scale) @ Xs
        self._ZC = ZCs * float(self.z_scale[0])
        self._U = ca.diag(self.u_scale) @ Us
        self._F = ca.diag(self.f_scale) @ self._Fs
        self._T = self.t_scale * Ts
        return ca.veccat(*blocks)

    def _declare_parameters(self) -> ca.SX:
        """The NLP parameters (:class:`Parameters`), as one vector."""
        N, d = self.numerics.intervals, self.numerics.degree
        self._wind = ca.SX.sym("wind_speed_reference")
        self._relaxation = ca.SX.sym("relaxation")
        self._power_weight = ca.SX.sym("power_weight")
        self._reference = ca.SX.sym("reference", len(TRACKED_STATES), N * d)
        return ca.veccat(self._wind, self._relaxation, self._power_weight, self._reference)

    def _add(self, expr, lower, upper) -> None:
        """A constraint lower <= expr <= upper (bounds broadcast over its entries)."""
        expr = ca.vec(expr)
        n = expr.numel()
        self._constraints.append((expr, np.broadcast_to(lower, (n,)).astype(float),
                                  np.broadcast_to(upper, (n,)).astype(float)))

    def _collocation(self) -> "_Terms":
        """Eq. 5b at every collocation point and the collocation defects of eq. 5a on every
        interval (each interval starts at the previous one's last collocation point, which
        Radau places at its end); the objective's quadrature terms and the path outputs."""
        model, numerics = self.model, self.numerics
        N, d = numerics.intervals, numerics.degree
        XC, ZC, U, F, T, wind = self._XC, self._ZC, self._U, self._F, self._T, self._wind
        starts = [self._x0] + [XC[:, k * d - 1] for k in range(1, N)]
        weights = self.collocation.weights.reshape(-1)       # (N d,) quadrature over [0, 1]
        u_range = CONTROLS.bounds(model.system.envelope)[1]         # the controls' upper bounds
        path_index = OUTPUTS.indices(PATH_OUTPUTS)
        power, beta = OUTPUTS.index("power_electrical"), OUTPUTS.index("beta")
        terms = _Terms()
        for k in range(N):
            rates = []
            for j in range(d):
                c = k * d + j
                xdot, g = model.dae_relaxed(XC[:, c], ZC[c], U[:, k], wind,
                                            self._relaxation * F[:, k])
                rates.append(T * xdot)
                self._add(g / ALGEBRAIC_SCALE, 0.0, 0.0)                 # eq. 5b at each point
                y = model.output(XC[:, c], ZC[c], U[:, k], wind)
                terms.path.append(ca.vertcat(*[y[i] for i in path_index]))
                terms.power += weights[c] * (-y[power] / self.power_scale)
                terms.regularisation += weights[c] * (
                    numerics.control_weight * ca.sumsqr(U[:, k] / u_range)
                    + numerics.sideslip_weight * y[beta] ** 2)
                terms.tracking += weights[c] * ca.sumsqr(
                    (XC[self.tracked, c] - self._reference[:, c]) / self.x_scale[self.tracked])
            defect = self.collocation.defects(starts[k], XC[:, k * d:(k + 1) * d],
                                              ca.horzcat(*rates))
            self._add(ca.diag(1.0 / self.x_scale) @ defect * self.collocation.step, 0.0, 0.0)
        return terms

    def _path_constraints(self, path: list) -> None:
        """Eqs. 23e, 23f, 23h: the bounded outputs at every collocation point."""
        path = ca.horzcat(*path)
        lower, upper = (np.array([b[OUTPUTS.index(n)] for n in PATH_OUTPUTS])
                        for b in OUTPUTS.bounds(self.model.system.envelope))
        scale = OUTPUTS.scales()[OUTPUTS.indices(PATH_OUTPUTS)]
        for i in range(len(PATH_OUTPUTS)):
            self._add(path[i, :] / scale[i], lower[i] / scale[i], upper[i] / scale[i])

    def _consistency_at_start(self) -> None:
        """Eq. 23k at t = 0: the tether constraint and its rate, and R(0) orthonormal."""
        x0, length = self._x0, self.x_scale[STATES.index("tether_length")]
        speed = self.x_scale[STATES.index("v_x")]
        p0, v0 = x0[STATES.block("position")], x0[STATES.block("velocity")]
        l0, dl0 = x0[STATES.index("tether_length")], x0[STATES.index("reel_speed")]
        self._add((0.5 * (ca.dot(p0, p0) - l0**2)) / length**2, 0.0, 0.0)
        self._add((ca.dot(v0, p0) - l0 * dl0) / (speed * length), 0.0, 0.0)
        R0 = rotation_matrix(x0)
        xi0 = R0.T @ R0 - ca.DM.eye(3)
        self._add(ca.vertcat(xi0[0, 0], xi0[1, 1], xi0[2, 2], xi0[1, 0], xi0[2, 0], xi0[2, 1]),
                  0.0, 0.0)

    def _periodicity(self) -> None:
        """Eq. 24: x(T) = x(0) for :data:`PERIODIC_STATES`, and three entries of R(0)^T R(T) = I."""
        N, d = self.numerics.intervals, self.numerics.degree
        x0, xT = self._x0, self._XC[:, N * d - 1]
        periodic = STATES.indices(PERIODIC_STATES)
        self._add((x0[periodic] - xT[periodic]) / self.x_scale[periodic], 0.0, 0.0)
        rel = rotation_matrix(x0).T @ rotation_matrix(xT) - ca.DM.eye(3)
        self._add(ca.vertcat(rel[0, 1], rel[0, 2], rel[1, 2]), 0.0, 0.0)

    def _integral_phase_condition(self) -> None:
        """A time shift of a periodic optimum is (up to the grid) optimal too: the integral
        phase condition, int (p - p_ref) . v_ref dt = 0, removes that direction."""
        position, velocity = STATES.block("position"), STATES.block("velocity")
        ref = self._reference          # the tracked states: position and velocity rows first
        shift = ca.sum1((self._XC[position, :] - ref[position, :]) * ref[velocity, :])
        weights = self.collocation.weights.reshape(-1)
        length = self.x_scale[STATES.index("tether_length")]
        speed = self.x_scale[STATES.index("v_x")]
        self._add(ca.mtimes(shift, ca.DM(weights)) / (speed * length), 0.0, 0.0)

    def _objective(self, terms: "_Terms") -> ca.SX:
        """Eq. 23a with the homotopy: psi * power + (1 - psi) * tracking, the regularisation,
        and the fictitious forces' square."""
        fictitious = ca.sumsqr(self._Fs) / self.numerics.intervals
        psi = self._power_weight
        return (psi * terms.power + (1 - psi) * TRACKING_WEIGHT * terms.tracking
                + terms.regularisation + fictitious)

    # ------------------------------------------------------------------------------------------
    def _bounds(self) -> None:
        """Simple bounds on the scaled variables (eqs. 23d, 23f, 23g, 23i, 23j): those the
        variables declare (:mod:`awesopt.model.variables`), and at t = 0 p_x >= 0 and the phase."""
        env = self.model.system.envelope
        N, d = self.numerics.intervals, self.numerics.degree
        lo, hi = STATES.bounds(env)
        u_lo, u_hi = CONTROLS.bounds(env)
        L = self.layout
        self.lbx = np.zeros(L.size)
        self.ubx = np.zeros(L.size)
        # p_x(0) >= 0: periodicity leaves p_x free (it follows from |p| = l) only up to its sign;
        # without this a "cycle" may end at the mirror image of its start (docs/tuning.md)
        lo0, hi0 = lo.copy(), hi.copy()
        lo0[STATES.index("p_x")] = 0.0
        if self.numerics.phase_condition == "reel_start":     # t = 0 where reel-out begins
            lo0[STATES.index("reel_speed")] = 0.0
            hi0[STATES.index("reel_speed")] = 0.0
            lo0[STATES.index("reel_acceleration")] = 0.0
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
        """NLP vector (scaled) from physical blocks: X0 (nx,), XC (nx, N d), ZC (N d,),
        U (nu, N), F (6, N), T."""
        L = self.layout
        w = np.zeros(L.size)
        w[L.X0] = np.asarray(X0).ravel() / self.x_scale
        w[L.XC] = (np.asarray(XC) / self.x_scale[:, None]).reshape(-1, order="F")
        w[L.ZC] = np.asarray(ZC).reshape(-1) / self.z_scale[0]
        w[L.U] = (np.asarray(U) / self.u_scale[:, None]).reshape(-1, order="F")
        w[L.F] = (np.asarray(F) / self.f_scale[:, None]).reshape(-1, order="F")
        w[L.T] = T / self.t_scale
        return w

    def unpack(self, w) -> Blocks:
        """Physical blocks from an NLP vector (the inverse of :meth:`pack`)."""
        w = np.asarray(w).ravel()
        L = self.layout
        N, d = self.numerics.intervals, self.numerics.degree
        return Blocks(
            X0=w[L.X0] * self.x_scale,
            XC=w[L.XC].reshape(self.nx, N * d, order="F") * self.x_scale[:, None],
            ZC=w[L.ZC] * self.z_scale[0],
            U=w[L.U].reshape(self.nu, N, order="F") * self.u_scale[:, None],
            F=w[L.F].reshape(self.nf, N, order="F") * self.f_scale[:, None],
            T=float(w[L.T]) * self.t_scale,
        )

    def parameter_vector(self, parameters: Parameters) -> np.ndarray:
        """The NLP's parameter vector of ``parameters``."""
        reference = parameters.reference
        if reference is None:
            if parameters.power_weight != 1.0:
                raise ValueError("a tracking reference is needed unless power_weight = 1")
            reference = np.zeros((len(TRACKED_STATES), self.numerics.intervals * self.numerics.degree))
        return np.concatenate([[parameters.wind_speed_reference, parameters.relaxation,
                                parameters.power_weight],
                               np.asarray(reference).reshape(-1, order="F")])

    def variable_bounds(self, relaxation: float) -> tuple[np.ndarray, np.ndarray]:
        """Bounds on the scaled NLP vector; the fictitious forces are fixed at zero without
        relaxation."""
        lbx, ubx = self.lbx.copy(), self.ubx.copy()
        if relaxation == 0.0:
            lbx[self.layout.F] = ubx[self.layout.F] = 0.0
        return lbx, ubx

    def solve(self, w0, parameters: Parameters, multipliers=None,
              max_iterations: int | None = None, step: bool = False) -> Solution:
        """One IPOPT solve from ``w0`` (scaled NLP vector) with ``parameters``
        (:meth:`IpoptSolver.solve <awesopt.ocp.solver.IpoptSolver.solve>`: ``multipliers`` for a
        primal-dual start, ``max_iterations`` for a lower limit, ``step`` for a warm step's
        options, interrupts raised). Without relaxation the fictitious forces are fixed at
        zero, and IPOPT removes them."""
        relaxed = parameters.relaxation != 0.0
        lbx, ubx = self.variable_bounds(parameters.relaxation)
        args = dict(x0=w0 if relaxed else np.clip(w0, lbx, ubx),
                    p=self.parameter_vector(parameters),
                    lbx=lbx, ubx=ubx, lbg=self.lbg, ubg=self.ubg)
        return self.ipopt.solve(args, multipliers, max_iterations, step)
