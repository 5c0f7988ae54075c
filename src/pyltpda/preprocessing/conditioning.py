"""Conditioning the samples: detrend, diff, integrate, smoother, spikecleaning, gapfilling,
timeaverage, bin_data, offset, scale."""

from __future__ import annotations

from typing import Any

import astropy.units as u
import numpy as np
from scipy import integrate as _integrate
from scipy import signal as _signal

from pyltpda.errors import ParameterError, ParameterTypeError, UnitsError
from pyltpda.history.registry import operation
from pyltpda.objects.cdata import CData
from pyltpda.objects.data import DataObject
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.naming import derived
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.objects.xydata import XYData
from pyltpda.preprocessing import _kernels as K
from pyltpda.preprocessing._common import (
    check_even,
    check_finite,
    check_series,
    like,
    pairs,
    raise_nonfinite,
    to_x,
)
from pyltpda.units import display_unit
from pyltpda.validation import (
    as_float,
    as_float_array,
    as_int,
    as_unit,
    check_size,
    one_of,
)

__all__ = ["bin_data", "detrend", "diff", "gapfilling", "integrate", "offset", "scale", "smoother",
           "spikecleaning", "timeaverage"]

_SERIES = (TimeSeries, FrequencySeries, XYData)


@operation("detrend", category="preprocessing", methods=(TimeSeries, XYData))
def detrend(ts: Any, *, order: int = 1) -> Any:
    """Subtract the least-squares polynomial of ``order`` (LTPDA ``detrend``).

    ``order=-1`` does nothing, 0 removes the mean, 1 a straight line, … up to
    10.  The fit is against the sample times (uneven series included), in a
    Legendre basis, so high orders stay well conditioned.  The fitted
    coefficients (Legendre basis on the x range mapped to [-1, 1]) are in
    ``procinfo["coefficients"]``.  Uncertainties ``dy`` are kept.

    Parameters
    ----------
    ts : TimeSeries or XYData
        The data, finite, with more than ``order`` samples.
    order : int
        Degree of the polynomial removed, an integer in [−1, 10] (default 1, a line).

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries.from_expression("3 + 2*t", fs=1, nsecs=5, yunits="m")
    >>> bool(abs(ts.detrend(order=1).y).max() < 1e-12)
    True
    >>> ts.detrend(order=0).y
    array([-4., -2.,  0.,  2.,  4.])
    """
    check_series(ts, "detrend", (TimeSeries, XYData))
    k = as_int(order, "order", minimum=-1, maximum=10, opname="detrend")
    if k == -1:
        return ts._replace()
    if len(ts) <= k:
        raise ParameterError(f"detrend: order={k} needs more than {k} samples, {ts.name!r} has {len(ts)}")
    check_finite(ts, "detrend")
    even = isinstance(ts, TimeSeries) and ts.fs is not None
    y, coef = K.detrend_poly(ts.y, k, None if even else ts.x)
    return like(ts, y, dy=ts.dy, procinfo={"order": k, "coefficients": np.asarray(coef)})


_DIFF = ("2point", "3point", "5point", "fps")


@operation("diff", category="preprocessing", methods=(TimeSeries, XYData))
def diff(ts: Any, *, order: int = 1, method: str = "3point", m: float | None = None) -> Any:
    """Numerical derivative with respect to x (first or second; zero-order FPS smoothing).

    ``order=1``: ``"2point"`` (forward difference, placed at mid-points),
    ``"3point"`` (central), ``"5point"`` (five-point central), ``"fps"``.
    ``order=2``: ``"3point"`` (y[k−1] − 2y[k] + y[k+1]), ``"5point"`` (Taylor,
    m = −1/12), ``"fps"``.  ``order=0``: ``"fps"`` only (smoothing).
    ``"fps"`` is the five-point parabolic-fit family of Ferraioli, Hueller &
    Vitale (2009) with one free coefficient ``m``: zero order
    ``[m, −4m, 1+6m, −4m, m]``, first ``[m, −(½+2m), 0, ½+2m, −m]/T``, second
    ``[m, 1−4m, 6m−2, 1−4m, m]/T²``.  Samples where the stencil does not fit
    are dropped (a k-point stencil loses (k−1)/2 samples at each end), so
    every value is exact to the stencil's order.  Units are divided by s (or
    the x units) per order.  Unevenly spaced x supports ``"2point"`` and
    ``"3point"`` (the second-order-accurate three-point formula).

    Parameters
    ----------
    ts : TimeSeries or XYData
        The data, x strictly increasing.
    order : {0, 1, 2}
        Derivative order (0: FPS smoothing).
    method : {"2point", "3point", "5point", "fps"}
        Stencil.
    m : float, optional
        The FPS coefficient.  Default: the parabolic fit of each order,
        −3/35 (zero), −1/5 (first), 2/7 (second); m = 1/4 puts a zero of
        the second derivative at Nyquist.

    Returns
    -------
    TimeSeries or XYData

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries.from_expression("t^2", fs=10, nsecs=1, yunits="m")
    >>> d = ts.diff(order=2, method="fps")
    >>> bool(abs(d.y - 2).max() < 1e-9), d.yunits
    (True, Unit("m / s2"))
    """
    check_series(ts, "diff", (TimeSeries, XYData))
    order = as_int(order, "order", minimum=0, maximum=2, opname="diff")
    m = None if m is None else as_float(m, "m", opname="diff")
    allowed = {0: ("fps",), 1: ("2point", "3point", "5point", "fps"), 2: ("3point", "5point", "fps")}[order]
    if method not in allowed:
        raise ParameterError(f"diff: method={method!r} must be one of {allowed} for order={order}")
    if m is None:
        m = {0: -3.0 / 35.0, 1: -1.0 / 5.0, 2: 2.0 / 7.0}[order]
    elif method != "fps":
        raise ParameterError(f"diff: m={m!r} is the coefficient of method='fps', not {method!r}")
    elif isinstance(m, bool) or not isinstance(m, int | float | np.number) or not np.isfinite(m):
        raise ParameterError(f"diff: m={m!r} must be a finite number")
    check_finite(ts, "diff")
    need = {"2point": 2, "3point": 3, "5point": 5, "fps": 5}[method]
    if len(ts) < need:
        raise ParameterError(f"diff: method={method!r} needs at least {need} samples")
    xunit = ts.xunits
    units = ts.yunits / xunit**order
    x = ts.x
    if np.any(np.diff(x) <= 0):
        raise ParameterError(f"diff: x of {ts.name!r} must be strictly increasing (sort it first)")
    even = isinstance(ts, TimeSeries) and ts.fs is not None
    if not even:
        dx = np.diff(x)
        step = (x[-1] - x[0]) / (x.size - 1)
        if np.all(np.abs(dx - step) <= 1e-9 * abs(step)):
            even = True
    if even:
        fs = ts.fs if isinstance(ts, TimeSeries) else None
        dt = float(x[1] - x[0]) if fs is None else 1.0 / fs
        y = K.stencil_derivative(ts.y, dt, order, method, float(m))
        if method == "2point":
            xn = 0.5 * (x[1:] + x[:-1])
        else:
            cut = (need - 1) // 2
            xn = x[cut:-cut]
        if fs is not None:
            return like(ts, y, fs=fs, toffset=float(xn[0]), yunits=units)
        return like(ts, y, x=xn, yunits=units)
    if method not in ("2point", "3point"):
        raise ParameterError(f"diff: method={method!r} needs evenly spaced x; use '2point' or '3point' "
                             "or fixfs first")
    y = ts.y
    if order == 1 and method == "2point":
        return like(ts, np.diff(y) / np.diff(x), x=0.5 * (x[1:] + x[:-1]), yunits=units)
    h1, h2 = x[1:-1] - x[:-2], x[2:] - x[1:-1]
    if order == 1:
        d = (-h2 / (h1 * (h1 + h2)) * y[:-2] + (h2 - h1) / (h1 * h2) * y[1:-1]
             + h1 / (h2 * (h1 + h2)) * y[2:])
    else:
        d = 2 * (y[:-2] / (h1 * (h1 + h2)) - y[1:-1] / (h1 * h2) + y[2:] / (h2 * (h1 + h2)))
    return like(ts, d, x=x[1:-1], yunits=units)


@operation("integrate", category="preprocessing", methods=(TimeSeries, XYData, FrequencySeries))
def integrate(ts: Any, *, method: str = "trapezoid", initial: float = 0.0) -> Any:
    """Integrate over x: the total (``"trapezoid"``, a CData) or the running integral
    (``"cumulative"``, a series starting at ``initial``).  Units are multiplied by s
    (or the x units).

    Parameters
    ----------
    ts : TimeSeries, XYData or FrequencySeries
        The data, finite, integrated over its x axis (seconds, Hz or the x units;
        uneven x included).
    method : {"trapezoid", "cumulative"}
        The trapezoid rule's total (default) or its running sum, case-insensitive.
    initial : float
        Value of the running integral at the first sample, in ``yunits × xunits``,
        finite (default 0; ``"cumulative"`` only).

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries([1.0, 1.0, 1.0], fs=2, yunits="m s^-1")
    >>> ts.integrate().value, ts.integrate().yunits
    (1.0, Unit("m"))
    >>> ts.integrate(method="cumulative").y
    array([0. , 0.5, 1. ])
    """
    check_series(ts, "integrate", _SERIES)
    method = one_of(method, "method", ("trapezoid", "cumulative"), opname="integrate")
    initial = as_float(initial, "initial", opname="integrate")
    check_finite(ts, "integrate")
    units = ts.yunits * ts.xunits
    if method == "trapezoid":
        val = _integrate.trapezoid(ts.y, ts.x)
        return CData._build(np.asarray(val), yunits=units, name=derived("integral", ts.name))
    if method == "cumulative":
        y = _integrate.cumulative_trapezoid(ts.y, ts.x, initial=0.0) + float(initial)
        return like(ts, y, yunits=units)
    raise ParameterError(f"integrate: method={method!r} must be 'trapezoid' or 'cumulative'")


@operation("smoother", category="preprocessing", methods=_SERIES)
def smoother(obj: Any, *, width: int = 20, method: str = "median") -> Any:
    """Running ``"median"``, ``"mean"``, ``"min"`` or ``"max"`` over ``width`` samples.

    The window is centred; at the ends it repeats the edge value.  Used on
    spectra to estimate a noise floor (LTPDA ``smoother``).

    Parameters
    ----------
    obj : TimeSeries, FrequencySeries or XYData
        The data, finite.  Uncertainties are dropped.
    width : int
        Window length in samples, an integer in [1, len(obj)] (default 20).
    method : {"median", "mean", "min", "max"}
        The statistic of each window (default ``"median"``, robust to lines in a
        spectrum), case-insensitive.

    Examples
    --------
    >>> import pyltpda as lt
    >>> lt.TimeSeries([1.0, 1.0, 9.0, 1.0, 1.0], fs=1).smoother(width=3).y
    array([1., 1., 1., 1., 1.])
    """
    check_series(obj, "smoother", _SERIES)
    w = as_int(width, "width", minimum=1, maximum=max(1, len(obj)), opname="smoother")
    method = one_of(method, "method", ("mean", "median", "min", "max"), opname="smoother")
    check_finite(obj, "smoother")
    return like(obj, K.running(obj.y, w, method), dy=None)


_SPIKE_METHODS = ("linear", "mean", "previous", "random")
_MAX_SPIKE_ITERATIONS = 50
#: The highest Butterworth order of :func:`spikecleaning`'s high-pass filter.
MAX_SPIKE_ORDER = 20


@operation("spikecleaning", category="preprocessing", methods=(TimeSeries,), random=True)
def spikecleaning(ts: TimeSeries, *, kspike: float = 3.3, fc: float | None = None, order: int = 2,
                  method: str = "linear", seed: int | None = None) -> TimeSeries:
    """Replace spikes: samples where a high-passed copy exceeds ``kspike`` × its standard deviation.

    The high-pass is a zero-phase Butterworth of ``order`` at ``fc`` Hz
    (default 0.025 × fs, the same fraction of the sampling rate at any rate;
    LTPDA's default is 0.025 Hz whatever the rate: pass ``fc=0.025`` for it).
    Because the filter spreads a spike onto its neighbours, each run of samples above the threshold gives up only its
    largest one; that sample is filled in and the filtering repeated (up to 50
    times) until no sample exceeds the threshold (fixed by the first pass).  Spike samples are replaced by linear
    interpolation between their good neighbours (``"linear"``, default), the
    mean of the good data (``"mean"``), the previous good sample
    (``"previous"``), or Gaussian noise with the mean and standard deviation of
    the good data (``"random"``, LTPDA's default; drawn from ``seed``).  The
    indices replaced are in ``procinfo["spikes"]``.

    Parameters
    ----------
    ts : TimeSeries
        Real, evenly sampled, finite data, long enough for the high-pass's padding.
    kspike : float
        Threshold in standard deviations of the high-passed data, > 0 (default 3.3,
        LTPDA's).
    fc : float or Quantity, optional
        High-pass corner frequency in Hz, in (0, fs/2); default 0.025 × fs.
    order : int
        Order of the Butterworth high-pass, an integer in [1, 20] (default 2).
    method : {"linear", "mean", "previous", "random"}
        How spike samples are replaced (see above; default ``"linear"``),
        case-insensitive.
    seed : int, optional
        Seed (integer ≥ 0) of the Gaussian replacement values of ``method="random"``;
        default None: drawn and recorded.

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries.sine(fs=10, nsecs=100, f=0.05)
    >>> bad = ts + lt.TimeSeries(100.0 * (abs(ts.x - 50.0) < 0.01), fs=10)
    >>> clean = bad.spikecleaning()
    >>> clean.procinfo["spikes"].tolist(), bool(abs(clean.y - ts.y).max() < 1e-2)
    ([500], True)
    """
    fs = check_even(ts, "spikecleaning")
    check_finite(ts, "spikecleaning")
    if ts.is_complex:
        raise ParameterError(f"spikecleaning: ts={ts.name!r} is complex; spikecleaning needs real data")
    method = one_of(method, "method", _SPIKE_METHODS, opname="spikecleaning")
    kspike = as_float(kspike, "kspike", minimum=0, low="exclusive", opname="spikecleaning")
    order = as_int(order, "order", minimum=1, maximum=MAX_SPIKE_ORDER, opname="spikecleaning")
    f = 0.025 * fs if fc is None else as_float(fc, "fc", unit="Hz", opname="spikecleaning")
    if not 0 < f < fs / 2:
        raise ParameterError(f"spikecleaning: fc={fc!r} must be between 0 and fs/2={fs / 2:g} Hz")
    sos = _signal.butter(int(order), f, btype="high", fs=fs, output="sos")
    y0, x = ts.y, ts.x
    try:
        hp = _signal.sosfiltfilt(sos, y0)
    except ValueError as exc:  # fewer samples than the filter's padding
        raise ParameterError(f"spikecleaning: {ts.name!r} has {len(ts)} samples, too few for the "
                             f"order-{int(order)} high-pass: {exc}") from None
    threshold = float(kspike * np.std(hp))
    bad = np.zeros(len(ts), dtype=bool)
    y = y0
    # The high-pass spreads a spike over its neighbours: flag only the largest sample of each run
    # above the threshold, fill it in, filter again, until nothing is left above the threshold.
    for _ in range(_MAX_SPIKE_ITERATIONS):
        cand = (np.abs(hp) > threshold) & ~bad
        if not cand.any():
            break
        runs = np.flatnonzero(np.diff(np.concatenate([[0], cand.astype(np.int8), [0]]))).reshape(-1, 2)
        mag = np.abs(hp)
        for i0, i1 in runs:
            bad[i0 + int(np.argmax(mag[i0:i1]))] = True
        if bad.all():
            raise ParameterError("spikecleaning: every sample is a spike")
        y = np.array(y0)
        y[bad] = np.interp(x[bad], x[~bad], y0[~bad])
        hp = _signal.sosfiltfilt(sos, y)
    spikes = np.flatnonzero(bad)
    if spikes.size and method != "linear":
        good = ~bad
        y = np.array(y0)
        if method == "mean":
            y[bad] = y0[good].mean()
        elif method == "previous":
            idx = np.flatnonzero(good)
            prev = np.searchsorted(idx, spikes, side="left") - 1
            y[bad] = y0[idx[np.maximum(prev, 0)]]
        else:
            rng = np.random.default_rng(seed)
            y[bad] = y0[good].mean() + y0[good].std() * rng.standard_normal(spikes.size)
    return like(ts, y, dy=ts.dy, procinfo={"spikes": spikes, "threshold": threshold})


@operation("gapfilling", category="preprocessing", methods=(TimeSeries,))
def gapfilling(ts: TimeSeries, *, gaps: Any = None, method: str = "linear",
               npoints: int = 10) -> TimeSeries:
    """Replace the samples inside marked gaps by interpolating across each gap.

    ``gaps`` is a list of time intervals ``[start, end)`` (seconds from t0, or
    absolute UTC), as for :func:`split`; ``None`` takes every run of NaN samples.
    ``"linear"`` draws the line between the samples bounding the gap;
    ``"spline"`` fits a cubic spline through ``npoints`` good samples on each
    side (LTPDA ``gapfilling``).

    Parameters
    ----------
    ts : TimeSeries
        The data; every gap must have good samples on both sides.
    gaps : list of (start, end), optional
        Time intervals ``[start, end)``: seconds after ``t0`` (numbers or Quantities) or
        absolute UTC times (astropy Time or ISO strings); a flat ``[a, b, c, d]`` is read
        as pairs.  Default None: every run of non-finite samples.
    method : {"linear", "spline"}
        Straight line between the samples bounding each gap (default) or a cubic spline
        through ``npoints`` good samples on each side, case-insensitive.
    npoints : int
        Good samples used on each side of a gap by ``"spline"``, an integer ≥ 1
        (default 10; fewer than 4 in all falls back to a line).

    Examples
    --------
    >>> import pyltpda as lt, numpy as np
    >>> ts = lt.TimeSeries([0.0, 1.0, np.nan, np.nan, 4.0, 5.0], fs=1)
    >>> ts.gapfilling().y
    array([0., 1., 2., 3., 4., 5.])
    >>> ts.gapfilling(method="spline", npoints=2).y
    array([0., 1., 2., 3., 4., 5.])
    """
    check_series(ts, "gapfilling", (TimeSeries,))
    method = one_of(method, "method", ("linear", "spline"), opname="gapfilling")
    npoints = as_int(npoints, "npoints", minimum=1, opname="gapfilling")
    x, y0 = ts.x, ts.y
    n = len(ts)
    if gaps is None:
        bad = ~np.isfinite(y0)
    else:
        bad = np.zeros(n, dtype=bool)
        for a, b in pairs(gaps, "gaps"):
            lo, hi = to_x(ts, a, "gaps"), to_x(ts, b, "gaps")
            bad[(x >= lo) & (x < hi)] = True
    if not bad.any():
        return ts._replace()
    # runs of bad samples
    edges = np.flatnonzero(np.diff(np.concatenate([[0], bad.astype(np.int8), [0]])))
    runs = edges.reshape(-1, 2)
    y = np.array(y0)
    good = ~bad & np.isfinite(y0)
    for i0, i1 in runs:
        if i0 == 0 or i1 == n:
            raise ParameterError(f"gapfilling: the gap from sample {i0} to {i1 - 1} touches the end of "
                                 "the data; nothing to interpolate from on one side")
        left = np.flatnonzero(good[:i0])[-max(1, npoints if method == "spline" else 1):]
        right = i1 + np.flatnonzero(good[i1:])[:max(1, npoints if method == "spline" else 1)]
        if left.size == 0 or right.size == 0:
            raise ParameterError(f"gapfilling: no good samples around the gap {i0}..{i1 - 1}")
        pts = np.concatenate([left, right])
        if method == "linear" or pts.size < 4:
            y[i0:i1] = np.interp(x[i0:i1], x[pts], y0[pts])
        else:
            from scipy.interpolate import CubicSpline

            y[i0:i1] = CubicSpline(x[pts], y0[pts])(x[i0:i1])
    return like(ts, y, dy=ts.dy, procinfo={"filled": np.flatnonzero(bad)})


@operation("timeaverage", category="preprocessing", methods=(TimeSeries,))
def timeaverage(ts: TimeSeries, *, times: Any = None, start: Any = None, duration: float | None = None,
                repetitions: int = 1, period: float | None = None, skip: float = 0.0,
                method: str = "mean", placement: str = "centre") -> TimeSeries:
    """Average the samples within time windows; one output sample per window.

    Windows are ``times=[(t1, t2), ...]`` (as for :func:`split`), or the
    ``start, duration, repetitions, period`` form: ``repetitions`` windows of
    ``duration`` s, every ``period`` s (default ``duration``) from ``start``,
    each ignoring its first ``skip`` s.  In LTPDA's terms (a cycle is
    settling, then the averaged duration, then decay): ``skip`` is LTPDA's
    ``settling``, pyltpda's ``duration`` is LTPDA's ``settling + duration``,
    and LTPDA's ``decay`` is ``period − duration``.
    The result is an unevenly sampled series, ``dy`` the standard error
    (std/√n; for the median, 1.2533 × that).  ``procinfo["counts"]`` has the
    number of samples per window.

    Parameters
    ----------
    ts : TimeSeries
        The data.
    times : list, optional
        Windows ``[t1, t2, ...]`` or ``[(t1, t2), ...]`` (seconds from t0, Time or ISO).
    start : float, Time or str, optional
        Start of the first cycle (with ``duration``, ``repetitions``, ``period``).
    duration : float, optional
        Length of each cycle's window in seconds, ``skip`` included.
    repetitions : int
        Number of cycles.
    period : float, optional
        Seconds from one cycle's start to the next (default ``duration``).
    skip : float
        Seconds ignored at the start of each window (LTPDA's ``settling``).
    method : {"mean", "median"}
        The average.
    placement : {"centre", "mean"}
        Where each average is placed: the centre of its window (default) or
        the mean of the times of its samples (LTPDA's placement, which moves
        towards the samples present when a window is cut by a gap or the end
        of the data).

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries.from_expression("t", fs=1, nsecs=20, yunits="V")
    >>> a = ts.timeaverage(start=0, duration=5, repetitions=4)
    >>> a.y, a.x
    (array([ 2.,  7., 12., 17.]), array([ 2.5,  7.5, 12.5, 17.5]))
    """
    check_series(ts, "timeaverage", (TimeSeries,))
    if len(ts) == 0:
        raise ParameterError(f"timeaverage: the data {ts.name!r} is empty")
    method = one_of(method, "method", ("mean", "median"), opname="timeaverage")
    placement = one_of(placement, "placement", ("centre", "mean"), opname="timeaverage")
    if (times is None) == (start is None):
        raise ParameterError("timeaverage: give either times or start/duration/repetitions")
    if times is not None:
        windows = [(to_x(ts, a, "times"), to_x(ts, b, "times")) for a, b in pairs(times, "times")]
    else:
        if duration is None:
            raise ParameterError("timeaverage: duration=None: give the window length (s) with start")
        duration = as_float(duration, "duration", minimum=0, low="exclusive", unit="s",
                            opname="timeaverage")
        # every window must hold a sample of its own: at most len(ts) windows
        reps = as_int(repetitions, "repetitions", minimum=1, maximum=len(ts), opname="timeaverage")
        p = duration if period is None else as_float(period, "period", minimum=0, low="exclusive",
                                                     unit="s", opname="timeaverage")
        skip = as_float(skip, "skip", minimum=0, maximum=duration, high="exclusive", unit="s",
                        opname="timeaverage")
        t0 = to_x(ts, start, "start")
        windows = [(t0 + i * p + float(skip), t0 + i * p + float(duration)) for i in range(reps)]
    x = ts.x
    centres, values, errors, counts = [], [], [], []
    for lo, hi in windows:
        i0, i1 = np.searchsorted(x, lo, side="left"), np.searchsorted(x, hi, side="left")
        if i1 <= i0:
            raise ParameterError(f"timeaverage: the window [{lo:g}, {hi:g}) s holds no samples "
                                 f"(data from {float(x[0]):g} to {float(x[-1]):g} s)")
        seg = ts.y[i0:i1]
        if not np.isfinite(seg).all():
            raise_nonfinite(ts, int(i0) + int(np.flatnonzero(~np.isfinite(seg))[0]), "timeaverage")
        nn = seg.size
        values.append(seg.mean() if method == "mean" else np.median(seg))
        sem = seg.std(ddof=1) / np.sqrt(nn) if nn > 1 else 0.0
        errors.append(sem if method == "mean" else 1.2533 * sem)
        centres.append(0.5 * (lo + hi) if placement == "centre" else float(np.mean(x[i0:i1])))
        counts.append(nn)
    order = np.argsort(centres, kind="stable")
    xc = np.asarray(centres)[order]
    if np.any(np.diff(xc) <= 0):
        raise ParameterError("timeaverage: two windows have the same centre")
    return TimeSeries._build(np.asarray(values)[order], x=xc, t0=ts.t0, yunits=ts.yunits, name=ts.name,
                             description=ts.description, dy=np.asarray(errors, dtype=float)[order],
                             procinfo={"counts": np.asarray(counts)[order]})


@operation("bin_data", category="preprocessing", methods=_SERIES)
def bin_data(obj: Any, *, resolution: float | None = None, scale: str = "log", edges: Any = None,
             method: str = "mean", spread: str = "std", xmin: float | None = None,
             xmax: float | None = None) -> Any:
    """Rebin x into linear or logarithmic bins (LTPDA ``bin_data``), e.g. to thin a spectrum.

    ``scale="log"``: ``resolution`` bins per decade from ``xmin`` (default: the
    smallest positive x) to ``xmax``; ``scale="lin"``: bins ``resolution`` wide
    (x units); or explicit bin ``edges``.  Each bin gives one point: the mean x
    of its samples and the ``"mean"``/``"median"`` of their y; ``dy`` is the
    spread — ``spread="std"`` (standard deviation) or ``"sem"`` (standard error
    of the mean).  Empty bins are dropped; ``procinfo["counts"]`` has the counts.

    Parameters
    ----------
    obj : TimeSeries, FrequencySeries or XYData
        The data, finite.
    resolution : float, optional
        With ``scale="log"``, bins per decade (> 0); with ``scale="lin"``, the bin width
        in the x units (> 0).  Required unless ``edges`` is given.
    scale : {"log", "lin"}
        Logarithmic (default) or linear bins, case-insensitive.
    edges : array_like, optional
        Explicit bin edges in the x units (at least 2, strictly increasing); a bin is
        ``[e_i, e_{i+1})``, the last one closed.  Overrides ``resolution``, ``scale``,
        ``xmin`` and ``xmax``.
    method : {"mean", "median"}
        The y value of each bin (default ``"mean"``), case-insensitive.
    spread : {"std", "sem"}
        ``dy`` of each bin: the standard deviation of its samples (default) or the
        standard error of their mean, case-insensitive.
    xmin, xmax : float or Quantity, optional
        Range binned, in the x units (default: the smallest positive x for log bins or
        the first x for linear bins, up to the last x).  Log bins need
        ``0 < xmin < xmax``.

    Examples
    --------
    >>> import pyltpda as lt, numpy as np
    >>> s = lt.FrequencySeries(np.ones(99), f=np.arange(1.0, 100.0), yunits="m^2 Hz^-1")
    >>> b = s.bin_data(resolution=1)
    >>> b.f, b.y
    (array([ 5. , 54.5]), array([1., 1.]))
    """
    check_series(obj, "bin_data", _SERIES)
    method = one_of(method, "method", ("mean", "median"), opname="bin_data")
    spread = one_of(spread, "spread", ("std", "sem"), opname="bin_data")
    scale = one_of(scale, "scale", ("log", "lin"), opname="bin_data")
    xunit = getattr(obj, "xunits", None)
    xmin = None if xmin is None else as_float(xmin, "xmin", unit=xunit, opname="bin_data")
    xmax = None if xmax is None else as_float(xmax, "xmax", unit=xunit, opname="bin_data")
    check_finite(obj, "bin_data")
    x, y = obj.x, obj.y
    if edges is not None:
        e = as_float_array(edges, "edges", unit=xunit, opname="bin_data")
        if e.ndim != 1 or e.size < 2 or np.any(np.diff(e) <= 0):
            raise ParameterError("bin_data: edges must be at least 2 increasing values")
    else:
        if resolution is None:
            raise ParameterError("bin_data: resolution=None: give a resolution or edges")
        resolution = as_float(resolution, "resolution", minimum=0, low="exclusive", opname="bin_data")
        if scale == "log":
            pos = x[x > 0]
            if pos.size == 0:
                raise ParameterError("bin_data: scale='log' needs positive x values")
            lo = float(pos[0]) if xmin is None else float(xmin)
            hi = float(x[-1]) if xmax is None else float(xmax)
            if not 0 < lo < hi:
                raise ParameterError(f"bin_data: need 0 < xmin={lo!r} < xmax={hi!r} for log bins")
            nb = int(np.ceil(np.log10(hi / lo) * float(resolution) * (1 - 1e-12)))
            check_size(nb, f"resolution={resolution!r} bins per decade", opname="bin_data")
            e = lo * 10.0 ** (np.arange(max(nb, 1) + 1) / float(resolution))
        elif scale == "lin":
            lo = float(x[0]) if xmin is None else float(xmin)
            hi = float(x[-1]) if xmax is None else float(xmax)
            nb = max(1, int(np.ceil((hi - lo) / float(resolution) * (1 - 1e-12))))
            check_size(nb, f"resolution={resolution!r}", opname="bin_data")
            e = lo + np.arange(nb + 1) * float(resolution)
        else:
            raise ParameterError(f"bin_data: scale={scale!r} must be 'log' or 'lin'")
        e[-1] = max(e[-1], hi)
    which = np.searchsorted(e, x, side="right") - 1
    which[x == e[-1]] = e.size - 2  # the last edge is inside the last bin
    inside = (which >= 0) & (which < e.size - 1)
    which, xs, ys = which[inside], x[inside], y[inside]
    if ys.size == 0:
        raise ParameterError("bin_data: no sample falls in the bins")
    order = np.argsort(which, kind="stable")
    which, xs, ys = which[order], xs[order], ys[order]
    starts = np.flatnonzero(np.diff(np.concatenate([[-1], which])))
    counts = np.diff(np.concatenate([starts, [which.size]]))
    sums = np.add.reduceat(ys, starts)
    mean = sums / counts
    xm = np.add.reduceat(xs, starts) / counts
    dev = np.abs(ys - np.repeat(mean, counts)) ** 2
    var = np.add.reduceat(dev, starts) / np.maximum(counts - 1, 1)
    sd = np.sqrt(var)
    if spread == "sem":
        sd = sd / np.sqrt(counts)
    if method == "median":
        vals = np.array([np.median(ys[a:a + c]) for a, c in zip(starts, counts, strict=True)])
    else:
        vals = mean
    pi = {"counts": counts, "edges": e}
    if isinstance(obj, FrequencySeries):
        return like(obj, vals, x=xm, dy=sd, procinfo=pi, enbw=None, navs=None)
    return like(obj, vals, x=xm, dy=sd, procinfo=pi)


def _value_in(obj: DataObject, value: Any, opname: str, name: str) -> Any:
    if isinstance(value, u.Quantity):
        try:
            return value.to_value(obj.yunits)
        except u.UnitConversionError:
            raise UnitsError(f"{opname}: {name}={value} cannot be converted to the data's units "
                             f"[{display_unit(obj.yunits)}]") from None
    if isinstance(value, CData):
        try:
            return value.y * float(value.yunits.to(obj.yunits))
        except u.UnitConversionError:
            raise UnitsError(f"{opname}: {name} has units [{display_unit(value.yunits)}], the data "
                             f"[{display_unit(obj.yunits)}]") from None
    return value


@operation("offset", category="preprocessing", methods=(DataObject,))
def offset(obj: Any, value: Any) -> Any:
    """Add a constant (LTPDA ``offset``): a number in the data's units, or a Quantity/CData
    in convertible units.

    Parameters
    ----------
    obj : DataObject
        The data; uncertainties are kept.
    value : float, Quantity or CData
        One number, taken in the data's units, or a Quantity or scalar CData in units
        convertible to them.

    Examples
    --------
    >>> import pyltpda as lt, astropy.units as u
    >>> lt.TimeSeries([1.0, 2.0], fs=1, yunits="m").offset(5 * u.mm).y
    array([1.005, 2.005])
    """
    if not isinstance(obj, DataObject):
        raise ParameterTypeError(f"offset: obj= needs a data object, got {type(obj).__name__}")
    v = np.asarray(_value_in(obj, value, "offset", "value"))
    if v.size != 1 or v.dtype.kind not in "biufc":
        raise ParameterError(f"offset: value={value!r} must be a single number")
    return like(obj, obj.y + v.reshape(-1)[0], dy=obj.dy)


@operation("scale", category="preprocessing", methods=(DataObject,))
def scale(obj: Any, factor: Any, *, yunits: Any = None) -> Any:
    """Multiply by a constant ``factor`` (LTPDA ``scale``).

    A Quantity or CData factor multiplies the units too; ``yunits`` sets the
    resulting units instead (e.g. a calibration from V to m).

    Parameters
    ----------
    obj : DataObject
        The data; uncertainties scale with ``|factor|``.
    factor : float, complex, Quantity or CData
        One number (dimensionless), or a Quantity or scalar CData whose units multiply
        the data's.
    yunits : str or astropy unit, optional
        Units of the result, replacing those computed from ``factor`` (default None:
        ``obj.yunits × factor``'s units).

    Examples
    --------
    >>> import pyltpda as lt
    >>> lt.TimeSeries([1.0, 2.0], fs=1, yunits="V").scale(2.0, yunits="m").yunits
    Unit("m")
    """
    if not isinstance(obj, DataObject):
        raise ParameterTypeError(f"scale: obj= needs a data object, got {type(obj).__name__}")
    unit = obj.yunits
    if isinstance(factor, u.Quantity):
        k, unit = np.asarray(factor.value), obj.yunits * factor.unit
    elif isinstance(factor, CData):
        k, unit = factor.y, obj.yunits * factor.yunits
    else:
        k = np.asarray(factor)
    if k.size != 1 or k.dtype.kind not in "biufc":
        raise ParameterError(f"scale: factor={factor!r} must be a single number")
    if yunits is not None:
        unit = as_unit(yunits, "yunits", opname="scale")
    kk = k.reshape(-1)[0]
    dy = None if obj.dy is None else obj.dy * abs(kk)
    return like(obj, obj.y * kk, dy=dy, yunits=unit)
