"""Bad input raises clear pyltpda.errors exceptions that quote the data and the request."""

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import ParameterError, ParameterTypeError, PyltpdaError, UnitsError, XAxisError

T0 = "2016-03-01T12:00:00"


@pytest.fixture
def ts():
    return lt.TimeSeries.from_expression("t", fs=10, nsecs=100, t0=T0, yunits="m", name="x1")


def test_split_outside_the_data_states_span_and_request(ts):
    with pytest.raises(ParameterError) as exc:
        ts.split(times=[200, 300])
    msg = str(exc.value)
    assert "[200, 300)" in msg and "0 s to 100 s" in msg and "2016-03-01T12:00:00.000" in msg
    with pytest.raises(ParameterError, match="outside"):
        ts.split(times=["2016-03-02T00:00:00", "2016-03-02T00:01:00"])
    with pytest.raises(ParameterError, match="not inside"):
        ts.split(times=[90, 110], strict=True)
    # partially outside without strict: clipped to the data
    assert len(ts.split(times=[90, 110])[0]) == 100
    with pytest.raises(ParameterError, match="outside 0..1000"):
        ts.split(samples=[900, 1100])
    with pytest.raises(ParameterError, match="exactly one"):
        ts.split(times=[1, 2], chunks=2)
    with pytest.raises(ParameterError, match="odd number"):
        ts.split(times=[1, 2, 3])
    with pytest.raises(ParameterError, match="end before"):
        ts.split(times=[5, 2])
    spec = lt.FrequencySeries([1.0, 2.0, 3.0], f=[1.0, 2.0, 3.0])
    with pytest.raises(ParameterError, match="spans x = 1 to 3"):
        spec.split(frequencies=[5, 6])
    with pytest.raises(ParameterTypeError):
        ts.split(frequencies=[1, 2])


def test_non_integer_downsampling_factor(ts):
    with pytest.raises(ParameterError, match="factor=2.5"):
        ts.downsample(2.5)
    with pytest.raises(ParameterError, match="factor=0"):
        ts.downsample(0)
    with pytest.raises(ParameterError, match="fixfs"):
        ts.resample(np.pi)
    with pytest.raises(ParameterError, match="factor=1.5"):
        ts.upsample(1.5)


def test_interpolation_beyond_the_ends(ts):
    with pytest.raises(ParameterError, match="extrapolate=True") as exc:
        ts.interp(x=[50.0, 120.0])
    assert "0 to 99.9" in str(exc.value)
    out = ts.interp(x=[50.0, 120.0], extrapolate=True)
    assert out.y[1] == pytest.approx(120.0)
    with pytest.raises(ParameterError, match="method="):
        ts.interp(fs=1, method="cubicish")


def test_join_refuses_mixed_units_and_gaps(ts):
    a, b = ts.split(times=[(0, 40), (50, 100)])
    with pytest.raises(UnitsError, match=r"\[V\].*\[m\]"):
        lt.join([a, b.set_yunits("V")])
    with pytest.raises(XAxisError, match="gap of 100 samples"):
        lt.join([a, b])
    with pytest.raises(XAxisError, match="fs="):
        lt.join([a, b.resample(5)], fill="nan")
    with pytest.raises(XAxisError, match="overlaps"):
        lt.join([ts, b], overlap="error")
    with pytest.raises(XAxisError, match="off the sample grid"):
        lt.join([a, b.timeshift(0.03)], fill="nan")


def test_nan_reaching_a_method_names_index_and_time(ts):
    y = np.array(ts.y)
    y[123] = np.nan
    bad = lt.TimeSeries(y, fs=10, t0=T0, yunits="m", name="gappy")
    for call in (lambda: bad.detrend(), lambda: bad.resample(2), lambda: bad.interp(fs=2),
                 lambda: bad.diff(), lambda: bad.delay(0.1), lambda: bad.spikecleaning(),
                 lambda: lt.consolidate([bad, ts])):
        with pytest.raises(ParameterError) as exc:
            call()
        msg = str(exc.value)
        assert "index 123" in msg and "t = 12.3 s" in msg and "2016-03-01T12:00:12.300" in msg
    # methods that can take NaNs
    assert np.isnan(bad.split(samples=[120, 130])[0].y[3])
    assert len(bad.removeval()) == len(bad) - 1
    assert not np.isnan(bad.interpmissing().y).any()


def test_other_bad_parameters(ts):
    with pytest.raises(ParameterError, match="order=11"):
        ts.detrend(order=11)
    with pytest.raises(ParameterError, match="order=1.5"):
        ts.detrend(order=1.5)
    with pytest.raises(ParameterError, match="method='2point'"):
        ts.diff(order=2, method="2point")  # (first-order FPS exists, as in LTPDA)
    with pytest.raises(ParameterError, match="m=0.1"):
        ts.diff(order=1, method="3point", m=0.1)  # m is FPS's coefficient only
    with pytest.raises(ParameterError, match="whole samples"):
        ts.delay(0.05, method="zero")
    with pytest.raises(ParameterError, match="f0="):
        ts.heterodyne(6.0)
    with pytest.raises(ParameterError, match="not allowed"):
        ts.find("__import__('os')")
    with pytest.raises(ParameterError, match="comparison"):
        ts.find("y + 1")
    with pytest.raises(XAxisError, match="no common time"):
        lt.common_interval([ts, ts.timeshift(1000.0)])
    with pytest.raises(ParameterError, match="exactly one"):
        lt.Timespan(T0)
    with pytest.raises(ParameterError, match="before start"):
        lt.Timespan(T0, "2016-03-01T11:00:00")
    with pytest.raises(ParameterError, match="sort an XYData"):
        ts.sort(by="y")
    with pytest.raises(ParameterError, match="touches the end"):
        lt.TimeSeries([np.nan, 1.0, 2.0], fs=1).gapfilling()
    with pytest.raises(ParameterError, match="holds no samples"):
        ts.timeaverage(times=[(500, 600)])
    with pytest.raises(ParameterTypeError):
        lt.split(lt.CData(1.0), chunks=2)
    with pytest.raises(UnitsError):
        ts.offset(lt.CData(1.0, yunits="s"))


def test_errors_are_builtin_too(ts):
    with pytest.raises(ValueError):
        ts.downsample(2.5)
    assert issubclass(ParameterError, PyltpdaError)
