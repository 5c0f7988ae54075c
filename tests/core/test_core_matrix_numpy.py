"""Matrix: numpy functions and ufuncs × data types.

The recorded operations answer where pyltpda has one (``np.sin(obj)``, ``np.mean(obj)``,
``np.real(obj)``); everything else gets numpy's own answer on the plain values, as an array
would (``np.isfinite(obj)``, ``np.cumsum(obj)``, ``np.std(obj, ddof=1)``) — never an error
about numpy's keywords, nor a bound method.
"""

from __future__ import annotations

import numpy as np
import pytest

import pyltpda as lt


def objects():
    y = np.array([0.5, -1.5, 2.0, 3.5, -0.25, 1.0])
    z = y + 1j * y[::-1]
    return {
        "ts": lt.TimeSeries(y, fs=2.0, yunits="m", dy=np.full(6, 0.1)),
        "ts_complex": lt.TimeSeries(z, fs=2.0, yunits="m"),
        "fs": lt.FrequencySeries(y, f=np.arange(6.0), yunits="m"),
        "xy": lt.XYData(y, x=np.arange(6.0), yunits="m"),
        "cdata2d": lt.CData(y.reshape(2, 3), yunits="m"),
    }


KINDS = sorted(objects())
REDUCTIONS = {np.mean: "mean", np.median: "median", np.std: "std", np.var: "var", np.sum: "sum",
              np.min: "min", np.max: "max", np.amin: "min", np.amax: "max"}


@pytest.mark.parametrize("axis", ["none", None, 0, -1])
@pytest.mark.parametrize("func", list(REDUCTIONS), ids=lambda f: f.__name__)
@pytest.mark.parametrize("kind", KINDS)
def test_numpy_reductions_are_the_recorded_ones(kind, func, axis):
    obj = objects()[kind]
    out = func(obj) if axis == "none" else func(obj, axis=axis)
    direct = getattr(obj, REDUCTIONS[func])(axis=None if axis == "none" else axis)
    assert isinstance(out, lt.CData)
    assert out.equals(direct), out.differences(direct)
    assert out.history.node.op == REDUCTIONS[func]
    if axis not in ("none", None):
        assert func(obj, axis).equals(direct)  # axis given positionally


@pytest.mark.parametrize(("func", "kw"), [(np.std, {"ddof": 1}), (np.var, {"ddof": 1}), (np.mean, {"dtype": np.float32}),
                                          (np.sum, {"keepdims": True}), (np.max, {"initial": 10.0}),
                                          (np.median, {"keepdims": True})])
@pytest.mark.parametrize("kind", ["ts", "cdata2d"])
def test_numpy_reductions_with_other_keywords_answer_as_for_arrays(kind, func, kw):
    obj = objects()[kind]
    np.testing.assert_array_equal(func(obj, **kw), func(np.asarray(obj.y), **kw))


@pytest.mark.parametrize("func", [np.real, np.imag])
@pytest.mark.parametrize("kind", KINDS)
def test_real_and_imag_are_objects(kind, func):
    obj = objects()[kind]
    out = func(obj)
    assert type(out) is type(obj)
    np.testing.assert_array_equal(out.y, func(obj.y))
    assert out.yunits == obj.yunits


UFUNCS = [np.isfinite, np.isnan, np.isinf, np.sign, np.floor, np.rint, np.square, np.log2, np.expm1, np.arctanh]
BINARY = [np.maximum, np.minimum, np.greater, np.less_equal, np.equal, np.hypot, np.arctan2, np.fmod,
          np.floor_divide, np.logaddexp]


@pytest.mark.parametrize("ufunc", UFUNCS, ids=lambda f: f.__name__)
@pytest.mark.parametrize("kind", KINDS)
def test_other_ufuncs_answer_as_for_arrays(kind, ufunc):
    obj = objects()[kind]
    with np.errstate(all="ignore"):
        try:
            expected = ufunc(obj.y)
        except TypeError:  # no complex loop in numpy: the same error for the object
            with pytest.raises(TypeError):
                ufunc(obj)
            return
        np.testing.assert_array_equal(ufunc(obj), expected)


@pytest.mark.parametrize("ufunc", BINARY, ids=lambda f: f.__name__)
@pytest.mark.parametrize("kind", [k for k in KINDS if k != "ts_complex"])
def test_other_binary_ufuncs_answer_as_for_arrays(kind, ufunc):
    obj = objects()[kind]
    with np.errstate(all="ignore"):
        np.testing.assert_array_equal(ufunc(obj, 0.75), ufunc(obj.y, 0.75))
        np.testing.assert_array_equal(ufunc(0.75, obj), ufunc(0.75, obj.y))
        np.testing.assert_array_equal(ufunc(obj, obj), ufunc(obj.y, obj.y))


@pytest.mark.parametrize("kind", KINDS)
def test_ufunc_methods_and_out_answer_as_for_arrays(kind):
    obj = objects()[kind]
    np.testing.assert_array_equal(np.add.reduce(obj, axis=None), np.add.reduce(obj.y, axis=None))
    np.testing.assert_array_equal(np.multiply.accumulate(obj.y.reshape(-1)),
                                  np.multiply.accumulate(np.asarray(obj).reshape(-1)))
    out = np.empty(obj.y.shape, dtype=obj.y.dtype)
    res = np.add(obj, 1.0, out=out)
    assert res is out
    np.testing.assert_array_equal(out, obj.y + 1.0)


@pytest.mark.parametrize(("func", "args"), [
    (np.cumsum, ()), (np.diff, ()), (np.sort, ()), (np.argmax, ()), (np.ptp, ()), (np.percentile, (30,)),
    (np.average, ()), (np.nanmean, ()), (np.round, (1,)), (np.clip, (0.0, 1.0)), (np.abs, ()), (np.copy, ()),
    (np.shape, ()), (np.size, ()), (np.ndim, ()), (np.iscomplexobj, ()), (np.linalg.norm, ()), (np.fft.fft, ()),
])
@pytest.mark.parametrize("kind", KINDS)
def test_other_numpy_functions_see_the_values(kind, func, args):
    obj = objects()[kind]
    if obj.is_complex and func is np.percentile:
        with pytest.raises(TypeError, match="real"):
            func(obj, *args)
        return
    got = func(obj, *args)
    if isinstance(got, lt.CData | lt.TimeSeries | lt.FrequencySeries | lt.XYData):  # np.abs: recorded
        got = got.y
    np.testing.assert_array_equal(got, func(obj.y, *args))


def test_concatenate_and_stack_see_the_values():
    a, b = objects()["ts"], objects()["fs"]
    np.testing.assert_array_equal(np.concatenate([a, b]), np.concatenate([a.y, b.y]))
    np.testing.assert_array_equal(np.stack([a, a]), np.stack([a.y, a.y]))
    np.testing.assert_array_equal(np.asarray(a), a.y)
