"""The :class:`Pest` object: the result of a parameter estimation.

A Pest holds parameter names, values, units, the covariance (and from it the
standard deviations and correlations), χ² and degrees of freedom, a
description of the model, and — for curve fits — the fitted data and the
fitted curve; for MCMC the chains (samples × parameters, with the
log-likelihood and log-posterior of every sample), acceptance rates and the
convergence diagnostics R̂ and effective sample size.  Like every pyltpda
object it is immutable, carries the history that made it (so the model and
the data it was fitted to are its history's parents), and is stored in
files and repositories.

Nested objects (the data of a curve fit, a state-space model) are stored
through their own ``_state``: their type name must be a registered pyltpda
type, so loading never creates anything else.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any

import astropy.units as u
import numpy as np

from pyltpda._methods import PestMethods
from pyltpda.errors import InvalidObjectError, ParameterError, ParameterTypeError
from pyltpda.history.registry import operation
from pyltpda.objects.base import LTPDAObject, freeze, object_types, readonly
from pyltpda.units import format_unit, parse_unit
from pyltpda.validation import as_float, as_int, as_unit

__all__ = ["Pest"]

_ARRAYS = ("values", "cov", "chains", "loglik", "logpost", "acceptance", "rhat", "ess")


def nest(prefix: str, obj: LTPDAObject) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """(meta, arrays) storing ``obj``'s state under ``prefix``."""
    meta, arrays = obj._state()
    return ({"type": obj.type_name, "meta": meta},
            {f"{prefix}.{k}": v for k, v in arrays.items()})


def unnest(prefix: str, meta: Any, arrays: Mapping[str, np.ndarray]) -> LTPDAObject | None:
    """The object stored by :func:`nest` (None when ``meta`` is None)."""
    if meta is None:
        return None
    if not isinstance(meta, Mapping) or not isinstance(meta.get("type"), str):
        raise InvalidObjectError(f"bad Pest state: nested {prefix!r} entry")
    cls = object_types().get(meta["type"])
    if cls is None or cls is Pest:
        raise InvalidObjectError(f"bad Pest state: nested {prefix!r} has unknown type {meta['type']!r}")
    inner = meta.get("meta", {})
    if not isinstance(inner, Mapping):
        raise InvalidObjectError(f"bad Pest state: nested {prefix!r} meta")
    start = prefix + "."
    return cls._from_state(inner, {k[len(start):]: v for k, v in arrays.items() if k.startswith(start)})


def _json_float(value: float | None) -> float | None:
    if value is None:
        return None
    v = float(value)
    return v if np.isfinite(v) else None


class Pest(LTPDAObject, PestMethods):
    """Parameter estimates with uncertainties (immutable, with history).

    Made by the fitting operations (:func:`linfit`, :func:`polyfit`,
    :func:`lscov`, :func:`xfit`, :func:`fit_psd`, :func:`sysid`,
    :func:`crb`, :func:`mcmc`) or directly from values.

    Parameters
    ----------
    values : array_like
        Parameter values.
    names : sequence of str
        Parameter names (unique).
    cov : array_like, optional
        Covariance matrix (p × p, symmetric).
    units : sequence of str or Unit, optional
        Units of each parameter (default dimensionless).
    chi2 : float, optional
        χ² (per degree of freedom) of the fit.
    dof : int, optional
        Degrees of freedom.
    name, description : str

    Examples
    --------
    >>> import pyltpda as lt
    >>> p = lt.Pest([1.0, 2.0], names=["a", "b"], cov=[[0.01, 0.0], [0.0, 0.04]], units=["m", "s"])
    >>> p["b"]
    (2.0, 0.2)
    >>> print(p.table())
    name      value        std  units
    a             1        0.1  m
    b             2        0.2  s
    """

    __slots__ = (
        "_acceptance",
        "_burnin",
        "_chains",
        "_chi2",
        "_cov",
        "_dof",
        "_ess",
        "_fit",
        "_fitdata",
        "_info",
        "_loglik",
        "_logpost",
        "_method",
        "_model",
        "_modelobj",
        "_names",
        "_rhat",
        "_units",
        "_values",
    )

    _acceptance: np.ndarray | None
    _burnin: int
    _chains: np.ndarray | None
    _chi2: float | None
    _cov: np.ndarray | None
    _dof: int | None
    _ess: np.ndarray | None
    _fit: Mapping[str, np.ndarray] | None
    _fitdata: Any
    _info: Mapping[str, Any]
    _logpost: np.ndarray | None
    _loglik: np.ndarray | None
    _method: str
    _model: Mapping[str, Any] | None
    _modelobj: Any
    _names: tuple[str, ...]
    _rhat: np.ndarray | None
    _units: tuple[u.UnitBase, ...]
    _values: np.ndarray

    def __new__(cls, values: Any, names: Sequence[str], *, cov: Any = None, units: Any = None,
                chi2: float | None = None, dof: int | None = None, name: str = "",
                description: str = "") -> Pest:
        return _pest_op(values, names, cov=cov, units=units, chi2=chi2, dof=dof, name=name,
                        description=description)

    @classmethod
    def _build(cls, *, names: Sequence[str], values: Any, units: Any = None, cov: Any = None,
               chi2: float | None = None, dof: int | None = None, method: str = "",
               model: Mapping[str, Any] | None = None, fit: Mapping[str, np.ndarray] | None = None,
               fitdata: LTPDAObject | None = None, modelobj: LTPDAObject | None = None,
               chains: Any = None, loglik: Any = None,
               logpost: Any = None, acceptance: Any = None, burnin: int = 0, rhat: Any = None,
               ess: Any = None, info: Mapping[str, Any] | None = None, name: str = "",
               description: str = "", procinfo: Mapping[str, Any] | None = None) -> Pest:
        names_t = tuple(str(n) for n in names)
        if len(set(names_t)) != len(names_t):
            raise ParameterError(f"names={list(names_t)!r} must be unique")
        vals = readonly(np.asarray(values, dtype=np.float64).reshape(-1))
        p = len(names_t)
        if vals.size != p:
            raise ParameterError(f"{vals.size} values for {p} names")
        if units is None:
            units_t = tuple(u.dimensionless_unscaled for _ in names_t)
        else:
            units_list = list(units)
            if len(units_list) != p:
                raise ParameterError(f"{len(units_list)} units for {p} parameters")
            units_t = tuple(parse_unit(x) for x in units_list)
        covm = None
        if cov is not None:
            covm = np.asarray(cov, dtype=np.float64)
            if covm.shape != (p, p):
                raise ParameterError(f"cov has shape {covm.shape}, expected {(p, p)}")
            covm = readonly(covm)

        def arr(value: Any, ndim: int, what: str) -> np.ndarray | None:
            if value is None:
                return None
            a = np.asarray(value, dtype=np.float64)
            if a.ndim != ndim:
                raise InvalidObjectError(f"Pest {what} must have {ndim} dimensions, not {a.ndim}")
            return readonly(a)

        return cls._make(names=names_t, values=vals, units=units_t, cov=covm,
                         chi2=None if chi2 is None else float(chi2),
                         dof=None if dof is None else int(dof), method=str(method),
                         model=freeze(dict(model)) if model is not None else None,
                         fit=freeze({k: readonly(v) for k, v in fit.items()}) if fit else None,
                         fitdata=fitdata, modelobj=modelobj, chains=arr(chains, 3, "chains"),
                         loglik=arr(loglik, 2, "loglik"), logpost=arr(logpost, 2, "logpost"),
                         acceptance=arr(acceptance, 1, "acceptance"), burnin=int(burnin),
                         rhat=arr(rhat, 1, "rhat"), ess=arr(ess, 1, "ess"),
                         info=freeze(dict(info or {})), name=name, description=description,
                         procinfo=procinfo)

    # -- the estimates --------------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        """Parameter names."""
        return self._names

    @property
    def values(self) -> np.ndarray:
        """Parameter values (read-only; the posterior mean for MCMC)."""
        return self._values

    @property
    def units(self) -> tuple[u.UnitBase, ...]:
        """Units of each parameter."""
        return self._units

    @property
    def cov(self) -> np.ndarray | None:
        """Covariance matrix (read-only) or None."""
        return self._cov

    @property
    def std(self) -> np.ndarray | None:
        """Standard deviations, sqrt(diag(cov))."""
        if self._cov is None:
            return None
        return np.sqrt(np.clip(np.diag(self._cov), 0.0, None))

    @property
    def corr(self) -> np.ndarray | None:
        """Correlation matrix cov_ij / (σ_i σ_j)."""
        if self._cov is None:
            return None
        s = self.std
        assert s is not None
        with np.errstate(invalid="ignore", divide="ignore"):
            c = self._cov / np.outer(s, s)
        np.fill_diagonal(c, 1.0)
        return c

    @property
    def chi2(self) -> float | None:
        """χ² per degree of freedom of the fit (None when not defined)."""
        return self._chi2

    @property
    def dof(self) -> int | None:
        """Degrees of freedom (data points minus parameters)."""
        return self._dof

    @property
    def method(self) -> str:
        """The estimator that made this result (``"linfit"``, ``"mcmc"``, ...)."""
        return self._method

    @property
    def kind(self) -> str:
        """Same as :attr:`method` (a searchable repository column)."""
        return self._method

    @property
    def model(self) -> Mapping[str, Any] | None:
        """Description of the fitted model (read-only mapping), e.g. ``{"kind": "expression", ...}``."""
        return self._model

    @property
    def info(self) -> Mapping[str, Any]:
        """Settings and diagnostics of the estimator (read-only mapping)."""
        return self._info

    # -- MCMC -----------------------------------------------------------------------------------
    @property
    def chains(self) -> np.ndarray | None:
        """All MCMC samples, shape (chains, samples, parameters), burn-in included."""
        return self._chains

    @property
    def chain(self) -> np.ndarray | None:
        """The samples after burn-in of every chain, concatenated: shape (N, parameters)."""
        if self._chains is None:
            return None
        c = self._chains[:, self._burnin:, :]
        return c.reshape(-1, c.shape[-1])

    @property
    def loglik(self) -> np.ndarray | None:
        """Log-likelihood of every sample, shape (chains, samples)."""
        return self._loglik

    @property
    def logpost(self) -> np.ndarray | None:
        """Log-posterior (log-likelihood + log-prior) of every sample, shape (chains, samples)."""
        return self._logpost

    @property
    def acceptance(self) -> np.ndarray | None:
        """Acceptance rate of each chain after burn-in."""
        return self._acceptance

    @property
    def burnin(self) -> int:
        """Number of leading samples of each chain left out of the estimates."""
        return self._burnin

    @property
    def rhat(self) -> np.ndarray | None:
        """Gelman–Rubin potential scale reduction factor R̂ of each parameter (split chains)."""
        return self._rhat

    @property
    def ess(self) -> np.ndarray | None:
        """Effective sample size of each parameter (all chains after burn-in)."""
        return self._ess

    # -- access ---------------------------------------------------------------------------------
    def _index(self, name: str) -> int:
        if not isinstance(name, str):
            raise ParameterTypeError(f"parameter name {name!r} must be a string")
        try:
            return self._names.index(name)
        except ValueError:
            from pyltpda.fitting._models import suggest

            hint = suggest(name, self._names)
            raise ParameterError(f"no parameter {name!r}{hint} (parameters: "
                                 f"{', '.join(self._names)})") from None

    def __getitem__(self, name: str) -> tuple[float, float | None]:
        """(value, std) of parameter ``name``."""
        i = self._index(name)
        s = self.std
        return float(self._values[i]), (None if s is None else float(s[i]))

    def __len__(self) -> int:
        return len(self._names)

    def as_dict(self) -> dict[str, float]:
        """``{name: value}``."""
        return {n: float(v) for n, v in zip(self._names, self._values, strict=True)}

    def table(self) -> str:
        """A text table of names, values, standard deviations and units (and R̂, ESS for MCMC)."""
        s = self.std
        mcmc = self._rhat is not None and self._ess is not None
        width = max([4, *(len(n) for n in self._names)])
        head = f"{'name':<{width}}  {'value':>13}  {'std':>9}  units"
        if mcmc:
            head = f"{'name':<{width}}  {'value':>13}  {'std':>9}  {'R-hat':>6}  {'ESS':>7}  units"
        lines = [head]
        for i, n in enumerate(self._names):
            std = "" if s is None else f"{s[i]:9.4g}"
            row = f"{n:<{width}}  {self._values[i]:13.8g}  {std:>9}"
            if mcmc:
                assert self._rhat is not None and self._ess is not None
                row += f"  {self._rhat[i]:6.3f}  {self._ess[i]:7.0f}"
            lines.append(f"{row}  {format_unit(self._units[i])}".rstrip())
        if self._chi2 is not None:
            lines.append(f"chi2/dof = {self._chi2:.4g}" + (f"  (dof {self._dof})" if self._dof else ""))
        if self._acceptance is not None:
            lines.append("acceptance = " + ", ".join(f"{a:.2f}" for a in self._acceptance))
        return "\n".join(lines)

    def sample(self, n: int, *, seed: int | None = None) -> np.ndarray:
        """``n`` parameter vectors (n × p): drawn from the MCMC samples after burn-in, else from
        the Gaussian N(values, cov).

        Examples
        --------
        >>> import pyltpda as lt
        >>> p = lt.Pest([1.0], names=["a"], cov=[[4.0]])
        >>> p.sample(20000, seed=1).std().round(1)
        np.float64(2.0)
        """
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise ParameterError(f"n={n!r} must be a positive integer")
        rng = np.random.default_rng(seed)
        chain = self.chain
        if chain is not None and chain.shape[0] > 0:
            return chain[rng.integers(0, chain.shape[0], size=int(n))].copy()
        if self._cov is None:
            raise ParameterError("sample: this Pest has neither a chain nor a covariance")
        return rng.multivariate_normal(self._values, self._cov, size=int(n), method="eigh")

    def plot(self, **kwargs: Any) -> Any:
        """A figure: the corner plot of an MCMC chain (or of the Gaussian approximation), or the
        data with the fitted curve and the residuals for curve fits.

        Keywords: ``kind`` (``"corner"``, ``"trace"`` or ``"fit"``), ``truths`` (values to
        mark), ``bins``, ``filename`` (also save the figure there).

        Examples
        --------
        >>> import pyltpda as lt
        >>> p = lt.Pest([1.0, 2.0], names=["a", "b"], cov=[[1.0, 0.5], [0.5, 2.0]])
        >>> len(p.plot().axes)
        4
        """
        from pyltpda.fitting._plots import plot_pest

        return plot_pest(self, **kwargs)

    # -- state ----------------------------------------------------------------------------------
    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        meta: dict[str, Any] = {
            "name": self.name, "description": self.description, "names": list(self._names),
            "units": [format_unit(x) for x in self._units], "chi2": _json_float(self._chi2),
            "dof": self._dof, "kind": self._method, "burnin": self._burnin,
            "model": _thaw(self._model), "info": _thaw(self._info),
        }
        arrays: dict[str, np.ndarray] = {}
        for key in _ARRAYS:
            value = getattr(self, "_" + key)
            if value is not None:
                arrays[key] = value
        if self._fit is not None:
            arrays.update({f"fit.{k}": v for k, v in self._fit.items()})
        for key, obj in (("data", self._fitdata), ("modelobj", self._modelobj)):
            if obj is not None:
                dmeta, darrays = nest(key, obj)
                meta[key] = dmeta
                arrays.update(darrays)
        return meta, arrays

    @classmethod
    def _from_state(cls, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> Pest:
        try:
            names = meta["names"]
            if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
                raise InvalidObjectError("bad Pest state: names")
            units = meta.get("units")
            if not isinstance(units, list):
                raise InvalidObjectError("bad Pest state: units")
            fit = {k[4:]: v for k, v in arrays.items() if k.startswith("fit.")}
            if any(k.startswith(("data.", "modelobj.")) for k in arrays) and \
                    meta.get("data") is None and meta.get("modelobj") is None:
                raise InvalidObjectError("bad Pest state: nested arrays without their object")
            model = meta.get("model")
            info = meta.get("info") or {}
            if (model is not None and not isinstance(model, dict)) or not isinstance(info, dict):
                raise InvalidObjectError("bad Pest state: model/info")
            dof = meta.get("dof")
            return cls._build(
                names=names, values=arrays["values"], units=[str(x) for x in units],
                cov=arrays.get("cov"), chi2=meta.get("chi2"),
                dof=None if dof is None else int(dof), method=str(meta.get("kind", "")),
                model=model, fit=fit or None,
                fitdata=unnest("data", meta.get("data"), arrays),
                modelobj=unnest("modelobj", meta.get("modelobj"), arrays),
                chains=arrays.get("chains"), loglik=arrays.get("loglik"),
                logpost=arrays.get("logpost"), acceptance=arrays.get("acceptance"),
                burnin=int(meta.get("burnin", 0)), rhat=arrays.get("rhat"), ess=arrays.get("ess"),
                info=info, name=str(meta.get("name", "")),
                description=str(meta.get("description", "")))
        except (KeyError, TypeError, ValueError) as exc:
            raise InvalidObjectError(f"bad Pest state: {exc}") from None

    # -- display --------------------------------------------------------------------------------
    def _summary(self) -> dict[str, Any]:
        s = super()._summary()
        s["method"] = self._method or "-"
        s["parameters"] = ", ".join(self._names)
        s["estimates"] = self.table().replace("\n", "; ")
        return s

    def __repr__(self) -> str:
        s = self.std
        parts = []
        for i, n in enumerate(self._names):
            parts.append(f"{n}={self._values[i]:.6g}" + ("" if s is None else f"±{s[i]:.2g}"))
        return f"<Pest {self._method or 'values'}: {', '.join(parts)}>"


def _thaw(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _thaw(v) for k, v in value.items()}
    if isinstance(value, tuple | list):
        return [_thaw(v) for v in value]
    if isinstance(value, MappingProxyType):
        return {k: _thaw(v) for k, v in value.items()}
    return value


@operation("Pest", category="fitting", script="function:lt.Pest")
def _pest_op(values: Any, names: Sequence[str], *, cov: Any = None, units: Any = None,
             chi2: float | None = None, dof: int | None = None, name: str = "",
             description: str = "") -> Pest:
    """A Pest from given values (and optionally covariance, units, χ², dof).

    Parameters
    ----------
    values : array_like
        Parameter values.
    names : sequence of str
        Parameter names.
    cov : array_like, optional
        Covariance matrix.
    units : sequence, optional
        Units of each parameter.
    chi2 : float, optional
        χ² per degree of freedom.
    dof : int, optional
        Degrees of freedom.
    name, description : str
        Name and description of the result.

    Examples
    --------
    >>> import pyltpda as lt
    >>> lt.Pest([3.0], names=["k"]).values
    array([3.])
    """
    if isinstance(names, str):
        raise ParameterTypeError(f"names={names!r} must be a list of strings")
    vals = np.asarray(values, dtype=np.float64).reshape(-1)
    if not np.all(np.isfinite(vals)):
        raise ParameterError("values must be finite")
    covm = None
    if cov is not None:
        covm = np.asarray(cov, dtype=np.float64)
        if covm.shape != (vals.size, vals.size) or not np.all(np.isfinite(covm)):
            raise ParameterError(f"cov must be a finite {vals.size}×{vals.size} matrix")
        if not np.allclose(covm, covm.T, rtol=1e-10, atol=0.0):
            raise ParameterError("cov must be symmetric")
    if chi2 is not None:
        chi2 = as_float(chi2, "chi2", minimum=0.0, opname="Pest")
    if dof is not None:
        dof = as_int(dof, "dof", minimum=0, opname="Pest")
    if units is not None:
        if isinstance(units, str) or not isinstance(units, Sequence) or len(units) != vals.size:
            raise ParameterTypeError(f"Pest: units={units!r} must be a sequence of {vals.size} units "
                                     "(one per parameter)")
        units = [as_unit(x, "units") for x in units]
    return Pest._build(names=list(names), values=vals, units=units, cov=covm, chi2=chi2, dof=dof,
                       method="", name=name, description=description)


@operation("pest_to_model", category="fitting", methods=(Pest,), method_name="to_model")
def to_model(pest: Pest) -> LTPDAObject:
    """The fitted model: the model with the estimated values set, or the fitted curve.

    A state-space model comes back with its parameters set to the estimates
    (:meth:`SSM.set_parameters`); for a curve fit (expression, registered
    function, polynomial, line, linear combination) the result is the fitted
    curve on the data's axis: a series of the data's type.

    Parameters
    ----------
    pest : Pest
        A fit result.

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries([1.0, 3.0, 5.0, 7.0], fs=1.0, yunits="m")
    >>> ts.polyfit(1).to_model().y
    array([1., 3., 5., 7.])
    """
    if pest._modelobj is not None:
        from pyltpda.history.registry import get_operation

        values = pest.as_dict()
        return get_operation("ssm_set_parameters").func(pest._modelobj, **values)
    if pest._fitdata is not None and pest._fit is not None and "yfit" in pest._fit:
        data = pest._fitdata
        return data._replace(y=pest._fit["yfit"], dy=None, name=f"fit({data.name})")
    raise ParameterError(f"to_model: this Pest ({pest.method or 'values'}) has no model to evaluate")
