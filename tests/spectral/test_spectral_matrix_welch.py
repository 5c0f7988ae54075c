"""Welch-family matrix: every window × scale × detrend order × overlap against scipy.signal.

Equivalent settings: the same window values, ``noverlap`` from the result's
procinfo, scipy's ``detrend`` (False / "constant" / "linear" / a quadratic
callable) and ``scaling`` ("density" for PSD/ASD, "spectrum" for PS/AS).
"""

import math

import astropy.units as u
import numpy as np
import pytest
import scipy.signal as ss
from hypothesis import given, settings
from hypothesis import strategies as st

import pyltpda as lt
from pyltpda.spectral.windows import _table

FS = 8.0
NAMES = [*_table(), "Kaiser"]
FLAT_TOPS = [n for n in _table() if n.startswith(("HFT", "SFT", "FT"))]
SCALES = ["PSD", "ASD", "PS", "AS"]
ORDERS = [-1, 0, 1, 2]


def spec_of(name):
    return {"name": "Kaiser", "psll": 150.0} if name == "Kaiser" else name


def window_of(name, n):
    return lt.Window("Kaiser", n, psll=150.0) if name == "Kaiser" else lt.Window(name, n)


def quad(seg):
    t = np.arange(seg.shape[-1], dtype=float)
    return seg - np.polyval(np.polyfit(t, seg, 2), t)


DETREND = {-1: False, 0: "constant", 1: "linear", 2: quad}


@pytest.fixture(scope="module")
def pair():
    rng = np.random.default_rng(314)
    n = 1500
    t = np.arange(n) / FS
    x = rng.standard_normal(n) + 0.3 * np.sin(2 * np.pi * 1.1 * t) + 0.002 * t**2 + 4.0
    y = np.convolve(x, [0.5, -0.25, 0.125], mode="same") + 0.5 * rng.standard_normal(n) - 1.0
    return lt.TimeSeries(x, fs=FS, yunits="m", name="x"), lt.TimeSeries(y, fs=FS, yunits="V", name="y")


def scipy_psd(x, w, noverlap, order, scale):
    _, p = ss.welch(x, fs=FS, window=w, nperseg=w.size, noverlap=noverlap, detrend=DETREND[order],
                    scaling="density" if scale in ("PSD", "ASD") else "spectrum")
    return np.sqrt(p) if scale in ("ASD", "AS") else p


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("scale", SCALES)
@pytest.mark.parametrize("order", ORDERS)
def test_psd_every_window_scale_order(pair, name, scale, order):
    x, _ = pair
    nfft = 200 + ORDERS.index(order) * 11  # even and odd lengths
    s = x.psd(nfft=nfft, win=spec_of(name), order=order, scale=scale)
    assert s.procinfo["olap"] == window_of(name, 8).rov
    p = scipy_psd(x.y, window_of(name, nfft).values, s.procinfo["noverlap"], order, scale)
    np.testing.assert_array_equal(s.f, np.fft.rfftfreq(nfft, 1 / FS))
    np.testing.assert_allclose(s.y, p, rtol=1e-12, atol=1e-12 * p.max())


@pytest.mark.parametrize("name", ["BH92", "Hanning", "HFT248D", "Bartlett", "Kaiser"])
@pytest.mark.parametrize("olap", [0.0, 12.5, 50.0, 75.0, 90.0])
@pytest.mark.parametrize("nfft", [64, 255])
def test_psd_overlaps(pair, name, olap, nfft):
    x, _ = pair
    s = x.psd(nfft=nfft, win=spec_of(name), olap=olap)
    noverlap = min(math.floor(olap * nfft / 100 + 0.5), nfft - 1)  # LTPDA: MATLAB round, half up
    assert s.procinfo["noverlap"] == noverlap
    assert s.navs == (len(x) - nfft) // (nfft - noverlap) + 1
    p = scipy_psd(x.y, window_of(name, nfft).values, noverlap, 0, "PSD")
    np.testing.assert_allclose(s.y, p, rtol=1e-12, atol=1e-12 * p.max())


@pytest.mark.parametrize("name", ["BH92", "Hanning", "Rectangular", "HFT95", "Welch", "Kaiser"])
@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("scale", ["PSD", "PS"])
def test_cpsd_against_scipy_csd(pair, name, order, scale):
    x, y = pair
    c = x.cpsd(y, nfft=250, win=spec_of(name), order=order, scale=scale)
    w = window_of(name, 250).values
    _, p = ss.csd(x.y, y.y, fs=FS, window=w, nperseg=250, noverlap=c.procinfo["noverlap"],
                  detrend=DETREND[order], scaling="density" if scale == "PSD" else "spectrum")
    np.testing.assert_allclose(c.y, p, rtol=1e-11, atol=1e-12 * np.abs(p).max())
    # cpsd(b, a) is the complex conjugate of cpsd(a, b)
    np.testing.assert_allclose(y.cpsd(x, nfft=250, win=spec_of(name), order=order, scale=scale).y,
                               np.conj(c.y), rtol=1e-13, atol=1e-14 * np.abs(p).max())


@pytest.mark.parametrize("name", ["BH92", "Hanning", "HFT95", "Nuttall4c", "Kaiser"])
@pytest.mark.parametrize("order", ORDERS)
def test_tfe_and_cohere_against_scipy(pair, name, order):
    x, y = pair
    kw = {"nfft": 300, "win": spec_of(name), "order": order}
    w = window_of(name, 300).values
    t = x.tfe(y, **kw)
    nov = t.procinfo["noverlap"]
    common = {"fs": FS, "window": w, "nperseg": 300, "noverlap": nov, "detrend": DETREND[order]}
    _, pxy = ss.csd(x.y, y.y, **common)
    _, pxx = ss.welch(x.y, **common)
    _, pyy = ss.welch(y.y, **common)
    # (DC after detrending is a ratio of two cancelled sums: compared on the scale of |T|)
    np.testing.assert_allclose(t.y, pxy / pxx, rtol=1e-10, atol=1e-10 * np.abs(t.y).max())
    assert t.yunits == u.V / u.m
    c = x.cohere(y, **kw)
    _, coh = ss.coherence(x.y, y.y, **common)
    np.testing.assert_allclose(c.y, coh, rtol=1e-10, atol=1e-13)
    cc = x.cohere(y, type="C", **kw)
    # (the same DC cancellation: |C| <= 1 is the scale; seen 2e-12 at DC for order=2, Hanning)
    np.testing.assert_allclose(cc.y, pxy / np.sqrt(pxx * pyy), rtol=1e-10, atol=1e-10 * np.abs(cc.y).max())
    # tfe(x, y) · tfe(y, x) = γ², and coherence is symmetric
    np.testing.assert_allclose(t.y * y.tfe(x, **kw).y, c.y, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(y.cohere(x, **kw).y, c.y, rtol=1e-10, atol=1e-13)
    # Bendat & Piersol error bars
    g2 = c.y
    np.testing.assert_allclose(c.dy, np.sqrt(2) * np.sqrt(g2) * (1 - g2) / np.sqrt(c.navs), rtol=1e-12)
    np.testing.assert_allclose(t.dy, np.abs(t.y) * np.sqrt((1 - g2) / (2 * t.navs * g2)), rtol=1e-9)


def dtft_gain_db(w, b):
    j = np.arange(w.size)
    return 20 * np.log10(abs(np.sum(w * np.exp(-2j * np.pi * b * j / w.size))) / np.sum(w))


@pytest.mark.parametrize("name", FLAT_TOPS)
@pytest.mark.parametrize("offset", [0.0, 0.1, 0.25, 0.4, 0.5])
def test_sine_amplitude_flat_tops(name, offset):
    # amplitude-A sine at bin 1000 + offset: PS peaks at A²/2 times the window's gain at that
    # offset (a few thousandths of a dB for a flat top), AS at A/√2 times it
    nfft, amp = 4000, 3.0
    f0 = (1000 + offset) * FS / nfft
    x = lt.TimeSeries(amp * np.sin(2 * np.pi * f0 * np.arange(nfft) / FS + 0.3), fs=FS, yunits="V")
    ps = x.psd(win=name, order=-1, scale="PS")
    err_db = 10 * np.log10(ps.y.max() / (amp**2 / 2))
    w = lt.Window(name, nfft)
    assert int(np.argmax(ps.y)) in (1000, 1001)
    assert err_db == pytest.approx(dtft_gain_db(w.values, offset), abs=1e-3)
    assert abs(err_db) < 0.02  # every flat top of the table is flat to 0.02 dB
    if offset == 0.5:  # half a bin: the loss is bounded by the window's flatness (Heinzel's
        # largest passband deviation; for some flat tops the overshoot near 0.32 bin)
        assert abs(err_db) <= abs(w.flatness) + 1e-4
    a = x.psd(win=name, order=-1, scale="AS")
    np.testing.assert_allclose(a.y, np.sqrt(ps.y), rtol=1e-14)
    assert 20 * np.log10(a.y.max() / (amp / math.sqrt(2))) == pytest.approx(err_db, abs=1e-9)
    assert a.yunits == u.V and ps.yunits == u.V**2


@pytest.mark.parametrize("name", [n for n in NAMES if n not in FLAT_TOPS])
def test_sine_on_bin_any_window(name):
    # on an exact bin, every window's power spectrum peaks at A²/2 (leakage from −f only)
    nfft = 1000
    f0 = 250 * FS / nfft
    x = lt.TimeSeries(2.0 * np.cos(2 * np.pi * f0 * np.arange(nfft) / FS), fs=FS)
    ps = x.psd(win=spec_of(name), order=-1, scale="PS")
    assert ps.y[250] == pytest.approx(2.0, rel=2e-3 if name in ("Rectangular", "Welch", "Bartlett") else 1e-6)


@pytest.fixture(scope="module")
def white():
    return lt.TimeSeries.randn(fs=FS, nsecs=4096, seed=2718, yunits="m")


@pytest.mark.parametrize("name", NAMES)
def test_white_noise_level_every_window(white, name):
    # unit-variance white noise: PSD = 2/fs; 32768 samples, nfft 512 -> mean over bins within ~1 %
    s = white.psd(nfft=512, win=spec_of(name))
    assert s.y[1:-1].mean() == pytest.approx(2 / FS, rel=0.03)
    # PS = PSD · ENBW
    ps = white.psd(nfft=512, win=spec_of(name), scale="PS")
    np.testing.assert_allclose(ps.y, s.y * s.enbw, rtol=1e-12)
    assert s.enbw == pytest.approx(window_of(name, 512).nenbw * FS / 512, rel=1e-14)


UNITS = ["m", "V", "m s^-2", "", "N m", "rad"]


@pytest.mark.parametrize("unit", UNITS)
@pytest.mark.parametrize("other_unit", ["V", "kg"])
def test_units_of_every_estimator(unit, other_unit):
    a = lt.TimeSeries.randn(fs=FS, nsecs=64, seed=1, yunits=unit)
    b = lt.TimeSeries.randn(fs=FS, nsecs=64, seed=2, yunits=other_unit)
    ua, ub = lt.parse_unit(unit), lt.parse_unit(other_unit)
    kw = {"nfft": 64}
    assert a.psd(**kw).yunits == ua**2 / u.Hz
    assert a.asd(**kw).yunits == ua / u.Hz**0.5
    assert a.psd(scale="PS", **kw).yunits == ua**2
    assert a.psd(scale="AS", **kw).yunits == ua
    assert a.cpsd(b, **kw).yunits == ua * ub / u.Hz
    assert a.cpsd(b, scale="PS", **kw).yunits == ua * ub
    assert a.tfe(b, **kw).yunits == ub / ua
    assert a.cohere(b, **kw).yunits == u.dimensionless_unscaled
    assert a.cohere(b, type="C", **kw).yunits == u.dimensionless_unscaled
    assert a.spectrogram(**kw).yunits == ua**2 / u.Hz
    for s in (a.psd(**kw), a.cpsd(b, **kw), a.tfe(b, **kw)):
        assert s.fs == FS


@settings(max_examples=30)
@given(st.lists(st.floats(-1e3, 1e3), min_size=8, max_size=200), st.sampled_from(NAMES),
       st.sampled_from([-1, 0]))
def test_parseval_one_segment(values, name, order):
    # one segment, any window: Σ_k PSD_k Δf = Σ (w x̃)² / Σ w²  (x̃ = x, or x minus its mean)
    x = np.asarray(values)
    w = window_of(name, x.size).values
    s = lt.TimeSeries(x, fs=FS).psd(win=spec_of(name), order=order)
    xt = x - x.mean() if order == 0 else x
    expect = np.sum((w * xt) ** 2) / np.sum(w**2)
    assert np.sum(s.y) * FS / x.size == pytest.approx(expect, rel=1e-9, abs=1e-9 * np.sum(x**2) + 1e-300)


@settings(max_examples=20)
@given(st.integers(16, 128), st.sampled_from(["BH92", "Hanning", "Rectangular", "HFT95"]),
       st.floats(0, 90), st.integers(0, 2**31))
def test_parseval_averaged(nfft, name, olap, seed):
    # averaged: Σ_k PSD_k Δf equals the mean over segments of Σ (w x̃)² / Σ w² (mean removed)
    x = np.random.default_rng(seed).standard_normal(400)
    s = lt.TimeSeries(x, fs=FS).psd(nfft=nfft, win=name, olap=olap)
    step = nfft - s.procinfo["noverlap"]
    w = lt.Window(name, nfft).values
    segs = [x[k * step:k * step + nfft] for k in range(s.navs)]
    expect = np.mean([np.sum((w * (g - g.mean())) ** 2) for g in segs]) / np.sum(w**2)
    assert np.sum(s.y) * FS / nfft == pytest.approx(expect, rel=1e-10)


@settings(max_examples=20)
@given(st.floats(-1e6, 1e6).filter(lambda v: abs(v) > 1e-6), st.floats(-1e6, 1e6).filter(lambda v: abs(v) > 1e-6),
       st.sampled_from(ORDERS))
def test_bilinearity(a, b, order):
    x = lt.TimeSeries.randn(fs=FS, nsecs=40, seed=5)
    y = lt.TimeSeries.randn(fs=FS, nsecs=40, seed=6)
    kw = {"nfft": 64, "order": order}
    np.testing.assert_allclose((x * a).cpsd(y * b, **kw).y, a * b * x.cpsd(y, **kw).y, rtol=1e-9,
                               atol=1e-12 * abs(a * b) * np.abs(x.cpsd(y, **kw).y).max())
    np.testing.assert_allclose((x * a).cohere(y * b, **kw).y, x.cohere(y, **kw).y, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose((x * a).tfe(y * b, **kw).y, (b / a) * x.tfe(y, **kw).y, rtol=1e-8,
                               atol=1e-12 * abs(b / a) * np.abs(x.tfe(y, **kw).y).max())


@pytest.mark.parametrize("order", [0, 1, 2, 3])
def test_detrending_removes_polynomials_of_its_order(order):
    # a polynomial of degree <= order is removed exactly from every segment
    t = np.arange(800) / FS
    noise = lt.TimeSeries.randn(fs=FS, nsecs=100, seed=9)
    poly = sum((0.7 ** k) * (t / 10) ** k for k in range(order + 1)) * 50.0
    a = noise.psd(nfft=100, order=order)
    b = lt.TimeSeries(noise.y + poly, fs=FS).psd(nfft=100, order=order)
    np.testing.assert_allclose(b.y, a.y, rtol=1e-6, atol=1e-9 * a.y.max())


@pytest.mark.parametrize("navs", [1, 2, 3, 5, 8, 13, 21])
@pytest.mark.parametrize("name", ["BH92", "Hanning", "Rectangular"])
def test_navs_plan(navs, name):
    x = lt.TimeSeries.randn(fs=FS, nsecs=250, seed=3)
    s = x.psd(navs=navs, win=name)
    nfft, nov = s.procinfo["nfft"], s.procinfo["noverlap"]
    xi = lt.Window(name, 8).rov / 100
    assert nfft <= math.floor(len(x) / (navs * (1 - xi) + xi) + 0.5)  # LTPDA's round(...)
    assert s.navs == (len(x) - nfft) // (nfft - nov) + 1 >= navs
    assert s.navs <= navs + 1
    assert len(s) == nfft // 2 + 1
