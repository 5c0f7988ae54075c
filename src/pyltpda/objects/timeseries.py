"""Time series: evenly sampled (``fs``) or not (``x``), with an absolute UTC start ``t0``."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import astropy.units as u
import numpy as np
from astropy.time import Time

from pyltpda._methods import TimeSeriesMethods
from pyltpda.errors import InvalidObjectError, ParameterError, XAxisError
from pyltpda.objects.base import as_subclass
from pyltpda.objects.data import Series, as_data_array, as_dy, as_number
from pyltpda.units import display_unit
from pyltpda.validation import as_unit

__all__ = ["DEFAULT_T0", "TimeSeries", "as_time"]

#: LTPDA's default start time.
DEFAULT_T0 = "1970-01-01T00:00:00"

_EVEN_TOLERANCE = 1e-9


def as_time(value: Any, name: str = "t0") -> Time:
    """Parse a UTC time: astropy Time, ISO string, or GPS seconds (float)."""
    if value is None:
        return Time(DEFAULT_T0, format="isot", scale="utc")
    if isinstance(value, Time):
        if not value.isscalar:
            raise ParameterError(f"{name}={value!r} must be a scalar time")
        return value.utc
    if isinstance(value, str):
        try:
            return Time(value.strip(), scale="utc")
        except ValueError:
            # astropy lists every format it tried: ten lines that do not say what to type
            raise ParameterError(f"{name}={value!r} is not a time: give an ISO UTC time such as "
                                 "'2016-03-01T12:00:00' or '2016-03-01', an astropy Time, "
                                 "or GPS seconds") from None
    if isinstance(value, int | float | np.number) and not isinstance(value, bool):
        return Time(float(value), format="gps").utc
    raise ParameterError(f"{name}={value!r} is not a time (Time, ISO string or GPS seconds)")


class TimeSeries(Series, TimeSeriesMethods):
    """A time series with units and optional uncertainties.

    Parameters
    ----------
    y : array_like
        The samples, real or complex.
    fs : float, optional
        Sampling frequency in Hz.  Evenly sampled: ``x = toffset + n / fs``.
    x : array_like, optional
        Sample times in seconds relative to ``t0`` (strictly increasing),
        for unevenly sampled data.  Evenly spaced ``x`` is recognised and
        stored as ``fs`` and ``toffset``.
    t0 : astropy.time.Time, str or float, optional
        Absolute UTC time of x = 0 (default 1970-01-01T00:00:00, as LTPDA).
        Strings are ISO times, numbers GPS seconds.
    toffset : float
        Time of the first sample relative to ``t0``, seconds (evenly sampled).
    yunits : str or astropy unit
        Units of ``y``; LTPDA spellings like ``"m s^-2"`` are accepted.
    name, description : str
    dy : array_like or float, optional
        Standard uncertainty of each sample.

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries([0.0, 1.0, 0.0, -1.0], fs=2.0, yunits="m", name="x")
    >>> ts.fs, ts.nsecs, len(ts)
    (2.0, 2.0, 4)
    >>> ts.x
    array([0. , 0.5, 1. , 1.5])
    """

    __slots__ = ("_fs", "_t0", "_toffset", "_xarr", "_xcache")
    _fs: float | None
    _t0: Time
    _toffset: float
    _xarr: np.ndarray | None
    _xcache: np.ndarray | None
    xunits = u.s

    def __new__(cls, y: Any, *, fs: float | None = None, x: Any = None, t0: Any = None,
                toffset: float = 0.0, yunits: Any = "", name: str = "", description: str = "",
                dy: Any = None) -> TimeSeries:
        from pyltpda.objects.constructors import timeseries

        return as_subclass(timeseries(y, fs=fs, x=x, t0=t0, toffset=toffset, yunits=yunits, name=name,
                          description=description, dy=dy), cls)

    @staticmethod
    def from_text(path: Any, **kwargs: Any) -> Any:
        """Read time series from columns of a text or CSV file at ``path``.

        The file is read (at most a bounded number of bytes) and its content handed to the
        recorded constructor :meth:`from_text_content`, which takes the same keywords
        (``columns``, ``fs``, ``delimiter``, ...), so the history holds the text itself.

        Parameters
        ----------
        path : str or path-like
            The file to read.
        **kwargs
            Passed to :meth:`from_text_content`.
        """
        from pyltpda.objects.constructors import from_text

        return from_text(path, **kwargs)

    @classmethod
    def _build(cls, y: Any, *, fs: float | None = None, x: Any = None, t0: Any = None,
               toffset: float = 0.0, yunits: Any = "", name: str = "", description: str = "",
               dy: Any = None, copy: bool = True, procinfo: Mapping[str, Any] | None = None) -> TimeSeries:
        """Validate and build (no history)."""
        yarr = as_data_array(y) if copy else y
        if yarr.ndim != 1:
            raise InvalidObjectError(f"y must be 1-D, got shape {yarr.shape}")
        if fs is not None:
            fs = as_number(fs, "fs", u.Hz)
        toffset = as_number(toffset, "toffset", u.s)
        xarr = None
        if x is not None:
            xarr = as_data_array(x, "x") if copy else x
            if xarr.dtype.kind == "c" or xarr.ndim != 1:
                raise InvalidObjectError("x must be a real 1-D array")
            if xarr.shape != yarr.shape:
                raise InvalidObjectError(f"len(x)={xarr.size} != len(y)={yarr.size}")
            if not np.all(np.isfinite(xarr)):
                raise InvalidObjectError("x must be finite")
            dx = np.diff(xarr)
            if np.any(dx <= 0):
                i = int(np.flatnonzero(dx <= 0)[0])
                raise InvalidObjectError(f"x must be strictly increasing (x[{i}]={float(xarr[i])!r}, "
                                         f"x[{i + 1}]={float(xarr[i + 1])!r})")
            if xarr.size >= 2:
                step = (xarr[-1] - xarr[0]) / (xarr.size - 1)
                even = np.all(np.abs(dx - step) <= _EVEN_TOLERANCE * max(abs(step), 1e-300))
                if fs is not None:
                    if not even or abs(1.0 / step - float(fs)) > _EVEN_TOLERANCE * float(fs):
                        raise InvalidObjectError(f"x is not evenly sampled at fs={fs!r}")
                    toffset, xarr = float(xarr[0]), None
                elif even:
                    fs, toffset, xarr = 1.0 / step, float(xarr[0]), None
            elif fs is not None:  # one sample (or none) at x, sampled at fs
                toffset, xarr = float(xarr[0]) if xarr.size else toffset, None
        if xarr is None:
            if fs is None:
                raise ParameterError("TimeSeries needs fs (evenly sampled) or x (sample times)")
            fs = float(fs)
            if not np.isfinite(fs) or fs <= 0:
                raise ParameterError(f"fs={fs!r} must be a positive finite frequency in Hz")
            toffset = float(toffset)
            if not np.isfinite(toffset):
                raise ParameterError(f"toffset={toffset!r} must be finite")
        else:
            fs, toffset = None, float(xarr[0]) if xarr.size else 0.0
        return cls._make(y=yarr, dy=as_dy(dy, yarr.shape) if copy else dy, yunits=as_unit(yunits, "yunits"),
                         fs=fs, xarr=xarr, t0=as_time(t0), toffset=toffset, xcache=None,
                         name=name, description=description, procinfo=procinfo)

    # -- attributes ------------------------------------------------------------------------
    @property
    def fs(self) -> float | None:
        """Sampling frequency (Hz) for evenly sampled series, else None."""
        return self._fs

    @property
    def t0(self) -> Time:
        """Absolute UTC time of x = 0."""
        return self._t0

    @property
    def toffset(self) -> float:
        """Time of the first sample relative to ``t0`` (s)."""
        return self._toffset

    @property
    def x(self) -> np.ndarray:
        """Sample times relative to ``t0`` in seconds (read-only)."""
        if self._xarr is not None:
            return self._xarr
        if self._xcache is None:
            assert self._fs is not None  # evenly sampled: x is computed from fs
            x = np.arange(self._y.size, dtype=np.float64) / self._fs + self._toffset
            x.flags.writeable = False
            object.__setattr__(self, "_xcache", x)
            return x
        return self._xcache

    t = x

    @property
    def evenly_sampled(self) -> bool:
        return self._fs is not None

    @property
    def nsecs(self) -> float:
        """Duration in seconds: ``len / fs`` when evenly sampled, else ``x[-1] - x[0]``."""
        if self._fs is not None:
            return self._y.size / self._fs
        assert self._xarr is not None  # unevenly sampled series store x
        return float(self._xarr[-1] - self._xarr[0]) if self._xarr.size else 0.0

    @property
    def start(self) -> Time:
        """Absolute UTC time of the first sample."""
        return self._t0 + self._toffset * u.s

    # -- axis checks -----------------------------------------------------------------------
    def _check_same_axis(self, other: Any, op: str) -> None:
        if not isinstance(other, TimeSeries):
            raise XAxisError(f"{op}: cannot combine a TimeSeries with a {type(other).__name__}")
        if len(self) != len(other):
            raise XAxisError(f"{op}: lengths differ: {len(self)} != {len(other)} samples")
        if self._fs != other._fs:
            raise XAxisError(f"{op}: sampling frequencies differ: fs={self._fs!r} Hz != fs={other._fs!r} Hz")
        dt0 = abs((self._t0 - other._t0).to_value(u.s) + self._toffset - other._toffset)
        if dt0 > 1e-9:
            raise XAxisError(f"{op}: start times differ: {self.start.isot} != {other.start.isot}")
        if self._xarr is not None and not np.array_equal(self._xarr, other.x):
            raise XAxisError(f"{op}: sample times x differ")

    # -- state -----------------------------------------------------------------------------
    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        meta, arrays = super()._state()
        meta.update(fs=self._fs, toffset=self._toffset,
                    t0=[float(self._t0.jd1), float(self._t0.jd2)])
        if self._xarr is not None:
            arrays["x"] = self._xarr
        return meta, arrays

    @classmethod
    def _from_state(cls, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> TimeSeries:
        common = cls._common_from_state(meta, arrays)
        try:
            jd1, jd2 = meta["t0"]
            t0 = Time(float(jd1), float(jd2), format="jd", scale="utc")
            fs = meta.get("fs")
            return cls._build(common["y"], fs=None if fs is None else float(fs), x=arrays.get("x"),
                              t0=t0, toffset=float(meta.get("toffset", 0.0)),
                              yunits=common["yunits"], name=common["name"],
                              description=common["description"], dy=common["dy"], copy=False)
        except (KeyError, TypeError, ValueError) as exc:
            raise InvalidObjectError(f"bad TimeSeries metadata: {exc}") from None

    def _summary(self) -> dict[str, Any]:
        s = super()._summary()
        s["fs"] = f"{self._fs:g} Hz" if self._fs else "unevenly sampled"
        s["start"] = self.start.isot
        s["t0"] = self._t0.isot
        if self._toffset:
            s["toffset"] = f"{self._toffset:g} s"
        s["nsecs"] = f"{self.nsecs:g} s"
        return s

    def __repr__(self) -> str:
        sampling = f"fs={self._fs:g} Hz" if self._fs else "uneven"
        units = display_unit(self._yunits) or "dimensionless"
        kind = ", complex" if self.is_complex else ""
        start = f"start={self.start.isot}"
        if self._toffset:
            start += f" (t0={self._t0.isot} + {self._toffset:g} s)"
        return (f"<TimeSeries {self.name!r}: {len(self)} samples, {sampling}, "
                f"{start}, nsecs={self.nsecs:g}, yunits=[{units}]{kind}>")
