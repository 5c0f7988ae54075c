"""Coloured noise generators (recorded, seeded operations).

* :func:`from_pzmodel` — Franklin's generator for a rational model (exact
  stationary start, continuable bit for bit);
* :func:`noisegen1d` / :func:`noisegen1d_white` / :func:`noisegen1d_filter` —
  noise with a PSD given as a FrequencySeries or a model, through a fitted
  minimum-phase filter with a stationary initial state;
* :func:`noisegen2d` / :func:`noisegen` — two or N cross-correlated channels
  from a cross-spectral matrix.

Level convention (the project's): white noise of variance σ² at fs has the
one-sided PSD 2σ²/fs; a generated series' one-sided PSD is the model's.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from astropy.time import Time

from pyltpda import validation
from pyltpda.errors import ParameterError, ParameterTypeError
from pyltpda.filters.bank import FilterBank
from pyltpda.fitting.vectfit import sections
from pyltpda.history.registry import operation
from pyltpda.models.base import TransferModel
from pyltpda.noise import _franklin, _models
from pyltpda.objects.timeseries import TimeSeries, as_time
from pyltpda.units import DIMENSIONLESS
from pyltpda.validation import as_bool, as_float, as_int

__all__ = ["from_pzmodel", "noisegen", "noisegen1d", "noisegen1d_filter", "noisegen1d_white", "noisegen2d"]


def _check_name(name: Any, opname: str) -> str:
    if not isinstance(name, str):
        raise ParameterTypeError(f"{opname}: name={name!r} must be a str")
    return name


def _check_seed(seed: Any, opname: str) -> int:
    return as_int(seed, "seed", minimum=0, opname=opname)


def _check_order_args(min_order: Any, max_order: Any, fittol: Any, opname: str) -> tuple[int, int, float]:
    lo = as_int(min_order, "min_order", minimum=1, maximum=60, opname=opname)
    hi = as_int(max_order, "max_order", minimum=1, maximum=60, opname=opname)
    if hi < lo:
        raise ParameterError(f"{opname}: max_order={max_order!r} must be >= min_order={min_order!r}")
    tol = as_float(fittol, "fittol", minimum=0, low="exclusive", opname=opname)
    return lo, hi, tol


# -- Franklin ---------------------------------------------------------------------------------------------

def _franklin_zpk(model: Any, opname: str) -> tuple[np.ndarray, np.ndarray, float]:
    if not isinstance(model, TransferModel):
        raise ParameterTypeError(f"{opname}: model is a {type(model).__name__}; give a PZModel or Rational")
    z, p, k = model.zpk()
    if len(p) <= len(z):
        raise ParameterError(f"{opname}: model has {len(z)} zeros and {len(p)} poles: the Franklin generator needs more "
                             "poles than zeros (a process of finite variance)")
    bad = p[p.real >= 0]
    if bad.size:
        raise ParameterError(f"{opname}: model has a pole at s={complex(bad[0]):.6g} rad/s (f={abs(bad[0]) / (2 * np.pi):.6g} "
                             "Hz) outside the open left half plane: the process would not be stationary")
    if k == 0 or not np.isfinite(k):
        raise ParameterError(f"{opname}: model has gain k={k!r}; it must be finite and non-zero")
    return z, p, float(k)


def _continuation(state: Any, n: int) -> tuple[np.ndarray, int, Time | None, float]:
    if not isinstance(state, Mapping) or "y" not in state or "sample" not in state:
        raise ParameterError("from_pzmodel: state must be the procinfo['state'] of an earlier series "
                             "(a dict with 'y' and 'sample')")
    y = np.asarray(state["y"], dtype=float).reshape(-1)
    if y.size != n or not np.all(np.isfinite(y)):
        raise ParameterError(f"from_pzmodel: state['y'] has {y.size} values but the model's generator has {n} states")
    sample = state["sample"]
    if isinstance(sample, bool) or not isinstance(sample, int | np.integer) or sample < 0:
        raise ParameterError(f"from_pzmodel: state['sample']={sample!r} must be a non-negative integer")
    t0 = state.get("t0")
    return y, int(sample), (as_time(t0, "state['t0']") if t0 is not None else None), float(state.get("toffset", 0.0))


@operation("from_pzmodel", category="noise", constructor_of=TimeSeries, random=True)
def from_pzmodel(model: Any, *, fs: float, nsecs: float, seed: int | None = None, t0: Any = None,
                 state: Any = None, name: str = "") -> TimeSeries:
    """Stationary coloured noise from a pole-zero model (Franklin's method), from its first sample.

    The model H (a PZModel or Rational with more poles than zeros, all poles
    stable) shapes continuous white noise; the series' one-sided PSD is
    |H(f)|² in the model's units²/Hz (for a model in units U, or U Hz^-1/2,
    the series is in U), aliased like any sampled process:
    Σₖ |H(f + k fs)|², which is |H(f)|² wherever H has fallen off well
    before fs/2.  The variance of every sample is ∫₀^∞ |H|² df
    (``procinfo["variance"]``).

    The state covariance is solved exactly (Lyapunov equations: no warm-up,
    no transient) and the samples are drawn, one normal number each, through
    the innovations form of the sampled model, whose output has exactly the
    law of LTPDA's recursion ``yᵢ = E yᵢ₋₁ + T_prop rᵢ, x = a·y``
    (:mod:`pyltpda.noise._franklin` gives the derivation).

    Parameters
    ----------
    model : PZModel or Rational
        The shaping model; its delay is irrelevant to the PSD and ignored.
    fs : float
        Sampling frequency (Hz).
    nsecs : float
        Length (s); ``nsecs × fs`` must be a whole number of samples.
    seed : int, optional
        Names the random stream (drawn and recorded when None).
    t0 : time, optional
        Start time (default LTPDA's 1970-01-01; with ``state``, where the
        previous series ended).
    state : dict, optional
        ``procinfo["state"]`` of an earlier series of the same model and fs:
        the new series continues it.  With the same ``seed`` the two
        together are bit for bit the series one call of the total length
        gives.
    name : str
        Name of the result (default ``"from_pzmodel(<model name>)"``).

    Returns
    -------
    TimeSeries
        ``procinfo``: ``state`` (to continue), ``seed``, ``variance``, and
        LTPDA's matrices ``E`` (expm(A/fs)), ``T_init``, ``T_prop``, ``a``.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> m = lt.PZModel(gain=1e-9, poles=[0.01, (0.5, 2.0)], ounits="m")
    >>> a = lt.TimeSeries.from_pzmodel(m, fs=10, nsecs=100, seed=3)
    >>> b = lt.TimeSeries.from_pzmodel(m, fs=10, nsecs=100, seed=3, state=a.procinfo["state"])
    >>> ab = lt.TimeSeries.from_pzmodel(m, fs=10, nsecs=200, seed=3)
    >>> bool(np.array_equal(np.concatenate([a.y, b.y]), ab.y)), a.yunits
    (True, Unit("m"))
    """
    op = "from_pzmodel"
    _check_name(name, op)
    z, p, k = _franklin_zpk(model, op)
    fs_v = _models.check_fs(fs, op)
    n = _models.check_length(fs_v, nsecs, op)
    seed_v = _check_seed(seed, op)
    d = _franklin.design(z, p, k, fs_v)
    system = d["system"]
    toffset = 0.0
    if state is None:
        s0, start, t_start = None, 0, None
    else:
        s0, start, t_start, toffset = _continuation(state, system.nstates)
    if t0 is not None:
        t_start, toffset = as_time(t0), 0.0
    y, sf = system.generate(seed_v, n, start=start, state=s0)
    y = y[:, 0]
    start_time = as_time(t_start) if t_start is not None else as_time(None)
    sf.flags.writeable = False
    info = {"state": {"y": sf, "sample": start + n, "t0": start_time, "toffset": toffset + n / fs_v},
            "seed": seed_v, "variance": d["variance"], "E": d["E"], "T_init": d["T_init"],
            "T_prop": d["T_prop"], "a": d["C"][0]}
    units = _models.series_unit(model.units, psd=False)
    return TimeSeries._build(y, fs=fs_v, t0=start_time, toffset=toffset, yunits=units,
                             name=name or f"from_pzmodel({model.name})", procinfo=info, copy=False)


# -- noisegen1d -------------------------------------------------------------------------------------------

def _design1d(model: Any, fs: float, nsecs: float | None, extrapolate: Any, min_order: Any, max_order: Any,
              fittol: Any, opname: str) -> tuple[_models.Spectrum, dict[str, Any]]:
    spec = _models.spectrum(model, "model")
    lo, hi, tol = _check_order_args(min_order, max_order, fittol, opname)
    _models.check_coverage(spec, fs, nsecs, as_bool(extrapolate, "extrapolate", opname=opname))
    return spec, _models.design([[spec]], fs, f_low=spec.f_low(fs), min_order=lo, max_order=hi, fittol=tol)


def _series_units(spec: _models.Spectrum) -> Any:
    return _models.series_unit(spec.unit, psd=spec.f is not None)


def _filter_info(d: dict[str, Any], fs: float) -> dict[str, Any]:
    c = d["columns"][0]
    secs = sections(c["residues"][0], c["poles"], float(c["direct"][0]), fs, "", "")
    return {"sos": np.vstack([s.sos for s in secs]), "poles": np.asarray(c["poles"]),
            "residues": np.asarray(c["residues"][0]), "direct": float(c["direct"][0]), "order": int(c["order"]),
            "fit_relerr": float(c["relerr"]), "max_error": d["max_error"], "rms_error": d["rms_error"],
            "nfft": int(d["nfft"]), "reflected_zeros": int(d["reflected_zeros"])}


@operation("noisegen1d_filter", category="noise", script="function:lt.noisegen1d_filter")
def noisegen1d_filter(model: Any, *, fs: float, min_order: int = 1, max_order: int = 30, fittol: float = 1e-4,
                      extrapolate: bool = False, name: str = "") -> FilterBank:
    """The minimum-phase filter that colours unit-variance white noise to a PSD model.

    Its response is H with (2/fs)·|H(f)|² = PSD(f), i.e. |H| = √(PSD·fs/2):
    the minimum-phase factor of the PSD (real cepstrum on a uniform grid fine
    enough for the model's lowest feature), fitted in the z-domain by vector
    fitting with stable poles at increasing orders until the relative rms
    error is <= ``fittol``; zeros the fit puts outside the unit circle are
    reflected inside (an all-pass: |H| is unchanged) and the residues refitted
    with the poles fixed.  A parallel FilterBank of first/second-order MIIRs.

    Parameters
    ----------
    model : FrequencySeries or transfer-function model
        One-sided PSD (units²/Hz; interpolated in log-log, held constant
        outside its band) or a model whose |·|² is the PSD.
    fs : float
        Sampling frequency (Hz) of the filter.
    min_order, max_order : int
        Range of the number of poles tried.
    fittol : float
        Target relative rms error of the fitted response.
    extrapolate : bool
        Allow a FrequencySeries model that stops short of fs/2.
    name : str
        Name of the filter.

    Returns
    -------
    FilterBank
        ``procinfo``: ``order``, ``fit_relerr``, ``max_error`` and
        ``rms_error`` (of (2/fs)|H|²/PSD − 1 over the fitted bins), ``poles``,
        ``residues``, ``direct``, ``nfft``, ``reflected_zeros``.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> psd = lt.PZModel(gain=1e-6, poles=[0.1], ounits="m")    # |H|^2 is the PSD
    >>> h = lt.noisegen1d_filter(psd, fs=10.0)
    >>> f = np.array([0.01, 0.1, 1.0])
    >>> ratio = np.abs(h.resp(f).y) ** 2 * 2 / 10.0 / np.abs(psd.resp(f).y) ** 2
    >>> bool(np.allclose(ratio, 1, rtol=1e-2)), h.procinfo["max_error"] < 1e-2
    (True, True)
    """
    _check_name(name, "noisegen1d_filter")
    fs_v = _models.check_fs(fs, "noisegen1d_filter")
    spec, d = _design1d(model, fs_v, None, extrapolate, min_order, max_order, fittol, "noisegen1d_filter")
    info = _filter_info(d, fs_v)
    c = d["columns"][0]
    units = _series_units(spec)
    secs = sections(c["residues"][0], c["poles"], float(c["direct"][0]), fs_v, "", units)
    return FilterBank._build(filters=secs, mode="parallel",
                             name=name or f"noisegen1d_filter({getattr(model, 'name', '')})")._replace(procinfo=info)


@operation("noisegen1d", category="noise", script="function:lt.noisegen1d", random=True)
def noisegen1d(model: Any, *, fs: float, nsecs: float, seed: int | None = None, t0: Any = None,
               extrapolate: bool = False, min_order: int = 1, max_order: int = 30, fittol: float = 1e-4,
               name: str = "") -> TimeSeries:
    """Stationary noise with a given one-sided PSD, from its first sample (LTPDA's noisegen1D).

    Unit-variance white noise is coloured by :func:`noisegen1d_filter`'s
    filter realised in modal state-space form, started from a state drawn
    from its stationary distribution: no start-up transient.  The series'
    one-sided PSD is the model's within the fit error
    (``procinfo["max_error"]``).

    Parameters
    ----------
    model : FrequencySeries or transfer-function model
        One-sided PSD (units²/Hz) or a model whose |·|² is the PSD; it must
        cover 1/nsecs … fs/2 (or 0 … fs/2).
    fs : float
        Sampling frequency (Hz).
    nsecs : float
        Length (s).
    seed : int, optional
        Seed of the white noise and the initial state (drawn and recorded when None).
    t0 : time, optional
        Start time.
    extrapolate : bool
        Allow a FrequencySeries model that does not cover 1/nsecs … fs/2
        (its end values are held).
    min_order, max_order, fittol
        Filter fit controls (see :func:`noisegen1d_filter`).
    name : str
        Name of the result.

    Returns
    -------
    TimeSeries
        In the PSD's units^(1/2) (or the model's units); ``procinfo``: the
        filter (``sos`` of the parallel sections, ``poles``, ``residues``,
        ``direct``), its fit quality (``order``, ``fit_relerr``,
        ``max_error``, ``rms_error``) and ``seed``.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> f = np.linspace(0, 5, 501)
    >>> model = lt.FrequencySeries(1e-4 / (1 + (f / 0.2) ** 2), f=f, yunits="m^2 Hz^-1")
    >>> x = lt.noisegen1d(model, fs=10, nsecs=1000, seed=1)
    >>> x.yunits, len(x)
    (Unit("m"), 10000)
    """
    op = "noisegen1d"
    _check_name(name, op)
    fs_v = _models.check_fs(fs, op)
    n = _models.check_length(fs_v, nsecs, op)
    seed_v = _check_seed(seed, op)
    spec, d = _design1d(model, fs_v, n / fs_v, extrapolate, min_order, max_order, fittol, op)
    y, _ = d["system"].generate(seed_v, n)
    info = _filter_info(d, fs_v)
    info["seed"] = seed_v
    return TimeSeries._build(y[:, 0], fs=fs_v, t0=t0, yunits=_series_units(spec),
                             name=name or f"noisegen1d({getattr(model, 'name', '')})", procinfo=info, copy=False)


@operation("noisegen1d_white", category="noise", methods=(TimeSeries,), method_name="noisegen1d", random=True)
def noisegen1d_white(white: TimeSeries, model: Any, *, seed: int | None = None, extrapolate: bool = False,
                     min_order: int = 1, max_order: int = 30, fittol: float = 1e-4) -> TimeSeries:
    """Colour a given white series to a PSD model: ``white.noisegen1d(model)``.

    ``white`` should be unit-variance white noise (its one-sided PSD 2/fs);
    the result then has the model's PSD.  The filter is
    :func:`noisegen1d_filter`'s; its initial state is drawn from the
    stationary distribution (the only random numbers used; ``seed``), so the
    output has no start-up transient.

    Parameters
    ----------
    white : TimeSeries
        Evenly sampled, real; dimensionless (or in any units, which multiply
        the model's).
    model : FrequencySeries or transfer-function model
        One-sided PSD, as for :func:`noisegen1d`.
    seed : int, optional
        Seed of the initial state.
    extrapolate, min_order, max_order, fittol
        As for :func:`noisegen1d`.

    Returns
    -------
    TimeSeries
        The coloured series, same times as ``white``; ``procinfo`` as for
        :func:`noisegen1d` plus ``state`` (the final filter state).

    Examples
    --------
    >>> import pyltpda as lt
    >>> w = lt.TimeSeries.randn(fs=10, nsecs=100, seed=2)
    >>> x = w.noisegen1d(lt.PZModel(gain=1e-3, poles=[0.5], ounits="V"), seed=1)
    >>> x.yunits, len(x)
    (Unit("V"), 1000)
    """
    op = "noisegen1d_white"
    validation.evenly_sampled(white, op, "white")
    if white.is_complex:
        raise ParameterError(f"{op}: white={white.name!r} must be real")
    validation.finite_data(white, op, "white")
    x = np.asarray(white.y, dtype=float)
    seed_v = _check_seed(seed, op)
    fs_v = float(white.fs)  # type: ignore[arg-type]  # evenly sampled
    spec, d = _design1d(model, fs_v, len(white) / fs_v, extrapolate, min_order, max_order, fittol, op)
    system = d["system"]
    y, sf = system.apply(x[:, None], system.initial_state(seed_v))
    info = _filter_info(d, fs_v)
    sf.flags.writeable = False
    info.update(seed=seed_v, state=sf)
    units = _series_units(spec)
    if white.yunits != DIMENSIONLESS:
        units = units * white.yunits
    return TimeSeries._build(y[:, 0], fs=fs_v, t0=white.t0, toffset=white.toffset, yunits=units,
                             name=f"noisegen1d({white.name})", procinfo=info, copy=False)


# -- several channels -------------------------------------------------------------------------------------

def _design_nd(csd: Any, fs: float, nsecs: float | None, extrapolate: Any, min_order: Any, max_order: Any,
               fittol: Any, where: str, opname: str, labels: dict[tuple[int, int], str] | None = None
               ) -> tuple[list[list[Any]], dict[str, Any]]:
    specs = _models.spectrum_matrix(csd, where, labels)
    lo, hi, tol = _check_order_args(min_order, max_order, fittol, opname)
    ext = as_bool(extrapolate, "extrapolate", opname=opname)
    for row in specs:
        for s in row:
            if s is not None:
                _models.check_coverage(s, fs, nsecs, ext)
    _models.check_psd_matrix(specs, where)
    f_low = min(s.f_low(fs) for row in specs for s in row if s is not None)
    return specs, _models.design(specs, fs, f_low=f_low, min_order=lo, max_order=hi, fittol=tol)


@operation("noisegen", category="noise", script="function:lt.noisegen", random=True)
def noisegen(csd: Any, *, fs: float, nsecs: float, seed: int | None = None, t0: Any = None,
             extrapolate: bool = False, min_order: int = 1, max_order: int = 30, fittol: float = 1e-4,
             names: Any = None) -> tuple[TimeSeries, ...]:
    """N stationary, cross-correlated series with a given cross-spectral matrix.

    ``csd[i][i]`` are one-sided PSDs (FrequencySeries or models, as for
    :func:`noisegen1d`); ``csd[i][j]`` (i < j) are one-sided cross-spectra in
    pyltpda's :func:`~pyltpda.cpsd` convention, ``cpsd(x_i, x_j) =
    2⟨conj(X_i)·X_j⟩/(fs Σw²)`` (scipy's), as complex FrequencySeries; the
    entries below the diagonal are ignored (Hermitian) and a missing cross
    term (None) means uncorrelated.  The matrix must be positive
    semi-definite at every model frequency.

    Method: the minimum-phase spectral factor ψ (ψψᴴ = matrix·fs/2, Wilson's
    algorithm on a uniform grid), each column fitted by vector fitting with
    common stable poles, realised as one state-space model driven by N
    independent unit-variance white noises and started from its stationary
    distribution (no transient).

    Parameters
    ----------
    csd : N×N nested list
        The cross-spectral matrix (see above).
    fs : float
        Sampling frequency (Hz).
    nsecs : float
        Length (s).
    seed : int, optional
        Seed (drawn and recorded when None).
    t0 : time, optional
        Start time.
    extrapolate : bool
        Allow FrequencySeries that do not cover 1/nsecs … fs/2.
    min_order, max_order, fittol
        Fit controls per column (see :func:`noisegen1d_filter`).
    names : list of str, optional
        Names of the series.

    Returns
    -------
    tuple of TimeSeries
        One per channel; ``procinfo``: ``orders``, ``max_error`` (of the
        realised matrix relative to √(S_ii S_jj)), ``seed``.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> f = np.linspace(0, 5, 201)
    >>> s = lt.FrequencySeries(np.full(f.size, 2e-2), f=f, yunits="V^2 Hz^-1")
    >>> c = lt.FrequencySeries(np.full(f.size, 1e-2 + 0j), f=f, yunits="V^2 Hz^-1")
    >>> a, b = lt.noisegen([[s, c], [None, s]], fs=10, nsecs=100, seed=4)
    >>> a.yunits, len(b)
    (Unit("V"), 1000)
    """
    return _noisegen(csd, fs, nsecs, seed, t0, extrapolate, min_order, max_order, fittol, names, "noisegen")


def _noisegen(csd: Any, fs: Any, nsecs: Any, seed: Any, t0: Any, extrapolate: Any, min_order: Any,
              max_order: Any, fittol: Any, names: Any, op: str,
              labels: dict[tuple[int, int], str] | None = None) -> tuple[TimeSeries, ...]:
    fs_v = _models.check_fs(fs, op)
    nch = len(csd) if isinstance(csd, list | tuple) else 1
    n = _models.check_length(fs_v, nsecs, op, nch)
    seed_v = _check_seed(seed, op)
    if names is not None and (isinstance(names, str) or not isinstance(names, list | tuple)
                              or len(names) != nch or not all(isinstance(x, str) for x in names)):
        raise ParameterError(f"{op}: names={names!r} must be a list of {nch} names")
    specs, d = _design_nd(csd, fs_v, n / fs_v, extrapolate, min_order, max_order, fittol, "csd", op, labels)
    y, _ = d["system"].generate(seed_v, n)
    info = {"orders": d["orders"], "max_error": d["max_error"], "rms_error": d["rms_error"],
            "nfft": int(d["nfft"]), "factor_iterations": int(d["factor_iterations"]), "seed": seed_v}
    out = []
    for i in range(nch):
        spec = specs[i][i]
        nm = names[i] if names is not None else f"{op}[{i}]"
        out.append(TimeSeries._build(np.ascontiguousarray(y[:, i]), fs=fs_v, t0=t0, yunits=_series_units(spec),
                                     name=str(nm), procinfo=info, copy=False))
    return tuple(out)


@operation("noisegen2d", category="noise", script="function:lt.noisegen2d", random=True)
def noisegen2d(psd11: Any, csd12: Any, psd22: Any, *, fs: float, nsecs: float, seed: int | None = None,
               t0: Any = None, extrapolate: bool = False, min_order: int = 1, max_order: int = 30,
               fittol: float = 1e-4) -> tuple[TimeSeries, TimeSeries]:
    """Two stationary cross-correlated series (LTPDA's noisegen2D): :func:`noisegen` with N = 2.

    Parameters
    ----------
    psd11, psd22 : FrequencySeries or transfer-function model
        One-sided PSDs of the two series.
    csd12 : FrequencySeries
        One-sided cross-spectrum ``cpsd(x1, x2)`` = 2⟨conj(X1)·X2⟩/(fs Σw²)
        (pyltpda's and scipy's convention), complex.
    fs : float
        Sampling frequency (Hz).
    nsecs : float
        Length (s).
    seed : int, optional
        Seed (drawn and recorded when None).
    t0 : time, optional
        Start time.
    extrapolate, min_order, max_order, fittol
        As for :func:`noisegen`.

    Returns
    -------
    (TimeSeries, TimeSeries)

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> f = np.linspace(0, 5, 201)
    >>> s = lt.FrequencySeries(np.full(f.size, 0.2), f=f)
    >>> c = lt.FrequencySeries(0.1 * np.exp(-1j * np.pi * f / 5), f=f)   # a 1-sample delay
    >>> x1, x2 = lt.noisegen2d(s, c, s, fs=10, nsecs=50, seed=1)
    >>> len(x1), len(x2)
    (500, 500)
    """
    out = _noisegen([[psd11, csd12], [None, psd22]], fs, nsecs, seed, t0, extrapolate, min_order, max_order,
                    fittol, None, "noisegen2d", {(0, 0): "psd11", (0, 1): "csd12", (1, 1): "psd22"})
    return out[0], out[1]
