"""Rational (polynomial ratio) and partial-fraction models (LTPDA ``rational``, ``parfrac``)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from pyltpda._docs import MODEL_META_DOC, fill_doc
from pyltpda._methods import ParFracMethods, RationalMethods
from pyltpda.errors import InvalidObjectError, ParameterError
from pyltpda.history.registry import operation
from pyltpda.models import _tf
from pyltpda.models.base import TransferModel
from pyltpda.models.pzmodel import _finite
from pyltpda.objects.base import as_subclass, readonly
from pyltpda.validation import as_unit

__all__ = ["ParFrac", "Rational"]


class Rational(TransferModel, RationalMethods):
    """A ratio of polynomials in s: ``H(s) = Σ num[i] s^(n−i) / Σ den[j] s^(m−j) · exp(−2πi f τ)``.

    Coefficients are real, in descending powers of s (s in rad/s), as
    ``numpy.polyval`` and ``scipy.signal.freqs(b=num, a=den)``.

    Parameters
    ----------
    num, den : array_like
        Numerator and denominator coefficients (leading zeros are dropped).
    delay : float
        Pure delay (s).
    iunits, ounits : str or unit
    name, description : str

    Attributes
    ----------
    num, den : ndarray
        The coefficients (read-only).

    Examples
    --------
    >>> import pyltpda as lt
    >>> m = lt.Rational([1.0], [1.0, 1.0])        # 1 / (s + 1)
    >>> float(round(abs(m.resp([1 / (2 * 3.141592653589793)]).y[0]) ** 2, 12))
    0.5
    """

    __slots__ = ("_den", "_num")
    _den: np.ndarray
    _num: np.ndarray

    def __new__(cls, num: Any, den: Any = (1.0,), delay: float = 0.0, iunits: Any = "",
                ounits: Any = "", name: str = "", description: str = "") -> Rational:
        return as_subclass(_rational_op(_arr(num), _arr(den), delay=delay, iunits=iunits, ounits=ounits, name=name,
                            description=description), cls)

    @classmethod
    def _build(cls, *, num: Any, den: Any, delay: float, iunits: Any, ounits: Any, name: str = "",
               description: str = "") -> Rational:
        num = _tf.trim_poly(_tf.as_real_vector(num, "num"), "num")
        den = _tf.trim_poly(_tf.as_real_vector(den, "den"), "den")
        if den[0] == 0:
            raise ParameterError(f"den={den!r} must not be zero")
        return cls._make(num=readonly(num), den=readonly(den), delay=_finite(delay, "delay"),
                         iunits=as_unit(iunits, "iunits"), ounits=as_unit(ounits, "ounits"), name=name,
                         description=description)

    @property
    def num(self) -> np.ndarray:
        """Numerator coefficients in s, descending powers (scipy's ``b``)."""
        return self._num

    @property
    def den(self) -> np.ndarray:
        """Denominator coefficients in s, descending powers (scipy's ``a``)."""
        return self._den

    @property
    def order(self) -> int:
        """Degree of the denominator (number of poles)."""
        return len(self._den) - 1

    def zpk(self) -> tuple[np.ndarray, np.ndarray, float]:
        """(zeros, poles, k) in rad/s from the roots of num and den (delay excluded)."""
        return _tf.zpk_from_rational(self._num, self._den)

    def _response(self, f: np.ndarray) -> np.ndarray:
        return _tf.rational_response(f, self._num, self._den, self._delay)

    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        meta = self._common_meta()
        meta["delay"] = self._delay
        return meta, {"num": self._num, "den": self._den}

    @classmethod
    def _from_state(cls, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> Rational:
        try:
            return cls._build(num=arrays["num"], den=arrays["den"], delay=meta.get("delay", 0.0),
                              **cls._common_from_meta(meta))
        except (KeyError, ParameterError) as exc:
            raise InvalidObjectError(f"bad Rational state: {exc}") from None

    def _summary(self) -> dict[str, Any]:
        s = super()._summary()
        s.update(num=self._num.tolist(), den=self._den.tolist(), delay=f"{self._delay:g} s")
        return s

    def __repr__(self) -> str:
        d = f", delay={self._delay:g} s" if self._delay else ""
        return (f"<Rational {self.name!r}: num={np.array2string(self._num, precision=4)}, "
                f"den={np.array2string(self._den, precision=4)}{d}, {self._units_text()}>")


class ParFrac(TransferModel, ParFracMethods):
    """A partial-fraction model ``H(s) = Σ r_i / (s − p_i)^m_i + Σ direct[j] s^(n−j)``.

    Poles are s-plane roots in rad/s (give both members of each complex pair,
    with conjugate residues).  A pole repeated m times in a row is a pole of
    multiplicity m; its residues are for the powers 1..m in order (the
    convention of ``scipy.signal.residue``).  ``direct`` is a polynomial in s
    (descending powers; ``[d]`` is a constant term).

    Examples
    --------
    >>> import pyltpda as lt
    >>> m = lt.ParFrac([1.0], [-1.0], [])             # 1 / (s + 1)
    >>> m.to_rational().den
    array([1., 1.])
    """

    __slots__ = ("_direct", "_poles_s", "_residues")
    _direct: np.ndarray
    _poles_s: np.ndarray
    _residues: np.ndarray

    def __new__(cls, residues: Any, poles: Any, direct: Any = (), delay: float = 0.0, iunits: Any = "",
                ounits: Any = "", name: str = "", description: str = "") -> ParFrac:
        return as_subclass(_parfrac_op(_arr(residues), _arr(poles), _arr(direct), delay=delay, iunits=iunits,
                           ounits=ounits, name=name, description=description), cls)

    @classmethod
    def _build(cls, *, residues: Any, poles: Any, direct: Any, delay: float, iunits: Any, ounits: Any,
               name: str = "", description: str = "") -> ParFrac:
        r = _tf.as_complex_vector(residues, "residues")
        p = _tf.as_complex_vector(poles, "poles")
        if r.shape != p.shape:
            raise ParameterError(f"len(residues)={r.size} != len(poles)={p.size}")
        _tf.check_conjugate_pairs(r, p)
        d = _tf.as_real_vector(direct, "direct") if np.size(direct) else np.zeros(0)
        if d.size:
            d = _tf.trim_poly(d, "direct")
            if d.size == 1 and d[0] == 0:
                d = np.zeros(0)
        return cls._make(residues=readonly(r), poles_s=readonly(p), direct=readonly(d),
                         delay=_finite(delay, "delay"), iunits=as_unit(iunits, "iunits"),
                         ounits=as_unit(ounits, "ounits"), name=name, description=description)

    @property
    def residues(self) -> np.ndarray:
        """Residues (complex, read-only)."""
        return self._residues

    @property
    def poles(self) -> np.ndarray:
        """Poles, s-plane, rad/s (complex, read-only)."""
        return self._poles_s

    poles_s = poles

    @property
    def direct(self) -> np.ndarray:
        """Direct polynomial in s (descending powers; empty for none)."""
        return self._direct

    @property
    def order(self) -> int:
        return int(self._poles_s.size)

    def zpk(self) -> tuple[np.ndarray, np.ndarray, float]:
        """(zeros, poles, k) in rad/s (delay excluded)."""
        return _tf.zpk_from_parfrac(self._residues, self._poles_s, self._direct)

    def _response(self, f: np.ndarray) -> np.ndarray:
        return _tf.parfrac_response(f, self._residues, self._poles_s, self._direct, self._delay)

    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        meta = self._common_meta()
        meta["delay"] = self._delay
        return meta, {"residues": self._residues, "poles": self._poles_s, "direct": self._direct}

    @classmethod
    def _from_state(cls, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> ParFrac:
        try:
            return cls._build(residues=arrays["residues"], poles=arrays["poles"], direct=arrays["direct"],
                              delay=meta.get("delay", 0.0), **cls._common_from_meta(meta))
        except (KeyError, ParameterError) as exc:
            raise InvalidObjectError(f"bad ParFrac state: {exc}") from None

    def _summary(self) -> dict[str, Any]:
        s = super()._summary()
        s.update(order=self.order, direct=self._direct.tolist(), delay=f"{self._delay:g} s")
        return s

    def __repr__(self) -> str:
        d = f", delay={self._delay:g} s" if self._delay else ""
        return (f"<ParFrac {self.name!r}: {self.order} poles, direct={self._direct.tolist()}{d}, "
                f"{self._units_text()}>")


def _arr(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return readonly(value)
    if isinstance(value, list | tuple):
        arr = np.asarray(value)
        if arr.dtype.kind in "biufc":
            return readonly(arr.astype(complex if arr.dtype.kind == "c" else float))
    return value


@operation("Rational", category="models", script="function:lt.Rational")
@fill_doc(meta=MODEL_META_DOC)
def _rational_op(num: Any, den: Any = (1.0,), *, delay: float = 0.0, iunits: Any = "", ounits: Any = "",
                 name: str = "", description: str = "") -> Rational:
    """Make a rational model (see :class:`pyltpda.Rational`).

    Parameters
    ----------
    num, den : array_like
        Real numerator and denominator coefficients in descending powers of s (s in
        rad/s), finite; leading zeros are dropped; ``den`` defaults to ``[1]``.
    delay : float
        Pure delay in seconds, real and finite (default 0).
    %(meta)s
    """
    return Rational._build(num=num, den=den, delay=delay, iunits=iunits, ounits=ounits, name=name,
                           description=description)


@operation("ParFrac", category="models", script="function:lt.ParFrac")
@fill_doc(meta=MODEL_META_DOC)
def _parfrac_op(residues: Any, poles: Any, direct: Any = (), *, delay: float = 0.0, iunits: Any = "",
                ounits: Any = "", name: str = "", description: str = "") -> ParFrac:
    """Make a partial-fraction model (see :class:`pyltpda.ParFrac`).

    Parameters
    ----------
    residues : array_like of complex
        One residue per pole entry (for a pole repeated m times, the residues of the
        powers 1..m in order, as ``scipy.signal.residue``); conjugate pairs for complex
        poles.
    poles : array_like of complex
        The s-plane poles in rad/s, finite, complex ones with their conjugates.
    direct : array_like
        The polynomial part in descending powers of s (default ``()``: none).
    delay : float
        Pure delay in seconds, real and finite (default 0).
    %(meta)s
    """
    return ParFrac._build(residues=residues, poles=poles, direct=direct, delay=delay, iunits=iunits,
                          ounits=ounits, name=name, description=description)
