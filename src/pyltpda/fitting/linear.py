"""Linear fits: straight lines, polynomials and linear combinations of series (recorded).

All three are weighted least squares: with ``dy`` on the data the weights are
1/dy and the covariance is ``(Xᵀ W X)⁻¹`` ("unscaled", the uncertainties are
taken as absolute); without ``dy`` every point has weight 1 and the
covariance is scaled by χ²/dof (the scatter of the residuals sets the
uncertainty), as :func:`numpy.polyfit` with ``cov=True``.  ``cov="scaled"``
or ``cov="unscaled"`` overrides the choice.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from pyltpda.errors import ParameterError, ParameterTypeError, XAxisError
from pyltpda.fitting import _linear
from pyltpda.fitting.pest import Pest
from pyltpda.history.registry import operation
from pyltpda.objects.data import Series
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.objects.xydata import XYData
from pyltpda.units import format_unit
from pyltpda.validation import as_bool

__all__ = ["linfit", "lscov", "polyfit"]

_COV_MODES = ("auto", "scaled", "unscaled")
_MAX_ORDER = 20


def _series(value: Any, what: str) -> Series:
    if not isinstance(value, Series):
        raise ParameterTypeError(f"{what} is a {type(value).__name__}, not a series "
                                 "(TimeSeries, FrequencySeries or XYData)")
    if value.is_complex:
        raise ParameterError(f"{what} ({value.name or 'unnamed'}) is complex; linear fits need real data")
    if len(value) == 0:
        raise ParameterError(f"{what} is empty")
    if not np.all(np.isfinite(value.y)):
        i = int(np.flatnonzero(~np.isfinite(value.y))[0])
        raise ParameterError(f"{what} has a non-finite value at index {i}")
    return value


def _weights(series: Series, what: str) -> np.ndarray | None:
    if series.dy is None:
        return None
    dy = np.asarray(series.dy, dtype=np.float64)
    bad = ~(dy > 0) | ~np.isfinite(dy)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"{what}.dy[{i}]={float(dy[i])!r}: uncertainties must be positive and finite "
                             "(remove dy to fit unweighted)")
    return 1.0 / dy


def _cov_mode(cov: str, weighted: bool) -> bool:
    """True when the covariance is to be scaled by χ²/dof."""
    if cov not in _COV_MODES:
        raise ParameterError(f"cov={cov!r} must be one of {', '.join(_COV_MODES)}")
    if cov == "auto":
        return not weighted
    return cov == "scaled"


def _finish(fit: _linear.LinearFit, scaled: bool) -> tuple[np.ndarray, float | None]:
    cov = fit.cov
    chi2 = float(fit.chi2) / fit.dof if fit.dof > 0 else None
    if scaled:
        if fit.dof <= 0:
            raise ParameterError("cov='scaled' needs more data points than parameters")
        cov = cov * (float(fit.chi2) / fit.dof)
    return cov, chi2


def _fit_arrays(x: np.ndarray, y: np.ndarray, dy: np.ndarray | None, yfit: np.ndarray) -> dict[str, Any]:
    out = {"x": x, "y": y, "yfit": yfit}
    if dy is not None:
        out["dy"] = dy
    return out


def _x_of(series: Series) -> np.ndarray:
    return np.asarray(series.x, dtype=np.float64)


def _same_axis(a: Series, b: Series, what_a: str, what_b: str) -> None:
    if len(a) != len(b):
        raise XAxisError(f"{what_a} has {len(a)} samples but {what_b} has {len(b)}: "
                         "series must be aligned")
    if type(a) is not type(b):
        return
    if isinstance(a, TimeSeries) and isinstance(b, TimeSeries):
        offset = float((b.t0 - a.t0).to_value("s")) + b.toffset - a.toffset
        fs = a.fs or 1.0
        if (a.fs is None) != (b.fs is None) or (a.fs and b.fs and abs(a.fs - b.fs) > 1e-12 * a.fs) \
                or abs(offset) > 1e-6 / fs:
            raise XAxisError(f"{what_a} and {what_b} are not sampled at the same times "
                             f"(start offset {offset!r} s, fs {a.fs!r} vs {b.fs!r} Hz)")
        if a.fs is None and not np.allclose(a.x, b.x, rtol=0, atol=1e-9):
            raise XAxisError(f"{what_a} and {what_b} have different time axes")
    elif not np.allclose(_x_of(a), _x_of(b), rtol=1e-12, atol=0):
        raise XAxisError(f"{what_a} and {what_b} have different x axes")


@operation("polyfit", category="fitting", methods=(TimeSeries, FrequencySeries, XYData))
def polyfit(y: Series, order: int = 1, *, cov: str = "auto") -> Pest:
    """Fit a polynomial ``y = a0 + a1 x + … + aN x^N`` in the series' own x (weighted by ``dy``).

    Parameters
    ----------
    y : TimeSeries, FrequencySeries or XYData
        The data; x is the series' x axis (a time series: seconds from its
        ``t0``).  With ``y.dy`` the fit is weighted by 1/dy.
    order : int
        Polynomial degree N (0 … 20).
    cov : {"auto", "scaled", "unscaled"}
        Covariance from the weights (``"unscaled"``), or rescaled by χ²/dof
        (``"scaled"``); ``"auto"`` (default): unscaled with ``dy``, scaled without.

    Returns
    -------
    Pest
        Parameters ``a0 … aN`` (coefficient of x^k; :func:`numpy.polyfit`
        lists them highest power first), units ``yunits / xunits^k``.

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries([1.0, 3.1, 4.9, 7.0], fs=1.0, yunits="m")
    >>> p = ts.polyfit(1)
    >>> p.names, p.values.round(3), p.units[1]
    (('a0', 'a1'), array([1.03, 1.98]), Unit("m / s"))
    """
    y = _series(y, "y")
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or not 0 <= order <= _MAX_ORDER:
        raise ParameterError(f"order={order!r} must be an integer 0 … {_MAX_ORDER}")
    order = int(order)
    if len(y) <= order:
        raise ParameterError(f"order={order} needs at least {order + 1} points; y has {len(y)}")
    w = _weights(y, "y")
    scaled = _cov_mode(cov, w is not None)
    x = _x_of(y)
    fit = _linear.wls(_linear.polyvander(x, order), y.y, w)
    covm, chi2 = _finish(fit, scaled)
    xu = y.xunits
    units = [y.yunits / xu ** k for k in range(order + 1)]
    return Pest._build(names=[f"a{k}" for k in range(order + 1)], values=fit.coef, units=units,
                       cov=covm, chi2=chi2, dof=fit.dof, method="polyfit",
                       model={"kind": "polynomial", "order": order},
                       fit=_fit_arrays(x, np.asarray(y.y), y.dy, fit.yfit), fitdata=y,
                       info={"cov": "scaled" if scaled else "unscaled", "xunits": format_unit(xu)},
                       name=f"polyfit({y.name})")


@operation("linfit", category="fitting", script="function:lt.linfit")
def linfit(x: Any, y: Series, *, cov: str = "auto", dx: Any = None) -> Pest:
    """Fit a straight line ``y = a + b·x`` to two aligned series (uncertainties in y and x).

    Parameters
    ----------
    x : TimeSeries, FrequencySeries, XYData or array_like
        The abscissa values (e.g. a temperature channel), aligned with ``y``.
        Its ``dy`` (or ``dx``) are the uncertainties in x.
    y : TimeSeries, FrequencySeries or XYData
        The data; weighted by ``y.dy`` when present.
    cov : {"auto", "scaled", "unscaled"}
        As for :func:`polyfit`.
    dx : array_like or float, optional
        Uncertainties of x (overrides ``x.dy``).  With uncertainties in both
        variables the line is York's maximum-likelihood fit (both must then
        be given).

    Returns
    -------
    Pest
        ``a`` (units of y) and ``b`` (units y / x).

    Examples
    --------
    >>> import pyltpda as lt
    >>> T = lt.TimeSeries([20.0, 21.0, 22.0, 23.0], fs=1.0, yunits="K")
    >>> d = lt.TimeSeries([1.0, 3.0, 5.0, 7.0], fs=1.0, yunits="m")
    >>> p = lt.linfit(T, d)
    >>> round(p["b"][0], 12), p.units[1]
    (2.0, Unit("m / K"))
    """
    y = _series(y, "y")
    if isinstance(x, Series):
        x = _series(x, "x")
        _same_axis(x, y, "x", "y")
        xv = np.asarray(x.y, dtype=np.float64)
        xunits = x.yunits
        sx = x.dy
    else:
        try:
            xv = np.asarray(x, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            raise ParameterTypeError(f"x of type {type(x).__name__} must be a series or an array") from None
        if xv.size != len(y):
            raise XAxisError(f"x has {xv.size} values but y has {len(y)}: series must be aligned")
        if not np.all(np.isfinite(xv)):
            raise ParameterError("x must be finite")
        xunits = y.xunits
        sx = None
    if dx is not None:
        sx = np.broadcast_to(np.asarray(dx, dtype=np.float64), xv.shape)
    if len(y) < 2:
        raise ParameterError(f"a line needs at least 2 points; y has {len(y)}")
    w = _weights(y, "y")
    scaled = _cov_mode(cov, w is not None)
    info: dict[str, Any] = {"xunits": format_unit(xunits)}
    if sx is not None:
        sx = np.asarray(sx, dtype=np.float64)
        if np.any(~(sx > 0)) or not np.all(np.isfinite(sx)):
            raise ParameterError("dx (the uncertainties of x) must be positive and finite")
        if w is None:
            raise ParameterError("with uncertainties in x, give the uncertainties of y too (y.dy)")
        coef, covm, chi2_total = _linear.york(xv, np.asarray(y.y), sx, 1.0 / w)
        dof = len(y) - 2
        chi2 = chi2_total / dof if dof > 0 else None
        if scaled and dof > 0:
            covm = covm * chi2_total / dof
        yfit = coef[0] + coef[1] * xv
        info["method"] = "york"
    else:
        fit = _linear.wls(np.column_stack([np.ones_like(xv), xv]), y.y, w)
        covm, chi2 = _finish(fit, scaled)
        coef, dof, yfit = fit.coef, fit.dof, fit.yfit
        info["method"] = "least squares"
    info["cov"] = "scaled" if scaled else "unscaled"
    return Pest._build(names=["a", "b"], values=coef, units=[y.yunits, y.yunits / xunits],
                       cov=covm, chi2=chi2, dof=dof, method="linfit", model={"kind": "line"},
                       fit=_fit_arrays(xv, np.asarray(y.y), y.dy, yfit), fitdata=y, info=info,
                       name=f"linfit({y.name})")


@operation("lscov", category="fitting", script="function:lt.lscov")
def lscov(y: Series, regressors: Sequence[Series], *, constant: bool = False, cov: str = "auto",
          names: Sequence[str] | None = None) -> Pest:
    """``y`` as a linear combination ``Σ c_i x_i`` of other series (weighted least squares).

    The regression used to subtract couplings (temperature, magnetic field
    channels, …) from a measurement.

    Parameters
    ----------
    y : TimeSeries, FrequencySeries or XYData
        The data; weighted by ``y.dy`` when present.
    regressors : list of series
        The series ``x_i``, aligned with ``y`` (same length and axis).
    constant : bool
        Also fit a constant offset (parameter ``offset``).
    cov : {"auto", "scaled", "unscaled"}
        As for :func:`polyfit`.
    names : list of str, optional
        Parameter names (default: the regressors' names, or ``c1, c2, …``).

    Returns
    -------
    Pest
        One coefficient per regressor (units y / x_i), then ``offset``.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> t = np.arange(100.0)
    >>> T = lt.TimeSeries(np.sin(t / 10), fs=1.0, yunits="K", name="T")
    >>> B = lt.TimeSeries(np.cos(t / 7), fs=1.0, yunits="T", name="B")
    >>> d = lt.TimeSeries(3 * T.y + 0.5 * B.y, fs=1.0, yunits="m")
    >>> p = lt.lscov(d, [T, B])
    >>> p.names, p.values.round(12), p.units
    (('T', 'B'), array([3. , 0.5]), (Unit("m / K"), Unit("m / T")))
    """
    y = _series(y, "y")
    if isinstance(regressors, Series) or not isinstance(regressors, Sequence) or not regressors:
        raise ParameterTypeError("regressors must be a non-empty list of series")
    xs = []
    for i, xi in enumerate(regressors):
        xi = _series(xi, f"regressors[{i}]")
        _same_axis(xi, y, f"regressors[{i}]", "y")
        xs.append(xi)
    cols = [np.asarray(xi.y, dtype=np.float64) for xi in xs]
    units = [y.yunits / xi.yunits for xi in xs]
    if names is None:
        pnames = [xi.name for xi in xs]
        if any(not n for n in pnames) or len(set(pnames)) != len(pnames):
            pnames = [f"c{i + 1}" for i in range(len(xs))]
    else:
        if isinstance(names, str) or len(names) != len(xs):
            raise ParameterError(f"names={names!r} must list one name per regressor ({len(xs)})")
        pnames = [str(n) for n in names]
    if as_bool(constant, "constant", opname="lscov"):
        cols.append(np.ones(len(y)))
        units.append(y.yunits)
        pnames.append("offset")
    w = _weights(y, "y")
    scaled = _cov_mode(cov, w is not None)
    fit = _linear.wls(np.column_stack(cols), y.y, w)
    covm, chi2 = _finish(fit, scaled)
    return Pest._build(names=pnames, values=fit.coef, units=units, cov=covm, chi2=chi2,
                       dof=fit.dof, method="lscov",
                       model={"kind": "linear combination", "constant": bool(constant)},
                       fit=_fit_arrays(_x_of(y), np.asarray(y.y), y.dy, fit.yfit), fitdata=y,
                       info={"cov": "scaled" if scaled else "unscaled"}, name=f"lscov({y.name})")
