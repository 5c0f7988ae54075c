"""Behaviour of each operation against values worked out by hand or by independent code."""

import astropy.units as u
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy import interpolate, ndimage

import pyltpda as lt

T0 = "2016-03-01T12:00:00"


def ramp(n=100, fs=10.0, t0=T0, units="m"):
    return lt.TimeSeries(np.arange(n, dtype=float), fs=fs, t0=t0, yunits=units, name="ramp")


# -- split / select / Timespan ---------------------------------------------------------------------

def test_split_pieces_are_views_and_keep_times():
    ts = ramp(1000)
    pieces = ts.split(chunks=10)
    assert [len(p) for p in pieces] == [100] * 10
    for k, p in enumerate(pieces):
        assert p.t0 == ts.t0 and p.toffset == pytest.approx(10.0 * k)
        assert np.shares_memory(p.y, ts.y)  # no copies
        assert p.y[0] == 100 * k
    assert [len(p) for p in ramp(1003).split(chunks=10, remainder="drop")] == [100] * 10
    assert len(ramp(1003).split(chunks=10)[-1]) == 103
    assert [len(p) for p in ramp(1003).split(chunks=10, remainder="keep")] == [100] * 10 + [3]
    by_time = ramp(1003).split(duration=25.0)
    assert [len(p) for p in by_time] == [250, 250, 250, 253] and by_time[1].x[0] == 25.0
    with pytest.raises(lt.errors.ParameterError, match="whole number of samples"):
        ramp(100).split(duration=0.25)


def test_split_samples_timespans_and_frequencies():
    ts = ramp(100)
    a, b = ts.split(samples=[(0, 10), (90, 100)])
    assert a.y.tolist() == list(range(10)) and b.y[-1] == 99
    span = lt.Timespan("2016-03-01T12:00:02", "2016-03-01T12:00:03")
    seg, = ts.split(timespans=span)
    assert seg.y.tolist() == list(range(20, 30))
    assert ts.split(timespans=[span, span])[1].equals(seg)
    spec = lt.FrequencySeries(np.arange(10.0), f=np.arange(10.0) * 0.1, yunits="m Hz^-1/2",
                              enbw=np.full(10, 0.05), navs=np.arange(1, 11))
    part, = spec.split(frequencies=[0.2, 0.5])  # closed interval
    assert np.allclose(part.f, [0.2, 0.3, 0.4, 0.5]) and part.yunits == spec.yunits
    assert part.navs.tolist() == [3, 4, 5, 6]
    # per-bin navs/enbw survive operations that keep the grid, not those that change it
    assert spec.smoother(width=3).navs.tolist() == spec.navs.tolist()
    assert spec.interp(x=[0.15, 0.25]).navs is None
    xy = lt.XYData([1.0, 2.0, 3.0], x=[1.0, 2.0, 3.0], xunits="V")
    assert xy.split(x=[1.5, 3.0])[0].y.tolist() == [2.0, 3.0]


def test_split_uneven_series():
    ts = lt.TimeSeries([0.0, 1.0, 2.0, 3.0], x=[0.0, 0.5, 2.0, 7.0], t0=T0)
    seg, = ts.split(times=[0.4, 7.0])
    assert seg.y.tolist() == [1.0, 2.0] and seg.x.tolist() == [0.5, 2.0] and seg.t0 == ts.t0


def test_select_regular_and_irregular():
    ts = ramp(20)
    every3 = ts.select(np.arange(2, 20, 3))
    assert every3.fs == pytest.approx(10 / 3) and every3.toffset == pytest.approx(0.2)
    irregular = ts.select([0, 1, 5])
    assert irregular.fs is None and irregular.x.tolist() == [0.0, 0.1, 0.5]


def test_timespan_and_common_interval():
    a = lt.TimeSeries.zeros(fs=1, nsecs=100, t0=T0)
    b = a.timeshift(30.0)
    span = lt.common_interval([a, b, lt.Timespan("2016-03-01T12:00:10", duration=1000)])
    assert round(span.duration, 6) == 70.0
    assert span.start.isot == "2016-03-01T12:00:30.000"
    assert a.timespan().contains("2016-03-01T12:01:39.5")
    assert not a.timespan().contains("2016-03-01T12:01:40")
    assert a.timespan().overlaps(span)
    assert len(a.split(timespans=span)[0]) == 70


# -- interpolation ---------------------------------------------------------------------------------

@pytest.mark.parametrize("method", ["linear", "spline", "pchip", "nearest"])
def test_interp_matches_scipy(method):
    rng = np.random.default_rng(3)
    x = np.sort(rng.uniform(0, 10, 50))
    y = np.sin(x)
    ts = lt.TimeSeries(y, x=x, yunits="V")
    xnew = np.linspace(x[0], x[-1], 200)
    ref = {"linear": np.interp(xnew, x, y), "spline": interpolate.CubicSpline(x, y)(xnew),
           "pchip": interpolate.PchipInterpolator(x, y)(xnew),
           "nearest": interpolate.interp1d(x, y, kind="nearest")(xnew)}[method]
    out = ts.interp(x=xnew, method=method)
    assert np.allclose(out.y, ref, rtol=0, atol=1e-12) and out.fs == pytest.approx(199 / (xnew[-1] - xnew[0]))
    assert out.yunits == ts.yunits


def test_interp_onto_another_series_absolute_times():
    a = lt.TimeSeries.from_expression("t", fs=1, nsecs=100, t0=T0)
    b = lt.TimeSeries.zeros(fs=2, nsecs=10, t0="2016-03-01T12:00:30")
    out = a.interp(x=b)
    assert np.allclose(out.y, 30 + np.arange(20) / 2, atol=1e-9) and out.t0 == a.t0


def test_interpmissing_and_gapfilling():
    t = np.arange(100) / 10.0
    y = np.sin(t)
    gappy = y.copy()
    gappy[40:46] = np.nan
    ts = lt.TimeSeries(gappy, fs=10)
    lin = ts.interpmissing()
    assert np.allclose(lin.y[40:46], np.interp(t[40:46], t[[39, 46]], y[[39, 46]]))
    # a cubic across a 0.7 s gap: error about h**4 * max|d4y| / 384 = 6e-4
    spl = ts.interpmissing(method="spline")
    assert np.abs(spl.y[40:46] - y[40:46]).max() < 1e-3
    gf = ts.gapfilling(method="spline", npoints=10)
    assert np.abs(gf.y[40:46] - y[40:46]).max() < 1e-3
    assert gf.procinfo["filled"].tolist() == list(range(40, 46))
    marked = lt.TimeSeries(y + 5.0 * ((t >= 2) & (t < 3)), fs=10).gapfilling(gaps=[(2.0, 3.0)])
    assert np.allclose(marked.y[20:30], np.interp(t[20:30], t[[19, 30]], y[[19, 30]]))
    # dropped samples of an uneven series come back on the grid
    dropped = lt.TimeSeries(y, fs=10).select(np.r_[0:30, 35:100])
    back = dropped.interpmissing()
    assert back.fs == pytest.approx(10.0) and len(back) == 100


# -- resampling ------------------------------------------------------------------------------------

def test_downsample_upsample_fixfs():
    ts = ramp(12)
    assert ts.downsample(4).y.tolist() == [0.0, 4.0, 8.0]
    up = ts.upsample(3, phase=1)
    assert up.y[:6].tolist() == [0.0, 0.0, 0.0, 0.0, 1.0, 0.0] and up.fs == 30.0
    assert up.x[1] == pytest.approx(ts.x[0])
    sine = lt.TimeSeries.sine(fs=10, nsecs=200, f=0.1)
    filt = sine.upsample(4, method="filter")
    assert np.abs(filt.y[200:-200] - np.sin(2 * np.pi * 0.1 * filt.x[200:-200])).max() < 1e-4
    aa = sine.downsample(5, antialias=True)
    assert np.abs(aa.y[20:-20] - np.sin(2 * np.pi * 0.1 * aa.x[20:-20])).max() < 1e-4
    rng = np.random.default_rng(5)
    x = np.arange(1000) / 10 + rng.uniform(-0.01, 0.01, 1000)
    uneven = lt.TimeSeries(np.sin(2 * np.pi * 0.05 * x), x=x, yunits="m")
    even = uneven.fixfs()
    assert even.fs == pytest.approx(10.0, rel=1e-2) and even.yunits == u.m
    assert np.abs(even.y - np.sin(2 * np.pi * 0.05 * even.x)).max() < 1e-3
    low = uneven.fixfs(1.0, antialias=True)
    assert np.abs(low.y[10:-10] - np.sin(2 * np.pi * 0.05 * low.x[10:-10])).max() < 1e-3


def test_dsmean_block_means():
    ts = lt.TimeSeries.randn(fs=10, nsecs=10, seed=9, yunits="m")
    m = ts.dsmean(4)
    blocks = ts.y[:100].reshape(25, 4)
    assert np.allclose(m.y, blocks.mean(axis=1)) and m.fs == 2.5 and m.toffset == pytest.approx(0.15)
    assert np.allclose(m.dy, blocks.std(axis=1, ddof=1) / 2) and m.yunits == u.m


def test_heterodyne_complex_and_iq():
    ts = lt.TimeSeries.from_expression("2*cos(2*pi*0.5*t + 0.3) + 0.1*cos(2*pi*2*t)", fs=10,
                                       nsecs=400, yunits="V")
    z = ts.heterodyne(0.5, bandwidth=0.05, downsample=10)
    assert z.is_complex and z.fs == 1.0 and z.yunits == u.V
    assert np.abs(z.y[50:-50] - 2 * np.exp(0.3j)).max() < 1e-3
    i, q = ts.heterodyne(0.5, bandwidth=0.05, output="iq")
    assert np.allclose(i.y[500:-500], 2 * np.cos(0.3), atol=1e-3)
    assert np.allclose(q.y[500:-500], 2 * np.sin(0.3), atol=1e-3)


def test_delay_zero_and_timeshift():
    ts = ramp(5)
    assert ts.delay(-0.2, method="zero").y.tolist() == [2.0, 3.0, 4.0, 0.0, 0.0]
    shifted = ts.timeshift(-3.0)
    assert shifted.x[0] == -3.0 and np.array_equal(shifted.y, ts.y)
    zeroed = shifted.timeshift()
    assert zeroed.x[0] == 0.0 and abs((zeroed.t0 - shifted.start).sec) < 1e-9


# -- join / pad ------------------------------------------------------------------------------------

def test_join_roundtrip_gaps_and_overlap():
    ts = ramp(100)
    parts = ts.split(chunks=4)
    back = lt.join(parts[::-1])  # any order: sorted by start time
    assert np.array_equal(back.y, ts.y) and back.fs == ts.fs and back.t0 == ts.t0
    joined = lt.join([ts.split(samples=[0, 60])[0], ts.split(samples=[40, 100])[0]])
    assert np.array_equal(joined.y, ts.y) and joined.toffset == ts.toffset
    a, b = ts.split(samples=[(0, 10), (15, 20)])
    z = lt.join([a, b], fill="zeros")
    assert z.y[10:15].tolist() == [0.0] * 5 and len(z) == 20
    lin = lt.join([a, b], fill="linear")
    assert np.allclose(lin.y[:20], np.arange(20.0))
    spec = lt.FrequencySeries([1.0, 2.0], f=[1.0, 2.0])
    more = lt.FrequencySeries([3.0], f=[3.0])
    assert lt.join([more, spec]).f.tolist() == [1.0, 2.0, 3.0]


def test_pad_and_zeropad():
    ts = ramp(4)
    assert ts.zeropad(n=2, position="pre").y.tolist() == [0.0, 0.0, 0.0, 1.0, 2.0, 3.0]
    assert len(ts.zeropad(factor=3)) == 12
    p = ts.pad(before=2, mode="constant", value=-1.0)
    assert p.y[:3].tolist() == [-1.0, -1.0, 0.0] and p.x[0] == pytest.approx(-0.2)


# -- derivatives and integrals ---------------------------------------------------------------------

def test_first_derivatives_exact_on_polynomials():
    ts = lt.TimeSeries.from_expression("t^3 - 2*t", fs=20, nsecs=5, yunits="m")
    exact = lambda t: 3 * t**2 - 2  # noqa: E731
    d2 = ts.diff(method="2point")
    assert np.allclose(d2.y, exact(d2.x) + (0.05**2) / 4, atol=1e-9)  # midpoint difference: error h²/24 f'''
    d3 = ts.diff(method="3point")
    assert np.allclose(d3.y, exact(d3.x) + 0.05**2, atol=1e-9)  # central difference error h² f'''/6
    d5 = ts.diff(method="5point")
    assert np.allclose(d5.y, exact(d5.x), atol=1e-9)
    second = ts.diff(order=2, method="3point")
    assert np.allclose(second.y, 6 * second.x, atol=1e-8)


def test_derivatives_of_uneven_data():
    x = np.array([0.0, 0.3, 0.5, 1.1, 1.6, 2.0])
    ts = lt.TimeSeries(x**2, x=x, yunits="m")
    assert np.allclose(ts.diff(method="3point").y, 2 * x[1:-1])
    assert np.allclose(ts.diff(order=2, method="3point").y, 2.0)
    with pytest.raises(lt.errors.ParameterError, match="evenly spaced"):
        ts.diff(method="5point")


def test_integrate():
    ts = lt.TimeSeries.from_expression("cos(t)", fs=100, nsecs=10, yunits="m s^-1")
    total = ts.integrate()
    assert total.value == pytest.approx(np.sin(9.99), abs=1e-4) and total.yunits == u.m
    cum = ts.integrate(method="cumulative", initial=1.0)
    assert np.abs(cum.y - (1 + np.sin(cum.x))).max() < 1e-4


# -- smoothing, spikes, averages, bins -------------------------------------------------------------

@pytest.mark.parametrize("method", ["mean", "median", "min", "max"])
def test_smoother_matches_ndimage(method):
    y = np.random.default_rng(2).standard_normal(300)
    ref = {"mean": ndimage.uniform_filter1d(y, 9, mode="nearest"),
           "median": ndimage.median_filter(y, 9, mode="nearest"),
           "min": ndimage.minimum_filter1d(y, 9, mode="nearest"),
           "max": ndimage.maximum_filter1d(y, 9, mode="nearest")}[method]
    assert np.allclose(lt.TimeSeries(y, fs=1).smoother(width=9, method=method).y, ref)


@pytest.mark.parametrize("method", ["linear", "mean", "previous", "random"])
def test_spikecleaning_finds_injected_spikes(method):
    noise = lt.TimeSeries.randn(fs=10, nsecs=1000, seed=11, yunits="m")
    y = np.array(noise.y)
    where = [1234, 5000, 5001, 8765]
    y[where] += [40.0, -30.0, -30.0, 25.0]
    dirty = lt.TimeSeries(y, fs=10, yunits="m")
    clean = dirty.spikecleaning(kspike=5.5, method=method, seed=1)
    assert clean.procinfo["spikes"].tolist() == where
    assert np.abs(clean.y).max() < 6.0
    untouched = np.setdiff1d(np.arange(len(y)), where)
    assert np.array_equal(clean.y[untouched], y[untouched])


def test_timeaverage_windows_and_errors():
    ts = lt.TimeSeries.randn(fs=10, nsecs=100, seed=3, mean=5.0, yunits="V")
    a = ts.timeaverage(times=[(0, 10), (50, 60)])
    seg = ts.y[:100]
    assert a.y[0] == pytest.approx(seg.mean()) and a.dy[0] == pytest.approx(seg.std(ddof=1) / 10)
    assert a.x.tolist() == [5.0, 55.0] and a.procinfo["counts"].tolist() == [100, 100]
    med = ts.timeaverage(start=10, duration=20, repetitions=3, period=30, skip=2, method="median")
    assert med.x.tolist() == [21.0, 51.0, 81.0]
    assert med.y[1] == pytest.approx(np.median(ts.y[420:600]))


def test_bin_data_log_and_lin_against_a_loop():
    rng = np.random.default_rng(8)
    f = np.arange(1, 1001) * 0.01
    psd = 1e-20 * (1 + rng.exponential(1.0, f.size))
    s = lt.FrequencySeries(psd, f=f, yunits="m^2 Hz^-1", fs=20.0)
    b = s.bin_data(resolution=10, spread="sem")
    e = b.procinfo["edges"]
    assert e[0] == 0.01 and np.allclose(np.diff(np.log10(e[:-1])), 0.1)
    # independent loop over the bins
    got = []
    for i in range(e.size - 1):
        sel = (f >= e[i]) & ((f < e[i + 1]) | ((i == e.size - 2) & (f <= e[i + 1])))
        if sel.any():
            got.append((f[sel].mean(), psd[sel].mean(), psd[sel].std(ddof=1) / np.sqrt(sel.sum())
                        if sel.sum() > 1 else 0.0))
    got = np.array(got)
    assert np.allclose(b.f, got[:, 0]) and np.allclose(b.y, got[:, 1]) and np.allclose(b.dy, got[:, 2])
    assert b.yunits == s.yunits and b.procinfo["counts"].sum() == f.size
    lin = s.bin_data(scale="lin", resolution=1.0, method="median")
    assert len(lin) == 10 and lin.y[0] == pytest.approx(np.median(psd[:100]))


# -- removeval / find / sort / offset / scale ------------------------------------------------------

def test_removeval_find_sort_offset_scale():
    ts = lt.TimeSeries([1.0, np.inf, -2.0, np.nan, 5.0], fs=1, yunits="m")
    r = ts.removeval()
    assert r.y.tolist() == [1.0, -2.0, 5.0] and r.x.tolist() == [0.0, 2.0, 4.0]
    assert r.find("(y > 0) & (t >= 2)").y.tolist() == [5.0]
    assert ramp(10).find("n < 3").fs == 10.0  # contiguous: still even
    c = lt.CData([3.0, 1.0, 2.0], yunits="s")
    assert c.sort(descending=True).y.tolist() == [3.0, 2.0, 1.0]
    assert r.offset(lt.CData(2.0, yunits="cm")).y.tolist() == [1.02, -1.98, 5.02]
    s = r.scale(lt.CData(2.0, yunits="s"))
    assert s.yunits == u.m * u.s and s.y.tolist() == [2.0, -4.0, 10.0]


@given(st.integers(1, 300), st.integers(1, 40))
def test_property_split_chunks_then_join_is_identity(n, k):
    ts = lt.TimeSeries(np.arange(float(n)), fs=4.0, t0=T0, yunits="m")
    k = min(k, n)
    joined = lt.join(ts.split(chunks=k))
    assert np.array_equal(joined.y, ts.y) and joined.toffset == ts.toffset and joined.fs == ts.fs


@given(st.integers(0, 5), st.floats(-1e3, 1e3), st.floats(1e-3, 1e3))
def test_property_detrend_removes_any_polynomial_of_its_order(order, offset, span):
    x = np.linspace(0.0, span, 200)
    coef = np.arange(1, order + 2, dtype=float)
    y = offset + np.polynomial.polynomial.polyval(x / span, coef)
    ts = lt.TimeSeries(y, fs=199 / span)
    assert np.abs(ts.detrend(order=order).y).max() <= 1e-9 * max(1.0, np.abs(y).max())


@given(st.floats(-5.0, 30.0), st.floats(0.05, 40.0), st.sampled_from([1.0, 4.0, 10.0]))
def test_property_split_times_selects_exactly_the_half_open_interval(start, width, fs):
    ts = lt.TimeSeries(np.arange(100.0), fs=fs, t0=T0, toffset=1.0)
    lo, hi = start, start + width
    tol = 1e-6 / fs  # bounds within 1e-6 of a sample period of a sample count as on it
    # Bounds right at the edge of that tolerance band are decided by rounding: not a property.
    for bound in (lo, hi):
        gap = abs((bound - 1.0) * fs - round((bound - 1.0) * fs)) / fs
        assume(not 0.5 * tol < gap < 2 * tol)
    inside = (ts.x >= lo - tol) & (ts.x < hi - tol)
    if not inside.any():
        with pytest.raises(lt.errors.ParameterError, match="outside"):
            ts.split(times=[lo, hi])
        return
    seg, = ts.split(times=[lo, hi])
    assert np.array_equal(seg.y, ts.y[inside])
    # the same cut in absolute time
    t_lo, t_hi = ts.t0 + lo * u.s, ts.t0 + hi * u.s
    same, = ts.split(times=[t_lo, t_hi])
    assert np.array_equal(same.y, seg.y) and same.toffset == seg.toffset


def test_xydata_needs_sorted_x_for_diff_and_describe_documents():
    xy = lt.XYData([1.0, 9.0, 4.0], x=[1.0, 3.0, 2.0])  # y = x^2, unsorted
    with pytest.raises(lt.errors.ParameterError, match="strictly increasing"):
        xy.diff()
    assert np.allclose(xy.sort().diff(method="2point").y, [3.0, 5.0])
    text = lt.describe("split", file=open("/dev/null", "w"))  # noqa: SIM115
    assert "timespans" in text and "Method of: TimeSeries, FrequencySeries, XYData" in text


def test_join_series_with_different_t0_contiguous_in_utc():
    ts = ramp(100)
    a, b = ts.split(samples=[(0, 50), (50, 100)])
    b2 = b.timeshift()  # t0 moved to b's first sample, toffset 0: same absolute times
    assert b2.t0 != a.t0 and b2.toffset == 0.0
    joined = lt.join([b2, a])
    assert np.array_equal(joined.y, ts.y) and joined.t0 == b2.t0
    assert abs((joined.start - ts.start).sec) < 1e-9
