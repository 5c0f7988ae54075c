"""The shared validators: each accepts what it documents and refuses the rest with a pyltpda error
that names the parameter and quotes its value."""

import math
import os
import subprocess
import sys
import threading
import warnings

import astropy.units as u
import numpy as np
import pytest

import pyltpda as lt
from pyltpda import validation as v
from pyltpda.errors import (
    ParameterError,
    ParameterTypeError,
    PyltpdaDeprecationWarning,
    PyltpdaError,
    SizeLimitError,
    UnitsError,
    XAxisError,
)


@pytest.mark.parametrize("good, expected", [(3, 3), (np.int32(3), 3), (3.0, 3), (1e4, 10000),
                                            (np.float32(8.0), 8), (np.array(5), 5)])
def test_as_int_accepts_integers_and_integral_floats(good, expected):
    out = v.as_int(good, "n", minimum=1)
    assert out == expected and type(out) is int


@pytest.mark.parametrize("bad", [True, False, None, "3", b"3", math.inf, -math.inf, math.nan, 2.5,
                                 [3], (3,), np.array([3, 4]), 3 + 0j, object()])
def test_as_int_refuses_everything_else_naming_the_parameter(bad):
    with pytest.raises(PyltpdaError) as exc:
        v.as_int(bad, "nfft", minimum=1, opname="psd")
    assert isinstance(exc.value, ValueError | TypeError)
    assert str(exc.value).startswith("psd: nfft=")


def test_as_int_range_is_inclusive():
    assert v.as_int(1, "k", minimum=1, maximum=3) == 1 and v.as_int(3, "k", minimum=1, maximum=3) == 3
    for bad in (0, 4):
        with pytest.raises(ParameterError, match=rf"k={bad} must be an integer in \[1, 3\]"):
            v.as_int(bad, "k", minimum=1, maximum=3)


def test_as_float_ranges_inclusive_and_exclusive():
    assert v.as_float(0, "x", minimum=0) == 0.0
    with pytest.raises(ParameterError, match=r"x=0 must be > 0"):
        v.as_float(0, "x", minimum=0, low="exclusive")
    with pytest.raises(ParameterError, match=r"olap=100 must be in \[0, 100\)"):
        v.as_float(100, "olap", minimum=0, maximum=100, high="exclusive")
    assert v.as_float(99.9, "olap", minimum=0, maximum=100, high="exclusive") == 99.9
    for bad in (math.inf, math.nan):
        with pytest.raises(ParameterError, match="x="):
            v.as_float(bad, "x")
    assert v.as_float(math.inf, "x", finite=False) == math.inf
    for bad in (None, "1", True, [1.0], 1j):
        with pytest.raises(ParameterTypeError, match="x="):
            v.as_float(bad, "x")


def test_quantities_convert_to_the_parameter_units():
    assert v.as_float(10 * u.Hz, "fs", unit=u.Hz) == 10.0
    assert v.as_float(0.01 * u.kHz, "fs", unit="Hz") == pytest.approx(10.0, rel=1e-15)
    assert v.as_float(2 * u.min, "nsecs", unit=u.s) == 120.0
    with pytest.raises(UnitsError, match=r"fs=.*cannot be converted to \[Hz\]"):
        v.as_float(10 * u.m, "fs", unit=u.Hz)
    with pytest.raises(UnitsError, match="factor="):
        v.as_float(3 * u.s, "factor")  # no unit declared: only dimensionless Quantities
    assert v.as_float(3 * u.dimensionless_unscaled, "factor") == 3.0
    arr = v.as_float_array([10 * u.s, 20 * u.s, 1 * u.min], "times", unit=u.s)
    np.testing.assert_array_equal(arr, [10.0, 20.0, 60.0])
    np.testing.assert_array_equal(v.as_float_array([1, 2] * u.kHz, "f", unit=u.Hz), [1e3, 2e3])


def test_as_float_array_checks_elements():
    with pytest.raises(ParameterError, match=r"f must be finite \(element 1 is nan\)"):
        v.as_float_array([1.0, np.nan], "f")
    with pytest.raises(ParameterError, match=r"f: every element must be > 0 \(got 0.0\)"):
        v.as_float_array([0.0, 1.0], "f", minimum=0, low="exclusive")
    with pytest.raises(ParameterTypeError, match="f="):
        v.as_float_array(["a"], "f")
    with pytest.raises(ParameterError, match="2-d"):
        v.as_float_array([1.0], "m", ndim=2)
    with pytest.raises(SizeLimitError, match="f has 11 elements"):
        v.as_float_array(np.zeros(11), "f", max_size=10)


def test_as_bool_takes_only_booleans():
    assert v.as_bool(np.bool_(True), "antialias") is True
    for bad in ("no", 1, None, 0.0):
        with pytest.raises(ParameterTypeError, match="antialias="):
            v.as_bool(bad, "antialias")


def test_one_of_is_case_insensitive_with_aliases_and_a_suggestion():
    assert v.one_of("fps", "method", ("FPS", "linear")) == "FPS"
    assert v.one_of("LINEAR", "method", ("FPS", "linear")) == "linear"
    assert v.one_of("Butterworth", "type", {"butter": "butter", "butterworth": "butter"}) == "butter"
    with pytest.raises(ParameterError, match="did you mean 'linear'"):
        v.one_of("lineer", "method", ("FPS", "linear"))
    with pytest.raises(ParameterError, match="must be one of 'A', 'a'"):
        v.one_of("B", "x", ("A", "a"), case_sensitive=True)
    with pytest.raises(ParameterTypeError, match="method=3"):
        v.one_of(3, "method", ("FPS",))


def test_size_limit_context_environment_and_default(monkeypatch):
    monkeypatch.delenv("PYLTPDA_MAX_SAMPLES", raising=False)
    assert v.max_samples() == v.DEFAULT_MAX_SAMPLES
    monkeypatch.setenv("PYLTPDA_MAX_SAMPLES", "1e6")
    assert v.max_samples() == 10**6
    with v.limits(max_samples=10):
        assert v.max_samples() == 10
        with v.limits(max_samples=20):
            assert v.max_samples() == 20
        assert v.max_samples() == 10
        with pytest.raises(SizeLimitError) as exc:
            v.check_size(11, "n=11", opname="zeros")
        assert isinstance(exc.value, MemoryError) and isinstance(exc.value, ParameterError)
        assert "zeros: n=11 asks for 11 samples, more than the limit of 10" in str(exc.value)
    assert v.max_samples() == 10**6
    monkeypatch.setenv("PYLTPDA_MAX_SAMPLES", "lots")
    with pytest.raises(ParameterError, match="PYLTPDA_MAX_SAMPLES='lots'"):
        v.max_samples()
    for bad in (math.inf, math.nan, 1e300, "x", None):
        with pytest.raises(SizeLimitError):
            v.check_size(bad, "n", limit=10)


def test_size_limit_is_per_thread():
    seen = []
    with v.limits(max_samples=5):
        t = threading.Thread(target=lambda: seen.append(v.max_samples()))
        t.start()
        t.join()
        assert v.max_samples() == 5
    assert seen == [v.max_samples()]  # a new thread starts from the environment/default


def test_environment_limit_reaches_operations(tmp_path):
    code = ("import pyltpda as lt\n"
            "try:\n    lt.TimeSeries.zeros(fs=1, nsecs=101)\nexcept MemoryError as e:\n    print(e)\n")
    env = dict(os.environ, PYLTPDA_MAX_SAMPLES="100")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout
    assert "more than the limit of 100" in out


def _ts(t0=0.0, fs=10.0, n=100, toffset=0.0, name="a"):
    ts = lt.TimeSeries(np.zeros(n), fs=fs, t0=t0, name=name)
    return ts if toffset == 0 else ts.timeshift(toffset)


def test_aligned_tolerances_are_the_documented_ones():
    a = _ts()
    v.aligned(a, _ts(fs=10.0 * (1 + 0.5e-12)), "op")
    v.aligned(a, _ts(t0=0.5e-9), "op")
    with pytest.raises(XAxisError, match="sampling frequencies differ: ts.fs=10.0 Hz, other.fs=10.01"):
        v.aligned(a, _ts(fs=10.01), "op")
    with pytest.raises(XAxisError) as exc:
        v.aligned(a, _ts(t0=1.46e9), "cpsd", names=("a", "d"))
    msg = str(exc.value)
    assert "a starts at 1980-01-06T00:00:00.000 UTC" in msg and "d at 2026-" in msg
    assert "lt.common_interval([a, d])" in msg
    with pytest.raises(XAxisError, match=r"lengths differ: len\(ts\)=100 != len\(other\)=99"):
        v.aligned(a, _ts(n=99), "op")
    v.aligned(a, _ts(n=99), "op", length=False)
    uneven = lt.TimeSeries(np.zeros(3), x=[0.0, 1.0, 3.0])
    with pytest.raises(ParameterError, match="unevenly sampled"):
        v.aligned(a, uneven, "op")


def test_finite_data_names_the_first_bad_sample_and_the_count():
    y = np.zeros(20)
    y[[3, 7]] = [np.nan, np.inf]
    ts = lt.TimeSeries(y, fs=2.0, t0="2016-03-01T12:00:00", name="x1")
    with pytest.raises(ParameterError) as exc:
        v.finite_data(ts, "filter")
    msg = str(exc.value)
    assert "filter: the data ts='x1' contains 2 non-finite values, the first nan at index 3" in msg
    assert "t = 1.5 s from t0 (2016-03-01T12:00:01.500 UTC)" in msg
    assert v.finite_data(_ts(), "filter").name == "a"


def test_series_and_evenly_sampled():
    with pytest.raises(ParameterTypeError, match="psd: ts= needs a TimeSeries, got list"):
        v.evenly_sampled([1, 2], "psd")
    with pytest.raises(ParameterTypeError, match="obj= needs a FrequencySeries or XYData"):
        v.series(_ts(), "op", "obj", kinds=(lt.FrequencySeries, lt.XYData))


def test_renamed_parameters_warn_and_forward():
    @v.renamed_parameters("0.2", n="count")
    def f(count=1):
        return count

    with pytest.warns(PyltpdaDeprecationWarning, match="n= is deprecated since pyltpda 0.2; call it count="):
        assert f(n=3) == 3
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert f(count=4) == 4
    with pytest.raises(ParameterError, match="not both"):
        f(n=1, count=2)
    assert issubclass(PyltpdaDeprecationWarning, FutureWarning)


def test_renamed_parameter_of_a_registered_operation_records_the_new_name():
    from pyltpda.history.node import Node
    from pyltpda.history.registry import _REGISTRY, check_node, operation

    @operation("_test_renamed_op", category="testing")
    @v.renamed_parameters("0.2", k="factor")
    def op(obj, factor=1.0):
        """Scale (test only)."""
        return obj._replace(y=obj.y * factor)

    try:
        a = _ts()
        with pytest.warns(PyltpdaDeprecationWarning) as rec:
            b = op(a, k=2.0)
        assert rec[0].filename == __file__  # attributed to the caller's line
        assert "factor" in b.history.node.params and "k" not in b.history.node.params
        check_node(Node("_test_renamed_op", 1, {"k": 2.0}, (), None, "0.1.0"))  # a stored old name
        with pytest.raises(lt.errors.HistoryError, match="no parameter 'q'"):
            check_node(Node("_test_renamed_op", 1, {"q": 2.0}, (), None, "0.1.0"))
    finally:
        del _REGISTRY["_test_renamed_op"]


def test_warning_points_at_the_callers_line():
    with pytest.warns(lt.errors.PyltpdaWarning) as rec:
        v.warn("look")
    assert rec[0].filename == __file__
