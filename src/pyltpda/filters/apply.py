"""Applying filters and models to time series: ``filter``, ``filtfilt``, ``fftfilt``."""

from __future__ import annotations

from typing import Any

import astropy.units as u
import numpy as np
from scipy import signal

from pyltpda import validation
from pyltpda.errors import ParameterError, UnitsWarning, XAxisError
from pyltpda.filters import _design
from pyltpda.filters.bank import FilterBank
from pyltpda.filters.mfir import MFIR
from pyltpda.filters.miir import MIIR, DigitalFilter, discretise
from pyltpda.history.registry import operation
from pyltpda.models.base import TransferModel, TransferObject
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.units import display_unit

__all__ = ["fftfilt", "filter", "filtfilt"]

_INITIAL = ("zero", "steady")


def _rate(ts: TimeSeries, opname: str) -> float:
    """The sampling rate of ``ts``; XAxisError if it is unevenly sampled."""
    if ts.fs is None:
        raise XAxisError(f"{opname}: the series ts={ts.name!r} is unevenly sampled; resample it first")
    return ts.fs


def _check_series(ts: Any, opname: str) -> TimeSeries:
    validation.series(ts, opname, "ts")
    _rate(ts, opname)
    # one NaN would spread through the filter's memory into every later sample
    validation.finite_data(ts, opname, "ts")
    return ts


def _digital(flt: Any, ts: TimeSeries, opname: str, prewarp: float | None = None,
             method: str = "bilinear") -> DigitalFilter:
    # checked even when f is already digital (and they are unused), so that a mistake is not silent
    method = validation.one_of(method, "method", ("bilinear", "fit"), opname=opname)
    if prewarp is not None:
        prewarp = validation.as_float(prewarp, "prewarp", minimum=0, low="exclusive", unit=u.Hz,
                                      opname=opname)
    fs = _rate(ts, opname)
    if isinstance(flt, TransferModel):
        return discretise(flt, fs, prewarp, method=method)
    if not isinstance(flt, DigitalFilter):
        raise ParameterError(f"{opname}: f must be an MIIR, MFIR, FilterBank or model, "
                             f"got {type(flt).__name__}")
    if abs(flt.fs - fs) > 1e-9 * fs:
        raise ParameterError(f"{opname}: the filter {flt.name!r} is designed for fs={flt.fs!r} Hz but the "
                             f"data {ts.name!r} has fs={fs!r} Hz")
    return flt


def _result(ts: TimeSeries, y: np.ndarray, flt: TransferObject, power: int = 1,
            procinfo: dict[str, Any] | None = None) -> TimeSeries:
    y = np.asarray(y)
    if y.dtype.kind not in "fc":
        y = y.astype(float)
    if y.dtype == np.float32:
        y = y.astype(float)
    y.flags.writeable = False
    iunits = flt.iunits
    if iunits != u.dimensionless_unscaled and ts.yunits != iunits:
        validation.warn(
            f"the filter {flt.name!r} expects input in [{display_unit(iunits)}] but the data {ts.name!r} is "
            f"in [{display_unit(ts.yunits) or 'dimensionless'}]; the result is in "
            f"[{display_unit(ts.yunits * flt.units ** power) or 'dimensionless'}] (convert the data with "
            "to_units, or design the filter with matching iunits)", UnitsWarning)
    units = ts.yunits * flt.units ** power
    return ts._replace(y=y, dy=None, yunits=units, procinfo=procinfo or {})


@operation("filter", category="filters", methods=(TimeSeries,))
def filter(ts: Any, f: Any, *, state: Any = None, initial: str = "zero",
           prewarp: float | None = None, method: str = "bilinear") -> TimeSeries:
    """Filter a time series with an MIIR, MFIR, FilterBank or a model.

    A PZModel/Rational/ParFrac is first discretised at the series' fs
    (:meth:`pyltpda.MIIR.from_model` with ``method`` and ``prewarp``).  The
    final filter state is returned in ``procinfo["state"]``; pass it as
    ``state`` to continue filtering the next segment exactly as if the data were
    contiguous.  Units: ``yunits × ounits / iunits``.  Uncertainties ``dy`` are
    not propagated (the result has none).

    Parameters
    ----------
    ts : TimeSeries
        Evenly sampled at the filter's fs, finite (one NaN would spread through the
        filter's memory).
    f : MIIR, MFIR, FilterBank, PZModel, Rational or ParFrac
        The filter, designed for ``ts.fs``, or a continuous model discretised at it.
    state : array, optional
        Initial state (the ``procinfo["state"]`` of a previous call), numeric, with the
        filter's number of state values.
    initial : {"zero", "steady"}
        Without ``state``: start from rest (default), or from the steady state for a
        constant input equal to the first sample (no start-up transient).
    prewarp : float, optional
        Pre-warp frequency in Hz (> 0, below fs/2) for discretising a model (bilinear
        method); default None: the plain transform.
    method : {"bilinear", "fit"}
        How a model is discretised (see :meth:`pyltpda.MIIR.from_model`; default
        ``"bilinear"``).

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> x = lt.TimeSeries(np.ones(50), fs=10.0, yunits="V")
    >>> lp = lt.MIIR.lowpass(order=3, fc=0.5, fs=10.0, iunits="V", ounits="m")
    >>> y = x.filter(lp, initial="steady")
    >>> bool(np.allclose(y.y, 1.0)), y.yunits
    (True, Unit("m"))
    """
    ts = _check_series(ts, "filter")
    flt = _digital(f, ts, "filter", prewarp, method)
    x = ts.y
    if state is not None:
        zi = np.asarray(state)
        if zi.dtype.kind not in "biufc":
            raise ParameterError(f"state={state!r} must be a numeric array")
        zi = zi.reshape(-1)
        if zi.size != flt.state_size:
            raise ParameterError(f"state has {zi.size} values but the filter needs {flt.state_size}")
        zi = zi.astype(np.result_type(zi, x, float))
    elif initial == "zero":
        zi = None
    elif initial == "steady":
        try:
            zi = flt._steady_state(x[0]) if x.size else None
        except (np.linalg.LinAlgError, ZeroDivisionError, FloatingPointError):
            raise ParameterError(f"initial='steady': the filter {flt.name!r} has no steady state for a "
                                 "constant input (a pole at z = 1, e.g. an integrator)") from None
        if zi is not None and not np.all(np.isfinite(zi)):
            raise ParameterError(f"initial='steady': the filter {flt.name!r} has no finite steady state "
                                 "for a constant input (a pole at z = 1, e.g. an integrator)")
    else:
        raise ParameterError(f"initial={initial!r} must be 'zero' or 'steady'")
    if x.size == 0:
        zf = np.zeros(flt.state_size) if zi is None else zi
        y = np.zeros(0, dtype=x.dtype)
    else:
        y, zf = flt._apply(x, zi)
    zf = np.ascontiguousarray(zf)
    zf.flags.writeable = False
    return _result(ts, y, flt, procinfo={"state": zf})


def _padlen(flt: DigitalFilter) -> int:
    if isinstance(flt, MFIR):
        return 3 * flt.ntaps
    if isinstance(flt, MIIR):
        return 3 * (2 * flt.sos.shape[0] + 1)
    assert isinstance(flt, FilterBank), type(flt)  # the third and last kind of DigitalFilter
    return sum(_padlen(f) for f in flt.filters)


@operation("filtfilt", category="filters", methods=(TimeSeries,))
def filtfilt(ts: Any, f: Any, *, padlen: int | None = None, prewarp: float | None = None,
             method: str = "bilinear") -> TimeSeries:
    """Zero-phase filtering: forward, then backward (response |H|², no delay).

    Odd extension of ``padlen`` samples at both ends (default: 3 × the filter
    length, as ``scipy.signal.filtfilt``) and steady-state initial conditions
    reduce edge transients.  A model is discretised as in :func:`filter`.  Units: ``yunits × (ounits/iunits)²``.

    Parameters
    ----------
    ts : TimeSeries
        Evenly sampled at the filter's fs, finite.
    f : MIIR, MFIR, FilterBank, PZModel, Rational or ParFrac
        The filter, designed for ``ts.fs``, or a continuous model discretised at it.
    padlen : int, optional
        Samples of odd extension at each end, an integer ≥ 0 (at most len(ts) − 1 are
        used); default None: 3 × the filter length.
    prewarp : float, optional
        Pre-warp frequency in Hz for discretising a model (as :func:`filter`).
    method : {"bilinear", "fit"}
        How a model is discretised (as :func:`filter`; default ``"bilinear"``).

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> x = lt.TimeSeries.sine(fs=10.0, nsecs=100.0, f=0.2)
    >>> y = x.filtfilt(lt.MIIR.lowpass(order=4, fc=1.0, fs=10.0))
    >>> bool(np.max(np.abs(y.y[100:-100] - x.y[100:-100])) < 1e-3)
    True
    """
    ts = _check_series(ts, "filtfilt")
    flt = _digital(f, ts, "filtfilt", prewarp, method)
    x = np.asarray(ts.y)
    n = x.size
    pl = _padlen(flt) if padlen is None else validation.as_int(padlen, "padlen", minimum=0,
                                                               opname="filtfilt")
    pl = min(pl, n - 1) if n > 1 else 0
    if n == 0:
        # scipy's sosfiltfilt rejects an empty input; filter and fftfilt return an empty series
        y = np.zeros(0, dtype=np.result_type(x, float))
    elif isinstance(flt, MIIR):
        y = signal.sosfiltfilt(np.array(flt.sos), x, padlen=pl)
    else:
        ext = _odd_ext(x, pl) if pl > 0 else x
        zi = flt._steady_state(ext[0])
        yf, _ = flt._apply(ext, zi)
        yr = yf[::-1].copy()
        zi = flt._steady_state(yr[0])
        yb, _ = flt._apply(yr, zi)
        y = yb[::-1]
        if pl > 0:
            y = y[pl:-pl]
    return _result(ts, np.ascontiguousarray(y), flt, power=2)


@operation("fftfilt", category="filters", methods=(TimeSeries,))
def fftfilt(ts: Any, f: Any) -> TimeSeries:
    """Filter by FFT convolution: with an FIR's taps, or with a model's/IIR's impulse response.

    For an MFIR this equals ``filter`` from zero state (to rounding).  For a
    model (PZModel, Rational, ParFrac), an MIIR or a FilterBank, the series is
    zero-padded to at least twice its length and its FFT multiplied by the
    response on that grid: convolution with the (band-limited) impulse
    response, exact when the impulse response decays within the series' length.
    A model's delay is applied exactly (circularly within the padding).

    Parameters
    ----------
    ts : TimeSeries
        Evenly sampled, finite data.
    f : MFIR, MIIR, FilterBank, PZModel, Rational or ParFrac
        The filter (a digital one designed for ``ts.fs``) or a continuous model.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> x = lt.TimeSeries.randn(fs=10.0, nsecs=20.0, seed=1)
    >>> h = lt.MFIR.lowpass(ntaps=21, fc=1.0, fs=10.0)
    >>> bool(np.allclose(x.fftfilt(h).y, x.filter(h).y, atol=1e-12))
    True
    """
    ts = _check_series(ts, "fftfilt")
    if isinstance(f, TransferModel):
        flt: TransferObject = f
    else:
        flt = _digital(f, ts, "fftfilt")
    x = np.asarray(ts.y)
    if x.size == 0:
        return _result(ts, x.copy(), flt)
    if isinstance(flt, MFIR):
        y = signal.oaconvolve(x, flt.h)[:x.size]
    else:
        fs = ts.fs
        y = _design.response_convolve(x, lambda fr: flt._response(np.asarray(fr) * fs))
        if not np.iscomplexobj(x):
            y = np.real(y)
    return _result(ts, np.ascontiguousarray(y), flt)


def _odd_ext(x: np.ndarray, n: int) -> np.ndarray:
    left = 2 * x[0] - x[n:0:-1]
    right = 2 * x[-1] - x[-2:-n - 2:-1]
    return np.concatenate([left, x, right])
