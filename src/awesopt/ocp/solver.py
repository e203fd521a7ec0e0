"""The IPOPT call of a built NLP: its options, its solver instances (cold solves, primal-dual
warm starts, warm steps) each built on first use, an iteration limit that can change from one
solve to the next, interrupts that stop a solve at its next iteration, and the typed solution."""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from awesopt.config import Numerics
from awesopt.runtime import Interrupted, interrupted, interrupts_deferred, interruptible


class IterationLimit(ca.Callback):
    """IPOPT's iteration callback that stops a solve after :attr:`limit` iterations (None: no
    limit beyond the solver's ``max_iter``). IPOPT's own ``max_iter`` is fixed when the solver
    is built (seconds for the default grid); this limit can change from one solve to the
    next.
    A stopped solve returns the status ``User_Requested_Stop``; :attr:`stopped` says that this
    callback asked for it, so that a stop it did not ask for (an exception in the callback, which
    CasADi reports as that same status) is never taken for the limit."""

    def __init__(self, n_variables: int, n_constraints: int):
        ca.Callback.__init__(self)
        self._sizes = {"f": (1, 1), "x": (n_variables, 1), "lam_x": (n_variables, 1),
                       "g": (n_constraints, 1), "lam_g": (n_constraints, 1)}
        self.limit: int | None = None
        self.count = 0
        self.stopped = False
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
        stop = interrupted() is not None or (self.limit is not None and self.count > self.limit)
        self.stopped |= stop
        return [1 if stop else 0]

    def reset(self, limit: int | None) -> None:
        """Before a solve: its iteration limit, the count and the stop forgotten."""
        self.limit, self.count, self.stopped = limit, 0, False


@dataclass(frozen=True)
class Solution:
    """One IPOPT solve of the NLP: the scaled primal point, objective, constraints and
    multipliers, and IPOPT's verdict."""

    w: np.ndarray
    f: float
    g: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    success: bool
    status: str
    iterations: int


#: IPOPT options of a solve that starts from a previous solution's primal and dual point.
WARM_START_OPTIONS = {"ipopt.warm_start_init_point": "yes", "ipopt.warm_start_bound_push": 1e-9,
                      "ipopt.warm_start_slack_bound_push": 1e-9,
                      "ipopt.warm_start_mult_bound_push": 1e-9, "ipopt.mu_init": 1e-6}
#: ... and of the test whether that point is an optimum already: IPOPT's convergence test at
#: iteration 0 needs the gradient and the Jacobian, not the Hessian, whose making is most of an
#: instance's build (docs/tuning.md).
ACCEPT_OPTIONS = {**WARM_START_OPTIONS, "ipopt.hessian_approximation": "limited-memory",
                  "ipopt.max_iter": 0}


#: IPOPT options of a warm step: a solve from a neighbouring wind speed's primal optimum, from a
#: smaller barrier than the cold solves' 1e-4, and nothing else changed (docs/tuning.md).
WARM_STEP_OPTIONS = {"ipopt.mu_init": 1e-5}


def ipopt_options(numerics: Numerics, extra: dict | None = None) -> dict:
    """CasADi's options of the IPOPT solver for ``numerics`` (``extra``: further IPOPT options,
    names without the ``ipopt.`` prefix)."""
    opts = {
        "ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
        "ipopt.max_iter": numerics.max_iterations, "ipopt.tol": numerics.tolerance,
        "ipopt.max_wall_time": numerics.max_step_seconds,
        "ipopt.linear_solver": numerics.linear_solver,
        # a small initial barrier keeps a warm start near its active bounds (docs/tuning.md)
        "ipopt.mu_strategy": "monotone", "ipopt.mu_init": 1e-4,
    }
    opts.update({f"ipopt.{k}": v for k, v in (extra or {}).items()})
    return opts


#: The derivatives CasADi's IPOPT interface asks of an NLP: its option, the function's name,
#: inputs and outputs, and the auxiliary expressions, as the interface itself makes them.
DERIVATIVES = {
    "grad_f": ("nlp_grad_f", ["x", "p"], ["f", "grad:f:x"], {}),
    "jac_g": ("nlp_jac_g", ["x", "p"], ["g", "jac:g:x"], {}),
    "hess_lag": ("nlp_hess_l", ["x", "p", "lam:f", "lam:g"], ["triu:hess:gamma:x:x"],
                 {"gamma": ["f", "g"]}),
}


def nlp_derivatives(nlp: dict, hessian: bool = True, skip=frozenset()) -> dict:
    """The objective's gradient, the constraints' Jacobian and (with ``hessian``) the
    Lagrangian's Hessian of ``nlp`` (CasADi's ``{"x", "p", "f", "g"}``), as CasADi's options
    ``grad_f``, ``jac_g`` and ``hess_lag`` of an IPOPT instance: the functions its interface
    would make from the NLP (:data:`DERIVATIVES`), so the same iterates to the bit, made once
    for any number of instances. They are made one after the other: made at once in two
    threads they crash the process in CasADi's ``factory`` (CHANGELOG 0.9.0). ``skip``: the
    options of those made before."""
    oracle = ca.Function("nlp", [nlp["x"], nlp["p"]], [nlp["f"], nlp["g"]], ["x", "p"],
                         ["f", "g"])
    made = {}
    for option, (name, inputs, outputs, aux) in DERIVATIVES.items():
        if (hessian or option != "hess_lag") and option not in skip:
            made[option] = oracle.factory(name, inputs, outputs, aux)
    return made


class IpoptSolver:
    """IPOPT on one NLP (CasADi's ``{"x", "p", "f", "g"}``): up to four instances of it with
    their own options (cold solves, primal-dual warm starts and the test that accepts such a
    start as it is, warm steps), each built on first use and kept. The NLP's derivatives are
    made once for all of them (:func:`nlp_derivatives`; the Hessian for the first that needs
    it; ``benchmarks/solver_build.py``, docs/tuning.md).

    Parameters
    ----------
    nlp : dict
        The NLP's symbols.
    numerics : Numerics
        Tolerance, iteration and time limits, linear solver.
    extra : dict, optional
        Further IPOPT options (names without the ``ipopt.`` prefix), e.g. for diagnostics.
    """

    def __init__(self, nlp: dict, numerics: Numerics, extra: dict | None = None):
        self.nlp = nlp
        self.limit = IterationLimit(nlp["x"].numel(), nlp["g"].numel())
        self.options = ipopt_options(numerics, extra)
        self.options["iteration_callback"] = self.limit
        self._extra = {f"ipopt.{k}": v for k, v in (extra or {}).items()}
        self._cold_solver = None
        self._warm_solver = None
        self._step_solver = None
        self._accept_solver = None
        self._derivatives: dict = {}
        #: Seconds spent building the instances so far.
        self.build_seconds = 0.0

    def options_with(self, options: dict) -> dict:
        """This solver's options with ``options`` over them, the ``extra`` options given still
        last (a diagnostic's choice wins)."""
        return {**self.options, **options, **self._extra}

    def _built(self, name: str, options: dict):
        """The instance ``name`` of the NLP's solver, with :meth:`options_with` ``options``,
        built on first use. CasADi's build holds no Python state and releases the GIL: Ctrl-C
        during it stops at once."""
        if getattr(self, name) is None:
            start = time.perf_counter()
            setattr(self, name, interruptible(self._build, name, self.options_with(options)))
            self.build_seconds += time.perf_counter() - start
        return getattr(self, name)

    def _build(self, name: str, options: dict):
        """An IPOPT instance with ``options``, on the derivatives made for the instances before
        (the Hessian made for the first that needs it)."""
        exact = options.get("ipopt.hessian_approximation", "exact") == "exact"
        if not self._derivatives or (exact and "hess_lag" not in self._derivatives):
            made = nlp_derivatives(self.nlp, hessian=exact, skip=set(self._derivatives))
            self._derivatives.update(made)
        derivatives = {k: v for k, v in self._derivatives.items() if exact or k != "hess_lag"}
        return ca.nlpsol(f"periodic_ocp{name}", "ipopt", self.nlp, {**options, **derivatives})

    def solve(self, args: dict, multipliers=None, max_iterations: int | None = None,
              step: bool = False) -> Solution:
        """One solve with CasADi's solver ``args`` (x0, p, lbx, ubx, lbg, ubg).

        With ``multipliers`` (``lam_x``, ``lam_g`` of a previous solution) the solve starts from
        that primal-dual point: accepted at once where it is an optimum already (an instance with
        :data:`ACCEPT_OPTIONS`, built without the Hessian), otherwise solved with
        :data:`WARM_START_OPTIONS` (a second solver of the same NLP); with ``step`` (a warm step
        from a neighbour's primal optimum), with :data:`WARM_STEP_OPTIONS` (a third). Each instance
        is built on its first solve (:attr:`build_seconds`). ``max_iterations``: stop after that
        many iterations (status ``User_Requested_Stop``) if it is below the numerics'
        ``max_iterations``.

        Raises
        ------
        awesopt.runtime.Interrupted
            When the process was interrupted during the solve (Ctrl-C, SIGTERM): IPOPT stops at
            its next iteration and the solve counts for nothing.
        """
        if multipliers is not None:
            args.update(lam_x0=multipliers[0], lam_g0=multipliers[1])
            accepted = self._run(self._built("_accept_solver", ACCEPT_OPTIONS), args, None)
            if accepted.success and accepted.iterations == 0:    # an optimum already
                return accepted
            solver = self._built("_warm_solver", WARM_START_OPTIONS)
        elif step:
            solver = self._built("_step_solver", WARM_STEP_OPTIONS)
        else:
            solver = self._built("_cold_solver", {})
        return self._run(solver, args, max_iterations)

    def _run(self, solver, args: dict, max_iterations: int | None) -> Solution:
        """One call of the instance ``solver`` (see :meth:`solve`)."""
        self.limit.reset(max_iterations)
        try:
            with interrupts_deferred():
                sol = solver(**args)
        finally:
            self.limit.limit = None
        stats = solver.stats()
        # an interrupt stopped the solve: it did not fail, and nothing of it is kept. Under
        # interrupts_raise the callback stopped it (under Python's own handler in the main
        # thread too: interrupts_deferred raised it above); elsewhere CasADi caught the
        # KeyboardInterrupt, in a function evaluation (NonIpopt_Exception_Thrown) or in the
        # callback itself (a User_Requested_Stop that the callback did not ask for)
        stop = interrupted()
        if stop is not None:
            raise stop
        status = stats["return_status"]
        if status == "NonIpopt_Exception_Thrown" or (status == "User_Requested_Stop"
                                                     and not self.limit.stopped):
            raise Interrupted()
        return Solution(w=np.asarray(sol["x"]).ravel(), f=float(sol["f"]),
                        g=np.asarray(sol["g"]).ravel(), lam_x=np.asarray(sol["lam_x"]).ravel(),
                        lam_g=np.asarray(sol["lam_g"]).ravel(), success=bool(stats["success"]),
                        status=stats["return_status"], iterations=int(stats["iter_count"]))
