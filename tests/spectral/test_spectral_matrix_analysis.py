"""psdconf / getdof / spectrogram / linedetect matrices against scipy and first principles."""

import math

import astropy.units as u
import numpy as np
import pytest
import scipy.signal as ss
import scipy.stats
from hypothesis import given, settings
from hypothesis import strategies as st

import pyltpda as lt

FS = 2.0


@pytest.fixture(scope="module")
def noise():
    return lt.TimeSeries.randn(fs=FS, nsecs=1000, seed=4242, yunits="m", name="n")


def pw_dof(values, K, lags):
    """Percival & Walden (1993) eq. 292b, ρ from the window values, lags m·D (plain loops)."""
    s2 = float(np.sum(values**2))
    L = values.size
    total = 0.0
    for m in range(1, K):
        d = lags[m - 1]
        if d >= L:
            break
        rho = float(np.sum(values[: L - d] * values[d:])) / s2
        total += (1 - m / K) * rho**2
    return 2 * K / (1 + 2 * total)


@pytest.mark.parametrize("win", ["BH92", "Hanning", "Rectangular", "HFT95", "Bartlett", "Welch"])
@pytest.mark.parametrize("olap", [0.0, 25.0, 50.0, 75.0, None])
@pytest.mark.parametrize("nfft", [100, 255])
def test_getdof_welch_from_first_principles(noise, win, olap, nfft):
    s = noise.psd(nfft=nfft, win=win, olap=olap)
    K, step = s.navs, nfft - s.procinfo["noverlap"]
    nu = pw_dof(lt.Window(win, nfft).values, K, [m * step for m in range(1, K)])
    d = s.getdof()
    np.testing.assert_allclose(d.y[1:-1 if nfft % 2 == 0 else None], nu, rtol=1e-12)
    assert d.y[0] == pytest.approx(nu / 2, rel=1e-12)
    if nfft % 2 == 0:
        assert d.y[-1] == pytest.approx(nu / 2, rel=1e-12)
    else:
        assert d.y[-1] == pytest.approx(nu, rel=1e-12)
    assert 0 < nu <= 2 * K + 1e-9  # overlapping segments are not independent
    if olap == 0.0:
        assert nu == 2 * K
    np.testing.assert_array_equal(d.f, s.f)
    assert d.yunits == u.dimensionless_unscaled


@pytest.mark.parametrize("win", ["BH92", "Hanning", {"name": "Kaiser", "psll": 120}])
@pytest.mark.parametrize("plan", ["paper", "ltpda"])
def test_getdof_lpsd_from_first_principles(noise, win, plan):
    s = noise.lpsd(jdes=25, kdes=20, win=win, plan=plan)
    d = s.getdof()
    values = (lt.Window(win, 8) if isinstance(win, str) else lt.Window("Kaiser", 8, psll=120)).resized
    for j in range(len(s)):
        L, K, D = int(s.procinfo["L"][j]), int(s.navs[j]), float(s.procinfo["D"][j])
        starts, acc = [], 0.0
        for _ in range(K):
            starts.append(math.floor(acc + 0.5))
            acc += D
        lags = [st_ - starts[0] for st_ in starts[1:]]
        expect = 2.0 if K == 1 else pw_dof(values(L).values, K, lags)
        assert d.y[j] == pytest.approx(expect, rel=1e-12)


@pytest.mark.parametrize("conf", [50.0, 68.3, 90.0, 95.0, 99.0, 99.9])
@pytest.mark.parametrize("scale", ["PSD", "ASD", "PS", "AS"])
@pytest.mark.parametrize("olap", [0.0, 50.0])
def test_psdconf_against_chi2(noise, conf, scale, olap):
    s = noise.psd(nfft=200, win="Hanning", olap=olap, scale=scale)
    lo, hi = s.psdconf(conf=conf)
    nu = s.getdof().y
    p = conf / 100
    power = s.y**2 if scale in ("ASD", "AS") else s.y
    elo = nu * power / scipy.stats.chi2.isf((1 - p) / 2, nu)
    ehi = nu * power / scipy.stats.chi2.isf((1 + p) / 2, nu)
    if scale in ("ASD", "AS"):
        elo, ehi = np.sqrt(elo), np.sqrt(ehi)
    np.testing.assert_allclose(lo.y, elo, rtol=1e-10)
    np.testing.assert_allclose(hi.y, ehi, rtol=1e-10)
    assert np.all(lo.y[s.y > 0] < s.y[s.y > 0]) and np.all(hi.y[s.y > 0] > s.y[s.y > 0])
    assert lo.yunits == hi.yunits == s.yunits
    np.testing.assert_array_equal(lo.f, s.f)
    assert lo.procinfo["conf"] == conf
    if olap == 0.0:  # independent segments: exactly 2K degrees of freedom
        K = s.navs
        assert hi.y[5] ** (2 if scale in ("ASD", "AS") else 1) == pytest.approx(
            2 * K * power[5] / scipy.stats.chi2.ppf((1 - p) / 2, 2 * K), rel=1e-10)


@settings(max_examples=25)
@given(st.floats(1.0, 99.0), st.floats(1.0, 99.0))
def test_psdconf_intervals_nest(c1, c2):
    s = lt.TimeSeries.randn(fs=FS, nsecs=300, seed=3).lpsd(jdes=15, kdes=10)
    lo1, hi1 = s.psdconf(conf=min(c1, c2))
    lo2, hi2 = s.psdconf(conf=max(c1, c2))
    assert np.all(lo2.y <= lo1.y * (1 + 1e-12)) and np.all(hi2.y >= hi1.y * (1 - 1e-12))


def quad(seg):
    # least-squares quadratic along the last axis (scipy hands over a stack of segments)
    n = seg.shape[-1]
    v = np.vander(np.arange(n, dtype=float), 3)
    flat = seg.reshape(-1, n).T
    coef, *_ = np.linalg.lstsq(v, flat, rcond=None)
    return (flat - v @ coef).T.reshape(seg.shape)


@pytest.mark.parametrize("win", ["BH92", "Hanning", "Rectangular", "HFT95", "Kaiser"])
@pytest.mark.parametrize("order,detrend", [(-1, False), (0, "constant"), (1, "linear"), (2, quad)])
@pytest.mark.parametrize("scale", ["PSD", "ASD", "PS", "AS"])
def test_spectrogram_against_scipy(noise, win, order, detrend, scale):
    x = lt.TimeSeries(noise.y + 0.01 * np.arange(len(noise)), fs=FS, yunits="V")
    spec = {"name": "Kaiser", "psll": 100} if win == "Kaiser" else win
    sg = x.spectrogram(nfft=128, win=spec, order=order, scale=scale)
    w = (lt.Window("Kaiser", 128, psll=100) if win == "Kaiser" else lt.Window(win, 128)).values
    f, t, p = ss.spectrogram(x.y, fs=FS, window=w, nperseg=128, noverlap=sg.procinfo["noverlap"],
                             detrend=detrend, scaling="density" if scale in ("PSD", "ASD") else "spectrum",
                             mode="psd")
    if scale in ("ASD", "AS"):
        p = np.sqrt(p)
    np.testing.assert_array_equal(sg.procinfo["f"], f)
    np.testing.assert_allclose(sg.procinfo["t"], t, rtol=1e-14)
    np.testing.assert_allclose(sg.y, p, rtol=1e-11, atol=1e-12 * p.max())
    assert sg.yunits == {"PSD": u.V**2 / u.Hz, "ASD": u.V / u.Hz**0.5, "PS": u.V**2, "AS": u.V}[scale]


@pytest.mark.parametrize("nfft,olap", [(64, 0.0), (100, 50.0), (128, None), (333, 90.0)])
def test_spectrogram_mean_is_psd(noise, nfft, olap):
    sg = noise.spectrogram(nfft=nfft, olap=olap)
    p = noise.psd(nfft=nfft, olap=olap)
    assert sg.y.shape == (nfft // 2 + 1, p.navs)
    np.testing.assert_allclose(sg.y.mean(axis=1), p.y, rtol=1e-12)
    step = nfft - p.procinfo["noverlap"]
    np.testing.assert_allclose(np.diff(sg.procinfo["t"]), step / FS, rtol=1e-12)


def synthetic(heights, where, n=300):
    y = np.ones(n)
    y[list(where)] = heights
    return lt.FrequencySeries(y, f=np.linspace(0.01, 3.0, n), yunits="m2 Hz^-1")


@pytest.mark.parametrize("thresh", [2.0, 7.0, 15.0, 40.0, 100.0])
@pytest.mark.parametrize("bw", [5, 21, 51])
def test_linedetect_on_a_flat_floor(thresh, bw):
    heights, where = [3.0, 10.0, 30.0, 60.0], [40, 100, 170, 250]
    s = synthetic(heights, where)
    lines = s.linedetect(thresh=thresh, bw=bw)
    expect = [i for h, i in zip(heights, where, strict=True) if h > thresh]
    np.testing.assert_array_equal(lines.procinfo["index"], expect)
    np.testing.assert_array_equal(lines.f, s.f[expect])
    np.testing.assert_array_equal(lines.y, s.y[expect])
    np.testing.assert_array_equal(lines.procinfo["floor"], np.ones(len(expect)))
    np.testing.assert_array_equal(lines.procinfo["ratio"], s.y[expect])
    assert lines.yunits == s.yunits


@pytest.mark.parametrize("n", [1, 2, 3, 4, 10])
def test_linedetect_keeps_the_strongest_n_sorted_by_frequency(n):
    heights, where = [50.0, 20.0, 80.0, 30.0], [40, 100, 170, 250]
    lines = synthetic(heights, where).linedetect(thresh=5, n=n)
    strongest = sorted(sorted(where, key=lambda i: -heights[where.index(i)])[:n])
    np.testing.assert_array_equal(lines.procinfo["index"], strongest)


@pytest.mark.parametrize("band,expect", [((0.0, 1.0), [40, 80]), ((1.0, 2.0), [170]), ((2.0, 3.0), [250]),
                                         ((0.5, 0.6), [])])
def test_linedetect_fsearch(band, expect):
    s = synthetic([50.0, 20.0, 80.0, 30.0], [40, 80, 170, 250])
    lines = s.linedetect(thresh=5, fsearch=band)
    np.testing.assert_array_equal(lines.procinfo["index"], [i for i in expect if band[0] <= s.f[i] <= band[1]])


def test_linedetect_wide_line_is_one_line():
    y = np.ones(300)
    y[100:105] = [20, 40, 90, 40, 20]
    lines = lt.FrequencySeries(y, f=np.arange(300.0) + 1).linedetect(thresh=10)
    np.testing.assert_array_equal(lines.procinfo["index"], [102])


@pytest.mark.parametrize("win", ["BH92", "HFT95", "Hanning"])
@pytest.mark.parametrize("f0", [0.123, 0.5, 0.77])
def test_linedetect_finds_a_sine_in_noise(win, f0):
    t = np.arange(8000) / FS
    rng = np.random.default_rng(int(f0 * 1000))
    x = lt.TimeSeries(0.5 * np.sin(2 * np.pi * f0 * t) + rng.standard_normal(t.size), fs=FS)
    s = x.psd(nfft=1000, win=win)
    lines = s.linedetect(thresh=10)
    assert len(lines) == 1
    assert lines.f[0] == pytest.approx(f0, abs=FS / 1000)


@pytest.mark.parametrize("call", [
    lambda x: x.psd(nfft=100, olap=0).psdconf(conf=68.0)[0],
    lambda x: x.asd(nfft=100).psdconf(conf=99.0)[1],
    lambda x: x.lpsd(jdes=15, plan="ltpda").psdconf()[0],
    lambda x: x.psd(nfft=64, win="Hanning").getdof(),
    lambda x: x.spectrogram(nfft=64, scale="AS", order=1),
    lambda x: x.psd(nfft=100).linedetect(thresh=2, bw=7, n=3),
])
def test_round_trips(tmp_path, noise, call):
    r = call(noise)
    assert lt.rebuild(r).equals(r)
    ns = {"__name__": "rebuilt"}
    exec(r.history.to_script(), ns)
    assert ns["result"].equals(r)
    r.save(tmp_path / "r.lt")
    back = lt.load(tmp_path / "r.lt")
    assert back.equals(r) and lt.rebuild(back).equals(r)
