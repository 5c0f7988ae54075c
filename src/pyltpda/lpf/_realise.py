"""Small state-space realisations used by the LPF blocks (pure arrays, no objects).

* :func:`cascade` — first-order sections in series (the stand-in controllers).
* :func:`pade` — the [n/n] Padé approximant of e^{-sτ}: realised once per order in the
  scaled variable p = sτ (balanced), then A/τ, B/τ for each τ.
* :func:`thiran` — a discrete delay of D samples: ⌊D − ½⌋ unit delays followed by a
  first-order Thiran all-pass for the remaining d ∈ [½, 3/2) samples (exact for integer D;
  group delay exact at DC; unit magnitude).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numpy as np
from scipy import linalg, signal

from pyltpda.errors import ParameterError

__all__ = ["cascade", "pade", "stack", "thiran"]


def cascade(sections: list[tuple[float, float, float, float]]) -> tuple[np.ndarray, ...]:
    """(A, B, C, D) of one-state sections ``(a, b, c, d)`` in series (input → first section)."""
    n = len(sections)
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    C = np.zeros((1, n))
    # the signal entering section i is  row_i · x + e_i · u
    row = np.zeros(n)
    e = 1.0
    for i, (a, b, c, d) in enumerate(sections):
        A[i, :] += b * row
        A[i, i] += a
        B[i, 0] = b * e
        row = d * row
        row[i] += c
        e = d * e
    C[0, :] = row
    return A, B, C, np.array([[e]])


@functools.lru_cache(maxsize=32)
def _pade_unit(order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    from pyltpda.ssm.convert import pade_delay_zpk

    z, p, k = pade_delay_zpk(1.0, order)
    A, B, C, D = signal.zpk2ss(z, p, k)
    A, B, C, D = (np.real(x).astype(float) for x in (A, B, C, D))
    _, (s, _perm) = linalg.matrix_balance(A, permute=False, separate=True)
    A, B, C = (A * s[None, :]) / s[:, None], B / s[:, None], C * s[None, :]
    for x in (A, B, C, D):
        x.flags.writeable = False
    return A, B, C, D


def pade(tau: float, order: int, what: str) -> tuple[np.ndarray, ...]:
    """(A, B, C, D) of the [order/order] Padé approximant of a delay ``tau`` (s)."""
    if not (np.isfinite(tau) and tau > 0):
        raise ParameterError(f"{what}={tau!r} must be a positive delay in s in a continuous model "
                             "(realised by a Padé approximant)")
    A0, B0, C0, D0 = _pade_unit(int(order))
    return A0 / tau, B0 / tau, C0.copy(), D0.copy()


def thiran_split(samples: float) -> tuple[int, float]:
    """(integer unit delays n, Thiran coefficient a) of a delay of ``samples`` samples."""
    n = max(0, math.floor(samples - 0.5))
    d = samples - n
    return n, (1.0 - d) / (1.0 + d)


def thiran(tau: float, dt: float, what: str) -> tuple[np.ndarray, ...]:
    """(A, B, C, D) of a discrete delay of ``tau`` s at time step ``dt`` (see the module doc)."""
    if not (np.isfinite(tau) and tau > 0):
        raise ParameterError(f"{what}={tau!r} must be a positive delay in s")
    if tau / dt > 1e4:
        raise ParameterError(f"{what}={tau!r} s is more than 10^4 samples")
    n, a = thiran_split(tau / dt)
    ns = n + 1
    A = np.zeros((ns, ns))
    B = np.zeros((ns, 1))
    C = np.zeros((1, ns))
    D = np.zeros((1, 1))
    if n:
        B[0, 0] = 1.0
        for j in range(1, n):
            A[j, j - 1] = 1.0
        A[n, n - 1] = 1.0          # the all-pass is fed by the last unit delay
        C[0, n - 1] = a
    else:
        B[n, 0] = 1.0
        D[0, 0] = a
    A[n, n] = -a
    C[0, n] += 1.0 - a * a
    return A, B, C, D


def stack(parts: Sequence[tuple[np.ndarray, ...]]) -> tuple[np.ndarray, ...]:
    """Independent systems side by side (block-diagonal A, B, C, D)."""
    out = []
    for i in range(4):
        mats = [np.atleast_2d(p[i]) if p[i].size else p[i] for p in parts]
        rows = sum(m.shape[0] for m in mats)
        cols = sum(m.shape[1] for m in mats)
        M = np.zeros((rows, cols))
        r = c = 0
        for m in mats:
            M[r:r + m.shape[0], c:c + m.shape[1]] = m
            r += m.shape[0]
            c += m.shape[1]
        out.append(M)
    return tuple(out)
