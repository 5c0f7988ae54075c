"""Welch-family estimators: ``psd``, ``asd``, ``cpsd``, ``tfe``, ``cohere``.

Thin operation wrappers: they check parameters, call the pure-array code of
:mod:`pyltpda.spectral._welch`, attach units and build
:class:`~pyltpda.objects.frequencyseries.FrequencySeries` results.

Conventions (LTPDA's unless said otherwise, written out):

* one-sided spectra, ``PSD = 2 ⟨|X|²⟩ / (fs Σw²)``, ``PS = 2 ⟨|X|²⟩ / (Σw)²``
  (DC and, for even ``nfft``, Nyquist are not doubled), where
  ``X = Σ w[n] x[n] e^{-2πikn/nfft}`` of each detrended segment;
* ``cpsd(a, b) = 2 ⟨conj(A)·B⟩ / (fs Σw²)`` and ``tfe(a, b) = cpsd(a, b)/psd(a)``,
  the response of ``b`` to ``a`` (other over self), as ``scipy.signal``.  LTPDA's
  ``cpsd`` is ``⟨A·conj(B)⟩``, the conjugate: ``convention="ltpda"`` gives it;
  its ``tfe`` is the same as ours;
* segment length from ``navs`` and overlap in samples by LTPDA's rules
  (:func:`nfft_from_navs`, :func:`overlap_samples`, MATLAB rounding);
* all bins from f = 0 are kept; ``drop_window_bins=True`` drops the window's
  ``skip`` lowest bins as LTPDA's default does;
* ``dy`` is the standard deviation of the averaged estimate: the spread of
  the segment periodograms over ``sqrt(navs)`` (a single segment: the
  estimate itself, as for a χ² with 2 degrees of freedom).
"""

from __future__ import annotations

import math
from typing import Any

import astropy.units as u
import numpy as np

from pyltpda._docs import fill_doc, parameter_entries
from pyltpda._progress import progress as progress_bar
from pyltpda.errors import ParameterError
from pyltpda.history.registry import get_operation, operation
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.naming import derived
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.spectral._common import (
    check_olap,
    check_pair,
    check_positive_int,
    check_scale,
    check_series,
    scaled_units,
    to_amplitude,
)
from pyltpda.spectral._detrend import check_order
from pyltpda.spectral._welch import onesided_factor, plan_segments, welch_sums
from pyltpda.spectral.windows import DEFAULT_WINDOW, Window, resolve_window
from pyltpda.validation import as_bool, one_of, sampling_rate

__all__ = ["asd", "cohere", "cpsd", "nfft_from_navs", "overlap_samples", "plan_welch", "psd", "tfe"]

_PROGRESS_SAMPLES = 1 << 25


def matlab_round(x: float) -> int:
    """Round half away from zero, as MATLAB's ``round`` (Python's ``round`` rounds half to even)."""
    return math.floor(abs(x) + 0.5) * (1 if x >= 0 else -1)


def overlap_samples(olap: float, nfft: int) -> int:
    """Samples shared by consecutive segments: LTPDA's ``round(olap·nfft/100)``, at most nfft − 1."""
    return min(matlab_round(olap * nfft / 100.0), nfft - 1)


def nfft_from_navs(n: int, navs: int, olap: float) -> int:
    """Segment length giving at least ``navs`` averages of ``n`` samples (LTPDA's rule).

    ``L = round(n / (navs (1 − ξ) + ξ))`` with ξ the overlap fraction, then ``L``
    decreases by one while ``fix((n − round(L ξ)) / (L − round(L ξ))) < navs``
    (MATLAB rounding, half away from zero).  ``navs = 1`` is the whole series.
    """
    if navs == 1:
        return n
    xi = olap / 100.0
    length = matlab_round(n / (navs * (1.0 - xi) + xi))
    while length >= 2:
        noverlap = matlab_round(length * xi)
        step = length - noverlap
        if step >= 1 and (n - noverlap) // step >= navs:
            return length
        length -= 1
    raise ParameterError(f"navs={navs} cannot be met with {n} samples and olap={olap:g}%")


def plan_welch(n: int, *, nfft: int | None, navs: int | None, win: Any,
               olap: float | None) -> tuple[Window, int, int, int, float]:
    """Resolve segment length, overlap and number of averages.

    Returns ``(window, nfft, noverlap, nseg, olap)``.  With neither ``nfft``
    nor ``navs`` the whole series is one segment (LTPDA's default).  With
    ``navs``, LTPDA's rule (:func:`nfft_from_navs`).  The overlap in samples is
    LTPDA's ``round(olap·nfft/100)``, rounding half away from zero.
    """
    if nfft is not None and navs is not None:
        raise ParameterError(f"give nfft={nfft!r} or navs={navs!r}, not both")
    probe = resolve_window(win, 8)
    ov = check_olap(olap, probe)
    if navs is not None:
        navs = check_positive_int(navs, "navs")
        nfft = nfft_from_navs(n, navs, ov)
    elif nfft is None:
        nfft = n
    nfft = check_positive_int(nfft, "nfft", 2)
    if nfft > n:
        raise ParameterError(f"nfft={nfft} must be <= len(data)={n}")
    noverlap = overlap_samples(ov, nfft)
    _, nseg = plan_segments(n, nfft, noverlap)
    return resolve_window(win, nfft), nfft, noverlap, nseg, ov


def _estimate(x: np.ndarray, y: np.ndarray | None, fs: float, want: tuple[str, ...], *, nfft: Any,
              navs: Any, win: Any, olap: Any, order: Any, progress: Any, desc: str) -> tuple[Any, ...]:
    order = check_order(order)
    window, nfft, noverlap, nseg, ov = plan_welch(x.size, nfft=nfft, navs=navs, win=win, olap=olap)
    if order > 0 and nfft <= order:
        raise ParameterError(f"order={order} needs nfft > {order} (nfft={nfft})")
    step = nfft - noverlap
    enabled = None if progress is None else as_bool(progress, "progress")
    if enabled is None and nseg * nfft < _PROGRESS_SAMPLES:
        enabled = False
    with progress_bar(total=nseg, desc=desc, enabled=enabled) as bar:
        sums = welch_sums(x, y, nfft=nfft, step=step, nseg=nseg, w=window.values, order=order,
                          want=want, progress_bar=bar)
    info = {"win": window.name, "win_params": dict(window.params), "nfft": nfft, "olap": ov,
            "noverlap": noverlap, "order": order, "navs": nseg, "method": "welch"}
    f = np.fft.rfftfreq(nfft, 1.0 / fs)
    return sums, window, f, info


def _density(sums: Any, key: str, window: Window, fs: float, scale: str) -> tuple[np.ndarray, np.ndarray]:
    fac = onesided_factor(window.n)
    norm = fac / (fs * window.s2) if scale in ("PSD", "ASD") else fac / window.s1**2
    return sums[key].mean * norm, sums[key].std_of_mean() * norm


def check_convention(convention: Any) -> str:
    """``"pyltpda"`` (⟨conj(X)·Y⟩, as scipy.signal.csd) or ``"ltpda"`` (LTPDA's function)."""
    return one_of(convention, "convention", ("pyltpda", "ltpda"))


def _dropped(window: Window, drop: Any, info: dict[str, Any], f: np.ndarray,
             *arrays: np.ndarray | None) -> tuple[Any, ...]:
    """Apply ``drop_window_bins``: remove the window's ``skip`` lowest bins (LTPDA's default)."""
    skip = window.skip if as_bool(drop, "drop_window_bins") else 0
    info["dropped_bins"] = skip
    if skip == 0:
        return (f, *arrays)
    if skip >= f.size:
        raise ParameterError(f"drop_window_bins=True removes the {skip} lowest bins of {window.name}, "
                             f"but nfft={window.n} gives only {f.size} bins")
    return (f[skip:], *(None if a is None else a[skip:] for a in arrays))


@operation("psd", category="spectral", methods=(TimeSeries,))
def psd(ts: TimeSeries, *, nfft: int | None = None, navs: int | None = None, win: Any = DEFAULT_WINDOW,
        olap: float | None = None, order: int = 0, scale: str = "PSD", drop_window_bins: bool = False,
        progress: bool | None = None) -> FrequencySeries:
    """Welch-averaged one-sided power spectral density (LTPDA ``ao/psd``).

    Parameters
    ----------
    ts : TimeSeries
        Real, evenly sampled, finite data.
    nfft : int, optional
        Segment length.  Default: the whole series (LTPDA's default), or
        as set by ``navs``.
    navs : int, optional
        Desired number of averages; sets nfft by LTPDA's rule:
        ``round(N / (navs (1 − ξ) + ξ))`` (ξ the overlap fraction), shortened
        one sample at a time until ``navs`` segments fit.  Give ``nfft`` or
        ``navs``, not both.
    win : str, dict or Window
        Window (default ``"BH92"``, Blackman-Harris 92 dB: −92 dB side lobes
        keep leakage far below the noise of steep spectra).  A window with
        parameters is a dict, e.g. ``{"name": "Kaiser", "psll": 150}``.
    olap : float, optional
        Segment overlap in percent, [0, 100); default the window's
        recommended overlap (ROV).
    order : int
        Detrend each segment with a polynomial of this degree (−1: none,
        0: mean (default), 1: line, ... 10).
    scale : {"PSD", "ASD", "PS", "AS"}
        Spectral density (units²/Hz), its square root (units/√Hz), power
        spectrum (units²: a sine of amplitude ``A`` peaks at ``A²/2``) or
        amplitude spectrum (units: the sine peaks at its rms ``A/√2``).
    drop_window_bins : bool
        Drop the window's ``skip`` lowest frequency bins, those within the
        main lobe of DC (4 for BH92, 0 for every other window), as LTPDA's
        "Drop Window Samples" does by default.  Default False: every Welch
        estimate starts at f = 0 with bin ``k`` at ``k·fs/nfft``, whatever
        the window, so estimates made with different windows share a grid.
    progress : bool, optional
        Show a progress bar (default: only for long estimates on a terminal).

    Returns
    -------
    FrequencySeries
        With ``enbw`` (Hz), ``navs``, ``dy`` (standard deviation of the
        estimate) and ``procinfo`` holding the window, nfft, overlap, order.

    Examples
    --------
    >>> import pyltpda as lt
    >>> x = lt.TimeSeries.randn(fs=10, nsecs=2000, seed=1, yunits="m")
    >>> s = x.psd(navs=10)
    >>> s.yunits, s.navs
    (Unit("m2 / Hz"), 10)
    >>> bool(abs(s.y[1:-1].mean() / 0.2 - 1) < 0.05)   # white noise: 2 sigma^2 / fs
    True
    """
    scale = check_scale(scale)
    x = check_series(ts, "psd")
    fs = sampling_rate(ts, "psd")
    sums, window, f, info = _estimate(x, None, fs, ("xx",), nfft=nfft, navs=navs, win=win, olap=olap,
                                      order=order, progress=progress, desc="psd")
    p, dp = _density(sums, "xx", window, fs, "PSD" if scale in ("PSD", "ASD") else "PS")
    if scale in ("ASD", "AS"):
        p, dp = to_amplitude(p, dp)
    info["scale"] = scale
    f, p, dp = _dropped(window, drop_window_bins, info, f, p, dp)
    return FrequencySeries._build(p, f=f, yunits=scaled_units(ts.yunits, scale), fs=fs, dy=dp,
                                  enbw=window.enbw(fs), navs=info["navs"],
                                  name=derived(scale.lower(), ts.name), procinfo=info)



#: The Welch parameters of every estimator (psd's text), and the pair of series of the cross ones.
_WELCH_DOC = parameter_entries(psd, ["nfft", "navs", "win", "olap", "order"])
_DROP_PROGRESS_DOC = parameter_entries(psd, ["drop_window_bins", "progress"])
_PAIR_DOC = """ts : TimeSeries
    The first series (X): real, evenly sampled, finite.
other : TimeSeries
    The second series (Y): real, finite, aligned with ``ts`` (same sampling rate, start
    time and length)."""


@operation("asd", category="spectral", methods=(TimeSeries,))
@fill_doc(ts=parameter_entries(psd, ["ts"]), welch=_WELCH_DOC, rest=_DROP_PROGRESS_DOC)
def asd(ts: TimeSeries, *, nfft: int | None = None, navs: int | None = None, win: Any = DEFAULT_WINDOW,
        olap: float | None = None, order: int = 0, drop_window_bins: bool = False,
        progress: bool | None = None) -> FrequencySeries:
    """Amplitude spectral density: ``psd(..., scale="ASD")`` (units/√Hz).

    Parameters
    ----------
    %(ts)s
    %(welch)s
    %(rest)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> x = lt.TimeSeries.randn(fs=10, nsecs=1000, seed=2, yunits="m")
    >>> x.asd(navs=4).yunits
    Unit("m / Hz(1/2)")
    """
    check_series(ts, "asd")  # so that bad data is reported by asd, not by the psd it delegates to
    return get_operation("psd").func(ts, nfft=nfft, navs=navs, win=win, olap=olap, order=order, scale="ASD",
                              drop_window_bins=drop_window_bins,
                              progress=progress)._replace(name=derived("asd", ts.name))



@operation("cpsd", category="spectral", methods=(TimeSeries,))
@fill_doc(pair=_PAIR_DOC, welch=_WELCH_DOC, rest=_DROP_PROGRESS_DOC)
def cpsd(ts: TimeSeries, other: TimeSeries, *, nfft: int | None = None, navs: int | None = None,
         win: Any = DEFAULT_WINDOW, olap: float | None = None, order: int = 0, scale: str = "PSD",
         convention: str = "pyltpda", drop_window_bins: bool = False,
         progress: bool | None = None) -> FrequencySeries:
    """Cross-spectral density ``2 ⟨conj(X)·Y⟩ / (fs Σw²)`` of ``ts`` (X) and ``other`` (Y).

    Units: ``ts.yunits · other.yunits / Hz``.  ``cpsd(a, a)`` equals ``psd(a)``.

    Parameters
    ----------
    %(pair)s
    %(welch)s
    scale : {"PSD", "PS"}
        Cross-spectral density (``ts.yunits · other.yunits / Hz``, default) or cross
        power spectrum (``ts.yunits · other.yunits``), case-insensitive.
    convention : {"pyltpda", "ltpda"}
        ``"pyltpda"`` (default): ``⟨conj(X)·Y⟩``, as ``scipy.signal.csd``,
        so that ``cpsd(a, b) / psd(a)`` is the transfer function from a to
        b (what :func:`tfe` returns).  ``"ltpda"``: LTPDA's ``⟨X·conj(Y)⟩``,
        the complex conjugate (the phase flips sign).
    %(rest)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.TimeSeries.randn(fs=10, nsecs=500, seed=3, yunits="m")
    >>> b = lt.TimeSeries.randn(fs=10, nsecs=500, seed=4, yunits="V")
    >>> c = a.cpsd(b, navs=8)
    >>> c.yunits == lt.parse_unit("m V Hz^-1"), c.is_complex
    (True, True)
    """
    scale = check_scale(scale, ("PSD", "PS"))
    convention = check_convention(convention)
    x, y = check_pair(ts, other, "cpsd")
    fs = sampling_rate(ts, "cpsd")
    sums, window, f, info = _estimate(x, y, fs, ("xy",), nfft=nfft, navs=navs, win=win, olap=olap,
                                      order=order, progress=progress, desc="cpsd")
    p, dp = _density(sums, "xy", window, fs, scale)
    if convention == "ltpda":
        p = p.conj()
    info["scale"] = scale
    info["convention"] = convention
    f, p, dp = _dropped(window, drop_window_bins, info, f, p, dp)
    unit = ts.yunits * other.yunits / (u.Hz if scale == "PSD" else 1)
    return FrequencySeries._build(p, f=f, yunits=unit, fs=fs, dy=dp, enbw=window.enbw(fs),
                                  navs=info["navs"], name=derived("cpsd", ts.name, other.name), procinfo=info)



def _three(ts: TimeSeries, other: TimeSeries, where: str, **kw: Any) -> tuple[Any, ...]:
    x, y = check_pair(ts, other, where)
    fs = sampling_rate(ts, where)
    return _estimate(x, y, fs, ("xx", "yy", "xy"), desc=where, **kw)


def _coherence_sq(sums: Any) -> np.ndarray:
    sxx, syy, sxy = sums["xx"].mean, sums["yy"].mean, sums["xy"].mean
    with np.errstate(divide="ignore", invalid="ignore"):
        g2 = (sxy.real**2 + sxy.imag**2) / (sxx * syy)
    return np.where(np.isfinite(g2), np.minimum(g2, 1.0), 0.0)


@operation("tfe", category="spectral", methods=(TimeSeries,))
@fill_doc(pair=_PAIR_DOC.replace("(X)", "(X, the input)").replace("(Y)", "(Y, the output)"),
          welch=_WELCH_DOC, rest=_DROP_PROGRESS_DOC)
def tfe(ts: TimeSeries, other: TimeSeries, *, nfft: int | None = None, navs: int | None = None,
        win: Any = DEFAULT_WINDOW, olap: float | None = None, order: int = 0,
        drop_window_bins: bool = False, progress: bool | None = None) -> FrequencySeries:
    """Transfer-function estimate from ``ts`` (input) to ``other`` (output): ``Sxy / Sxx``.

    Complex, in ``other.yunits / ts.yunits``: ``⟨conj(X)·Y⟩ / ⟨|X|²⟩`` (X of
    ``ts``, Y of ``other``), the same in LTPDA.  ``dy`` is the standard
    deviation of the magnitude from the coherence γ² (Bendat & Piersol):
    ``|T| sqrt((1 − γ²) / (2 navs γ²))``; LTPDA's differs (see the LTPDA page
    of the documentation).

    Parameters
    ----------
    %(pair)s
    %(welch)s
    %(rest)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.TimeSeries.randn(fs=10, nsecs=500, seed=5, yunits="N")
    >>> t = a.tfe(a * lt.CData(3.0, yunits="m N^-1"), navs=8)
    >>> bool(abs(t.y - 3).max() < 1e-9), t.yunits
    (True, Unit("m / N"))
    """
    sums, window, f, info = _three(ts, other, "tfe", nfft=nfft, navs=navs, win=win, olap=olap,
                                   order=order, progress=progress)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = sums["xy"].mean / sums["xx"].mean
    t = np.where(np.isfinite(t), t, 0.0)
    g2 = _coherence_sq(sums)
    with np.errstate(divide="ignore", invalid="ignore"):
        dy = np.abs(t) * np.sqrt((1.0 - g2) / (2.0 * info["navs"] * g2))
    dy = np.where(np.isfinite(dy), dy, 0.0)
    f, t, dy = _dropped(window, drop_window_bins, info, f, t, dy)
    return FrequencySeries._build(t, f=f, yunits=other.yunits / ts.yunits, fs=ts.fs, dy=dy,
                                  enbw=window.enbw(ts.fs), navs=info["navs"],
                                  name=derived("tfe", ts.name, other.name), procinfo=info)



@operation("cohere", category="spectral", methods=(TimeSeries,))
@fill_doc(pair=_PAIR_DOC, welch=_WELCH_DOC, rest=_DROP_PROGRESS_DOC)
def cohere(ts: TimeSeries, other: TimeSeries, *, nfft: int | None = None, navs: int | None = None,
           win: Any = DEFAULT_WINDOW, olap: float | None = None, order: int = 0, type: str = "MS",
           drop_window_bins: bool = False, progress: bool | None = None) -> FrequencySeries:
    """Coherence of ``ts`` and ``other``: magnitude-squared (``type="MS"``) or complex (``"C"``).

    ``MS``: ``|Sxy|² / (Sxx Syy)`` in [0, 1], with ``dy = √2 γ (1 − γ²) / √navs``
    (Bendat & Piersol); ``C``: ``Sxy / sqrt(Sxx Syy)`` with ``Sxy = ⟨conj(X)·Y⟩``
    (no ``dy``), as LTPDA's Welch ``cohere``, whose default type is ``"C"``.

    Parameters
    ----------
    %(pair)s
    %(welch)s
    type : {"MS", "C"}
        Magnitude-squared coherence in [0, 1] (default) or complex coherence,
        case-insensitive.
    %(rest)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.TimeSeries.randn(fs=10, nsecs=500, seed=6)
    >>> c = a.cohere(a, navs=8)
    >>> bool(abs(c.y - 1).max() < 1e-12)
    True
    """
    if not isinstance(type, str) or type.upper() not in ("MS", "C"):
        raise ParameterError(f"type={type!r} must be 'MS' (magnitude squared) or 'C' (complex)")
    kind = type.upper()
    sums, window, f, info = _three(ts, other, "cohere", nfft=nfft, navs=navs, win=win, olap=olap,
                                   order=order, progress=progress)
    g2 = _coherence_sq(sums)
    info["type"] = kind
    if kind == "MS":
        y = g2
        dy = np.sqrt(2.0) * np.sqrt(g2) * (1.0 - g2) / np.sqrt(info["navs"])
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            y = sums["xy"].mean / np.sqrt(sums["xx"].mean * sums["yy"].mean)
        y = np.where(np.isfinite(y), y, 0.0)
        dy = None
    f, y, dy = _dropped(window, drop_window_bins, info, f, y, dy)
    return FrequencySeries._build(y, f=f, yunits="", fs=ts.fs, dy=dy, enbw=window.enbw(ts.fs),
                                  navs=info["navs"], name=derived("cohere", ts.name, other.name),
                                  procinfo=info)

