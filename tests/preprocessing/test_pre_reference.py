"""The preprocessing reference cases, each against an analytic value with its tolerance."""

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.preprocessing._kernels import fps_response

# -- FPS second derivative (Ferraioli, Hueller & Vitale 2009) ------------------------------------

@pytest.mark.parametrize(("f", "quoted", "digits"), [(0.1, -1.456e-3, 5e-7), (1.0, -0.138, 5e-4)])
def test_fps_relative_error_on_sines(f, quoted, digits):
    fs = 10.0
    ts = lt.TimeSeries.sine(fs=fs, nsecs=200, f=f, yunits="m")
    d = ts.diff(order=2, method="fps")
    assert d.yunits == lt.parse_unit("m s^-2")
    exact = -(2 * np.pi * f) ** 2 * np.sin(2 * np.pi * f * d.x)
    k = np.abs(exact) > 0.5 * np.abs(exact).max()
    rel = d.y[k] / exact[k] - 1
    # every sample has the same relative error: the stencil's response H(f) / -(2πf)^2 - 1
    theory = fps_response(f, fs, 2 / 7) / -(2 * np.pi * f) ** 2 - 1
    assert np.allclose(rel, theory, rtol=0, atol=1e-6)
    # ...which is the value quoted in the issue, to the digits quoted
    assert abs(theory - quoted) < digits
    # response formula by hand (REFERENCES.md): [2m cos 2w + 2(1-4m) cos w + 6m - 2] / T^2
    m, w = 2 / 7, 2 * np.pi * f / fs
    hand = (2 * m * np.cos(2 * w) + 2 * (1 - 4 * m) * np.cos(w) + 6 * m - 2) * fs**2
    assert fps_response(f, fs, m) == pytest.approx(hand, rel=1e-15)


def test_fps_quarter_has_zero_response_at_nyquist():
    nyquist = lt.TimeSeries(np.cos(np.pi * np.arange(64)), fs=10)
    assert np.abs(nyquist.diff(order=2, method="fps", m=0.25).y).max() < 1e-12
    # with the default m = 2/7 it does not vanish
    assert np.abs(nyquist.diff(order=2, method="fps").y).max() > 1.0


def test_fps_exact_on_parabolas_and_drops_edges():
    ts = lt.TimeSeries.from_expression("3*t^2 - t + 5", fs=4, nsecs=10, t0="2020-01-01T00:00:00")
    for m in (2 / 7, 0.25, -1 / 12):
        d = ts.diff(order=2, method="fps", m=m)
        assert np.allclose(d.y, 6.0, atol=1e-9)
        assert len(d) == len(ts) - 4
        assert d.x[0] == pytest.approx(ts.x[2]) and d.t0 == ts.t0


# -- detrend --------------------------------------------------------------------------------------

def test_detrend_order2_removes_exact_quadratic():
    t0 = "2016-03-01T12:00:00"
    ts = lt.TimeSeries.from_expression("1e-6*(3 + 2e-3*t - 5e-6*t^2)", fs=10, nsecs=2000, t0=t0,
                                       yunits="m")
    d = ts.detrend(order=2)
    assert np.abs(d.y).max() <= 1e-12 * np.abs(ts.y).max()
    assert d.yunits == ts.yunits and d.t0 == ts.t0


def test_detrend_order0_leaves_zero_mean_and_orders():
    ts = lt.TimeSeries.randn(fs=10, nsecs=100, seed=4, mean=7.0)
    assert abs(ts.detrend(order=0).y.mean()) < 1e-13
    assert ts.detrend(order=-1).equals(ts) or np.array_equal(ts.detrend(order=-1).y, ts.y)
    # each order removes the polynomial of that order and keeps a higher one's leading part
    t = ts.x
    for k in range(11):
        poly = np.polynomial.Legendre.basis(k, domain=[t[0], t[-1]])(t)
        r = lt.TimeSeries(poly + ts.y, fs=10).detrend(order=k)
        # residual orthogonal to every polynomial of degree <= k
        for j in range(k + 1):
            pj = np.polynomial.Legendre.basis(j, domain=[t[0], t[-1]])(t)
            assert abs(np.dot(r.y, pj)) < 1e-9 * len(t)


def test_detrend_uneven_matches_polyfit():
    rng = np.random.default_rng(1)
    x = np.sort(rng.uniform(0, 100, 500))
    y = 2 + 0.3 * x - 0.01 * x**2 + rng.normal(0, 0.1, x.size)
    ts = lt.TimeSeries(y, x=x, yunits="V")
    ref = y - np.polyval(np.polyfit(x, y, 2), x)
    assert np.allclose(ts.detrend(order=2).y, ref, atol=1e-10)


# -- resample -------------------------------------------------------------------------------------

def test_resample_keeps_passband_amplitude_and_suppresses_3hz_by_80db():
    fs, nsecs = 10.0, 1000
    inband = lt.TimeSeries.sine(fs=fs, nsecs=nsecs, f=0.5, yunits="m").resample(4)
    assert inband.fs == 4.0 and len(inband) == 4 * nsecs
    mid = slice(400, -400)
    expected = np.sin(2 * np.pi * 0.5 * inband.x)
    assert np.abs(inband.y[mid] - expected[mid]).max() < 1e-3
    tone = lt.TimeSeries.sine(fs=fs, nsecs=nsecs, f=3.0).resample(4)
    assert 20 * np.log10(np.abs(tone.y[mid]).max()) <= -80


def test_resample_10_to_1_and_up():
    ts = lt.TimeSeries.sine(fs=10, nsecs=500, f=0.05, t0="2020-01-01T00:00:00", yunits="V")
    r = ts.resample(1)
    assert r.fs == 1.0 and r.toffset == ts.toffset and len(r) == 500
    assert np.allclose(r.y[50:-50], np.sin(2 * np.pi * 0.05 * r.x[50:-50]), atol=1e-4)
    up = r.resample(2.5)
    assert up.procinfo["up"] == 5 and up.procinfo["down"] == 2
    assert np.allclose(up.y[200:-200], np.sin(2 * np.pi * 0.05 * up.x[200:-200]), atol=1e-4)


# -- consolidate ----------------------------------------------------------------------------------

def test_consolidate_two_rates_and_starts():
    a = lt.TimeSeries.sine(fs=0.5, nsecs=2000, f=0.01, t0=10.0, yunits="m", name="a")
    b = lt.TimeSeries.sine(fs=0.4, nsecs=2000, f=0.01, t0=12.0, yunits="m", name="b")
    c, d = lt.consolidate([a, b])
    assert c.fs == d.fs == 0.5
    assert c.t0 == d.t0 and c.toffset == d.toffset and len(c) == len(d)
    # the common span: from 12 s (b's start) to a's last sample (10 + 1998 s)
    start = c.start
    assert abs((start - b.start).sec) < 1e-9
    last = (len(c) - 1) / c.fs + (c.start - a.start).sec
    assert 1998.0 - 2.0 < last <= 1998.0 + 1e-9
    # the values are the same signal at the same absolute times
    tabs = (c.t0 - a.t0).sec + c.x
    sig = np.sin(2 * np.pi * 0.01 * tabs)
    tb = (c.t0 - b.t0).sec + c.x
    sigb = np.sin(2 * np.pi * 0.01 * tb)
    assert np.allclose(c.y[50:-50], sig[50:-50], atol=1e-3)
    assert np.allclose(d.y[50:-50], sigb[50:-50], atol=1e-3)


# -- split with t0 != 0 ---------------------------------------------------------------------------

def test_split_by_times_with_nonzero_t0():
    ts = lt.TimeSeries.from_expression("t", fs=10, nsecs=100, t0="2016-03-01T12:00:00", yunits="m")
    seg, = ts.split(times=[10, 20])
    assert len(seg) == 100 and seg.y[0] == 10.0 and seg.y[-1] == pytest.approx(19.9)
    assert seg.t0 == ts.t0 and seg.toffset == 10.0
    absolute, = ts.split(times=["2016-03-01T12:00:10", "2016-03-01T12:00:20"])
    assert np.array_equal(absolute.y, seg.y) and absolute.toffset == seg.toffset
    again, = seg.split(times=[15, 16])
    assert np.allclose(again.y, np.arange(150, 160) / 10)


# -- delay ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("method", ["fft", "lagrange"])
def test_fractional_delay_of_band_limited_signal(method):
    fs = 10.0
    x = np.arange(2000) / fs
    # a Gaussian pulse of width 0.5 s is band-limited to < 1e-9 above 2 Hz
    pulse = lambda t: np.exp(-((t - 100.0) ** 2) / (2 * 0.5**2))  # noqa: E731
    ts = lt.TimeSeries(pulse(x), fs=fs, yunits="m")
    d = ts.delay(2.5 / fs, method=method)
    assert np.abs(d.y - pulse(x - 0.25)).max() < 1e-6
    assert d.yunits == ts.yunits


def test_fft_delay_of_periodic_band_limited_signal():
    n, fs = 512, 8.0
    x = np.arange(n) / fs
    sig = lambda t: np.sin(2 * np.pi * 5 * t / (n / fs)) + 0.5 * np.cos(2 * np.pi * 37 * t / (n / fs))  # noqa: E731
    d = lt.TimeSeries(sig(x), fs=fs).delay(2.5 / fs)
    assert np.abs(d.y - sig(x - 2.5 / fs)).max() < 1e-12
