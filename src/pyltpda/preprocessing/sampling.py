"""Changing the sample grid: interp, interpmissing, resample, downsample, upsample, fixfs,
consolidate, heterodyne, delay."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy import signal as _signal

from pyltpda._docs import fill_doc
from pyltpda.errors import ParameterError, ParameterTypeError, XAxisError
from pyltpda.history.registry import operation
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.naming import part
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.objects.xydata import XYData
from pyltpda.preprocessing import _kernels as K
from pyltpda.preprocessing._common import (
    check_even,
    check_finite,
    check_series,
    like,
    seconds_between,
)
from pyltpda.units import display_unit
from pyltpda.validation import as_bool, as_float, as_float_array, as_int, check_size, one_of

__all__ = ["consolidate", "delay", "downsample", "dsmean", "fixfs", "heterodyne", "interp", "interpmissing",
           "resample", "upsample"]

_SERIES = (TimeSeries, FrequencySeries, XYData)
#: Default stop-band attenuation (dB) of the anti-alias filters.
DEFAULT_ATTEN = 100.0
#: Default pass-band edge of the anti-alias filters, as a fraction of the lower Nyquist frequency.
DEFAULT_PASSBAND = 0.8


#: The highest Butterworth order of :func:`heterodyne`'s low-pass filter.
MAX_HETERODYNE_ORDER = 50
#: The highest order of :func:`delay`'s Lagrange interpolation FIR.
MAX_LAGRANGE_ORDER = 1000


#: The anti-alias filter's parameters (resample, downsample, fixfs, consolidate).
_ANTIALIAS_DOC = """atten : float
    Stop-band attenuation of the anti-alias FIR in dB, in [10, 400] (default 100); more
    attenuation means more taps.
passband : float
    Pass-band edge as a fraction of the lower Nyquist frequency, in (0, 1) (default 0.8):
    the transition band runs from there to that Nyquist frequency."""
_INTERP_METHOD_DOC = """method : {"linear", "spline", "pchip", "nearest", "previous", "next"}
    Interpolation: piecewise linear (default), cubic spline, shape-preserving cubic
    (PCHIP), or the nearest / previous / next sample; case-insensitive."""


def _method(method: str) -> str:
    return one_of(method, "method", K.METHODS)


def _antialias(atten: Any, passband: Any, opname: str) -> tuple[float, float]:
    """The anti-alias filter's stop-band attenuation (dB) and pass-band fraction, checked."""
    return (as_float(atten, "atten", minimum=10.0, maximum=400.0, opname=opname),
            as_float(passband, "passband", minimum=0.0, maximum=1.0, low="exclusive", high="exclusive",
                     opname=opname))


def _check_output(n: float, what: str, opname: str) -> None:
    check_size(n, what, opname=opname)


def _grid(x0: float, x1: float, fs: float) -> np.ndarray:
    n = int(np.floor((x1 - x0) * fs * (1 + 1e-12) + 1e-9)) + 1
    return x0 + np.arange(n) / fs


def _need_two(obj: Any, opname: str) -> None:
    if len(obj) < 2:
        raise ParameterError(f"{opname}: needs at least 2 samples, {obj.name!r} has {len(obj)}")


def _interp_values(obj: Any, xnew: np.ndarray, method: str, extrapolate: bool, opname: str) -> np.ndarray:
    x = obj.x
    _need_two(obj, opname)
    if not extrapolate and xnew.size:
        eps = 1e-9 * max(1.0, abs(float(x[-1])), abs(float(x[0])))
        lo, hi = float(xnew.min()), float(xnew.max())
        if lo < x[0] - eps or hi > x[-1] + eps:
            unit = display_unit(obj.xunits)
            raise ParameterError(f"{opname}: the new x grid ({lo:g} to {hi:g} [{unit}]) reaches beyond "
                                 f"the data ({float(x[0]):g} to {float(x[-1]):g} [{unit}]); "
                                 "pass extrapolate=True to extrapolate")
        xnew = np.clip(xnew, x[0], x[-1])
    return K.interpolate(x, obj.y, xnew, method, extrapolate)


@operation("interp", category="preprocessing", methods=_SERIES)
@fill_doc(method=_INTERP_METHOD_DOC)
def interp(obj: Any, *, x: Any = None, fs: float | None = None, method: str = "linear",
           extrapolate: bool = False) -> Any:
    """Interpolate onto a new x grid or a new sampling frequency.

    Parameters
    ----------
    obj : TimeSeries, FrequencySeries or XYData
        The data, finite, at least 2 samples.
    x : array_like or Series, optional
        The new x values (seconds from ``t0`` for a time series), finite and
        strictly increasing, or a series whose samples give them (for a TimeSeries,
        at the same absolute times).  Give ``x`` or ``fs``.
    fs : float or Quantity, optional
        New sampling frequency in Hz (> 0; time series only): samples from the first
        sample to the last.
    %(method)s
    extrapolate : bool
        Allow points beyond the data (default False: they raise ParameterError).

    Uncertainties ``dy`` are not interpolated (the result has none).

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries([0.0, 2.0, 4.0], fs=1, yunits="m")
    >>> ts.interp(fs=2).y
    array([0., 1., 2., 3., 4.])
    >>> ts.interp(x=[0.25, 1.5]).y
    array([0.5, 3. ])
    """
    check_series(obj, "interp", _SERIES)
    _method(method)
    check_finite(obj, "interp")
    if (x is None) == (fs is None):
        raise ParameterError("interp: give exactly one of x and fs")
    extrapolate = as_bool(extrapolate, "extrapolate", opname="interp")
    if fs is not None:
        f = as_float(fs, "fs", minimum=0, low="exclusive", unit="Hz", opname="interp")
        if not isinstance(obj, TimeSeries):
            raise ParameterTypeError("interp: fs= is for time series; give x= for spectra and XYData")
        _need_two(obj, "interp")
        _check_output((float(obj.x[-1]) - float(obj.x[0])) * f, f"fs={fs!r} over {obj.nsecs:g} s", "interp")
        xnew = _grid(float(obj.x[0]), float(obj.x[-1]), f)
        return like(obj, _interp_values(obj, xnew, method, extrapolate, "interp"), fs=f,
                    toffset=float(obj.x[0]))
    if isinstance(x, TimeSeries | FrequencySeries | XYData):
        xnew = np.asarray(x.x, dtype=np.float64)
        if isinstance(x, TimeSeries) and isinstance(obj, TimeSeries):
            xnew = xnew + seconds_between(obj.t0, x.t0)
    else:
        xnew = as_float_array(x, "x", ndim=None, finite=False, opname="interp").reshape(-1)  # a copy
    if xnew.size == 0 or not np.all(np.isfinite(xnew)):
        raise ParameterError("interp: x must be a non-empty array of finite values")
    if xnew.size > 1 and np.any(np.diff(xnew) <= 0):
        raise ParameterError("interp: x must be strictly increasing")
    return like(obj, _interp_values(obj, xnew, method, extrapolate, "interp"), x=xnew)


@operation("interpmissing", category="preprocessing", methods=(TimeSeries, FrequencySeries, XYData))
@fill_doc(method=_INTERP_METHOD_DOC)
def interpmissing(obj: Any, *, method: str = "linear", d: float | None = 1.5,
                  extrapolate: bool = False) -> Any:
    """Fill missing samples: NaN values, and (unevenly sampled data) gaps in time.

    NaN samples are replaced by interpolating the finite samples (``method``).
    For an unevenly sampled TimeSeries, every interval longer than ``d`` times
    the median sampling interval gets the missing samples on that grid
    (LTPDA ``interpmissing``), so data from which samples were dropped becomes
    evenly sampled again.  ``d=None`` only fills NaNs.

    Parameters
    ----------
    obj : TimeSeries, FrequencySeries or XYData
        The data, with at least 2 finite samples.
    %(method)s
    d : float, optional
        Gap threshold as a multiple of the median sampling interval, > 0 (default 1.5);
        None: only NaNs are filled.
    extrapolate : bool
        Allow missing samples at the ends to be extrapolated (default False: they raise
        ParameterError).

    Examples
    --------
    >>> import pyltpda as lt, numpy as np
    >>> lt.TimeSeries([0.0, np.nan, 2.0, 3.0], fs=1).interpmissing().y
    array([0., 1., 2., 3.])
    >>> filled = lt.TimeSeries([0.0, 1.0, 2.0, 5.0, 6.0], x=[0.0, 1.0, 2.0, 5.0, 6.0]).interpmissing()
    >>> filled.fs, filled.y
    (1.0, array([0., 1., 2., 3., 4., 5., 6.]))
    """
    check_series(obj, "interpmissing", _SERIES)
    _method(method)
    extrapolate = as_bool(extrapolate, "extrapolate", opname="interpmissing")
    if d is not None:
        d = as_float(d, "d", minimum=0, low="exclusive", opname="interpmissing")
    y = obj.y
    x = obj.x
    good = np.isfinite(y)
    if good.sum() < 2:
        raise ParameterError(f"interpmissing: {obj.name!r} has fewer than 2 finite samples")
    xnew = x
    if d is not None and isinstance(obj, TimeSeries) and obj.fs is None and len(obj) >= 3:
        dt = np.diff(x)
        step = float(np.median(dt))
        gaps = np.flatnonzero(dt > float(d) * step)
        if gaps.size:
            missing = np.rint(dt[gaps] / step).astype(np.int64) - 1
            extra = np.concatenate([x[g] + step * np.arange(1, m + 1) for g, m in zip(gaps, missing, strict=True)
                                    if m > 0] or [np.empty(0)])
            xnew = np.sort(np.concatenate([x, extra]))
    if good.all() and xnew is x:
        return obj._replace()
    xs, ys = x[good], y[good]
    if not extrapolate and (not good[0] or not good[-1]):
        i = int(np.flatnonzero(~good)[0]) if not good[0] else int(np.flatnonzero(~good)[-1])
        raise ParameterError(f"interpmissing: sample {i} (x = {float(x[i]):g}) at the edge is missing "
                             "and cannot be interpolated; pass extrapolate=True")
    ynew = K.interpolate(xs, ys, xnew, method, extrapolate)
    if xnew is x:
        ynew = np.where(good, y, ynew)
        return like(obj, ynew, x=None if isinstance(obj, TimeSeries) and obj.fs else x,
                    dy=None if obj.dy is None else np.where(good, obj.dy, np.nan))
    return like(obj, ynew, x=xnew)


def _rate(ts: TimeSeries) -> float:
    if ts.fs is not None:
        return ts.fs
    if len(ts) < 2:
        raise ParameterError(f"{ts.name!r} has fewer than 2 samples: no sampling rate")
    return 1.0 / float(np.median(np.diff(ts.x)))


def _factor(fs_in: float, fs_out: Any, opname: str) -> tuple[int, int]:
    f = as_float(fs_out, "fs", minimum=0, low="exclusive", unit="Hz", opname=opname)
    try:
        up, down = K.rational_factor(f / fs_in, name=f"fs/fs_in = {f:g}/{fs_in:g}")
    except ValueError as exc:
        raise ParameterError(f"{opname}: fs={fs_out!r}: {exc}; use fixfs to interpolate instead") from None
    _check_output(20.0 * max(up, down), f"fs={fs_out!r} (anti-alias filter for up={up}, down={down})",
                  opname)
    return up, down


@operation("resample", category="preprocessing", methods=(TimeSeries,))
@fill_doc(antialias=_ANTIALIAS_DOC)
def resample(ts: TimeSeries, fs: float, *, atten: float = DEFAULT_ATTEN,
             passband: float = DEFAULT_PASSBAND, padtype: str = "line") -> TimeSeries:
    """Resample to ``fs`` by a rational factor up/down, with an anti-alias filter.

    Polyphase filtering (:func:`scipy.signal.resample_poly`) with a linear-phase
    Kaiser-window FIR: stop band from the lower Nyquist frequency on, attenuated
    by ``atten`` dB; pass band up to ``passband`` × that Nyquist frequency.  The
    filter has no delay: the first sample keeps its time.  ``padtype`` is how the
    data is extended beyond its ends for the filter ("line", "constant" (zeros,
    as MATLAB), "mean", "edge", ...).

    Parameters
    ----------
    ts : TimeSeries
        Evenly sampled, finite data.
    fs : float or Quantity
        The new sampling frequency in Hz, > 0; ``fs / ts.fs`` must be a rational number
        with a moderate numerator and denominator (use :func:`fixfs` otherwise).
    %(antialias)s
    padtype : str
        Extension of the data beyond its ends for the filter (:func:`scipy.signal.resample_poly`):
        ``"line"`` (default), ``"constant"``, ``"mean"``, ``"median"``, ``"maximum"``,
        ``"minimum"``, ``"wrap"``, ``"edge"``, ``"smooth"``, ``"symmetric"`` or
        ``"reflect"``; case-insensitive.

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries.sine(fs=10, nsecs=100, f=0.5, yunits="m")
    >>> r = ts.resample(4)
    >>> r.fs, len(r), r.yunits
    (4.0, 400, Unit("m"))
    """
    rate = check_even(ts, "resample")
    check_finite(ts, "resample")
    up, down = _factor(rate, fs, "resample")
    atten, passband = _antialias(atten, passband, "resample")
    padtype = one_of(padtype, "padtype", ("line", "constant", "mean", "median", "maximum", "minimum",
                                          "wrap", "edge", "smooth", "symmetric", "reflect"),
                     opname="resample")
    _check_output(len(ts) * up / down, f"fs={fs!r} × {ts.nsecs:g} s", "resample")
    taps = K.antialias_taps(up, down, atten=atten, passband=passband)
    y = K.resample_rational(ts.y, up, down, taps, padtype)
    return like(ts, y, fs=rate * up / down, procinfo={"up": up, "down": down, "ntaps": int(taps.size)})


def _check_int(value: Any, name: str, opname: str, minimum: int) -> int:
    return as_int(value, name, minimum=minimum, opname=opname)


@operation("downsample", category="preprocessing", methods=(TimeSeries,))
@fill_doc(antialias=_ANTIALIAS_DOC)
def downsample(ts: TimeSeries, factor: int, *, offset: int = 0, antialias: bool = False,
               atten: float = DEFAULT_ATTEN, passband: float = DEFAULT_PASSBAND) -> TimeSeries:
    """Keep every ``factor``-th sample, starting at sample ``offset`` (LTPDA ``downsample``).

    Without ``antialias`` the samples are simply picked (as LTPDA); with it,
    the data is first low-passed as in :func:`resample`.

    Parameters
    ----------
    ts : TimeSeries
        Evenly sampled data (finite with ``antialias``).
    factor : int
        Keep one sample in ``factor``, an integer in [1, len(ts)].
    offset : int
        Index of the first sample kept, an integer in [0, len(ts)) (default 0).
    antialias : bool
        Low-pass before picking (default False, as LTPDA); ``atten`` and ``passband``
        set the filter.
    %(antialias)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries([0.0, 1.0, 2.0, 3.0, 4.0, 5.0], fs=1)
    >>> d = ts.downsample(2, offset=1)
    >>> d.y, d.fs, d.toffset
    (array([1., 3., 5.]), 0.5, 1.0)
    """
    fs = check_even(ts, "downsample")
    k = _check_int(factor, "factor", "downsample", 1)
    if k > len(ts):
        raise ParameterError(f"downsample: factor={factor!r} must be <= len={len(ts)}")
    off = _check_int(offset, "offset", "downsample", 0)
    if off >= len(ts):
        raise ParameterError(f"downsample: offset={offset!r} must be < len={len(ts)}")
    atten, passband = _antialias(atten, passband, "downsample")
    if not as_bool(antialias, "antialias", opname="downsample"):
        dy = None if ts.dy is None else ts.dy[off::k]
        return like(ts, ts.y[off::k], dy=dy, fs=fs / k, toffset=ts.toffset + off / fs)
    check_finite(ts, "downsample")
    taps = K.antialias_taps(1, k, atten=atten, passband=passband)
    y = K.resample_rational(ts.y[off:], 1, k, taps)
    return like(ts, y, fs=fs / k, toffset=ts.toffset + off / fs)


@operation("pre_dsmean", category="preprocessing", methods=(TimeSeries,), method_name="dsmean")
def dsmean(ts: TimeSeries, factor: int) -> TimeSeries:
    """Downsample by averaging blocks of ``factor`` samples (LTPDA ``dsmean``).

    Each output sample is the mean of one block, placed at the block's centre;
    ``dy`` is the standard error of that mean.  Left-over samples at the end
    are dropped.

    Parameters
    ----------
    ts : TimeSeries
        Evenly sampled, finite data.
    factor : int
        Samples per block, an integer in [1, len(ts)].

    Examples
    --------
    >>> import pyltpda as lt
    >>> m = lt.TimeSeries([1.0, 3.0, 5.0, 7.0, 9.0], fs=1).dsmean(2)
    >>> m.y, m.x
    (array([2., 6.]), array([0.5, 2.5]))
    """
    fs = check_even(ts, "dsmean")
    k = _check_int(factor, "factor", "dsmean", 1)
    nb = len(ts) // k
    if nb == 0:
        raise ParameterError(f"dsmean: factor={factor!r} is larger than len={len(ts)}")
    check_finite(ts, "dsmean")
    blocks = ts.y[:nb * k].reshape(nb, k)
    mean = blocks.mean(axis=1)
    dy = blocks.std(axis=1, ddof=1) / np.sqrt(k) if k > 1 else None
    return like(ts, mean, dy=dy, fs=fs / k, toffset=ts.toffset + (k - 1) / (2 * fs))


@operation("upsample", category="preprocessing", methods=(TimeSeries,))
def upsample(ts: TimeSeries, factor: int, *, method: str = "zeros", phase: int = 0) -> TimeSeries:
    """Raise the sampling frequency by an integer ``factor``.

    ``method="zeros"`` inserts ``factor - 1`` zeros after each sample (LTPDA /
    MATLAB ``upsample``; ``phase`` shifts the samples within each group),
    ``"hold"`` repeats each sample, ``"filter"`` interpolates with the
    anti-alias filter of :func:`resample`.

    Parameters
    ----------
    ts : TimeSeries
        Evenly sampled data (finite for ``"filter"``).
    factor : int
        The rate multiplier, an integer ≥ 1; the result (``factor × len(ts)`` samples)
        must fit the size limit.
    method : {"zeros", "hold", "filter"}
        Zero insertion (default), sample-and-hold, or anti-alias interpolation;
        case-insensitive.
    phase : int
        With ``"zeros"``: position of each original sample within its group of
        ``factor``, an integer in [0, factor) (default 0).

    Examples
    --------
    >>> import pyltpda as lt
    >>> lt.TimeSeries([1.0, 2.0], fs=1).upsample(2).y
    array([1., 0., 2., 0.])
    >>> lt.TimeSeries([1.0, 2.0], fs=1).upsample(2, method="hold").y
    array([1., 1., 2., 2.])
    """
    rate = check_even(ts, "upsample")
    k = _check_int(factor, "factor", "upsample", 1)
    ph = _check_int(phase, "phase", "upsample", 0)
    if ph >= k:
        raise ParameterError(f"upsample: phase={phase!r} must be < factor={k}")
    method = one_of(method, "method", ("zeros", "hold", "filter"), opname="upsample")
    _check_output(len(ts) * k, f"factor={factor!r} × len(ts)={len(ts)}", "upsample")
    fs = rate * k
    if method == "zeros":
        y = np.zeros(len(ts) * k, dtype=ts.y.dtype)
        y[ph::k] = ts.y
        return like(ts, y, fs=fs, toffset=ts.toffset - ph / fs)
    if method == "hold":
        return like(ts, np.repeat(ts.y, k), fs=fs)
    if method == "filter":
        check_finite(ts, "upsample")
        y = K.resample_rational(ts.y, k, 1, K.antialias_taps(k, 1))
        return like(ts, y, fs=fs)
    raise ParameterError(f"upsample: method={method!r} must be 'zeros', 'hold' or 'filter'")


def _lowpass_even(y: np.ndarray, fs: float, fcut: float, atten: float, passband: float) -> np.ndarray:
    """Zero-phase FIR low-pass with its stop band from ``fcut`` (Hz) on."""
    width = (1 - passband) * fcut / (fs / 2)
    ntaps, beta = _signal.kaiserord(atten, width)
    ntaps |= 1
    taps = _signal.firwin(ntaps, fcut * (1 + passband) / 2, window=("kaiser", beta), fs=fs)
    half = ntaps // 2
    # odd extension (as filtfilt): continuous in value and slope at the ends
    padded = np.pad(y, half, mode="reflect", reflect_type="odd") if y.size > half else \
        np.pad(y, half, mode="edge")
    return _signal.oaconvolve(padded, taps, mode="valid")


@operation("fixfs", category="preprocessing", methods=(TimeSeries,))
@fill_doc(method=_INTERP_METHOD_DOC, antialias=_ANTIALIAS_DOC)
def fixfs(ts: TimeSeries, fs: float | None = None, *, method: str = "linear", antialias: bool = False,
          atten: float = DEFAULT_ATTEN, passband: float = DEFAULT_PASSBAND) -> TimeSeries:
    """Make a series evenly sampled at ``fs`` by interpolation (LTPDA ``fixfs``).

    The new grid starts at the first sample and ends at or before the last.
    ``fs=None`` takes the median sampling rate.  With ``antialias`` and a rate
    lower than the data's, the data is low-passed first (zero-phase FIR).

    Parameters
    ----------
    ts : TimeSeries
        Finite data, evenly sampled or not, at least 2 samples.
    fs : float or Quantity, optional
        The new sampling frequency in Hz, > 0 (default None: the median rate).
    %(method)s
    antialias : bool
        Low-pass (zero-phase FIR) before interpolating to a lower rate (default False);
        ``atten`` and ``passband`` set the filter.
    %(antialias)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries([0.0, 1.0, 2.0, 3.0], x=[0.0, 0.9, 2.1, 3.0])
    >>> f = ts.fixfs(1.0)
    >>> f.fs, len(f)
    (1.0, 4)
    """
    check_series(ts, "fixfs", (TimeSeries,))
    _method(method)
    _need_two(ts, "fixfs")
    check_finite(ts, "fixfs")
    target = _rate(ts) if fs is None else as_float(fs, "fs", minimum=0, low="exclusive", unit="Hz",
                                                   opname="fixfs")
    atten, passband = _antialias(atten, passband, "fixfs")
    antialias = as_bool(antialias, "antialias", opname="fixfs")
    _check_output((float(ts.x[-1]) - float(ts.x[0])) * target if len(ts) else 0,
                  f"fs={fs!r} over {ts.nsecs:g} s", "fixfs")
    src = ts
    if antialias and target < _rate(ts) * (1 - 1e-9):
        rate = _rate(ts)
        if ts.fs is None:
            xe = _grid(float(ts.x[0]), float(ts.x[-1]), rate)
            src = like(ts, K.interpolate(ts.x, ts.y, xe, method, False), fs=rate, toffset=float(xe[0]))
        src = like(src, _lowpass_even(src.y, rate, target / 2, atten, passband))
    xnew = _grid(float(ts.x[0]), float(ts.x[-1]), target)
    return like(ts, _interp_values(src, xnew, method, False, "fixfs"), fs=target, toffset=float(xnew[0]))


@operation("consolidate", category="preprocessing")
@fill_doc(method=_INTERP_METHOD_DOC, antialias=_ANTIALIAS_DOC)
def consolidate(objects: Sequence[Any], *, fs: float | None = None, method: str = "linear",
                atten: float = DEFAULT_ATTEN, passband: float = DEFAULT_PASSBAND) -> list[TimeSeries]:
    """Bring several time series to one sampling frequency and one time grid.

    Each series is brought to ``fs`` (default: the highest rate among them) —
    by :func:`resample` when the ratio is rational and the series even, else
    by interpolation (:func:`fixfs`) — then all are cut to their common time
    span on one grid.  The results share ``t0`` (the first series'), ``fs``,
    ``toffset`` and length (LTPDA ``consolidate``).

    Parameters
    ----------
    objects : list of TimeSeries
        The series, finite, at least one; they must overlap in time.
    fs : float or Quantity, optional
        The common sampling frequency in Hz, > 0 (default: the highest rate among them).
    %(method)s
        Used where a series is interpolated, and to put every series on the common grid.
    %(antialias)s

    Returns
    -------
    list of TimeSeries
        In the order of ``objects``.

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.TimeSeries.randn(fs=0.5, nsecs=400, t0=10.0, seed=1)
    >>> b = lt.TimeSeries.randn(fs=0.4, nsecs=400, t0=12.0, seed=2)
    >>> c, d = lt.consolidate([a, b])
    >>> (c.fs, d.fs), len(c) == len(d), c.t0 == d.t0
    ((0.5, 0.5), True, True)
    """
    if not isinstance(objects, Sequence) or isinstance(objects, str):
        raise ParameterTypeError(f"consolidate: objects={objects!r} must be a list of TimeSeries")
    items = list(objects)
    if not items:
        raise ParameterError("consolidate: objects=[] is empty")
    for i, o in enumerate(items):
        if not isinstance(o, TimeSeries):
            raise ParameterTypeError(f"consolidate: objects[{i}] is a {type(o).__name__}, not a TimeSeries")
        check_finite(o, "consolidate")
    _method(method)
    target = max(_rate(o) for o in items) if fs is None else \
        as_float(fs, "fs", minimum=0, low="exclusive", unit="Hz", opname="consolidate")
    atten, passband = _antialias(atten, passband, "consolidate")
    for o in items:
        _check_output((float(o.x[-1]) - float(o.x[0])) * target if len(o) else 0,
                      f"fs={target!r} over {o.nsecs:g} s", "consolidate")
    ref = items[0].t0
    converted = []
    for o in items:
        shift = seconds_between(ref, o.t0)
        if o.fs is not None and abs(o.fs - target) <= 1e-12 * target:
            c = o
        else:
            try:
                up, down = K.rational_factor(target / o.fs) if o.fs is not None else (0, 0)
            except ValueError:
                up = 0
            if up:
                taps = K.antialias_taps(up, down, atten=atten, passband=passband)
                c = like(o, K.resample_rational(o.y, up, down, taps), fs=o.fs * up / down)
                # keep the samples within the original span
                last = float(o.x[-1])
                c = c if c.x[-1] <= last + 1e-9 else _head(c, last)
            else:
                xnew = _grid(float(o.x[0]), float(o.x[-1]), target)
                c = like(o, _interp_values(o, xnew, method, False, "consolidate"), fs=target,
                         toffset=float(xnew[0]))
        converted.append((c, shift))
    start = max(float(c.x[0]) + s for c, s in converted)
    stop = min(float(c.x[-1]) + s for c, s in converted)
    if stop < start:
        raise XAxisError(f"consolidate: the series have no common time span (latest start {start:g} s, "
                         f"earliest end {stop:g} s from the t0 of objects[0])")
    grid = _grid(start, stop, target)
    out = []
    for c, s in converted:
        xs = c.x + s
        pos = (start - float(xs[0])) * target
        k = round(pos)
        if abs(pos - k) < 1e-6 and k + grid.size <= len(c):
            y = c.y[k:k + grid.size]
        else:
            y = K.interpolate(xs, c.y, np.clip(grid, xs[0], xs[-1]), method, False)
        out.append(like(c._replace(t0=ref), y, fs=target, toffset=start))
    return out


def _head(ts: TimeSeries, last: float) -> TimeSeries:
    n = int(np.searchsorted(ts.x, last + 1e-9, side="right"))
    return like(ts, ts.y[:n])


@operation("heterodyne", category="preprocessing", methods=(TimeSeries,))
def heterodyne(ts: TimeSeries, f0: float, *, bandwidth: float | None = None, order: int = 8,
               output: str = "complex", downsample: int = 1) -> Any:
    """Mix down at ``f0`` and low-pass: the complex baseband, or I and Q.

    ``z(t) = LP[2 y(t) exp(-2πi f0 t)]`` with t the sample time from ``t0``, so
    ``y = A cos(2π f0 t + φ)`` gives ``z = A e^{iφ}``.  The low-pass is a
    zero-phase Butterworth of ``order`` at ``bandwidth`` Hz (default ``f0 / 2``).
    ``output="iq"`` returns ``[I, Q]`` (real and imaginary parts) instead.
    ``downsample`` keeps every k-th sample of the band-limited result.

    Parameters
    ----------
    ts : TimeSeries
        Evenly sampled, finite, non-empty data.
    f0 : float or Quantity
        The mixing frequency in Hz, in (0, fs/2).
    bandwidth : float or Quantity, optional
        Corner frequency of the low-pass in Hz, in (0, fs/(2·downsample)) (default
        ``f0 / 2``).
    order : int
        Order of the Butterworth low-pass, an integer in [1, 50] (default 8).
    output : {"complex", "iq"}
        One complex series (default) or the list ``[I, Q]``; case-insensitive.
    downsample : int
        Keep every ``downsample``-th sample of the result, an integer ≥ 1 (default 1).

    Examples
    --------
    >>> import pyltpda as lt, numpy as np
    >>> ts = lt.TimeSeries.from_expression("3*cos(2*pi*1.0*t + 0.5)", fs=20, nsecs=200)
    >>> z = ts.heterodyne(1.0, bandwidth=0.1)
    >>> bool(abs(z.y[2000] - 3 * np.exp(0.5j)) < 1e-3)
    True
    """
    fs = check_even(ts, "heterodyne")
    check_finite(ts, "heterodyne")
    if len(ts) == 0:
        raise ParameterError(f"heterodyne: the data {ts.name!r} is empty")
    f0 = as_float(f0, "f0", unit="Hz", opname="heterodyne")
    order = as_int(order, "order", minimum=1, maximum=MAX_HETERODYNE_ORDER, opname="heterodyne")
    if not 0 < f0 < fs / 2:
        raise ParameterError(f"heterodyne: f0={f0!r} Hz must be between 0 and fs/2={fs / 2:g} Hz")
    bw = f0 / 2 if bandwidth is None else as_float(bandwidth, "bandwidth", unit="Hz", opname="heterodyne")
    k = _check_int(downsample, "downsample", "heterodyne", 1)
    if not 0 < bw < fs / (2 * k):
        raise ParameterError(f"heterodyne: bandwidth={bw!r} Hz must be between 0 and "
                             f"fs/(2·downsample)={fs / (2 * k):g} Hz")
    output = one_of(output, "output", ("complex", "iq"), opname="heterodyne")
    z = 2.0 * ts.y * np.exp(-2j * np.pi * f0 * ts.x)
    sos = _signal.butter(int(order), bw, btype="low", fs=fs, output="sos")
    # pad (even extension) by about the settling time of the filter, so the ends settle sooner
    padlen = min(len(ts) - 1, int(np.ceil(2 * order * fs / bw)))
    z = (_signal.sosfiltfilt(sos, z.real, padtype="even", padlen=padlen)
         + 1j * _signal.sosfiltfilt(sos, z.imag, padtype="even", padlen=padlen))
    z = z[::k]
    fs_out = fs / k
    if output == "complex":
        return like(ts, z, fs=fs_out, dy=None, name=ts.name)
    return [like(ts, z.real, fs=fs_out, name=part(ts.name, "I")),
            like(ts, z.imag, fs=fs_out, name=part(ts.name, "Q"))]


@operation("delay", category="preprocessing", methods=(TimeSeries,))
def delay(ts: TimeSeries, delay: float, *, method: str = "fft", order: int = 31) -> TimeSeries:
    """Delay the data by ``delay`` seconds on a fixed time axis: ``z(t) = y(t − delay)``.

    ``method="fft"`` (any delay; the data is treated as periodic, so what
    leaves one end re-enters at the other — exact for band-limited periodic
    signals), ``"lagrange"`` (fractional, order-``order`` Lagrange
    interpolation FIR, zeros assumed outside the data) or ``"zero"`` (whole
    samples only, zeros shifted in; LTPDA's time-domain delay).  A negative
    delay advances the data.  To relabel times instead, use :func:`timeshift`.

    Parameters
    ----------
    ts : TimeSeries
        Evenly sampled, finite data.  Uncertainties are dropped.
    delay : float or Quantity
        The delay in seconds, finite; negative advances.  ``"zero"`` needs a whole number
        of samples (to 1e-9).
    method : {"fft", "lagrange", "zero"}
        How the delay is applied (see above; default ``"fft"``), case-insensitive.
    order : int
        Order of the Lagrange interpolation FIR, an integer in [1, 1000] (default 31;
        used by ``"lagrange"`` only, checked always).

    Examples
    --------
    >>> import pyltpda as lt
    >>> lt.TimeSeries([1.0, 2.0, 3.0, 4.0], fs=1).delay(1.0, method="zero").y
    array([0., 1., 2., 3.])
    """
    fs = check_even(ts, "delay")
    check_finite(ts, "delay")
    if len(ts) == 0:
        return like(ts, ts.y, dy=None)
    method = one_of(method, "method", ("fft", "lagrange", "zero"), opname="delay")
    o = as_int(order, "order", minimum=1, maximum=MAX_LAGRANGE_ORDER, opname="delay")
    shift = as_float(delay, "delay", unit="s", opname="delay") * fs
    if method == "zero":
        k = round(shift)
        if abs(shift - k) > 1e-9 * max(1.0, abs(shift)):
            raise ParameterError(f"delay: delay={delay!r} s is {shift:g} samples; method='zero' "
                                 "needs whole samples (use 'fft' or 'lagrange')")
        y = np.zeros_like(ts.y)
        if 0 <= k < len(ts):
            y[k:] = ts.y[:len(ts) - k]
        elif -len(ts) < k < 0:
            y[:k] = ts.y[-k:]
    elif method == "fft":
        y = K.fractional_delay_fft(ts.y, shift)
    elif method == "lagrange":
        y = K.fractional_delay_lagrange(ts.y, shift, o)
    else:
        raise ParameterError(f"delay: method={method!r} must be 'fft', 'lagrange' or 'zero'")
    return like(ts, y, dy=None)
