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
* **dense**: the exact x[k+1] = A x[k] + w[k] recursion, compiled and vectorised over the
  states, with the projections w = B u and y = C x + D u as BLAS products on chunks.

Nothing of size N × nstates is allocated (chunks of samples are processed
in turn) unless states are requested, and :func:`simulate_stream` takes its
inputs chunk by chunk, so that only the outputs are of length N.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba
import numpy as np

from pyltpda._numba import FASTMATH

__all__ = ["simulate_arrays", "simulate_loop", "simulate_stream"]

_FAST = set(FASTMATH)  # see pyltpda._numba: nothing else keeps cold and warm processes equal


@numba.njit(cache=True, fastmath=_FAST)
def _dense_states(A, W, x0, X):
    """X[k] = x[k]; x[k+1] = A x[k] + W[k] (W = U Bᵀ); A padded with zeros to a multiple of 4
    states (whole vectors).  Two rows at a time: two independent sums share each x[j] load."""
    n = A.shape[0]
    x = x0.copy()
    xn = np.empty(n)
    for k in range(W.shape[0]):
        for i in range(n):
            X[k, i] = x[i]
        for i in range(0, n, 2):
            s0 = W[k, i]
            s1 = W[k, i + 1]
            for j in range(n):
                xj = x[j]
                s0 += A[i, j] * xj
                s1 += A[i + 1, j] * xj
            xn[i] = s0
            xn[i + 1] = s1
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


def _csr(M: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rows, cols = np.nonzero(M)
    indptr = np.zeros(M.shape[0] + 1, dtype=np.int64)
    np.add.at(indptr, rows + 1, 1)
    np.cumsum(indptr, out=indptr)
    return indptr, cols.astype(np.int64), np.ascontiguousarray(M[rows, cols], dtype=np.float64)


def _padded(n: int) -> int:
    return -(-n // 4) * 4  # whole AVX2 vectors of doubles


def simulate_stream(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray,
                    inputs: Callable[[int, int], np.ndarray], N: int, x0: np.ndarray,
                    state_idx: np.ndarray, *, chunk: int = 1 << 12, method: str = "auto",
                    bar: Any = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run the recursion on inputs made chunk by chunk; returns (Yᵀ (p, N), Xᵀ (len(state_idx),
    N), final state x[N]).

    ``inputs(start, stop)`` returns the inputs of samples start…stop−1, shape (stop − start, m):
    only one chunk of them exists at a time (a long noise simulation never holds N × m noise
    samples).  The outputs are returned one row per port (the layout of the series made from
    them).  ``method``: ``"auto"`` (modal when well-conditioned and n ≥ 4, else CSR when A is
    less than 25 % filled and larger than 16 × 16, else dense), ``"modal"``, ``"csr"`` or
    ``"dense"``.  ``bar``: a progress bar advanced by the samples done.
    """
    A = np.ascontiguousarray(A, dtype=np.float64)
    B = np.ascontiguousarray(B, dtype=np.float64)
    C = np.ascontiguousarray(C, dtype=np.float64)
    D = np.ascontiguousarray(D, dtype=np.float64)
    x = np.array(x0, dtype=np.float64)
    idx = np.ascontiguousarray(state_idx, dtype=np.int64)
    p = C.shape[0]
    Yt = np.empty((p, N))
    Xt = np.empty((idx.size, N))
    if method not in ("auto", "modal", "csr", "dense"):
        raise ValueError(f"method={method!r}")
    step = _chunk_runner(A, B, C, D, x, idx, method, N)
    for start in range(0, N, chunk):
        stop = min(N, start + chunk)
        Yc, Xc = step(np.ascontiguousarray(inputs(start, stop), dtype=np.float64))
        Yt[:, start:stop] = Yc.T
        Xt[:, start:stop] = Xc.T
        if bar is not None:
            bar.update(stop - start)
    return Yt, Xt, step(None)[0]


def _chunk_runner(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, x: np.ndarray,
                  idx: np.ndarray, method: str, N: int) -> Callable[[np.ndarray | None], Any]:
    """``step(Uc) -> (Yc, Xc)`` for consecutive chunks of inputs; ``step(None)`` → (x_final,)."""
    n, p = A.shape[0], C.shape[0]
    state = {"x": x}
    if method in ("auto", "modal") and (n >= 4 or method == "modal") and N:
        form = real_modal_form(A)
        if form is not None:
            T, d, sup, sub = form
            Tinv = np.linalg.inv(T)
            BtT = np.ascontiguousarray((Tinv @ B).T)
            CtT = np.ascontiguousarray((C @ T).T)
            DT = np.ascontiguousarray(D.T)
            TsT = np.ascontiguousarray(T[idx, :].T)
            state["z"] = Tinv @ x

            def modal(Uc: np.ndarray | None) -> Any:
                if Uc is None:
                    return (T @ state["z"],)
                Zc = np.empty((Uc.shape[0], n))
                state["z"] = _modal_kernel(d, sup, sub, np.ascontiguousarray(Uc @ BtT), state["z"], Zc)
                Yc = Zc @ CtT
                if DT.size and p:
                    Yc += Uc @ DT
                return Yc, Zc @ TsT

            return modal
        if method == "modal":
            raise ValueError("the state matrix is not diagonalisable with a well-conditioned basis")
    sparse = method == "csr" or (method == "auto" and n > 16 and np.count_nonzero(A) < 0.25 * n * n)
    if sparse:
        mats = (*_csr(A), *_csr(B), *_csr(C), *_csr(D))

        def csr(Uc: np.ndarray | None) -> Any:
            if Uc is None:
                return (state["x"],)
            Yc = np.empty((Uc.shape[0], p))
            Xc = np.empty((Uc.shape[0], idx.size))
            state["x"] = _csr_kernel(*mats, Uc, state["x"], idx, Yc, Xc)
            return Yc, Xc

        return csr
    # dense: W = U Bᵀ and Y = X Cᵀ + U Dᵀ as matrix products, the recursion compiled
    n4 = _padded(n)
    Ap = np.zeros((n4, n4))
    Ap[:n, :n] = A
    BtP = np.zeros((B.shape[1], n4))
    BtP[:, :n] = B.T
    CtT = np.ascontiguousarray(C.T)
    DT = np.ascontiguousarray(D.T)
    xp = np.zeros(n4)
    xp[:n] = x
    state["x"] = xp

    def dense(Uc: np.ndarray | None) -> Any:
        if Uc is None:
            return (state["x"][:n].copy(),)
        W = Uc @ BtP if BtP.shape[0] else np.zeros((Uc.shape[0], n4))
        Xc = np.empty((Uc.shape[0], n4))
        state["x"] = _dense_states(Ap, W, state["x"], Xc)
        Yc = Xc[:, :n] @ CtT if n else np.zeros((Uc.shape[0], p))
        if DT.size and p:
            Yc += Uc @ DT
        return Yc, Xc[:, idx]

    return dense


def simulate_arrays(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, U: np.ndarray,
                    x0: np.ndarray, state_idx: np.ndarray, *, chunk: int = 1 << 12,
                    method: str = "auto", bar: Any = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run the recursion on given inputs ``U`` (N, m); returns (Y (N, p), X (N,
    len(state_idx)), final state x[N]).  See :func:`simulate_stream` for ``method``."""
    U = np.ascontiguousarray(U, dtype=np.float64)
    Yt, Xt, x = simulate_stream(A, B, C, D, lambda a, b: U[a:b], U.shape[0], x0, state_idx,
                                chunk=chunk, method=method, bar=bar)
    return Yt.T, Xt.T, x


def simulate_loop(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, U: np.ndarray,
                  x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The plain numpy reference loop (used by tests and the benchmark)."""
    x = np.array(x0, dtype=np.float64)
    Y = np.empty((U.shape[0], C.shape[0]))
    for k in range(U.shape[0]):
        Y[k] = C @ x + D @ U[k]
        x = A @ x + B @ U[k]
    return Y, x
