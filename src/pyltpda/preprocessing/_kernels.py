"""Pure array algorithms of the preprocessing toolkit.

Nothing here knows about objects, units or history: arrays in, arrays out.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from scipy import interpolate as _interp
from scipy import ndimage as _ndimage
from scipy import signal as _signal

from pyltpda._detrend import detrend_poly

__all__ = [
    "antialias_taps",
    "detrend_poly",
    "fractional_delay_fft",
    "fractional_delay_lagrange",
    "interpolate",
    "rational_factor",
    "resample_rational",
    "running",
    "stencil_derivative",
]

# -- detrending: the shared detrender (pyltpda._detrend), re-exported for the toolkit -----------

# -- resampling ----------------------------------------------------------------------------------

def rational_factor(ratio: float, *, max_denominator: int = 1000, name: str = "factor") -> tuple[int, int]:
    """(up, down) with up/down == ratio to 1e-9 relative, or ValueError."""
    frac = Fraction(ratio).limit_denominator(max_denominator)
    if frac <= 0 or abs(float(frac) - ratio) > 1e-9 * ratio:
        raise ValueError(f"{name}={ratio!r} is not a ratio of integers up to {max_denominator}")
    return frac.numerator, frac.denominator


def antialias_taps(up: int, down: int, *, atten: float = 100.0, passband: float = 0.8) -> np.ndarray:
    """Kaiser-window low-pass FIR for resampling by up/down (gain ``up``).

    The stop band starts at the lower Nyquist frequency and is attenuated by
    ``atten`` dB; the pass band reaches ``passband`` × that Nyquist frequency.
    """
    rate = max(up, down)
    stop = 1.0 / rate  # in units of the up-sampled Nyquist frequency
    width = (1.0 - passband) * stop
    ntaps, beta = _signal.kaiserord(atten, width)
    ntaps |= 1  # odd: a whole-sample, symmetric delay
    cutoff = stop * (1.0 + passband) / 2.0
    return _signal.firwin(ntaps, cutoff, window=("kaiser", beta)) * up


def resample_rational(y: np.ndarray, up: int, down: int, taps: np.ndarray | None,
                      padtype: str = "line") -> np.ndarray:
    """Polyphase resampling (zero-phase FIR): output k at input time k·down/up."""
    if up == down == 1:
        return y.copy()
    if taps is None:
        return _signal.resample_poly(y, up, down, padtype=padtype)
    # resample_poly normalises the window to gain `up` itself; give it our taps
    return _signal.resample_poly(y, up, down, window=taps / up, padtype=padtype)


# -- interpolation --------------------------------------------------------------------------------

METHODS = ("linear", "spline", "pchip", "nearest", "previous", "next")


def interpolate(x: np.ndarray, y: np.ndarray, xnew: np.ndarray, method: str,
                extrapolate: bool) -> np.ndarray:
    """Interpolate (x, y) onto ``xnew`` (x strictly increasing)."""
    if method == "linear":
        if not extrapolate:
            return np.interp(xnew, x, y) if y.dtype.kind != "c" else \
                np.interp(xnew, x, y.real) + 1j * np.interp(xnew, x, y.imag)
        f = _interp.interp1d(x, y, kind="linear", fill_value="extrapolate", assume_sorted=True)
        return f(xnew)
    if method == "spline":
        return _interp.CubicSpline(x, y, extrapolate=extrapolate)(xnew)
    if method == "pchip":
        if y.dtype.kind == "c":
            return (_interp.PchipInterpolator(x, y.real, extrapolate=extrapolate)(xnew)
                    + 1j * _interp.PchipInterpolator(x, y.imag, extrapolate=extrapolate)(xnew))
        return _interp.PchipInterpolator(x, y, extrapolate=extrapolate)(xnew)
    if method in ("nearest", "previous", "next"):
        f = _interp.interp1d(x, y, kind=method, assume_sorted=True,
                             fill_value="extrapolate" if extrapolate else np.nan, bounds_error=False)
        return f(xnew)
    raise ValueError(method)


# -- derivatives ----------------------------------------------------------------------------------

def stencil_derivative(y: np.ndarray, dt: float, order: int, method: str, m: float) -> np.ndarray:
    """Central-difference derivatives of evenly sampled data (edges dropped).

    ``2point`` (order 1: n−1 values at mid-points), ``3point`` (n−2 values),
    ``5point`` (n−4 values), ``fps`` (orders 0, 1, 2; n−4 values): the
    five-point stencils of Ferraioli, Hueller & Vitale (2009), zero order
    ``[m, −4m, 1+6m, −4m, m]``, first ``[m, −(½+2m), 0, ½+2m, −m]/T``, second
    ``[m, 1−4m, 6m−2, 1−4m, m]/T²`` on ``y[k−2..k+2]``.
    """
    if order == 0 and method == "fps":
        return m * (y[:-4] + y[4:]) - 4 * m * (y[1:-3] + y[3:-1]) + (1 + 6 * m) * y[2:-2]
    if order == 1 and method == "fps":
        return (m * (y[:-4] - y[4:]) + (0.5 + 2 * m) * (y[3:-1] - y[1:-3])) / dt
    if order == 1:
        if method == "2point":
            return (y[1:] - y[:-1]) / dt
        if method == "3point":
            return (y[2:] - y[:-2]) / (2 * dt)
        if method == "5point":
            return (y[:-4] - 8 * y[1:-3] + 8 * y[3:-1] - y[4:]) / (12 * dt)
    else:
        if method == "3point":
            return (y[:-2] - 2 * y[1:-1] + y[2:]) / dt**2
        if method in ("5point", "fps"):
            if method == "5point":
                m = -1.0 / 12.0
            return (m * (y[:-4] + y[4:]) + (1 - 4 * m) * (y[1:-3] + y[3:-1])
                    + (6 * m - 2) * y[2:-2]) / dt**2
    raise ValueError(f"{method=} with {order=}")


def fps_response(f: np.ndarray, fs: float, m: float) -> np.ndarray:
    """Frequency response of the FPS second-derivative stencil (Ferraioli et al. 2009)."""
    w = 2 * np.pi * np.asarray(f) / fs
    return (2 * m * np.cos(2 * w) + 2 * (1 - 4 * m) * np.cos(w) + 6 * m - 2) * fs**2


# -- delays ---------------------------------------------------------------------------------------

def fractional_delay_fft(y: np.ndarray, shift: float) -> np.ndarray:
    """Delay by ``shift`` samples through the FFT (circular: the data is taken as periodic)."""
    n = y.size
    k = np.fft.fftfreq(n)
    phase = np.exp(-2j * np.pi * k * shift)
    if n % 2 == 0:
        # the Nyquist bin must stay real to keep a real signal real
        phase[n // 2] = np.cos(np.pi * shift)
    if y.dtype.kind == "c":
        return np.fft.ifft(np.fft.fft(y) * phase)
    spec = np.fft.rfft(y)
    kr = np.fft.rfftfreq(n)
    ph = np.exp(-2j * np.pi * kr * shift)
    if n % 2 == 0:
        ph[-1] = np.cos(np.pi * shift)
    return np.fft.irfft(spec * ph, n)


def fractional_delay_lagrange(y: np.ndarray, shift: float, order: int) -> np.ndarray:
    """Delay by ``shift`` samples with an order-``order`` Lagrange FIR (zeros outside the data)."""
    whole = int(np.floor(shift))
    frac = shift - whole
    # z[k] = y(k - whole - frac): interpolate at offset -frac from y[k - whole] on points js
    js = np.arange(-(order + 1) // 2, (order + 1) // 2) if order % 2 else np.arange(-order // 2, order // 2 + 1)
    h = np.ones(js.size)
    for i, ji in enumerate(js):
        for jm in js:
            if jm != ji:
                h[i] *= (-frac - jm) / (ji - jm)
    n = y.size
    out = np.zeros(n, dtype=np.result_type(y.dtype, np.float64))
    for hi, s in zip(h, js - whole, strict=True):
        if abs(s) >= n:
            continue
        if s >= 0:
            out[:n - s] += hi * y[s:]
        else:
            out[-s:] += hi * y[:n + s]
    return out


# -- running filters ------------------------------------------------------------------------------

def running(y: np.ndarray, width: int, method: str) -> np.ndarray:
    """Running mean/median/min/max over ``width`` samples (centred; edges use the nearest value)."""
    if y.dtype.kind == "c":
        return running(y.real, width, method) + 1j * running(y.imag, width, method)
    if method == "mean":
        return _ndimage.uniform_filter1d(y, width, mode="nearest")
    if method == "median":
        if width % 2:
            return _ndimage.median_filter(y, size=width, mode="nearest")
        # an even window has two middle values: their mean (median_filter alone gives the upper)
        lower = _ndimage.rank_filter(y, width // 2 - 1, size=width, mode="nearest")
        return 0.5 * (lower + _ndimage.rank_filter(y, width // 2, size=width, mode="nearest"))
    if method == "min":
        return _ndimage.minimum_filter1d(y, width, mode="nearest")
    if method == "max":
        return _ndimage.maximum_filter1d(y, width, mode="nearest")
    raise ValueError(method)
