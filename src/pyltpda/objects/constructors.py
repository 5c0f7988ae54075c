"""Recorded constructors and generators of data objects.

The public constructors (``TimeSeries(...)``, ``FrequencySeries(...)``, ...)
and generators (``TimeSeries.sine(...)``, ``TimeSeries.randn(...)``, ...)
are registered operations, so every object's history starts from a node
that holds its raw inputs by content hash: a rebuild needs nothing but the
history.
"""

from __future__ import annotations

import io
from typing import Any

import astropy.units as u
import numpy as np
from scipy import signal as _signal

from pyltpda._docs import fill_doc
from pyltpda.errors import InvalidObjectError, ParameterError, ParameterTypeError
from pyltpda.history.registry import operation
from pyltpda.objects.base import LTPDAObject, object_types, readonly
from pyltpda.objects.cdata import CData
from pyltpda.objects.data import split_quantity
from pyltpda.objects.expression import evaluate
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.objects.xydata import XYData
from pyltpda.validation import as_float, as_float_array, as_int, as_str, check_size, one_of

__all__ = ["cdata", "frequencyseries", "timeseries", "xydata"]


def _arr(value: Any) -> Any:
    """Freeze array-likes once, so recording and building share one copy."""
    if value is None or (isinstance(value, np.ndarray) and not value.flags.writeable):
        return value
    if isinstance(value, list | tuple | np.ndarray):
        arr = np.asarray(value)
        if arr.dtype.kind not in "biufc":
            raise InvalidObjectError(f"data must be numeric, got an array of dtype {arr.dtype}")
        if arr.dtype.kind in "biu":
            arr = arr.astype(np.float64)
        return readonly(arr)
    return value


#: Parameters shared by the data constructors.
_DY_DOC = """dy : array_like or float, optional
    Standard uncertainty (1σ) of each value, in the units of ``y``, ≥ 0: one number for
    every value or one per value (a Quantity is converted to ``yunits``).  Default None:
    no uncertainty."""
_YUNITS_DOC = """yunits : str or astropy unit
    Units of ``y`` (default ``""``, dimensionless); LTPDA spellings such as ``"m s^-2"``
    are accepted.  When ``y`` is a Quantity and ``yunits`` is given, ``y`` is converted."""
_NAME_DOC = """name, description : str
    Free text kept with the object and its history (default ``""``)."""


@operation("TimeSeries", category="constructors", script="function:lt.TimeSeries")
@fill_doc(yunits=_YUNITS_DOC, dy=_DY_DOC, name=_NAME_DOC)
def _timeseries_op(y: Any, *, fs: float | None = None, x: Any = None, t0: Any = None,
                   toffset: float = 0.0, yunits: Any = "", name: str = "", description: str = "",
                   dy: Any = None) -> TimeSeries:
    """Make a TimeSeries from arrays (see :class:`pyltpda.TimeSeries`).

    Parameters
    ----------
    y : array_like or Quantity
        The samples, real or complex, 1-D and finite or NaN (gaps).
    fs : float, optional
        Sampling frequency in Hz, > 0, finite: evenly sampled data with sample ``n`` at
        ``toffset + n / fs`` seconds after ``t0``.  Give ``fs`` or ``x``.
    x : array_like, optional
        Sample times in seconds after ``t0``, strictly increasing, one per sample, for
        unevenly sampled data (a Quantity is converted to seconds).  Evenly spaced ``x``
        (to 1e-9 of the step) is recognised and stored as ``fs`` and ``toffset``.
    t0 : astropy.time.Time, str or float, optional
        Absolute UTC time of x = 0: an astropy Time, an ISO UTC string
        (``"2016-03-01T12:00:00"``) or GPS seconds.  Default 1970-01-01T00:00:00 UTC,
        as LTPDA.
    toffset : float
        Time of the first sample after ``t0`` in seconds, finite (default 0; evenly
        sampled data only).
    %(yunits)s
    %(name)s
    %(dy)s
    """
    toffset = as_float(toffset, "toffset", unit="s", opname="TimeSeries")
    return TimeSeries._build(y, fs=fs, x=x, t0=t0, toffset=toffset, yunits=yunits, name=name,
                             description=description, dy=dy)


def _values(y: Any, kw: dict[str, Any]) -> Any:
    """``y`` and ``dy`` given as Quantities become values: ``y``'s units unless ``yunits`` is
    given (then ``y`` is converted), ``dy`` converted to the y units."""
    y, kw["yunits"] = split_quantity(y, kw.get("yunits", ""), "y")
    kw["dy"] = _in_units(kw.get("dy"), kw["yunits"], "dy")
    return y


def _in_units(value: Any, units: Any, name: str) -> Any:
    """A Quantity's values in ``units``; anything else unchanged."""
    return split_quantity(value, units, name, adopt=False)[0]


def timeseries(y: Any, **kw: Any) -> TimeSeries:
    y = _values(y, kw)
    kw["x"] = _in_units(kw.get("x"), "s", "x")
    kw["x"], kw["dy"] = _arr(kw.get("x")), _arr(kw.get("dy"))
    return _timeseries_op(_arr(y), **kw)


@operation("FrequencySeries", category="constructors", script="function:lt.FrequencySeries")
@fill_doc(yunits=_YUNITS_DOC, dy=_DY_DOC, name=_NAME_DOC)
def _frequencyseries_op(y: Any, *, f: Any, yunits: Any = "", fs: float | None = None, dy: Any = None,
                        name: str = "", description: str = "", enbw: Any = None,
                        navs: Any = None) -> FrequencySeries:
    """Make a FrequencySeries from arrays (see :class:`pyltpda.FrequencySeries`).

    Parameters
    ----------
    y : array_like or Quantity
        The values, 1-D: real (spectral densities) or complex (frequency responses).
    f : array_like or Quantity
        Frequencies in Hz, one per value, non-negative and strictly increasing (a
        Quantity is converted to Hz).
    %(yunits)s
    fs : float, optional
        Sampling frequency in Hz (> 0) of the data the spectrum was estimated from;
        default None (unknown).
    %(dy)s
    %(name)s
    enbw : float or array_like, optional
        Equivalent noise bandwidth in Hz (> 0), one value or one per bin (LPSD).
        Default None (unknown).
    navs : int or array_like, optional
        Number of averages (integer ≥ 1), one value or one per bin (LPSD).  Default None
        (unknown).
    """
    if navs is not None:
        navs = _navs_arg(navs)
    return FrequencySeries._build(y, f=f, yunits=yunits, fs=fs, dy=dy, name=name,
                                  description=description, enbw=enbw, navs=navs)


def _navs_arg(navs: Any) -> Any:
    """``navs`` checked: an integer >= 1, or an array of them (one per bin)."""
    if isinstance(navs, np.ndarray) and navs.ndim:
        arr = as_float_array(navs, "navs", ndim=1, minimum=1, opname="FrequencySeries")
        if np.any(arr != np.floor(arr)):
            bad = arr[arr != np.floor(arr)][0]
            raise ParameterError(f"FrequencySeries: navs: every element must be an integer (got {bad!r})")
        return navs
    return as_int(navs, "navs", minimum=1, opname="FrequencySeries")


def frequencyseries(y: Any, **kw: Any) -> FrequencySeries:
    y = _values(y, kw)
    kw["f"] = _in_units(kw.get("f"), "Hz", "f")
    for key in ("f", "dy", "enbw", "navs"):
        kw[key] = _arr(kw.get(key))
    return _frequencyseries_op(_arr(y), **kw)


@operation("XYData", category="constructors", script="function:lt.XYData")
@fill_doc(yunits=_YUNITS_DOC, dy=_DY_DOC, name=_NAME_DOC)
def _xydata_op(y: Any, *, x: Any, xunits: Any = "", yunits: Any = "", dy: Any = None, name: str = "",
               description: str = "") -> XYData:
    """Make XYData from arrays (see :class:`pyltpda.XYData`).

    Parameters
    ----------
    y : array_like or Quantity
        The dependent values, 1-D, real or complex.
    x : array_like or Quantity
        The independent values, 1-D, real, one per ``y`` value (any order).
    xunits : str or astropy unit
        Units of ``x`` (default ``""``; a Quantity ``x`` gives its own units).
    %(yunits)s
    %(dy)s
    %(name)s
    """
    return XYData._build(y, x=x, xunits=xunits, yunits=yunits, dy=dy, name=name, description=description)


def xydata(y: Any, **kw: Any) -> XYData:
    y = _values(y, kw)
    kw["x"], kw["xunits"] = split_quantity(kw.get("x"), kw.get("xunits", ""), "x")
    kw["x"], kw["dy"] = _arr(kw.get("x")), _arr(kw.get("dy"))
    return _xydata_op(_arr(y), **kw)


@operation("CData", category="constructors", script="function:lt.CData")
@fill_doc(yunits=_YUNITS_DOC, dy=_DY_DOC, name=_NAME_DOC)
def _cdata_op(y: Any, *, yunits: Any = "", dy: Any = None, name: str = "", description: str = "") -> CData:
    """Make a CData constant or array (see :class:`pyltpda.CData`).

    Parameters
    ----------
    y : float, complex, array_like or Quantity
        The value: a scalar, a vector or an N-d array, real or complex.
    %(yunits)s
    %(dy)s
    %(name)s
    """
    return CData._build(y, yunits=yunits, dy=dy, name=name, description=description)


def cdata(y: Any, **kw: Any) -> CData:
    y = _values(y, kw)
    kw["dy"] = _arr(kw.get("dy"))
    return _cdata_op(_arr(y), **kw)


# -- generators ------------------------------------------------------------------------------

def _nsamples(fs: Any, nsecs: Any, opname: str | None = None) -> int:
    fs_f = as_float(fs, "fs", minimum=0, low="exclusive", unit=u.Hz, opname=opname)
    nsecs_f = as_float(nsecs, "nsecs", minimum=0, low="exclusive", unit=u.s, opname=opname)
    n = fs_f * nsecs_f
    if abs(n - round(n)) > 1e-9 * max(n, 1.0):
        raise ParameterError(f"nsecs={nsecs!r} × fs={fs!r} = {n!r} is not a whole number of samples")
    return check_size(round(n), f"nsecs={nsecs!r} × fs={fs!r}", opname=opname)


def _fs(fs: Any, opname: str) -> float:
    return as_float(fs, "fs", minimum=0, low="exclusive", unit=u.Hz, opname=opname)


def _grid(fs: Any, nsecs: Any, opname: str | None = None) -> np.ndarray:
    n = _nsamples(fs, nsecs, opname)
    return np.arange(n, dtype=np.float64) / as_float(fs, "fs", unit=u.Hz)


#: Parameters shared by the generators (``nsecs × fs`` samples, sample n at n / fs).
_GRID_DOC = """fs : float or Quantity
    Sampling frequency in Hz, > 0 and finite (a Quantity is converted to Hz).
nsecs : float or Quantity
    Duration in seconds, > 0; ``nsecs × fs`` must be a whole number of samples (to 1e-9)
    and not so large that the array would exhaust memory."""
_T0_DOC = """t0 : astropy.time.Time, str or float, optional
    Absolute UTC time of the first sample: an astropy Time, an ISO UTC string or GPS
    seconds (default 1970-01-01T00:00:00 UTC, as LTPDA)."""
_GEN_YUNITS_DOC = """yunits : str or astropy unit
    Units of the values (default ``""``, dimensionless); LTPDA spellings such as
    ``"m s^-2"`` are accepted."""
_GEN_NAME_DOC = """name : str
    Name of the series (default: one made from the generator and its parameters)."""


@operation("from_expression", category="constructors", constructor_of=TimeSeries)
@fill_doc(grid=_GRID_DOC, t0=_T0_DOC, yunits=_GEN_YUNITS_DOC)
def from_expression(expression: str, *, fs: float, nsecs: float, t0: Any = None, yunits: Any = "",
                    name: str = "", description: str = "") -> TimeSeries:
    """A time series from a safe expression of ``t`` (seconds from t0).

    The expression is parsed, never ``eval``-ed: arithmetic, comparisons,
    whitelisted numpy functions (``sin``, ``exp``, ``sqrt`` …) and the
    constants ``pi``, ``e``, ``j``.  ``^`` means power.

    Parameters
    ----------
    expression : str
        The expression of ``t`` (the sample times in seconds, an array); it must give one
        value per sample or a scalar (broadcast).  Unknown names or functions are refused.
    %(grid)s
    %(t0)s
    %(yunits)s
    name : str
        Name of the series (default: the expression).
    description : str
        Free text kept with the series (default ``""``).

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries.from_expression("1e-9*sin(2*pi*0.01*t)", fs=10, nsecs=1000, yunits="m")
    >>> len(ts), ts.yunits
    (10000, Unit("m"))
    """
    t = _grid(fs, nsecs, "from_expression")
    value = evaluate(expression, {"t": t})
    try:
        y = np.broadcast_to(np.asarray(value), t.shape)
    except ValueError:
        raise ParameterError(f"expression={expression!r} does not give one value per sample") from None
    return TimeSeries._build(y, fs=_fs(fs, "from_expression"), t0=t0, yunits=yunits,
                             name=name or expression, description=description)


@operation("zeros", category="constructors", constructor_of=TimeSeries)
@fill_doc(grid=_GRID_DOC, t0=_T0_DOC, yunits=_GEN_YUNITS_DOC, name=_GEN_NAME_DOC)
def zeros(*, fs: float, nsecs: float, t0: Any = None, yunits: Any = "", name: str = "") -> TimeSeries:
    """A time series of zeros.

    Parameters
    ----------
    %(grid)s
    %(t0)s
    %(yunits)s
    name : str
        Name of the series (default ``""``).

    Examples
    --------
    >>> import pyltpda as lt
    >>> lt.TimeSeries.zeros(fs=1, nsecs=3).y
    array([0., 0., 0.])
    """
    n = _nsamples(fs, nsecs, "zeros")
    return TimeSeries._build(np.zeros(n), fs=_fs(fs, "zeros"), t0=t0, yunits=yunits, name=name)


@operation("ones", category="constructors", constructor_of=TimeSeries)
@fill_doc(grid=_GRID_DOC, t0=_T0_DOC, yunits=_GEN_YUNITS_DOC, name=_GEN_NAME_DOC)
def ones(*, fs: float, nsecs: float, t0: Any = None, yunits: Any = "", name: str = "") -> TimeSeries:
    """A time series of ones.

    Parameters
    ----------
    %(grid)s
    %(t0)s
    %(yunits)s
    name : str
        Name of the series (default ``""``).

    Examples
    --------
    >>> import pyltpda as lt
    >>> lt.TimeSeries.ones(fs=2, nsecs=1).y
    array([1., 1.])
    """
    n = _nsamples(fs, nsecs, "ones")
    return TimeSeries._build(np.ones(n), fs=_fs(fs, "ones"), t0=t0, yunits=yunits, name=name)


@operation("sine", category="constructors", constructor_of=TimeSeries)
@fill_doc(grid=_GRID_DOC, t0=_T0_DOC, yunits=_GEN_YUNITS_DOC, name=_GEN_NAME_DOC)
def sine(*, fs: float, nsecs: float, f: float, amplitude: float = 1.0, phase: float = 0.0,
         t0: Any = None, yunits: Any = "", name: str = "") -> TimeSeries:
    """``amplitude * sin(2π f t + phase)`` (phase in radians).

    Parameters
    ----------
    %(grid)s
    f : float or Quantity
        Frequency in Hz, ≥ 0 and finite (a Quantity is converted to Hz); above fs/2 it
        aliases.
    amplitude : float
        Peak amplitude, in ``yunits``, finite (default 1).
    phase : float or Quantity
        Phase at t = 0 in radians, finite (default 0; a Quantity in degrees is converted).
    %(t0)s
    %(yunits)s
    %(name)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries.sine(fs=4, nsecs=1, f=1.0)
    >>> ts.y.round(12) + 0.0
    array([ 0.,  1.,  0., -1.])
    """
    f = as_float(f, "f", minimum=0, unit=u.Hz, opname="sine")
    amplitude = as_float(amplitude, "amplitude", opname="sine")
    phase = as_float(phase, "phase", unit=u.rad, opname="sine")
    t = _grid(fs, nsecs, "sine")
    return TimeSeries._build(amplitude * np.sin(2 * np.pi * f * t + phase), fs=_fs(fs, "sine"), t0=t0,
                             yunits=yunits, name=name or f"sine({f:g} Hz)")


@operation("randn", category="constructors", constructor_of=TimeSeries, random=True)
@fill_doc(grid=_GRID_DOC, t0=_T0_DOC, yunits=_GEN_YUNITS_DOC, name=_GEN_NAME_DOC)
def randn(*, fs: float, nsecs: float, sigma: float = 1.0, mean: float = 0.0, seed: int | None = None,
          t0: Any = None, yunits: Any = "", name: str = "") -> TimeSeries:
    """Gaussian white noise with standard deviation ``sigma``, from a seeded generator.

    Without ``seed`` a seed is drawn and recorded, so the series rebuilds exactly.
    The one-sided PSD of the result is ``2 sigma² / fs`` (units²/Hz).

    Parameters
    ----------
    %(grid)s
    sigma : float
        Standard deviation of each sample, in ``yunits``, ≥ 0 and finite (default 1).
    mean : float
        Mean added to every sample, in ``yunits``, finite (default 0).
    seed : int, optional
        Seed of numpy's ``default_rng`` (PCG64), an integer ≥ 0.  Default None: a
        63-bit seed is drawn and recorded in the history.
    %(t0)s
    %(yunits)s
    %(name)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.TimeSeries.randn(fs=10, nsecs=10, seed=1)
    >>> b = lt.TimeSeries.randn(fs=10, nsecs=10, seed=1)
    >>> bool((a.y == b.y).all())
    True
    """
    sigma = as_float(sigma, "sigma", minimum=0, opname="randn")
    mean = as_float(mean, "mean", opname="randn")
    n = _nsamples(fs, nsecs, "randn")
    rng = np.random.default_rng(seed)
    y = rng.standard_normal(n)
    y *= sigma
    if mean:
        y += mean
    return TimeSeries._build(y, fs=_fs(fs, "randn"), t0=t0, yunits=yunits, name=name or "randn")


@operation("chirp", category="constructors", constructor_of=TimeSeries)
@fill_doc(grid=_GRID_DOC, t0=_T0_DOC, yunits=_GEN_YUNITS_DOC, name=_GEN_NAME_DOC)
def chirp(*, fs: float, nsecs: float, f0: float, f1: float, t1: float | None = None,
          method: str = "linear", amplitude: float = 1.0, t0: Any = None, yunits: Any = "",
          name: str = "") -> TimeSeries:
    """A swept cosine from ``f0`` at t = 0 to ``f1`` at ``t1`` (default: the end).

    ``method`` is ``"linear"``, ``"quadratic"``, ``"logarithmic"`` or ``"hyperbolic"``
    (:func:`scipy.signal.chirp`).

    Parameters
    ----------
    %(grid)s
    f0 : float or Quantity
        Instantaneous frequency at t = 0, in Hz, finite (> 0 for the logarithmic and
        hyperbolic sweeps).
    f1 : float or Quantity
        Instantaneous frequency at ``t1``, in Hz, finite (> 0 for the logarithmic and
        hyperbolic sweeps); the sweep continues by the same law after ``t1``.
    t1 : float or Quantity, optional
        Time in seconds (> 0) at which the frequency reaches ``f1``.  Default: ``nsecs``.
    method : {"linear", "quadratic", "logarithmic", "hyperbolic"}
        The frequency law of :func:`scipy.signal.chirp` (default ``"linear"``).
    amplitude : float
        Peak amplitude, in ``yunits``, finite (default 1).
    %(t0)s
    %(yunits)s
    %(name)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> float(lt.TimeSeries.chirp(fs=100, nsecs=1, f0=1, f1=10).y[0])
    1.0
    """
    method = one_of(method, "method", ("linear", "quadratic", "logarithmic", "hyperbolic"),
                    opname="chirp")
    f0 = as_float(f0, "f0", unit=u.Hz, opname="chirp")
    f1 = as_float(f1, "f1", unit=u.Hz, opname="chirp")
    amplitude = as_float(amplitude, "amplitude", opname="chirp")
    t = _grid(fs, nsecs, "chirp")
    end = (as_float(t1, "t1", minimum=0, low="exclusive", unit=u.s, opname="chirp") if t1 is not None
           else as_float(nsecs, "nsecs", unit=u.s))
    if method in ("logarithmic", "hyperbolic") and (f0 <= 0 or f1 <= 0):
        raise ParameterError(f"chirp: method={method!r} needs f0 > 0 and f1 > 0 (got f0={f0!r}, f1={f1!r})")
    y = amplitude * _signal.chirp(t, f0=f0, t1=end, f1=f1, method=method)
    return TimeSeries._build(y, fs=_fs(fs, "chirp"), t0=t0, yunits=yunits, name=name or "chirp")


@operation("square", category="constructors", constructor_of=TimeSeries)
@fill_doc(grid=_GRID_DOC, t0=_T0_DOC, yunits=_GEN_YUNITS_DOC, name=_GEN_NAME_DOC)
def square(*, fs: float, nsecs: float, f: float, amplitude: float = 1.0, duty: float = 0.5,
           t0: Any = None, yunits: Any = "", name: str = "") -> TimeSeries:
    """A square wave of frequency ``f`` between ±amplitude with duty cycle ``duty``.

    Parameters
    ----------
    %(grid)s
    f : float or Quantity
        Frequency in Hz, ≥ 0 and finite.
    amplitude : float
        The wave is ``+amplitude`` for the first ``duty`` of each period and
        ``−amplitude`` after (default 1), in ``yunits``.
    duty : float
        Fraction of each period at ``+amplitude``, in [0, 1] (default 0.5).
    %(t0)s
    %(yunits)s
    %(name)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> lt.TimeSeries.square(fs=4, nsecs=1, f=1).y
    array([ 1.,  1., -1., -1.])
    """
    duty = as_float(duty, "duty", minimum=0, maximum=1, opname="square")
    f = as_float(f, "f", minimum=0, unit=u.Hz, opname="square")
    amplitude = as_float(amplitude, "amplitude", opname="square")
    t = _grid(fs, nsecs, "square")
    y = amplitude * _signal.square(2 * np.pi * f * t, duty=duty)
    return TimeSeries._build(y, fs=_fs(fs, "square"), t0=t0, yunits=yunits, name=name or "square")


# -- text files ------------------------------------------------------------------------------

_MAX_TEXT_BYTES = 2**31


@operation("from_text", category="constructors", constructor_of=TimeSeries,
           method_name="from_text_content")
@fill_doc(t0=_T0_DOC, yunits=_GEN_YUNITS_DOC)
def from_text_content(content: Any, *, columns: Any = (0, 1), fs: float | None = None,
                      delimiter: str | None = None, comments: str = "#", skiprows: int = 0,
                      t0: Any = None, yunits: Any = "", name: str = "") -> Any:
    """Time series from the bytes of a text/CSV file.

    ``columns=(tcol, ycol)`` reads sample times from ``tcol``; ``columns=(ycol,)``
    with ``fs`` reads evenly sampled values; ``columns=(tcol, y1, y2, ...)``
    returns a list of series.  The file's bytes are part of the history, so
    the result rebuilds on a machine that does not have the file.

    Parameters
    ----------
    content : array_like of uint8
        The bytes of the file (as :meth:`TimeSeries.from_text` reads them).
    columns : sequence of int
        Zero-based column numbers, at least one (default ``(0, 1)``).  Without ``fs`` the
        first is the time column (seconds after ``t0``) and every further one a series;
        with ``fs`` every listed column is a series.
    fs : float, optional
        Sampling frequency in Hz (> 0) of evenly sampled columns; default None (times
        are read from the first column).
    delimiter : str, optional
        Column separator (``","`` for CSV); default None: any whitespace.
    comments : str
        Characters that start a comment to the end of the line (default ``"#"``).
    skiprows : int
        Lines skipped at the start of the file (header), integer ≥ 0 (default 0).
    %(t0)s
    %(yunits)s
    name : str
        Name of every series read (default ``"column <n>"``).

    Returns
    -------
    TimeSeries or list of TimeSeries
        One series per value column.
    """
    op = "from_text"
    raw = np.asarray(content, dtype=np.uint8).tobytes()
    if isinstance(columns, str | bytes) or not isinstance(columns, list | tuple | np.ndarray):
        raise ParameterTypeError(f"{op}: columns={columns!r} must be a sequence of column numbers, "
                                 "e.g. (0, 1)")
    cols = tuple(as_int(c, f"columns[{i}]", minimum=0, opname=op) for i, c in enumerate(columns))
    if not cols:
        raise ParameterError("columns=() must name at least one column")
    if delimiter is not None:
        as_str(delimiter, "delimiter", opname=op)
    if comments is not None and not (isinstance(comments, str) or (
            isinstance(comments, list | tuple) and all(isinstance(c, str) for c in comments))):
        raise ParameterTypeError(f"{op}: comments={comments!r} must be a string (or a list of "
                                 "strings, or None)")
    skiprows = as_int(skiprows, "skiprows", minimum=0, opname=op)
    try:
        table = np.loadtxt(io.BytesIO(raw), delimiter=delimiter, comments=comments,
                           skiprows=skiprows, usecols=cols, ndmin=2, dtype=np.float64)
    except (ValueError, IndexError) as exc:
        raise ParameterError(f"cannot read columns={cols!r} from the text: {exc}") from None
    if fs is not None:
        series = [TimeSeries._build(table[:, i], fs=fs, t0=t0, yunits=yunits,
                                    name=name or f"column {c}") for i, c in enumerate(cols)]
    else:
        if len(cols) < 2:
            raise ParameterError(f"columns={cols!r}: give a time column and a value column, or fs")
        series = [TimeSeries._build(table[:, i], x=table[:, 0], t0=t0, yunits=yunits,
                                    name=name or f"column {c}") for i, c in enumerate(cols[1:], 1)]
    return series[0] if len(series) == 1 else series


def from_text(path: Any, **kwargs: Any) -> Any:
    """Read time series from columns of a text or CSV file.

    See :func:`from_text_content` for the parameters.  ``delimiter=","`` reads CSV.

    Examples
    --------
    >>> import pyltpda as lt, tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "d.txt")
    >>> _ = open(p, "w").write("0 1.5\\n1 2.5\\n2 3.5\\n")
    >>> lt.TimeSeries.from_text(p, columns=(0, 1)).y
    array([1.5, 2.5, 3.5])
    """
    with open(path, "rb") as fh:
        raw = fh.read(_MAX_TEXT_BYTES + 1)
    if len(raw) > _MAX_TEXT_BYTES:
        raise ParameterError(f"path={str(path)!r} is larger than {_MAX_TEXT_BYTES} bytes")
    return from_text_content(readonly(np.frombuffer(raw, dtype=np.uint8), copy=False), **kwargs)


# -- metadata ---------------------------------------------------------------------------------

@operation("set_name", category="metadata", methods=(LTPDAObject,))
def set_name(obj: Any, name: str) -> Any:
    """A copy with another name (LTPDA's ``setName``).

    Parameters
    ----------
    obj : pyltpda object
        Any data object, model or filter.
    name : str
        The new name.

    Examples
    --------
    >>> import pyltpda as lt
    >>> lt.CData(1.0).set_name("g").name
    'g'
    """
    if not isinstance(obj, LTPDAObject):
        raise ParameterError(f"set_name: obj= needs a pyltpda object, got {type(obj).__name__}")
    return obj._replace(name=as_str(name, "name", opname="set_name"))


@operation("set_description", category="metadata", methods=(LTPDAObject,))
def set_description(obj: Any, description: str) -> Any:
    """A copy with another description.

    Parameters
    ----------
    obj : pyltpda object
        Any data object, model or filter.
    description : str
        The new description (free text).
    """
    if not isinstance(obj, LTPDAObject):
        raise ParameterError(f"set_description: obj= needs a pyltpda object, got {type(obj).__name__}")
    return obj._replace(description=as_str(description, "description", opname="set_description"))


@operation("as_type", category="constructors")
def as_type(obj: Any, *, type_name: str) -> Any:
    """``obj`` as an instance of its subclass registered as ``type_name``.

    Constructors of subclasses record this step after the base class's constructor
    (``MyTS(...)`` for ``class MyTS(lt.TimeSeries)``), so that a rebuild gives a ``MyTS`` too.
    A subclass is registered when its class statement runs: rebuilding or loading such an
    object needs the class defined first.  Nothing is imported to find it.

    Parameters
    ----------
    obj : pyltpda object
        The object made by the base class's constructor.
    type_name : str
        The registered name of the subclass (its class name unless it sets ``type_name``).

    Returns
    -------
    pyltpda object
        The same data, of the subclass.

    Examples
    --------
    >>> import pyltpda as lt
    >>> class Displacement(lt.TimeSeries):
    ...     def in_pm(self):
    ...         return self.y * 1e12
    >>> d = Displacement([1e-12, 2e-12], fs=1.0, yunits="m")
    >>> type(d).__name__, type(lt.rebuild(d)).__name__
    ('Displacement', 'Displacement')
    """
    target = object_types().get(type_name)
    if target is None:
        raise ParameterError(f"type_name={type_name!r} is not a pyltpda class defined in this "
                             "process: define the subclass before rebuilding or loading it")
    if not isinstance(obj, LTPDAObject):
        raise ParameterTypeError(f"as_type: obj= needs a pyltpda object, got {type(obj).__name__}")
    if not issubclass(target, type(obj)):
        raise ParameterError(f"type_name={type_name!r} is not a subclass of {type(obj).__name__}")
    return _retyped(obj, target)


def _retyped(obj: Any, target: type) -> Any:
    new: Any = object.__new__(target)
    for slot in obj._all_slots:
        object.__setattr__(new, slot, getattr(obj, slot, None))
    object.__setattr__(new, "_history", None)
    return new
