"""Infinite-impulse-response filters (LTPDA ``miir``), stored as second-order sections."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy import signal

from pyltpda._docs import fill_doc
from pyltpda._methods import MIIRMethods
from pyltpda.errors import InvalidObjectError, ParameterError
from pyltpda.filters import _design
from pyltpda.history.registry import operation
from pyltpda.models.base import TransferObject
from pyltpda.objects.base import as_subclass, readonly
from pyltpda.validation import as_bool, as_float, as_float_array, as_str, as_unit

#: The metadata parameters of every filter constructor.
FILTER_META_DOC = """iunits, ounits : str or astropy unit
    Units of the filter's input and output (default ``""``); filtering a series in
    ``iunits`` gives ``ounits``.
name, description : str
    Free text kept with the filter (default ``""``)."""

__all__ = ["MIIR"]


class DigitalFilter(TransferObject):
    """Base of digital filters: a sampling frequency and a state vector."""

    __slots__ = ("_fs",)
    _fs: float

    # ``f1 * f2`` is a series bank (f1 then f2), ``f1 + f2`` a parallel one: both are the
    # recorded FilterBank constructor.
    def __mul__(self, other: Any) -> Any:
        return self._bank(other, "series")

    def __add__(self, other: Any) -> Any:
        return self._bank(other, "parallel")

    def _bank(self, other: Any, mode: str) -> Any:
        from pyltpda.filters.bank import FilterBank

        if not isinstance(other, DigitalFilter):
            return NotImplemented
        return FilterBank([self, other], mode=mode)

    @property
    def fs(self) -> float:
        """Sampling frequency (Hz) the filter is designed for."""
        return self._fs

    def _default_band(self) -> tuple[float, float]:
        return self._fs / 1e4, self._fs / 2

    def _fs_of_response(self) -> float | None:
        return self._fs

    @property
    def state_size(self) -> int:  # pragma: no cover - overridden
        """Length of the flat state vector ``filter`` reports in ``procinfo["state"]``."""
        raise NotImplementedError

    def _apply(self, x: np.ndarray, state: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError  # pragma: no cover

    def _steady_state(self, x0: Any) -> np.ndarray:
        raise NotImplementedError  # pragma: no cover

    def _dc_gain(self) -> complex:
        return complex(self._response(np.array([0.0]))[0])


class MIIR(DigitalFilter, MIIRMethods):
    """A digital IIR filter, stored and applied as second-order sections (``sos``).

    Each row of ``sos`` is ``[b0, b1, b2, a0, a1, a2]`` (scipy's layout): the
    section is ``(b0 + b1 z⁻¹ + b2 z⁻²) / (a0 + a1 z⁻¹ + a2 z⁻²)``; ``b`` is the
    numerator and ``a`` the denominator, as in scipy and MATLAB.  LTPDA's
    ``miir`` names them the other way round (its ``a`` is the numerator, its
    ``b`` the denominator): LTPDA ``miir.a`` = ``MIIR.b``, LTPDA ``miir.b`` = ``MIIR.a``.

    Parameters
    ----------
    sos : array_like, shape (n, 6), optional
        Second-order sections.
    b, a : array_like, optional
        Numerator and denominator in z⁻¹ (scipy naming), instead of ``sos``.
    fs : float
        Sampling frequency (Hz).
    iunits, ounits : str or unit
    name, description : str

    Attributes
    ----------
    sos : ndarray (n, 6)
    b, a : ndarray
        Numerator and denominator polynomials in z⁻¹ (computed from ``sos``).
    numerator, denominator : ndarray
        The same as ``b`` and ``a``.

    Examples
    --------
    >>> import pyltpda as lt
    >>> f = lt.MIIR(b=[0.5, 0.5], a=[1.0], fs=10.0)
    >>> f.resp([0.0]).y[0]
    np.complex128(1+0j)
    >>> lp = lt.MIIR.lowpass(order=4, fc=1.0, fs=10.0)
    >>> lp.sos.shape
    (2, 6)
    """

    __slots__ = ("_sos",)
    _sos: np.ndarray

    def __new__(cls, sos: Any = None, *, b: Any = None, a: Any = None, fs: float, iunits: Any = "",
                ounits: Any = "", name: str = "", description: str = "") -> MIIR:
        return as_subclass(_miir_op(_arr(sos), b=_arr(b), a=_arr(a), fs=fs, iunits=iunits, ounits=ounits, name=name,
                        description=description), cls)

    @classmethod
    def _build(cls, *, sos: Any, fs: float, iunits: Any = "", ounits: Any = "", name: str = "",
               description: str = "") -> MIIR:
        arr = np.atleast_2d(np.asarray(sos, dtype=float))
        if arr.ndim != 2 or arr.shape[1] != 6 or arr.shape[0] < 1:
            raise ParameterError(f"sos must have shape (n, 6), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ParameterError("sos contains a non-finite coefficient")
        if np.any(arr[:, 3] == 0):
            raise ParameterError("sos: every section needs a0 != 0")
        arr = arr.copy()
        arr[:, :3] /= arr[:, 3:4]
        arr[:, 3:] /= arr[:, 3:4]
        return cls._make(sos=readonly(arr), fs=_design.check_fs(fs), iunits=as_unit(iunits, "iunits"),
                         ounits=as_unit(ounits, "ounits"), name=name, description=description)

    @property
    def sos(self) -> np.ndarray:
        """Second-order sections ``[b0, b1, b2, 1, a1, a2]`` per row (read-only)."""
        return self._sos

    @property
    def b(self) -> np.ndarray:
        """Numerator polynomial in z⁻¹ (scipy/MATLAB ``b``; LTPDA's ``miir.a``)."""
        return _trim_trailing(signal.sos2tf(self._sos)[0])

    @property
    def a(self) -> np.ndarray:
        """Denominator polynomial in z⁻¹ (scipy/MATLAB ``a``; LTPDA's ``miir.b``)."""
        return _trim_trailing(signal.sos2tf(self._sos)[1])

    numerator = b
    denominator = a

    @property
    def order(self) -> int:
        """Number of poles (nonzero denominator degree summed over sections)."""
        n = 0
        for row in self._sos:
            n += 2 if row[5] != 0 else (1 if row[4] != 0 else 0)
        return n

    def zpk(self) -> tuple[np.ndarray, np.ndarray, float]:
        """Digital (z-plane) zeros, poles and gain, scipy's ``sos2zpk``."""
        z, p, k = signal.sos2zpk(self._sos)
        return z, p, float(k)

    @property
    def state_size(self) -> int:
        return 2 * self._sos.shape[0]

    def _response(self, f: np.ndarray) -> np.ndarray:
        return _design.sos_response(self._sos, f, self._fs)

    def _apply(self, x: np.ndarray, state: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        zi = None if state is None else np.asarray(state).reshape(self._sos.shape[0], 2)
        y, zf = _design.apply_sos(self._sos, x, zi)
        return y, zf.reshape(-1)

    def _steady_state(self, x0: Any) -> np.ndarray:
        return (signal.sosfilt_zi(self._sos) * x0).reshape(-1)

    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        meta = self._common_meta()
        meta["fs"] = self._fs
        return meta, {"sos": self._sos}

    @classmethod
    def _from_state(cls, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> MIIR:
        try:
            return cls._build(sos=arrays["sos"], fs=meta["fs"], **cls._common_from_meta(meta))
        except (KeyError, ParameterError) as exc:
            raise InvalidObjectError(f"bad MIIR state: {exc}") from None

    def _summary(self) -> dict[str, Any]:
        s = super()._summary()
        s.update(fs=f"{self._fs:g} Hz", order=self.order, sections=self._sos.shape[0])
        return s

    def __repr__(self) -> str:
        return (f"<MIIR {self.name!r}: order {self.order}, {self._sos.shape[0]} sections, "
                f"fs={self._fs:g} Hz, {self._units_text()}>")


def _trim_trailing(c: np.ndarray) -> np.ndarray:
    nz = np.flatnonzero(c)
    return c[: nz[-1] + 1] if nz.size else c[:1]


def _arr(value: Any) -> Any:
    if value is None or (isinstance(value, np.ndarray) and not value.flags.writeable):
        return value
    if isinstance(value, list | tuple | np.ndarray):
        arr = np.asarray(value)
        if arr.dtype.kind in "biuf":
            return readonly(arr.astype(float))
    return value


@operation("MIIR", category="filters", script="function:lt.MIIR")
@fill_doc(meta=FILTER_META_DOC)
def _miir_op(sos: Any = None, *, b: Any = None, a: Any = None, fs: float, iunits: Any = "",
             ounits: Any = "", name: str = "", description: str = "") -> MIIR:
    """Make an IIR filter from second-order sections or b/a (see :class:`pyltpda.MIIR`).

    Parameters
    ----------
    sos : array_like, shape (n, 6), optional
        Second-order sections ``[b0, b1, b2, a0, a1, a2]`` (scipy's layout), finite, each
        with ``a0 != 0`` (sections are normalised to ``a0 = 1``).
    b, a : array_like, optional
        Numerator and denominator coefficients in powers of z⁻¹ (scipy and MATLAB naming;
        LTPDA's ``miir`` swaps the names), finite, ``a[0] != 0``; ``a`` defaults to
        ``[1]`` (an FIR).  Give ``sos`` or ``b``/``a``, not both.
    fs : float or Quantity
        Sampling frequency in Hz, > 0 and finite.
    %(meta)s
    """
    if sos is None:
        if b is None:
            raise ParameterError("MIIR: give sos, or b (numerator) and a (denominator)")
        bb = as_float_array(b, "b", ndim=None, opname="MIIR").reshape(-1)
        aa = as_float_array(a if a is not None else [1.0], "a", ndim=None, opname="MIIR").reshape(-1)
        if aa[0] == 0:
            raise ParameterError(f"MIIR: a[0]={float(aa[0])!r} must be non-zero")
        n = max(bb.size, aa.size)
        if n <= 3:
            bb = np.pad(bb, (0, 3 - bb.size))
            aa = np.pad(aa, (0, 3 - aa.size))
            sos = np.concatenate([bb, aa])[None, :]
        else:
            sos = signal.tf2sos(bb, aa)
    elif b is not None or a is not None:
        raise ParameterError("MIIR: give either sos or b/a, not both")
    return MIIR._build(sos=sos, fs=fs, iunits=iunits, ounits=ounits, name=name, description=description)


def _designed(kind: str, btype: str, ncorners: int):
    def design(*, order: int, fc: Any, fs: float, gain: float = 1.0, type: str = "butter",
               ripple: float = 0.5, attenuation: float = 60.0, iunits: Any = "", ounits: Any = "",
               name: str = "") -> MIIR:
        fs_v = _design.check_fs(fs)
        n = _design.check_order(order)
        corners = _design.check_corners(fc, fs_v, ncorners)
        g = as_float(gain, "gain", opname=f"MIIR.{kind}")
        sos = _design.iir_design(n, corners, fs_v, btype, type, ripple, attenuation)
        sos[0, :3] *= g
        return MIIR._build(sos=sos, fs=fs_v, iunits=iunits, ounits=ounits,
                           name=name or f"{kind}({type}, order {n})")

    design.__name__ = kind
    design.__doc__ = f"""A {kind} IIR filter (Butterworth by default).

    Parameters
    ----------
    order : int
        Filter order (of the prototype; band filters have twice as many poles).
    fc : {'float' if ncorners == 1 else '(float, float)'}
        Corner frequenc{'y' if ncorners == 1 else 'ies (f1, f2)'} in Hz, below fs/2.
    fs : float
        Sampling frequency (Hz), > 0 and finite.
    gain : float
        Pass-band gain, finite (default 1), in ``ounits / iunits``.
    type : str
        ``"butter"`` (default), ``"cheby1"`` (pass-band ``ripple`` dB), ``"cheby2"``
        (stop-band ``attenuation`` dB), ``"ellip"`` (both) or ``"bessel"``.
    ripple : float
        Peak-to-peak pass-band ripple in dB of ``"cheby1"`` and ``"ellip"``, > 0 and
        finite (default 0.5; checked for every type).
    attenuation : float
        Minimum stop-band attenuation in dB of ``"cheby2"`` and ``"ellip"``, > 0 and
        finite (default 60; checked for every type).
    iunits, ounits : str or astropy unit
        Units of the filter's input and output (default ``""``).
    name : str
        Name of the filter (default: made from the kind, type and order).

    Examples
    --------
    >>> import pyltpda as lt
    >>> f = lt.MIIR.{kind}(order=2, fc={'1.0' if ncorners == 1 else '(1.0, 2.0)'}, fs=10.0)
    >>> f.fs
    10.0
    """
    return design


miir_lowpass = operation("miir_lowpass", category="filters", constructor_of=MIIR, method_name="lowpass")(
    _designed("lowpass", "lowpass", 1))
miir_highpass = operation("miir_highpass", category="filters", constructor_of=MIIR, method_name="highpass")(
    _designed("highpass", "highpass", 1))
miir_bandpass = operation("miir_bandpass", category="filters", constructor_of=MIIR, method_name="bandpass")(
    _designed("bandpass", "bandpass", 2))
miir_bandreject = operation("miir_bandreject", category="filters", constructor_of=MIIR, method_name="bandreject")(
    _designed("bandreject", "bandstop", 2))


def discretise(model: Any, fs: float, prewarp: float | None = None, *, ignore_delay: bool = False,
               method: str = "bilinear", fmax: float | None = None) -> MIIR:
    """Discretise a continuous model (no history; used by ``filter`` too)."""
    from pyltpda.models.base import TransferModel

    if not isinstance(model, TransferModel):
        raise ParameterError(f"model must be a PZModel, Rational or ParFrac, got {type(model).__name__}")
    if method not in ("bilinear", "fit"):
        raise ParameterError(f"method={method!r} must be 'bilinear' or 'fit'")
    fs_v = _design.check_fs(fs)
    z, p, k = model.zpk()
    if len(z) > len(p):
        raise ParameterError(f"the model has {len(z)} zeros but {len(p)} poles: an improper model has "
                             "no IIR equivalent")
    procinfo: dict[str, Any] = {"method": method}
    if method == "fit":
        top = 0.1 * fs_v if fmax is None else float(fmax)
        if not np.isfinite(top) or top <= 0 or top >= fs_v / 2:
            raise ParameterError(f"fmax={fmax!r} must be between 0 and fs/2={fs_v / 2:g} Hz")
        roots = np.concatenate([z, p])
        rf = np.abs(roots[roots != 0]) / (2 * np.pi)
        low = float(rf.min()) / 10 if rf.size else top / 1e4
        delay = 0.0 if ignore_delay else model.delay
        if delay < 0:
            raise ParameterError(f"the model's delay={delay!r} s is negative (non-causal)")
        whole = int(np.floor(delay * fs_v + 1e-9))
        frac = delay - whole / fs_v

        def response(f: np.ndarray) -> np.ndarray:
            h = _tf_response(model, f)
            return h * np.exp(-2j * np.pi * f * frac) if frac else h

        sos, err = _design.fitted_sos(response, p, fs_v, top, low)
        if whole:
            none = np.zeros(0, dtype=complex)
            sos = np.vstack([sos, _design.bilinear_sos(none, none, 1.0, fs_v, None, whole)])
        procinfo.update(fmax=top, max_relative_error=err)
    else:
        nd = 0
        if model.delay and not ignore_delay:
            samples = model.delay * fs_v
            if samples < 0:
                raise ParameterError(f"the model's delay={model.delay!r} s is negative (non-causal); use "
                                     "ignore_delay=True or fftfilt")
            if abs(samples - round(samples)) > 1e-9 * max(1.0, abs(samples)):
                raise ParameterError(f"the model's delay={model.delay!r} s is not a whole number of samples "
                                     f"at fs={fs_v:g} Hz; use method='fit', ignore_delay=True, "
                                     "MFIR.from_model or fftfilt")
            nd = round(samples)
        sos = _design.bilinear_sos(z, p, k, fs_v, prewarp, nd)
        if prewarp is not None:
            procinfo["prewarp"] = float(prewarp)
    return MIIR._make(sos=readonly(_normalised(sos)), fs=fs_v, iunits=model.iunits, ounits=model.ounits,
                      name=model.name, description=model.description, procinfo=procinfo)


def _tf_response(model: Any, f: np.ndarray) -> np.ndarray:
    """The model's response without its delay."""
    return model._response(f) * np.exp(2j * np.pi * np.asarray(f) * model.delay) if model.delay \
        else model._response(f)


def _normalised(sos: np.ndarray) -> np.ndarray:
    out = np.array(sos, dtype=float)
    out[:, :3] /= out[:, 3:4]
    out[:, 3:] /= out[:, 3:4]
    if not np.all(np.isfinite(out)):
        raise ParameterError("the discretised filter has non-finite coefficients")
    return out


@operation("miir_from_model", category="filters", constructor_of=MIIR, method_name="from_model")
def from_model(model: Any, *, fs: float, prewarp: float | None = None, method: str = "bilinear",
               fmax: float | None = None, ignore_delay: bool = False, name: str = "") -> MIIR:
    """An IIR filter from a PZModel, Rational or ParFrac.

    ``method="bilinear"`` (default, LTPDA's way): the bilinear transform.  With
    ``prewarp=f_w`` (Hz, below fs/2) the frequency axis is pre-warped so the
    digital response equals the analog one exactly at f_w; without it the plain
    transform is used (exact at DC).  Elsewhere the digital response at f is the
    analog one at f_a = (c/2π) tan(π f/fs) (c = 2 fs, or 2π f_w / tan(π f_w/fs)),
    so the relative error grows as the slope of the response times (π f/fs)²/3.
    A delay that is a whole number of samples becomes z⁻ⁿ sections.

    ``method="fit"``: the poles are mapped exactly (z = e^{p/fs}) and a numerator
    of degree order + 2 is fitted (linear least squares, relative error) to the
    analog response, including a fractional delay, from a decade below the
    lowest root to ``fmax`` (default fs/10).  Typically 10–1000 times closer to
    the analog model than the bilinear transform below fmax (e.g. ~4e-5 relative
    up to fs/20 for a two-pole, one-zero model); the closer fmax is to Nyquist the
    worse, since a real digital filter's response is real at Nyquist.
    ``procinfo["max_relative_error"]`` reports the fit on its grid.

    Parameters
    ----------
    model : PZModel, Rational or ParFrac
        A proper continuous model (no more zeros than poles), with a delay ≥ 0.
    fs : float or Quantity
        Sampling frequency of the filter in Hz, > 0 and finite.
    prewarp : float, optional
        Pre-warping frequency f_w of the bilinear transform in Hz, in (0, fs/2); default
        None: the plain transform.
    method : {"bilinear", "fit"}
        The discretisation (see above; default ``"bilinear"``).
    fmax : float, optional
        Upper end of the fitted band of ``method="fit"`` in Hz, in (0, fs/2) (default
        fs/10).
    ignore_delay : bool
        Drop the model's delay (default False: a whole number of samples becomes z⁻ⁿ
        sections with ``"bilinear"``, any delay is fitted with ``"fit"``).
    name : str
        Name of the filter (default: the model's name).

    Examples
    --------
    >>> import pyltpda as lt
    >>> m = lt.PZModel(gain=1.0, poles=[(0.5, 2.0)])
    >>> f = lt.MIIR.from_model(m, fs=10.0, prewarp=0.5)
    >>> bool(abs(f.resp([0.5]).y[0] - m.resp([0.5]).y[0]) < 1e-12)
    True
    >>> g = lt.MIIR.from_model(m, fs=10.0, method="fit")
    >>> bool(g.procinfo["max_relative_error"] < 1e-4)
    True
    """
    if prewarp is not None:
        prewarp = as_float(prewarp, "prewarp", finite=False, opname="MIIR.from_model")  # range: below
    if fmax is not None:
        fmax = as_float(fmax, "fmax", minimum=0, low="exclusive", opname="MIIR.from_model")
    ignore_delay = as_bool(ignore_delay, "ignore_delay", opname="MIIR.from_model")
    name = as_str(name, "name", opname="MIIR.from_model")
    out = discretise(model, fs, prewarp, ignore_delay=ignore_delay, method=method, fmax=fmax)
    return out._replace(name=name or out.name or "from_model")
