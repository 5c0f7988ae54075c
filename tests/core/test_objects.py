import astropy.units as u
import numpy as np
import pytest
from astropy.time import Time

import pyltpda as lt
from pyltpda.errors import InvalidObjectError, ParameterError


def test_timeseries_even_attributes():
    ts = lt.TimeSeries(np.arange(5.0), fs=2.0, yunits="m", name="x", t0="2016-03-01T00:00:00")
    assert ts.fs == 2.0
    assert ts.nsecs == 2.5
    assert len(ts) == 5
    np.testing.assert_array_equal(ts.x, [0, 0.5, 1.0, 1.5, 2.0])
    assert ts.t is not None and np.array_equal(ts.t, ts.x)
    assert ts.yunits == u.m
    assert ts.xunits == u.s
    assert isinstance(ts.t0, Time) and ts.t0.scale == "utc"
    assert ts.t0.isot.startswith("2016-03-01T00:00:00")
    assert ts.dy is None


def test_timeseries_uneven_and_even_detection():
    uneven = lt.TimeSeries([1.0, 2.0, 3.0], x=[0.0, 1.0, 3.0])
    assert uneven.fs is None
    np.testing.assert_array_equal(uneven.x, [0.0, 1.0, 3.0])
    assert uneven.nsecs == 3.0
    even = lt.TimeSeries([1.0, 2.0, 3.0], x=[10.0, 10.5, 11.0])
    assert even.fs == 2.0
    assert even.toffset == 10.0
    np.testing.assert_allclose(even.x, [10.0, 10.5, 11.0], rtol=0, atol=1e-12)


def test_t0_from_gps_seconds():
    ts = lt.TimeSeries([1.0], fs=1.0, t0=1e9)
    assert abs((ts.t0 - Time(1e9, format="gps")).to_value(u.s)) < 1e-6


def test_immutability():
    ts = lt.TimeSeries([1.0, 2.0], fs=1.0)
    with pytest.raises(AttributeError, match="immutable"):
        ts.name = "other"
    with pytest.raises(ValueError):
        ts.y[0] = 5.0
    with pytest.raises(AttributeError):
        ts._y = np.zeros(2)


def test_constructor_copies_input():
    y = np.array([1.0, 2.0, 3.0])
    ts = lt.TimeSeries(y, fs=1.0)
    y[0] = 99.0
    assert ts.y[0] == 1.0


def test_complex_data_and_dy():
    ts = lt.TimeSeries(np.array([1 + 1j, 2 - 1j]), fs=1.0, dy=[0.1, 0.2])
    assert ts.is_complex
    np.testing.assert_array_equal(ts.dy, [0.1, 0.2])
    scalar_dy = lt.TimeSeries([1.0, 2.0], fs=1.0, dy=0.5)
    np.testing.assert_array_equal(scalar_dy.dy, [0.5, 0.5])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"y": [1.0, 2.0]}, "needs fs"),
        ({"y": [1.0, 2.0], "fs": -1.0}, "fs=-1.0"),
        ({"y": [1.0, 2.0], "fs": float("nan")}, "fs=nan"),
        ({"y": [1.0, 2.0], "x": [0.0, 0.0]}, "strictly increasing"),
        ({"y": [1.0, 2.0], "x": [0.0]}, "len"),
        ({"y": [[1.0, 2.0]], "fs": 1.0}, "1-D"),
        ({"y": ["a", "b"], "fs": 1.0}, "numeric"),
        ({"y": [1.0, 2.0], "fs": 1.0, "dy": [1.0]}, "dy"),
        ({"y": [1.0, 2.0], "fs": 1.0, "dy": [-1.0, 1.0]}, "non-negative"),
        ({"y": [1.0], "fs": 1.0, "t0": "not a time"}, "t0"),
    ],
)
def test_bad_construction(kwargs, match):
    with pytest.raises((InvalidObjectError, ParameterError), match=match):
        lt.TimeSeries(**kwargs)


def test_frequencyseries():
    fsr = lt.FrequencySeries([1.0, 2.0, 3.0], f=[0.1, 0.2, 0.3], yunits="m^2 Hz^-1", fs=10.0,
                             enbw=0.01, navs=16)
    np.testing.assert_array_equal(fsr.f, fsr.x)
    assert fsr.yunits == u.m**2 / u.Hz
    assert fsr.navs == 16 and fsr.enbw == 0.01 and fsr.fs == 10.0
    with pytest.raises(InvalidObjectError, match="increasing"):
        lt.FrequencySeries([1.0, 2.0], f=[0.2, 0.1])
    with pytest.raises(InvalidObjectError, match="non-negative"):
        lt.FrequencySeries([1.0], f=[-1.0])


def test_xydata_and_cdata():
    d = lt.XYData([1.0, 4.0], x=[1.0, 2.0], xunits="V", yunits="m")
    assert d.xunits == u.V and d.yunits == u.m
    c = lt.CData(np.eye(2), yunits="kg")
    assert c.y.shape == (2, 2)
    assert float(lt.CData(3.5)) == 3.5
    with pytest.raises(TypeError):
        float(c)


def test_reprs_show_type_name_length_sampling_units():
    ts = lt.TimeSeries(np.zeros(10), fs=10.0, yunits="m s^-2", name="acc")
    text = repr(ts)
    for part in ("TimeSeries", "'acc'", "10 samples", "fs=10 Hz", "1970-01-01", f"[{ts.yunits}]"):
        assert part in text
    fs_text = repr(lt.FrequencySeries([1.0, 2.0], f=[0.5, 1.0], yunits="Hz^-1"))
    assert "0.5–1 Hz" in fs_text and "FrequencySeries" in fs_text
    html = ts._repr_html_()
    assert "<table>" in html and "acc" in html


def test_uuid_unique_and_new_per_result():
    a = lt.TimeSeries([1.0], fs=1.0)
    b = a * 1.0
    assert a.uuid != b.uuid
    assert len(a.uuid) == 36


def test_not_picklable():
    import pickle

    with pytest.raises(TypeError, match="not picklable"):
        pickle.dumps(lt.CData(1.0))


def test_quantity_input_and_data_property():
    ts = lt.TimeSeries([1.0, 2.0] * u.m, fs=1.0, yunits="m")
    q = ts.data
    assert q.unit == u.m and q[1].value == 2.0


def test_testing_helpers():
    from hypothesis import given

    from pyltpda.testing import assert_allclose, assert_equal, timeseries_strategy

    a = lt.TimeSeries([1.0, 2.0], fs=1.0, yunits="m")
    with pytest.raises(AssertionError, match="values differ"):
        assert_equal(a * 2.0, a)
    with pytest.raises(AssertionError, match="units differ"):
        assert_allclose(a.set_yunits("s"), a)

    @given(timeseries_strategy())
    def check(ts):
        assert_equal(lt.rebuild(ts), ts)

    check()


def test_per_bin_navs_and_enbw_are_frozen_copies():
    navs = np.array([3, 4])
    s = lt.FrequencySeries([1.0, 2.0], f=[0.1, 0.2], navs=navs, enbw=np.array([0.1, 0.2]))
    navs[0] = 99
    assert s.navs[0] == 3
    with pytest.raises(ValueError):
        s.navs[1] = 7
    with pytest.raises(ValueError):
        s.enbw[0] = 1.0
    with pytest.raises(InvalidObjectError, match="navs has shape"):
        lt.FrequencySeries([1.0, 2.0], f=[0.1, 0.2], navs=np.array([1, 2, 3]))
