"""Finite-impulse-response filters (LTPDA ``mfir``)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy import signal

from pyltpda._docs import fill_doc
from pyltpda._methods import MFIRMethods
from pyltpda.errors import InvalidObjectError, ParameterError
from pyltpda.filters import _design
from pyltpda.filters.miir import FILTER_META_DOC, DigitalFilter, _arr
from pyltpda.history.registry import operation
from pyltpda.models.rational import ParFrac
from pyltpda.objects.base import as_subclass, readonly
from pyltpda.validation import as_bool, as_float, as_unit

__all__ = ["MFIR"]


class MFIR(DigitalFilter, MFIRMethods):
    """A digital FIR filter: ``y[n] = Σ_k h[k] x[n − k]``.

    Parameters
    ----------
    h : array_like
        The taps (impulse response); scipy's ``b`` with ``a = [1]``.
    fs : float
        Sampling frequency (Hz).
    iunits, ounits : str or unit
    name, description : str

    Examples
    --------
    >>> import pyltpda as lt
    >>> f = lt.MFIR([0.25, 0.5, 0.25], fs=10.0)
    >>> f.resp([0.0]).y[0].real
    np.float64(1.0)
    >>> lt.MFIR.lowpass(ntaps=31, fc=1.0, fs=10.0).ntaps
    31
    """

    __slots__ = ("_h",)
    _h: np.ndarray

    def __new__(cls, h: Any, *, fs: float, iunits: Any = "", ounits: Any = "", name: str = "",
                description: str = "") -> MFIR:
        return as_subclass(_mfir_op(_arr(h), fs=fs, iunits=iunits, ounits=ounits, name=name, description=description), cls)

    @classmethod
    def _build(cls, *, h: Any, fs: float, iunits: Any = "", ounits: Any = "", name: str = "",
               description: str = "") -> MFIR:
        arr = np.atleast_1d(np.asarray(h, dtype=float))
        if arr.ndim != 1 or arr.size < 1:
            raise ParameterError(f"h must be a non-empty 1-D array of taps, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ParameterError("h contains a non-finite tap")
        return cls._make(h=readonly(arr), fs=_design.check_fs(fs), iunits=as_unit(iunits, "iunits"),
                         ounits=as_unit(ounits, "ounits"), name=name, description=description)

    @property
    def h(self) -> np.ndarray:
        """The taps (read-only)."""
        return self._h

    b = h

    @property
    def a(self) -> np.ndarray:
        """Denominator ``[1.0]`` (scipy naming)."""
        return np.array([1.0])

    @property
    def ntaps(self) -> int:
        return int(self._h.size)

    @property
    def state_size(self) -> int:
        return self._h.size - 1

    def _response(self, f: np.ndarray) -> np.ndarray:
        return _design.fir_response(self._h, f, self._fs)

    def _apply(self, x: np.ndarray, state: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        return _design.apply_fir(self._h, x, state)

    def _steady_state(self, x0: Any) -> np.ndarray:
        if self._h.size == 1:
            return np.zeros(0)
        return signal.lfilter_zi(self._h, [1.0]) * x0

    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        meta = self._common_meta()
        meta["fs"] = self._fs
        return meta, {"h": self._h}

    @classmethod
    def _from_state(cls, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> MFIR:
        try:
            return cls._build(h=arrays["h"], fs=meta["fs"], **cls._common_from_meta(meta))
        except (KeyError, ParameterError) as exc:
            raise InvalidObjectError(f"bad MFIR state: {exc}") from None

    def _summary(self) -> dict[str, Any]:
        s = super()._summary()
        s.update(fs=f"{self._fs:g} Hz", ntaps=self.ntaps)
        return s

    def __repr__(self) -> str:
        return f"<MFIR {self.name!r}: {self.ntaps} taps, fs={self._fs:g} Hz, {self._units_text()}>"


@operation("MFIR", category="filters", script="function:lt.MFIR")
@fill_doc(meta=FILTER_META_DOC)
def _mfir_op(h: Any, *, fs: float, iunits: Any = "", ounits: Any = "", name: str = "",
             description: str = "") -> MFIR:
    """Make an FIR filter from its taps (see :class:`pyltpda.MFIR`).

    Parameters
    ----------
    h : array_like
        The taps (impulse response) ``h[0], h[1], ...``, 1-D, finite, at least one:
        ``y[n] = Σ_k h[k] x[n − k]``.
    fs : float or Quantity
        Sampling frequency in Hz, > 0 and finite.
    %(meta)s
    """
    return MFIR._build(h=h, fs=fs, iunits=iunits, ounits=ounits, name=name, description=description)


def _check_ntaps(ntaps: Any) -> int:
    if isinstance(ntaps, bool) or not isinstance(ntaps, int | np.integer) or ntaps < 1:
        raise ParameterError(f"ntaps={ntaps!r} must be an integer >= 1")
    if ntaps > 2**22:
        raise ParameterError(f"ntaps={ntaps!r} is too large (max 2**22)")
    return int(ntaps)


def _check_window(window: Any, ntaps: int) -> Any:
    try:
        signal.get_window(window, max(ntaps, 2), fftbins=False)
    except (ValueError, TypeError) as exc:
        raise ParameterError(f"window={window!r} is not a known window: {exc}") from None
    return tuple(window) if isinstance(window, list) else window


def _fir_design(kind: str, pass_zero: Any, ncorners: int):
    def design(*, ntaps: int, fc: Any, fs: float, window: Any = "hamming", gain: float = 1.0,
               iunits: Any = "", ounits: Any = "", name: str = "") -> MFIR:
        fs_v = _design.check_fs(fs)
        n = _check_ntaps(ntaps)
        corners = _design.check_corners(fc, fs_v, ncorners)
        win = _check_window(window, n)
        if pass_zero in (False, "bandstop") and n % 2 == 0:
            raise ParameterError(f"ntaps={ntaps!r}: a {kind} FIR needs an odd number of taps "
                                 "(an even-length symmetric FIR has a zero at Nyquist)")
        if pass_zero is False and ncorners == 2:
            pz: Any = "bandpass"
        else:
            pz = pass_zero
        g = as_float(gain, "gain", opname=f"MFIR.{kind}")
        h = signal.firwin(n, corners, window=win, pass_zero=pz, fs=fs_v) * g
        return MFIR._build(h=h, fs=fs_v, iunits=iunits, ounits=ounits, name=name or f"{kind} FIR")

    design.__name__ = kind
    design.__doc__ = f"""A linear-phase {kind} FIR by the window method (``scipy.signal.firwin``).

    Parameters
    ----------
    ntaps : int
        Filter length, an integer in [1, 2**22] (odd for highpass and bandreject); the
        delay is (ntaps − 1)/2 samples.
    fc : {'float' if ncorners == 1 else '(float, float)'}
        Corner frequenc{'y' if ncorners == 1 else 'ies (f1 < f2)'} in Hz, in (0, fs/2) (the −6 dB points).
    fs : float
        Sampling frequency in Hz, > 0 and finite.
    window : str or tuple
        Any ``scipy.signal.get_window`` name, e.g. ``"hamming"`` (default),
        ``("kaiser", 8.0)``.
    gain : float
        Pass-band gain, finite (default 1), in ``ounits / iunits``.
    iunits, ounits : str or astropy unit
        Units of the filter's input and output (default ``""``).
    name : str
        Name of the filter (default ``"<kind> FIR"``).

    Examples
    --------
    >>> import pyltpda as lt
    >>> lt.MFIR.{kind}(ntaps=31, fc={'1.0' if ncorners == 1 else '(1.0, 2.0)'}, fs=10.0).ntaps
    31
    """
    return design


mfir_lowpass = operation("mfir_lowpass", category="filters", constructor_of=MFIR, method_name="lowpass")(
    _fir_design("lowpass", True, 1))
mfir_highpass = operation("mfir_highpass", category="filters", constructor_of=MFIR, method_name="highpass")(
    _fir_design("highpass", False, 1))
mfir_bandpass = operation("mfir_bandpass", category="filters", constructor_of=MFIR, method_name="bandpass")(
    _fir_design("bandpass", False, 2))
mfir_bandreject = operation("mfir_bandreject", category="filters", constructor_of=MFIR, method_name="bandreject")(
    _fir_design("bandreject", "bandstop", 2))


@operation("mfir_from_response", category="filters", constructor_of=MFIR,
           method_name="from_response")
def from_response(response: Any, *, ntaps: int, fs: float | None = None, window: Any = "hamming",
                  linear_phase: bool | None = None, name: str = "") -> MFIR:
    """An FIR from a desired frequency response (frequency sampling).

    ``response`` is a FrequencySeries on [0, fs/2] (interpolated linearly).  A
    real response (or ``linear_phase=True``: its magnitude) gives a linear-phase
    filter with that gain and delay (ntaps − 1)/2 samples (``scipy.signal.firwin2``);
    a complex response is taken as the desired causal response: its impulse
    response is truncated to ``ntaps`` with the decaying half of ``window``
    (``window=None``: plain truncation).

    Parameters
    ----------
    response : FrequencySeries
        The desired response (dimensionless gain), at least two frequencies below fs/2;
        frequencies above fs/2 are dropped.
    ntaps : int
        Filter length, an integer in [1, 2**22]; odd for a linear-phase filter whose gain
        at Nyquist is not zero.
    fs : float or Quantity, optional
        Sampling frequency of the filter in Hz, > 0 (default: ``response.fs``).
    window : str, tuple or None
        A ``scipy.signal.get_window`` window (default ``"hamming"``) for the design;
        None: rectangular (linear phase) or plain truncation (complex response).
    linear_phase : bool, optional
        Design from the magnitude with linear phase (True) or from the complex response
        (False); default None: linear phase when the response is real.
    name : str
        Name of the filter (default ``"from_response(<response name>)"``).

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> want = lt.FrequencySeries([1.0, 1.0, 0.0, 0.0], f=[0.0, 1.0, 2.0, 5.0])
    >>> f = lt.MFIR.from_response(want, ntaps=51, fs=10.0)
    >>> bool(abs(abs(f.resp([0.2]).y[0]) - 1) < 0.01)
    True
    """
    from pyltpda.objects.frequencyseries import FrequencySeries

    if not isinstance(response, FrequencySeries):
        raise ParameterError(f"response must be a FrequencySeries, got {type(response).__name__}")
    fs_v = _design.check_fs(fs if fs is not None else response.fs if response.fs else np.nan)
    n = _check_ntaps(ntaps)
    f = np.asarray(response.f, dtype=float)
    y = np.asarray(response.y)
    if f[-1] > fs_v / 2 * (1 + 1e-12):
        keep = f <= fs_v / 2
        f, y = f[keep], y[keep]
    if f.size < 2:
        raise ParameterError("response needs at least two frequencies below fs/2")
    lin = (y.dtype.kind != "c") if linear_phase is None else \
        as_bool(linear_phase, "linear_phase", opname="MFIR.from_response")
    if lin:
        gain = np.abs(y)
        ff = f
        if ff[0] > 0:
            ff, gain = np.concatenate([[0.0], ff]), np.concatenate([[gain[0]], gain])
        if ff[-1] < fs_v / 2:
            ff, gain = np.concatenate([ff, [fs_v / 2]]), np.concatenate([gain, [gain[-1]]])
        if n % 2 == 0 and gain[-1] != 0:
            raise ParameterError(f"ntaps={ntaps!r}: an even-length linear-phase FIR must have zero gain "
                                 "at Nyquist; use an odd ntaps")
        win = _check_window(window if window is not None else "boxcar", n)
        h = signal.firwin2(n, ff, gain, fs=fs_v, window=win)
    else:
        win = None if window is None else _check_window(window, n)
        yc = y.astype(complex)
        ff = f
        if ff[0] > 0:
            ff, yc = np.concatenate([[0.0], ff]), np.concatenate([[yc[0].real], yc])
        h = _design.fir_from_response(ff, yc, fs_v, n, win)
    return MFIR._build(h=h, fs=fs_v, iunits="", ounits="", name=name or f"from_response({response.name})")


@operation("mfir_from_model", category="filters", constructor_of=MFIR, method_name="from_model")
def from_model(model: Any, *, fs: float, ntaps: int, window: Any = None, name: str = "") -> MFIR:
    """An FIR whose taps are a model's impulse response sampled at ``fs`` (impulse invariance).

    ``h[n] = h(n/fs − delay) / fs`` with h(t) the model's impulse response
    (from its partial fractions; half weight at t = 0), truncated to ``ntaps``;
    ``window`` (default none) tapers the truncation with the decaying half of a
    window.  The response matches the model's up to aliasing, ~ (f/fs)² for a
    response that falls as 1/f, and truncation (choose ntaps beyond the decay).

    Parameters
    ----------
    model : PZModel, Rational or ParFrac
        A continuous model with a delay ≥ 0 (units are kept as the filter's).
    fs : float or Quantity
        Sampling frequency in Hz, > 0 and finite.
    ntaps : int
        Filter length, an integer in [1, 2**22].
    window : str, tuple or None
        A ``scipy.signal.get_window`` window whose decaying half tapers the truncation
        (default None: plain truncation).
    name : str
        Name of the filter (default: the model's name).

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> m = lt.PZModel(gain=1.0, poles=[0.5])
    >>> f = lt.MFIR.from_model(m, fs=20.0, ntaps=400)
    >>> bool(abs(f.resp([0.5]).y[0] / m.resp([0.5]).y[0] - 1) < 1e-2)
    True
    """
    from pyltpda.models import _tf
    from pyltpda.models.base import TransferModel

    if not isinstance(model, TransferModel):
        raise ParameterError(f"model must be a PZModel, Rational or ParFrac, got {type(model).__name__}")
    fs_v = _design.check_fs(fs)
    n = _check_ntaps(ntaps)
    win = None if window is None else _check_window(window, n)
    if model.delay < 0:
        # the taps start at t = 0: an advance would silently drop the response before −delay
        raise ParameterError(f"the model's delay={model.delay!r} s is negative (non-causal); an FIR "
                             "cannot advance the signal")
    if isinstance(model, ParFrac):
        r, p, d = model.residues, model.poles, model.direct
    else:
        r, p, d = _tf.zpk_to_parfrac(*model.zpk())
    h = _design.impulse_invariant_taps(np.asarray(r), np.asarray(p), np.asarray(d), model.delay, fs_v, n)
    if win is not None:
        h = h * signal.get_window(win, 2 * n, fftbins=False)[n:]
    return MFIR._build(h=h, fs=fs_v, iunits=model.iunits, ounits=model.ounits,
                       name=name or model.name or "from_model", description=model.description)
