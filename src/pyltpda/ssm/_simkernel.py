"""Compiled simulation kernel for discrete LTI models (pure arrays; numba).

For k = 0 … N−1::

    y[k]   = C x[k] + D u[k]
    x[k+1] = A x[k] + B u[k]

Inputs, outputs and kept states are streamed in one pass: nothing of size
N × nstates is allocated unless states are requested.  Dense matrices use a
row-reduction loop that LLVM vectorises; sparse state matrices (assembled
chains, LPF closed loops) use a CSR loop whose cost is the number of
non-zero coefficients.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["simulate_arrays", "simulate_loop"]

_FAST = {"nsz", "arcp", "contract", "reassoc"}


@numba.njit(cache=True, fastmath=_FAST)
def _dense_kernel(A, B, C, D, U, x0, state_idx, Y, X):  # pragma: no cover - compiled
    n = A.shape[0]
    m = B.shape[1]
    p = C.shape[0]
    ns = state_idx.shape[0]
    x = x0.copy()
    xn = np.empty(n)
    for k in range(U.shape[0]):
        for i in range(p):
            s = 0.0
            for j in range(n):
                s += C[i, j] * x[j]
            for j in range(m):
                s += D[i, j] * U[k, j]
            Y[k, i] = s
        for i in range(ns):
            X[k, i] = x[state_idx[i]]
        for i in range(n):
            s = 0.0
            for j in range(n):
                s += A[i, j] * x[j]
            for j in range(m):
                s += B[i, j] * U[k, j]
            xn[i] = s
        x, xn = xn, x
    return x


@numba.njit(cache=True, fastmath=_FAST)
def _csr_kernel(Ap, Ai, Ax, Bp, Bi, Bx, Cp, Ci, Cx, Dp, Di, Dx, U, x0, state_idx, Y, X):  # pragma: no cover
    n = x0.shape[0]
    p = Y.shape[1]
    ns = state_idx.shape[0]
    x = x0.copy()
    xn = np.empty(n)
    for k in range(U.shape[0]):
        for i in range(p):
            s = 0.0
            for q in range(Cp[i], Cp[i + 1]):
                s += Cx[q] * x[Ci[q]]
            for q in range(Dp[i], Dp[i + 1]):
                s += Dx[q] * U[k, Di[q]]
            Y[k, i] = s
        for i in range(ns):
            X[k, i] = x[state_idx[i]]
        for i in range(n):
            s = 0.0
            for q in range(Ap[i], Ap[i + 1]):
                s += Ax[q] * x[Ai[q]]
            for q in range(Bp[i], Bp[i + 1]):
                s += Bx[q] * U[k, Bi[q]]
            xn[i] = s
        x, xn = xn, x
    return x


def _csr(M: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rows, cols = np.nonzero(M)
    indptr = np.zeros(M.shape[0] + 1, dtype=np.int64)
    np.add.at(indptr, rows + 1, 1)
    np.cumsum(indptr, out=indptr)
    return indptr, cols.astype(np.int64), np.ascontiguousarray(M[rows, cols], dtype=np.float64)


def simulate_arrays(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, U: np.ndarray,
                    x0: np.ndarray, state_idx: np.ndarray, *, chunk: int = 1 << 16,
                    sparse: bool | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run the recursion; returns (Y (N, p), X (N, len(state_idx)), final state x[N]).

    ``U`` is (N, m), C-ordered.  ``sparse=None`` picks the CSR kernel when A
    is less than 25 % filled and larger than 16 × 16.
    """
    A = np.ascontiguousarray(A, dtype=np.float64)
    B = np.ascontiguousarray(B, dtype=np.float64)
    C = np.ascontiguousarray(C, dtype=np.float64)
    D = np.ascontiguousarray(D, dtype=np.float64)
    U = np.ascontiguousarray(U, dtype=np.float64)
    x = np.array(x0, dtype=np.float64)
    idx = np.ascontiguousarray(state_idx, dtype=np.int64)
    N = U.shape[0]
    n, p = A.shape[0], C.shape[0]
    Y = np.empty((N, p))
    X = np.empty((N, idx.size))
    if sparse is None:
        sparse = n > 16 and np.count_nonzero(A) < 0.25 * n * n
    if sparse:
        mats = (*_csr(A), *_csr(B), *_csr(C), *_csr(D))
    for start in range(0, N, chunk):
        stop = min(N, start + chunk)
        if sparse:
            x = _csr_kernel(*mats, U[start:stop], x, idx, Y[start:stop], X[start:stop])
        else:
            x = _dense_kernel(A, B, C, D, U[start:stop], x, idx, Y[start:stop], X[start:stop])
    return Y, X, x


def simulate_loop(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, U: np.ndarray,
                  x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The plain numpy reference loop (used by tests and the benchmark)."""
    x = np.array(x0, dtype=np.float64)
    Y = np.empty((U.shape[0], C.shape[0]))
    for k in range(U.shape[0]):
        Y[k] = C @ x + D @ U[k]
        x = A @ x + B @ U[k]
    return Y, x
