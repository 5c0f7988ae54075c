"""``Timespan``: an interval of UTC time, and the common interval of several series."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import astropy.units as u
import numpy as np
from astropy.time import Time

from pyltpda.errors import InvalidObjectError, ParameterError, ParameterTypeError, XAxisError
from pyltpda.history.registry import operation
from pyltpda.objects.base import LTPDAObject, as_subclass
from pyltpda.objects.timeseries import TimeSeries, as_time
from pyltpda.validation import as_float

__all__ = ["Timespan", "common_interval", "series_span", "timespan_of"]


class Timespan(LTPDAObject):
    """A half-open interval ``[start, end)`` of UTC time (LTPDA's ``timespan``).

    Parameters
    ----------
    start : astropy.time.Time, str or float
        Start (ISO string, Time, or GPS seconds).
    end : astropy.time.Time, str or float, optional
        End; give either ``end`` or ``duration``.
    duration : float, optional
        Length in seconds.
    name, description : str

    Examples
    --------
    >>> import pyltpda as lt
    >>> span = lt.Timespan("2016-03-01T12:00:00", duration=600.0, name="run 1")
    >>> span.end.isot, span.duration
    ('2016-03-01T12:10:00.000', 600.0)
    >>> span.contains("2016-03-01T12:05:00")
    True
    """

    __slots__ = ("_duration", "_start")
    _duration: float
    _start: Time

    def __new__(cls, start: Any, end: Any = None, *, duration: float | None = None, name: str = "",
                description: str = "") -> Timespan:
        return as_subclass(_timespan_op(start, end, duration=duration, name=name, description=description), cls)

    @classmethod
    def _build(cls, start: Any, end: Any = None, *, duration: float | None = None, name: str = "",
               description: str = "") -> Timespan:
        t_start = as_time(start, "start")
        if (end is None) == (duration is None):
            raise ParameterError(f"Timespan: give exactly one of end={end!r} and duration={duration!r}")
        if end is not None:
            t_end = as_time(end, "end")
            d = float((t_end - t_start).to_value(u.s))
            if d < 0:
                raise ParameterError(f"Timespan: end={t_end.isot} is before start={t_start.isot}")
        else:
            d = as_float(duration, "duration", minimum=0, unit=u.s, opname="Timespan")
        return cls._make(start=t_start, duration=d, name=name, description=description)

    @property
    def start(self) -> Time:
        """Start (UTC)."""
        return self._start

    @property
    def end(self) -> Time:
        """End (UTC, excluded)."""
        return (self._start + self._duration * u.s).utc

    @property
    def duration(self) -> float:
        """Length in seconds (stored exactly as given)."""
        return self._duration

    def contains(self, time: Any) -> bool:
        """Whether ``time`` (Time, ISO string or GPS seconds) lies in ``[start, end)``."""
        dt = float((as_time(time, "time") - self._start).to_value(u.s))
        return 0 <= dt < self._duration

    def overlaps(self, other: Timespan) -> bool:
        """Whether the two spans share some time."""
        dt = float((other._start - self._start).to_value(u.s))
        return dt < self._duration and -dt < other._duration

    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        return ({"name": self.name, "description": self.description,
                 "start": [float(self._start.jd1), float(self._start.jd2)],
                 "duration": self._duration}, {})

    @classmethod
    def _from_state(cls, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> Timespan:
        try:
            start = Time(*map(float, meta["start"]), format="jd", scale="utc")
            duration = float(meta["duration"])
        except (KeyError, TypeError, ValueError) as exc:
            raise InvalidObjectError(f"bad Timespan metadata: {exc}") from None
        return cls._build(start, duration=duration, name=str(meta.get("name", "")),
                          description=str(meta.get("description", "")))

    def _summary(self) -> dict[str, Any]:
        s = super()._summary()
        s.update(start=self._start.isot, end=self.end.isot, duration=f"{self.duration:g} s")
        return s

    def __repr__(self) -> str:
        return (f"<Timespan {self.name!r}: {self._start.isot} – {self.end.isot} UTC, "
                f"{self.duration:g} s>")


@operation("Timespan", category="preprocessing", script="function:lt.Timespan")
def _timespan_op(start: Any, end: Any = None, *, duration: float | None = None, name: str = "",
                 description: str = "") -> Timespan:
    """Make a Timespan from a start and an end or a duration (see :class:`pyltpda.Timespan`).

    Parameters
    ----------
    start : astropy.time.Time, str or float
        The start (UTC): an astropy Time, an ISO UTC string or GPS seconds.
    end : astropy.time.Time, str or float, optional
        The end (UTC, excluded), not before ``start``.  Give ``end`` or ``duration``.
    duration : float or Quantity, optional
        The length in seconds, finite and ≥ 0 (0: an instant).
    name, description : str
        Free text kept with the Timespan (default ``""``).
    """
    return Timespan._build(start, end, duration=duration, name=name, description=description)


def series_span(ts: TimeSeries) -> tuple[float, float]:
    """``[first sample, last sample + one period)`` in seconds from ``ts.t0``.

    For unevenly sampled data the period is the last sampling interval.
    """
    x = ts.x
    if x.size == 0:
        raise ParameterError(f"the series {ts.name!r} is empty")
    if ts.fs is not None:
        step = 1.0 / ts.fs
    else:
        step = float(x[-1] - x[-2]) if x.size > 1 else 0.0
    return float(x[0]), float(x[-1]) + step


@operation("pre_timespan_of", category="preprocessing", methods=(TimeSeries,), method_name="timespan")
def timespan_of(ts: TimeSeries) -> Timespan:
    """The Timespan a series covers: from its first sample to one period after its last.

    For unevenly sampled data the period is the last sampling interval.

    Parameters
    ----------
    ts : TimeSeries
        A non-empty series.

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries.zeros(fs=2, nsecs=5, t0="2020-01-01T00:00:00")
    >>> ts.timespan().duration
    5.0
    """
    if not isinstance(ts, TimeSeries):
        raise ParameterTypeError(f"timespan: ts= needs a TimeSeries, got {type(ts).__name__}")
    a, b = series_span(ts)
    return Timespan._build(ts.t0 + a * u.s, duration=b - a, name=ts.name)


@operation("common_interval", category="preprocessing")
def common_interval(series: Sequence[Any]) -> Timespan:
    """The Timespan covered by all the given TimeSeries (and Timespans).

    Raises :class:`~pyltpda.errors.XAxisError` when they do not overlap.

    Parameters
    ----------
    series : list of TimeSeries or Timespan
        At least one; a series covers :func:`timespan` (first sample to one period after
        its last).

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.TimeSeries.zeros(fs=1, nsecs=100, t0=1000.0)
    >>> b = lt.TimeSeries.zeros(fs=1, nsecs=100, t0=1050.0)
    >>> round(lt.common_interval([a, b]).duration, 9)
    50.0
    """
    if not isinstance(series, Sequence) or isinstance(series, str):
        raise ParameterTypeError(f"common_interval: series={series!r} must be a list of TimeSeries "
                                 "or Timespans")
    items = list(series)
    if not items:
        raise ParameterError("common_interval: series=[] is empty")
    # (start relative to the first item's reference time, duration, label)
    ref = None
    spans = []
    for i, obj in enumerate(items):
        if isinstance(obj, Timespan):
            t, lo, hi = obj.start, 0.0, obj.duration
        elif isinstance(obj, TimeSeries):
            t = obj.t0
            lo, hi = series_span(obj)
        else:
            raise ParameterTypeError(f"common_interval: series[{i}] is a {type(obj).__name__}, "
                                     "not a TimeSeries or Timespan")
        if ref is None:
            ref = t
        shift = float((t - ref).to_value(u.s))
        spans.append((lo + shift, hi + shift, obj.name or f"#{i}"))
    i0 = int(np.argmax([s[0] for s in spans]))
    i1 = int(np.argmin([s[1] for s in spans]))
    start, end = spans[i0][0], spans[i1][1]
    if start >= end:
        raise XAxisError(f"common_interval: no common time: {spans[i0][2]!r} starts "
                         f"{start - spans[i1][1]:g} s after {spans[i1][2]!r} ends")
    return Timespan._build(ref + start * u.s, duration=end - start, name="common interval")
