import casadi as ca
import numpy as np
import pytest

from awesopt.ocp.collocation import RadauCollocation


def solve_lq(degree, intervals):
    """min int_0^1 (x^2 + u^2) dt, dx/dt = u, x(0) = 1. Optimum: x = cosh(1 - t) / cosh(1),
    cost tanh(1) (Pontryagin: dlambda/dt = -2x, u = -lambda / 2, lambda(1) = 0)."""
    col = RadauCollocation(degree, intervals)
    d = degree
    X = ca.SX.sym("X", 1, intervals + 1)
    XC = ca.SX.sym("XC", 1, intervals * d)
    UC = ca.SX.sym("UC", 1, intervals * d)
    g, cost = [X[0] - 1.0], 0
    for k in range(intervals):
        xc, uc = XC[:, k * d:(k + 1) * d], UC[:, k * d:(k + 1) * d]
        g.append(ca.vec(col.defects(X[:, k], xc, uc)))
        g.append(X[:, k + 1] - xc[:, -1])
        cost += ca.dot(ca.DM(col.weights[k]), ca.vec(xc**2 + uc**2))
    w = ca.veccat(X, XC, UC)
    solver = ca.nlpsol("s", "ipopt", {"x": w, "f": cost, "g": ca.vertcat(*g)},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-14})
    sol = solver(x0=0, lbg=0, ubg=0)
    return float(sol["f"]), float(sol["x"][intervals])


def test_radau_matrices():
    col = RadauCollocation(3, 10)
    assert col.points[-1] == pytest.approx(1.0)
    assert col.quadrature.sum() == pytest.approx(1.0)
    assert col.quadrature[0] == pytest.approx(0.0, abs=1e-12)
    # the derivative of a constant is zero; of tau it is one
    np.testing.assert_allclose(np.ones(4) @ col.derivative, 0.0, atol=1e-12)
    np.testing.assert_allclose(col.points @ col.derivative, 1.0, atol=1e-12)
    # Radau quadrature with d points is exact up to degree 2d - 2 = 4, not beyond
    assert col.quadrature @ col.points**4 == pytest.approx(1 / 5, rel=1e-12)
    assert col.quadrature @ col.points**5 != pytest.approx(1 / 6, rel=1e-6)


@pytest.mark.parametrize("degree, error_at_4", [(2, 2e-4), (3, 1e-7)])
def test_known_optimum_converges_with_the_collocation_order(degree, error_at_4):
    exact_cost, exact_end = np.tanh(1.0), 1.0 / np.cosh(1.0)
    errors = []
    for n in (2, 4):
        cost, end = solve_lq(degree, n)
        errors.append(max(abs(cost - exact_cost), abs(end - exact_end)))
    # Radau IIA is of order 2d - 1 at the mesh points: halving h divides the error by 2^(2d-1)
    rate = np.log2(errors[0] / errors[1])
    assert rate > 2 * degree - 1 - 0.5
    assert errors[1] < error_at_4  # measured: 1.2e-4 (d = 2) and 7.8e-8 (d = 3) at N = 4


def test_rejects_bad_sizes():
    with pytest.raises(ValueError, match="degree = 0"):
        RadauCollocation(0, 10)
