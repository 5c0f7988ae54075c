"""Operations on models: conversions, series, parallel, inverse, simplify."""

from __future__ import annotations

from typing import Any

import numpy as np

from pyltpda.errors import ParameterError, UnitsError
from pyltpda.history.registry import get_operation, operation
from pyltpda.models import _tf
from pyltpda.models.base import TransferModel
from pyltpda.models.pzmodel import PZModel
from pyltpda.models.rational import ParFrac, Rational
from pyltpda.units import display_unit
from pyltpda.validation import as_float

__all__ = ["inverse", "parallel", "series", "simplify", "to_parfrac", "to_pzmodel", "to_rational"]

_MODELS = (PZModel, Rational, ParFrac)


def _check_model(m: Any, what: str) -> TransferModel:
    if not isinstance(m, _MODELS):
        raise ParameterError(f"{what} must be a PZModel, Rational or ParFrac, got {type(m).__name__}")
    return m


def _meta(m: TransferModel, **changes: Any) -> dict[str, Any]:
    out = {"delay": m.delay, "iunits": m.iunits, "ounits": m.ounits, "name": m.name,
           "description": m.description}
    out.update(changes)
    return out


def _pz_from_zpk(z: np.ndarray, p: np.ndarray, k: float, **meta: Any) -> PZModel:
    z = _tf.clean_conjugates(z)
    p = _tf.clean_conjugates(p)
    return PZModel._build(gain=_tf.k_to_gain(k, p, z), poles_s=p, zeros_s=z, **meta)


def _as_type(cls: type, z: np.ndarray, p: np.ndarray, k: float, **meta: Any) -> Any:
    if cls is PZModel:
        return _pz_from_zpk(z, p, k, **meta)
    if cls is Rational:
        num, den = _tf.zpk_to_rational(z, p, k)
        return Rational._build(num=num, den=den, **meta)
    r, pp, d = _tf.zpk_to_parfrac(z, p, k)
    return ParFrac._build(residues=r, poles=pp, direct=d, **meta)


@operation("to_pzmodel", category="models", methods=_MODELS)
def to_pzmodel(model: Any) -> PZModel:
    """Convert a model to pole-zero form (roots of the polynomials; delay and units kept).

    Parameters
    ----------
    model : PZModel, Rational or ParFrac
        The continuous model.

    Examples
    --------
    >>> import pyltpda as lt
    >>> lt.Rational([1.0], [1.0, 2 * 3.141592653589793]).to_pzmodel().poles
    [1.0]
    """
    m = _check_model(model, "model")
    if isinstance(m, PZModel):
        return m._replace()
    z, p, k = m.zpk()
    return _pz_from_zpk(z, p, k, **_meta(m))


@operation("to_rational", category="models", methods=_MODELS)
def to_rational(model: Any) -> Rational:
    """Convert a model to a ratio of polynomials in s (delay and units kept).

    Parameters
    ----------
    model : PZModel, Rational or ParFrac
        The continuous model.

    Examples
    --------
    >>> import pyltpda as lt
    >>> lt.PZModel(gain=1.0, poles=[1 / (2 * 3.141592653589793)]).to_rational().den
    array([1., 1.])
    """
    m = _check_model(model, "model")
    if isinstance(m, Rational):
        return m._replace()
    if isinstance(m, ParFrac):
        num, den = _tf.parfrac_to_rational(m.residues, m.poles, m.direct)
    else:
        num, den = _tf.zpk_to_rational(*m.zpk())
    return Rational._build(num=num, den=den, **_meta(m))


def _as_parfrac(model: Any) -> ParFrac:
    """:func:`to_parfrac` without recording (for use inside other operations)."""
    return get_operation("to_parfrac").func(model)


@operation("to_parfrac", category="models", methods=_MODELS)
def to_parfrac(model: Any) -> ParFrac:
    """Convert a model to partial fractions (residues at the poles plus a direct polynomial).

    Parameters
    ----------
    model : PZModel, Rational or ParFrac
        The continuous model.

    Examples
    --------
    >>> import pyltpda as lt
    >>> pf = lt.Rational([1.0], [1.0, 3.0, 2.0]).to_parfrac()
    >>> sorted(pf.residues.real.round(12).tolist())
    [-1.0, 1.0]
    """
    m = _check_model(model, "model")
    if isinstance(m, ParFrac):
        return m._replace()
    z, p, k = m.zpk()
    r, pp, d = _tf.zpk_to_parfrac(z, p, k)
    return ParFrac._build(residues=r, poles=pp, direct=d, **_meta(m))


def _units_chain(a: TransferModel, b: TransferModel) -> None:
    if a.ounits != b.iunits:
        raise UnitsError(f"series: ounits of the first model [{display_unit(a.ounits) or 'dimensionless'}] "
                         f"!= iunits of the second [{display_unit(b.iunits) or 'dimensionless'}]")


@operation("model_series", category="models", methods=_MODELS, method_name="series",
           aliases=("__mul__", "__rmul__"))
def series(a: Any, b: Any) -> Any:
    """``a`` followed by ``b`` (also ``a * b``): H = H_a · H_b, delays add.

    ``b`` may be a number (a gain).  The ounits of ``a`` must equal the
    iunits of ``b``; the result goes from a's iunits to b's ounits and has the
    type of ``a``.

    Parameters
    ----------
    a : PZModel, Rational or ParFrac
        The first model (its type is the result's).
    b : PZModel, Rational, ParFrac or float
        The second model, with ``b.iunits == a.ounits``, or a finite real gain.

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.PZModel(poles=[1.0], iunits="V", ounits="N")
    >>> b = lt.PZModel(poles=[(2.0, 5.0)], iunits="N", ounits="m")
    >>> c = a * b
    >>> c.order, c.iunits, c.ounits
    (3, Unit("V"), Unit("m"))
    """
    a = _check_model(a, "a")
    if isinstance(b, int | float | np.integer | np.floating) and not isinstance(b, bool):
        g = float(b)
        if not np.isfinite(g):
            raise ParameterError(f"b={b!r} must be a finite gain")
        if isinstance(a, PZModel):
            return a._replace(gain=a.gain * g)
        if isinstance(a, Rational):
            return Rational._build(num=a.num * g, den=a.den, **_meta(a))
        return ParFrac._build(residues=a.residues * g, poles=a.poles, direct=a.direct * g, **_meta(a))
    b = _check_model(b, "b")
    _units_chain(a, b)
    meta = _meta(a, delay=a.delay + b.delay, ounits=b.ounits,
                 name=f"{a.name or 'a'}*{b.name or 'b'}", description="")
    if isinstance(a, Rational) and isinstance(b, Rational):
        return Rational._build(num=np.polymul(a.num, b.num), den=np.polymul(a.den, b.den), **meta)
    if isinstance(a, PZModel) and isinstance(b, PZModel):
        return PZModel._build(gain=a.gain * b.gain, poles_s=np.concatenate([a.poles_s, b.poles_s]),
                              zeros_s=np.concatenate([a.zeros_s, b.zeros_s]), **meta)
    za, pa, ka = a.zpk()
    zb, pb, kb = b.zpk()
    return _as_type(type(a), np.concatenate([za, zb]), np.concatenate([pa, pb]), ka * kb, **meta)


@operation("model_parallel", category="models", methods=_MODELS, method_name="parallel",
           aliases=("__add__",))
def parallel(a: Any, b: Any) -> Any:
    """``a`` and ``b`` in parallel (also ``a + b``): H = H_a + H_b.

    Both must have the same iunits, ounits and delay.  The result has the type of ``a``.

    Parameters
    ----------
    a, b : PZModel, Rational or ParFrac
        The two models.

    Examples
    --------
    >>> import pyltpda as lt
    >>> s = lt.PZModel(gain=1.0, poles=[1.0]) + lt.PZModel(gain=2.0, poles=[10.0])
    >>> round(s.gain, 12), s.order
    (3.0, 2)
    """
    a = _check_model(a, "a")
    b = _check_model(b, "b")
    if a.iunits != b.iunits or a.ounits != b.ounits:
        raise UnitsError(f"parallel: models must have equal units: {a._units_text()} vs {b._units_text()}")
    if a.delay != b.delay:
        raise ParameterError(f"parallel: delays differ (a.delay={a.delay!r} s, b.delay={b.delay!r} s); "
                             "a sum of differently delayed models is not a rational model")
    meta = _meta(a, name=f"{a.name or 'a'}+{b.name or 'b'}", description="")
    if isinstance(a, ParFrac):
        pb = b if isinstance(b, ParFrac) else _as_parfrac(b)
        return ParFrac._build(residues=np.concatenate([a.residues, pb.residues]),
                              poles=np.concatenate([a.poles, pb.poles]),
                              direct=np.polyadd(a.direct, pb.direct) if (a.direct.size or pb.direct.size)
                              else np.zeros(0), **meta)
    if isinstance(a, Rational) and isinstance(b, Rational):
        num = np.polyadd(np.polymul(a.num, b.den), np.polymul(b.num, a.den))
        return Rational._build(num=num, den=np.polymul(a.den, b.den), **meta)
    za, pa, ka = a.zpk()
    zb, pb_, kb = b.zpk()
    na, da = _tf.zpk_to_rational(za, pa, ka)
    nb, db = _tf.zpk_to_rational(zb, pb_, kb)
    num = _tf.trim_poly(np.polyadd(np.polymul(na, db), np.polymul(nb, da)), "num")
    p = np.concatenate([pa, pb_])
    if num[0] == 0:
        return _as_type(type(a), np.zeros(0, complex), p, 0.0, **meta)
    z = np.roots(num) if len(num) > 1 else np.zeros(0, complex)
    k = float(num[0] / (np.polymul(da, db)[0]))
    return _as_type(type(a), z, p, k, **meta)


@operation("model_inverse", category="models", methods=_MODELS, method_name="inverse")
def inverse(model: Any) -> Any:
    """1/H: poles and zeros swap, units swap, the delay changes sign (a non-causal advance).

    Parameters
    ----------
    model : PZModel, Rational or ParFrac
        A model that is not identically zero.

    Examples
    --------
    >>> import pyltpda as lt
    >>> m = lt.PZModel(gain=2.0, poles=[1.0], zeros=[10.0], iunits="V", ounits="m").inverse()
    >>> m.gain, m.poles, m.zeros, m.iunits
    (0.5, [10.0], [1.0], Unit("m"))
    """
    m = _check_model(model, "model")
    meta = _meta(m, delay=-m.delay, iunits=m.ounits, ounits=m.iunits)
    if isinstance(m, PZModel):
        if m.gain == 0:
            raise ParameterError("inverse: gain=0 has no inverse")
        return PZModel._build(gain=1.0 / m.gain, poles_s=m.zeros_s, zeros_s=m.poles_s, **meta)
    if isinstance(m, Rational):
        if not np.any(m.num):
            raise ParameterError("inverse: num=0 has no inverse")
        return Rational._build(num=m.den, den=m.num, **meta)
    z, p, k = m.zpk()
    if k == 0:
        raise ParameterError("inverse: a zero model has no inverse")
    return _as_type(ParFrac, p, z, 1.0 / k, **meta)


@operation("simplify", category="models", methods=_MODELS)
def simplify(model: Any, *, tol: float = 1e-8) -> Any:
    """Cancel coincident poles and zeros (relative distance <= ``tol``).

    Parameters
    ----------
    model : PZModel, Rational or ParFrac
        The model (its type is kept).
    tol : float
        A pole and a zero closer than ``tol`` relative to their magnitude cancel; finite,
        ≥ 0 (default 1e-8; 0: only exact coincidences).

    Examples
    --------
    >>> import pyltpda as lt
    >>> m = lt.PZModel(poles=[1.0, 5.0], zeros=[5.0 * (1 + 1e-12)]).simplify()
    >>> m.poles, m.zeros
    ([1.0], [])
    """
    m = _check_model(model, "model")
    tol = as_float(tol, "tol", minimum=0, opname="simplify")
    z, p, k = m.zpk()
    p2, z2 = _tf.cancel(p, z, float(tol))
    if isinstance(m, PZModel):
        # keep the DC-normalised gain: cancelled factors (1 - s/p)/(1 - s/z) are ~1 at DC
        return PZModel._build(gain=m.gain, poles_s=_tf.clean_conjugates(p2), zeros_s=_tf.clean_conjugates(z2),
                              **_meta(m))
    return _as_type(type(m), z2, p2, _tf.gain_to_k(_tf.k_to_gain(k, p, z), p2, z2), **_meta(m))
