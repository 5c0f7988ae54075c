"""Error bars (dy) of the Welch family against a plain segment-by-segment reference, and edge cases."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pyltpda as lt

FS = 5.0


def segments(x, nfft, step, nseg, w, order):
    out = []
    for k in range(nseg):
        s = x[k * step:k * step + nfft].astype(float)
        if order >= 0:
            t = np.linspace(-1, 1, nfft)
            s = s - np.polynomial.polynomial.polyval(t, np.polynomial.polynomial.polyfit(t, s, order))
        out.append(np.fft.rfft(w * s))
    return np.array(out)


def onesided(nfft):
    fac = np.full(nfft // 2 + 1, 2.0)
    fac[0] = 1
    if nfft % 2 == 0:
        fac[-1] = 1
    return fac


@pytest.fixture(scope="module")
def xy():
    rng = np.random.default_rng(99)
    x = rng.standard_normal(900) + np.linspace(0, 3, 900)
    y = 0.4 * x + rng.standard_normal(900)
    return lt.TimeSeries(x, fs=FS, yunits="m"), lt.TimeSeries(y, fs=FS, yunits="V")


@pytest.mark.parametrize("win", ["BH92", "Hanning", "Rectangular", "HFT95"])
@pytest.mark.parametrize("order", [-1, 0, 1, 2])
@pytest.mark.parametrize("nfft", [100, 129])
@pytest.mark.parametrize("scale", ["PSD", "ASD", "PS", "AS"])
def test_psd_dy_is_the_spread_of_the_periodograms(xy, win, order, nfft, scale):
    x, _ = xy
    s = x.psd(nfft=nfft, win=win, order=order, scale=scale)
    w = lt.Window(win, nfft).values
    step = nfft - s.procinfo["noverlap"]
    X = segments(x.y, nfft, step, s.navs, w, order)
    norm = onesided(nfft) / (FS * np.sum(w**2) if scale in ("PSD", "ASD") else np.sum(w) ** 2)
    per = np.abs(X) ** 2 * norm
    p, dp = per.mean(axis=0), per.std(axis=0, ddof=1) / np.sqrt(s.navs)
    if scale in ("ASD", "AS"):
        # first-order propagation through the square root
        np.testing.assert_allclose(s.y, np.sqrt(p), rtol=1e-10, atol=1e-10 * np.sqrt(p).max())
        mask = p > 1e-12 * p.max()
        np.testing.assert_allclose(s.dy[mask], dp[mask] / (2 * np.sqrt(p[mask])), rtol=1e-7)
    else:
        np.testing.assert_allclose(s.y, p, rtol=1e-10, atol=1e-12 * p.max())
        np.testing.assert_allclose(s.dy, dp, rtol=1e-7, atol=1e-9 * dp.max())


@pytest.mark.parametrize("win", ["BH92", "Hanning", "Rectangular"])
@pytest.mark.parametrize("order", [-1, 0, 1])
def test_cpsd_dy_is_the_spread_of_the_cross_periodograms(xy, win, order):
    x, y = xy
    c = x.cpsd(y, nfft=150, win=win, order=order)
    w = lt.Window(win, 150).values
    step = 150 - c.procinfo["noverlap"]
    X = segments(x.y, 150, step, c.navs, w, order)
    Y = segments(y.y, 150, step, c.navs, w, order)
    per = np.conj(X) * Y * onesided(150) / (FS * np.sum(w**2))
    dev = per - per.mean(axis=0)
    dp = np.sqrt(np.sum(np.abs(dev) ** 2, axis=0) / (c.navs - 1) / c.navs)
    np.testing.assert_allclose(c.y, per.mean(axis=0), rtol=1e-9, atol=1e-12 * np.abs(per).max())
    np.testing.assert_allclose(c.dy, dp, rtol=1e-7, atol=1e-9 * dp.max())


@pytest.mark.parametrize("scale", ["PSD", "PS", "ASD", "AS"])
def test_single_segment_dy_is_the_estimate(xy, scale):
    x, _ = xy
    s = x.psd(scale=scale)  # the whole series: one segment
    assert s.navs == 1
    power = s.y**2 if scale in ("ASD", "AS") else s.y
    expect_dp = power  # chi-square with 2 dof: standard deviation = mean
    if scale in ("ASD", "AS"):
        mask = s.y > 0
        np.testing.assert_allclose(s.dy[mask], expect_dp[mask] / (2 * s.y[mask]), rtol=1e-12)
    else:
        np.testing.assert_allclose(s.dy, expect_dp, rtol=1e-12)


@pytest.mark.parametrize("est", ["psd", "lpsd"])
@pytest.mark.parametrize("order", [0, 1, 2])
def test_constant_and_polynomial_data_give_zero_spectra(est, order):
    t = np.arange(500) / FS
    x = lt.TimeSeries(3.0 + 0.5 * t + 0.01 * t**2 * (order == 2), fs=FS)
    kw = {"nfft": 100} if est == "psd" else {"jdes": 15, "kdes": 10, "lmin": 10}
    s = getattr(x, est)(order=order, **kw)
    scale = np.mean(x.y**2) / FS
    if order == 0:  # the slope is left: not zero, but a constant alone would be
        c = getattr(lt.TimeSeries(np.full(500, 3.0), fs=FS), est)(order=0, **kw)
        assert np.all(np.abs(c.y) <= 1e-20 * scale)
    else:
        assert np.all(np.abs(s.y) <= 1e-16 * scale)


@pytest.mark.parametrize("est", ["cohere", "lcohere", "tfe", "ltfe"])
def test_zero_input_gives_zero_not_nan(est):
    z = lt.TimeSeries(np.zeros(400), fs=FS)
    y = lt.TimeSeries.randn(fs=FS, nsecs=80, seed=1)
    kw = {"nfft": 80} if est in ("cohere", "tfe") else {"jdes": 10}
    r = getattr(z, est)(y, **kw)
    assert np.all(np.isfinite(r.y)) and np.all(r.y == 0)
    if r.dy is not None:
        assert np.all(np.isfinite(r.dy))


@settings(max_examples=20)
@given(st.integers(0, 2**31), st.sampled_from(["BH92", "Hanning", "Rectangular"]), st.integers(-1, 2))
def test_coherence_bounded_and_symmetric(seed, win, order):
    rng = np.random.default_rng(seed)
    a = lt.TimeSeries(rng.standard_normal(300), fs=FS)
    b = lt.TimeSeries(rng.standard_normal(300) + 0.3 * a.y, fs=FS)
    c = a.cohere(b, nfft=60, win=win, order=order)
    assert np.all((c.y >= 0) & (c.y <= 1))
    np.testing.assert_allclose(b.cohere(a, nfft=60, win=win, order=order).y, c.y, rtol=1e-10, atol=1e-14)
    cc = a.cohere(b, nfft=60, win=win, order=order, type="C")
    np.testing.assert_allclose(np.abs(cc.y) ** 2, c.y, rtol=1e-9, atol=1e-14)
    lc = a.lcohere(b, jdes=10, kdes=5, win=win, order=order)
    assert np.all((lc.y >= 0) & (lc.y <= 1))


@settings(max_examples=20)
@given(st.integers(0, 2**31), st.sampled_from([-1, 0, 1]))
def test_cpsd_with_itself_is_psd(seed, order):
    x = lt.TimeSeries(np.random.default_rng(seed).standard_normal(256), fs=FS)
    p = x.psd(nfft=64, order=order)
    c = x.cpsd(x, nfft=64, order=order)
    np.testing.assert_allclose(c.y.real, p.y, rtol=1e-12, atol=1e-15 * p.y.max())
    assert np.all(np.abs(c.y.imag) <= 1e-13 * p.y.max())
    lp = x.lpsd(jdes=10, kdes=5, order=order)
    lc = x.lcpsd(x, jdes=10, kdes=5, order=order)
    np.testing.assert_allclose(lc.y.real, lp.y, rtol=1e-10, atol=1e-14 * lp.y.max())
