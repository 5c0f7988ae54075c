"""The one polynomial detrender (pure arrays): least squares in a Legendre basis.

Both uses share the basis — Legendre polynomials P_0 … P_order of the abscissa mapped onto
[−1, 1], evaluated by their three-term recurrence — and differ only in how the normal
equations are solved, which each access pattern needs:

* :func:`detrend_rows` removes the polynomial from every row of a block of equal-length
  segments (the Welch estimators: thousands of short rows).  The basis of a segment length is
  orthonormalised once (QR, cached) and each row projected onto it.
* :func:`detrend_poly` removes it from one long series, evenly sampled or at given x, in chunks
  (memory O(order · chunk), not O(order · N)); the Legendre basis keeps the Gram matrix close to
  diagonal, so orders up to 10 stay well conditioned.  It returns the coefficients too.

``order`` −1 means nothing, 0 the mean, 1 a line, and so on.  The LPSD kernel removes the same
polynomial inside its compiled per-bin loop (see ``spectral/_lpsd.py``).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from pyltpda.errors import ParameterError

__all__ = ["detrend_poly", "detrend_rows", "legendre_basis", "poly_basis"]

_CHUNK = 1 << 19


def legendre_basis(u: np.ndarray, order: int) -> np.ndarray:
    """P_0(u) … P_order(u) as rows of an ``(order + 1, len(u))`` array (u in [−1, 1])."""
    u = np.asarray(u, dtype=np.float64)
    p = np.empty((order + 1, u.size))
    p[0] = 1.0
    if order >= 1:
        p[1] = u
    for j in range(2, order + 1):
        p[j] = (p[j - 1] * u * (2 * j - 1) - p[j - 2] * (j - 1)) / j  # numpy's legvander order
    return p


def _even_abscissa(a: int, b: int, n: int) -> np.ndarray:
    """Samples a … b−1 of n evenly spaced samples mapped onto [−1, 1]."""
    scale = 2.0 / (n - 1) if n > 1 else 0.0
    return np.arange(a, b, dtype=np.float64) * scale - 1.0


@lru_cache(maxsize=32)
def poly_basis(n: int, order: int) -> np.ndarray:
    """Orthonormal basis (n × (order+1)) of the polynomials of degree ≤ order on n even samples."""
    u = np.linspace(-1.0, 1.0, n) if n > 1 else np.zeros(1)
    q, _ = np.linalg.qr(legendre_basis(u, order).T)
    q.flags.writeable = False
    return q


def detrend_rows(seg: np.ndarray, order: int) -> np.ndarray:
    """Remove a polynomial of degree ``order`` from each row of ``seg`` (in place when possible).

    Raises ParameterError when a row is not longer than ``order``.
    """
    if order < 0:
        return seg
    if order == 0:
        seg -= seg.mean(axis=-1, keepdims=True)
        return seg
    n = seg.shape[-1]
    if n <= order:
        raise ParameterError(f"order={order} needs segments longer than {order} samples (got {n})")
    q = poly_basis(n, order)
    seg -= (seg @ q) @ q.T
    return seg


def detrend_poly(y: np.ndarray, order: int, x: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Subtract the least-squares polynomial of ``order`` from ``y``; return (residual, coefficients).

    The coefficients are those of the Legendre basis on the x range mapped onto [−1, 1];
    ``x=None`` means evenly spaced samples.
    """
    n = y.shape[0]
    if x is None:
        def u_of(a: int, b: int) -> np.ndarray:
            return _even_abscissa(a, b, n)
    else:
        lo, hi = float(np.min(x)), float(np.max(x))
        c, h = 0.5 * (lo + hi), 0.5 * (hi - lo) if hi > lo else 1.0
        xs: Any = x

        def u_of(a: int, b: int) -> np.ndarray:
            return (xs[a:b] - c) / h

    dtype = np.result_type(y.dtype, np.float64)
    if order == 0:
        coef = np.array([y.mean()])
        return y - coef[0], coef
    k = order + 1
    gram = np.zeros((k, k))
    rhs = np.zeros(k, dtype=dtype)
    for a in range(0, n, _CHUNK):
        b = min(n, a + _CHUNK)
        p = legendre_basis(u_of(a, b), order)
        gram += p @ p.T
        rhs += p @ y[a:b]
    coef = np.linalg.solve(gram, rhs)
    out = np.empty(n, dtype=dtype)
    for a in range(0, n, _CHUNK):
        b = min(n, a + _CHUNK)
        np.subtract(y[a:b], coef @ legendre_basis(u_of(a, b), order), out=out[a:b])
    return out, coef
