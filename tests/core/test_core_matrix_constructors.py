"""Matrix: constructors × kinds of input (arrays, lists, Quantities, numbers of every numpy type)
× bad input — every bad input is refused with one of pyltpda's errors that names the parameter."""

from __future__ import annotations

import astropy.units as u
import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import InvalidObjectError, ParameterError, PyltpdaError, UnitsError
from pyltpda.testing import assert_rebuilds


def build(kind: str, y, **kw):
    if kind == "ts":
        return lt.TimeSeries(y, **({"fs": 2.0} | kw))
    if kind == "ts_x":
        return lt.TimeSeries(y, **({"x": np.cumsum(np.arange(1.0, np.size(y) + 1))} | kw))
    if kind == "fs":
        return lt.FrequencySeries(y, **({"f": np.arange(np.size(y), dtype=float)} | kw))
    if kind == "xy":
        return lt.XYData(y, **({"x": np.arange(np.size(y), dtype=float)} | kw))
    return lt.CData(y, **kw)


KINDS = ["ts", "ts_x", "fs", "xy", "cdata"]
VALUES = [[1.0, 2.0, 3.0], (1, 2, 3), np.array([1, 2, 3], dtype=np.int8), np.array([1, 2, 3], dtype=np.uint64),
          np.array([1.0, 2.0, 3.0], dtype=np.float32), np.array([True, False, True]),
          np.array([1 + 1j, 2, 3], dtype=np.complex64), np.arange(3.0)[::-1], np.ones((3, 2))[:, 0]]


@pytest.mark.parametrize("value", VALUES, ids=lambda v: type(v).__name__ + str(getattr(v, "dtype", "")))
@pytest.mark.parametrize("kind", KINDS)
def test_values_become_read_only_float64_or_complex128_copies(kind, value):
    obj = build(kind, value)
    expected = np.asarray(value)
    assert obj.y.dtype == (np.complex128 if expected.dtype.kind == "c" else np.float64)
    np.testing.assert_array_equal(obj.y, expected.astype(obj.y.dtype))
    assert not obj.y.flags.writeable
    if isinstance(value, np.ndarray):
        assert not np.shares_memory(obj.y, value)
        value_before = value.copy()
        if value.flags.writeable:
            value[...] = value[::-1]  # the caller's array stays theirs
            np.testing.assert_array_equal(obj.y, value_before.astype(obj.y.dtype))
    assert_rebuilds(obj)


@pytest.mark.parametrize("kind", KINDS)
def test_quantities_give_their_units(kind):
    obj = build(kind, [1.0, 2.0, 3.0] * u.km, dy=[1.0, 2.0, 3.0] * u.m)
    assert obj.yunits == u.km
    np.testing.assert_allclose(obj.dy, [0.001, 0.002, 0.003])
    conv = build(kind, [1.0, 2.0, 3.0] * u.km, yunits="m")
    assert conv.yunits == u.m
    np.testing.assert_allclose(conv.y, [1000.0, 2000.0, 3000.0])
    with pytest.raises(UnitsError, match="y in \\[km\\]"):
        build(kind, [1.0, 2.0, 3.0] * u.km, yunits="s")
    with pytest.raises(UnitsError, match="dy"):
        build(kind, [1.0, 2.0, 3.0], dy=[1.0, 1.0, 1.0] * u.s)
    for back in (lt.rebuild(obj), lt.rebuild(conv)):
        assert back.yunits in (u.km, u.m)


def test_quantity_axes_are_converted():
    ts = lt.TimeSeries([1.0, 2.0, 4.0], x=[0.0, 1.0, 3.0] * u.min)
    np.testing.assert_array_equal(ts.x, [0.0, 60.0, 180.0])
    assert lt.TimeSeries([1.0, 2.0], fs=2 * u.kHz).fs == 2000.0
    assert lt.TimeSeries([1.0], fs=1, toffset=1 * u.min).toffset == 60.0
    np.testing.assert_array_equal(lt.FrequencySeries([1.0], f=[1.0] * u.kHz).f, [1000.0])
    assert lt.FrequencySeries([1.0], f=[1.0], fs=1 * u.kHz).fs == 1000.0
    d = lt.XYData([1.0], x=[2.0] * u.V)
    assert d.xunits == u.V
    np.testing.assert_array_equal(lt.XYData([1.0], x=[2.0] * u.V, xunits="mV").x, [2000.0])
    with pytest.raises(UnitsError):
        lt.TimeSeries([1.0, 2.0], x=[0.0, 1.0] * u.m)
    with pytest.raises(UnitsError):
        lt.TimeSeries([1.0, 2.0], fs=2 * u.m)


def test_one_sample_with_fs_and_x_is_even():
    ts = lt.TimeSeries([1.0], x=[5.0], fs=2.0)
    assert ts.fs == 2.0 and ts.toffset == 5.0 and ts.x.tolist() == [5.0]


BAD = [
    ("ts", {"y": np.ones((2, 2))}, "1-D"), ("ts", {"y": ["a", "b"]}, "numeric"), ("ts", {"y": None}, "numeric"),
    ("ts", {"y": 1.0}, "1-D"), ("ts", {"fs": np.nan}, "fs=nan"), ("ts", {"fs": 0.0}, "fs=0.0"),
    ("ts", {"fs": -2.0}, "fs=-2.0"), ("ts", {"fs": "a"}, "fs='a'"), ("ts", {"fs": None}, "needs fs"),
    ("ts", {"toffset": np.nan}, "toffset=nan"), ("ts", {"toffset": "a"}, "toffset='a'"),
    ("ts", {"t0": "yesterday"}, "t0='yesterday'"), ("ts", {"t0": [1, 2]}, "t0=\\[1, 2\\]"),
    ("ts", {"dy": [-1.0, 1.0, 1.0]}, "non-negative"), ("ts", {"dy": [1j, 1, 1]}, "real"),
    ("ts", {"dy": [1.0, 2.0]}, "shape"), ("ts", {"yunits": "furlongs"}, "furlongs"), ("ts", {"yunits": 3}, "unit=3"),
    ("ts_x", {"x": [1.0, 0.0, 2.0]}, "strictly increasing"), ("ts_x", {"x": [0.0, 1.0]}, "len"),
    ("ts_x", {"x": [0.0, np.nan, 2.0]}, "finite"), ("ts_x", {"x": [0.0, 1.0, 1j]}, "real"),
    ("ts_x", {"x": [0.0, 1.0, 2.0], "fs": 2.0}, "not evenly sampled at fs=2.0"),
    ("fs", {"f": [2.0, 1.0, 0.0]}, "increasing"), ("fs", {"f": [-1.0, 0.0, 1.0]}, "non-negative"),
    ("fs", {"f": [0.0, 1.0, np.inf]}, "finite"), ("fs", {"enbw": "a"}, "enbw='a'"),
    ("fs", {"enbw": [1.0, 2.0]}, "enbw has shape"), ("fs", {"navs": np.array([1, 2])}, "navs has shape"),
    ("fs", {"fs": -1.0}, "fs=-1.0"), ("xy", {"x": [1.0, 2.0]}, "equal length"), ("xy", {"x": [1j, 1, 2]}, "real"),
    ("cdata", {"y": np.array([1, "a"], dtype=object)}, "numeric"), ("cdata", {"y": "a"}, "numeric"),
    ("cdata", {"y": {"a": 1}}, "numeric"),
]


@pytest.mark.parametrize(("kind", "kw", "match"), BAD)
def test_bad_input_is_refused_naming_it(kind, kw, match):
    kw = dict(kw)
    y = kw.pop("y", [1.0, 2.0, 3.0])
    with pytest.raises(PyltpdaError, match=match) as info:
        build(kind, y, **kw)
    assert isinstance(info.value, InvalidObjectError | ParameterError | UnitsError)
