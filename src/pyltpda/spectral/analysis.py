"""Spectrograms, χ² confidence intervals of spectra and line detection.

* ``spectrogram`` — Welch periodograms of successive segments (no averaging),
  as a 2-D :class:`~pyltpda.objects.cdata.CData` (frequency × time);
* ``getdof`` — the equivalent number of degrees of freedom of each bin of a
  ``psd`` or ``lpsd`` estimate, from the window's overlap correlation
  (Percival & Walden 1993, eq. 292b):
  ``ν = 2K / (1 + 2 Σ_{m=1}^{K−1} (1 − m/K) ρ²(m D))``,
  ``ρ(d) = Σ w[n] w[n+d] / Σ w²``;
* ``psdconf`` — lower and upper confidence bounds ``ν S / χ²_ν(1 ∓ p)/2``;
* ``linedetect`` — bins standing above a running-median floor.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import scipy.ndimage
import scipy.stats

from pyltpda.errors import ParameterError, ParameterTypeError
from pyltpda.history.registry import operation
from pyltpda.objects.cdata import CData
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.naming import derived, part
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.spectral._common import (
    check_positive_int,
    check_scale,
    check_series,
    scaled_units,
)
from pyltpda.spectral._detrend import check_order
from pyltpda.spectral._lpsd import segment_starts
from pyltpda.spectral._welch import onesided_factor
from pyltpda.spectral.welch import plan_welch
from pyltpda.spectral.windows import DEFAULT_WINDOW, resolve_window
from pyltpda.validation import one_of, sampling_rate

__all__ = ["getdof", "linedetect", "psdconf", "spectrogram"]

_EXACT_RHO = 8192  # window lengths up to this get the exact overlap correlation


@operation("spectrogram", category="spectral", methods=(TimeSeries,))
def spectrogram(ts: TimeSeries, *, nfft: int | None = None, win: Any = DEFAULT_WINDOW,
                olap: float | None = None, order: int = 0, scale: str = "PSD") -> CData:
    """Spectrogram: the one-sided periodogram of each segment (LTPDA ``ao/spectrogram``).

    Parameters
    ----------
    ts : TimeSeries
    nfft : int, optional
        Segment length (default: ``len(ts) // 8``).
    win, olap, order, scale
        As :func:`pyltpda.spectral.welch.psd`.

    Returns
    -------
    CData
        ``y[i, k]``: frequency ``i``, segment ``k``; ``procinfo["f"]`` (Hz) and
        ``procinfo["t"]`` (segment centres, s from the series' ``t0``, which is
        ``procinfo["t0"]``, ISO UTC).

    Examples
    --------
    >>> import pyltpda as lt
    >>> x = lt.TimeSeries.sine(fs=10, nsecs=100, f=2.0, yunits="m")
    >>> s = x.spectrogram(nfft=100)
    >>> s.y.shape, float(s.procinfo["f"][s.y[:, 0].argmax()])
    ((51, 27), 2.0)
    """
    scale = check_scale(scale)
    x = check_series(ts, "spectrogram")
    fs = sampling_rate(ts, "spectrogram")
    order = check_order(order)
    if nfft is None:
        nfft = max(2, x.size // 8)
    window, nfft, noverlap, nseg, ov = plan_welch(x.size, nfft=nfft, navs=None, win=win, olap=olap)
    step = nfft - noverlap
    from pyltpda.spectral._welch import _segments

    spec = np.abs(_segments(x, 0, nseg, nfft, step, window.values, order)) ** 2
    fac = onesided_factor(nfft)
    norm = fac / (fs * window.s2) if scale in ("PSD", "ASD") else fac / window.s1**2
    p = (spec * norm).T
    if scale in ("ASD", "AS"):
        p = np.sqrt(p)
    t = ts.toffset + (np.arange(nseg) * step + nfft / 2.0) / fs
    info = {"f": np.fft.rfftfreq(nfft, 1.0 / fs), "t": t, "win": window.name,
            "win_params": dict(window.params), "nfft": nfft, "olap": ov, "noverlap": noverlap,
            "order": order, "scale": scale, "enbw": window.enbw(fs), "t0": ts.t0.isot}
    return CData._build(p, yunits=scaled_units(ts.yunits, scale), name=derived("spectrogram", ts.name),
                        procinfo=info)



def _rho(values: np.ndarray, lags: np.ndarray) -> np.ndarray:
    s2 = float(np.dot(values, values))
    n = values.size
    return np.array([float(np.dot(values[: n - d], values[d:])) / s2 if d < n else 0.0 for d in lags])


def _dof(window_spec: Any, L: int, starts: np.ndarray) -> float:
    """Equivalent degrees of freedom of an average over segments starting at ``starts``."""
    K = starts.size
    if K == 1:
        return 2.0
    lags = starts[1:] - starts[0]
    lags = lags[lags < L]
    if lags.size == 0:
        return 2.0 * K
    if L <= _EXACT_RHO:
        rho = _rho(resolve_window(window_spec, L).values, lags)
    else:  # the window shape at the same fractional lag, from a shorter copy
        ref = resolve_window(window_spec, _EXACT_RHO).values
        rho = _rho(ref, np.rint(lags * (_EXACT_RHO / L)).astype(np.int64))
    m = np.arange(1, lags.size + 1)
    return 2.0 * K / (1.0 + 2.0 * np.sum((1.0 - m / K) * rho**2))


def _spectrum_dof(s: FrequencySeries, where: str) -> np.ndarray:
    if not isinstance(s, FrequencySeries):
        raise ParameterError(f"{where}: needs a spectrum from psd or lpsd, got {type(s).__name__}")
    info = s.procinfo
    method = info.get("method")
    if method not in ("welch", "lpsd") or info.get("scale") not in ("PSD", "ASD", "PS", "AS") or \
            s.is_complex:
        raise ParameterError(f"{where}: {s.name!r} is not a psd/asd or lpsd estimate "
                             "(its procinfo does not describe one)")
    params = dict(info.get("win_params") or {})
    spec = info["win"] if not params else {"name": info["win"], **params}
    if method == "welch":
        nfft, nseg = int(info["nfft"]), int(info["navs"])
        step = nfft - int(info["noverlap"])
        nu = _dof(spec, nfft, np.arange(nseg) * step)
        dof = np.full(len(s), nu)
        # DC and Nyquist periodograms are real: half the degrees of freedom
        dropped = int(info.get("dropped_bins", 0))
        dof[onesided_factor(nfft)[dropped:] == 1.0] /= 2.0
        return dof
    L, K, D = (np.asarray(info[k]) for k in ("L", "K", "D"))
    cache: dict[tuple[int, int, float], float] = {}
    out = np.empty(len(s))
    for j in range(len(s)):
        key = (int(L[j]), int(K[j]), float(D[j]))
        if key not in cache:
            starts = segment_starts(key[1], key[2])
            cache[key] = _dof(spec, key[0], starts)
        out[j] = cache[key]
    return out


@operation("getdof", category="spectral", methods=(FrequencySeries,))
def getdof(spectrum: FrequencySeries) -> FrequencySeries:
    """Equivalent degrees of freedom of each bin of a ``psd``/``lpsd`` estimate (LTPDA ``getdof``).

    ``ν = 2K / (1 + 2 Σ_{m=1}^{K−1} (1 − m/K) ρ²(m D))`` with the window's
    overlap correlation ``ρ`` (Percival & Walden 1993); non-overlapping
    segments give ``2K``; Welch DC and Nyquist bins half that.  For LPSD
    segments longer than 8192 samples ρ comes from an 8192-sample copy of
    the window at the same fractional lag.

    Parameters
    ----------
    spectrum : FrequencySeries
        An estimate made by :func:`psd` or :func:`lpsd` (``asd``, ``cpsd``, ``lcpsd`` ...):
        its ``procinfo`` holds the window, segment lengths and overlaps the degrees of
        freedom are computed from.

    Examples
    --------
    >>> import pyltpda as lt
    >>> x = lt.TimeSeries.randn(fs=1, nsecs=1000, seed=1)
    >>> float(x.psd(nfft=100, olap=0).getdof().y[5])
    20.0
    """
    dof = _spectrum_dof(spectrum, "getdof")
    return FrequencySeries._build(dof, f=spectrum.f, yunits="", fs=spectrum.fs,
                                  name=derived("dof", spectrum.name))


def _ltpda_dof(s: FrequencySeries) -> np.ndarray:
    """LTPDA psdconf's single, rounded ν of a Welch spectrum."""
    info = s.procinfo
    params = dict(info.get("win_params") or {})
    spec = info["win"] if not params else {"name": info["win"], **params}
    nfft, navs, xi = int(info["nfft"]), int(info["navs"]), float(info["olap"]) / 100.0
    if navs < 2:
        return np.full(len(s), 2.0)
    w = resolve_window(spec, nfft).values
    w = w / np.sqrt(np.dot(w, w))
    ntot = math.ceil(navs * (nfft - xi * nfft) + xi * nfft)
    shift = (ntot - nfft) // (navs - 1)
    sm = sum((1.0 - m / navs) * float(np.dot(w[: nfft - m * shift], w[m * shift:])) ** 2
             for m in range(1, navs) if m * shift < nfft)
    return np.full(len(s), float(round(2.0 * navs / (1.0 + 2.0 * sm))))


@operation("psdconf", category="spectral", methods=(FrequencySeries,))
def psdconf(spectrum: FrequencySeries, *, conf: float = 95.0,
            dof: str = "exact") -> tuple[FrequencySeries, FrequencySeries]:
    """Lower and upper χ² confidence bounds of a ``psd``/``lpsd`` estimate (LTPDA ``psdconf``).

    With ``ν`` from :func:`getdof`, the bounds of a power estimate ``S`` at
    confidence ``conf`` percent are ``ν S / χ²_ν((1 + p)/2)`` and
    ``ν S / χ²_ν((1 − p)/2)``; amplitude (ASD/AS) estimates get the square
    roots.

    Parameters
    ----------
    spectrum : FrequencySeries
        From ``psd``/``asd``/``lpsd`` (its ``procinfo`` describes the estimate).
    conf : float
        Confidence level in percent, (0, 100); default 95.
    dof : {"exact", "ltpda"}
        ``"exact"``: ν of every bin from :func:`getdof` (DC and Nyquist
        halved).  ``"ltpda"``: LTPDA's ``psdconf``: for Welch spectra one ν for
        every bin, ``round(2K / (1 + 2 Σ (1 − m/K) |Σ w w_{m n}|²))`` with
        LTPDA's segment shift ``n = floor((Ntot − nfft)/(K − 1))``,
        ``Ntot = ceil(K(nfft − ξ nfft) + ξ nfft)``; for LPSD spectra each bin's ν
        rounded.

    Returns
    -------
    (lower, upper) : tuple of FrequencySeries

    Examples
    --------
    >>> import pyltpda as lt
    >>> x = lt.TimeSeries.randn(fs=1, nsecs=1000, seed=1)
    >>> s = x.psd(nfft=100, olap=0)
    >>> lo, hi = s.psdconf(conf=95)
    >>> bool((lo.y[1:-1] < s.y[1:-1]).all() and (hi.y[1:-1] > s.y[1:-1]).all())
    True
    """
    if isinstance(conf, bool) or not isinstance(conf, int | float | np.number) or not 0 < float(conf) < 100:
        raise ParameterError(f"conf={conf!r} must be a confidence level in percent, in (0, 100)")
    rule = one_of(dof, "dof", ("exact", "ltpda"), opname="psdconf")
    nu = _spectrum_dof(spectrum, "psdconf")
    if rule == "ltpda":
        nu = _ltpda_dof(spectrum) if spectrum.procinfo.get("method") == "welch" else np.round(nu)
    p = float(conf) / 100.0
    amplitude = spectrum.procinfo["scale"] in ("ASD", "AS")
    power = spectrum.y**2 if amplitude else spectrum.y
    lower = nu * power / scipy.stats.chi2.ppf((1.0 + p) / 2.0, nu)
    upper = nu * power / scipy.stats.chi2.ppf((1.0 - p) / 2.0, nu)
    if amplitude:
        lower, upper = np.sqrt(lower), np.sqrt(upper)
    info = {"conf": float(conf), "dof": nu}
    common = {"f": spectrum.f, "yunits": spectrum.yunits, "fs": spectrum.fs}
    return (FrequencySeries._build(lower, name=part(spectrum.name, f"lower {conf:g}%"), procinfo=info, **common),
            FrequencySeries._build(upper, name=part(spectrum.name, f"upper {conf:g}%"), procinfo=info, **common))


@operation("linedetect", category="spectral", methods=(FrequencySeries,))
def linedetect(spectrum: FrequencySeries, *, thresh: float = 10.0, bw: int = 21, n: int = 10,
               fsearch: tuple[float, float] | list[float] | None = None) -> FrequencySeries:
    """Spectral lines: peaks standing ``thresh`` times above a running-median floor.

    Parameters
    ----------
    spectrum : FrequencySeries
        A real spectrum (PSD, ASD, ...), evenly or log-spaced.
    thresh : float
        Minimum ratio of a line's bin to the floor (default 10).
    bw : int
        Width of the running median that estimates the floor, in bins (odd,
        default 21); wider than the lines, narrower than the floor's features.
    n : int
        At most this many lines (the strongest), default 10.
    fsearch : (fmin, fmax), optional
        Search band in Hz (default: all).

    Returns
    -------
    FrequencySeries
        The spectrum's values at the line peaks, sorted by frequency;
        ``procinfo["ratio"]`` (height over floor), ``procinfo["floor"]`` and
        ``procinfo["index"]`` (bin index in the input).

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> t = np.arange(20000) / 10
    >>> x = lt.TimeSeries(np.sin(2*np.pi*1.5*t) + np.random.default_rng(1).standard_normal(t.size), fs=10)
    >>> lines = x.psd(navs=10).linedetect()
    >>> [round(float(f), 2) for f in lines.f]
    [1.5]
    """
    if not isinstance(spectrum, FrequencySeries) or spectrum.is_complex:
        what = "a complex FrequencySeries" if isinstance(spectrum, FrequencySeries) else type(spectrum).__name__
        raise ParameterTypeError(f"linedetect: spectrum= needs a real FrequencySeries (a PSD or ASD), "
                                 f"got {what}")
    if isinstance(thresh, bool) or not isinstance(thresh, int | float | np.number) or not float(thresh) > 1:
        raise ParameterError(f"thresh={thresh!r} must be a ratio > 1")
    bw = check_positive_int(bw, "bw", 3)
    if bw % 2 == 0:
        raise ParameterError(f"bw={bw} must be odd")
    n = check_positive_int(n, "n")
    y, f = spectrum.y, spectrum.f
    band = np.ones(f.size, dtype=bool)
    if fsearch is not None:
        if not isinstance(fsearch, list | tuple) or len(fsearch) != 2 or not fsearch[0] < fsearch[1]:
            raise ParameterError(f"fsearch={fsearch!r} must be (fmin, fmax) with fmin < fmax")
        band = (f >= fsearch[0]) & (f <= fsearch[1])
    floor = scipy.ndimage.median_filter(y, size=bw, mode="nearest")
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(floor > 0, y / floor, 0.0)
    above = (ratio > float(thresh)) & band
    # group runs of neighbouring bins above the threshold; each run is one line at its maximum
    idx = np.flatnonzero(above)
    peaks = []
    if idx.size:
        runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
        peaks = [int(r[np.argmax(y[r])]) for r in runs]
    peaks = sorted(sorted(peaks, key=lambda i: -ratio[i])[:n])
    sel = np.array(peaks, dtype=np.int64)
    info = {"ratio": ratio[sel], "floor": floor[sel], "index": sel, "thresh": float(thresh), "bw": bw}
    return FrequencySeries._build(y[sel], f=f[sel], yunits=spectrum.yunits, fs=spectrum.fs,
                                  name=derived("lines", spectrum.name), procinfo=info)

