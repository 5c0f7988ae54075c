"""Helpers shared by the preprocessing operations (no history here).

They turn a result array back into an object of the input's kind, convert
times given by users into x values (seconds from ``t0``), and check inputs.
"""

from __future__ import annotations

from typing import Any, overload

import astropy.units as u
import numpy as np
from astropy.time import Time
from numpy.typing import ArrayLike

from pyltpda import validation
from pyltpda.errors import ParameterError, ParameterTypeError
from pyltpda.objects.cdata import CData
from pyltpda.objects.data import DataObject, Series
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.objects.xydata import XYData

__all__ = [
    "check_finite",
    "check_series",
    "raise_nonfinite",
    "frozen",
    "like",
    "pairs",
    "seconds_between",
    "subset",
    "to_x",
]


@overload
def frozen(arr: None, dtype: Any = None) -> None: ...
@overload
def frozen(arr: ArrayLike, dtype: Any = None) -> np.ndarray: ...
def frozen(arr: Any, dtype: Any = None) -> np.ndarray | None:
    """``arr`` made read-only in place (no copy): pass only arrays this package made or owns."""
    if arr is None:
        return None
    a = np.asarray(arr, dtype=dtype)
    if a.dtype.kind in "biu" and dtype is None:
        a = a.astype(np.float64)
    if a.flags.writeable:
        a.flags.writeable = False
    return a


def pairs(value: Any, name: str) -> list[tuple[Any, Any]]:
    """``[a, b]``, ``[a, b, c, d]`` or ``[(a, b), (c, d)]`` → list of pairs."""
    if isinstance(value, u.Quantity):
        value = list(value) if value.ndim else value  # keep the units of each time
    elif isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, list | tuple) or not value:
        raise ParameterError(f"{name}={value!r} must be a list of [start, end] pairs")
    if all((isinstance(v, list | tuple) and len(v) > 0) or (isinstance(v, np.ndarray) and v.ndim > 0)
           for v in value):
        pairs = [tuple(v) for v in value]
        if any(len(p) != 2 for p in pairs):
            raise ParameterError(f"{name}={value!r}: every interval needs [start, end]")
        return pairs
    if len(value) % 2:
        raise ParameterError(f"{name}={value!r} has an odd number of values; give [start, end] pairs")
    return [(value[i], value[i + 1]) for i in range(0, len(value), 2)]


def _first_param(opname: str, default: str = "obj") -> str:
    """The name of an operation's first parameter (by registry or method name)."""
    from pyltpda.history.registry import _REGISTRY

    op = _REGISTRY.get(opname) or next((o for o in _REGISTRY.values() if o.method_name == opname), None)
    return op.parameters[0] if op is not None and op.parameters else default


def check_series(obj: Any, opname: str, kinds: tuple[type, ...] = (Series,)) -> None:
    validation.series(obj, opname, _first_param(opname), kinds=kinds)


def check_even(ts: Any, opname: str) -> float:
    """The sampling rate of ``ts``, once checked to be an evenly sampled TimeSeries."""
    return validation.sampling_rate(ts, opname, _first_param(opname, "ts"))


def check_finite(obj: DataObject, opname: str) -> None:
    """Raise ParameterError naming the first non-finite sample (index and time)."""
    validation.finite_data(obj, opname, _first_param(opname))


def raise_nonfinite(obj: DataObject, i: int, opname: str) -> None:
    """Raise ParameterError for the non-finite sample ``i`` of ``obj``."""
    y = obj.y.reshape(-1)
    where = f"index {i}"
    if isinstance(obj, TimeSeries):
        x = float(obj.x[i])
        where += f", t = {x:g} s from t0 ({(obj.t0 + x * u.s).isot} UTC)"
    elif isinstance(obj, Series):
        where += f", x = {float(obj.x[i]):g} [{obj.xunits}]"
    raise ParameterError(f"{opname}: the data {_first_param(opname)}={obj.name!r} contains {y[i].item()!r} at {where}; "
                         "remove or fill it first (removeval, interpmissing, gapfilling)")


def seconds_between(a: Time, b: Time) -> float:
    """``b - a`` in seconds."""
    return float((b - a).to_value(u.s))


def to_x(ts: TimeSeries, value: Any, name: str) -> float:
    """A time given as seconds from ``t0`` (number) or absolute (Time, ISO string) → x."""
    if isinstance(value, Time | str):
        from pyltpda.objects.timeseries import as_time

        return seconds_between(ts.t0, as_time(value, name))
    if isinstance(value, u.Quantity):
        return validation.as_float(value, name, unit=u.s)
    if value is None or isinstance(value, bool | np.bool_) or not isinstance(
            value, int | float | np.integer | np.floating):
        raise ParameterTypeError(f"{name}={value!r} is not a time (seconds, Time or ISO string)")
    return validation.as_float(value, name, unit=u.s)


def like(obj: DataObject, y: np.ndarray, *, x: Any = None, fs: Any = "keep", toffset: Any = None,
         dy: Any = None, yunits: Any = None, name: str | None = None,
         procinfo: Any = None, **extra: Any) -> Any:
    """A new object of ``obj``'s type with new samples (and, optionally, a new x axis).

    For a TimeSeries: give ``x`` (uneven, recognised as even when it is) or
    ``fs``/``toffset`` (even).  ``y``/``x``/``dy`` are frozen without copies.
    """
    y = frozen(y)
    dy = frozen(dy, np.float64)
    units = obj.yunits if yunits is None else yunits
    nm = obj.name if name is None else name
    pi = {} if procinfo is None else procinfo
    if isinstance(obj, TimeSeries):
        if x is None and obj.fs is None and isinstance(fs, str):
            x = obj.x  # an uneven series keeps its sample times
        if x is not None:
            return TimeSeries._build(y, x=frozen(x, np.float64), t0=obj.t0, yunits=units, name=nm,
                                     description=obj.description, dy=dy, procinfo=pi)
        f = obj.fs if fs == "keep" else fs
        if f is None:
            raise ParameterError("internal: even result needs fs")
        return obj._replace(y=y, dy=dy, yunits=units, fs=float(f), xarr=None, xcache=None,
                            toffset=obj.toffset if toffset is None else float(toffset),
                            name=nm, procinfo=pi)
    if isinstance(obj, FrequencySeries):
        same_grid = x is None
        f = obj.f if same_grid else frozen(x, np.float64)
        enbw, navs = (obj.enbw, obj.navs) if same_grid else (_scalar(obj.enbw), _scalar(obj.navs))
        return FrequencySeries._build(y, f=f, yunits=units, fs=obj.fs, dy=dy, name=nm,
                                      description=obj.description, enbw=extra.get("enbw", enbw),
                                      navs=extra.get("navs", navs), procinfo=pi)
    if isinstance(obj, XYData):
        xx = obj.x if x is None else frozen(x, np.float64)
        return XYData._build(y, x=xx, xunits=obj.xunits, yunits=units, dy=dy, name=nm,
                             description=obj.description, procinfo=pi)
    if isinstance(obj, CData):
        return CData._build(y, yunits=units, dy=dy, name=nm, description=obj.description, procinfo=pi)
    raise ParameterTypeError(f"cannot rebuild a {type(obj).__name__}")  # pragma: no cover


def _scalar(value: Any) -> Any:
    """Per-bin arrays (enbw, navs) do not survive a change of the frequency grid."""
    return None if isinstance(value, np.ndarray) else value


def subset(obj: Series, index: Any) -> Any:
    """The samples ``obj[index]`` (a slice keeps an even series even, without copying)."""
    dy = None if obj.dy is None else obj.dy[index]
    if isinstance(index, slice) and isinstance(obj, TimeSeries) and obj.fs is not None:
        start, _, step = index.indices(len(obj))
        return like(obj, obj.y[index], dy=dy, fs=obj.fs / step, toffset=obj.toffset + start / obj.fs)
    extra: dict[str, Any] = {}
    if isinstance(obj, FrequencySeries):
        extra = {k: (v[index] if isinstance(v, np.ndarray) else v)
                 for k, v in (("enbw", obj.enbw), ("navs", obj.navs))}
    return like(obj, obj.y[index], x=obj.x[index], dy=dy, **extra)
