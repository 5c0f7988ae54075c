"""The validators every operation uses to check its input.

One function per kind of check; each returns the value converted to what the
algorithm needs (an ``int``, a ``float`` in given units, a canonical choice),
or raises a :mod:`pyltpda.errors` exception whose message names the
parameter and quotes its value, e.g.
``lpsd: jdes=2.5 must be an integer >= 2``.  Nothing here allocates in
proportion to the value it checks: sizes are refused *before* an array is
made (:func:`check_size`).

>>> from pyltpda import validation as v
>>> import astropy.units as u
>>> v.as_int(4096.0, "nfft", minimum=1)
4096
>>> v.as_float(10 * u.Hz, "fs", unit=u.Hz, minimum=0, low="exclusive")
10.0
>>> v.one_of("fps", "method", ("FPS", "linear"))
'FPS'

The size limit
--------------
:func:`max_samples` is the largest number of samples (array elements) an
operation may allocate for one result (default ``2**28`` ≈ 2.7e8, 2 GiB of
float64).  It is read, in this order, from the innermost :func:`limits`
context, the environment variable ``PYLTPDA_MAX_SAMPLES``, the default; no
module-level mutable state is involved, so threads and asyncio tasks each see
their own context.

>>> with v.limits(max_samples=1000):
...     v.max_samples()
1000
"""

from __future__ import annotations

import contextlib
import contextvars
import difflib
import functools
import math
import os
import sys
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import Any, TypeVar

import astropy.units as u
import numpy as np

from pyltpda.errors import (
    ParameterError,
    ParameterTypeError,
    PyltpdaDeprecationWarning,
    PyltpdaWarning,
    SizeLimitError,
    UnitsError,
    XAxisError,
)

__all__ = [
    "ALIGN_RTOL_FS",
    "ALIGN_TOL_SECONDS",
    "DEFAULT_MAX_SAMPLES",
    "aligned",
    "as_bool",
    "as_float",
    "as_float_array",
    "as_int",
    "as_str",
    "as_unit",
    "check_size",
    "evenly_sampled",
    "finite_data",
    "in_units",
    "limits",
    "max_samples",
    "one_of",
    "renamed_parameters",
    "sampling_rate",
    "series",
    "warn",
]

F = TypeVar("F", bound=Callable[..., Any])

#: The default of :func:`max_samples` (2**28 samples: 2 GiB of float64 per array).
DEFAULT_MAX_SAMPLES = 2**28
_ENV_MAX_SAMPLES = "PYLTPDA_MAX_SAMPLES"
_max_samples: contextvars.ContextVar[int | None] = contextvars.ContextVar("pyltpda_max_samples",
                                                                          default=None)

#: Two series are aligned when their start times differ by at most this many seconds ...
ALIGN_TOL_SECONDS = 1e-9
#: ... and their sampling frequencies by at most this relative difference.
ALIGN_RTOL_FS = 1e-12


def _where(opname: str | None) -> str:
    return f"{opname}: " if opname else ""


def _show(value: Any) -> str:
    """``repr`` of a value, shortened for long arrays and strings."""
    text = repr(value)
    return text if len(text) <= 80 else text[:60] + " ... " + text[-12:]


# -- numbers ---------------------------------------------------------------------------------------

def as_int(value: Any, name: str, *, minimum: int | None = None, maximum: int | None = None,
           opname: str | None = None) -> int:
    """``value`` as an ``int`` in ``[minimum, maximum]``.

    Python and numpy integers and integral floats (``4096.0``, ``1e4``: MATLAB
    habits) are accepted; ``bool``, ``None``, strings, arrays, non-integral,
    infinite and NaN values raise :class:`~pyltpda.errors.ParameterTypeError`
    or :class:`~pyltpda.errors.ParameterError`.
    """
    if value is None or isinstance(value, bool | np.bool_ | str | bytes):
        raise ParameterTypeError(f"{_where(opname)}{name}={_show(value)} must be an integer"
                                 + _range_text(minimum, maximum))
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, int | np.integer):
        k = int(value)
    else:
        if not isinstance(value, float | np.floating):
            raise ParameterTypeError(f"{_where(opname)}{name}={_show(value)} must be an integer, "
                                     f"not {type(value).__name__}")
        if not math.isfinite(value) or value != math.floor(value):
            raise ParameterError(f"{_where(opname)}{name}={_show(value)} must be an integer"
                                 + _range_text(minimum, maximum))
        k = int(value)
    if (minimum is not None and k < minimum) or (maximum is not None and k > maximum):
        raise ParameterError(f"{_where(opname)}{name}={_show(value)} must be an integer"
                             + _range_text(minimum, maximum))
    return k


def _range_text(minimum: Any, maximum: Any, low: str = "inclusive", high: str = "inclusive") -> str:
    lo = ">=" if low == "inclusive" else ">"
    hi = "<=" if high == "inclusive" else "<"
    if minimum is not None and maximum is not None:
        a = "[" if low == "inclusive" else "("
        b = "]" if high == "inclusive" else ")"
        return f" in {a}{minimum:g}, {maximum:g}{b}"
    if minimum is not None:
        return f" {lo} {minimum:g}"
    if maximum is not None:
        return f" {hi} {maximum:g}"
    return ""


def _unit_text(unit: u.UnitBase | None) -> str:
    if unit is None or unit == u.dimensionless_unscaled:
        return ""
    from pyltpda.units import display_unit

    return f" [{display_unit(unit)}]"


def _to_value(value: Any, name: str, unit: u.UnitBase | None, opname: str | None) -> Any:
    """A Quantity's value in ``unit`` (a plain number is taken to be in ``unit``)."""
    if not isinstance(value, u.Quantity):
        return value
    target = u.dimensionless_unscaled if unit is None else unit
    try:
        return value.to_value(target)
    except u.UnitConversionError:
        from pyltpda.units import display_unit

        want = display_unit(target) or "dimensionless"
        raise UnitsError(f"{_where(opname)}{name}={value!r} cannot be converted to [{want}]") from None


def in_units(value: Any, name: str, unit: u.UnitBase | str, *, opname: str | None = None) -> Any:
    """``value`` with every Quantity in it replaced by its value in ``unit``.

    For parameters checked by their own code: a Quantity becomes a float (or a
    float array), lists and tuples (also nested, e.g. ``[(t1, t2)]``) keep their
    shape with their Quantities converted, anything else is returned as given
    (plain numbers are taken to be in ``unit``).  A Quantity whose units do not
    convert raises :class:`~pyltpda.errors.UnitsError` naming ``name``.

    Examples
    --------
    >>> import astropy.units as u
    >>> from pyltpda.validation import in_units
    >>> in_units(0.01 * u.kHz, "fs", "Hz"), in_units([(10 * u.s, 2 * u.min)], "times", u.s)
    (10.0, [(10.0, 120.0)])
    """
    if isinstance(unit, str):
        from pyltpda.units import parse_unit

        unit = parse_unit(unit)
    if isinstance(value, u.Quantity):
        out = _to_value(value, name, unit, opname)
        return float(out) if np.ndim(out) == 0 else np.asarray(out, dtype=np.float64)
    if isinstance(value, list | tuple) and _holds_quantity(value):
        items = [in_units(v, name, unit, opname=opname) for v in value]
        return tuple(items) if isinstance(value, tuple) else items
    return value


def _holds_quantity(value: Any) -> bool:
    return any(isinstance(v, u.Quantity) or (isinstance(v, list | tuple) and _holds_quantity(v))
               for v in value)


def as_float(value: Any, name: str, *, minimum: float | None = None, maximum: float | None = None,
             low: str = "inclusive", high: str = "inclusive", unit: u.UnitBase | str | None = None,
             finite: bool = True, opname: str | None = None) -> float:
    """``value`` as a ``float`` in a range; a Quantity is converted to ``unit``.

    Parameters
    ----------
    value : number or Quantity
        What the user gave.
    name : str
        The parameter's name, quoted in the error.
    minimum, maximum : float, optional
        The allowed range; ``low``/``high`` say whether each end is
        ``"inclusive"`` or ``"exclusive"``.
    low, high : {"inclusive", "exclusive"}
        Whether the range includes ``minimum``/``maximum``.
    unit : unit or str, optional
        The unit a plain number is in; a Quantity is converted to it (a
        Quantity whose units do not convert raises
        :class:`~pyltpda.errors.UnitsError`).  Without ``unit`` only
        dimensionless Quantities are accepted.
    finite : bool
        Refuse NaN and ±inf (default).
    opname : str, optional
        The operation, prefixed to the message.
    """
    if isinstance(unit, str):
        from pyltpda.units import parse_unit

        unit = parse_unit(unit)
    if value is None or isinstance(value, bool | np.bool_ | str | bytes):
        raise ParameterTypeError(f"{_where(opname)}{name}={_show(value)} must be a real number"
                                 f"{_unit_text(unit)}")
    value_in = value
    value = _to_value(value, name, unit, opname)
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if not isinstance(value, int | float | np.integer | np.floating):
        raise ParameterTypeError(f"{_where(opname)}{name}={_show(value_in)} must be a real number"
                                 f"{_unit_text(unit)}, not {type(value_in).__name__}")
    x = float(value)
    if finite and not math.isfinite(x):
        raise ParameterError(f"{_where(opname)}{name}={_show(value_in)} must be finite")
    if math.isnan(x):
        raise ParameterError(f"{_where(opname)}{name}={_show(value_in)} must not be NaN")
    too_low = minimum is not None and (x < minimum if low == "inclusive" else x <= minimum)
    too_high = maximum is not None and (x > maximum if high == "inclusive" else x >= maximum)
    if too_low or too_high:
        raise ParameterError(f"{_where(opname)}{name}={_show(value_in)} must be"
                             f"{_range_text(minimum, maximum, low, high)}{_unit_text(unit)}")
    return x


def as_float_array(value: Any, name: str, *, unit: u.UnitBase | str | None = None, ndim: int | None = 1,
                   finite: bool = True, minimum: float | None = None, maximum: float | None = None,
                   low: str = "inclusive", high: str = "inclusive", max_size: int | None = None,
                   opname: str | None = None) -> np.ndarray:
    """``value`` as a float64 array (a Quantity, or a list of Quantities, converted to ``unit``).

    A scalar is made 1-d when ``ndim=1``.  Every element is checked as
    :func:`as_float` would; ``max_size`` (default :func:`max_samples`) bounds
    the element count.
    """
    if isinstance(unit, str):
        from pyltpda.units import parse_unit

        unit = parse_unit(unit)
    if value is None or isinstance(value, bool | np.bool_ | str | bytes):
        raise ParameterTypeError(f"{_where(opname)}{name}={_show(value)} must be an array of real "
                                 f"numbers{_unit_text(unit)}")
    if isinstance(value, list | tuple) and any(isinstance(v, u.Quantity) for v in value):
        value = [_to_value(v, name, unit, opname) for v in value]
    value = _to_value(value, name, unit, opname)
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        raise ParameterTypeError(f"{_where(opname)}{name}={_show(value)} must be an array of real "
                                 "numbers") from None
    if arr.dtype.kind not in "biuf" or arr.dtype.kind == "b":
        raise ParameterTypeError(f"{_where(opname)}{name}={_show(value)} must be an array of real "
                                 f"numbers (got dtype {arr.dtype})")
    limit = max_samples() if max_size is None else max_size
    if arr.size > limit:
        raise SizeLimitError(f"{_where(opname)}{name} has {arr.size} elements, more than the "
                             f"limit of {limit}")
    arr = arr.astype(np.float64)
    if ndim == 1 and arr.ndim == 0:
        arr = arr.reshape(1)
    if ndim is not None and arr.ndim != ndim:
        raise ParameterError(f"{_where(opname)}{name}={_show(value)} must be a {ndim}-d array "
                             f"(got shape {arr.shape})")
    if finite and not np.isfinite(arr).all():
        i = int(np.flatnonzero(~np.isfinite(arr.reshape(-1)))[0])
        raise ParameterError(f"{_where(opname)}{name} must be finite (element {i} is "
                             f"{arr.reshape(-1)[i].item()!r})")
    if arr.size and (minimum is not None or maximum is not None):
        lo, hi = float(np.nanmin(arr)), float(np.nanmax(arr))
        too_low = minimum is not None and (lo < minimum if low == "inclusive" else lo <= minimum)
        too_high = maximum is not None and (hi > maximum if high == "inclusive" else hi >= maximum)
        if too_low or too_high:
            bad = lo if too_low else hi
            raise ParameterError(f"{_where(opname)}{name}: every element must be"
                                 f"{_range_text(minimum, maximum, low, high)}{_unit_text(unit)} "
                                 f"(got {bad!r})")
    return arr


def as_bool(value: Any, name: str, *, opname: str | None = None) -> bool:
    """``value`` as a ``bool``: only ``True``/``False`` (and numpy booleans) are accepted.

    A string (``"no"`` is truthy) or a number is refused rather than guessed.
    """
    if isinstance(value, bool | np.bool_):
        return bool(value)
    raise ParameterTypeError(f"{_where(opname)}{name}={_show(value)} must be True or False")


def one_of(value: Any, name: str, choices: Iterable[str] | Mapping[str, str], *,
           case_sensitive: bool = False, opname: str | None = None) -> str:
    """The canonical spelling of ``value`` among ``choices``.

    ``choices`` is an iterable of names, or a mapping ``alias → canonical
    name``.  Matching ignores case unless ``case_sensitive`` (LTPDA's
    parameters are case-insensitive: ``method="FPS"`` and ``"fps"`` are one
    choice).  The error lists the choices and suggests the closest one.
    """
    table = dict(choices) if isinstance(choices, Mapping) else {c: c for c in choices}
    if isinstance(value, str):
        if value in table:
            return table[value]
        if not case_sensitive:
            folded = {k.casefold(): v for k, v in table.items()}
            if value.casefold() in folded:
                return folded[value.casefold()]
    listed = ", ".join(repr(c) for c in dict.fromkeys(table.values()))
    hint = ""
    if isinstance(value, str):
        close = difflib.get_close_matches(value.casefold(), [k.casefold() for k in table], n=1)
        if close:
            canonical = {k.casefold(): v for k, v in table.items()}[close[0]]
            hint = f" (did you mean {canonical!r}?)"
        raise ParameterError(f"{_where(opname)}{name}={_show(value)} must be one of {listed}{hint}")
    raise ParameterTypeError(f"{_where(opname)}{name}={_show(value)} must be one of {listed}")


def as_unit(value: Any, name: str, *, opname: str | None = None) -> u.UnitBase:
    """``value`` (a unit, LTPDA/astropy string, or ``""``) as an astropy unit; errors name ``name``."""
    from pyltpda.errors import PyltpdaError
    from pyltpda.units import parse_unit

    try:
        return parse_unit(value)
    except (PyltpdaError, ValueError, TypeError) as exc:
        cls = ParameterTypeError if not isinstance(value, str | u.UnitBase) else UnitsError
        raise cls(f"{_where(opname)}{name}={_show(value)}: {exc}") from None


def as_str(value: Any, name: str, *, opname: str | None = None) -> str:
    """``value`` if it is a ``str`` (names, descriptions, expressions); else ParameterTypeError."""
    if isinstance(value, str):
        return value
    raise ParameterTypeError(f"{_where(opname)}{name}={_show(value)} must be a string, "
                             f"not {type(value).__name__}")


# -- sizes -----------------------------------------------------------------------------------------

def max_samples() -> int:
    """The largest number of samples one result may have (see the module's docs)."""
    v = _max_samples.get()
    if v is not None:
        return v
    env = os.environ.get(_ENV_MAX_SAMPLES, "").strip()
    if env:
        try:
            n = float(env)
        except ValueError:
            raise ParameterError(f"{_ENV_MAX_SAMPLES}={env!r} must be a positive integer") from None
        if not math.isfinite(n) or n < 1 or n != math.floor(n):
            raise ParameterError(f"{_ENV_MAX_SAMPLES}={env!r} must be a positive integer")
        return int(n)
    return DEFAULT_MAX_SAMPLES


@contextlib.contextmanager
def limits(*, max_samples: int | None = None) -> Iterator[None]:
    """Change the size limit inside a ``with`` block (this thread/task only).

    >>> import pyltpda as lt
    >>> from pyltpda import validation as v
    >>> with v.limits(max_samples=2**31):
    ...     v.max_samples() == 2**31
    True
    """
    n = None if max_samples is None else as_int(max_samples, "max_samples", minimum=1)
    token = _max_samples.set(n)
    try:
        yield
    finally:
        _max_samples.reset(token)


def check_size(n: Any, what: str, *, opname: str | None = None, limit: int | None = None) -> int:
    """Refuse ``n`` samples when more than :func:`max_samples`; return ``n`` as an int.

    ``what`` says where the number comes from, e.g.
    ``"factor=1000000 × len(ts)=1000"``; call this *before* allocating.
    """
    cap = max_samples() if limit is None else limit
    try:
        size = float(n)
    except (TypeError, ValueError, OverflowError):
        size = math.inf
    if not size <= cap:
        count = f"{int(size)}" if math.isfinite(size) else repr(n)
        raise SizeLimitError(
            f"{_where(opname)}{what} asks for {count} samples, more than the limit of {cap}; "
            f"raise it with pyltpda.validation.limits(max_samples=...) or ${_ENV_MAX_SAMPLES} "
            "if you mean it")
    return int(size)


# -- objects ---------------------------------------------------------------------------------------

def series(obj: Any, opname: str, name: str = "ts", kinds: tuple[type, ...] | None = None) -> Any:
    """``obj`` if it is one of ``kinds`` (default: TimeSeries), else ParameterTypeError."""
    from pyltpda.objects.timeseries import TimeSeries

    kinds = (TimeSeries,) if kinds is None else kinds
    if not isinstance(obj, kinds):
        names = " or ".join(k.__name__ for k in kinds)
        raise ParameterTypeError(f"{opname}: {name}= needs a {names}, got {type(obj).__name__}")
    return obj


def evenly_sampled(obj: Any, opname: str, name: str = "ts") -> Any:
    """``obj`` if it is an evenly sampled TimeSeries; else a ParameterError saying what to do."""
    series(obj, opname, name)
    if obj.fs is None:
        raise ParameterError(f"{opname}: {name}={obj.name or 'the series'!r} is unevenly sampled "
                             "(fs=None); resample it first (fixfs or interp)")
    return obj


def sampling_rate(obj: Any, opname: str, name: str = "ts") -> float:
    """``obj.fs`` once :func:`evenly_sampled` has accepted ``obj``: the checked rate, typed as a
    float, for operations that compute with it."""
    fs: float = evenly_sampled(obj, opname, name).fs
    return fs


def finite_data(obj: Any, opname: str, name: str = "ts") -> Any:
    """``obj`` if its ``y`` values are all finite; else a ParameterError naming the first bad sample
    (index and time) and how many there are."""
    from pyltpda.objects.data import Series
    from pyltpda.objects.timeseries import TimeSeries

    y = np.asarray(obj.y).reshape(-1)
    ok = np.isfinite(y)
    if ok.all():
        return obj
    bad = np.flatnonzero(~ok)
    i = int(bad[0])
    where = f"index {i}"
    if isinstance(obj, TimeSeries):
        x = float(obj.x[i])
        where += f", t = {x:g} s from t0 ({(obj.t0 + x * u.s).isot} UTC)"
    elif isinstance(obj, Series):
        where += f", x = {float(obj.x[i]):g} [{obj.xunits}]"
    count = f"{bad.size} non-finite values, the first " if bad.size > 1 else ""
    raise ParameterError(f"{opname}: the data {name}={obj.name!r} contains {count}{y[i].item()!r} "
                         f"at {where}; remove or fill it first (removeval, interpmissing, gapfilling)")


def aligned(a: Any, b: Any, opname: str, names: tuple[str, str] = ("ts", "other"), *,
            length: bool = True) -> None:
    """Refuse two TimeSeries that do not share start time and sampling rate.

    Aligned means: both evenly sampled, ``fs`` equal to a relative
    :data:`ALIGN_RTOL_FS` (1e-12), first samples (``t0 + toffset``) within
    :data:`ALIGN_TOL_SECONDS` (1 ns), and, with ``length``, the same number
    of samples.  The error names both start times and points to
    :func:`pyltpda.common_interval`, which cuts both to the interval they share.
    """
    na, nb = names
    for obj, nm in ((a, na), (b, nb)):
        evenly_sampled(obj, opname, nm)
    fa, fb = float(a.fs), float(b.fs)
    if abs(fa - fb) > ALIGN_RTOL_FS * max(abs(fa), abs(fb)):
        raise XAxisError(f"{opname}: sampling frequencies differ: {na}.fs={fa!r} Hz, {nb}.fs={fb!r} Hz; "
                         "resample one of them first")
    dt = float((b.t0 - a.t0).to_value(u.s)) + float(b.toffset) - float(a.toffset)
    if abs(dt) > ALIGN_TOL_SECONDS:
        raise XAxisError(f"{opname}: start times differ: {na} starts at {a.start.isot} UTC, "
                         f"{nb} at {b.start.isot} UTC ({dt:+.9g} s); cut both to their common "
                         f"interval first: span = lt.common_interval([{na}, {nb}]), then "
                         f"{na}.split(timespans=span)[0] and {nb}.split(timespans=span)[0]")
    if length and len(a) != len(b):
        raise XAxisError(f"{opname}: lengths differ: len({na})={len(a)} != len({nb})={len(b)} "
                         f"samples (both start at {a.start.isot} UTC); "
                         f"lt.common_interval([{na}, {nb}]) gives the interval they share")


# -- warnings and deprecations ---------------------------------------------------------------------

_PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))


def _stacklevel() -> int:
    """The stack level of the first frame outside pyltpda (the user's call)."""
    frame = sys._getframe(1)
    level = 1
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(_PACKAGE_DIR):
        frame = frame.f_back  # type: ignore[assignment]
        level += 1
    return level


def warn(message: str, category: type[Warning] = PyltpdaWarning) -> None:
    """``warnings.warn`` attributed to the user's line (the first frame outside pyltpda)."""
    warnings.warn(message, category, stacklevel=_stacklevel())


def renamed_parameters(since: str, **renames: str) -> Callable[[F], F]:
    """Decorator: accept old parameter names, warn, and pass them on under their new names.

    ``@renamed_parameters("0.2", navg="navs")`` lets ``f(x, navg=4)`` call
    ``f(x, navs=4)`` with a :class:`~pyltpda.errors.PyltpdaDeprecationWarning`;
    giving both names is an error.  On a registered operation put it *below*
    ``@operation``: the registry reads the renames (:func:`translate_renamed`),
    so calls, methods and stored histories with the old name all work and
    the new name is what gets recorded.

    >>> from pyltpda.validation import renamed_parameters
    >>> @renamed_parameters("0.2", n="count")
    ... def f(count=1):
    ...     return count
    >>> import warnings
    >>> with warnings.catch_warnings(record=True):
    ...     warnings.simplefilter("always")
    ...     f(n=3)
    3
    """

    def decorate(func: F) -> F:
        opname = getattr(func, "__name__", "function")

        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            return func(*args, **translate_renamed(kwargs, renames, opname, since))

        wrapper.__renamed_parameters__ = (dict(renames), since)  # type: ignore[attr-defined]
        return wrapper  # type: ignore[return-value]

    return decorate


def translate_renamed(kwargs: Mapping[str, Any], renames: Mapping[str, str], opname: str,
                      since: str) -> dict[str, Any]:
    """``kwargs`` with every old name in ``renames`` replaced by its new name (warning once each)."""
    out = dict(kwargs)
    for old, new in renames.items():
        if old in out:
            if new in out:
                raise ParameterError(f"{opname}: give {new}= (the new name) or {old}= (deprecated "
                                     f"since {since}), not both")
            warn(f"{opname}: the parameter {old}= is deprecated since pyltpda {since}; call it {new}=",
                 PyltpdaDeprecationWarning)
            out[new] = out.pop(old)
    return out


def renames_of(func: Callable[..., Any]) -> tuple[dict[str, str], str] | None:
    """The ``(renames, since)`` declared on ``func`` by :func:`renamed_parameters`, or None."""
    return getattr(func, "__renamed_parameters__", None)
