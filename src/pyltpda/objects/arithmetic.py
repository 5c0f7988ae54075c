"""Arithmetic and elementwise maths on data objects, as recorded operations.

Binary operators combine objects with objects, numbers, arrays and astropy
Quantities.  Units follow astropy's algebra; adding or subtracting needs
equal or convertible units (a plain number is taken in the object's units,
as in LTPDA).  Two series must share their x axis (same fs, start and
length, or the same frequencies).  Uncertainties ``dy`` propagate to first
order, assuming independent inputs.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import astropy.units as u
import numpy as np

from pyltpda._docs import fill_doc
from pyltpda.errors import ParameterError, UnitsError, XAxisError
from pyltpda.history.registry import operation
from pyltpda.objects.cdata import CData
from pyltpda.objects.data import DataObject, Series
from pyltpda.objects.naming import derived
from pyltpda.units import DIMENSIONLESS, display_unit
from pyltpda.validation import as_float, as_int, as_unit, series

__all__ = ["add", "div", "mul", "neg", "power", "sub"]


class _Operand:
    __slots__ = ("dy", "obj", "unit", "y")

    def __init__(self, value: Any, where: str) -> None:
        self.obj: DataObject | None = None
        self.dy: np.ndarray | None = None
        self.unit: u.UnitBase | None = None
        if isinstance(value, DataObject):
            self.obj, self.y, self.dy, self.unit = value, value.y, value.dy, value.yunits
        elif isinstance(value, u.Quantity):
            self.y, self.unit = np.asarray(value.value), value.unit
        elif isinstance(value, int | float | complex | np.number | np.ndarray | list | tuple):
            if isinstance(value, int) and not -2**63 <= value < 2**63:
                value = _big_int(value, where)  # beyond int64: numpy would make an object array
            self.y = np.asarray(value)
            if self.y.dtype.kind not in "biufc":
                raise ParameterError(f"{where}={value!r} is not numeric")
        else:
            raise ParameterError(f"{where}: cannot do arithmetic with a {type(value).__name__}")


def _big_int(value: int, where: str) -> float:
    try:
        return float(value)
    except OverflowError:
        raise ParameterError(f"{where}={value!r} is too large for a float") from None


def _container(a: _Operand, b: _Operand, op: str) -> DataObject:
    """The object whose axis and metadata the result keeps; checks axes."""
    first = a.obj if a.obj is not None else b.obj
    if first is None:
        raise ParameterError(f"{op}: a= or b= must be a pyltpda data object (got two "
                             f"{_what(a)}s); compute plain numbers with numpy")
    if a.obj is not None and b.obj is not None:
        x, y = a.obj, b.obj
        if (isinstance(x, Series) and isinstance(y, Series)) or (isinstance(x, CData) and isinstance(y, CData)):
            x._check_same_axis(y, op)  # type: ignore[arg-type]  # same kinds, checked just above
        else:
            series, const = (x, y) if isinstance(x, Series) else (y, x)
            if const.y.size != 1 and const.y.shape != series.y.shape:
                raise XAxisError(f"{op}: a CData of shape {const.y.shape} cannot combine with a "
                                 f"{type(series).__name__} of {len(series)} samples")
            first = series
    else:
        other = b if a.obj is not None else a
        if isinstance(first, Series) and other.y.ndim and other.y.shape != first.y.shape:
            raise XAxisError(f"{op}: an array of shape {other.y.shape} cannot combine with a "
                             f"{type(first).__name__} of {len(first)} samples")
    return first


def _result(container: DataObject, y: Any, dy: Any, unit: u.UnitBase, a: _Operand, b: _Operand) -> Any:
    y = np.asarray(y)
    if y.dtype.kind not in "fc":
        y = y.astype(np.float64)
    if y.shape != container.y.shape:
        y = np.broadcast_to(y, np.broadcast_shapes(y.shape, container.y.shape)).copy()
    y.flags.writeable = False
    if dy is not None:
        dy = np.broadcast_to(np.asarray(dy, dtype=np.float64), y.shape).copy()
        dy.flags.writeable = False
    return container._replace(y=y, dy=dy, yunits=unit)


def _what(op: _Operand) -> str:
    """How an operand reads in a message: ``TimeSeries 'x12'``, ``a Quantity``, ``a number``."""
    if op.obj is not None:
        return f"{type(op.obj).__name__} {op.obj.name!r}" if op.obj.name else f"an unnamed {type(op.obj).__name__}"
    return "a Quantity" if op.unit is not None else "a number"


def _additive(a_value: Any, b_value: Any, sign: float, opname: str) -> Any:
    a, b = _Operand(a_value, "a"), _Operand(b_value, "b")
    container = _container(a, b, opname)
    verb = "add" if sign > 0 else "subtract"
    unit = a.unit if a.unit is not None else (b.unit if b.unit is not None else DIMENSIONLESS)
    by, bdy = b.y, b.dy
    if a.unit is not None and b.unit is not None and a.unit != b.unit:
        try:
            k = float(b.unit.to(a.unit))
        except u.UnitConversionError:
            ua, ub = display_unit(a.unit) or "dimensionless", display_unit(b.unit) or "dimensionless"
            sym = "+" if sign > 0 else "-"
            raise UnitsError(f"cannot {verb} [{ua}] and [{ub}]: {_what(a)} [{ua}] {sym} "
                             f"{_what(b)} [{ub}] ({opname})") from None
        by = by * k
        bdy = None if bdy is None else bdy * abs(k)
    y = a.y + by if sign > 0 else a.y - by
    dy = _quad(a.dy, bdy)
    return _result(container, y, dy, unit, a, b)


def _quad(*terms: Any) -> Any:
    present = [t for t in terms if t is not None]
    if not present:
        return None
    if len(present) == 1:
        return np.abs(present[0])
    return np.sqrt(sum(np.abs(t) ** 2 for t in present))


def _unit(op: _Operand) -> u.UnitBase:
    return op.unit if op.unit is not None else DIMENSIONLESS


#: The operands of the binary operators.
_OPERANDS_DOC = """a, b : DataObject, number, array_like or Quantity
    The operands; at least one is a pyltpda data object, whose axis and metadata the
    result keeps.  Two series must share their x axis (same fs, start and length, or the
    same frequencies); an array must have the shape of the data, a CData be a scalar or
    of that shape.  A plain number or array is taken in the other operand's units
    (additive operators) or as dimensionless (``*``, ``/``, ``**``)."""


@operation("add", category="arithmetic", script="operator:+", methods=(DataObject,))
@fill_doc(operands=_OPERANDS_DOC)
def add(a: Any, b: Any) -> Any:
    """``a + b``; units must be equal or convertible (``b`` is converted to ``a``'s units).

    Parameters
    ----------
    %(operands)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.TimeSeries([1.0, 2.0], fs=1, yunits="m")
    >>> (a + a).y
    array([2., 4.])
    """
    return _additive(a, b, 1.0, "add")


@operation("sub", category="arithmetic", script="operator:-", methods=(DataObject,))
@fill_doc(operands=_OPERANDS_DOC)
def sub(a: Any, b: Any) -> Any:
    """``a - b``; units must be equal or convertible.

    Parameters
    ----------
    %(operands)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> (lt.TimeSeries([3.0, 2.0], fs=1) - 1.0).y
    array([2., 1.])
    """
    return _additive(a, b, -1.0, "sub")


@operation("mul", category="arithmetic", script="operator:*", methods=(DataObject,))
@fill_doc(operands=_OPERANDS_DOC)
def mul(a: Any, b: Any) -> Any:
    """``a * b`` with unit algebra (m · m → m²).

    Parameters
    ----------
    %(operands)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.TimeSeries([1.0, 2.0], fs=1, yunits="m")
    >>> (a * a).yunits
    Unit("m2")
    """
    x, y = _Operand(a, "a"), _Operand(b, "b")
    container = _container(x, y, "mul")
    dy = None
    if x.dy is not None or y.dy is not None:
        dy = _quad(None if x.dy is None else x.dy * np.abs(y.y), None if y.dy is None else y.dy * np.abs(x.y))
    return _result(container, x.y * y.y, dy, _unit(x) * _unit(y), x, y)


@operation("div", category="arithmetic", script="operator:/", methods=(DataObject,))
@fill_doc(operands=_OPERANDS_DOC)
def div(a: Any, b: Any) -> Any:
    """``a / b`` with unit algebra.

    Division by zero gives ±inf or NaN (numpy's rules), without a warning.

    Parameters
    ----------
    %(operands)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.TimeSeries([2.0, 4.0], fs=1, yunits="m")
    >>> (a / lt.CData(2.0, yunits="s")).yunits
    Unit("m / s")
    """
    x, y = _Operand(a, "a"), _Operand(b, "b")
    container = _container(x, y, "div")
    with np.errstate(divide="ignore", invalid="ignore"):
        q = x.y / y.y
        dy = None
        if x.dy is not None or y.dy is not None:
            dy = _quad(None if x.dy is None else x.dy / np.abs(y.y),
                       None if y.dy is None else y.dy * np.abs(q / y.y))
    return _result(container, q, dy, _unit(x) / _unit(y), x, y)


@operation("pow", category="arithmetic", script="operator:**", methods=(DataObject,))
def power(a: Any, b: Any) -> Any:
    """``a ** b``; the exponent must be a dimensionless scalar when ``a`` has units.

    Parameters
    ----------
    a : DataObject, number, array_like or Quantity
        The base.  When it has units, ``b`` must be one dimensionless number, and the
        result has those units to the power ``b``.
    b : DataObject, number, array_like or Quantity
        The exponent, dimensionless.  At least one of ``a`` and ``b`` is a pyltpda data
        object; a negative base with a non-integer exponent gives NaN (numpy's rules).

    Examples
    --------
    >>> import pyltpda as lt
    >>> (lt.TimeSeries([2.0, 3.0], fs=1, yunits="m") ** 2).yunits
    Unit("m2")
    """
    x, y = _Operand(a, "a"), _Operand(b, "b")
    container = _container(x, y, "pow")
    if y.unit is not None and y.unit != DIMENSIONLESS:
        raise UnitsError(f"pow: the exponent has units [{display_unit(y.unit)}]; it must be dimensionless")
    if x.unit is not None and x.unit != DIMENSIONLESS:
        if y.y.size != 1:
            raise UnitsError(f"pow: raising [{display_unit(x.unit)}] to an array of exponents gives "
                             "no single unit")
        unit = x.unit ** float(y.y.reshape(-1)[0].real)
    else:
        if x.obj is None and y.unit is None and y.obj is not None and y.obj.yunits != DIMENSIONLESS:
            raise UnitsError("pow: the exponent must be dimensionless")
        unit = DIMENSIONLESS
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.power(x.y, y.y)
        dy = None
        if x.dy is not None or y.dy is not None:
            dy = _quad(None if x.dy is None else np.abs(y.y * np.power(x.y, y.y - 1)) * x.dy,
                       # d(x^b)/db = x^b log x, with the complex log for complex or negative x
                       None if y.dy is None else np.abs(r * _log(x.y)) * y.dy)
    return _result(container, r, dy, unit, x, y)


def _log(x: np.ndarray) -> np.ndarray:
    """log x, complex where x is complex or negative."""
    x = np.asarray(x)
    return np.log(x) if x.dtype.kind == "c" or not np.any(x < 0) else np.log(x.astype(np.complex128))


@operation("neg", category="arithmetic", script="unary:-", methods=(DataObject,))
def neg(a: Any) -> Any:
    """``-a``.

    Parameters
    ----------
    a : DataObject
        The data object to negate (units and uncertainties are kept).

    Examples
    --------
    >>> import pyltpda as lt
    >>> (-lt.CData(2.0)).value
    -2.0
    """
    series(a, "neg", "a", kinds=(DataObject,))
    x = _Operand(a, "a")
    assert x.obj is not None
    return _result(x.obj, -x.y, x.dy, _unit(x), x, x)


# -- elementwise functions ---------------------------------------------------------------------

def _angle_scale(obj: DataObject, fname: str) -> float:
    """The factor that converts the data to radians."""
    if obj.yunits == DIMENSIONLESS or obj.yunits == u.rad:
        return 1.0
    try:
        return float(obj.yunits.to(u.rad))
    except u.UnitConversionError:
        raise UnitsError(f"{fname}: needs an angle or a dimensionless input, got "
                         f"{_what(_Operand(obj, 'obj'))} in [{display_unit(obj.yunits)}]") from None


def _dimensionless_scale(obj: DataObject, fname: str) -> float:
    """The factor that converts the data to a plain number (radians count as dimensionless)."""
    if obj.yunits == DIMENSIONLESS:
        return 1.0
    try:
        return float(obj.yunits.to(DIMENSIONLESS, equivalencies=u.dimensionless_angles()))
    except u.UnitConversionError:
        raise UnitsError(f"{fname}: needs a dimensionless input, got {_what(_Operand(obj, 'obj'))} "
                         f"in [{display_unit(obj.yunits)}]") from None


def _zero_if_real(gain: Callable) -> Callable:
    """A gain that is 0 for real data (whose uncertainty lies along the real axis)."""
    return lambda y: gain(y) if y.dtype.kind == "c" else np.zeros(y.shape)


# name: (function, input rule, output unit rule, gain or None for "same as dy").
# The gain is |f'(y)|; for complex data (dy bounds |δz|) it is the largest stretch of f at z.
_KEEP, _DIMLESS, _ANGLE = "keep", "dimensionless", "angle"
_ELEMENTWISE: dict[str, tuple[Callable, str, Callable[[Any], Any], Callable | None]] = {
    "abs": (np.abs, _KEEP, lambda un: un, None),
    "sqrt": (np.sqrt, _KEEP, lambda un: un ** 0.5, lambda y: 0.5 / np.abs(np.sqrt(y))),
    "exp": (np.exp, _DIMLESS, lambda un: DIMENSIONLESS, lambda y: np.abs(np.exp(y))),
    "log": (np.log, _DIMLESS, lambda un: DIMENSIONLESS, lambda y: 1 / np.abs(y)),
    "log10": (np.log10, _DIMLESS, lambda un: DIMENSIONLESS, lambda y: 1 / (np.abs(y) * np.log(10))),
    "sin": (np.sin, _ANGLE, lambda un: DIMENSIONLESS, lambda y: np.abs(np.cos(y))),
    "cos": (np.cos, _ANGLE, lambda un: DIMENSIONLESS, lambda y: np.abs(np.sin(y))),
    "tan": (np.tan, _ANGLE, lambda un: DIMENSIONLESS, lambda y: 1 / np.abs(np.cos(y)) ** 2),
    "asin": (np.arcsin, _DIMLESS, lambda un: u.rad, lambda y: 1 / np.sqrt(np.abs(1 - y**2))),
    "acos": (np.arccos, _DIMLESS, lambda un: u.rad, lambda y: 1 / np.sqrt(np.abs(1 - y**2))),
    "atan": (np.arctan, _DIMLESS, lambda un: u.rad, lambda y: 1 / np.abs(1 + y**2)),
    "sinh": (np.sinh, _DIMLESS, lambda un: DIMENSIONLESS, lambda y: np.abs(np.cosh(y))),
    "cosh": (np.cosh, _DIMLESS, lambda un: DIMENSIONLESS, lambda y: np.abs(np.sinh(y))),
    "tanh": (np.tanh, _DIMLESS, lambda un: DIMENSIONLESS, lambda y: np.abs(1 - np.tanh(y) ** 2)),
    "real": (np.real, _KEEP, lambda un: un, None),
    "imag": (np.imag, _KEEP, lambda un: un, _zero_if_real(lambda y: np.ones(y.shape))),
    "conj": (np.conj, _KEEP, lambda un: un, None),
    "angle": (np.angle, _KEEP, lambda un: u.rad, _zero_if_real(lambda y: 1 / np.abs(y))),
}


def _make_elementwise(fname: str) -> Callable[..., Any]:
    func, rule, unit_rule, deriv = _ELEMENTWISE[fname]

    def elementwise(obj: Any) -> Any:
        if not isinstance(obj, DataObject):
            raise ParameterError(f"{fname}: obj must be a pyltpda data object, got {type(obj).__name__}")
        k = _dimensionless_scale(obj, fname) if rule == _DIMLESS else \
            _angle_scale(obj, fname) if rule == _ANGLE else 1.0
        y = obj.y if k == 1.0 else obj.y * k
        with np.errstate(divide="ignore", invalid="ignore"):
            out = func(y)
            dy = None
            if obj.dy is not None:
                # the chain rule through the unit conversion: d f(k y) / dy = k f'(k y)
                dy = obj.dy if deriv is None else deriv(y) * obj.dy * abs(k)
        return _result(obj, out, dy, unit_rule(obj.yunits), _Operand(obj, "obj"), _Operand(obj, "obj"))

    elementwise.__name__ = fname
    what = {_KEEP: "any units (kept or transformed as the function does)",
            _DIMLESS: "dimensionless (or convertible to dimensionless, e.g. rad or m/km)",
            _ANGLE: "an angle (rad, deg, ...) or dimensionless, taken as radians"}[rule]
    elementwise.__doc__ = (f"Elementwise ``{func.__name__}`` of the data (units: {rule}); "
                           "uncertainties propagate to first order.\n\n"
                           "Parameters\n----------\n"
                           "obj : DataObject\n"
                           f"    The data, real or complex, in {what}.\n\n"
                           "Examples\n--------\n>>> import pyltpda as lt\n"
                           f">>> lt.CData([0.5, 0.25]).{fname}().y.shape\n(2,)\n")
    return operation(fname, category="maths", methods=(DataObject,),
                     aliases=_ELEMENTWISE_ALIASES.get(fname, ()))(elementwise)


#: Further names of elementwise operations: ``abs(obj)`` calls ``obj.__abs__()``.
_ELEMENTWISE_ALIASES = {"abs": ("__abs__",), "angle": ("phase",)}


#: The elementwise operations by name (kept in a dict: names like ``abs`` must not shadow builtins).
ELEMENTWISE = {_fname: _make_elementwise(_fname) for _fname in _ELEMENTWISE}


@operation("unwrap", category="maths", methods=(DataObject,))
def unwrap(obj: Any, *, discont: float | None = None) -> Any:
    """Unwrap a phase along the data, removing jumps of a full turn (2π rad, 360°, ...).

    The data keeps its angle units (dimensionless data is taken as radians);
    ``discont`` is in radians (default π).

    Parameters
    ----------
    obj : DataObject
        A phase: data in angle units or dimensionless (radians), unwrapped along its
        last axis.
    discont : float, optional
        Jumps larger than this (radians, > 0, finite) are unwrapped; default π.  Values
        below π act as π (numpy's ``unwrap``).

    Examples
    --------
    >>> import pyltpda as lt, numpy as np
    >>> p = lt.CData(np.array([3.0, -3.0]), yunits="rad").unwrap()
    >>> bool(abs(p.y[1] - (2 * np.pi - 3.0)) < 1e-12)
    True
    """
    series(obj, "unwrap", "obj", kinds=(DataObject,))
    if discont is not None:
        discont = as_float(discont, "discont", minimum=0, low="exclusive", unit=u.rad, opname="unwrap")
    k = _angle_scale(obj, "unwrap")
    y = obj.y
    out = np.unwrap(y, discont=None if discont is None else discont / k, period=2 * np.pi / k) \
        if y.ndim else y
    return _result(obj, out, obj.dy, obj.yunits if obj.yunits != DIMENSIONLESS else u.rad,
                   _Operand(obj, "obj"), _Operand(obj, "obj"))


@operation("to_units", category="maths", methods=(DataObject,))
def to_units(obj: Any, units: Any) -> Any:
    """Convert the data to other (convertible) units.

    Values and uncertainties are multiplied by the conversion factor.

    Parameters
    ----------
    obj : DataObject
        The data to convert.
    units : str or astropy unit
        The target units, convertible from ``obj.yunits`` (LTPDA spellings accepted).

    Examples
    --------
    >>> import pyltpda as lt
    >>> lt.CData(1.5, yunits="km").to_units("m").value
    1500.0
    """
    series(obj, "to_units", "obj", kinds=(DataObject,))
    target = as_unit(units, "units", opname="to_units")
    try:
        k = 1.0 if obj.yunits == target else float(obj.yunits.to(target))
    except u.UnitConversionError:
        raise UnitsError(f"to_units: cannot convert {_what(_Operand(obj, 'obj'))} from "
                         f"[{display_unit(obj.yunits) or 'dimensionless'}] to "
                         f"[{display_unit(target) or 'dimensionless'}]") from None
    return _result(obj, obj.y * k, None if obj.dy is None else obj.dy * abs(k), target,
                   _Operand(obj, "obj"), _Operand(obj, "obj"))


@operation("set_yunits", category="metadata", methods=(DataObject,))
def set_yunits(obj: Any, units: Any) -> Any:
    """Replace the y units without changing the values (LTPDA's ``setYunits``).

    Parameters
    ----------
    obj : DataObject
        The data whose units are replaced.
    units : str or astropy unit
        The new units (any; LTPDA spellings accepted; ``""`` for dimensionless).

    Examples
    --------
    >>> import pyltpda as lt
    >>> lt.CData(2.0).set_yunits("V").yunits
    Unit("V")
    """
    series(obj, "set_yunits", "obj", kinds=(DataObject,))
    return obj._replace(yunits=as_unit(units, "units", opname="set_yunits"))


# -- reductions --------------------------------------------------------------------------------

def _make_reduction(rname: str, func: Callable, unit_rule: Callable, err: Callable | None) -> Callable:
    def reduction(obj: Any, *, axis: int | None = None) -> CData:
        if not isinstance(obj, DataObject):
            raise ParameterError(f"{rname}: obj must be a pyltpda data object")
        if obj.y.size == 0:
            raise ParameterError(f"{rname}: the data {obj.name!r} is empty")
        if axis is not None:
            axis = as_int(axis, "axis", minimum=-obj.y.ndim, maximum=obj.y.ndim - 1, opname=rname)
        value = func(obj.y, axis=axis)
        dy = None if (err is None or obj.dy is None) else err(obj.dy, axis)
        return CData._build(np.asarray(value), yunits=unit_rule(obj.yunits), dy=dy,
                            name=derived(rname, obj.name))

    reduction.__name__ = rname
    reduction.__doc__ = (f"The {rname} of the data, as a CData with units.\n\n"
                         "Parameters\n----------\n"
                         "obj : DataObject\n"
                         "    The data (not empty).\n"
                         "axis : int, optional\n"
                         "    Reduce along this axis of ``obj.y`` (an integer in [−ndim, ndim − 1]);\n"
                         "    default None: over every value, giving a scalar.\n\n"
                         "Examples\n--------\n>>> import pyltpda as lt\n"
                         f">>> lt.TimeSeries([1.0, 2.0, 3.0], fs=1, yunits='m').{rname}().yunits is not None\n"
                         "True\n")
    return operation(rname, category="reductions", methods=(DataObject,))(reduction)


def _n(dy: np.ndarray, axis: int | None) -> int:
    return dy.size if axis is None else dy.shape[axis]


def _rms(y: np.ndarray, axis: int | None = None) -> Any:
    return np.sqrt(np.mean(np.abs(y) ** 2, axis=axis))


_keep = lambda un: un  # noqa: E731
mean = _make_reduction("mean", np.mean, _keep,
                       lambda dy, axis: np.sqrt(np.sum(dy**2, axis=axis)) / _n(dy, axis))
median = _make_reduction("median", np.median, _keep, None)
std = _make_reduction("std", np.std, _keep, None)
var = _make_reduction("var", np.var, lambda un: un**2, None)
rms = _make_reduction("rms", _rms, _keep, None)
minimum = _make_reduction("min", np.min, _keep, None)
maximum = _make_reduction("max", np.max, _keep, None)
total = _make_reduction("sum", np.sum, _keep, lambda dy, axis: np.sqrt(np.sum(dy**2, axis=axis)))


# -- Python operators and numpy ufuncs ---------------------------------------------------------

def _ufunc_tables() -> tuple[dict[Any, Callable[..., Any]], dict[Any, Callable[..., Any]]]:
    binary = {np.add: add, np.subtract: sub, np.multiply: mul, np.true_divide: div, np.power: power}
    unary = {np.negative: neg, np.absolute: ELEMENTWISE["abs"], np.sqrt: ELEMENTWISE["sqrt"],
             np.exp: ELEMENTWISE["exp"], np.log: ELEMENTWISE["log"], np.log10: ELEMENTWISE["log10"],
             np.sin: ELEMENTWISE["sin"], np.cos: ELEMENTWISE["cos"], np.tan: ELEMENTWISE["tan"],
             np.arcsin: ELEMENTWISE["asin"], np.arccos: ELEMENTWISE["acos"], np.arctan: ELEMENTWISE["atan"],
             np.sinh: ELEMENTWISE["sinh"], np.cosh: ELEMENTWISE["cosh"], np.tanh: ELEMENTWISE["tanh"],
             np.conjugate: ELEMENTWISE["conj"]}
    return binary, unary


_BINARY_UFUNCS, _UNARY_UFUNCS = _ufunc_tables()
# numpy functions that would otherwise call our methods with numpy's signature
# (np.real(obj) returned the bound method obj.real; np.mean(obj) passed dtype= and out=)
_FUNCTIONS = {np.real: ELEMENTWISE["real"], np.imag: ELEMENTWISE["imag"]}
_REDUCTIONS = {np.mean: mean, np.median: median, np.std: std, np.var: var, np.sum: total,
               np.min: minimum, np.max: maximum, np.amin: minimum, np.amax: maximum}


def array_ufunc(ufunc: Any, method: str, inputs: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
    """``DataObject.__array_ufunc__``: arithmetic and elementwise ufuncs are recorded operations."""
    if method == "__call__" and not kwargs:
        if ufunc in _BINARY_UFUNCS and len(inputs) == 2:
            return _BINARY_UFUNCS[ufunc](*inputs)
        if ufunc in _UNARY_UFUNCS and len(inputs) == 1:
            return _UNARY_UFUNCS[ufunc](inputs[0])
    # any other ufunc (isfinite, maximum, ...), method (reduce, ...) or keyword (out=...):
    # numpy's answer on the plain values, as for an array
    arrays = [x.y if isinstance(x, DataObject) else x for x in inputs]
    return getattr(ufunc, method)(*arrays, **kwargs)


def array_function(func: Any, args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
    """``DataObject.__array_function__``: np.real/imag and reductions are recorded operations."""
    obj = args[0] if args else None
    if isinstance(obj, DataObject):
        if func in _FUNCTIONS and len(args) == 1 and not kwargs:
            return _FUNCTIONS[func](obj)
        if func in _REDUCTIONS:
            if len(args) <= 2 and set(kwargs) <= {"axis"}:
                axis = args[1] if len(args) == 2 else kwargs.get("axis")
                return _REDUCTIONS[func](obj, axis=axis)
            return func._implementation(obj.y, *args[1:], **kwargs)  # dtype=, ddof=, ...: numpy's
    return func._implementation(*args, **kwargs)
