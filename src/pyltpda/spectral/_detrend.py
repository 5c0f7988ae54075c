"""Polynomial detrending of segments (pure arrays; private to the spectral package).

``order`` −1: nothing, 0: the mean, 1: a line, ... up to 10.  The fit is a
least-squares projection onto an orthonormal basis of the discrete
polynomials on the segment (QR of a Legendre–Vandermonde matrix, which is
well conditioned up to order 10).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from pyltpda.errors import ParameterError
from pyltpda.validation import as_int

__all__ = ["MAX_ORDER", "check_order", "detrend_rows", "poly_basis"]

MAX_ORDER = 10


def check_order(order: object) -> int:
    return as_int(order, "order", minimum=-1, maximum=MAX_ORDER)


@lru_cache(maxsize=32)
def poly_basis(n: int, order: int) -> np.ndarray:
    """Orthonormal basis (n × (order+1)) of polynomials of degree ≤ order on n points."""
    t = np.linspace(-1.0, 1.0, n) if n > 1 else np.zeros(1)
    v = np.polynomial.legendre.legvander(t, order)
    q, _ = np.linalg.qr(v)
    q.flags.writeable = False
    return q


def detrend_rows(seg: np.ndarray, order: int) -> np.ndarray:
    """Remove a polynomial of degree ``order`` from each row of ``seg`` (in place when possible)."""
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
