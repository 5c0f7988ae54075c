"""Compiled simulation kernel for discrete LTI models (pure arrays; numba).

For k = 0 … N−1::

    y[k]   = C x[k] + D u[k]
    x[k+1] = A x[k] + B u[k]

Three kernels, picked automatically:

* **modal** (default when A is diagonalisable with a well-conditioned
  eigenvector matrix T, cond(T) ≤ 1e5): in the real modal basis z = T⁻¹x the
  state matrix is block-diagonal (1×1 real poles, 2×2 rotation blocks for
  complex pairs), so the recursion costs O(n) per sample instead of O(n²);
  the projections B̃ u and C̃ z run as BLAS products on chunks of samples.
  Round-off grows with cond(T) · eps (≈ 1e-14 relative for typical models).
* **csr**: sparse state matrices (assembled chains, LPF closed loops with
  defective A — double integrators), cost = number of non-zero coefficients.
* **dense**: the exact x[k+1] = A x[k] + B u[k] loop, vectorised by LLVM.

Nothing of size N × nstates is allocated (chunks of samples are processed
in turn) unless states are requested.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np

from pyltpda._numba import FASTMATH

__all__ = ["simulate_arrays", "simulate_loop"]

_FAST = set(FASTMATH)  # see pyltpda._numba: nothing else keeps cold and warm processes equal


@numba.njit(cache=True, fastmath=_FAST)
def _dense_kernel(A, B, C, D, U, x0, state_idx, Y, X):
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
def _csr_kernel(Ap, Ai, Ax, Bp, Bi, Bx, Cp, Ci, Cx, Dp, Di, Dx, U, x0, state_idx, Y, X):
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


@numba.njit(cache=True, fastmath=_FAST)
def _modal_kernel(d, sup, sub, W, z0, Z):
    """z[k+1] = Λ z[k] + w[k] with Λ tridiagonal (diag d, super sup, sub sub); Z[k] = z[k]."""
    n = d.shape[0]
    z = z0.copy()
    for k in range(W.shape[0]):
        zp = 0.0
        for i in range(n):
            zi = z[i]
            Z[k, i] = zi
            s = d[i] * zi + W[k, i] + sub[i] * zp
            if i + 1 < n:
                s += sup[i] * z[i + 1]
            zp = zi
            z[i] = s
    return z


#: Largest condition number of the eigenvector matrix for which the modal kernel is used.
MODAL_MAX_COND = 1e5


def real_modal_form(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """(T, d, sup, sub) with A = T Λ T⁻¹, Λ real tridiagonal-by-blocks; None when ill-conditioned.

    A complex pair a ± ib with eigenvector vr ± i vi contributes the columns
    [vr, vi] and the block [[a, b], [−b, a]].
    """
    from scipy import linalg

    n = A.shape[0]
    if n == 0:
        return None
    try:
        w, V = linalg.eig(A)
    except (linalg.LinAlgError, ValueError):
        return None
    if not (np.all(np.isfinite(w)) and np.all(np.isfinite(V))):
        return None
    T = np.zeros((n, n))
    d, sup, sub = np.zeros(n), np.zeros(n), np.zeros(n)
    used = np.zeros(n, dtype=bool)
    col = 0
    scale = max(float(np.max(np.abs(w))), 1e-300)
    for k in range(n):
        if used[k]:
            continue
        if abs(w[k].imag) <= 1e-13 * scale:
            T[:, col] = V[:, k].real
            d[col] = w[k].real
            used[k] = True
            col += 1
            continue
        cost = np.abs(w - np.conj(w[k]))
        cost[used] = np.inf
        cost[k] = np.inf
        j = int(np.argmin(cost))
        if not np.isfinite(cost[j]) or cost[j] > 1e-8 * scale or col + 1 >= n:
            return None
        used[k] = used[j] = True
        kk = k if w[k].imag > 0 else j
        lam, v = w[kk], V[:, kk]
        T[:, col], T[:, col + 1] = v.real, v.imag
        d[col] = d[col + 1] = lam.real
        sup[col], sub[col + 1] = lam.imag, -lam.imag
        col += 2
    if col != n:
        return None
    cond = np.linalg.cond(T)
    if not np.isfinite(cond) or cond > MODAL_MAX_COND:
        return None
    return T, d, sup, sub


def _simulate_modal(form, B, C, D, U, x0, idx, chunk, bar=None):
    T, d, sup, sub = form
    Tinv = np.linalg.inv(T)
    BtT = np.ascontiguousarray((Tinv @ B).T)
    CtT = np.ascontiguousarray((C @ T).T)
    DT = np.ascontiguousarray(D.T)
    TsT = np.ascontiguousarray(T[idx, :].T)
    N = U.shape[0]
    Y = np.empty((N, C.shape[0]))
    X = np.empty((N, idx.size))
    z = Tinv @ x0
    Z = np.empty((min(chunk, N), T.shape[0]))
    for start in range(0, N, chunk):
        stop = min(N, start + chunk)
        Uc = U[start:stop]
        Zc = Z[:stop - start]
        z = _modal_kernel(d, sup, sub, np.ascontiguousarray(Uc @ BtT), z, Zc)
        if Y.shape[1]:
            np.matmul(Zc, CtT, out=Y[start:stop])
            if DT.size:
                Y[start:stop] += Uc @ DT
        if idx.size:
            np.matmul(Zc, TsT, out=X[start:stop])
        if bar is not None:
            bar.update(stop - start)
    return Y, X, T @ z


def _csr(M: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rows, cols = np.nonzero(M)
    indptr = np.zeros(M.shape[0] + 1, dtype=np.int64)
    np.add.at(indptr, rows + 1, 1)
    np.cumsum(indptr, out=indptr)
    return indptr, cols.astype(np.int64), np.ascontiguousarray(M[rows, cols], dtype=np.float64)


def simulate_arrays(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, U: np.ndarray,
                    x0: np.ndarray, state_idx: np.ndarray, *, chunk: int = 1 << 16,
                    method: str = "auto", bar: Any = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run the recursion; returns (Y (N, p), X (N, len(state_idx)), final state x[N]).

    ``U`` is (N, m).  ``method``: ``"auto"`` (modal when well-conditioned and
    n ≥ 4, else CSR when A is less than 25 % filled and larger than 16 × 16,
    else dense), ``"modal"``, ``"csr"`` or ``"dense"``.  ``bar``: a progress bar
    advanced by the samples done.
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
    if method not in ("auto", "modal", "csr", "dense"):
        raise ValueError(f"method={method!r}")
    if method in ("auto", "modal") and (n >= 4 or method == "modal") and N:
        form = real_modal_form(A)
        if form is not None:
            return _simulate_modal(form, B, C, D, U, x, idx, min(chunk, 8192), bar)
        if method == "modal":
            raise ValueError("the state matrix is not diagonalisable with a well-conditioned basis")
    sparse = method == "csr" or (method == "auto" and n > 16 and np.count_nonzero(A) < 0.25 * n * n)
    if sparse:
        mats = (*_csr(A), *_csr(B), *_csr(C), *_csr(D))
    for start in range(0, N, chunk):
        stop = min(N, start + chunk)
        if sparse:
            x = _csr_kernel(*mats, U[start:stop], x, idx, Y[start:stop], X[start:stop])
        else:
            x = _dense_kernel(A, B, C, D, U[start:stop], x, idx, Y[start:stop], X[start:stop])
        if bar is not None:
            bar.update(stop - start)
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
