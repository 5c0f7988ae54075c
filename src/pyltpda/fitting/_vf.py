"""Vector fitting (Gustavsen & Semlyen, IEEE Trans. Power Delivery 14 (1999) 1052): pure arrays.

A response h sampled at points x (x = s = 2πif for the s-domain, x = z = e^{2πif/fs}
for the z-domain) is fitted by ``d + Σ c_i / (x − a_i)`` with real-coefficient
symmetry (poles real or in conjugate pairs).  Each iteration solves the linear
least-squares problem ``(σ h)(x) ≈ Σ c_i/(x − a_i) + d`` with
``σ(x) = 1 + Σ c̃_i/(x − a_i)`` and relocates the poles to the zeros of σ,
the eigenvalues of ``A − b c̃ᵀ``.  Unstable poles are reflected into the
stable region (s: Re a < 0; z: |a| < 1).  Cost per iteration: O(N n²).
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["fit_order", "initial_poles", "vector_fit"]


def _sort_poles(poles: np.ndarray, tol: float = 1e-12) -> np.ndarray:
    """Real poles first, then conjugate pairs (a with Im a > 0, then conj a)."""
    poles = np.asarray(poles, dtype=complex)
    scale = np.maximum(np.abs(poles), 1e-300)
    real = np.sort(poles.real[np.abs(poles.imag) <= tol * scale])
    upper = poles[poles.imag > tol * scale]
    upper = upper[np.argsort(np.abs(upper))]
    out = list(real.astype(complex))
    for a in upper:
        out.extend([a, a.conjugate()])
    return np.asarray(out, dtype=complex)


def _basis(x: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """Real-parameter basis columns: 1/(x−p) for real p; for a pair the sum and i·difference."""
    n = len(poles)
    phi = np.empty((x.size, n), dtype=complex)
    i = 0
    while i < n:
        p = poles[i]
        if p.imag == 0:
            phi[:, i] = 1.0 / (x - p.real)
            i += 1
        else:
            t1 = 1.0 / (x - p)
            t2 = 1.0 / (x - p.conjugate())
            phi[:, i] = t1 + t2
            phi[:, i + 1] = 1j * (t1 - t2)
            i += 2
    return phi


def _lstsq(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Real least squares of complex equations (rows stacked Re/Im), with column scaling."""
    ar = np.vstack([a.real, a.imag])
    br = np.concatenate([b.real, b.imag])
    scale = np.linalg.norm(ar, axis=0)
    scale[scale == 0] = 1.0
    sol, *_ = np.linalg.lstsq(ar / scale, br, rcond=None)
    return sol / scale


def _relocate(x: np.ndarray, h: np.ndarray, w: np.ndarray, poles: np.ndarray, direct: bool) -> np.ndarray:
    """One pole relocation, relaxed non-triviality constraint (Gustavsen, IEEE TPWRD 21 (2006) 1587).

    σ(x) = d̃ + Σ c̃_i/(x − a_i) with the constraint Re Σ_k σ(x_k) = N; the new poles
    are the zeros of σ, eig(A − b c̃ᵀ/d̃).
    """
    n = len(poles)
    phi = _basis(x, poles)
    ones = np.ones((x.size, 1), dtype=complex)
    cols = [phi, ones] if direct else [phi]
    cols += [-h[:, None] * phi, -h[:, None]]
    a = np.hstack(cols) * w[:, None]
    ar = np.vstack([a.real, a.imag])
    scale = float(np.linalg.norm(w * h)) / x.size
    extra = np.zeros(ar.shape[1])
    extra[-n - 1:-1] = np.real(phi.sum(axis=0)) * scale
    extra[-1] = x.size * scale
    ar = np.vstack([ar, extra])
    br = np.zeros(ar.shape[0])
    br[-1] = x.size * scale
    cs = np.linalg.norm(ar, axis=0)
    cs[cs == 0] = 1.0
    sol, *_ = np.linalg.lstsq(ar / cs, br, rcond=None)
    sol = sol / cs
    ctil = sol[-n - 1:-1]
    dtil = sol[-1]
    tol_low, tol_high = 1e-18, 1e18
    if abs(dtil) < tol_low:
        dtil = tol_low if dtil >= 0 else -tol_low
    elif abs(dtil) > tol_high:
        dtil = tol_high if dtil > 0 else -tol_high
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


def _stabilise(poles: np.ndarray, domain: str) -> np.ndarray:
    p = np.asarray(poles, dtype=complex).copy()
    if domain == "s":
        bad = p.real > 0
        p[bad] = -p[bad].real + 1j * p[bad].imag
    else:
        bad = np.abs(p) > 1
        p[bad] = 1.0 / np.conj(p[bad])
    return p


def _identify(x: np.ndarray, h: np.ndarray, w: np.ndarray, poles: np.ndarray,
              direct: bool) -> tuple[np.ndarray, float]:
    phi = _basis(x, poles)
    a = np.hstack([phi, np.ones((x.size, 1))]) if direct else phi
    sol = _lstsq(a * w[:, None], h * w)
    n = len(poles)
    res = np.empty(n, dtype=complex)
    i = 0
    while i < n:
        if poles[i].imag == 0:
            res[i] = sol[i]
            i += 1
        else:
            c = complex(sol[i], sol[i + 1])
            res[i], res[i + 1] = c, c.conjugate()
            i += 2
    return res, float(sol[n]) if direct else 0.0


def evaluate(x: np.ndarray, residues: np.ndarray, poles: np.ndarray, d: float) -> np.ndarray:
    out = np.full(x.shape, complex(d))
    for r, p in zip(residues, poles, strict=True):
        out += r / (x - p)
    return out


def initial_poles(n: int, fmin: float, fmax: float, domain: str, fs: float | None) -> np.ndarray:
    """Gustavsen's start: complex pairs with imaginary parts log-spaced over the band, Re = −Im/100."""
    npairs, nreal = n // 2, n % 2
    lo = max(fmin, fmax * 1e-6)
    beta = 2 * np.pi * np.logspace(np.log10(lo), np.log10(fmax), max(npairs, 1))[:npairs]
    roots: list[complex] = []
    for b in beta:
        a = complex(-b / 100.0, b)
        roots.extend([a, a.conjugate()])
    if nreal:
        roots.append(complex(-2 * np.pi * np.sqrt(lo * fmax), 0.0))
    s = np.asarray(roots, dtype=complex)
    if domain == "z":
        assert fs is not None, "z-domain poles need fs"
        s = np.exp(s / fs)
        s = np.where(np.abs(s.imag) < 1e-14, s.real + 0j, s)
    return _sort_poles(s)


def vector_fit(x: np.ndarray, h: np.ndarray, w: np.ndarray, poles: np.ndarray, *, domain: str,
               n_iter: int, direct: bool = True, stable: bool = True,
               tol: float = 1e-13) -> dict[str, Any]:
    """Iterate pole relocation from ``poles``; return poles, residues, d, fitted values, iterations."""
    poles = _sort_poles(poles)
    iterations = 0
    for _ in range(n_iter):
        iterations += 1
        new = _relocate(x, h, w, poles, direct)
        if stable:
            new = _stabilise(new, domain)
        new = _sort_poles(new, tol=1e-10)
        change = (np.max(np.abs(new - poles) / np.maximum(np.abs(new), 1e-300))
                  if new.shape == poles.shape else np.inf)
        poles = new
        if change < tol:
            break
    res, d = _identify(x, h, w, poles, direct)
    return {"poles": poles, "residues": res, "direct": d, "fit": evaluate(x, res, poles, d),
            "iterations": iterations}


def fit_order(x: np.ndarray, h: np.ndarray, w: np.ndarray, f: np.ndarray, *, domain: str,
              fs: float | None, min_order: int, max_order: int, n_iter: int, direct: bool,
              fittol: float, msevartol: float, dy: np.ndarray | None,
              chi2tol: float | None = None, stable: bool = True) -> dict[str, Any]:
    """Fit orders min_order.. until a stopping rule is met; return the chosen fit.

    Stops at the first order with relative error <= fittol, or (with ``dy``) with
    χ²/dof <= chi2tol (default 1 + 3·sqrt(2/dof), consistent with the noise), or when
    the MSE changes by less than msevartol over two orders.  Without a tolerance met,
    the lowest order whose MSE is within msevartol of the smallest is chosen.
    """
    fpos = f[f > 0]
    fmin = float(fpos.min()) if fpos.size else 1e-3
    fmax = float(f.max()) if f.max() > 0 else 1.0
    if domain == "z":
        assert fs is not None, "a z-domain fit needs fs"
        fmax = min(fmax, 0.499 * fs)
    denom = float(np.sum(np.abs(w * h) ** 2)) or 1.0
    fits: list[dict[str, Any]] = []
    chosen: dict[str, Any] | None = None
    for n in range(min_order, max_order + 1):
        out = vector_fit(x, h, w, initial_poles(n, fmin, fmax, domain, fs), domain=domain, n_iter=n_iter,
                         direct=direct, stable=stable)
        r = h - out["fit"]
        mse = float(np.mean(np.abs(r) ** 2))
        relerr = float(np.sqrt(np.sum(np.abs(w * r) ** 2) / denom))
        out.update(order=n, mse=mse, relerr=relerr)
        nparams = 2 * n + (1 if direct else 0)
        out["dof"] = int(2 * h.size - nparams)
        fits.append(out)
        if relerr <= fittol:
            chosen = out
            break
        if dy is not None:
            out["chi2"] = float(np.sum(2 * np.abs(r) ** 2 / dy**2))
            if out["dof"] > 0:
                limit = chi2tol if chi2tol is not None else 1 + 3 * np.sqrt(2 / out["dof"])
                if out["chi2"] / out["dof"] <= limit:
                    chosen = out
                    break
        # an odd order adds a real pole that may not help a response made of resonances, so
        # the MSE must have stalled over two consecutive orders
        if len(fits) >= 3 and fits[-3]["mse"] > 0 and abs(fits[-3]["mse"] - mse) / fits[-3]["mse"] < msevartol:
            break
    if chosen is None:
        least = min(fit["mse"] for fit in fits)
        chosen = next(fit for fit in fits if fit["mse"] <= least * (1 + msevartol))
    if dy is not None and "chi2" not in chosen:
        chosen["chi2"] = float(np.sum(2 * np.abs(h - chosen["fit"]) ** 2 / dy**2))
    chosen["orders"] = [fit["order"] for fit in fits]
    chosen["mses"] = [fit["mse"] for fit in fits]
    return chosen
