"""Nonlinear curve fits (recorded): least squares :func:`xfit` and spectral :func:`fit_psd`."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from pyltpda.errors import ConvergenceError, ParameterError, ParameterTypeError
from pyltpda.fitting import _nonlinear as nl
from pyltpda.fitting._models import (
    CurveModel,
    ExpressionModel,
    FunctionModel,
    SSMResponseModel,
    fit_functions,
)
from pyltpda.fitting.pest import Pest
from pyltpda.history.registry import operation
from pyltpda.objects.data import Series
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.units import format_unit
from pyltpda.validation import as_int

__all__ = ["fit_psd", "xfit"]

_COV = ("auto", "scaled", "unscaled")


def _xvar(data: Series) -> str:
    if isinstance(data, TimeSeries):
        return "t"
    if isinstance(data, FrequencySeries):
        return "f"
    return "x"


def _curve_model(data: Series, model: Any, names: list[str] | None, input: Any, output: Any
                 ) -> CurveModel:
    from pyltpda.ssm.model import SSM

    if isinstance(model, str):
        if model in fit_functions() or ("." in model and model.replace(".", "").replace("_", "").isalnum()):
            return FunctionModel(model, names)
        return ExpressionModel(model, _xvar(data), names)
    if isinstance(model, SSM):
        if not isinstance(data, FrequencySeries):
            raise ParameterTypeError("a state-space model is fitted to a FrequencySeries (a measured "
                                     f"transfer function), not a {type(data).__name__}")
        if input is None or output is None:
            raise ParameterError("fitting a state-space model needs input= and output= (port names)")
        if names is None:
            raise ParameterError("fitting a state-space model needs p0 as a dict {parameter: value}")
        return SSMResponseModel(model, names, input, output)
    raise ParameterTypeError(f"model of type {type(model).__name__} must be an expression string, "
                             "the name of a registered fit function, or an SSM")


def _data(data: Any, what: str = "data") -> Series:
    if not isinstance(data, Series):
        raise ParameterTypeError(f"{what} is a {type(data).__name__}, not a TimeSeries, "
                                 "FrequencySeries or XYData")
    if len(data) == 0:
        raise ParameterError(f"{what} is empty")
    if not np.all(np.isfinite(data.y)):
        raise ParameterError(f"{what} has non-finite values (index "
                             f"{int(np.flatnonzero(~np.isfinite(data.y))[0])})")
    return data


def _ordered_start(model_names: tuple[str, ...], keys: list[str] | None, vals: np.ndarray,
                   what: str = "p0") -> np.ndarray:
    if keys is None:
        if vals.size != len(model_names):
            raise ParameterError(f"{what} has {vals.size} values for {len(model_names)} parameters "
                                 f"({', '.join(model_names)})")
        return vals
    lookup = dict(zip(keys, vals, strict=True))
    return np.array([lookup[n] for n in model_names])


def _units_list(model: CurveModel, units: Any) -> list[str]:
    base = model.units()
    if units is not None:
        if not isinstance(units, Mapping):
            raise ParameterTypeError("units must be a dict {parameter: units}")
        for k in units:
            if k not in model.names:
                raise ParameterError(f"units[{k!r}]: no parameter {k!r} (parameters: "
                                     f"{', '.join(model.names)})")
        base.update({k: str(v) for k, v in units.items()})
    return [base.get(n, "") for n in model.names]


def _residual_fn(model: CurveModel, x: np.ndarray, y: np.ndarray, w: np.ndarray | None,
                 complex_: bool) -> Any:
    def residual(theta: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            m = model(x, theta)
        r = y - m
        if w is not None:
            r = r * w
        if complex_:
            return np.concatenate([r.real, r.imag])
        r = np.asarray(r)
        if np.iscomplexobj(r):
            if np.any(r.imag != 0):
                raise ParameterError("the model returns complex values for real data")
            r = r.real
        return r

    return residual


def fit_curve(cm: CurveModel, x: np.ndarray, y: np.ndarray, w: np.ndarray | None, complex_: bool,
              x0: np.ndarray, lo: np.ndarray, hi: np.ndarray, max_nfev: int | None = None
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, Any]:
    """The least-squares kernel of :func:`xfit`: (θ, Jacobian of the weighted residuals, residuals,
    scipy result)."""
    residual = _residual_fn(cm, x, y, w, complex_)
    r0 = residual(x0)
    if not np.all(np.isfinite(r0)):
        raise ParameterError(f"the model is not finite at the start values p0="
                             f"{dict(zip(cm.names, x0.tolist(), strict=True))!r}")
    res = nl.least_squares(residual, x0, lo, hi, max_nfev=max_nfev)
    theta = res.x
    r = residual(theta)
    if not np.all(np.isfinite(r)):
        raise ConvergenceError("xfit: the model is not finite at the solution")
    J = nl.central_jacobian(residual, theta, nl.default_steps(theta, lo, hi), lo, hi)
    return theta, J, r, res


@operation("xfit", category="fitting", script="function:lt.xfit")
def xfit(data: Series, model: Any, p0: Any = None, bounds: Any = None, *, cov: str = "auto",
         units: Any = None, input: str | None = None, output: str | None = None,
         max_nfev: int | None = None) -> Pest:
    """Nonlinear least-squares fit of a model to a series (``scipy.optimize.least_squares``).

    Minimises Σ ((y − m(x; θ)) / dy)² (unweighted without ``dy``; complex
    data: real and imaginary parts, each with standard deviation ``dy``).
    The covariance is (JᵀJ)⁻¹ from a central-difference Jacobian J of the
    weighted residuals at the optimum; scaled by χ²/dof as for :func:`polyfit`.

    Parameters
    ----------
    data : TimeSeries, FrequencySeries or XYData
        The data; x is ``t`` (seconds from t0), ``f`` (Hz; also ``s = 2πif``)
        or ``x``.
    model : str or SSM
        A safe expression in the data's x and the parameters, e.g.
        ``"a*exp(-t/tau)*sin(2*pi*f0*t + phi)"`` (only arithmetic and
        whitelisted functions; nothing is evaluated as Python), the dotted
        name of a function registered with
        :func:`pyltpda.fitting.register_fit_function`, or a state-space
        model whose ``input`` → ``output`` response is fitted to a measured
        transfer function (its parameters are those named in ``p0``).
    p0 : dict or list
        Start values ``{name: value}``; a list follows the order in which
        the parameters first appear in the expression (or the function's
        declared order).
    bounds : dict or pair, optional
        ``{name: (lower, upper)}`` (None for no bound) or
        ``(lower values, upper values)``.
    cov : {"auto", "scaled", "unscaled"}
        Covariance from the weights or rescaled by χ²/dof (auto: unscaled
        with ``dy``, scaled without).
    units : dict, optional
        Units of the parameters ``{name: units}``.
    input, output : str, optional
        Ports of a state-space model.
    max_nfev : int, optional
        Limit of model evaluations.

    Returns
    -------
    Pest
        With the fitted curve (``pest.to_model()``) and χ²/dof.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> t = np.arange(0, 20, 0.1)
    >>> y = 2.0 * np.exp(-t / 5.0)
    >>> d = lt.TimeSeries(y, fs=10, yunits="V")
    >>> p = lt.xfit(d, "A*exp(-t/tau)", p0={"A": 1.0, "tau": 1.0}, units={"A": "V", "tau": "s"})
    >>> p.values.round(6), p.units
    (array([2., 5.]), (Unit("V"), Unit("s")))
    """
    data = _data(data)
    keys, vals = nl.start_vector(p0, None)
    if keys is None and vals.size == 0:
        raise ParameterError("give start values p0")
    if max_nfev is not None:
        max_nfev = as_int(max_nfev, "max_nfev", minimum=1, maximum=10**9, opname="xfit")
    from pyltpda.ssm.model import SSM

    for pname, port in (("input", input), ("output", output)):
        if port is not None and not isinstance(model, SSM):
            raise ParameterError(f"xfit: {pname}={port!r} is only meaningful when model is an SSM "
                                 f"(here a {type(model).__name__})")
    cm = _curve_model(data, model, keys, input, output)
    x0 = _ordered_start(cm.names, keys, vals)
    lo, hi = nl.bounds_arrays(bounds, cm.names)
    nl.check_start(x0, cm.names, lo, hi)
    if cov not in _COV:
        raise ParameterError(f"cov={cov!r} must be one of {', '.join(_COV)}")
    x = np.asarray(data.x, dtype=np.float64)
    y = np.asarray(data.y)
    w = None
    if data.dy is not None:
        dy = np.asarray(data.dy, dtype=np.float64)
        if np.any(~(dy > 0)):
            raise ParameterError(f"data.dy[{int(np.flatnonzero(~(dy > 0))[0])}] must be positive")
        w = 1.0 / dy
    complex_ = data.is_complex
    theta, J, r, res = fit_curve(cm, x, y, w, complex_, x0, lo, hi, max_nfev)
    covm = nl.covariance(J.T @ J, cm.names)
    n = r.size
    dof = n - theta.size
    chi2_total = float(r @ r)
    scaled = (cov == "scaled") or (cov == "auto" and w is None)
    if scaled:
        if dof <= 0:
            raise ParameterError("cov='scaled' needs more data than parameters")
        covm = covm * chi2_total / dof
    yfit = cm(x, theta)
    fit = {"x": x, "y": y, "yfit": np.asarray(yfit, dtype=y.dtype if complex_ else np.float64)}
    if data.dy is not None:
        fit["dy"] = np.asarray(data.dy)
    from pyltpda.ssm.model import SSM

    return Pest._build(
        names=cm.names, values=theta, units=_units_list(cm, units), cov=covm,
        chi2=chi2_total / dof if dof > 0 else None, dof=dof, method="xfit", model=cm.describe(),
        fit=fit, fitdata=data, modelobj=model if isinstance(model, SSM) else None,
        info={"nfev": int(res.nfev), "status": int(res.status), "message": str(res.message),
              "converged": bool(res.status > 0), "cov": "scaled" if scaled else "unscaled",
              "xunits": format_unit(data.xunits)},
        name=f"xfit({data.name})")


def _psd_dof(psd: FrequencySeries, dof: Any) -> np.ndarray:
    n = len(psd)
    if dof is None:
        if psd.navs is None:
            raise ParameterError("fit_psd: the spectrum has no navs (an estimate from psd/lpsd is "
                                 "expected); give dof= (degrees of freedom per bin)")
        nu = 2.0 * np.asarray(psd.navs, dtype=np.float64)
        return np.broadcast_to(nu, (n,)).copy()
    if isinstance(dof, str):
        if dof != "equivalent":
            raise ParameterError(f"dof={dof!r} must be None, 'equivalent', a number or an array")
        from pyltpda.spectral.analysis import _spectrum_dof

        return np.asarray(_spectrum_dof(psd, "fit_psd"), dtype=np.float64).reshape(n)
    nu = np.asarray(dof, dtype=np.float64)
    try:
        nu = np.broadcast_to(nu, (n,)).copy()
    except ValueError:
        raise ParameterError(f"dof has shape {nu.shape}; give one value or one per bin ({n})") from None
    if np.any(~(nu > 0)):
        raise ParameterError("dof must be positive")
    return nu


def fit_spectrum(cm: CurveModel, x: np.ndarray, P: np.ndarray, nu: np.ndarray, x0: np.ndarray,
                 lo: np.ndarray, hi: np.ndarray, max_nfev: int | None = None
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, Any]:
    """The maximum-likelihood kernel of :func:`fit_psd`: (θ, Fisher matrix, S(θ), scipy result)."""
    def spectrum(theta: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            S = np.asarray(cm(x, theta))
        if np.iscomplexobj(S):
            S = S.real
        return S

    def deviance_residual(theta: np.ndarray) -> np.ndarray:
        S = spectrum(theta)
        z = P / S
        d = np.where(S > 0, z - 1.0 - np.log(np.abs(z)), 1e20)
        return np.sqrt(nu * np.clip(d, 0.0, None)) * np.sign(z - 1.0)

    S0 = spectrum(x0)
    if not np.all(np.isfinite(S0)) or np.any(S0 <= 0):
        raise ParameterError(f"the model spectrum must be finite and positive at p0="
                             f"{dict(zip(cm.names, x0.tolist(), strict=True))!r}")
    res = nl.least_squares(deviance_residual, x0, lo, hi, max_nfev=max_nfev)
    theta = res.x
    S = spectrum(theta)
    if not np.all(np.isfinite(S)) or np.any(S <= 0):
        raise ConvergenceError("fit_psd: the model spectrum is not positive at the solution")

    def log_spectrum(t: np.ndarray) -> np.ndarray:
        return np.log(spectrum(t))

    G = nl.central_jacobian(log_spectrum, theta, nl.default_steps(theta, lo, hi), lo, hi)  # ∂S/S
    F = (G * (nu / 2.0)[:, None]).T @ G
    return theta, F, S, res


def _subset(psd: FrequencySeries, keep: np.ndarray) -> FrequencySeries:
    navs = psd.navs
    if isinstance(navs, np.ndarray) and navs.ndim:
        navs = np.asarray(navs)[keep]
    enbw = psd.enbw
    if isinstance(enbw, np.ndarray) and enbw.ndim:
        enbw = np.asarray(enbw)[keep]
    return FrequencySeries._build(np.asarray(psd.y)[keep], f=np.asarray(psd.f)[keep], yunits=psd.yunits,
                                  fs=psd.fs, dy=None if psd.dy is None else np.asarray(psd.dy)[keep],
                                  name=psd.name, enbw=enbw, navs=navs)


@operation("fit_psd", category="fitting", script="function:lt.fit_psd")
def fit_psd(psd: FrequencySeries, model: str, p0: Any = None, bounds: Any = None, *,
            f: Any = None, dof: Any = None, units: Any = None, max_nfev: int | None = None) -> Pest:
    """Fit a noise model S(f; θ) to an averaged power spectrum by maximum likelihood.

    An averaged periodogram P̂ at a bin with ν degrees of freedom (ν = 2·navs
    for Welch averages of non-overlapping segments) is distributed as
    S·χ²_ν/ν, so

        −log L(θ) = Σ_k (ν_k / 2) [log S(f_k; θ) + P̂_k / S(f_k; θ)] + const.

    This is minimised (as the Gamma deviance Σ ν[P̂/S − 1 − log(P̂/S)], with
    ``scipy.optimize.least_squares``).  Unlike least squares on log P̂ — whose
    expectation is biased by ψ(ν/2) − log(ν/2), −13 % at ν = 8 — the estimate
    is consistent, and does not depend on ν; ν only sets the uncertainties:
    the covariance is the inverse Fisher matrix F_ij = Σ (ν/2) ∂_iS ∂_jS / S².
    Neighbouring bins of a windowed estimate are correlated; the likelihood
    treats them as independent.

    Parameters
    ----------
    psd : FrequencySeries
        A one-sided PSD estimate (from :func:`psd` or :func:`lpsd`), real and positive.
    model : str
        An expression in ``f`` (Hz) and the parameters, e.g. ``"A**2 + (B/f)**2"``,
        or the name of a registered fit function.
    p0 : dict or list
        Start values.
    bounds : dict or pair, optional
        As for :func:`xfit`.
    f : (f1, f2), optional
        Fit only bins with f1 ≤ f ≤ f2 (Hz).  Bins at f = 0 are always left out.
    dof : None, "equivalent", float or array
        Degrees of freedom per bin: None (default) 2·navs of the spectrum;
        ``"equivalent"`` the overlap-corrected value of :func:`getdof`.
    units : dict, optional
        Units of the parameters.
    max_nfev : int, optional
        Limit of model evaluations.

    Returns
    -------
    Pest
        χ²/dof is Σ (ν/2)(P̂/S − 1)² / (N − p): about 1 for a good model.

    Examples
    --------
    >>> import pyltpda as lt
    >>> n = lt.TimeSeries.randn(fs=10, nsecs=2000, seed=1, yunits="m")
    >>> S = n.psd(navs=16, olap=0)
    >>> p = lt.fit_psd(S, "A**2", p0={"A": 0.1})
    >>> bool(abs(p["A"][0] ** 2 / 0.2 - 1) < 0.05)   # white noise of variance 1: 2/fs m^2/Hz
    True
    """
    if not isinstance(psd, FrequencySeries):
        raise ParameterTypeError(f"psd is a {type(psd).__name__}, not a FrequencySeries")
    _data(psd, "psd")
    if psd.is_complex:
        raise ParameterError("psd is complex; fit_psd fits a real power spectrum")
    nu_all = _psd_dof(psd, dof)
    fx = np.asarray(psd.f, dtype=np.float64)
    keep = fx > 0
    if f is not None:
        try:
            f1, f2 = (float(v) for v in f)
        except (TypeError, ValueError):
            raise ParameterError(f"f={f!r} must be a pair (f1, f2) in Hz") from None
        if not f1 < f2:
            raise ParameterError(f"f={f!r}: f1 must be below f2")
        keep &= (fx >= f1) & (fx <= f2)
    P = np.asarray(psd.y, dtype=np.float64)
    if np.any(P[keep] <= 0):
        raise ParameterError("psd has values ≤ 0 in the fitted band")
    if keep.sum() == 0:
        raise ParameterError(f"no bins in f={f!r}")
    x, P, nu = fx[keep], P[keep], nu_all[keep]
    keys, vals = nl.start_vector(p0, None)
    if keys is None and vals.size == 0:
        raise ParameterError("give start values p0")
    if not isinstance(model, str):
        raise ParameterTypeError("model must be an expression string in f or a registered fit function")
    if max_nfev is not None:
        max_nfev = as_int(max_nfev, "max_nfev", minimum=1, maximum=10**9, opname="fit_psd")
    cm = _curve_model(psd, model, keys, None, None)
    x0 = _ordered_start(cm.names, keys, vals)
    lo, hi = nl.bounds_arrays(bounds, cm.names)
    nl.check_start(x0, cm.names, lo, hi)

    theta, F, S, res = fit_spectrum(cm, x, P, nu, x0, lo, hi, max_nfev)
    covm = nl.covariance(F, cm.names)
    dof_fit = x.size - theta.size
    gof = float(np.sum(nu / 2.0 * (P / S - 1.0) ** 2))
    fit = {"x": x, "y": P, "yfit": S}
    if psd.dy is not None:
        fit["dy"] = np.asarray(psd.dy)[keep]
    return Pest._build(
        names=cm.names, values=theta, units=_units_list(cm, units), cov=covm,
        chi2=gof / dof_fit if dof_fit > 0 else None, dof=dof_fit, method="fit_psd",
        model=cm.describe(), fit=fit, fitdata=psd if np.all(keep) else _subset(psd, keep),
        info={"nfev": int(res.nfev), "status": int(res.status), "message": str(res.message),
              "converged": bool(res.status > 0), "dof_per_bin": "2 navs" if dof is None else str(dof),
              "minus_log_likelihood": float(np.sum(nu / 2.0 * (np.log(S) + P / S)))},
        name=f"fit_psd({psd.name})")

