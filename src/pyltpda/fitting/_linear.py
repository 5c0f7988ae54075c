"""Weighted linear least squares and straight lines with errors in both variables (pure arrays)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from pyltpda.errors import ParameterError

__all__ = ["LinearFit", "polyvander", "wls", "york"]


class LinearFit(NamedTuple):
    coef: np.ndarray        # (p,) or (p, K) for K right-hand sides
    cov: np.ndarray         # (p, p): (Xᵀ W X)⁻¹, unscaled
    chi2: np.ndarray | float  # Σ w² r² per right-hand side
    dof: int
    yfit: np.ndarray


def wls(X: np.ndarray, y: np.ndarray, w: np.ndarray | None = None, *, rcond: float | None = None
        ) -> LinearFit:
    """Least squares of ``y ≈ X c`` with weights ``w = 1/σ`` (None: all 1).

    ``y`` may hold several right-hand sides as columns (the same design and
    weights).  Columns of the weighted design are scaled to unit norm before
    the SVD solve (as :func:`numpy.polyfit` does) for conditioning; the
    covariance is ``(Xᵀ W² X)⁻¹`` (scale it by χ²/dof when the weights are
    only relative).  Singular designs (a parameter the data cannot constrain)
    are a :class:`ParameterError`.
    """
    X = np.asarray(X, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    n, p = X.shape
    if y.shape[0] != n:
        raise ParameterError(f"the design has {n} rows but y has {y.shape[0]} values")
    if n < p:
        raise ParameterError(f"{n} data points cannot determine {p} parameters")
    if w is None:
        Xw, yw = X, y
    else:
        w = np.asarray(w, dtype=np.float64)
        Xw = X * w[:, None]
        yw = y * (w[:, None] if y.ndim == 2 else w)
    scale = np.sqrt(np.sum(Xw * Xw, axis=0))
    if np.any(scale == 0):
        raise ParameterError(f"design column(s) {np.flatnonzero(scale == 0).tolist()} are all zero: "
                             "those parameters are not constrained by the data")
    Xs = Xw / scale
    if rcond is None:
        rcond = n * np.finfo(np.float64).eps
    U, s, Vt = np.linalg.svd(Xs, full_matrices=False)
    if s[-1] <= rcond * s[0]:
        raise ParameterError(f"the design matrix is singular (condition number {s[0] / s[-1]:.3g}): "
                             "the parameters are degenerate")
    coef_s = Vt.T @ ((U.T @ yw) / (s[:, None] if yw.ndim == 2 else s))
    coef = coef_s / (scale[:, None] if coef_s.ndim == 2 else scale)
    Vs = Vt.T / s
    cov = (Vs @ Vs.T) / np.outer(scale, scale)
    yfit = X @ coef
    r = yw - Xw @ coef
    chi2 = np.sum(r * r, axis=0)
    return LinearFit(coef, cov, chi2 if np.ndim(chi2) else float(chi2), n - p, yfit)


def polyvander(x: np.ndarray, order: int) -> np.ndarray:
    """Columns 1, x, x², …, x^order."""
    return np.vander(np.asarray(x, dtype=np.float64), order + 1, increasing=True)


def york(x: np.ndarray, y: np.ndarray, sx: np.ndarray, sy: np.ndarray, *, tol: float = 1e-15,
         maxiter: int = 200) -> tuple[np.ndarray, np.ndarray, float]:
    """Straight line y = a + b x with uncertainties in x and y (York et al. 2004, uncorrelated).

    Returns ``([a, b], cov, chi2)``; chi2 = Σ (y − a − b x)² / (σy² + b² σx²).
    York, Evensen, Martínez, De Basabe Delgado, Am. J. Phys. 72 (2004) 367.
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    wx = 1.0 / np.asarray(sx, float) ** 2
    wy = 1.0 / np.asarray(sy, float) ** 2
    # start from the y-weighted fit
    b = float(wls(np.column_stack([np.ones_like(x), x]), y, np.sqrt(wy)).coef[1])
    for _ in range(maxiter):
        W = wx * wy / (wx + b * b * wy)
        xbar = np.sum(W * x) / np.sum(W)
        ybar = np.sum(W * y) / np.sum(W)
        U, V = x - xbar, y - ybar
        beta = W * (U / wy + b * V / wx)
        b_new = float(np.sum(W * beta * V) / np.sum(W * beta * U))
        done = abs(b_new - b) <= tol * max(abs(b_new), 1e-300)
        b = b_new
        if done:
            break
    W = wx * wy / (wx + b * b * wy)
    xbar = np.sum(W * x) / np.sum(W)
    ybar = np.sum(W * y) / np.sum(W)
    U, V = x - xbar, y - ybar
    beta = W * (U / wy + b * V / wx)
    a = ybar - b * xbar
    xadj = xbar + beta
    xm = np.sum(W * xadj) / np.sum(W)
    u = xadj - xm
    var_b = 1.0 / np.sum(W * u * u)
    var_a = 1.0 / np.sum(W) + xm * xm * var_b
    cov = np.array([[var_a, -xm * var_b], [-xm * var_b, var_b]])
    chi2 = float(np.sum((y - a - b * x) ** 2 / (1.0 / wy + b * b / wx)))
    return np.array([a, b]), cov, chi2
