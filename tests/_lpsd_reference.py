"""The one independent LPSD reference of the test suite (plain numpy, vectorised per bin).

It plans the bins as Tröbs & Heinzel (2006) write them (docs/references.md, *LPSD*), builds the
windows itself (the cosine coefficients of the published table, Kaiser from its closed form),
detrends each segment with ``np.linalg.lstsq`` and evaluates a single-frequency DFT per bin.
Used by tests/spectral/test_spectral_matrix_lpsd.py, test_spec_lpsd.py and
test_spectral_matrix_badinput.py.
"""

from __future__ import annotations

import csv
import math

import numpy as np
from scipy.special import i0

from _shared import shared_file

_ROWS = {r["name"]: r for r in csv.DictReader(shared_file("reference/windows.csv").read_text().splitlines())}
COS = {name: [float(v) for v in r["cos_coefficients"].split()] for name, r in _ROWS.items()}
ROV = {name: float(r["rov_percent"]) for name, r in _ROWS.items()}
WINDOWS = ["BH92", "Hanning", "HFT95", "Rectangular", "Bartlett", "Welch", "Nuttall4c", "SFT5F", "FTHP",
           ("Kaiser", 100.0), ("Kaiser", 200.0)]


def wid(w):
    return f"Kaiser{w[1]:g}" if isinstance(w, tuple) else w


def spec(w):
    return {"name": "Kaiser", "psll": w[1]} if isinstance(w, tuple) else w


def kaiser_alpha(psll):
    x = psll / 100
    return -0.0821377 + 4.71469 * x - 0.493285 * x**2 + 0.0889732 * x**3


def rov(w):
    if isinstance(w, tuple):
        a = kaiser_alpha(w[1])
        return 100 - 1 / (0.0061076 + 0.00912223 * a - 0.000925946 * a**2 + 4.42204e-05 * a**3)
    return ROV[w]


def ref_window(w, L):
    j = np.arange(L)
    t = 2 * j / L - 1
    if isinstance(w, tuple):
        a = kaiser_alpha(w[1])
        return i0(np.pi * a * np.sqrt(np.maximum(0, 1 - t**2))) / i0(np.pi * a)
    if w == "Rectangular":
        return np.ones(L)
    if w == "Welch":
        return 1 - t**2
    if w == "Bartlett":
        return 1 - np.abs(t)
    c = COS[w]
    if all(v > 0 for v in c):  # the published FTHP coefficients peak at j = 0: centre the window
        c = [v * (-1) ** k for k, v in enumerate(c)]
    return sum(v * np.cos(k * 2 * np.pi * j / L) for k, v in enumerate(c))


def ref_plan(n, fs, *, kdes, jdes, kmin, lmin, olap, fmin=None, fmax=None):
    """``[(f, L, segment starts), ...]`` per bin."""
    xi = olap / 100
    r_avg = fs / n * (1 + (1 - xi) * (kdes - 1))
    r_min = fs / n * (1 + (1 - xi) * (kmin - 1))
    fmin = r_min if fmin is None else fmin
    fmax = fs / 2 if fmax is None else fmax
    g = math.log(fmax) - math.log(fmin)
    out = []
    for j in range(jdes):
        f = fmin * math.exp(j * g / (jdes - 1)) if jdes > 1 else fmin
        # one bin (the paper needs jdes >= 2): pyltpda's convention, resolution = the frequency
        r1 = f * (math.exp(g / (jdes - 1)) - 1) if jdes > 1 else f
        r2 = r1 if r1 >= r_avg else (math.sqrt(r_avg * r1) if math.sqrt(r_avg * r1) > r_min else r_min)
        L = min(max(round(fs / r2), lmin, 1), n)
        D = max(round((1 - xi) * L), 1)
        K = (n - L) // D + 1
        out.append((f, L, np.arange(K) * D))
    return out


def ref_bin(x, y, fs, f, L, starts, w, order, scale="PSD"):
    """One bin: (auto, cross, dy of auto, auto of y) from segments starting at ``starts``."""
    win = ref_window(w, L)
    m = f / (fs / L)
    e = win * np.exp(-2j * np.pi * m * np.arange(L) / L)
    idx = starts[:, None] + np.arange(L)
    out = []
    for d in (x, y):
        segs = d[idx]
        if order >= 0:
            v = np.vander(np.linspace(-1, 1, L), order + 1)
            coef, *_ = np.linalg.lstsq(v, segs.T, rcond=None)
            segs = segs - (v @ coef).T
        out.append(segs @ e)
    a, b = out
    norm = 2 / (fs * np.sum(win**2)) if scale == "PSD" else 2 / np.sum(win) ** 2
    pxx = np.abs(a) ** 2
    K = len(starts)
    sd = np.std(pxx, ddof=1) / math.sqrt(K) if K > 1 else pxx.mean()
    return pxx.mean() * norm, np.mean(np.conj(a) * b) * norm, sd * norm, np.mean(np.abs(b) ** 2) * norm


def check_against(s, c, bins, x, y, w, order, scale="PSD"):
    """``s`` (an lpsd) and ``c`` (the lcpsd of x and y, or None) against the reference over ``bins``."""
    fs = x.fs
    ref = [ref_bin(x.y, y.y, fs, f, L, starts, w, order, scale) for f, L, starts in bins]
    p, cx, sd, _ = (np.array(v) for v in zip(*ref, strict=True))
    np.testing.assert_allclose(s.f, [b[0] for b in bins], rtol=1e-13)
    np.testing.assert_array_equal(s.procinfo["L"], [b[1] for b in bins])
    np.testing.assert_allclose(s.y, p, rtol=1e-8, atol=1e-12 * p.max())
    np.testing.assert_allclose(s.dy, sd, rtol=1e-6, atol=1e-10 * p.max())
    if c is not None:
        np.testing.assert_allclose(c.y, cx, rtol=1e-7, atol=1e-9 * np.abs(cx).max())
