"""Compiled recursions of the noise generators and whiteners (pure arrays; numba).

For k = 0 … N−1 (one row of ``w`` and ``y`` per sample)::

    y[k]   = C s + D w[k]
    s      ← A s + B w[k]

``run_dense`` takes any A; ``run_tridiag`` takes A as its three diagonals,
which covers the real modal form (1×1 blocks for real poles, 2×2 blocks
``[[a, −b], [b, a]]`` for complex pairs) at Om(n) per sample.

No fast-math and no parallel loops: every sum is evaluated in the same order
on every run, so results are bit-identical whatever the thread count or the
state of numba's cache.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["run", "run_dense", "run_tridiag"]


@numba.njit(cache=True)
def run_dense(A, B, C, D, s, w, y):
    n = A.shape[0]
    m = B.shape[1]
    p = C.shape[0]
    sn = np.empty(n)
    for k in range(w.shape[0]):
        for i in range(p):
            acc = 0.0
            for j in range(n):
                acc += C[i, j] * s[j]
            for j in range(m):
                acc += D[i, j] * w[k, j]
            y[k, i] = acc
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += A[i, j] * s[j]
            for j in range(m):
                acc += B[i, j] * w[k, j]
            sn[i] = acc
        for i in range(n):
            s[i] = sn[i]


@numba.njit(cache=True)
def run_tridiag(lower, diag, upper, B, C, D, s, w, y):
    # A[i, i−1] = lower[i], A[i, i] = diag[i], A[i, i+1] = upper[i]
    n = diag.shape[0]
    m = B.shape[1]
    p = C.shape[0]
    sn = np.empty(n)
    for k in range(w.shape[0]):
        for i in range(p):
            acc = 0.0
            for j in range(n):
                acc += C[i, j] * s[j]
            for j in range(m):
                acc += D[i, j] * w[k, j]
            y[k, i] = acc
        for i in range(n):
            acc = diag[i] * s[i]
            if i > 0:
                acc += lower[i] * s[i - 1]
            if i < n - 1:
                acc += upper[i] * s[i + 1]
            for j in range(m):
                acc += B[i, j] * w[k, j]
            sn[i] = acc
        for i in range(n):
            s[i] = sn[i]


def tridiagonal(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The three diagonals of A if A is tridiagonal, else None."""
    n = A.shape[0]
    if n and np.count_nonzero(np.triu(A, 2)) == 0 and np.count_nonzero(np.tril(A, -2)) == 0:
        lower = np.zeros(n)
        upper = np.zeros(n)
        lower[1:] = np.diag(A, -1)
        upper[:-1] = np.diag(A, 1)
        return lower, np.ascontiguousarray(np.diag(A)), upper
    return None


def run(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, s: np.ndarray, w: np.ndarray,
        y: np.ndarray) -> None:
    """One chunk of the recursion; ``s`` (float64, contiguous) is updated in place."""
    tri = tridiagonal(A)
    if tri is not None:
        run_tridiag(tri[0], tri[1], tri[2], B, C, D, s, w, y)
    else:
        run_dense(A, B, C, D, s, w, y)


@numba.njit(cache=True)
def kalman_whiten(A, B, C, D, P, x, out, tol):
    """Normalised innovations of x (N, p) under the model (A, B, C, D) started from N(0, P).

    Runs the time-varying Kalman predictor until the innovation covariance
    reaches its steady state (relative change < tol); returns (samples done,
    predicted state, steady innovation factor L (p×p, lower), gain K).
    """
    n = A.shape[0]
    p = C.shape[0]
    s = np.zeros(n)
    S = P.copy()
    N = x.shape[0]
    L = np.zeros((p, p))
    K = np.zeros((n, p))
    prev = np.zeros((p, p))
    k = 0
    while k < N:
        # innovation covariance Om = C S C' + D D', cross term G = A S C' + B D'
        SC = S @ C.T
        Om = C @ SC + D @ D.T
        G = A @ SC + B @ D.T
        # Cholesky of Om
        L[:, :] = 0.0
        for i in range(p):
            for j in range(i + 1):
                acc = Om[i, j]
                for q in range(j):
                    acc -= L[i, q] * L[j, q]
                if i == j:
                    L[i, i] = np.sqrt(acc)
                else:
                    L[i, j] = acc / L[j, j]
        Oi = np.linalg.inv(Om)
        K[:, :] = G @ Oi
        e = x[k] - C @ s
        # out = L^-1 e (forward substitution)
        for i in range(p):
            acc = e[i]
            for q in range(i):
                acc -= L[i, q] * out[k, q]
            out[k, i] = acc / L[i, i]
        s = A @ s + K @ e
        S = A @ S @ A.T + B @ B.T - K @ Om @ K.T
        S = 0.5 * (S + S.T)
        k += 1
        change = 0.0
        for i in range(p):
            for j in range(p):
                d = abs(Om[i, j] - prev[i, j])
                if d > change:
                    change = d
        scale = 0.0
        for i in range(p):
            if Om[i, i] > scale:
                scale = Om[i, i]
        prev[:, :] = Om
        if change <= tol * scale:
            break
    return k, s, L, K
