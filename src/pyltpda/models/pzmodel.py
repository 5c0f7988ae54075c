"""Pole-zero models (LTPDA ``pzmodel``)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from pyltpda._docs import MODEL_META_DOC, fill_doc
from pyltpda._methods import PZModelMethods
from pyltpda.errors import InvalidObjectError, ParameterError
from pyltpda.history.registry import operation
from pyltpda.models import _tf
from pyltpda.models.base import TransferModel
from pyltpda.objects.base import as_subclass, readonly
from pyltpda.validation import as_unit

__all__ = ["PZModel"]


def _finite(value: Any, what: str) -> float:
    if isinstance(value, bool | np.bool_):  # float(True) is 1.0: a flag given for a number
        raise ParameterError(f"{what}={value!r} must be a real number, not a bool")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{what}={value!r} must be a real number") from None
    if not np.isfinite(v):
        raise ParameterError(f"{what}={value!r} must be finite")
    return v


class PZModel(TransferModel, PZModelMethods):
    """A continuous-time pole-zero model with LTPDA's conventions.

    The response is ``gain · Π(zero factors) / Π(pole factors) · exp(−2πi f delay)``:

    * a real pole/zero at ``f`` Hz gives the factor ``1 + i f'/f`` (f' the evaluation
      frequency), i.e. the s-plane root ``−2πf``; negative ``f`` gives a
      right-half-plane root;
    * a pair ``(f, Q)`` gives ``1 − f'²/f² + i f'/(f Q)``, the roots
      ``−ω0/(2Q) ± iω0 sqrt(1 − 1/(4Q²))`` (ω0 = 2πf); Q < 0.5 splits into two
      real roots; Q must be > 0;
    * a complex number is an s-plane root in rad/s; its conjugate is added;
    * a root at the origin (``f = 0``) contributes ``s`` (zero) or ``1/s`` (pole).

    so ``gain`` is the DC gain (of the part without roots at the origin).

    Parameters
    ----------
    gain : float
        DC gain.
    poles, zeros : sequence
        Each entry f (Hz), (f, Q), or a complex s-plane root (rad/s).
    delay : float
        Pure delay (s).
    iunits, ounits : str or unit
        Units of input and output; the response has units ounits/iunits.
    name, description : str

    Attributes
    ----------
    gain : float
        The DC gain.
    poles, zeros : list
        LTPDA descriptions: f for a real root, (f, Q) for a complex pair.
    poles_s, zeros_s : ndarray of complex
        The s-plane roots (rad/s), every conjugate included.
    k : float
        The zpk gain, ``H(s) = k Π(s − z)/Π(s − p)``; see :meth:`zpk`.

    Examples
    --------
    >>> import pyltpda as lt
    >>> m = lt.PZModel(gain=1.0, poles=[1.0], iunits="V", ounits="m")
    >>> r = m.resp([1.0])
    >>> float(round(abs(r.y[0]) ** 2, 12)), r.yunits
    (0.5, Unit("m / V"))
    >>> lt.PZModel(poles=[(1.0, 10.0)]).resp([1.0]).y[0].imag.round(10)
    np.float64(-10.0)
    """

    __slots__ = ("_gain", "_poles_s", "_poles_spec", "_zeros_s", "_zeros_spec")
    _gain: float
    _poles_s: np.ndarray
    _zeros_s: np.ndarray
    _poles_spec: tuple[tuple[Any, ...], np.ndarray] | None  # (as given, the roots made from it)
    _zeros_spec: tuple[tuple[Any, ...], np.ndarray] | None

    def __new__(cls, gain: float = 1.0, poles: Any = (), zeros: Any = (), delay: float = 0.0,
                iunits: Any = "", ounits: Any = "", name: str = "", description: str = "") -> PZModel:
        return as_subclass(_pzmodel_op(gain=gain, poles=_record(poles), zeros=_record(zeros), delay=delay,
                           iunits=iunits, ounits=ounits, name=name, description=description), cls)

    @classmethod
    def _build(cls, *, gain: float, poles_s: np.ndarray, zeros_s: np.ndarray, delay: float,
               iunits: Any, ounits: Any, name: str = "", description: str = "",
               poles_spec: Any = None, zeros_spec: Any = None) -> PZModel:
        """Validate and build (no history); ``*_spec``: the user's specification, kept for
        the accessors (the roots are derived from it)."""
        gain = _finite(gain, "gain")
        delay = _finite(delay, "delay")
        poles_s = readonly(_tf.clean_conjugates(_tf.as_complex_vector(poles_s, "poles")))
        zeros_s = readonly(_tf.clean_conjugates(_tf.as_complex_vector(zeros_s, "zeros")))
        pspec, zspec = _spec(poles_spec), _spec(zeros_spec)
        # Each specification is kept with the very roots array made from it: a copy whose roots
        # change (simplify, ...) no longer matches and falls back to the roots.
        return cls._make(gain=gain, poles_s=poles_s, zeros_s=zeros_s, delay=delay,
                         iunits=as_unit(iunits, "iunits"), ounits=as_unit(ounits, "ounits"), name=name,
                         description=description, poles_spec=None if pspec is None else (pspec, poles_s),
                         zeros_spec=None if zspec is None else (zspec, zeros_s))

    def _given(self, which: str) -> tuple[Any, ...] | None:
        """The specification as given, while the roots are still the ones made from it."""
        entry = getattr(self, f"_{which}_spec", None)
        if entry is None or entry[1] is not getattr(self, f"_{which}_s"):
            return None
        return entry[0]

    # -- accessors --------------------------------------------------------------------------
    @property
    def gain(self) -> float:
        """The DC gain (LTPDA's ``gain``)."""
        return self._gain

    @property
    def poles_s(self) -> np.ndarray:
        """s-plane poles (rad/s, complex, conjugates included, read-only)."""
        return self._poles_s

    @property
    def zeros_s(self) -> np.ndarray:
        """s-plane zeros (rad/s, complex, conjugates included, read-only)."""
        return self._zeros_s

    @property
    def poles(self) -> list[Any]:
        """Poles in LTPDA's form, as they were given: f (Hz) for a real pole, (f, Q) for a complex
        pair (a pair with Q < 0.5 stays (f, Q): ``poles_s`` has its two real roots); a complex
        s-plane root is described as (f, Q).  A model made from roots (``from_zpk``,
        conversions, ``simplify``) describes its roots in that form."""
        spec = self._given("poles")
        return list(spec) if spec is not None else _tf.spec_from_roots(self._poles_s)

    @property
    def zeros(self) -> list[Any]:
        """Zeros as they were given, or in LTPDA's form (see :attr:`poles`)."""
        spec = self._given("zeros")
        return list(spec) if spec is not None else _tf.spec_from_roots(self._zeros_s)

    @property
    def k(self) -> float:
        """The zpk gain k with H(s) = k Π(s − z)/Π(s − p)."""
        return _tf.gain_to_k(self._gain, self._poles_s, self._zeros_s)

    @property
    def order(self) -> int:
        """Number of poles."""
        return int(self._poles_s.size)

    def zpk(self) -> tuple[np.ndarray, np.ndarray, float]:
        """(zeros, poles, k) in the s-plane, rad/s: H(s) = k Π(s − z)/Π(s − p) (delay excluded).

        This is scipy's zpk convention (``scipy.signal.freqs_zpk(z, p, k, w)``).

        Examples
        --------
        >>> import pyltpda as lt
        >>> z, p, k = lt.PZModel(gain=2.0, poles=[1.0]).zpk()
        >>> p.real.round(6), round(k, 6)
        (array([-6.283185]), 12.566371)
        """
        return self._zeros_s.copy(), self._poles_s.copy(), self.k

    def _response(self, f: np.ndarray) -> np.ndarray:
        return _tf.pz_response(f, self._gain, self._poles_s, self._zeros_s, self._delay)

    # -- state ------------------------------------------------------------------------------
    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        meta = self._common_meta()
        meta.update(gain=self._gain, delay=self._delay)
        for which in ("poles", "zeros"):
            encoded = _spec_json(self._given(which))
            if encoded is not None:
                meta[f"{which}_spec"] = encoded
        return meta, {"poles": self._poles_s, "zeros": self._zeros_s}

    @classmethod
    def _from_state(cls, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> PZModel:
        common = cls._common_from_meta(meta)
        try:
            return cls._build(gain=meta["gain"], poles_s=arrays["poles"], zeros_s=arrays["zeros"],
                              delay=meta.get("delay", 0.0), poles_spec=_spec_from_json(meta.get("poles_spec")),
                              zeros_spec=_spec_from_json(meta.get("zeros_spec")), **common)
        except (KeyError, ParameterError) as exc:
            raise InvalidObjectError(f"bad PZModel state: {exc}") from None

    def _summary(self) -> dict[str, Any]:
        s = super()._summary()
        s.update(gain=self._gain, poles=self.poles, zeros=self.zeros, delay=f"{self._delay:g} s")
        return s

    def __repr__(self) -> str:
        def fmt(items: list[Any]) -> str:
            return "[" + ", ".join(f"({x[0]:g} Hz, Q={x[1]:g})" if isinstance(x, tuple) else f"{x:g} Hz"
                                   for x in items) + "]"

        d = f", delay={self._delay:g} s" if self._delay else ""
        return (f"<PZModel {self.name!r}: gain={self._gain:g}, poles={fmt(self.poles)}, "
                f"zeros={fmt(self.zeros)}{d}, {self._units_text()}>")


def _number(v: Any) -> Any:
    v = v.item() if isinstance(v, np.generic) else v
    return v if isinstance(v, int | float | complex) and not isinstance(v, bool) else None


def _spec(items: Any) -> tuple[Any, ...] | None:
    """The user's pole/zero specification as a tuple of numbers and (f, Q) tuples (already
    validated by ``roots_from_spec``); None when it has another form."""
    if items is None:
        return None
    if isinstance(items, np.ndarray):
        items = [tuple(row) for row in items] if items.ndim == 2 else list(items.reshape(-1))
    elif isinstance(items, int | float | complex | np.number):
        items = [items]
    out: list[Any] = []
    for item in items:
        if isinstance(item, tuple | list | np.ndarray):
            vals = [_number(v) for v in np.asarray(item, dtype=object).reshape(-1)]
            if any(v is None for v in vals) or len(vals) not in (1, 2):
                return None
            out.append(vals[0] if len(vals) == 1 else (vals[0], vals[1]))
        else:
            v = _number(item)
            if v is None:
                return None
            if isinstance(v, complex):  # an s-plane root: described in LTPDA's form
                out.extend(_tf.spec_from_roots(_tf.roots_from_spec([v], "root")))
            else:
                out.append(v)
    return tuple(out)


def _spec_json(spec: tuple[Any, ...] | None) -> list[Any] | None:
    """A JSON form of a specification; None if not finite."""
    if spec is None:
        return None
    out: list[Any] = []
    for item in spec:
        values = item if isinstance(item, tuple) else (item,)
        if not all(np.isfinite(v) for v in values):
            return None
        out.append(list(item) if isinstance(item, tuple) else item)
    return out


def _spec_from_json(value: Any) -> tuple[Any, ...] | None:
    if not isinstance(value, list):
        return None
    out: list[Any] = []
    for item in value:
        if isinstance(item, list):
            out.append(tuple(item))
        elif isinstance(item, int | float) and not isinstance(item, bool):
            out.append(item)
        else:
            return None
    return _spec(out)


def _record(items: Any) -> Any:
    """Make specifications recordable (numpy scalars → Python numbers; arrays kept)."""
    if isinstance(items, np.ndarray):
        return items
    if isinstance(items, int | float | complex | np.number):
        return [items.item() if isinstance(items, np.number) else items]
    out = []
    for x in items:
        if isinstance(x, np.ndarray):
            out.append(tuple(v.item() for v in x.reshape(-1)))
        elif isinstance(x, list | tuple):
            out.append(tuple(v.item() if isinstance(v, np.generic) else v for v in x))
        elif isinstance(x, np.generic):
            out.append(x.item())
        else:
            out.append(x)
    return out


@operation("PZModel", category="models", script="function:lt.PZModel")
@fill_doc(meta=MODEL_META_DOC)
def _pzmodel_op(gain: float = 1.0, poles: Any = (), zeros: Any = (), delay: float = 0.0,
                iunits: Any = "", ounits: Any = "", name: str = "", description: str = "") -> PZModel:
    """Make a pole-zero model (see :class:`pyltpda.PZModel`).

    Parameters
    ----------
    gain : float
        The DC gain (of the part without roots at the origin), real and finite, in
        ``ounits / iunits`` (default 1).
    poles, zeros : sequence
        Each entry a real root at f Hz (the factor ``1 + i f'/f``; negative f: right
        half-plane; 0: a root at the origin), a pair ``(f, Q)`` with Q > 0 (a complex
        pair at f Hz), or a complex s-plane root in rad/s (its conjugate is added).
        Default ``()``: none.
    delay : float
        Pure delay in seconds, real and finite (default 0): the response is multiplied
        by ``exp(−2πi f delay)``.
    %(meta)s
    """
    p = _tf.roots_from_spec(poles, "poles")
    z = _tf.roots_from_spec(zeros, "zeros")
    return PZModel._build(gain=gain, poles_s=p, zeros_s=z, delay=delay, iunits=iunits, ounits=ounits,
                          name=name, description=description, poles_spec=poles, zeros_spec=zeros)


@operation("model_from_zpk", category="models", constructor_of=PZModel, method_name="from_zpk")
@fill_doc(meta=MODEL_META_DOC)
def from_zpk(zeros: Any, poles: Any, k: float, *, delay: float = 0.0, iunits: Any = "", ounits: Any = "",
             name: str = "", description: str = "") -> PZModel:
    """A PZModel from s-plane zeros, poles (rad/s, all conjugates given) and the zpk gain k.

    ``H(s) = k Π(s − z)/Π(s − p)`` — scipy's convention.

    Parameters
    ----------
    zeros, poles : array_like of complex
        The s-plane roots in rad/s, finite; complex roots with their conjugates
        (conjugates equal to rounding are made exact).
    k : float
        The zpk gain, real and finite (the DC gain follows from it and the roots).
    delay : float
        Pure delay in seconds, real and finite (default 0).
    %(meta)s

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> m = lt.PZModel.from_zpk([], [-2 * np.pi], 2 * np.pi)
    >>> round(m.gain, 12)
    1.0
    """
    z = _tf.clean_conjugates(_tf.as_complex_vector(zeros, "zeros"))
    p = _tf.clean_conjugates(_tf.as_complex_vector(poles, "poles"))
    gain = _tf.k_to_gain(_finite(k, "k"), p, z)
    return PZModel._build(gain=gain, poles_s=p, zeros_s=z, delay=delay, iunits=iunits, ounits=ounits,
                          name=name, description=description)
