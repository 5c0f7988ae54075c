"""Interferometer displacement → acceleration (LTPDA's ``ltp_ifo2acc``) and the Δg ASD.

With x = S⁻¹ o (x1, x12 aligned to the same physical time), ω_i² = −k_i (``EOM_TMi_STIFF_XX``,
positive = destabilising, as in the models) and second derivatives by the five-point FPS
estimator (Ferraioli, Hueller & Vitale 2009, m = 2/7)::

    a12 = ẍ12 + ω2² x12 + (ω2² − ω1²) x1 − Gsus F_x2 / m2          (Δg)
    a1  = ẍ1 + [ω1²(1 + m1/msc) + ω2² m2/msc] x1 + ω2² (m2/msc) x12 + (Gdf F_sc − Gsus F_x2)/msc

(docs/references.md, *LISA Pathfinder: displacement to acceleration (Δg)*).  a12 estimates f2/m2 − f1/m1 plus the sensing noise (M S⁻¹ on), a1 estimates
f1/m1 − f_sc/msc.
"""

from __future__ import annotations

from typing import Any

import astropy.units as u
import numpy as np
from scipy import signal, special

from pyltpda.errors import ParameterError, ParameterTypeError, XAxisError
from pyltpda.history.registry import operation
from pyltpda.lpf import _realise as R
from pyltpda.lpf import blocks as _b
from pyltpda.lpf._params import PARAMETERS
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.preprocessing._kernels import stencil_derivative
from pyltpda.validation import as_float, as_int

__all__ = ["dg_asd", "ifo2acc"]

_O2A_PARAMS = ("EOM_TM1_M", "EOM_TM2_M", "EOM_SC_M", "EOM_TM1_STIFF_XX", "EOM_TM2_STIFF_XX",
               "EOM_TM1_DRAG_XX", "EOM_TM2_DRAG_XX", "IFO_X1X1", "IFO_X1X12", "IFO_X12X1",
               "IFO_X12X12", "FEEPS_XX", "CAPACT_TM2_XX", "FEEPS_TAU_X", "DELAY_X1", "DELAY_X12")
_CONTROLLER_PARAMS = tuple(_b._HDF + _b._HSUS)


def _values(params: dict[str, Any], allowed: tuple[str, ...], what: str) -> dict[str, float]:
    v = {k: PARAMETERS[k].value for k in allowed}
    for k, x in params.items():
        if k not in v:
            raise ParameterError(f"{what}: unknown parameter {k!r} (parameters: {', '.join(allowed)})")
        try:
            fx = float(x)
        except (TypeError, ValueError):
            raise ParameterError(f"{what}: {k}={x!r} must be a real number") from None
        if not np.isfinite(fx):
            raise ParameterError(f"{what}: {k}={x!r} must be finite")
        v[k] = fx
    return v


def _series(ts: Any, name: str, unit: str, ref: TimeSeries | None) -> np.ndarray:
    if not isinstance(ts, TimeSeries):
        raise ParameterTypeError(f"ifo2acc: {name} is a {type(ts).__name__}, not a TimeSeries")
    if ts.fs is None or (ref is not None and ref.fs is None):
        raise XAxisError(f"ifo2acc: {name} must be evenly sampled")
    if ts.is_complex:
        raise ParameterError(f"ifo2acc: {name} must be real")
    if ref is not None and ref.fs is not None:
        if abs(ts.fs - ref.fs) > 1e-9 * ref.fs or len(ts) != len(ref):
            raise XAxisError(f"ifo2acc: {name} has fs={ts.fs!r} Hz and {len(ts)} samples; "
                             f"o1 has fs={ref.fs!r} Hz and {len(ref)} samples")
        gap = abs((ts.start - ref.start).to_value(u.s))
        if gap > 1e-6 / ref.fs:
            raise XAxisError(f"ifo2acc: {name} starts {gap!r} s away from o1; series must be "
                             "simultaneous")
    try:
        scale = 1.0 if ts.yunits == u.dimensionless_unscaled else ts.yunits.to(unit)
    except u.UnitConversionError:
        raise ParameterError(f"ifo2acc: {name} has units {ts.yunits} but needs {unit}") from None
    y = np.asarray(ts.y, dtype=float) * scale
    if not np.all(np.isfinite(y)):
        raise ParameterError(f"ifo2acc: {name} contains non-finite values")
    return y


def _delay(y: np.ndarray, tau: float, fs: float) -> tuple[np.ndarray, int]:
    """y delayed by tau (integer samples + first-order Thiran), and the samples to discard."""
    if tau < 0:
        raise ParameterError(f"a delay of {tau!r} s cannot be compensated (negative)")
    if tau == 0:
        return y, 0
    n, a = R.thiran_split(tau * fs)
    out = np.zeros_like(y)
    if n < y.size:
        out[n:] = y[:y.size - n]
    out = signal.lfilter([a, 1.0], [1.0, a], out) if a != 0 else np.concatenate([[0.0], out[:-1]])
    settle = 0 if a == 0 else int(np.ceil(np.log(1e-12) / np.log(abs(a)))) if abs(a) < 1 else y.size
    return out, n + 1 + settle


def _controller_forces(o1: np.ndarray, o12: np.ndarray, fs: float, controllers: Any,
                       params: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """Commanded forces from controller models driven by the delayed readouts (no guidance)."""
    from pyltpda.ssm._simkernel import simulate_arrays

    hdf = hsus = None
    if controllers is not None:
        if not isinstance(controllers, dict) or set(controllers) - {"hdf", "hsus"}:
            raise ParameterError(f"ifo2acc: controllers={controllers!r} must be None or a dict "
                                 "{'hdf': model, 'hsus': model} (a model or 0 to skip)")
        hdf, hsus = controllers.get("hdf"), controllers.get("hsus")
    parts: list[tuple | None] = []
    for which, model, secs in (("hdf", hdf, _b.hdf_sections), ("hsus", hsus, _b.hsus_sections)):
        if model is None:
            keys = _b._HDF if which == "hdf" else _b._HSUS
            parts.append(_discrete(R.cascade(secs(*(params[k] for k in keys))), fs))
        elif isinstance(model, int | float) and model == 0:
            parts.append(None)
        else:
            parts.append(_model_matrices(model, fs, which))
    out = []
    for mats, o in zip(parts, (o1, o12), strict=True):
        if mats is None:
            out.append(np.zeros_like(o))
            continue
        A, B, C, D = mats
        Y, _, _ = simulate_arrays(A, B, C, D, o[:, None], np.zeros(A.shape[0]),
                                  np.zeros(0, dtype=np.int64))
        out.append(Y[:, 0])
    return out[0], out[1]


def _discrete(mats: tuple, fs: float) -> tuple:
    from pyltpda.ssm._linalg import discretize

    A, B, C, D = mats
    return discretize(A, B, C, D, 1.0 / fs, "internal", True)


def _model_matrices(model: Any, fs: float, which: str) -> tuple:
    from pyltpda.filters.miir import MIIR
    from pyltpda.models.base import TransferModel
    from pyltpda.ssm.model import SSM

    if isinstance(model, TransferModel | MIIR):
        from pyltpda.ssm.convert import from_model

        model = from_model(model, pade_order=4 if getattr(model, "delay", 0) else None)
    if not isinstance(model, SSM):
        raise ParameterTypeError(f"ifo2acc: controllers[{which!r}] is a {type(model).__name__}; give "
                                 "a PZModel, Rational, ParFrac, MIIR or SSM (or 0 to skip)")
    if model.ninputs != 1 or model.noutputs != 1:
        raise ParameterError(f"ifo2acc: controllers[{which!r}] must have one input and one output")
    if model.is_continuous:
        return _discrete((model.A, model.B, model.C, model.D), fs)
    if model.fs is None or abs(model.fs - fs) > 1e-9 * fs:
        raise ParameterError(f"ifo2acc: controllers[{which!r}] runs at {model.fs!r} Hz, the data at "
                             f"{fs!r} Hz")
    return model.A, model.B, model.C, model.D


@operation("lpf_ifo2acc", category="lpf", script="function:lt.lpf.ifo2acc")
def ifo2acc(o1: TimeSeries, o12: TimeSeries, *, f_sc: TimeSeries | None = None,
            f_x2: TimeSeries | None = None, controllers: Any = None, m: float = 2.0 / 7.0,
            pest: Any = None, **params: float) -> tuple[TimeSeries, TimeSeries]:
    """Interferometer readouts → accelerations (a1, a12) in m s⁻² (LTPDA's ``ltp_ifo2acc``).

    Parameters
    ----------
    o1, o12 : TimeSeries
        The telemetered readouts ``DELAY_IFO.x1``, ``DELAY_IFO.x12`` (m), simultaneous, evenly
        sampled.  They lag the test-mass motion by ``DELAY_X1``, ``DELAY_X12``.
    f_sc, f_x2 : TimeSeries, optional
        The commanded forces ``DFACS.sc_x`` (on the spacecraft) and ``DFACS.tm2_x`` (on TM2),
        in N, on the readouts' time grid.  Recommended (LTPDA's advice): when missing they are
        computed from the controller models driven by the readouts, which assumes zero
        guidance and a DFACS starting at rest (transients).
    controllers : dict, optional
        ``{"hdf": model, "hsus": model}`` used for missing forces: a PZModel, Rational, ParFrac,
        MIIR or SSM (one input, one output; continuous ones are discretised at the data rate),
        or 0 to skip that force.  Default: the stand-in controllers with ``params``.
    m : float
        Coefficient of the FPS second-derivative estimator (2/7: parabolic fit).
    pest : Pest, optional
        Fitted parameters pushed into the conversion (a system identification's result): its
        values, by their LTPDA names, replace the defaults; ``params`` given as well win.  Being
        an input, the fit is in the result's history (a rebuild with a new fit follows it).
    **params : float
        Model parameters by their LTPDA names (defaults as in ``lt.lpf.parameters()``):
        masses, stiffnesses (positive = destabilising, ω² = −k), drags, the IFO sensing
        matrix (``IFO_X12X1`` = S21 …), ``FEEPS_XX`` (Gdf), ``CAPACT_TM2_XX`` (Gsus),
        ``FEEPS_TAU_X``, ``DELAY_X1``, ``DELAY_X12``, and the stand-in controller parameters.

    Returns
    -------
    (a1, a12) : tuple of TimeSeries
        a1 estimates f1/m1 − f_sc/msc, a12 (Δg) estimates f2/m2 − f1/m1, plus the sensing
        noise; in m s⁻².  The readouts are advanced by their delays and the forces delayed
        by the actuation delays (unit delays + Thiran all-pass, as in the discrete models),
        so the samples refer to the time of the test-mass motion: the series start later
        by the delay ``max(DELAY_X1, DELAY_X12)``-compensation transient and two samples of
        the FPS stencil, and their ``toffset`` is shifted back by ``max(DELAY_X1, DELAY_X12)``.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> t = np.arange(2000) / 10.0
    >>> o12 = lt.TimeSeries(1e-9 * np.sin(2 * np.pi * 0.05 * t), fs=10, yunits="m")
    >>> o1 = lt.TimeSeries(np.zeros(2000), fs=10, yunits="m")
    >>> zero = lt.TimeSeries(np.zeros(2000), fs=10, yunits="N")
    >>> a1, a12 = lt.lpf.ifo2acc(o1, o12, f_sc=zero, f_x2=zero, IFO_X12X1=0.0,
    ...                          EOM_TM1_STIFF_XX=0.0, EOM_TM2_STIFF_XX=0.0, DELAY_X1=0.0,
    ...                          DELAY_X12=0.0)
    >>> k = round(a12.toffset * 10)               # first sample kept (delay transients cut)
    >>> x = o12.y[k:k + len(a12)]
    >>> a12.yunits, bool(np.allclose(a12.y, -(2 * np.pi * 0.05) ** 2 * x, rtol=2e-3, atol=1e-14))
    (Unit("m / s2"), True)
    """
    if pest is not None:
        from pyltpda.fitting.pest import Pest

        if not isinstance(pest, Pest):
            raise ParameterTypeError(f"ifo2acc: pest is a {type(pest).__name__}, not a Pest")
        params = {**{k: float(x) for k, x in pest.as_dict().items()}, **params}
    v = _values(params, _O2A_PARAMS + _CONTROLLER_PARAMS, "ifo2acc")
    m = as_float(m, "m", opname="ifo2acc")
    for k in ("DELAY_X1", "DELAY_X12", "FEEPS_TAU_X"):
        if v[k] < 0:
            raise ParameterError(f"ifo2acc: {k}={v[k]!r} must be a non-negative delay in s")
    y1 = _series(o1, "o1", "m", None)
    y12 = _series(o12, "o12", "m", o1)
    if y1.size < 5:
        raise ParameterError(f"ifo2acc: o1 has {y1.size} samples; the FPS derivative needs 5")
    fs = float(o1.fs)  # type: ignore[arg-type]  # checked by _series
    fsc = _series(f_sc, "f_sc", "N", o1) if f_sc is not None else None
    fx2 = _series(f_x2, "f_x2", "N", o1) if f_x2 is not None else None
    if fsc is None or fx2 is None:
        c_sc, c_x2 = _controller_forces(y1, y12, fs, controllers, v)
        fsc = c_sc if fsc is None else fsc
        fx2 = c_x2 if fx2 is None else fx2
    tau = max(v["DELAY_X1"], v["DELAY_X12"])
    z1, n1 = _delay(y1, tau - v["DELAY_X1"], fs)
    z12, n12 = _delay(y12, tau - v["DELAY_X12"], fs)
    g_sc, nsc = _delay(fsc, tau + v["FEEPS_TAU_X"], fs)
    g_x2, nx2 = _delay(fx2, tau, fs)
    cut = max(n1, n12, nsc, nx2)
    if y1.size - cut < 5:
        raise ParameterError(f"ifo2acc: {y1.size} samples are too few for delays of {tau!r} s")
    S = _b.sensing_matrix(v["IFO_X1X1"], v["IFO_X1X12"], v["IFO_X12X1"], v["IFO_X12X12"])
    Si = np.linalg.inv(S)
    x1 = Si[0, 0] * z1 + Si[0, 1] * z12
    x12 = Si[1, 0] * z1 + Si[1, 1] * z12
    dt = 1.0 / fs
    sl = slice(cut + 2, y1.size - 2)
    d2 = slice(cut, None)
    a1dd = stencil_derivative(x1[d2], dt, 2, "fps", float(m))
    a12dd = stencil_derivative(x12[d2], dt, 2, "fps", float(m))
    x1c, x12c = x1[sl], x12[sl]
    m1, m2, msc = v["EOM_TM1_M"], v["EOM_TM2_M"], v["EOM_SC_M"]
    k1, k2 = v["EOM_TM1_STIFF_XX"], v["EOM_TM2_STIFF_XX"]
    phi1, phi2 = k1 * x1c, k2 * (x1c + x12c)          # internal force per unit mass (+k x)
    if v["EOM_TM1_DRAG_XX"] or v["EOM_TM2_DRAG_XX"]:
        v1 = stencil_derivative(x1[d2], dt, 1, "5point", 0.0)
        v12 = stencil_derivative(x12[d2], dt, 1, "5point", 0.0)
        phi1 = phi1 - v["EOM_TM1_DRAG_XX"] * v1
        phi2 = phi2 - v["EOM_TM2_DRAG_XX"] * (v1 + v12)
    gsus, gdf = v["CAPACT_TM2_XX"], v["FEEPS_XX"]
    act2 = gsus * g_x2[sl]
    a12 = a12dd - phi2 + phi1 - act2 / m2
    a1 = a1dd - phi1 - (m1 * phi1 + m2 * phi2) / msc + (gdf * g_sc[sl] - act2) / msc
    toffset = o1.toffset + (cut + 2) / fs - tau
    unit = u.m / u.s**2
    out1 = TimeSeries._build(a1, fs=fs, t0=o1.t0, toffset=toffset, yunits=unit, name="a1",
                             description="TM1 acceleration relative to the spacecraft (ifo2acc)")
    out12 = TimeSeries._build(a12, fs=fs, t0=o1.t0, toffset=toffset, yunits=unit, name="a12",
                              description="differential acceleration Delta g (ifo2acc)")
    return out1, out12


# -- the LPF log-frequency ASD ----------------------------------------------------------------------

def _bins(n: int, fs: float, fmax: float, mult: int, ratio: float) -> list[tuple[float, int]]:
    """(frequency, segment length) of each bin: f1 = M/(N T), f_k = 2M/(N_k T), N_k = r^(k-2) N."""
    T = 1.0 / fs
    out = [(mult / (n * T), n)]
    k = 2
    while True:
        L = int(np.floor(ratio ** (k - 2) * n))
        if 4 * mult > L:
            break
        fk = 2 * mult / (L * T)
        if fk > fmax:
            break
        out.append((fk, L))
        k += 1
    return out


@operation("lpf_dg_asd", category="lpf", script="function:lt.lpf.dg_asd")
def dg_asd(a12: TimeSeries, *, nsigma: float = 1.0, fmax: float | None = None, bins: int = 4,
           ratio: float = 0.6) -> FrequencySeries:
    """The amplitude spectral density of Δg as LPF presented it (LTPDA's ``lpfLogPSD``).

    Log-spaced frequencies with minimally correlated bins: f₁ = M/(N T) on the whole series,
    then f_k = 2M/(N_k T) on segments of N_k = r^(k−2) N samples (M = ``bins`` = 4,
    r = ``ratio`` = 3/5), each estimated by a single-bin DFT over 50 %-overlapping,
    linearly detrended, BH92-windowed segments: S = 2 Σ|a|² / (navs fs Σw²).

    Parameters
    ----------
    a12 : TimeSeries
        An evenly sampled series (Δg from :func:`ifo2acc`, or any other).
    nsigma : float
        Width of the confidence band in Gaussian σ (1: 68.3 %).
    fmax : float, optional
        Highest frequency (Hz); default the Nyquist frequency.
    bins : int
        M, the DFT bin of the whole series used for the first frequency.
    ratio : float
        r, the ratio of successive segment lengths (0 < r < 1).

    Returns
    -------
    FrequencySeries
        The ASD (units of ``a12`` / √Hz), with ``navs`` per frequency and the band in
        ``procinfo["asd_lower"]``, ``procinfo["asd_upper"]``: navs S / Γ⁻¹(navs, (1 ± c)/2),
        c = erf(nsigma/√2) (a χ² with 2 navs degrees of freedom; LTPDA's shape navs − 1 with
        the same factor navs puts the estimate outside its own band for few averages).

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> w = lt.TimeSeries.randn(fs=10, nsecs=2000, sigma=np.sqrt(5.0), seed=1, yunits="m s^-2")
    >>> asd = lt.lpf.dg_asd(w)
    >>> bool(0.8 < np.median(asd.y) < 1.2)        # one-sided PSD 2 sigma^2 / fs = 1
    True
    """
    if not isinstance(a12, TimeSeries) or a12.fs is None:
        raise ParameterTypeError("dg_asd: a12 must be an evenly sampled TimeSeries")
    bins = as_int(bins, "bins", minimum=1, opname="dg_asd")
    ratio = as_float(ratio, "ratio", minimum=0.0, maximum=1.0, low="exclusive", high="exclusive",
                     opname="dg_asd")
    nsigma = as_float(nsigma, "nsigma", minimum=0.0, low="exclusive", opname="dg_asd")
    y = np.asarray(a12.y, dtype=float)
    n = y.size
    fs = float(a12.fs)
    top = fs / 2 if fmax is None else as_float(fmax, "fmax", minimum=0.0, maximum=fs / 2, low="exclusive",
                                               unit="Hz", opname="dg_asd")
    if n < 8 * bins:
        raise ParameterError(f"dg_asd: {n} samples are too few (need {8 * bins})")
    from pyltpda.spectral.windows import Window

    freqs, psd, navs = [], [], []
    for fk, L in _bins(n, fs, top, int(bins), float(ratio)):
        w = Window("BH92", L).values
        step = max(1, L // 2)
        starts = np.arange(0, n - L + 1, step)
        t = np.arange(L) - (L - 1) / 2.0
        e = w * np.exp(-2j * np.pi * fk / fs * np.arange(L))
        sw, stw, tt = e.sum(), (t * e).sum(), (t * t).sum()
        segs = np.lib.stride_tricks.sliding_window_view(y, L)[starts]
        mean = segs.mean(axis=1)
        slope = (segs @ t) / tt if L > 1 else np.zeros(starts.size)
        a = segs @ e - mean * sw - slope * stw
        freqs.append(fk)
        psd.append(2.0 * np.sum(np.abs(a) ** 2) / (starts.size * fs * np.sum(w * w)))
        navs.append(starts.size)
    S = np.array(psd)
    nav = np.array(navs)
    c = special.erf(nsigma / np.sqrt(2.0))
    shape = nav.astype(float)
    lower = nav * S / special.gammaincinv(shape, (1 + c) / 2)
    upper = nav * S / special.gammaincinv(shape, (1 - c) / 2)
    unit = a12.yunits / u.Hz**0.5
    return FrequencySeries._build(np.sqrt(S), f=np.array(freqs), yunits=unit, fs=fs, navs=nav,
                                  name=f"ASD({a12.name})" if a12.name else "ASD",
                                  procinfo={"asd_lower": np.sqrt(lower), "asd_upper": np.sqrt(upper),
                                            "window": "BH92", "overlap": 0.5})
