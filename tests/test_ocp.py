"""The transcription (ocp.py) on a small grid: sizes in closed form, the layout of the NLP
vector, its bounds, and the boundary conditions at a point that satisfies them."""

import casadi as ca
import numpy as np
import pytest

from awesopt import load_preset
from awesopt.config import replace
from awesopt.model.dynamics import TetheredAircraft
from awesopt.model.variables import STATES
from awesopt.ocp import homotopy
from awesopt.ocp.transcription import (
    PATH_OUTPUTS,
    PERIOD_SCALE,
    PERIODIC_STATES,
    TRACKED_STATES,
    Parameters,
    PeriodicOCP,
)

N, D = 4, 2
AP2 = replace(load_preset("ap2"), numerics={"intervals": N, "degree": D})


@pytest.fixture(scope="module")
def ocp():
    return PeriodicOCP(TetheredAircraft(AP2.system, AP2.numerics.orthonormality_gain),
                       AP2.numerics)


def test_sizes_in_closed_form(ocp):
    nx, nu, nf = 24, 4, 6
    assert ocp.n_variables == nx + nx * N * D + N * D + nu * N + nf * N + 1
    collocation = N * D * (1 + nx)                  # eq. 5b and the defects at every point
    path = len(PATH_OUTPUTS) * N * D
    start = 2 + 6                                   # eq. 23k: |p| = l, p.v = l dl/dt, R^T R = I
    periodic = len(PERIODIC_STATES) + 3             # eq. 24
    assert len(PERIODIC_STATES) == 13 and len(TRACKED_STATES) == 15
    assert ocp.n_constraints == collocation + path + start + periodic
    assert ocp.n_parameters == 3 + len(TRACKED_STATES) * N * D


def test_pack_and_unpack_are_inverse(ocp):
    rng = np.random.default_rng(0)
    blocks = {"X0": rng.normal(size=24), "XC": rng.normal(size=(24, N * D)),
              "ZC": rng.normal(size=N * D), "U": rng.normal(size=(4, N)),
              "F": rng.normal(size=(6, N)), "T": 42.0}
    back = ocp.unpack(ocp.pack(**blocks))
    for name, value in blocks.items():
        np.testing.assert_allclose(getattr(back, name), value, rtol=1e-15)
    w = ocp.pack(**blocks)
    assert w[ocp.layout.T] == 42.0 / PERIOD_SCALE
    assert w[ocp.layout.X0][STATES.index("p_x")] == blocks["X0"][0] / AP2.numerics.guess_tether_length


def test_bounds_in_physical_units(ocp):
    env = AP2.system.envelope
    lbx, ubx = ocp.variable_bounds(0.0)
    L, scale = ocp.layout, ocp.x_scale
    x0_lo = lbx[L.X0] * scale
    assert x0_lo[STATES.index("p_x")] == 0.0                       # p_x(0) >= 0
    first = slice(L.XC.start, L.XC.start + 24)                      # first collocation point
    xc_lo, xc_hi = lbx[first] * scale, ubx[first] * scale
    assert xc_lo[STATES.index("p_x")] == -np.inf
    i = STATES.index("p_z")
    assert xc_lo[i] == pytest.approx(-env.altitude_max) and xc_hi[i] == pytest.approx(-env.altitude_min)
    j = STATES.index("tether_length")
    assert xc_hi[j] == pytest.approx(env.tether_length_max)
    assert lbx[L.T] * PERIOD_SCALE == pytest.approx(env.period_min)
    assert ubx[L.T] * PERIOD_SCALE == pytest.approx(env.period_max)
    assert np.all(lbx[L.F] == 0.0) and np.all(ubx[L.F] == 0.0)      # no relaxation: F = 0
    free_lo, free_hi = ocp.variable_bounds(1.0)
    assert np.all(np.isinf(free_lo[L.F])) and np.all(np.isinf(free_hi[L.F]))


def test_the_generated_guess_meets_the_boundary_conditions(ocp):
    # the guess is periodic and satisfies eq. 23k: the NLP's rows of 23k and 24 vanish there,
    # while its collocation defects do not (it is not a flight)
    w0, reference = homotopy.initial_point(ocp, 10.0)
    p = ocp.parameter_vector(Parameters(10.0, 1.0, 0.0, reference))
    g = np.asarray(ca.Function("g", [ocp._nlp["x"], ocp._nlp["p"]], [ocp._nlp["g"]])(w0, p)).ravel()
    collocation, path = N * D * 25, len(PATH_OUTPUTS) * N * D
    boundary = g[collocation + path:]
    assert boundary.size == 8 + 16
    np.testing.assert_allclose(boundary, 0.0, atol=1e-6)
    assert np.abs(g[:collocation]).max() > 1e-2


def test_the_parameter_vector_by_name(ocp):
    reference = np.arange(len(TRACKED_STATES) * N * D, dtype=float).reshape(15, N * D)
    p = ocp.parameter_vector(Parameters(11.0, 0.5, 0.25, reference))
    assert list(p[:3]) == [11.0, 0.5, 0.25]
    np.testing.assert_array_equal(p[3:], reference.reshape(-1, order="F"))
    assert np.all(ocp.parameter_vector(Parameters(9.0, 0.0, 1.0))[3:] == 0.0)
    with pytest.raises(ValueError, match="tracking reference"):
        ocp.parameter_vector(Parameters(9.0, 0.0, 0.5))


def test_a_warm_step_starts_ipopt_from_a_smaller_barrier_and_extra_options_still_win():
    # a toy NLP: min (x - 2)^2 with x <= 1; a warm step gets WARM_STEP_OPTIONS (mu_init 1e-5,
    # docs/tuning.md), a diagnostic's extra options override it, the cold solves keep 1e-4
    import casadi as ca

    from awesopt.config import Numerics
    from awesopt.ocp.solver import WARM_STEP_OPTIONS, IpoptSolver

    x = ca.SX.sym("x")
    nlp = {"x": x, "p": ca.SX.sym("p", 0), "f": (x - 2) ** 2, "g": x}
    args = lambda: dict(x0=0.0, p=[], lbx=-10, ubx=10, lbg=-10, ubg=1.0)  # noqa: E731
    solver = IpoptSolver(nlp, Numerics())
    assert solver.options["ipopt.mu_init"] == 1e-4 and WARM_STEP_OPTIONS == {"ipopt.mu_init": 1e-5}
    step = solver.solve(args(), step=True)
    assert step.success and step.w[0] == pytest.approx(1.0, abs=1e-6)
    # each instance is built on its first solve: a warm step alone builds only its own
    assert solver._step_solver is not None and solver._cold_solver is None
    assert solver.build_seconds > 0
    cold = solver.solve(args())
    assert cold.w[0] == pytest.approx(1.0, abs=1e-6)
    assert solver._cold_solver is not None and solver._cold_solver is not solver._step_solver
    assert solver.options_with(WARM_STEP_OPTIONS)["ipopt.mu_init"] == 1e-5
    assert solver.options_with(WARM_STEP_OPTIONS)["ipopt.tol"] == solver.options["ipopt.tol"]
    diagnostic = IpoptSolver(nlp, Numerics(), {"mu_init": 0.1})
    assert diagnostic.options_with(WARM_STEP_OPTIONS)["ipopt.mu_init"] == 0.1


def test_a_primal_dual_start_at_an_optimum_is_accepted_without_the_hessian(monkeypatch):
    # the constrained Rosenbrock of the test below: from its optimum's primal-dual point the
    # test instance (no Hessian, no iteration) returns that point; from another one it fails
    # and the warm-start instance, built with the Hessian, solves from it
    import casadi as ca

    from awesopt.config import Numerics
    from awesopt.ocp import solver as solver_module
    from awesopt.ocp.solver import IpoptSolver, nlp_derivatives

    x, p = ca.SX.sym("x", 3), ca.SX.sym("p")
    nlp = {"x": x, "p": p, "f": (1 - x[0]) ** 2 + p * (x[1] - x[0] ** 2) ** 2 + x[2] ** 2,
           "g": ca.vertcat(x[0] ** 2 + x[1] ** 2 + ca.sin(x[2]), x[0] * x[1] * x[2])}
    args = lambda x0: dict(x0=x0, p=100.0, lbx=-5, ubx=5,  # noqa: E731
                           lbg=[-ca.inf, -1.0], ubg=[1.5, 1.0])
    made = []
    monkeypatch.setattr(solver_module, "nlp_derivatives",
                        lambda *a, **k: made.append(k.get("hessian", True)) or
                        nlp_derivatives(*a, **k))
    solver = IpoptSolver(nlp, Numerics())
    optimum = solver.solve(args([-1.2, 1.0, 0.5]))
    assert optimum.success and optimum.iterations > 10 and made == [True]
    made.clear()
    fresh = IpoptSolver(nlp, Numerics())
    again = fresh.solve(args(optimum.w), multipliers=(optimum.lam_x, optimum.lam_g))
    assert again.success and again.iterations == 0
    assert np.array_equal(again.w, optimum.w)
    assert made == [False] and fresh._warm_solver is None       # no Hessian made or used
    # away from the optimum: the test fails, the warm-start instance solves, with the Hessian
    moved = fresh.solve(args(optimum.w + 0.05), multipliers=(optimum.lam_x, optimum.lam_g))
    assert moved.success and moved.iterations > 0 and made == [False, True]
    assert fresh._warm_solver is not None
    assert moved.w == pytest.approx(optimum.w, abs=1e-6)


def test_the_shared_derivatives_give_casadis_own_iterates_to_the_bit(monkeypatch):
    # a constrained Rosenbrock with a parameter: IPOPT on the derivatives made once
    # (nlp_derivatives) takes the same iterates as an instance that made its own, to the last
    # bit; an IpoptSolver makes them once for all its instances
    import casadi as ca

    from awesopt.config import Numerics
    from awesopt.ocp import solver as solver_module
    from awesopt.ocp.solver import IpoptSolver, nlp_derivatives

    x, p = ca.SX.sym("x", 3), ca.SX.sym("p")
    nlp = {"x": x, "p": p, "f": (1 - x[0]) ** 2 + p * (x[1] - x[0] ** 2) ** 2 + x[2] ** 2,
           "g": ca.vertcat(x[0] ** 2 + x[1] ** 2 + ca.sin(x[2]), x[0] * x[1] * x[2])}
    args = dict(x0=[-1.2, 1.0, 0.5], p=100.0, lbx=-5, ubx=5, lbg=[-ca.inf, -1.0], ubg=[1.5, 1.0])
    options = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"}
    own = ca.nlpsol("own", "ipopt", nlp, options)(**args)
    shared = ca.nlpsol("shared", "ipopt", nlp, {**options, **nlp_derivatives(nlp)})(**args)
    for key in ("x", "lam_g", "lam_x", "f"):
        assert np.array_equal(np.asarray(own[key]), np.asarray(shared[key])), key
    # the first constraint is active: the optimum is off the unconstrained one at (1, 1, 0)
    assert float(shared["g"][0]) == pytest.approx(1.5, abs=1e-6)
    assert float(shared["x"][0]) == pytest.approx(0.911035, abs=1e-5)

    made = []
    monkeypatch.setattr(solver_module, "nlp_derivatives",
                        lambda *a, **k: made.append(1) or nlp_derivatives(*a, **k))
    solver = IpoptSolver(nlp, Numerics())
    cold, step = solver.solve(dict(args)), solver.solve(dict(args), step=True)
    assert cold.success and step.success and len(made) == 1
    assert solver._cold_solver is not solver._step_solver
