"""Matrix: every binary operator × operand kind × side × unit pair × data type.

For each combination the expected outcome is worked out here from first principles —
the value with numpy on the raw numbers (the right operand converted to the left's units
for ``+``/``-``; a plain number or array taken in the object's units), the units with
astropy's algebra, the uncertainty by first-order propagation with finite differences —
or the error that must be raised (:class:`~pyltpda.errors.UnitsError` for incompatible
units, :class:`~pyltpda.errors.XAxisError` for shapes that do not fit).
"""

from __future__ import annotations

import operator
from dataclasses import dataclass
from typing import Any

import astropy.units as u
import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import ParameterError, UnitsError, XAxisError
from pyltpda.testing import assert_rebuilds, assert_script_replays

DIMLESS = u.dimensionless_unscaled
OPS = {"+": operator.add, "-": operator.sub, "*": operator.mul, "/": operator.truediv, "**": operator.pow}
OPNAMES = {"+": "add", "-": "sub", "*": "mul", "/": "div", "**": "pow"}
PRIMARY = ("ts", "ts_uneven", "fs", "xy", "cdata", "cdata2d", "cdata0d")
OTHER = ("same", "float", "int", "complex", "npscalar", "array", "list", "quantity", "quantity_array",
         "cdata_scalar", "cdata_same")
UNITLESS = {"float", "int", "complex", "npscalar", "array", "list"}
UNIT_PAIRS = [("m", "m"), ("m", "km"), ("km", "m"), ("m", "s"), ("", ""), ("", "m"), ("m", ""),
              ("m s^-2", "km s^-2")]
SHAPE = {"ts": (6,), "ts_uneven": (6,), "fs": (6,), "xy": (6,), "cdata": (6,), "cdata2d": (2, 3),
         "cdata0d": ()}


def make(kind: str, y: Any, *, yunits: str = "", dy: Any = None) -> Any:
    y = np.asarray(y)
    if kind == "ts":
        return lt.TimeSeries(y, fs=2.0, t0="2021-03-04T05:06:07", yunits=yunits, dy=dy, name="A")
    if kind == "ts_uneven":
        return lt.TimeSeries(y, x=[0.0, 1.0, 3.0, 4.0, 8.0, 9.5], yunits=yunits, dy=dy, name="A")
    if kind == "fs":
        return lt.FrequencySeries(y, f=np.linspace(0.5, 3.0, y.size), yunits=yunits, dy=dy, fs=8.0,
                                  enbw=0.1, navs=4, name="A")
    if kind == "xy":
        return lt.XYData(y, x=np.linspace(-3.0, 2.0, y.size), xunits="K", yunits=yunits, dy=dy, name="A")
    if kind in ("cdata", "cdata2d", "cdata0d"):
        return lt.CData(y, yunits=yunits, dy=dy, name="A")
    raise AssertionError(kind)


@dataclass
class Operand:
    """One side of an operation: its raw numbers, units (None for plain numbers) and dy."""

    y: np.ndarray
    unit: u.UnitBase | None
    dy: np.ndarray | None
    value: Any


def primary(kind: str, unit: str, *, complex_: bool = False, with_dy: bool = True) -> Operand:
    shape = SHAPE[kind]
    y = np.linspace(0.6, 1.9, int(np.prod(shape))).reshape(shape)
    if complex_:
        y = y + 1j * np.linspace(-0.4, 0.5, y.size).reshape(shape)
    dy = np.linspace(0.01, 0.03, y.size).reshape(shape) if with_dy else None
    obj = make(kind, y, yunits=unit, dy=dy)
    return Operand(obj.y, obj.yunits, obj.dy, obj)


def other(kind: str, prim_kind: str, unit: str, *, with_dy: bool = True) -> Operand:
    shape = SHAPE[prim_kind]
    arr = np.linspace(0.3, 1.4, int(np.prod(shape))).reshape(shape)
    dy = np.linspace(0.02, 0.05, arr.size).reshape(shape) if with_dy else None
    pu = lt.parse_unit(unit)
    if kind == "same":
        obj = make(prim_kind, arr, yunits=unit, dy=dy)
        return Operand(obj.y, obj.yunits, obj.dy, obj)
    if kind == "float":
        return Operand(np.asarray(1.25), None, None, 1.25)
    if kind == "int":
        return Operand(np.asarray(2.0), None, None, 2)
    if kind == "complex":
        return Operand(np.asarray(0.75 + 0.25j), None, None, 0.75 + 0.25j)
    if kind == "npscalar":
        return Operand(np.asarray(1.5), None, None, np.float64(1.5))
    if kind == "array":
        return Operand(arr, None, None, arr.copy())
    if kind == "list":
        return Operand(arr, None, None, arr.tolist())
    if kind == "quantity":
        return Operand(np.asarray(1.25), pu, None, 1.25 * pu)
    if kind == "quantity_array":
        return Operand(arr, pu, None, arr * pu)
    if kind == "cdata_scalar":
        c = lt.CData(1.25, yunits=unit, dy=0.04 if with_dy else None)
        return Operand(c.y, c.yunits, c.dy, c)
    if kind == "cdata_same":
        c = lt.CData(arr, yunits=unit, dy=dy)
        return Operand(c.y, c.yunits, c.dy, c)
    raise AssertionError(kind)


def fd_gain(f, p: np.ndarray, q: np.ndarray, which: int) -> np.ndarray:
    """|∂f/∂(p or q)| by central differences (f holomorphic in each argument)."""
    v = p if which == 0 else q
    h = 1e-6 * np.maximum(1.0, np.abs(v))
    if which == 0:
        return np.abs((f(p + h, q) - f(p - h, q)) / (2 * h))
    return np.abs((f(p, q + h) - f(p, q - h)) / (2 * h))


def expected(sym: str, a: Operand, b: Operand) -> Any:
    """(unit, y, dy) or the exception type the operation must raise."""
    ua, ub = a.unit, b.unit
    if sym in "+-":
        k = 1.0
        if ua is not None and ub is not None:
            try:
                k = float(ub.to(ua))
            except u.UnitConversionError:
                return UnitsError
        unit = ua if ua is not None else (ub if ub is not None else DIMLESS)
        f = (lambda p, q: p + k * q) if sym == "+" else (lambda p, q: p - k * q)
    elif sym == "*":
        unit = (ua or DIMLESS) * (ub or DIMLESS)
        f = operator.mul
    elif sym == "/":
        unit = (ua or DIMLESS) / (ub or DIMLESS)
        f = operator.truediv
    else:
        if ub is not None and ub != DIMLESS:
            return UnitsError
        if ua is not None and ua != DIMLESS:
            if b.y.size != 1:
                return UnitsError
            unit = ua ** float(np.real(b.y.reshape(-1)[0]))
        else:
            unit = DIMLESS
        f = np.power
    y = f(a.y, b.y)
    terms = [(fd_gain(f, a.y, b.y, i) * d) ** 2 for i, d in enumerate((a.dy, b.dy)) if d is not None]
    dy = None if not terms else np.sqrt(sum(terms))
    return unit, y, dy


def check(result: Any, exp: Any, container: Any) -> None:
    unit, y, dy = exp
    assert type(result) is type(container)
    assert result.yunits == unit, (result.yunits, unit)
    assert result.y.shape == container.y.shape
    assert not result.y.flags.writeable
    assert result.y.dtype.kind in "fc"
    np.testing.assert_allclose(result.y, np.broadcast_to(y, container.y.shape), rtol=1e-13, atol=1e-15)
    if dy is None:
        assert result.dy is None
    else:
        assert result.dy is not None and result.dy.dtype == np.float64
        np.testing.assert_allclose(result.dy, np.broadcast_to(dy, container.y.shape), rtol=1e-6, atol=1e-15)
    if isinstance(container, lt.TimeSeries | lt.FrequencySeries | lt.XYData):
        np.testing.assert_array_equal(result.x, container.x)
        assert result.name == container.name
    if isinstance(container, lt.TimeSeries):
        assert result.fs == container.fs and result.t0 == container.t0
    if isinstance(container, lt.FrequencySeries):
        assert (result.fs, result.enbw, result.navs) == (container.fs, container.enbw, container.navs)
    if isinstance(container, lt.XYData):
        assert result.xunits == container.xunits


# A Quantity on the left of a CData: astropy's Quantity.__array_ufunc__ runs first and takes a
# CData for a Quantity (it has ``.unit`` and ``.value``), so the result is a plain Quantity —
# right values and units, but no uncertainty and no history.
def _astropy_takes_it(left_kind: str, prim: str, side: str) -> bool:
    return side == "obj_right" and left_kind in ("quantity", "quantity_array") and prim.startswith("cdata")


CASES = []
for _prim in PRIMARY:
    for _oth in OTHER:
        pairs = [(a, "") for a in ("m", "", "km")] if _oth in UNITLESS else UNIT_PAIRS
        for _ua, _ub in pairs:
            for _sym in OPS:
                for _side in ("obj_left", "obj_right"):
                    CASES.append((_prim, _oth, _ua, _ub, _sym, _side))


@pytest.mark.parametrize(("prim", "oth", "ua", "ub", "sym", "side"), CASES)
def test_operator_matrix(prim, oth, ua, ub, sym, side):
    a = primary(prim, ua)
    b = other(oth, prim, ub)
    left, right = (a, b) if side == "obj_left" else (b, a)
    exp = expected(sym, left, right)
    container = a.value
    if isinstance(exp, type):
        with pytest.raises(exp):
            OPS[sym](left.value, right.value)
        return
    result = OPS[sym](left.value, right.value)
    if _astropy_takes_it(oth, prim, side) and isinstance(result, u.Quantity):
        assert result.unit == exp[0]
        np.testing.assert_allclose(result.value, np.broadcast_to(exp[1], container.y.shape), rtol=1e-13)
        return
    check(result, exp, container)
    assert result.history.node.op == OPNAMES[sym]


@pytest.mark.parametrize("sym", list(OPS))
@pytest.mark.parametrize("oth", ["same", "float", "complex", "array", "cdata_scalar", "cdata_same"])
@pytest.mark.parametrize("side", ["obj_left", "obj_right"])
@pytest.mark.parametrize("prim", ["ts", "fs", "cdata2d"])
def test_operator_matrix_complex_data(prim, side, oth, sym):
    a = primary(prim, "", complex_=True)
    b = other(oth, prim, "")
    left, right = (a, b) if side == "obj_left" else (b, a)
    exp = expected(sym, left, right)
    check(OPS[sym](left.value, right.value), exp, a.value)


@pytest.mark.parametrize("sym", list(OPS))
@pytest.mark.parametrize("oth", ["same", "float", "array", "cdata_scalar", "cdata_same"])
@pytest.mark.parametrize(("dy_a", "dy_b"), [(False, False), (True, False), (False, True)])
@pytest.mark.parametrize("prim", ["ts", "fs", "cdata2d"])
def test_uncertainty_only_where_an_operand_has_one(prim, dy_a, dy_b, oth, sym):
    a = primary(prim, "", with_dy=dy_a)
    b = other(oth, prim, "", with_dy=dy_b)
    for left, right in ((a, b), (b, a)):
        exp = expected(sym, left, right)
        check(OPS[sym](left.value, right.value), exp, a.value)


@pytest.mark.parametrize("sym", list(OPS))
@pytest.mark.parametrize("prim", ["ts", "fs", "xy", "cdata2d"])
def test_series_with_cdata_keeps_the_series(prim, sym):
    """A CData of the series' shape (or a single value) combines with a series; the series wins."""
    a = primary(prim, "")
    for c in (lt.CData(1.5, dy=0.1), lt.CData(np.linspace(0.5, 1.0, a.y.size).reshape(a.y.shape))):
        cop = Operand(c.y, c.yunits, c.dy, c)
        for left, right in ((a, cop), (cop, a)):
            check(OPS[sym](left.value, right.value), expected(sym, left, right), a.value)


# -- axes --------------------------------------------------------------------------------------

def _series(kind: str, **changes: Any) -> Any:
    y = changes.pop("y", np.ones(6))
    if kind == "ts":
        kw = {"fs": 2.0, "t0": "2021-03-04T05:06:07"} | changes
        return lt.TimeSeries(y, **kw)
    if kind == "ts_uneven":
        kw = {"x": [0.0, 1.0, 3.0, 4.0, 8.0, 9.5]} | changes
        return lt.TimeSeries(y, **kw)
    if kind == "fs":
        kw = {"f": np.linspace(0.5, 3.0, np.size(y))} | changes
        return lt.FrequencySeries(y, **kw)
    kw = {"x": np.linspace(-3.0, 2.0, np.size(y)), "xunits": "K"} | changes
    return lt.XYData(y, **kw)


MISMATCHES = [
    ("ts", {"fs": 4.0}, "sampling frequencies differ"),
    ("ts", {"t0": "2021-03-04T05:06:08"}, "start times differ"),
    ("ts", {"toffset": 0.5}, "start times differ"),
    ("ts", {"y": np.ones(7)}, "lengths differ"),
    ("ts_uneven", {"x": [0.0, 1.0, 3.0, 4.0, 8.0, 9.0]}, "sample times x differ"),
    ("ts_uneven", {"x": [0.0, 1.0, 3.0, 4.0, 8.0, 9.5], "t0": 5.0}, "start times differ"),
    ("fs", {"f": np.linspace(0.5, 3.5, 6)}, "frequency grids differ"),
    ("fs", {"y": np.ones(5)}, "lengths differ"),
    ("xy", {"x": np.linspace(-3.0, 2.5, 6)}, "x axes differ"),
    ("xy", {"xunits": "s"}, "x units differ"),
    ("xy", {"y": np.ones(7)}, "lengths differ"),
]


@pytest.mark.parametrize("sym", list(OPS))
@pytest.mark.parametrize(("kind", "changes", "match"), MISMATCHES)
def test_series_with_different_axes_are_refused(kind, changes, match, sym):
    a = _series(kind)
    b = _series(kind, **changes)
    with pytest.raises(XAxisError, match=match):
        OPS[sym](a, b)
    with pytest.raises(XAxisError, match=match):
        OPS[sym](b, a)


def test_time_origin_may_move_if_the_samples_stay_put():
    a = _series("ts", t0=100.0)
    b = _series("ts", t0=99.0, toffset=1.0)
    assert (a + b).t0 == a.t0 and (b + a).t0 == b.t0


@pytest.mark.parametrize("sym", list(OPS))
@pytest.mark.parametrize(("ka", "kb"), [(a, b) for a in ("ts", "ts_uneven", "fs", "xy")
                                        for b in ("ts", "ts_uneven", "fs", "xy") if a != b])
def test_series_of_different_kinds_are_refused(ka, kb, sym):
    with pytest.raises(XAxisError):
        OPS[sym](_series(ka), _series(kb))


@pytest.mark.parametrize("sym", list(OPS))
@pytest.mark.parametrize("prim", ["ts", "fs", "xy"])
@pytest.mark.parametrize("value", [np.ones(5), np.ones(7), np.ones((6, 1)), np.ones((2, 3)), [1.0, 2.0],
                                   np.ones(1)])
def test_arrays_of_another_shape_are_refused_by_series(prim, value, sym):
    a = primary(prim, "").value
    wraps = [lambda v: v, lambda v: np.asarray(v) * DIMLESS]
    if np.size(value) != 1:
        wraps.append(lambda v: lt.CData(v))  # a single-valued CData is a constant
    for wrap in wraps:
        with pytest.raises(XAxisError):
            OPS[sym](a, wrap(value))
        with pytest.raises(XAxisError):
            OPS[sym](wrap(value), a)


@pytest.mark.parametrize(("sa", "sb", "out"), [((3,), (2, 3), (2, 3)), ((1,), (2, 2), (2, 2)), ((), (4,), (4,)),
                                                ((2, 1), (1, 3), (2, 3)), ((1, 1), (5,), (1, 5)),
                                                ((3,), (3, 2), None), ((2,), (3,), None), ((4, 2), (2, 4), None)])
@pytest.mark.parametrize("sym", list(OPS))
def test_cdata_shapes_broadcast_as_numpy(sa, sb, out, sym):
    a = lt.CData(np.linspace(0.5, 1.5, int(np.prod(sa))).reshape(sa), dy=0.01)
    b = lt.CData(np.linspace(0.7, 1.2, int(np.prod(sb))).reshape(sb), dy=0.02)
    if out is None:
        with pytest.raises(XAxisError, match="broadcast"):
            OPS[sym](a, b)
        return
    r = OPS[sym](a, b)
    assert r.y.shape == out and r.dy.shape == out
    np.testing.assert_allclose(r.y, OPS[sym](a.y, b.y), rtol=1e-14)


# -- what cannot be an operand ---------------------------------------------------------------------

@pytest.mark.parametrize("bad", ["1.0", None, {"a": 1}, object(), np.array(["a"]), lt.Window("hanning", 8)])
@pytest.mark.parametrize("sym", list(OPS))
def test_non_numeric_operands_are_refused(bad, sym):
    a = primary("ts", "m").value
    with pytest.raises((ParameterError, TypeError)):
        OPS[sym](a, bad)
    with pytest.raises((ParameterError, TypeError)):
        OPS[sym](bad, a)


# -- unary --------------------------------------------------------------------------------------

@pytest.mark.parametrize("complex_", [False, True])
@pytest.mark.parametrize("prim", PRIMARY)
def test_unary_operators(prim, complex_):
    a = primary(prim, "m s^-1", complex_=complex_)
    obj = a.value
    neg = -obj
    assert neg.yunits == obj.yunits and type(neg) is type(obj)
    np.testing.assert_array_equal(neg.y, -obj.y)
    np.testing.assert_array_equal(neg.dy, obj.dy)
    assert +obj is obj
    ab = abs(obj)
    np.testing.assert_array_equal(ab.y, np.abs(obj.y))
    np.testing.assert_array_equal(ab.dy, obj.dy)
    assert np.negative(obj).equals(neg)


# -- rebuilding with a changed operand ------------------------------------------------------------

@pytest.mark.parametrize("sym", list(OPS))
def test_rebuild_with_a_changed_number(sym):
    a = lt.TimeSeries.from_expression("1 + t", fs=1, nsecs=5, yunits="")
    r = OPS[sym](a, 2.0)
    name = OPNAMES[sym]
    changed = lt.rebuild(r, changes={name: {"b": 3.0}})
    np.testing.assert_allclose(changed.y, OPS[sym](a.y, 3.0), rtol=1e-15)
    assert_rebuilds(r)


@pytest.mark.parametrize("sym", list(OPS))
def test_scripts_of_operators_rebuild(sym):
    a = lt.TimeSeries.from_expression("1 + t", fs=1, nsecs=5, yunits="m")
    b = lt.TimeSeries.from_expression("2 + t^2", fs=1, nsecs=5, yunits="m" if sym in "+-" else "")
    r = OPS[sym](OPS[sym](a, b), 1.5) if sym != "**" else OPS[sym](a, 2.0)
    assert_script_replays(r)


def test_quantities_take_a_cdatas_units():
    c = lt.CData([1.0, 2.0], yunits="s", dy=0.1)
    assert u.Quantity(c).unit == u.s
    r = (2 * u.m) * c
    assert r.unit == u.m * u.s
    np.testing.assert_array_equal(r.value, [2.0, 4.0])
    with pytest.raises(UnitsError):
        (2 * u.m) + c
    assert c.unit == c.yunits


SPECIAL_NUMBERS = [2**70, -(2**63), 2**63, complex(float("nan"), 1.0), complex(1.0, float("-inf")), float("nan"),
                   float("inf"), -0.0, np.float32(1.5), np.int8(-3), np.uint64(2**64 - 1), True, 5e-324]


@pytest.mark.parametrize("sym", ["+", "-", "*", "/"])
@pytest.mark.parametrize("number", SPECIAL_NUMBERS, ids=repr)
def test_special_numbers_compute_record_and_script(number, sym):
    a = lt.TimeSeries([1.0, -2.0, 0.5], fs=1.0, yunits="m")
    with np.errstate(all="ignore"):
        r = OPS[sym](a, number)
        ref = OPS[sym](a.y, np.asarray(number, dtype=np.complex128 if isinstance(number, complex) else float))
    np.testing.assert_array_equal(r.y, ref)
    assert_rebuilds(r)
    ns: dict = {}
    with np.errstate(all="ignore"):
        exec(compile(r.history.to_script(), "<script>", "exec"), ns)
    assert ns["result"].equals(r), ns["result"].differences(r)


def test_numbers_beyond_float_range_are_refused():
    with pytest.raises(ParameterError, match="too large"):
        lt.TimeSeries([1.0], fs=1.0) * 10**400
