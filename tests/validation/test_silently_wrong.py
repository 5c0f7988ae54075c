"""Inputs that used to give a wrong result without a word now raise or warn.

Each test fails on the code before the shared validation layer: cross-spectra of series that do not
start together, filters fed NaN, ``olap`` given as a fraction, filters whose input units differ from
the data's.
"""

import warnings

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import ParameterError, SuspiciousParameterWarning, UnitsWarning, XAxisError

CROSS = ["cpsd", "tfe", "cohere", "lcpsd", "ltfe", "lcohere"]


def _pair(t0_b="2016-03-01T12:00:00"):
    a = lt.TimeSeries.randn(fs=10, nsecs=100, seed=1, t0="1970-01-01T00:00:00", yunits="m", name="a")
    d = lt.TimeSeries.randn(fs=10, nsecs=100, seed=2, t0=t0_b, yunits="m", name="d")
    return a, d


@pytest.mark.parametrize("op", CROSS)
def test_cross_spectra_refuse_different_start_times(op):
    a, d = _pair()
    with pytest.raises(XAxisError) as exc:
        getattr(a, op)(d)
    msg = str(exc.value)
    assert "1970-01-01T00:00:00.000" in msg and "2016-03-01T12:00:00.000" in msg
    assert "common_interval" in msg
    with pytest.raises(XAxisError):  # the same refusal as arithmetic gives
        a + d


@pytest.mark.parametrize("op", CROSS)
def test_cross_spectra_refuse_different_segment_offsets(op):
    a = lt.TimeSeries.randn(fs=10, nsecs=200, seed=1, t0="2016-03-01T12:00:00", name="a")
    first, second = a.split(chunks=2)  # same t0, second starts 100 s later (toffset)
    with pytest.raises(XAxisError, match=r"start times differ.*12:00:00.000 UTC.*12:01:40.000 UTC"):
        getattr(first, op)(second)


@pytest.mark.parametrize("op", CROSS)
def test_cross_spectra_of_aligned_series_still_work_after_common_interval(op):
    a = lt.TimeSeries.randn(fs=10, nsecs=200, seed=1, t0="2016-03-01T12:00:00", name="a")
    b = lt.TimeSeries.randn(fs=10, nsecs=200, seed=2, t0="2016-03-01T12:00:50", name="b")
    span = lt.common_interval([a, b])
    a2, b2 = a.split(timespans=span)[0], b.split(timespans=span)[0]
    kw = {"jdes": 20} if op.startswith("l") else {}
    assert len(getattr(a2, op)(b2, **kw)) > 0


@pytest.mark.parametrize("op", ["filter", "filtfilt", "fftfilt"])
def test_filters_refuse_nan_and_inf(op):
    y = np.random.default_rng(1).standard_normal(1000)
    y[10] = np.nan
    ts = lt.TimeSeries(y, fs=10.0, name="x")
    flt = lt.MFIR.lowpass(ntaps=31, fc=1.0, fs=10.0) if op == "fftfilt" else \
        lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0)
    with pytest.raises(ParameterError, match=r"contains nan at index 10, t = 1 s from t0"):
        getattr(ts, op)(flt)
    y[10] = np.inf
    with pytest.raises(ParameterError, match="inf at index 10"):
        getattr(lt.TimeSeries(y, fs=10.0), op)(flt)


@pytest.mark.parametrize("op", ["psd", "cpsd", "lpsd", "spectrogram"])
def test_olap_as_a_fraction_warns(op):
    ts = lt.TimeSeries.randn(fs=10, nsecs=100, seed=1)
    call = {"psd": lambda **k: ts.psd(**k), "cpsd": lambda **k: ts.cpsd(ts, **k),
            "lpsd": lambda **k: ts.lpsd(jdes=20, **k), "spectrogram": lambda **k: ts.spectrogram(nfft=100, **k)}
    with pytest.warns(SuspiciousParameterWarning, match=r"olap=0.5 is a percentage.*olap=50"):
        call[op](olap=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        call[op](olap=50)
        call[op](olap=0)


@pytest.mark.parametrize("op", ["filter", "filtfilt"])
def test_filter_input_units_that_do_not_match_warn(op):
    ts = lt.TimeSeries.randn(fs=10, nsecs=100, seed=1, yunits="m")
    flt = lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0, iunits="V", ounits="V")
    with pytest.warns(UnitsWarning, match=r"expects input in \[V\] but the data .* is in \[m\]") as rec:
        out = getattr(ts, op)(flt)
    assert rec[0].filename == __file__
    assert out.yunits == lt.parse_unit("m")  # the result is still computed as before
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        getattr(ts, op)(lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0, iunits="m", ounits="V"))
        getattr(ts, op)(lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0))  # dimensionless: any data
