"""System-identification injections and the LPF / LISA requirement curves."""

from __future__ import annotations

from typing import Any

import astropy.units as u
import numpy as np

from pyltpda.errors import ParameterError
from pyltpda.history.registry import operation
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.timeseries import TimeSeries, as_time
from pyltpda.validation import as_bool, as_float, as_float_array, check_size, one_of

__all__ = ["INJECTION_AMPLITUDES", "injection", "requirement"]

#: Burst amplitudes (m) of the reconstructed sine trains, read off the LTPDA training figures
#: (LTPDA training session 2, topics 4.2 and 5.3; approximate): burst k has frequency 2^(k-1) / 1200 s and lasts 1200 s.
INJECTION_AMPLITUDES: dict[str, tuple[float, ...]] = {
    "x1": (1.0e-6, 1.0e-6, 1.0e-6, 1.0e-6, 0.59e-6, 0.29e-6, 0.15e-6),
    "x12": (0.80e-6, 0.48e-6, 0.19e-6, 0.09e-6, 0.10e-6, 0.18e-6, 0.46e-6),
}
BURST = 1200.0
#: Start of the training's system-identification experiment (LTPDA training topic 5.3).
T0 = "2012-01-17T17:04:11.529"


@operation("lpf_injection", category="lpf", script="function:lt.lpf.injection")
def injection(channel: str = "x1", *, fs: float = 10.0, gaps: float = 700.0, t0: Any = T0,
              pre: float = 0.0, post: float = 0.0) -> TimeSeries:
    """A reconstruction of the system-identification sine trains (TN-3045 signals 1.1, 1.2).

    Seven sine bursts of 1200 s, burst k at f_k = 2^(k−1)/1200 s (0.83 … 53 mHz, an integer
    number of cycles, starting and ending at zero), with the amplitudes read off LTPDA's
    training figures (``INJECTION_AMPLITUDES``; approximate), separated by ``gaps``.  Meant
    for ``GUIDANCE.ifo_x1`` (``channel="x1"``) or ``GUIDANCE.ifo_x12`` (``"x12"``).  The
    original signal definitions (S2-UTN-TN-3045) are not public: this is a reconstruction.

    Parameters
    ----------
    channel : {"x1", "x12"}
        Which amplitude table.
    fs : float
        Sampling frequency (Hz).
    gaps : float
        Quiet time (s) before the first burst, between bursts and after the last.
    t0 : time
        Absolute start time (UTC); default the training experiment's.
    pre, post : float
        Extra zeros (s) before and after (the training padded 20 000 s before, 2 000 s after).

    Returns
    -------
    TimeSeries
        In m.

    Examples
    --------
    >>> import pyltpda as lt
    >>> s = lt.lpf.injection("x12", gaps=100)
    >>> s.nsecs, s.yunits, round(float(abs(s.y).max()) * 1e6, 2)
    (9200.0, Unit("m"), 0.8)
    """
    op = "injection"
    channel = one_of(channel, "channel", ("x1", "x12"), opname=op)
    fs = as_float(fs, "fs", minimum=0.0, low="exclusive", unit="Hz", opname=op)
    gaps = as_float(gaps, "gaps", minimum=0.0, unit="s", opname=op)
    pre = as_float(pre, "pre", minimum=0.0, unit="s", opname=op)
    post = as_float(post, "post", minimum=0.0, unit="s", opname=op)
    check_size(round((7 * BURST + 8 * gaps + pre + post) * fs), f"fs={fs!r} Hz x the duration", opname=op)
    nb = round(BURST * fs)
    if abs(nb - BURST * fs) > 1e-9 or nb < 2:
        raise ParameterError(f"injection: fs={fs!r} Hz must give a whole number of samples per burst")
    if fs < 2 * 64 / BURST * 4:
        raise ParameterError(f"injection: fs={fs!r} Hz is too low for the 53 mHz burst")
    ng, npre, npost = (round(x * fs) for x in (gaps, pre, post))
    parts = [np.zeros(npre + ng)]
    t = np.arange(nb) / fs
    for k, amp in enumerate(INJECTION_AMPLITUDES[channel]):
        parts.append(amp * np.sin(2 * np.pi * (2**k / BURST) * t))
        parts.append(np.zeros(ng))
    parts.append(np.zeros(npost))
    y = np.concatenate(parts)
    return TimeSeries._build(y, fs=fs, t0=as_time(t0), yunits="m", name=f"injection_{channel}",
                             description=f"reconstructed TN-3045 sine train for GUIDANCE.ifo_{channel}")


def _freq_arg(f: Any) -> np.ndarray:
    if f is None:
        return np.logspace(-4, 0, 200)
    if isinstance(f, FrequencySeries):
        f = f.f
    arr = as_float_array(f, "f", unit=u.Hz, ndim=None, finite=False, opname="requirement").reshape(-1)
    if arr.size == 0 or not np.all(np.isfinite(arr)) or np.any(arr <= 0) or np.any(np.diff(arr) <= 0):
        raise ParameterError("requirement: f must be positive, increasing frequencies in Hz")
    return arr


@operation("lpf_requirement", category="lpf", script="function:lt.lpf.requirement")
def requirement(which: str = "LPF", f: Any = None, *, differential: bool = True) -> FrequencySeries:
    """A requirement on the acceleration-noise ASD, to plot beside a Δg ASD.

    ``"LPF"``: S_Δg^½ ≤ 3·10⁻¹⁴ [1 + (f / 3 mHz)²] m s⁻² Hz⁻¹ᐟ² (its band is 1–30 mHz).
    ``"LISA"``: the single-test-mass 3·10⁻¹⁵ √(1 + (0.4 mHz/f)²) √(1 + (f/8 mHz)⁴)
    m s⁻² Hz⁻¹ᐟ², times √2 for a differential measurement between two test masses
    (``differential``, default True, as LPF plotted it beside Δg).

    Parameters
    ----------
    which : {"LPF", "LISA"}
        The curve.
    f : array_like or FrequencySeries, optional
        Frequencies (Hz); default 200 log-spaced from 0.1 mHz to 1 Hz.
    differential : bool
        LISA only: multiply by √2.

    Returns
    -------
    FrequencySeries
        In m s⁻² Hz⁻¹ᐟ².

    Examples
    --------
    >>> import pyltpda as lt
    >>> r = lt.lpf.requirement("LPF", [3e-3])
    >>> float(r.y[0])
    6e-14
    """
    arr = _freq_arg(f)
    differential = as_bool(differential, "differential", opname="requirement")
    key = one_of(which, "which", ("LPF", "LISA"), opname="requirement")
    if key == "LPF":
        y = 3e-14 * (1 + (arr / 3e-3) ** 2)
        desc = "LPF requirement 3e-14 [1 + (f/3 mHz)^2] (1-30 mHz)"
    elif key == "LISA":
        y = 3e-15 * np.sqrt(1 + (0.4e-3 / arr) ** 2) * np.sqrt(1 + (arr / 8e-3) ** 4)
        if differential:
            y = y * np.sqrt(2.0)
        desc = "LISA single-TM requirement" + (" x sqrt(2) (differential)" if differential else "")
    else:
        raise ParameterError(f"requirement: which={which!r} must be 'LPF' or 'LISA'")
    return FrequencySeries._build(y, f=arr, yunits="m s^-2 Hz^-1/2", name=f"{key} requirement",
                                  description=desc)
