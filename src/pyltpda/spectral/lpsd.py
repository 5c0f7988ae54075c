"""LPSD family: ``lpsd``, ``lcpsd``, ``ltfe``, ``lcohere`` (Tröbs & Heinzel 2006).

Each frequency bin gets its own segment length ``L_j`` (resolution
``r_j = fs/L_j``), number of averages ``K_j`` and a single-frequency DFT at
the (non-integer) bin number ``m_j = f_j / r_j``.  The compiled kernel is in
:mod:`pyltpda.spectral._lpsd`; these wrappers check parameters, plan the
frequencies, attach units and build the
:class:`~pyltpda.objects.frequencyseries.FrequencySeries`.

Scaling per bin: ``PSD_j = 2 ⟨|y|²⟩ / (fs Σw²)``, ``PS_j = 2 ⟨|y|²⟩ / (Σw)²``
(every bin doubled, as LTPDA: the estimate is a density sampled at f_j,
also at exactly Nyquist); ``enbw_j = fs Σw² / (Σw)²``;
``dy`` is the standard deviation of the mean over the ``K_j`` segments (a
single segment: the estimate itself).  ``procinfo`` holds each bin's
``r``, ``m``, ``L``, ``K`` and segment step ``D``.
"""

from __future__ import annotations

from typing import Any

import astropy.units as u
import numpy as np

from pyltpda._docs import fill_doc, parameter_entries
from pyltpda._progress import progress as progress_bar
from pyltpda.errors import ParameterError
from pyltpda.history.registry import operation
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.naming import derived
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.spectral._common import (
    check_olap,
    check_pair,
    check_positive_int,
    check_scale,
    check_series,
    scaled_units,
    to_amplitude,
)
from pyltpda.spectral._detrend import check_order
from pyltpda.spectral._lpsd import Plan, lpsd_sums, plan_ltpda, plan_paper
from pyltpda.spectral.welch import check_convention
from pyltpda.spectral.windows import DEFAULT_WINDOW, resolve_window
from pyltpda.validation import as_bool, as_int, one_of, sampling_rate

__all__ = ["lcohere", "lcpsd", "lpsd", "ltfe", "make_plan"]

#: Default frequency planner: the paper's log-spaced bins.
DEFAULT_PLAN = "paper"
_PROGRESS_WORK = 3e8  # samples touched (Σ K·L) above which a bar is shown on a terminal


def make_plan(n: int, fs: float, *, kdes: Any, jdes: Any, kmin: Any, lmin: Any, olap: float,
              plan: Any, fmin: Any, fmax: Any) -> Plan:
    """Check the LPSD planning parameters and plan the bins."""
    kdes = check_positive_int(kdes, "kdes")
    # more frequencies than samples resolve nothing new, and each bin costs about len(data)
    jdes = as_int(jdes, "jdes", minimum=1, maximum=max(n, 1))
    kmin = check_positive_int(kmin, "kmin")
    lmin = check_positive_int(lmin, "lmin", 0)
    if lmin > n:
        raise ParameterError(f"lmin={lmin} must be <= len(data)={n}")
    plan = one_of(plan, "plan", ("paper", "ltpda"))
    if plan == "ltpda":
        if fmin is not None or fmax is not None:
            raise ParameterError("plan='ltpda' fixes the band (fs/N to fs/2): fmin/fmax not allowed")
        return plan_ltpda(n, fs, kdes=kdes, jdes=jdes, lmin=lmin, olap=olap)
    for name, value in (("fmin", fmin), ("fmax", fmax)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int | float | np.number)
                                  or not (0 < float(value) <= fs / 2)):
            raise ParameterError(f"{name}={value!r} must be a frequency in (0, fs/2={fs / 2:g}] Hz")
    if fmin is not None and fmax is not None and not float(fmin) < float(fmax):
        raise ParameterError(f"fmin={fmin!r} must be < fmax={fmax!r}")
    # the band with its defaults (plan_paper's): an empty or inverted band would otherwise be
    # reported as "coincident frequencies" of jdes, or give frequencies above fs/2
    lo = float(fmin) if fmin is not None else fs / n * (1.0 + (1.0 - olap / 100.0) * (kmin - 1))
    hi = float(fmax) if fmax is not None else fs / 2.0
    if not (lo < hi or (jdes == 1 and lo <= hi)):
        if fmin is None and fmax is not None:
            raise ParameterError(f"fmax={fmax!r} must be above the default fmin={lo:g} Hz (bin 1 of the "
                                 f"longest segment allowing kmin={kmin} averages): raise it or give fmin")
        if fmin is None:
            raise ParameterError(f"kmin={kmin} puts the default fmin={lo:g} Hz (bin 1 of the longest segment "
                                 f"allowing kmin averages) above fmax={hi:g} Hz: lower kmin or give fmin")
        raise ParameterError(f"fmin={fmin!r} must be < fmax=fs/2={hi:g} Hz")
    p = plan_paper(n, fs, kdes=kdes, jdes=jdes, kmin=kmin, lmin=lmin, olap=olap,
                   fmin=None if fmin is None else float(fmin), fmax=None if fmax is None else float(fmax))
    if np.any(np.diff(p.f) <= 0):
        raise ParameterError(f"jdes={jdes} gives coincident frequencies in that band")
    return p


def _run(x: np.ndarray, y: np.ndarray | None, fs: float, *, kdes: Any, jdes: Any, kmin: Any, lmin: Any,
         win: Any, olap: Any, order: Any, plan: Any, fmin: Any, fmax: Any, progress: Any,
         desc: str) -> tuple[np.ndarray, Plan, dict[str, Any]]:
    order = check_order(order)
    probe = resolve_window(win, 8)
    ov = check_olap(olap, probe)
    p = make_plan(x.size, fs, kdes=kdes, jdes=jdes, kmin=kmin, lmin=lmin, olap=ov, plan=plan,
                  fmin=fmin, fmax=fmax)
    if order > 0 and int(p.L.min()) <= order:
        raise ParameterError(f"order={order} needs segments longer than {order} samples; the shortest "
                             f"segment is L={int(p.L.min())} (raise lmin or lower fmax)")
    work = float(np.sum(p.K * p.L))
    enabled = None if progress is None else as_bool(progress, "progress")
    if enabled is None and work < _PROGRESS_WORK:
        enabled = False
    with progress_bar(total=len(p), desc=desc, enabled=enabled) as bar:
        chunks = 1 if enabled is False else 20
        sums = lpsd_sums(x, y, p, kind=probe.kind, coeffs=probe.coefficients, alpha=probe.alpha,
                         order=order, chunks=chunks, progress_bar=bar)
    info: dict[str, Any] = {
        "method": "lpsd", "plan": plan.lower(), "win": probe.name, "win_params": dict(probe.params),
        "olap": ov, "order": order, "kdes": int(kdes), "jdes": int(jdes), "kmin": int(kmin),
        "lmin": int(lmin), "r": p.r, "m": p.m, "L": p.L, "K": p.K, "D": p.shift,
    }
    if plan.lower() == "ltpda":
        info["K_plan"] = p.k_plan
    return sums, p, info


def _scaled(mean: np.ndarray, m2: np.ndarray, sums: np.ndarray, p: Plan, fs: float,
            scale: str) -> tuple[np.ndarray, np.ndarray]:
    s1, s2 = sums[:, 7], sums[:, 8]
    norm = 2.0 / (fs * s2) if scale in ("PSD", "ASD") else 2.0 / s1**2
    K = p.K.astype(np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        sdm = np.where(K > 1, np.sqrt(np.maximum(m2, 0.0) / np.maximum(K - 1, 1) / K), np.abs(mean))
    return mean * norm, sdm * norm


def _frozen(a: np.ndarray) -> np.ndarray:
    out = np.array(a)
    out.flags.writeable = False
    return out


def _enbw(sums: np.ndarray, fs: float) -> np.ndarray:
    return fs * sums[:, 8] / sums[:, 7] ** 2




@operation("lpsd", category="spectral", methods=(TimeSeries,))
def lpsd(ts: TimeSeries, *, kdes: int = 100, jdes: int = 1000, kmin: int = 2, lmin: int = 0,
         win: Any = DEFAULT_WINDOW, olap: float | None = None, order: int = 0, scale: str = "PSD",
         plan: str = DEFAULT_PLAN, fmin: float | None = None, fmax: float | None = None,
         progress: bool | None = None) -> FrequencySeries:
    """Log-frequency power spectral density (LPSD, Tröbs & Heinzel 2006; LTPDA ``ao/lpsd``).

    ``scale`` is ``"PSD"`` (default), ``"ASD"``, ``"PS"`` or ``"AS"``; the
    other parameters are described below.  ``navs`` and ``enbw`` of the
    result are per-bin arrays; ``procinfo`` holds ``r``, ``m``, ``L``, ``K``, ``D``.


    Parameters
    ----------
    ts : TimeSeries
        Real, evenly sampled, finite data.
    kdes : int
        Desired number of averages per bin, integer ≥ 1 (default 100): the
        planner shortens segments at low frequency until ``kdes`` fit, bounded by
        ``jdes`` and ``lmin``.
    jdes : int
        Desired number of frequency bins, integer in [1, len(ts)] (default 1000).
    kmin : int
        Minimum number of averages, integer ≥ 1 (default 2); it sets the lowest
        default frequency (bin 1 of the longest segment allowing ``kmin`` averages).
    lmin : int
        Minimum segment length in samples, integer in [0, len(ts)] (default 0): caps
        the resolution at high frequency.
    win : str, dict or Window
        Window, default ``"BH92"`` (as :func:`pyltpda.spectral.welch.psd`); it is
        sampled at each bin's segment length.
    olap : float, optional
        Segment overlap in percent, [0, 100); default the window's recommended
        overlap (ROV).
    order : int
        Detrend each segment with a polynomial of this degree: −1 (none), 0 (mean,
        default), 1 (line) ... 10; segments must be longer than ``order`` samples.
    scale : {"PSD", "ASD", "PS", "AS"}
        Spectral density (units²/Hz, default), its square root (units/√Hz), power
        spectrum (units²) or amplitude spectrum (units), as
        :func:`pyltpda.spectral.welch.psd`; case-insensitive.
    plan : {"paper", "ltpda"}
        Frequency planner: Tröbs & Heinzel's log-spaced bins (default) or
        LTPDA's (``f_{i+1} = f_i + r_i``, planned as if the overlap were
        ~0, LTPDA's quirk; segments then spread over the data with the true
        overlap), for bin-by-bin comparison with LTPDA.
    fmin, fmax : float, optional
        Band of the paper planner in Hz, in (0, fs/2] with ``fmin < fmax`` (default:
        bin 1 of the longest segment allowing ``kmin`` averages, up to fs/2).  Not
        allowed with ``plan="ltpda"``, which fixes the band to fs/N … fs/2.
    progress : bool, optional
        Show a progress bar (default None: only for long estimates on a terminal).
        Not recorded in the history.

    Examples
    --------
    >>> import pyltpda as lt
    >>> x = lt.TimeSeries.randn(fs=10, nsecs=5000, seed=7, yunits="m")
    >>> s = x.lpsd(jdes=100)
    >>> s.yunits, len(s)
    (Unit("m2 / Hz"), 100)
    >>> good = s.navs >= 100
    >>> bool(abs(s.y[good].mean() / 0.2 - 1) < 0.05)   # white noise: 2 sigma^2 / fs
    True
    """
    scale = check_scale(scale)
    x = check_series(ts, "lpsd")
    fs = sampling_rate(ts, "lpsd")
    sums, p, info = _run(x, None, fs, kdes=kdes, jdes=jdes, kmin=kmin, lmin=lmin, win=win, olap=olap,
                         order=order, plan=plan, fmin=fmin, fmax=fmax, progress=progress, desc="lpsd")
    y, dy = _scaled(sums[:, 0], sums[:, 1], sums, p, fs, "PSD" if scale in ("PSD", "ASD") else "PS")
    if scale in ("ASD", "AS"):
        y, dy = to_amplitude(y, dy)
    info["scale"] = scale
    return FrequencySeries._build(y, f=p.f, yunits=scaled_units(ts.yunits, scale), fs=fs, dy=dy,
                                  enbw=_enbw(sums, fs), navs=_frozen(p.K), name=derived(f"l{scale.lower()}", ts.name),
                                  procinfo=info)



#: The planning and segment parameters of every LPSD estimator (lpsd's text).
_LPSD_DOC = parameter_entries(lpsd, ["kdes", "jdes", "kmin", "lmin", "win", "olap", "order"])
_PLAN_DOC = parameter_entries(lpsd, ["plan", "fmin", "progress"])
_PAIR_DOC = """ts : TimeSeries
    The first series (X): real, evenly sampled, finite.
other : TimeSeries
    The second series (Y): real, finite, aligned with ``ts`` (same sampling rate, start
    time and length)."""


@operation("lcpsd", category="spectral", methods=(TimeSeries,))
@fill_doc(pair=_PAIR_DOC, lpsd=_LPSD_DOC, plan=_PLAN_DOC)
def lcpsd(ts: TimeSeries, other: TimeSeries, *, kdes: int = 100, jdes: int = 1000, kmin: int = 2,
          lmin: int = 0, win: Any = DEFAULT_WINDOW, olap: float | None = None, order: int = 0,
          scale: str = "PSD", plan: str = DEFAULT_PLAN, fmin: float | None = None,
          fmax: float | None = None, convention: str = "pyltpda",
          progress: bool | None = None) -> FrequencySeries:
    """Log-frequency cross-spectral density ``2 ⟨conj(X)·Y⟩ / (fs Σw²)`` (``scale`` PSD or PS).

    Units ``ts.yunits · other.yunits / Hz``.

    Parameters
    ----------
    %(pair)s
    %(lpsd)s
    scale : {"PSD", "PS"}
        Cross-spectral density (default) or cross power spectrum, case-insensitive.
    %(plan)s
    convention : {"pyltpda", "ltpda"}
        ``"pyltpda"``: ``⟨conj(X)·Y⟩`` (as :func:`~pyltpda.spectral.welch.cpsd`);
        ``"ltpda"``: LTPDA's ``lcpsd``, ``⟨X·conj(Y)⟩`` (the conjugate).

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.TimeSeries.randn(fs=10, nsecs=2000, seed=8, yunits="m")
    >>> c = a.lcpsd(a, jdes=50)
    >>> bool(abs(c.y.imag).max() < 1e-15 * c.y.real.max()), c.yunits
    (True, Unit("m2 / Hz"))
    """
    scale = check_scale(scale, ("PSD", "PS"))
    convention = check_convention(convention)
    x, y = check_pair(ts, other, "lcpsd")
    fs = sampling_rate(ts, "lcpsd")
    sums, p, info = _run(x, y, fs, kdes=kdes, jdes=jdes, kmin=kmin, lmin=lmin, win=win, olap=olap,
                         order=order, plan=plan, fmin=fmin, fmax=fmax, progress=progress, desc="lcpsd")
    mean = sums[:, 4] + 1j * sums[:, 5]
    c, dc = _scaled(mean, sums[:, 6], sums, p, fs, scale)
    if convention == "ltpda":
        c = c.conj()
    info["scale"] = scale
    info["convention"] = convention
    unit = ts.yunits * other.yunits / (u.Hz if scale == "PSD" else 1)
    return FrequencySeries._build(c, f=p.f, yunits=unit, fs=fs, dy=dc, enbw=_enbw(sums, fs),
                                  navs=_frozen(p.K), name=derived("lcpsd", ts.name, other.name), procinfo=info)



def _coh2(sums: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        g2 = (sums[:, 4] ** 2 + sums[:, 5] ** 2) / (sums[:, 0] * sums[:, 2])
    return np.where(np.isfinite(g2), np.minimum(g2, 1.0), 0.0)


@operation("ltfe", category="spectral", methods=(TimeSeries,))
@fill_doc(pair=_PAIR_DOC.replace("(X)", "(X, the input)").replace("(Y)", "(Y, the output)"),
          lpsd=_LPSD_DOC, plan=_PLAN_DOC)
def ltfe(ts: TimeSeries, other: TimeSeries, *, kdes: int = 100, jdes: int = 1000, kmin: int = 2,
         lmin: int = 0, win: Any = DEFAULT_WINDOW, olap: float | None = None, order: int = 0,
         plan: str = DEFAULT_PLAN, fmin: float | None = None, fmax: float | None = None,
         progress: bool | None = None) -> FrequencySeries:
    """Log-frequency transfer-function estimate from ``ts`` to ``other``: ``Sxy / Sxx``.

    Complex, ``other.yunits / ts.yunits``; ``dy = |T| sqrt((1 − γ²)/(2 K γ²))``
    per bin.

    Parameters
    ----------
    %(pair)s
    %(lpsd)s
    %(plan)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.TimeSeries.randn(fs=10, nsecs=2000, seed=9, yunits="N")
    >>> t = a.ltfe(a * lt.CData(-2.0, yunits="m N^-1"), jdes=50)
    >>> bool(abs(t.y + 2).max() < 1e-9)
    True
    """
    x, y = check_pair(ts, other, "ltfe")
    fs = sampling_rate(ts, "ltfe")
    sums, p, info = _run(x, y, fs, kdes=kdes, jdes=jdes, kmin=kmin, lmin=lmin, win=win, olap=olap,
                         order=order, plan=plan, fmin=fmin, fmax=fmax, progress=progress, desc="ltfe")
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (sums[:, 4] + 1j * sums[:, 5]) / sums[:, 0]
    t = np.where(np.isfinite(t), t, 0.0)
    g2 = _coh2(sums)
    with np.errstate(divide="ignore", invalid="ignore"):
        dy = np.abs(t) * np.sqrt((1.0 - g2) / (2.0 * p.K * g2))
    dy = np.where(np.isfinite(dy), dy, 0.0)
    return FrequencySeries._build(t, f=p.f, yunits=other.yunits / ts.yunits, fs=fs, dy=dy,
                                  enbw=_enbw(sums, fs), navs=_frozen(p.K), name=derived("ltfe", ts.name, other.name),
                                  procinfo=info)



@operation("lcohere", category="spectral", methods=(TimeSeries,))
@fill_doc(pair=_PAIR_DOC, lpsd=_LPSD_DOC, plan=_PLAN_DOC)
def lcohere(ts: TimeSeries, other: TimeSeries, *, kdes: int = 100, jdes: int = 1000, kmin: int = 2,
            lmin: int = 0, win: Any = DEFAULT_WINDOW, olap: float | None = None, order: int = 0,
            type: str = "MS", plan: str = DEFAULT_PLAN, fmin: float | None = None,
            fmax: float | None = None, convention: str = "pyltpda",
            progress: bool | None = None) -> FrequencySeries:
    """Log-frequency coherence: magnitude-squared (``type="MS"``) or complex (``"C"``).

    ``dy`` (MS only) ``= √2 γ (1 − γ²)/√K``.

    Parameters
    ----------
    %(pair)s
    %(lpsd)s
    type : {"MS", "C"}
        Magnitude-squared coherence in [0, 1] (default) or complex coherence,
        case-insensitive.
    %(plan)s
    convention : {"pyltpda", "ltpda"}
        For ``type="C"``: ``"pyltpda"`` gives ``Sxy/√(Sxx Syy)`` with
        ``Sxy = ⟨conj(X)·Y⟩``, equal to the Welch :func:`cohere`; ``"ltpda"``
        gives LTPDA's ``lcohere``, the complex conjugate (LTPDA's own Welch
        ``cohere`` agrees with pyltpda's).  No effect on ``"MS"``.

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.TimeSeries.randn(fs=10, nsecs=2000, seed=10)
    >>> c = a.lcohere(a, jdes=50)
    >>> bool(abs(c.y - 1).max() < 1e-12)
    True
    """
    if not isinstance(type, str) or type.upper() not in ("MS", "C"):
        raise ParameterError(f"type={type!r} must be 'MS' (magnitude squared) or 'C' (complex)")
    kind = type.upper()
    convention = check_convention(convention)
    x, y = check_pair(ts, other, "lcohere")
    fs = sampling_rate(ts, "lcohere")
    sums, p, info = _run(x, y, fs, kdes=kdes, jdes=jdes, kmin=kmin, lmin=lmin, win=win, olap=olap,
                         order=order, plan=plan, fmin=fmin, fmax=fmax, progress=progress, desc="lcohere")
    g2 = _coh2(sums)
    info["type"] = kind
    if kind == "MS":
        val, dy = g2, np.sqrt(2.0 * g2) * (1.0 - g2) / np.sqrt(p.K)
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            val = (sums[:, 4] + 1j * sums[:, 5]) / np.sqrt(sums[:, 0] * sums[:, 2])
        val, dy = np.where(np.isfinite(val), val, 0.0), None
        if convention == "ltpda":
            val = val.conj()
    return FrequencySeries._build(val, f=p.f, yunits="", fs=fs, dy=dy, enbw=_enbw(sums, fs),
                                  navs=_frozen(p.K), name=derived("lcohere", ts.name, other.name), procinfo=info)

