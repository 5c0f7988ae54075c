"""Detrending orders of the spectral estimators: the check, and the shared detrender.

``order`` −1: nothing, 0: the mean, 1: a line, ... up to 10.  The detrending itself is
:mod:`pyltpda._detrend` (one Legendre least-squares detrender for the whole package).
"""

from __future__ import annotations

from pyltpda._detrend import detrend_rows, poly_basis
from pyltpda.validation import as_int

__all__ = ["MAX_ORDER", "check_order", "detrend_rows", "poly_basis"]

MAX_ORDER = 10


def check_order(order: object) -> int:
    return as_int(order, "order", minimum=-1, maximum=MAX_ORDER)
