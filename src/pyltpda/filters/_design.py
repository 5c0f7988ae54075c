"""Pure array algorithms for digital filters: design, discretisation, application."""

from __future__ import annotations

from typing import Any

import astropy.units as u
import numpy as np
from scipy import fft as _fft
from scipy import signal

from pyltpda.errors import ParameterError
from pyltpda.validation import as_float, in_units

__all__ = ["apply_fir", "apply_sos", "bilinear_sos", "iir_design", "sos_response"]

IIR_TYPES = {"butter": "butter", "butterworth": "butter", "cheby1": "cheby1", "chebyshev1": "cheby1",
             "cheby2": "cheby2", "chebyshev2": "cheby2", "ellip": "ellip", "elliptic": "ellip",
             "bessel": "bessel"}


def check_order(order: Any) -> int:
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or order < 1:
        raise ParameterError(f"order={order!r} must be an integer >= 1")
    if order > 200:
        raise ParameterError(f"order={order!r} is too high (max 200)")
    return int(order)


def check_fs(fs: Any) -> float:
    fs = in_units(fs, "fs", u.Hz)
    try:
        v = float(fs)
    except (TypeError, ValueError):
        raise ParameterError(f"fs={fs!r} must be a number (Hz)") from None
    if not np.isfinite(v) or v <= 0:
        raise ParameterError(f"fs={fs!r} must be a positive finite sampling frequency (Hz)")
    return v


def check_corners(fc: Any, fs: float, n: int) -> Any:
    fc = in_units(fc, "fc", u.Hz)
    vals = np.atleast_1d(np.asarray(fc, dtype=float)) if not isinstance(fc, str) else None
    if vals is None or vals.size != n:
        want = "one corner frequency" if n == 1 else "two corner frequencies (f1, f2)"
        raise ParameterError(f"fc={fc!r}: give {want}")
    for v in vals:
        if not np.isfinite(v) or v <= 0:
            raise ParameterError(f"fc={fc!r}: corner frequencies must be > 0 Hz")
        if v >= fs / 2:
            raise ParameterError(f"fc={fc!r}: corner frequency {v:g} Hz must be below the Nyquist "
                                 f"frequency fs/2={fs / 2:g} Hz")
    if n == 2 and not vals[0] < vals[1]:
        raise ParameterError(f"fc={fc!r}: need f1 < f2")
    return float(vals[0]) if n == 1 else [float(vals[0]), float(vals[1])]


def iir_design(order: int, fc: Any, fs: float, btype: str, ftype: str, ripple: float,
               attenuation: float) -> np.ndarray:
    """Second-order sections of a classic IIR design (scipy.signal.iirfilter)."""
    ft = IIR_TYPES.get(str(ftype).lower())
    if ft is None:
        from pyltpda._suggest import did_you_mean

        raise ParameterError(f"type={ftype!r} must be one of {sorted(set(IIR_TYPES.values()))}"
                             f"{did_you_mean(str(ftype), IIR_TYPES)}")
    # checked whatever the type, so that a mistyped value is never silently unused
    ripple = as_float(ripple, "ripple", finite=False)
    attenuation = as_float(attenuation, "attenuation", finite=False)
    if not (np.isfinite(ripple) and ripple > 0):
        raise ParameterError(f"ripple={ripple!r} (dB) must be > 0")
    if not (np.isfinite(attenuation) and attenuation > 0):
        raise ParameterError(f"attenuation={attenuation!r} (dB) must be > 0")
    kw: dict[str, Any] = {}
    if ft in ("cheby1", "ellip"):
        kw["rp"] = float(ripple)
    if ft in ("cheby2", "ellip"):
        kw["rs"] = float(attenuation)
    return signal.iirfilter(order, fc, btype=btype, ftype=ft, output="sos", fs=fs, **kw)


def bilinear_sos(z: np.ndarray, p: np.ndarray, k: float, fs: float, prewarp: float | None,
                 delay_samples: int = 0) -> np.ndarray:
    """Second-order sections of the bilinear transform of an s-plane zpk model.

    With ``prewarp`` = f_w the transform is ``s = ω_w / tan(π f_w/fs) · (z − 1)/(z + 1)``,
    so the digital response equals the analog one exactly at f_w.
    """
    if len(z) > len(p):
        raise ParameterError(f"the model has {len(z)} zeros but {len(p)} poles: an improper model has "
                             "no bilinear (IIR) equivalent")
    if prewarp is None:
        fs_eff = fs
    else:
        fw = float(prewarp)
        if not np.isfinite(fw) or fw <= 0 or fw >= fs / 2:
            raise ParameterError(f"prewarp={prewarp!r} must be between 0 and fs/2={fs / 2:g} Hz")
        fs_eff = np.pi * fw / np.tan(np.pi * fw / fs)
    zd, pd, kd = signal.bilinear_zpk(np.asarray(z), np.asarray(p), k, fs_eff)
    if len(pd) == 0:
        sos = np.array([[kd, 0.0, 0.0, 1.0, 0.0, 0.0]])
    else:
        sos = signal.zpk2sos(zd, pd, kd)
    if delay_samples:
        d = np.zeros((int(np.ceil(delay_samples / 2)), 6))
        d[:, 3] = 1.0
        left = delay_samples
        for row in d:
            if left >= 2:
                row[2] = 1.0
                left -= 2
            else:
                row[1] = 1.0
                left -= 1
        sos = np.vstack([sos, d])
    return np.ascontiguousarray(sos, dtype=float)


def sos_response(sos: np.ndarray, f: np.ndarray, fs: float) -> np.ndarray:
    """Response of second-order sections at frequencies f (Hz) (:func:`scipy.signal.freqz_sos`)."""
    f = np.asarray(f, dtype=float)
    if f.size == 0:
        return np.zeros(f.shape, dtype=complex)
    _, h = signal.freqz_sos(sos, worN=f.reshape(-1), fs=fs)
    return np.asarray(h, dtype=complex).reshape(f.shape)


def fir_response(h: np.ndarray, f: np.ndarray, fs: float) -> np.ndarray:
    w = 2 * np.pi * np.asarray(f, dtype=float) / fs
    _, out = signal.freqz(h, [1.0], worN=w)
    return np.asarray(out, dtype=complex)


def apply_sos(sos: np.ndarray, x: np.ndarray, zi: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    if zi is None:
        zi = np.zeros((sos.shape[0], 2), dtype=np.result_type(sos, x))
    y, zf = signal.sosfilt(np.array(sos), x, zi=np.array(zi))
    return y, zf


FFT_TAPS = 128


def apply_fir(h: np.ndarray, x: np.ndarray, zi: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """FIR filtering with lfilter's (transposed direct form II) state convention.

    Long filters (>= FFT_TAPS taps) use overlap-add FFT convolution; the state is then
    built exactly: y[m] = (h * x)[m] + zi[m], zf[k] = (h * x)[n + k] + zi[n + k].
    """
    dtype = np.result_type(h, x, float)
    if h.size == 1:
        return x * h[0], np.zeros(0, dtype=dtype)
    nz = h.size - 1
    if h.size >= FFT_TAPS and x.size >= h.size:
        full = signal.oaconvolve(x, h)
        n = x.size
        y = full[:n].astype(dtype, copy=False)
        zf = np.zeros(nz, dtype=dtype)
        zf[:] = full[n:n + nz]
        if zi is not None:
            zi = np.asarray(zi, dtype=dtype)
            m = min(nz, n)
            y[:m] += zi[:m]
            if n < nz:
                zf[:nz - n] += zi[n:]
        return y, zf
    if zi is None:
        zi = np.zeros(nz, dtype=dtype)
    y, zf = signal.lfilter(h, [1.0], x, zi=np.asarray(zi, dtype=dtype))
    return y, zf


def response_convolve(x: np.ndarray, response: Any) -> np.ndarray:
    """Filter x by multiplying its zero-padded FFT by ``response(f)`` (f in cycles/sample)."""
    n = x.size
    nfft = _fft.next_fast_len(2 * n, real=not np.iscomplexobj(x))
    if np.iscomplexobj(x):
        fr = _fft.fftfreq(nfft)
        neg = fr < 0
        h = np.empty(nfft, dtype=complex)
        h[~neg] = response(fr[~neg])
        h[neg] = np.conj(response(-fr[neg]))  # real filter: H(−f) = conj H(f)
        return _fft.ifft(_fft.fft(x, nfft) * h)[:n]
    fr = np.arange(nfft // 2 + 1) / nfft
    h = response(fr)
    if nfft % 2 == 0:
        h[-1] = h[-1].real
    return _fft.irfft(_fft.rfft(x, nfft) * h, nfft)[:n]


def fir_from_response(freq: np.ndarray, resp: np.ndarray, fs: float, ntaps: int, window: Any,
                      nfft: int | None = None) -> np.ndarray:
    """FIR taps by frequency sampling of a complex (causal) response given on [0, fs/2]."""
    n = nfft or max(8 * ntaps, 1024)
    grid = np.arange(n // 2 + 1) * fs / n
    re = np.interp(grid, freq, resp.real)
    im = np.interp(grid, freq, resp.imag)
    hgrid = re + 1j * im
    if n % 2 == 0:
        hgrid[-1] = hgrid[-1].real
    imp = _fft.irfft(hgrid, n)[:ntaps]
    if window is not None:
        w = signal.get_window(window, 2 * ntaps, fftbins=False)[ntaps:]
        imp = imp * w
    return imp


def impulse_invariant_taps(residues: np.ndarray, poles: np.ndarray, direct: np.ndarray, delay: float,
                           fs: float, ntaps: int) -> np.ndarray:
    """Taps h[n] = h_a(n/fs − delay)/fs of a partial-fraction model's impulse response.

    h_a(t) = Σ r t^(m−1)/(m−1)! e^(p t) for t > 0 (half that at t = 0, the
    trapezoid rule); a constant direct term is a unit impulse at the nearest
    sample to the delay.
    """
    from math import factorial

    from pyltpda.models._tf import group_multiplicity

    t = np.arange(ntaps) / fs - delay
    h = np.zeros(ntaps, dtype=complex)
    pos = t > 0
    at0 = np.abs(t) <= 1e-12 / fs
    for p, start, m in group_multiplicity(poles):
        for k in range(m):
            term = np.zeros(ntaps, dtype=complex)
            tt = t[pos]
            term[pos] = residues[start + k] * tt ** k / factorial(k) * np.exp(p * tt)
            if k == 0:
                term[at0] = 0.5 * residues[start]
            h += term
    h = h.real / fs
    if len(direct):
        if len(direct) > 1:
            raise ParameterError("an improper model (more zeros than poles) has no impulse response")
        i = round(delay * fs)
        if 0 <= i < ntaps:
            h[i] += float(direct[0])
    return h


def fitted_sos(response: Any, poles_s: np.ndarray, fs: float, fmax: float, fmin: float,
               extra: int = 2, npoints: int = 600) -> tuple[np.ndarray, float]:
    """IIR with the analog poles mapped exactly (z = e^{p/fs}) and a fitted numerator.

    The numerator (degree n + ``extra`` in z⁻¹) minimises the relative error
    Σ |N/D − H_a|² / |H_a|² on a grid from ``fmin`` to ``fmax`` (log-spaced, plus DC).
    Returns the sections and the largest relative error on the grid.
    """
    n = len(poles_s)
    pz = np.exp(np.asarray(poles_s, dtype=complex) / fs)
    den = np.real(np.poly(pz)) if n else np.array([1.0])
    lo = max(min(fmin, fmax / 10), fmax * 1e-7)
    # DC is on the grid unless a pole sits at s = 0 (z = 1): there H and 1/D are infinite
    dc = [] if np.any(np.asarray(poles_s) == 0) else [0.0]
    f = np.concatenate([dc, np.logspace(np.log10(lo), np.log10(fmax), npoints - len(dc))])
    h = np.asarray(response(f), dtype=complex)
    mag = np.abs(h)
    floor = 1e-12 * float(np.max(mag)) if np.max(mag) > 0 else 1.0
    w = 1.0 / np.maximum(mag, floor)
    zinv = np.exp(-2j * np.pi * f / fs)
    dval = np.polyval(den[::-1], zinv)           # D(z⁻¹) = Σ den[j] z^{−j}
    m = n + extra
    basis = zinv[:, None] ** np.arange(m + 1)[None, :] / dval[:, None]
    a = basis * w[:, None]
    ar = np.vstack([a.real, a.imag])
    br = np.concatenate([(h * w).real, (h * w).imag])
    cs = np.linalg.norm(ar, axis=0)
    cs[cs == 0] = 1.0
    num, *_ = np.linalg.lstsq(ar / cs, br, rcond=None)
    num = num / cs
    fit = basis @ num
    err = float(np.max(np.abs(fit - h) * w))
    size = max(len(num), len(den))
    b = np.pad(num, (0, size - len(num)))
    a_ = np.pad(den, (0, size - len(den)))
    if size <= 3:
        sos = np.concatenate([np.pad(b, (0, 3 - size)), np.pad(a_, (0, 3 - size))])[None, :]
    else:
        sos = signal.tf2sos(b, a_)
    return np.ascontiguousarray(sos, dtype=float), err
