"""Cutting and assembling series: split, select, join, pad, zeropad, removeval, find, sort, timeshift."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Literal, cast, get_args

import astropy.units as u
import numpy as np
from astropy.time import Time

from pyltpda.errors import ParameterError, ParameterTypeError, UnitsError, XAxisError
from pyltpda.history.registry import operation
from pyltpda.objects.cdata import CData
from pyltpda.objects.data import Series
from pyltpda.objects.expression import evaluate
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.objects.xydata import XYData
from pyltpda.preprocessing._common import (
    _first_param,
    check_even,
    check_series,
    like,
    pairs,
    seconds_between,
    subset,
    to_x,
)
from pyltpda.preprocessing.timespan import Timespan, series_span
from pyltpda.units import display_unit
from pyltpda.validation import as_bool, as_float, as_float_array, as_int, check_size, one_of

__all__ = ["find", "join", "pad", "removeval", "select", "sort", "split", "timeshift", "zeropad"]

_SERIES = (TimeSeries, FrequencySeries, XYData)


def _span_text(obj: Series) -> str:
    if isinstance(obj, TimeSeries):
        a, b = series_span(obj)
        return (f"the data {obj.name!r} spans x = {a:g} s to {b:g} s from t0 "
                f"({(obj.t0 + a * u.s).isot} to {(obj.t0 + b * u.s).isot} UTC)")
    x = obj.x
    return f"the data {obj.name!r} spans x = {x[0]:g} to {x[-1]:g} [{display_unit(obj.xunits)}]"


def _interval_slice(obj: Series, lo: float, hi: float, closed: bool, strict: bool, what: str) -> slice:
    """The samples with lo <= x < hi (lo <= x <= hi when ``closed``).

    Bounds within 1e-6 of a sample period of a sample count as on it, so that
    times computed from absolute UTC (picosecond rounding) cut where meant.
    """
    if hi < lo or (hi == lo and not closed):
        raise ParameterError(f"split: interval {what} has its end before its start")
    n = len(obj)
    if hi == math.inf:  # to the end of the data
        closed = True
    if isinstance(obj, TimeSeries) and obj.fs is not None:
        a, b = series_span(obj)
        p0, p1 = (lo - obj.toffset) * obj.fs, (hi - obj.toffset) * obj.fs
        i0 = min(max(int(np.ceil(p0 - 1e-6)), 0), n)
        if hi == math.inf:
            i1, p1 = n, float(n)
        else:
            i1 = min(max(int(np.floor(p1 + 1e-6)) + 1 if closed else int(np.ceil(p1 - 1e-6)), 0), n)
        outside = p0 < -1e-6 or p1 > n + 1e-6
    else:
        x = obj.x
        if isinstance(obj, TimeSeries):
            a, b = series_span(obj)
        else:
            a, b = float(x[0]), float(x[-1])
        eps = 1e-9 * max(abs(a), abs(b), float(b - a), 1e-300)
        i0 = int(np.searchsorted(x, lo - eps, side="left"))
        i1 = int(np.searchsorted(x, hi + eps, side="right")) if closed else \
            int(np.searchsorted(x, hi - eps, side="left"))
        outside = lo < a - eps or (hi > b + eps and hi != math.inf)
    if i1 <= i0 or (strict and outside):
        state = "outside" if i1 <= i0 else "not inside"
        raise ParameterError(f"split: the interval {what} is {state} the data: {_span_text(obj)}")
    return slice(i0, i1)


def _numeric_end(value: Any) -> bool:
    """An interval end given as plain seconds (LTPDA's 0 and negative ends apply to those)."""
    return not isinstance(value, str | Time) and not (isinstance(value, u.Quantity) and value.ndim)


@operation("split", category="preprocessing", methods=_SERIES)
def split(obj: Any, *, times: Any = None, samples: Any = None, frequencies: Any = None,
          x: Any = None, timespans: Any = None, chunks: int | None = None,
          duration: float | None = None, remainder: str = "last", strict: bool = False) -> list[Any]:
    """Cut a series into segments; returns a list with one object per segment.

    Exactly one way of cutting is given: ``times``, ``samples``, ``frequencies``,
    ``x``, ``timespans``, ``chunks`` or ``duration``.

    A split keeps ``t0`` and sets ``toffset``: segment samples keep their times.
    Segments of evenly sampled data are views, not copies.  An interval that
    selects no sample raises :class:`~pyltpda.errors.ParameterError` stating the
    data's span; ``strict=True`` also refuses intervals reaching outside the data.

    Parameters
    ----------
    obj : TimeSeries, FrequencySeries or XYData
        The series to cut.
    times : list, optional
        Time intervals ``[start, end)`` of a TimeSeries: ``[t1, t2]``,
        ``[t1, t2, t3, t4]`` or ``[(t1, t2), (t3, t4)]``.  Numbers (or Quantities) are
        seconds from ``t0`` (the x axis, whatever ``t0`` is); astropy ``Time`` objects or
        ISO strings are absolute UTC.  An end of ``None`` means to the end of the data
        (the last sample included), as do LTPDA's spellings: an end of ``0``
        (``[10, 0]``: from 10 s to the end) and a negative end before its start, which
        counts back from the end of the data (``[10, -5]``: from 10 s to 5 s before the
        end; LTPDA's ``nsecs − 5``).  A start of ``None`` is the first sample.
    samples : list, optional
        Index intervals ``[i0, i1)`` (integers, 0-based, end excluded, as Python slices,
        ``0 <= i0 < i1 <= len(obj)``), paired as ``times``.
    frequencies : list, optional
        Closed intervals ``[f1, f2]`` of the x axis in Hz (spectra), paired as ``times``.
    x : list, optional
        Closed intervals ``[x1, x2]`` of the x axis in its units (spectra, XYData).
    timespans : Timespan or list of Timespan, optional
        Absolute time intervals of a TimeSeries (see :func:`Timespan`).
    chunks : int, optional
        Number of contiguous pieces of ``len // chunks`` samples, an integer in
        [1, len(obj)].
    duration : float or Quantity, optional
        Contiguous pieces of ``duration`` seconds (> 0, a whole number of samples, at
        most the whole series) of an evenly sampled series.
    remainder : {"last", "keep", "drop"}
        With ``chunks`` and ``duration``, what happens to the samples left over:
        ``"last"`` (default) gives them to the last piece (LTPDA's ``match``),
        ``"keep"`` makes them a shorter piece of their own, ``"drop"`` drops them.
    strict : bool
        Refuse intervals that reach outside the data (default False: they are clipped
        to it, but must select at least one sample).

    Returns
    -------
    list
        One object of ``obj``'s class per segment, in the order given.

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries.from_expression("t", fs=1, nsecs=10, t0="2020-01-01T00:00:00")
    >>> a, b = ts.split(times=[(2, 4), (7, 9)])
    >>> a.y, b.x
    (array([2., 3.]), array([7., 8.]))
    >>> [len(p) for p in ts.split(chunks=3)]
    [3, 3, 4]
    >>> [len(p) for p in ts.split(duration=4, remainder="keep")]
    [4, 4, 2]
    """
    check_series(obj, "split", _SERIES)
    given = {k: v for k, v in (("times", times), ("samples", samples), ("frequencies", frequencies),
                               ("x", x), ("timespans", timespans), ("chunks", chunks),
                               ("duration", duration)) if v is not None}
    if len(given) != 1:
        raise ParameterError("split: give exactly one of times, samples, frequencies, x, timespans, "
                             f"chunks, duration (got {', '.join(given) or 'none'})")
    n = len(obj)
    remainder = one_of(remainder, "remainder", ("last", "keep", "drop"), opname="split")
    strict = as_bool(strict, "strict", opname="split")
    if chunks is not None or duration is not None:
        if chunks is not None:
            k = as_int(chunks, "chunks", minimum=1, maximum=max(n, 1), opname="split")
            size = n // k
        else:
            check_even(obj, "split(duration=...)")
            fsamples = as_float(duration, "duration", minimum=0, low="exclusive", unit="s",
                                opname="split") * obj.fs
            size = round(fsamples)
            if abs(fsamples - size) > 1e-9 * max(1.0, fsamples) or not 1 <= size <= n:
                raise ParameterError(f"split: duration={duration!r} s must be a whole number of samples "
                                     f"between 1 and {n} at fs={obj.fs:g} Hz")
            k = n // size
        bounds = [(i * size, (i + 1) * size) for i in range(k)]
        if k * size < n:
            if remainder == "last":
                bounds[-1] = (bounds[-1][0], n)
            elif remainder == "keep":
                bounds.append((k * size, n))
        return [subset(obj, slice(a, b)) for a, b in bounds]
    if samples is not None:
        out = []
        for a, b in pairs(samples, "samples"):
            i0, i1 = int(a), int(b)
            if i0 != a or i1 != b:
                raise ParameterError(f"split: samples interval ({a!r}, {b!r}) must be integers")
            if not 0 <= i0 < i1 <= n:
                raise ParameterError(f"split: samples interval [{i0}, {i1}) is outside 0..{n} "
                                     f"(the data {obj.name!r} has {n} samples)")
            out.append(subset(obj, slice(i0, i1)))
        return out
    if times is not None or timespans is not None:
        if not isinstance(obj, TimeSeries):
            raise ParameterTypeError(f"split: times/timespans need a TimeSeries, got {type(obj).__name__}")
        if timespans is not None:
            if not isinstance(timespans, Timespan | list | tuple):
                raise ParameterTypeError(f"split: timespans={timespans!r} must be a Timespan or a list "
                                         "of them")
            spans = [timespans] if isinstance(timespans, Timespan) else list(timespans)
            intervals = []
            for s in spans:
                if not isinstance(s, Timespan):
                    raise ParameterTypeError(f"split: timespans must be Timespan objects, got "
                                             f"{type(s).__name__}")
                lo = seconds_between(obj.t0, s.start)
                intervals.append((lo, lo + s.duration, f"{s.start.isot} – {s.end.isot} UTC"))
        else:
            intervals = []
            first, end = series_span(obj)
            for a, b in pairs(times, "times"):
                lo = first if a is None else to_x(obj, a, "times")
                if b is None:
                    hi = math.inf
                else:
                    hi = to_x(obj, b, "times")
                    if _numeric_end(b) and hi == 0.0:
                        hi = math.inf  # LTPDA: an end of 0 is the end of the data
                    elif _numeric_end(b) and hi < 0.0 and hi < lo:
                        hi = end + hi  # LTPDA: a negative end counts back from the end
                intervals.append((lo, hi, f"[{a!s}, {b!s}) = x {lo:g} s to {hi:g} s"))
        return [subset(obj, _interval_slice(obj, lo, hi, False, strict, what))
                for lo, hi, what in intervals]
    if isinstance(obj, TimeSeries):
        raise ParameterTypeError("split: frequencies/x intervals are for spectra and XYData; "
                                 "use times= for a TimeSeries")
    ranges = pairs(frequencies if frequencies is not None else x, "frequencies" if x is None else "x")
    return [subset(obj, _interval_slice(obj, float(a), float(b), True, strict, f"[{a!r}, {b!r}]"))
            for a, b in ranges]


@operation("select", category="preprocessing", methods=_SERIES)
def select(obj: Any, indices: Any) -> Any:
    """Keep the samples at the given 0-based ``indices`` (LTPDA ``select``).

    A regular pick (every k-th sample) of an even series stays even; an
    irregular one becomes an unevenly sampled series.

    Parameters
    ----------
    obj : TimeSeries, FrequencySeries or XYData
        The series.
    indices : sequence of int
        Non-empty, strictly increasing, each in [0, len(obj)).

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries([0.0, 1.0, 2.0, 3.0, 4.0], fs=1)
    >>> ts.select([0, 2, 4]).fs
    0.5
    >>> ts.select([0, 1, 3]).x
    array([0., 1., 3.])
    """
    check_series(obj, "select", _SERIES)
    idx = np.asarray(indices)
    if idx.dtype.kind not in "iu" or idx.ndim != 1 or idx.size == 0:
        raise ParameterError(f"select: indices={indices!r} must be a non-empty list of integers")
    n = len(obj)
    if idx.min() < 0 or idx.max() >= n:
        raise ParameterError(f"select: indices must be within 0..{n - 1} (got {idx.min()}..{idx.max()})")
    if idx.size > 1 and np.any(np.diff(idx) <= 0):
        raise ParameterError("select: indices must be strictly increasing")
    return subset(obj, idx)


_FILLS = ("nan", "zeros", "linear")


@operation("join", category="preprocessing")
def join(objects: Sequence[Any], *, fill: str | None = None, overlap: str = "drop",
         tolerance: float = 0.01) -> Any:
    """Concatenate series in time (or in x) after checking they fit together.

    The series must share class, units and (for even TimeSeries) ``fs``; they
    are sorted by start time.  Their sample grids must agree to ``tolerance``
    of a sample period.  Samples of a later series overlapping an earlier one
    are dropped (``overlap="drop"``, as LTPDA) or refused (``"error"``).  A gap
    is refused unless ``fill`` is ``"nan"``, ``"zeros"`` or ``"linear"``
    (straight line between the samples on each side).  The result keeps the
    first series' ``t0``.  Spectra and XYData are merged by x (duplicates refused); spectra keep
    ``enbw`` and ``navs`` as one value where the parts agree, else per bin.

    Parameters
    ----------
    objects : list of TimeSeries, FrequencySeries or XYData
        The parts, at least one, of one class and one set of units (all with ``dy`` or
        none); in any order.
    fill : {None, "nan", "zeros", "linear"}
        How gaps between even TimeSeries are filled: refused (default None), NaN samples,
        zeros, or a straight line between the samples on each side.
    overlap : {"drop", "error"}
        Samples of a later part that overlap an earlier one are dropped (default, as
        LTPDA) or refused.
    tolerance : float
        How far, as a fraction of the sample period (≥ 0, default 0.01), the sample grids
        of even TimeSeries may disagree.

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries.from_expression("t", fs=1, nsecs=10, yunits="m")
    >>> a, b = ts.split(times=[(0, 4), (6, 10)])
    >>> lt.join([a, b], fill="nan").y[3:7]
    array([ 3., nan, nan,  6.])
    """
    if not isinstance(objects, Sequence) or isinstance(objects, str):
        raise ParameterTypeError(f"join: objects={objects!r} must be a list of series")
    tolerance = as_float(tolerance, "tolerance", minimum=0, opname="join")
    items = list(objects)
    if not items:
        raise ParameterError("join: objects=[] is empty")
    first = items[0]
    check_series(first, "join", _SERIES)
    for i, o in enumerate(items):
        if type(o) is not type(first):
            raise ParameterTypeError(f"join: objects[{i}] is a {type(o).__name__}, objects[0] a "
                                     f"{type(first).__name__}")
        if o.yunits != first.yunits:
            raise UnitsError(f"join: objects[{i}] ({o.name!r}) has units [{display_unit(o.yunits)}] but "
                             f"objects[0] ({first.name!r}) has [{display_unit(first.yunits)}]; "
                             "convert with to_units first")
    if fill is not None and fill not in _FILLS:
        raise ParameterError(f"join: fill={fill!r} must be None (refuse gaps) or one of {_FILLS}")
    if overlap not in ("drop", "error"):
        raise ParameterError(f"join: overlap={overlap!r} must be 'drop' or 'error'")
    if len(items) == 1:
        return first._replace()
    has_dy = [o.dy is not None for o in items]
    if any(has_dy) and not all(has_dy):
        raise ParameterError("join: some series have uncertainties dy and some do not")
    if isinstance(first, TimeSeries) and first.fs is not None:
        return _join_even(items, fill, overlap, tolerance)
    # uneven time series, spectra, XYData: merge by x
    xs = []
    for o in items:
        xo = o.x
        if isinstance(o, TimeSeries):
            if o.fs is not None:
                raise XAxisError("join: cannot join evenly and unevenly sampled series (use fixfs)")
            xo = xo + seconds_between(first.t0, o.t0)
        xs.append(xo)
    x = np.concatenate(xs)
    order = np.argsort(x, kind="stable")
    xs_sorted = x[order]
    if np.any(np.diff(xs_sorted) <= 0):
        raise XAxisError("join: the series share x values; they overlap")
    y = np.concatenate([o.y for o in items])[order]
    dy = np.concatenate([o.dy for o in items])[order] if all(has_dy) else None
    if isinstance(first, FrequencySeries):
        sizes = [len(o) for o in items]
        return like(first, y, x=xs_sorted, dy=dy, enbw=_merged([o.enbw for o in items], sizes, order),
                    navs=_merged([o.navs for o in items], sizes, order))
    return like(first, y, x=xs_sorted, dy=dy)


def _merged(values: list[Any], sizes: list[int], order: np.ndarray) -> Any:
    """Spectra's enbw/navs after a merge: one value if all agree, else per bin (None if unknown)."""
    if any(v is None for v in values):
        return None
    if all(not isinstance(v, np.ndarray) for v in values) and len(set(values)) == 1:
        return values[0]
    per_bin = np.concatenate([np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v, n in
                              zip(values, sizes, strict=True)])
    return per_bin[order]


def _join_even(items: list[TimeSeries], fill: str | None, overlap: str, tolerance: float) -> TimeSeries:
    first = items[0]
    fs = first.fs
    assert fs is not None
    for i, o in enumerate(items):
        if o.fs is None or abs(o.fs - fs) > 1e-9 * fs:
            raise XAxisError(f"join: objects[{i}] has fs={o.fs!r} Hz but objects[0] has fs={fs!r} Hz "
                             "(resample first)")
    # sample positions (in samples) of each series' first sample on the first series' grid
    starts = np.array([(seconds_between(first.t0, o.t0) + o.toffset - first.toffset) * fs for o in items])
    order = np.argsort(starts, kind="stable")
    ys, dys = [], []
    pos = None  # next expected sample number
    prev = None
    for i in order:
        o, s = items[i], starts[i]
        k = round(s)
        if abs(s - k) > tolerance:
            raise XAxisError(f"join: objects[{i}] ({o.name!r}) starts {abs(s - k):.3g} samples off the "
                             f"sample grid of objects[0] (tolerance={tolerance}); use interp/fixfs first")
        if pos is None:
            start_sample, pos = k, k
        skip = 0
        if k < pos:
            if overlap == "error":
                raise XAxisError(f"join: objects[{i}] ({o.name!r}) overlaps the previous series by "
                                 f"{pos - k} samples (overlap='error')")
            skip = pos - k
            if skip >= len(o):
                continue
        elif k > pos:
            gap = k - pos
            if fill is None:
                raise XAxisError(f"join: a gap of {gap} samples ({gap / fs:g} s) before objects[{i}] "
                                 f"({o.name!r}); pass fill='nan', 'zeros' or 'linear' to fill it")
            if fill == "nan":
                seg = np.full(gap, np.nan, dtype=o.y.dtype)
            elif fill == "zeros":
                seg = np.zeros(gap, dtype=o.y.dtype)
            else:
                assert prev is not None  # a gap follows a series: the first one sets pos
                a, b = prev.y[-1], o.y[0]
                seg = a + (b - a) * np.arange(1, gap + 1) / (gap + 1)
            ys.append(seg)
            if o.dy is not None:
                dys.append(np.full(gap, np.nan if fill == "nan" else 0.0))
        ys.append(o.y[skip:])
        if o.dy is not None:
            dys.append(o.dy[skip:])
        pos = k + len(o)
        prev = o
    y = np.concatenate(ys)
    dy = np.concatenate(dys) if dys else None
    return like(first, y, dy=dy, fs=fs, toffset=first.toffset + start_sample / fs)


_PadMode = Literal["constant", "edge", "reflect", "symmetric", "mean", "linear_ramp", "wrap"]
_PAD_MODES: tuple[_PadMode, ...] = get_args(_PadMode)


@operation("pad", category="preprocessing", methods=(TimeSeries,))
def pad(ts: TimeSeries, *, before: int = 0, after: int = 0, mode: str = "constant",
        value: float = 0.0) -> TimeSeries:
    """Add ``before``/``after`` samples to an evenly sampled series (``numpy.pad`` modes).

    ``mode="constant"`` pads with ``value`` (in the series' units); the first
    sample time moves back by ``before / fs``.

    Parameters
    ----------
    ts : TimeSeries
        Evenly sampled data.
    before, after : int
        Samples added before the first and after the last sample, integers ≥ 0
        (default 0); the result must fit the size limit.
    mode : {"constant", "edge", "reflect", "symmetric", "mean", "linear_ramp", "wrap"}
        The ``numpy.pad`` mode (default ``"constant"``), case-insensitive.  Uncertainties
        are padded with zeros (``"constant"``) or the edge values.
    value : float or Quantity
        The padding value of ``mode="constant"``, in the series' units (default 0; NaN
        allowed, to mark the padding as missing).

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries([1.0, 2.0], fs=1)
    >>> p = ts.pad(before=1, after=2, mode="edge")
    >>> p.y, p.toffset
    (array([1., 1., 2., 2., 2.]), -1.0)
    """
    fs = check_even(ts, "pad")
    b = as_int(before, "before", minimum=0, opname="pad")
    a = as_int(after, "after", minimum=0, opname="pad")
    mode = one_of(mode, "mode", _PAD_MODES, opname="pad")
    value = as_float(value, "value", unit=ts.yunits, finite=False, opname="pad")
    check_size(len(ts) + b + a, f"before={before!r} + len(ts)={len(ts)} + after={after!r}", opname="pad")
    return _pad(ts, fs, b, a, mode, value)


def _pad(ts: TimeSeries, fs: float, b: int, a: int, mode: str, value: float) -> TimeSeries:
    kw: dict[str, Any] = {"constant_values": value} if mode == "constant" else {}
    # mode is one of _PAD_MODES: pad checked it with one_of, zeropad passes "constant"
    y = np.pad(ts.y, (b, a), mode=cast(_PadMode, mode), **kw)
    dy = None if ts.dy is None else np.pad(ts.dy, (b, a), mode="constant" if mode == "constant" else "edge")
    return like(ts, y, dy=dy, toffset=ts.toffset - b / fs)


@operation("zeropad", category="preprocessing", methods=(TimeSeries,))
def zeropad(ts: TimeSeries, *, factor: float | None = 2.0, n: int | None = None,
            position: str = "post") -> TimeSeries:
    """Pad with zeros to ``factor`` × the length, or by ``n`` samples (LTPDA ``zeropad``).

    ``position`` is ``"post"`` (after the data), ``"pre"`` or ``"both"`` (split evenly).

    Parameters
    ----------
    ts : TimeSeries
        Evenly sampled data.
    factor : float, optional
        The padded length as a multiple of the length, ≥ 1 (default 2; rounded to whole
        samples).  Ignored when ``n`` is given.
    n : int, optional
        The number of zeros added, an integer ≥ 0 (default None: use ``factor``).
    position : {"post", "pre", "both"}
        Where the zeros go (default ``"post"``); ``"both"`` puts the extra one after.

    Examples
    --------
    >>> import pyltpda as lt
    >>> lt.TimeSeries([1.0, 2.0], fs=1).zeropad().y
    array([1., 2., 0., 0.])
    """
    fs = check_even(ts, "zeropad")
    if n is None:
        if factor is None:
            raise ParameterError("zeropad: factor=None: give a factor >= 1 or n")
        factor = as_float(factor, "factor", minimum=1, opname="zeropad")
        check_size(len(ts) * factor, f"factor={factor!r} × len(ts)={len(ts)}", opname="zeropad")
        total = round(len(ts) * factor) - len(ts)
    else:
        total = as_int(n, "n", minimum=0, opname="zeropad")
        check_size(len(ts) + total, f"n={n!r} + len(ts)={len(ts)}", opname="zeropad")
    position = one_of(position, "position", ("post", "pre", "both"), opname="zeropad")
    if position == "post":
        b, a = 0, total
    elif position == "pre":
        b, a = total, 0
    elif position == "both":
        b, a = total // 2, total - total // 2
    else:
        raise ParameterError(f"zeropad: position={position!r} must be 'post', 'pre' or 'both'")
    return _pad(ts, fs, b, a, "constant", 0.0)


def _keep(obj: Any, mask: np.ndarray, opname: str) -> Any:
    if mask.all():
        return obj._replace()
    if not mask.any():
        raise ParameterError(f"{opname}: no sample of {_first_param(opname)}={obj.name!r} is left")
    if isinstance(obj, CData):
        y = obj.y.reshape(-1)[mask]
        dy = None if obj.dy is None else obj.dy.reshape(-1)[mask]
        return like(obj, y, dy=dy)
    return subset(obj, np.flatnonzero(mask))


@operation("removeval", category="preprocessing", methods=(*_SERIES, CData))
def removeval(obj: Any, *, values: Any = (), nan: bool = True, inf: bool = True) -> Any:
    """Drop samples that are NaN (``nan``), ±inf (``inf``) or equal to one of ``values``.

    Dropping samples from an even TimeSeries leaves it unevenly sampled.

    Parameters
    ----------
    obj : TimeSeries, FrequencySeries, XYData or CData
        The data (a CData is flattened).
    values : float, array_like or Quantity
        Values to drop (in the data's units; default ``()``: none), compared exactly.
    nan : bool
        Drop NaN samples (default True).
    inf : bool
        Drop ±inf samples (default True).

    Examples
    --------
    >>> import pyltpda as lt, numpy as np
    >>> ts = lt.TimeSeries([1.0, np.nan, 3.0, -999.0], fs=1)
    >>> r = ts.removeval(values=[-999.0])
    >>> r.y, r.x
    (array([1., 3.]), array([0., 2.]))
    """
    check_series(obj, "removeval", (*_SERIES, CData))
    nan = as_bool(nan, "nan", opname="removeval")
    inf = as_bool(inf, "inf", opname="removeval")
    values = as_float_array(values, "values", unit=obj.yunits, ndim=None, finite=False,
                            opname="removeval")
    y = obj.y.reshape(-1)
    bad = np.zeros(y.shape, dtype=bool)
    if nan:
        bad |= np.isnan(y)
    if inf:
        bad |= np.isinf(y)
    for v in np.atleast_1d(np.asarray(values, dtype=np.result_type(y.dtype, np.float64))):
        bad |= y == v
    return _keep(obj, ~bad, "removeval")


@operation("find", category="preprocessing", methods=(*_SERIES, CData))
def find(obj: Any, condition: str) -> Any:
    """Keep the samples for which ``condition`` holds (LTPDA ``find``).

    ``condition`` is a safe expression (never ``eval``-ed) of ``y``, ``x``
    (``t`` for time series, ``f`` for spectra), ``dy`` and ``n`` (sample index),
    e.g. ``"(abs(y) < 3e-9) & (t > 100)"`` (``&``, ``|`` bind tighter than comparisons,
    as in numpy: put comparisons in parentheses).

    Parameters
    ----------
    obj : TimeSeries, FrequencySeries, XYData or CData
        The data (a CData is flattened).
    condition : str
        The expression, giving true/false per sample; at least one sample must be kept.

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries([1.0, -2.0, 3.0, -4.0], fs=1)
    >>> ts.find("y > 0").y
    array([1., 3.])
    """
    check_series(obj, "find", (*_SERIES, CData))
    if not isinstance(condition, str):
        raise ParameterTypeError(f"find: condition={condition!r} must be a string such as 'y > 0'")
    y = obj.y.reshape(-1)
    variables: dict[str, Any] = {"y": y, "n": np.arange(y.size)}
    if obj.dy is not None:
        variables["dy"] = obj.dy.reshape(-1)
    if isinstance(obj, Series):
        variables["x"] = obj.x
        variables["t" if isinstance(obj, TimeSeries) else "f" if isinstance(obj, FrequencySeries) else
                  "x"] = obj.x
    try:
        mask = np.asarray(evaluate(condition, variables))
    except ParameterError as exc:
        raise type(exc)(f"find: condition={condition!r}: {exc}") from None
    if mask.dtype != bool:
        raise ParameterError(f"find: condition={condition!r} must be a comparison (true/false per sample)")
    mask = np.broadcast_to(mask, y.shape)
    return _keep(obj, mask, "find")


@operation("sort", category="preprocessing", methods=(XYData, CData, FrequencySeries, TimeSeries))
def sort(obj: Any, *, by: str = "x", descending: bool = False) -> Any:
    """Sort XYData by ``x`` or ``y``, or CData values (LTPDA ``sort``).

    A TimeSeries or FrequencySeries is always sorted by x; asking for ``by="y"``
    there raises (its x axis must increase), so convert to XYData first.

    Parameters
    ----------
    obj : XYData, CData, TimeSeries or FrequencySeries
        The data (a CData is flattened and sorted by value).
    by : {"x", "y"}
        Sort key of XYData (default ``"x"``), case-insensitive.
    descending : bool
        Largest first (default False; XYData and CData only).

    Examples
    --------
    >>> import pyltpda as lt
    >>> d = lt.XYData([3.0, 1.0, 2.0], x=[0.0, 1.0, 2.0])
    >>> d.sort(by="y").x
    array([1., 2., 0.])
    """
    by = one_of(by, "by", ("x", "y"), opname="sort")
    descending = as_bool(descending, "descending", opname="sort")
    if isinstance(obj, TimeSeries | FrequencySeries):
        if by == "y" or descending:
            raise ParameterError(f"sort: a {type(obj).__name__} keeps increasing x; "
                                 "sort an XYData instead")
        return obj._replace()
    if isinstance(obj, CData):
        y = obj.y.reshape(-1)
        order = np.argsort(y, kind="stable")
    elif isinstance(obj, XYData):
        order = np.argsort(obj.x if by == "x" else obj.y, kind="stable")
    else:
        raise ParameterTypeError(f"sort: obj= must be an XYData, CData, TimeSeries or "
                                 f"FrequencySeries, got {type(obj).__name__}")
    if descending:
        order = order[::-1]
    if isinstance(obj, CData):
        return like(obj, obj.y.reshape(-1)[order],
                    dy=None if obj.dy is None else obj.dy.reshape(-1)[order])
    return subset(obj, order)


@operation("timeshift", category="preprocessing", methods=(TimeSeries,))
def timeshift(ts: TimeSeries, offset: float | None = None) -> TimeSeries:
    """Shift the time axis by ``offset`` seconds, data unchanged (LTPDA ``timeshift``).

    With ``offset=None`` the first sample becomes x = 0 and ``t0`` moves to its
    absolute time (nothing moves in absolute time).

    Parameters
    ----------
    ts : TimeSeries
        The series; its samples and ``t0`` are kept (with ``offset``).
    offset : float, Quantity, str or astropy.time.Time, optional
        The shift in seconds, finite (positive: later x).  An absolute time (ISO string
        or Time) shifts by its distance from ``t0``.  Default None: start at x = 0.

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries([1.0, 2.0], fs=1, t0="2020-01-01T00:00:00")
    >>> ts.timeshift(10.0).x
    array([10., 11.])
    """
    check_series(ts, "timeshift", (TimeSeries,))
    if offset is None:
        first = float(ts.x[0]) if len(ts) else 0.0
        t0 = (ts.t0 + first * u.s).utc
        if ts.fs is not None:
            return ts._replace(t0=t0, toffset=0.0, xcache=None)
        return like(ts._replace(t0=t0), ts.y, x=ts.x - first, dy=ts.dy)
    d = to_x(ts, offset, "offset")
    if ts.fs is not None:
        return ts._replace(toffset=ts.toffset + d, xcache=None)
    return like(ts, ts.y, x=ts.x + d, dy=ts.dy)

