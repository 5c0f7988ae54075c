"""Filter design of the noise generators and whiteners (pure arrays).

A spectral factor sampled on the uniform grid of :mod:`pyltpda.noise._factor`
is fitted, at a few hundred log-spaced bins, by a stable rational filter
``H(z) = D + Σ R_k/(z − p_k)`` (vector fitting in z, with common poles for
the responses driven by one input), then realised in real modal state-space
form (a :class:`~pyltpda.noise._system.NoiseSystem`).

One channel uses the project's vector fitting (:mod:`pyltpda.fitting._vf`)
as is; several responses with common poles use the same relocation step,
stacked over the responses (Gustavsen's multi-response form).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pyltpda.errors import ConvergenceError
from pyltpda.fitting import _vf
from pyltpda.noise._system import NoiseSystem

__all__ = ["FIT_POINTS", "fit_columns", "fit_indices", "inverse_parts", "min_phase_zeros", "modal_system"]

#: Number of log-spaced bins a factor is fitted at.
FIT_POINTS = 800


def fit_indices(nbins: int, npts: int = FIT_POINTS) -> np.ndarray:
    """DC and about ``npts`` log-spaced bins of 1 … nbins−1 (unique, increasing)."""
    idx = np.unique(np.round(np.logspace(0, np.log10(nbins - 1), npts)).astype(np.int64))
    return np.concatenate([[0], idx])


def _relocate_multi(x: np.ndarray, H: np.ndarray, W: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """One pole relocation with common poles for the columns of H (nf, R), weights W (nf, R)."""
    nf, R = H.shape
    n = len(poles)
    phi = _vf._basis(x, poles)
    rows = []
    ncols = R * (n + 1) + n + 1
    for r in range(R):
        block = np.zeros((nf, ncols), dtype=complex)
        block[:, r * (n + 1): r * (n + 1) + n] = phi
        block[:, r * (n + 1) + n] = 1.0
        block[:, R * (n + 1): R * (n + 1) + n] = -H[:, r:r + 1] * phi
        block[:, -1] = -H[:, r]
        rows.append(block * W[:, r:r + 1])
    a = np.vstack(rows)
    ar = np.vstack([a.real, a.imag])
    scale = float(np.linalg.norm(W * H)) / (nf * R)
    extra = np.zeros(ncols)
    extra[-n - 1:-1] = np.real(phi.sum(axis=0)) * scale
    extra[-1] = nf * scale
    ar = np.vstack([ar, extra])
    br = np.zeros(ar.shape[0])
    br[-1] = nf * scale
    cs = np.linalg.norm(ar, axis=0)
    cs[cs == 0] = 1.0
    sol, *_ = np.linalg.lstsq(ar / cs, br, rcond=None)
    sol = sol / cs
    ctil, dtil = sol[-n - 1:-1], sol[-1]
    if abs(dtil) < 1e-18:
        dtil = 1e-18 if dtil >= 0 else -1e-18
    amat = np.zeros((n, n))
    bvec = np.zeros(n)
    i = 0
    while i < n:
        p = poles[i]
        if p.imag == 0:
            amat[i, i] = p.real
            bvec[i] = 1.0
            i += 1
        else:
            amat[i:i + 2, i:i + 2] = [[p.real, p.imag], [-p.imag, p.real]]
            bvec[i] = 2.0
            i += 2
    return np.linalg.eigvals(amat - np.outer(bvec, ctil) / dtil)


def _identify_multi(x: np.ndarray, H: np.ndarray, W: np.ndarray,
                    poles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Residues (R, n) and direct terms (R,) of each column with the poles fixed."""
    R = H.shape[1]
    res = np.empty((R, len(poles)), dtype=complex)
    direct = np.empty(R)
    for r in range(R):
        res[r], direct[r] = _vf._identify(x, H[:, r], W[:, r], poles, True)
    return res, direct


def _evaluate(x: np.ndarray, res: np.ndarray, poles: np.ndarray, direct: np.ndarray) -> np.ndarray:
    return np.stack([_vf.evaluate(x, res[r], poles, direct[r]) for r in range(res.shape[0])], axis=1)


def _fit_one_order(x: np.ndarray, H: np.ndarray, W: np.ndarray, f: np.ndarray, fs: float, n: int,
                   n_iter: int) -> dict[str, Any]:
    fpos = f[f > 0]
    poles = _vf.initial_poles(n, float(fpos.min()), 0.499 * fs, "z", fs)
    iterations = 0
    for _ in range(n_iter):
        iterations += 1
        new = _vf._sort_poles(_vf._stabilise(_relocate_multi(x, H, W, poles), "z"), tol=1e-10)
        change = (np.max(np.abs(new - poles) / np.maximum(np.abs(new), 1e-300))
                  if new.shape == poles.shape else np.inf)
        poles = new
        if change < 1e-13:
            break
    res, direct = _identify_multi(x, H, W, poles)
    fit = _evaluate(x, res, poles, direct)
    rel = np.sqrt(np.sum(np.abs(W * (H - fit)) ** 2, axis=0) / np.maximum(np.sum(np.abs(W * H) ** 2, axis=0),
                                                                            1e-300))
    return {"poles": poles, "residues": res, "direct": direct, "fit": fit, "relerr": float(rel.max()),
            "mse": float(np.mean(np.abs(W * (H - fit)) ** 2)), "order": n, "iterations": iterations}


def fit_columns(f: np.ndarray, H: np.ndarray, W: np.ndarray, fs: float, *, min_order: int, max_order: int,
                fittol: float, msevartol: float, n_iter: int) -> dict[str, Any]:
    """Fit the R responses H (nf, R) of one input with common stable poles.

    Orders ``min_order …`` are tried until the weighted relative rms error of
    every response is <= ``fittol``, or the MSE stalls (relative change <
    ``msevartol`` over two orders); otherwise the best order is kept.  One
    response uses :func:`pyltpda.fitting._vf.fit_order` itself.
    """
    x = np.exp(2j * np.pi * f / fs)
    if H.shape[1] == 1:
        out = _vf.fit_order(x, H[:, 0], W[:, 0], f, domain="z", fs=fs, min_order=min_order,
                            max_order=max_order, n_iter=n_iter, direct=True, fittol=fittol,
                            msevartol=msevartol, dy=None, stable=True)
        return {"poles": out["poles"], "residues": out["residues"][None, :],
                "direct": np.array([out["direct"]]), "relerr": float(out["relerr"]), "order": int(out["order"]),
                "iterations": int(out["iterations"]), "orders_tried": list(out["orders"])}
    fits: list[dict[str, Any]] = []
    chosen = None
    for n in range(min_order, max_order + 1):
        out = _fit_one_order(x, H, W, f, fs, n, n_iter)
        fits.append(out)
        if out["relerr"] <= fittol:
            chosen = out
            break
        if len(fits) >= 3 and fits[-3]["mse"] > 0 and \
                abs(fits[-3]["mse"] - out["mse"]) / fits[-3]["mse"] < msevartol:
            break
    if chosen is None:
        chosen = min(fits, key=lambda o: o["relerr"])
    chosen["orders_tried"] = [o["order"] for o in fits]
    return chosen


def modal_parts(poles: np.ndarray, residues: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Real modal (A, b, C) of Σ R_k/(z − p_k): 1×1 blocks for real poles, [[a, −b], [b, a]] for pairs."""
    n = len(poles)
    A = np.zeros((n, n))
    b = np.zeros(n)
    C = np.zeros((residues.shape[0], n))
    i = 0
    while i < n:
        p = poles[i]
        if p.imag == 0:
            A[i, i] = p.real
            b[i] = 1.0
            C[:, i] = residues[:, i].real
            i += 1
        else:
            A[i:i + 2, i:i + 2] = [[p.real, -p.imag], [p.imag, p.real]]
            b[i] = 1.0
            C[:, i] = 2 * residues[:, i].real
            C[:, i + 1] = -2 * residues[:, i].imag
            i += 2
    return A, b, C


def modal_system(columns: list[dict[str, Any]]) -> NoiseSystem:
    """The system whose input j drives column j's fit (poles, residues (R, n), direct (R,))."""
    nin = len(columns)
    nout = columns[0]["residues"].shape[0]
    parts = [modal_parts(np.asarray(c["poles"]), np.asarray(c["residues"])) for c in columns]
    n = sum(p[0].shape[0] for p in parts)
    A = np.zeros((n, n))
    B = np.zeros((n, nin))
    C = np.zeros((nout, n))
    D = np.zeros((nout, nin))
    i = 0
    for j, (a, b, c) in enumerate(parts):
        k = a.shape[0]
        A[i:i + k, i:i + k] = a
        B[i:i + k, j] = b
        C[:, i:i + k] = c
        D[:, j] = columns[j]["direct"]
        i += k
    return NoiseSystem(A, B, C, D)


def min_phase_zeros(poles: np.ndarray, residues: np.ndarray, direct: float, f: np.ndarray, target: np.ndarray,
                    fs: float) -> tuple[np.ndarray, float, int]:
    """Reflect zeros outside the unit circle (an all-pass: |H| is unchanged) and refit.

    Returns (residues, direct, number of zeros reflected).  The residues are
    refitted with the poles fixed to the reflected response.
    """
    A, b, C = modal_parts(poles, residues[None, :])
    zeros = np.linalg.eigvals(A - np.outer(b, C[0]) / direct) if len(poles) else np.zeros(0)
    bad = zeros[np.abs(zeros) >= 1.0]
    if bad.size == 0:
        return residues, direct, 0
    x = np.exp(2j * np.pi * f / fs)
    h = _vf.evaluate(x, residues, poles, direct)
    for q in bad:
        h = h * abs(q) * (x - 1.0 / np.conj(q)) / (x - q)
    res, d = _vf._identify(x, h, 1.0 / np.maximum(np.abs(target), 1e-300), poles, True)
    return res, d, int(bad.size)


def inverse_parts(poles: np.ndarray, residues: np.ndarray, direct: float, f: np.ndarray,
                  fs: float) -> dict[str, Any]:
    """Partial fractions of 1/H for a minimum-phase H = d + Σ r/(z − p).

    The poles of 1/H are the zeros of H; its residues are fitted with those
    poles fixed (least squares on the bins ``f``, relative weights).
    """
    if direct == 0:
        raise ConvergenceError("the fitted filter has no direct term: it cannot be inverted")
    A, b, C = modal_parts(poles, residues[None, :])
    q = np.linalg.eigvals(A - np.outer(b, C[0]) / direct) if len(poles) else np.zeros(0, complex)
    q = _vf._sort_poles(np.where(np.abs(q.imag) <= 1e-12 * np.abs(q), q.real + 0j, q), tol=1e-12)
    x = np.exp(2j * np.pi * f / fs)
    h = _vf.evaluate(x, residues, poles, direct)
    inv_target = 1.0 / h
    res, d = _vf._identify(x, inv_target, np.abs(h), q, True)
    fit = _vf.evaluate(x, res, q, d)
    err = np.abs(fit * h - 1.0)
    return {"poles": q, "residues": res, "direct": d, "max_error": float(err.max()),
            "rms_error": float(np.sqrt(np.mean(err**2)))}
