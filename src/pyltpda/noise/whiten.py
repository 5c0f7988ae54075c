"""Whitening filters and whitening (recorded operations).

* :func:`build_whitener1d` — the stable, causal, minimum-phase filter
  1/√(PSD·fs/2) of a PSD model (LTPDA's buildWhitener1D);
* :func:`whiten1d` — whiten a series with a given or an estimated model;
* :func:`whiten2d` — whiten and decorrelate two channels;
* :func:`firwhiten` — an FIR whitener from a smoothed ASD (for data with lines).

Whitened data are unit-variance white noise (one-sided PSD 2/fs),
dimensionless.  :func:`whiten1d` and :func:`whiten2d` start without a
transient: the first samples come from the Kalman predictor of the noise
model started from its stationary distribution (the normalised innovations,
white from the first sample), which becomes the inverse filter once it has
converged.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import signal

from pyltpda import validation
from pyltpda.errors import ParameterError
from pyltpda.filters.bank import FilterBank
from pyltpda.filters.mfir import MFIR
from pyltpda.fitting.vectfit import sections
from pyltpda.history.registry import get_operation, operation
from pyltpda.models.rational import ParFrac
from pyltpda.noise import _factor, _models
from pyltpda.noise._design import inverse_parts
from pyltpda.noise.generate import _check_name, _check_order_args, _design1d, _design_nd
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.units import DIMENSIONLESS
from pyltpda.validation import as_bool, as_int, one_of

__all__ = ["build_whitener1d", "firwhiten", "whiten1d", "whiten2d"]

ESTIMATORS = ("lpsd", "welch")
INITIAL = ("stationary", "zero")


def _check_ts(ts: Any, where: str, opname: str) -> tuple[np.ndarray, float]:
    """The data of an evenly sampled, real, finite series of >= 16 samples, and its fs."""
    validation.evenly_sampled(ts, opname, where)
    if ts.is_complex:
        raise ParameterError(f"{opname}: {where}={ts.name!r} must be real")
    validation.finite_data(ts, opname, where)
    x = np.asarray(ts.y, dtype=float)
    if x.size < 16:
        raise ParameterError(f"{opname}: {where}={ts.name!r} has {x.size} samples; whitening needs at least 16")
    return x, float(ts.fs)


def _positive(spec: _models.Spectrum, fs: float) -> None:
    if spec.f is not None and spec.y is not None:
        keep = spec.f <= fs / 2
        if np.any(spec.y[keep] <= 0):
            i = int(np.flatnonzero(spec.y[keep] <= 0)[0])
            raise ParameterError(f"{spec.where} is zero at f={spec.f[keep][i]:.6g} Hz: the whitener would be "
                                 "infinite there")


def _whitener_bank(d: dict[str, Any], fs: float, iunits: Any, name: str) -> FilterBank:
    c = d["columns"][0]
    inv = inverse_parts(c["poles"], c["residues"][0], float(c["direct"][0]), d["f_fit"], fs)
    secs = sections(inv["residues"], inv["poles"], float(inv["direct"]), fs, iunits, "")
    info = {"order": len(inv["poles"]), "max_error": max(inv["max_error"], d["max_error"] / 2),
            "inverse_error": inv["max_error"], "model_fit_error": d["max_error"],
            "poles": np.asarray(inv["poles"]), "residues": np.asarray(inv["residues"]),
            "direct": float(inv["direct"]), "nfft": int(d["nfft"])}
    return FilterBank._build(filters=secs, mode="parallel", name=name)._replace(procinfo=info)


@operation("build_whitener1d", category="noise", script="function:lt.build_whitener1d")
def build_whitener1d(model: Any, *, fs: float, min_order: int = 1, max_order: int = 30, fittol: float = 1e-4,
                     extrapolate: bool = False, name: str = "") -> FilterBank:
    """A stable, causal whitening filter W with |W| = 1/√(PSD·fs/2) (LTPDA's buildWhitener1D).

    W is the exact inverse of :func:`noisegen1d_filter`'s minimum-phase
    filter H (its poles are H's zeros, all inside the unit circle; its
    residues are refitted with those poles fixed), so data with the model's
    PSD come out as unit-variance white noise (one-sided PSD 2/fs).  The
    stated tolerance: ``procinfo["max_error"]`` bounds
    | |W|·√(PSD·fs/2) − 1 | over the fitted bins (half the PSD fit error plus
    the inversion's error).

    Parameters
    ----------
    model : FrequencySeries or transfer-function model
        One-sided PSD (units²/Hz) or a model whose |·|² is the PSD; positive
        on 0 … fs/2.
    fs : float
        Sampling frequency (Hz).
    min_order, max_order, fittol
        Fit controls (see :func:`noisegen1d_filter`).
    extrapolate : bool
        Allow a FrequencySeries model that stops short of fs/2.
    name : str
        Name of the filter.

    Returns
    -------
    FilterBank
        Parallel sections from the data's units to dimensionless;
        ``procinfo``: ``max_error``, ``order``, ``poles``, ``residues``,
        ``direct``.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> m = lt.PZModel(gain=1e-6, poles=[0.1], zeros=[1.0], ounits="m")
    >>> w = lt.build_whitener1d(m, fs=10.0)
    >>> f = np.array([0.01, 0.3, 3.0])
    >>> g = np.abs(w.resp(f).y) * np.abs(m.resp(f).y) * np.sqrt(10.0 / 2)
    >>> bool(np.allclose(g, 1, atol=w.procinfo["max_error"])), w.iunits
    (True, Unit("m"))
    """
    _check_name(name, "build_whitener1d")
    fs_v = _models.check_fs(fs, "build_whitener1d")
    spec, d = _design1d(model, fs_v, None, extrapolate, min_order, max_order, fittol, "build_whitener1d")
    _positive(spec, fs_v)
    units = _models.series_unit(spec.unit, psd=spec.f is not None)
    return _whitener_bank(d, fs_v, units, name or f"build_whitener1d({getattr(model, 'name', '')})")


def _estimate_model(ts: TimeSeries, fs: float, estimator: str, navs: int, max_order: int) -> tuple[ParFrac, dict[str, Any]]:
    """A smooth PSD model of the data: the estimated ASD's minimum-phase form fitted in s at low order."""
    if estimator == "lpsd":
        est = get_operation("lpsd").func(ts, jdes=150)
        rel = 1.0 / np.sqrt(np.asarray(est.navs, dtype=float))
    else:
        est = get_operation("psd").func(ts, navs=navs)
        rel = np.full(len(est), 1.0 / np.sqrt(max(navs, 1)))
    f = np.asarray(est.f, dtype=float)
    S = np.asarray(est.y, dtype=float)
    keep = (f > 0) & (S > 0)
    f, S, rel = f[keep], S[keep], rel[keep]
    # minimum phase of the (interpolated) estimate on a uniform grid
    spec = _models.Spectrum("auto", "estimate", f=f, y=S, unit=est.yunits)
    nfft = _factor.grid_size(fs, float(f[0]), oversample=2.0, max_nfft=1 << 20)
    grid = np.arange(nfft // 2 + 1) * (fs / nfft)
    Hmin = _factor.minphase(np.sqrt(spec.values(grid)))
    h = np.interp(f, grid, Hmin.real) + 1j * np.interp(f, grid, Hmin.imag)
    dy = np.abs(h) * rel / 2
    target = FrequencySeries._build(h, f=f, dy=dy)
    fit = get_operation("sdomain_fit").func(target, min_order=1, max_order=max_order, weights="auto", fittol=1e-6,
                                  msevartol=1e-4, chi2tol=None, n_iter=30)
    # |fit|^2 is the smoothed PSD; in the data's units (|.|^2 read as units^2/Hz)
    model = ParFrac._build(residues=fit.residues, poles=fit.poles, direct=fit.direct, delay=0.0, iunits="",
                           ounits=ts.yunits, name=f"psd_model({ts.name})")
    return model, {"estimator": estimator, "model_order": int(fit.procinfo["order"]),
                   "model_chi2_dof": float(fit.procinfo.get("chi2_dof", np.nan)),
                   "model_poles": np.asarray(fit.poles), "model_residues": np.asarray(fit.residues),
                   "model_direct": np.asarray(fit.direct)}


@operation("whiten1d", category="noise", methods=(TimeSeries,))
def whiten1d(ts: TimeSeries, model: Any = None, *, estimator: str = "lpsd", navs: int = 16,
             model_order: int = 12, min_order: int = 1, max_order: int = 30, fittol: float = 1e-4,
             extrapolate: bool = False, initial: str = "stationary") -> TimeSeries:
    """Whiten a series: unit-variance white noise if its PSD is the model (LTPDA's whiten1D).

    With a model, the whitener is :func:`build_whitener1d`'s.  Without, the
    PSD is estimated from the data (``estimator="lpsd"``, or ``"welch"`` with
    ``navs`` averages) and smoothed by a low-order s-domain fit of the
    estimated ASD in minimum-phase form (:func:`pyltpda.sdomain_fit`, orders
    up to ``model_order``, weighted by the estimate's uncertainty), whose
    |·|² is then the model.

    With ``initial="stationary"`` (default) there is no start-up transient:
    the output is the normalised innovation sequence of the noise model's
    Kalman predictor started from its stationary distribution, which
    becomes the inverse filter once it has converged (``procinfo
    ["transient_samples"]``).  ``initial="zero"`` filters from rest, as
    LTPDA did.

    Parameters
    ----------
    ts : TimeSeries
        Evenly sampled, real, finite data.
    model : FrequencySeries or transfer-function model, optional
        One-sided PSD model of the data (units²/Hz of the data's units).
    estimator : {"lpsd", "welch"}
        PSD estimator without a model.
    navs : int
        Averages of the Welch estimate.
    model_order : int
        Highest order of the s-domain fit of the estimate.
    min_order, max_order, fittol
        Filter fit controls (see :func:`noisegen1d_filter`).
    extrapolate : bool
        Allow a FrequencySeries model that does not reach fs/2.
    initial : {"stationary", "zero"}
        Start of the whitening (see above).

    Returns
    -------
    TimeSeries
        Dimensionless; ``procinfo``: the whitener (``poles``, ``residues``,
        ``direct``, ``order``, ``max_error``), ``transient_samples`` and,
        when estimated, the smoothed model (``model_poles``, ...).

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> m = lt.PZModel(gain=1e-6, poles=[0.05], zeros=[1.0], ounits="m")
    >>> x = lt.noisegen1d(m, fs=10, nsecs=2000, seed=5)
    >>> w = x.whiten1d(m)
    >>> w.yunits, bool(abs(np.var(w.y) - 1) < 0.05)
    (Unit(dimensionless), True)
    """
    op = "whiten1d"
    x, fs = _check_ts(ts, "ts", op)
    initial = one_of(initial, "initial", INITIAL, opname=op)
    estimator = one_of(estimator, "estimator", ESTIMATORS, opname=op)
    navs = as_int(navs, "navs", minimum=1, opname=op)
    model_order = as_int(model_order, "model_order", minimum=1, maximum=60, opname=op)
    _check_order_args(min_order, max_order, fittol, op)
    as_bool(extrapolate, "extrapolate", opname=op)
    info: dict[str, Any] = {}
    if model is None:
        model, info = _estimate_model(ts, fs, estimator, navs, model_order)
    spec, d = _design1d(model, fs, len(x) / fs, extrapolate, min_order, max_order, fittol, "whiten1d")
    _positive(spec, fs)
    system = d["system"]
    w, k = system.whiten(x[:, None], stationary=initial == "stationary")
    c = d["columns"][0]
    inv = inverse_parts(c["poles"], c["residues"][0], float(c["direct"][0]), d["f_fit"], fs)
    info.update(order=len(inv["poles"]), max_error=max(inv["max_error"], d["max_error"] / 2),
                poles=np.asarray(inv["poles"]), residues=np.asarray(inv["residues"]), direct=float(inv["direct"]),
                transient_samples=k)
    return TimeSeries._build(w[:, 0], fs=fs, t0=ts.t0, toffset=ts.toffset, yunits=DIMENSIONLESS,
                             name=f"whiten1d({ts.name})", procinfo=info, copy=False)


def _estimate_matrix(a: TimeSeries, b: TimeSeries) -> list[list[Any]]:
    s11 = get_operation("lpsd").func(a, jdes=100)
    s22 = get_operation("lpsd").func(b, jdes=100)
    s12 = get_operation("lcpsd").func(a, b, jdes=100)
    return [[s11, s12], [None, s22]]


@operation("whiten2d", category="noise", script="function:lt.whiten2d")
def whiten2d(a: TimeSeries, b: TimeSeries, psd11: Any = None, csd12: Any = None, psd22: Any = None, *,
             min_order: int = 1, max_order: int = 30, fittol: float = 1e-4, extrapolate: bool = False,
             initial: str = "stationary") -> tuple[TimeSeries, TimeSeries]:
    """Whiten and decorrelate two channels (LTPDA's whiten2D).

    With the cross-spectral model S (PSDs psd11, psd22 and the cross-spectrum
    csd12 = cpsd(a, b), pyltpda's convention ⟨conj(A)·B⟩), the two outputs
    are independent unit-variance white noises when the data follow S:
    the normalised innovations of the 2-channel noise model of
    :func:`noisegen2d` (minimum-phase factor ψ, ψψᴴ = S·fs/2), i.e. after
    its transient the filter L⁻¹ψ⁻¹ with L Lᵀ = ψ(∞)ψ(∞)ᵀ.  Without
    models all three are estimated (LPSD/LCPSD) and the fit itself smooths
    them.

    Parameters
    ----------
    a, b : TimeSeries
        Simultaneous, evenly sampled at the same fs, equal lengths.
    psd11, csd12, psd22 : FrequencySeries or models, optional
        The model (all three or none; csd12 None with the PSDs given means
        uncorrelated).
    min_order, max_order, fittol, extrapolate
        Fit controls (see :func:`noisegen`).
    initial : {"stationary", "zero"}
        Start from the stationary distribution (no transient) or from rest.

    Returns
    -------
    (TimeSeries, TimeSeries)
        Dimensionless; ``procinfo``: ``orders``, ``max_error``,
        ``transient_samples``.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> f = np.linspace(0, 5, 201)
    >>> s = lt.FrequencySeries(np.full(f.size, 0.2), f=f)
    >>> c = lt.FrequencySeries(np.full(f.size, 0.15 + 0j), f=f)
    >>> x1, x2 = lt.noisegen2d(s, c, s, fs=10, nsecs=500, seed=3)
    >>> w1, w2 = lt.whiten2d(x1, x2, s, c, s)
    >>> bool(abs(np.corrcoef(w1.y, w2.y)[0, 1]) < 0.1)
    True
    """
    xa, fs = _check_ts(a, "a", "whiten2d")
    xb, _ = _check_ts(b, "b", "whiten2d")
    validation.aligned(a, b, "whiten2d", names=("a", "b"))
    initial = one_of(initial, "initial", INITIAL, opname="whiten2d")
    _check_order_args(min_order, max_order, fittol, "whiten2d")
    as_bool(extrapolate, "extrapolate", opname="whiten2d")
    given = [m is not None for m in (psd11, psd22)]
    if any(given) and not all(given):
        missing = "psd22" if given[0] else "psd11"
        raise ParameterError(f"whiten2d: {missing}=None: give both psd11 and psd22 (and csd12), or none to "
                             "estimate them")
    if all(given):
        csd = [[psd11, csd12], [None, psd22]]
        est = False
    else:
        if csd12 is not None:
            raise ParameterError("whiten2d: csd12 without psd11 and psd22: give all three, or none")
        csd = _estimate_matrix(a, b)
        est = True
    specs, d = _design_nd(csd, fs, len(xa) / fs, extrapolate or est, min_order, max_order, fittol, "csd",
                          "whiten2d", {(0, 0): "psd11", (0, 1): "csd12", (1, 1): "psd22"})
    for i in range(2):
        _positive(specs[i][i], fs)
    w, k = d["system"].whiten(np.stack([xa, xb], axis=1), stationary=initial == "stationary")
    info = {"orders": d["orders"], "max_error": d["max_error"], "transient_samples": k, "estimated": est}
    return (TimeSeries._build(np.ascontiguousarray(w[:, 0]), fs=fs, t0=a.t0, toffset=a.toffset,
                              yunits=DIMENSIONLESS, name=f"whiten2d({a.name})", procinfo=info, copy=False),
            TimeSeries._build(np.ascontiguousarray(w[:, 1]), fs=fs, t0=b.t0, toffset=b.toffset,
                              yunits=DIMENSIONLESS, name=f"whiten2d({b.name})", procinfo=info, copy=False))


@operation("firwhiten", category="noise", methods=(TimeSeries,))
def firwhiten(ts: TimeSeries, *, ntaps: int = 1001, nfft: int | None = None, bw: int = 5,
              navs: int = 16) -> TimeSeries:
    """Whiten with an FIR built from the data's smoothed ASD (LTPDA's firwhiten).

    The Welch ASD (``nfft`` points, default from ``navs``) is smoothed by a
    running median over ``bw`` bins (the noise floor, ignoring lines), its
    inverse √(2/fs)/ASD is made a linear-phase FIR of ``ntaps`` taps
    (:meth:`pyltpda.MFIR.from_response`), and the data are filtered with it,
    shifted back by the FIR's delay (ntaps − 1)/2 so that the output is
    aligned with the input (its first and last (ntaps − 1)/2 samples see
    the series' edges).  The result is dimensionless, of unit variance for
    data whose PSD is the smoothed one.

    Parameters
    ----------
    ts : TimeSeries
        Evenly sampled, real, finite.
    ntaps : int
        Number of taps (odd).
    nfft : int, optional
        Welch segment length (default: from ``navs``).
    bw : int
        Width (bins) of the running median.
    navs : int
        Welch averages when ``nfft`` is not given.

    Returns
    -------
    TimeSeries
        ``procinfo``: ``taps``.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> m = lt.PZModel(gain=1e-3, poles=[0.2], ounits="V")
    >>> x = lt.TimeSeries.from_pzmodel(m, fs=10, nsecs=2000, seed=1)
    >>> w = x.firwhiten(ntaps=201)
    >>> bool(abs(np.var(w.y[500:-500]) - 1) < 0.1)
    True
    """
    op = "firwhiten"
    x, fs = _check_ts(ts, "ts", op)
    ntaps = as_int(ntaps, "ntaps", minimum=3, opname=op)
    if ntaps % 2 == 0:
        raise ParameterError(f"{op}: ntaps={ntaps!r} must be odd")
    if ntaps > x.size:
        raise ParameterError(f"{op}: ntaps={ntaps!r} is longer than the series ({x.size} samples)")
    bw = as_int(bw, "bw", minimum=1, opname=op)
    if nfft is not None:
        nfft = as_int(nfft, "nfft", minimum=2, maximum=x.size, opname=op)
        est = get_operation("psd").func(ts, nfft=nfft)
    else:
        navs = as_int(navs, "navs", minimum=1, opname=op)
        est = get_operation("psd").func(ts, navs=navs)
    if bw > len(est):
        raise ParameterError(f"{op}: bw={bw!r} is wider than the spectrum ({len(est)} bins)")
    floor = get_operation("smoother").func(est, width=int(bw), method="median")
    s = np.asarray(floor.y, dtype=float)
    if np.any(s <= 0):
        raise ParameterError(f"{op}: ts={ts.name!r}: the smoothed PSD has zeros (the series is partly constant)")
    gain = np.sqrt(2.0 / fs / s)
    resp = FrequencySeries._build(gain, f=np.asarray(est.f), fs=fs)
    fir = MFIR._build(h=_fir_taps(resp, int(ntaps), fs), fs=fs)
    delay = (int(ntaps) - 1) // 2
    y = signal.oaconvolve(np.concatenate([x, np.zeros(delay)]), fir.h)[delay:delay + x.size]
    return TimeSeries._build(np.ascontiguousarray(y), fs=fs, t0=ts.t0, toffset=ts.toffset, yunits=DIMENSIONLESS,
                             name=f"firwhiten({ts.name})", procinfo={"taps": np.asarray(fir.h)}, copy=False)


def _fir_taps(resp: FrequencySeries, ntaps: int, fs: float) -> np.ndarray:
    return np.asarray(get_operation("mfir_from_response").func(resp, ntaps=ntaps, fs=fs, linear_phase=True).h)
