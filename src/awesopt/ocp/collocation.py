"""Radau direct collocation on a uniform mesh of the normalised time tau = t / T in [0, 1]."""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class RadauCollocation:
    """Radau IIA collocation of a given degree on ``intervals`` equal intervals of [0, 1].

    Each interval k has a start state X_k and states X_kj at the collocation points
    tau_j, j = 1..d (the last one at the interval end, so continuity reads X_{k+1} = X_kd).
    The state polynomial is the Lagrange interpolant through (0, X_k), (tau_j, X_kj).

    Attributes
    ----------
    degree : int
        Number of collocation points d per interval (order 2d - 1 at the mesh points).
    intervals : int
        Number of intervals N.
    points : ndarray, shape (d + 1,)
        0 followed by the Radau points in [0, 1] of one interval.
    derivative : ndarray, shape (d + 1, d + 1)
        ``derivative[r, j]``: derivative of the r-th Lagrange basis polynomial at point j, so
        dX/dtau at point j is sum_r derivative[r, j] X_r / h.
    quadrature : ndarray, shape (d + 1,)
        Weights of the interval integral: integral over the interval of f = h sum_j quadrature[j] f_j
        (quadrature[0] = 0 for Radau).
    """

    degree: int
    intervals: int
    points: np.ndarray = field(init=False, repr=False)
    derivative: np.ndarray = field(init=False, repr=False)
    quadrature: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        if not (isinstance(self.degree, int) and 1 <= self.degree <= 9):
            raise ValueError(f"degree = {self.degree!r}: allowed range is 1 to 9")
        if not (isinstance(self.intervals, int) and self.intervals >= 1):
            raise ValueError(f"intervals = {self.intervals!r}: must be a positive integer")
        tau = np.array([0.0] + list(ca.collocation_points(self.degree, "radau")))
        d = self.degree
        derivative = np.zeros((d + 1, d + 1))
        quadrature = np.zeros(d + 1)
        for r in range(d + 1):
            basis = np.poly1d([1.0])
            for s in range(d + 1):
                if s != r:
                    basis *= np.poly1d([1.0, -tau[s]]) / (tau[r] - tau[s])
            slope = np.polyder(basis)
            derivative[r, :] = slope(tau)
            quadrature[r] = np.polyint(basis)(1.0)
        object.__setattr__(self, "points", tau)
        object.__setattr__(self, "derivative", derivative)
        object.__setattr__(self, "quadrature", quadrature)

    @property
    def step(self) -> float:
        """Interval length h in normalised time."""
        return 1.0 / self.intervals

    @property
    def mesh(self) -> np.ndarray:
        """Start times of the intervals in normalised time, shape (N,)."""
        return np.arange(self.intervals) * self.step

    @property
    def collocation_times(self) -> np.ndarray:
        """Normalised times of all collocation points, shape (N, d), row k for interval k."""
        return self.mesh[:, None] + self.step * self.points[None, 1:]

    @property
    def weights(self) -> np.ndarray:
        """Quadrature weights of all collocation points over [0, 1], shape (N, d)."""
        return np.tile(self.step * self.quadrature[1:], (self.intervals, 1))

    def defects(self, start, states, rates):
        """Collocation equations of one interval.

        Parameters
        ----------
        start : (n, 1) casadi or array
            State at the interval start X_k.
        states : (n, d) casadi or array
            States at the collocation points X_k1 .. X_kd.
        rates : (n, d) casadi or array
            dX/dtau evaluated at those points (the dynamics, time-scaled).

        Returns
        -------
        (n, d) residuals, zero when the polynomial's slope matches the dynamics at every point.
        """
        nodes = ca.horzcat(start, states)
        return ca.mtimes(nodes, ca.DM(self.derivative[:, 1:])) / self.step - rates
