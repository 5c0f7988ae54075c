"""Welch family: psd, asd, cpsd, tfe, cohere — reference cases 2–6 and bad input."""

import math

import numpy as np
import pytest
import scipy.signal as ss
from hypothesis import given
from hypothesis import strategies as st

import pyltpda as lt
from _stats import K_SIGMA, mean_rel_sigma, welch_bin_correlation
from pyltpda.errors import ParameterError, XAxisError

FS = 10.0


@pytest.fixture(scope="module")
def noise():
    return lt.TimeSeries.randn(fs=FS, nsecs=20000, seed=20260101, yunits="m", name="n")


def _script_rebuild(obj):
    ns = {"__name__": "rebuilt"}
    exec(obj.history.to_script(), ns)
    return ns["result"]


@pytest.mark.statistical(seed=20260101)
def test_white_noise_level(stat_seed):
    # reference case 2 (Welch part): unit-variance white noise -> 2/fs
    x = lt.TimeSeries.randn(fs=FS, nsecs=20000, seed=stat_seed, yunits="m")
    s = x.psd(navs=16)
    assert s.navs == 16
    nfft, step = s.procinfo["nfft"], s.procinfo["nfft"] - s.procinfo["noverlap"]
    w = lt.Window("BH92", nfft).values
    inner = s.y[8:-8]  # away from DC (segment means removed) and Nyquist
    # the mean of M correlated bins of relative variance 2/ν: ≈ 0.34 % here
    sigma = mean_rel_sigma(w, step, s.navs, inner.size)
    assert inner.mean() == pytest.approx(2 / FS, rel=K_SIGMA * sigma)
    assert s.enbw == pytest.approx(lt.Window("BH92", nfft).enbw(FS), rel=1e-15)
    # dy is the spread of the segment periodograms over sqrt(navs): exactly, from scipy's
    # periodograms of the same segments
    _, _, per = ss.spectrogram(x.y, fs=FS, window=w, nperseg=nfft, noverlap=s.procinfo["noverlap"],
                               detrend="constant", scaling="density", mode="psd")
    assert per.shape[1] == s.navs
    np.testing.assert_allclose(s.dy, per.std(axis=1, ddof=1) / np.sqrt(s.navs), rtol=1e-9,
                               atol=1e-12 * s.y.max())
    np.testing.assert_allclose(s.y, per.mean(axis=1), rtol=1e-9, atol=1e-12 * s.y.max())


def test_sine_power_spectrum_peak():
    # reference case 3: amplitude-1 sine at 1.234 Hz, PS with HFT95 peaks at 1/2 within 0.01 dB
    t = np.arange(20000) / FS
    x = lt.TimeSeries(np.sin(2 * np.pi * 1.234 * t), fs=FS, yunits="V")
    s = x.psd(scale="PS", win="HFT95")
    assert abs(10 * np.log10(s.y.max() / 0.5)) < 0.01
    assert s.f[np.argmax(s.y)] == pytest.approx(1.234, abs=2 * FS / len(x))
    assert str(s.yunits) == "V2"
    a = x.psd(scale="AS", win="HFT95")
    assert a.y.max() == pytest.approx(np.sqrt(0.5), rel=0.002)


def test_scaling_by_1e_minus_21(noise):
    # reference case 4
    small = noise * 1e-21
    for kw in ({"navs": 8}, {"nfft": 1000, "order": 2}):
        a, b = noise.psd(**kw), small.psd(**kw)
        np.testing.assert_allclose(b.y, a.y * 1e-42, rtol=1e-12)


def test_tfe_gain_coherence_and_cpsd(noise):
    # reference case 5
    out = noise * lt.CData(2.5, yunits="V m^-1")
    t = noise.tfe(out, navs=10)
    np.testing.assert_allclose(t.y, 2.5, rtol=1e-6)
    assert str(t.yunits) == "V / m"
    c = noise.cohere(noise, navs=10)
    np.testing.assert_allclose(c.y, 1.0, rtol=1e-12)
    np.testing.assert_allclose(noise.cohere(noise, navs=10, type="C").y, 1.0, rtol=1e-12)
    p = noise.psd(navs=10)
    x = noise.cpsd(noise, navs=10)
    np.testing.assert_allclose(x.y.real, p.y, rtol=1e-12)
    assert np.all(np.abs(x.y.imag) <= 1e-15 * x.y.real)


def test_tfe_of_delayed_series_has_phase():
    x = lt.TimeSeries.randn(fs=FS, nsecs=4000, seed=3)
    y = lt.TimeSeries(np.roll(x.y, 1), fs=FS)  # one-sample delay (circular)
    t = x.tfe(y, nfft=1000)
    f = t.f[1:200]
    np.testing.assert_allclose(np.angle(t.y[1:200]), -2 * np.pi * f / FS, atol=0.05)


@pytest.mark.statistical(seed=11)
def test_cohere_of_independent_noise_is_small(stat_seed):
    rng = np.random.default_rng(stat_seed)
    a = lt.TimeSeries(rng.standard_normal(400000), fs=FS)
    b = lt.TimeSeries(rng.standard_normal(400000), fs=FS)
    c = a.cohere(b, navs=50, olap=0)
    nfft = c.procinfo["nfft"]
    # the same numbers as scipy's coherence of the same segments
    w = lt.Window("BH92", nfft)
    _, coh = ss.coherence(a.y, b.y, fs=FS, window=w.values, nperseg=nfft, noverlap=0)
    np.testing.assert_allclose(c.y, coh, rtol=1e-9, atol=1e-14)
    assert np.all((c.y >= 0) & (c.y <= 1))
    # K independent segments of independent Gaussian noise: the MS coherence of an interior bin is
    # Beta(1, K - 1), mean 1/K, standard deviation ≈ 1/K; adjacent bins correlate (leakage) by
    # at most ρ_k (Lancaster), inflating the variance of the mean of M bins by 1 + 2 Σ|ρ_k|
    inner = c.y[8:-8]
    K = c.navs
    rho = welch_bin_correlation(w.values, nfft, K)
    sd = np.sqrt((K - 1) / (K**2 * (K + 1)) * (1 + 2 * np.abs(rho[1:]).sum()) / inner.size)
    assert inner.mean() == pytest.approx(1 / K, abs=K_SIGMA * sd)  # ≈ 13 % of 1/K


@pytest.mark.parametrize("win", ["BH92", "Hanning", "HFT95", "Rectangular", "Welch"])
@pytest.mark.parametrize("order,detrend", [(0, "constant"), (1, "linear"), (-1, False)])
@pytest.mark.parametrize("nfft,olap", [(1000, None), (4096, 25.0), (777, 0.0)])
def test_agrees_with_scipy_welch(noise, win, order, detrend, nfft, olap):
    # reference case 6: scipy.signal.welch with the same window, overlap and detrending
    s = noise.psd(nfft=nfft, win=win, olap=olap, order=order)
    w = lt.Window(win, nfft)
    f, p = ss.welch(noise.y, fs=FS, window=w.values, nperseg=nfft, noverlap=s.procinfo["noverlap"],
                    detrend=detrend, scaling="density", average="mean")
    np.testing.assert_array_equal(s.f, f)
    # relative 1e-12, bins cancelled to rounding level (DC of a mean-removed rectangular
    # segment) compared on the scale of the spectrum
    np.testing.assert_allclose(s.y, p, rtol=1e-12, atol=1e-12 * p.max())
    _f2, p2 = ss.welch(noise.y, fs=FS, window=w.values, nperseg=nfft, noverlap=s.procinfo["noverlap"],
                      detrend=detrend, scaling="spectrum")
    np.testing.assert_allclose(noise.psd(nfft=nfft, win=win, olap=olap, order=order, scale="PS").y, p2,
                               rtol=1e-12, atol=1e-12 * p2.max())


def test_cpsd_agrees_with_scipy_csd(noise):
    other = lt.TimeSeries.randn(fs=FS, nsecs=20000, seed=5, yunits="V") + noise * lt.CData(1.0, yunits="V m^-1")
    c = noise.cpsd(other, nfft=2000)
    w = lt.Window("BH92", 2000)
    _, p = ss.csd(noise.y, other.y, fs=FS, window=w.values, nperseg=2000,
                  noverlap=c.procinfo["noverlap"], detrend="constant")
    np.testing.assert_allclose(c.y, p, rtol=1e-11)
    assert c.yunits == lt.parse_unit("m V Hz^-1")
    _, coh = ss.coherence(noise.y, other.y, fs=FS, window=w.values, nperseg=2000,
                          noverlap=c.procinfo["noverlap"])
    np.testing.assert_allclose(noise.cohere(other, nfft=2000).y, coh, rtol=1e-10)


def test_scales_and_units(noise):
    p = noise.psd(navs=4)
    a = noise.asd(navs=4)
    np.testing.assert_allclose(a.y**2, p.y, rtol=1e-14)
    assert str(p.yunits) == "m2 / Hz" and str(a.yunits) == "m / Hz(1/2)"
    assert str(noise.psd(navs=4, scale="ps").yunits) == "m2"
    assert str(noise.psd(navs=4, scale="AS").yunits) == "m"
    # PS = PSD * ENBW
    np.testing.assert_allclose(noise.psd(navs=4, scale="PS").y, p.y * p.enbw, rtol=1e-12)


def test_default_is_whole_series(noise):
    s = noise.psd()
    assert s.navs == 1 and s.procinfo["nfft"] == len(noise)


def test_navs_gives_at_least_navs(noise):
    for navs in (1, 2, 3, 7, 16, 100):
        s = noise.psd(navs=navs)
        assert s.navs >= navs
        # LTPDA's segment length round(N / (navs (1 - ξ) + ξ)), shortened only as rounding needs
        xi = s.procinfo["olap"] / 100
        longest = math.floor(len(noise) / (navs * (1 - xi) + xi) + 0.5)
        assert longest - 3 <= s.procinfo["nfft"] <= longest
        assert s.navs <= navs + 1


@given(st.lists(st.floats(-1e3, 1e3), min_size=4, max_size=300))
def test_parseval_rectangular(values):
    # property: with a rectangular window, no detrending and one segment, Σ PS = mean(x²)
    x = lt.TimeSeries(values, fs=2.0)
    s = x.psd(win="Rectangular", order=-1, scale="PS")
    assert np.sum(s.y) == pytest.approx(np.mean(np.square(values)), rel=1e-9, abs=1e-9)


@given(st.floats(1e-30, 1e30), st.integers(0, 3))
def test_psd_scales_quadratically(a, order):
    x = lt.TimeSeries.randn(fs=1.0, nsecs=256, seed=1)
    np.testing.assert_allclose((x * a).psd(nfft=64, order=order).y, x.psd(nfft=64, order=order).y * a * a,
                               rtol=1e-10)


def test_window_object_is_recorded_by_name(noise):
    s = noise.psd(nfft=1000, win=lt.Window("Kaiser", 5, psll=120))
    assert s.history.node.params["win"] == {"name": "Kaiser", "psll": 120.0}
    assert s.procinfo["win"] == "Kaiser"
    assert lt.rebuild(s).equals(s)


@pytest.mark.parametrize("call", [
    lambda x, y: x.psd(navs=8, order=1, scale="ASD"),
    lambda x, y: x.asd(nfft=500),
    lambda x, y: x.cpsd(y, nfft=500),
    lambda x, y: x.tfe(y, navs=5),
    lambda x, y: x.cohere(y, navs=5, type="C"),
])
def test_rebuild_and_script(call):
    x = lt.TimeSeries.randn(fs=FS, nsecs=300, seed=1, yunits="m")
    y = lt.TimeSeries.randn(fs=FS, nsecs=300, seed=2, yunits="N")
    r = call(x, y)
    assert lt.rebuild(r).equals(r)
    assert _script_rebuild(r).equals(r)


def test_function_form_and_methods_are_the_same(noise):
    from pyltpda.spectral import psd

    assert psd(noise, navs=4).equals(noise.psd(navs=4))


@pytest.mark.parametrize("kw,match", [
    ({"nfft": 10**6}, "nfft=1000000 must be <= len"),
    ({"nfft": 1}, "nfft=1"),
    ({"olap": 100}, "olap=100"),
    ({"olap": -1}, "olap=-1"),
    ({"navs": 10**6}, "navs=1000000 cannot be met"),
    ({"navs": 0}, "navs=0"),
    ({"nfft": 100, "navs": 3}, "not both"),
    ({"scale": "dB"}, "scale='dB'"),
    ({"order": 11}, "order=11"),
    ({"win": "nope"}, "win='nope'"),
])
def test_bad_parameters(noise, kw, match):
    with pytest.raises(ParameterError, match=match):
        noise.psd(**kw)


def test_bad_data():
    y = np.ones(100)
    y[17] = np.nan
    with pytest.raises(ParameterError, match=r"y\[17\]=nan"):
        lt.TimeSeries(y, fs=1.0).psd()
    y[17] = np.inf
    with pytest.raises(ParameterError, match="non-finite"):
        lt.TimeSeries(y, fs=1.0).psd()
    with pytest.raises(ParameterError, match="complex"):
        lt.TimeSeries(np.ones(10) * 1j, fs=1.0).psd()


def test_mismatched_pairs():
    a = lt.TimeSeries.randn(fs=10, nsecs=100, seed=1)
    with pytest.raises(XAxisError, match="fs=10.0"):
        a.cpsd(lt.TimeSeries.randn(fs=5, nsecs=200, seed=1))
    with pytest.raises(XAxisError, match="len\\(other\\)=999"):
        a.tfe(lt.TimeSeries(np.ones(999), fs=10))
    with pytest.raises(ParameterError, match="type='X'"):
        a.cohere(a, type="X")
