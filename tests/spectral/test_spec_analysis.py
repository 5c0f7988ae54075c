"""spectrogram, getdof, psdconf, linedetect."""

import numpy as np
import pytest

import pyltpda as lt
from _stats import K_SIGMA, fraction_sigma, independent_lpsd_bins, welch_bin_correlation
from pyltpda.errors import ParameterError


@pytest.fixture(scope="module")
def noise():
    return lt.TimeSeries.randn(fs=1.0, nsecs=200000, seed=99, yunits="m")


def test_dof_without_overlap_is_2k(noise):
    s = noise.psd(nfft=1000, olap=0)
    d = s.getdof()
    assert np.all(d.y[1:-1] == 2 * s.navs)
    assert d.y[0] == s.navs and d.y[-1] == s.navs  # real DC and Nyquist periodograms


@pytest.mark.statistical(seed=99)
def test_dof_with_overlap_matches_the_scatter(stat_seed):
    # the equivalent dof of Welch with BH92 at 66.1 % overlap against the empirical one, 2 mean²/var
    # over the M interior bins of one long-segment spectrum (M ≈ 20000: the precision of the
    # empirical dof comes from the number of bins, not of averages)
    x = lt.TimeSeries.randn(fs=1.0, nsecs=840000, seed=stat_seed, yunits="m")
    s = x.psd(nfft=40000)
    nu = s.getdof().y[5]
    assert s.navs < nu < 2 * s.navs  # overlapping segments are not independent
    r = s.y[8:-8]  # away from DC (mean removal) and Nyquist
    # for M Gamma(κ = ν/2) bins, var(2 m²/v)/ν² = (2 + 2/κ)/M; adjacent bins correlate (ρ_k, the
    # window's leakage), which multiplies the variance of the sample variance by 1 + 2 Σ ρ_k²
    w = lt.Window("BH92", s.procinfo["nfft"]).values
    rho = welch_bin_correlation(w, s.procinfo["nfft"] - s.procinfo["noverlap"], s.navs)
    sigma = np.sqrt((2 + 4 / nu) * (1 + 2 * np.sum(rho[1:] ** 2)) / len(r))
    assert 2 * r.mean() ** 2 / r.var() == pytest.approx(nu, rel=K_SIGMA * sigma)  # ≈ 5 %


def _coverage_bins(stat_seed):
    """A Welch spectrum with ≈ 20000 interior bins of ν ≈ 260, its bin correlation."""
    x = lt.TimeSeries.randn(fs=1.0, nsecs=2_000_000, seed=stat_seed, yunits="m")
    s = x.psd(nfft=40000)
    w = lt.Window("BH92", s.procinfo["nfft"]).values
    return s, welch_bin_correlation(w, s.procinfo["nfft"] - s.procinfo["noverlap"], s.navs)


@pytest.mark.statistical(seed=99)
@pytest.mark.parametrize("conf", [68.0, 90.0, 95.0])
def test_psdconf_coverage_white_noise(stat_seed, conf):
    s, rho = _coverage_bins(stat_seed)
    lo, hi = s.psdconf(conf=conf)
    inside = ((lo.y < 2.0) & (hi.y > 2.0))[8:-8]
    # the fraction of M correlated bins inside: binomial, inflated by 1 + 2 Σ|ρ_k| (≈ 0.6 % at 68 %)
    p = conf / 100
    assert inside.mean() == pytest.approx(p, abs=K_SIGMA * fraction_sigma(p, inside.size, rho))


@pytest.mark.statistical(seed=99)
def test_psdconf_lpsd_coverage_and_asd(stat_seed):
    # the coverage over bins that are independent (non-overlapping spectral windows), pooled over
    # independent realisations: binomial.  The plan (and so every bin's dof and the interval's
    # ratios to the estimate) is the same for every realisation of the same length: psdconf's
    # factors are taken from two of them (and checked to agree) and applied to the others.
    rng = np.random.default_rng(stat_seed)
    factors = []
    for _ in range(2):
        first = lt.TimeSeries(rng.standard_normal(20000), fs=1.0, yunits="m")
        s = first.lpsd(jdes=200)
        lo, hi = s.psdconf(conf=90)
        factors.append((lo.y / s.y, hi.y / s.y))
    np.testing.assert_allclose(factors[0], factors[1], rtol=1e-12)
    keep = independent_lpsd_bins(s)
    flo, fhi = factors[0][0][keep], factors[0][1][keep]
    inside = []
    for _ in range(60):  # 12 independent bins each: σ = √(0.9·0.1/720) = 1.1 %
        x = lt.TimeSeries(rng.standard_normal(20000), fs=1.0, yunits="m")
        y = x.lpsd(jdes=200).y[keep]
        inside.append((y * flo < 2.0) & (y * fhi > 2.0))
    inside = np.concatenate(inside)
    assert inside.size >= 700
    assert inside.mean() == pytest.approx(0.9, abs=K_SIGMA * fraction_sigma(0.9, inside.size))
    a = first.lpsd(jdes=200, scale="ASD")
    alo, ahi = a.psdconf(conf=90)
    np.testing.assert_allclose(alo.y, np.sqrt(lo.y), rtol=1e-9)
    np.testing.assert_allclose(ahi.y, np.sqrt(hi.y), rtol=1e-9)
    assert alo.yunits == a.yunits


def test_psdconf_and_getdof_rebuild(noise):
    s = lt.TimeSeries.randn(fs=1.0, nsecs=2000, seed=1).psd(nfft=100)
    lo, hi = s.psdconf(conf=95)
    assert lt.rebuild(lo).equals(lo) and lt.rebuild(hi).equals(hi)
    d = s.getdof()
    assert lt.rebuild(d).equals(d)


def test_bad_conf_and_spectra(noise):
    a = lt.TimeSeries.randn(fs=1.0, nsecs=2000, seed=1)
    s = a.psd(nfft=100)
    for bad in (0, 100, -1, "95"):
        with pytest.raises(ParameterError, match="conf="):
            s.psdconf(conf=bad)
    with pytest.raises(ParameterError, match="not a psd"):
        a.cpsd(a, nfft=100).psdconf()
    with pytest.raises(ParameterError, match="not a psd"):
        lt.FrequencySeries([1.0, 2.0], f=[1.0, 2.0]).getdof()


def test_spectrogram_columns_average_to_psd():
    x = lt.TimeSeries.randn(fs=10.0, nsecs=1000, seed=3, yunits="V")
    sg = x.spectrogram(nfft=500, win="Hanning")
    p = x.psd(nfft=500, win="Hanning")
    assert sg.y.shape == (251, p.navs)
    np.testing.assert_allclose(sg.y.mean(axis=1), p.y, rtol=1e-12)
    np.testing.assert_array_equal(sg.procinfo["f"], p.f)
    assert sg.procinfo["t"][0] == pytest.approx(25.0)  # centre of the first 50-s segment
    assert str(sg.yunits) == "V2 / Hz"
    assert lt.rebuild(sg).equals(sg)


def test_spectrogram_tracks_a_chirp():
    t = np.arange(40000) / 10.0
    f_inst = 0.5 + 3.0 * t / t[-1]
    x = lt.TimeSeries(np.sin(2 * np.pi * np.cumsum(f_inst) / 10.0), fs=10.0)
    sg = x.spectrogram(nfft=1000, olap=0)
    peak = sg.procinfo["f"][np.argmax(sg.y, axis=0)]
    centre = 0.5 + 3.0 * sg.procinfo["t"] / t[-1]
    np.testing.assert_allclose(peak, centre, atol=0.03)


def test_linedetect_finds_the_lines():
    rng = np.random.default_rng(7)
    t = np.arange(100000) / 10.0
    y = 0.3 * np.sin(2 * np.pi * 0.7 * t) + 0.1 * np.sin(2 * np.pi * 2.3 * t) + rng.standard_normal(t.size)
    s = lt.TimeSeries(y, fs=10.0, yunits="m").psd(navs=20)
    lines = s.linedetect(thresh=10)
    np.testing.assert_allclose(lines.f, [0.7, 2.3], atol=2 * s.enbw)
    assert np.all(lines.procinfo["ratio"] > 10)
    only = s.linedetect(fsearch=(1.0, 5.0))
    np.testing.assert_allclose(only.f, [2.3], atol=2 * s.enbw)
    assert len(s.linedetect(n=1)) == 1
    assert lt.rebuild(lines).equals(lines)


def test_linedetect_on_pure_noise_finds_nothing(noise):
    s = noise.psd(navs=50)
    assert len(s.linedetect(thresh=3)) == 0


@pytest.mark.parametrize("kw,match", [({"thresh": 1}, "thresh=1"), ({"bw": 4}, "bw=4"),
                                      ({"n": 0}, "n=0"), ({"fsearch": (2.0, 1.0)}, "fsearch")])
def test_linedetect_bad_parameters(kw, match):
    s = lt.TimeSeries.randn(fs=1.0, nsecs=1000, seed=1).psd(nfft=100)
    with pytest.raises(ParameterError, match=match):
        s.linedetect(**kw)


def test_spectra_survive_save_and_load(tmp_path):
    x = lt.TimeSeries.randn(fs=10.0, nsecs=500, seed=1, yunits="m")
    for i, s in enumerate([x.psd(navs=4), x.lpsd(jdes=40, win={"name": "Kaiser", "psll": 120}),
                           x.lpsd(jdes=30, plan="ltpda"), x.spectrogram(nfft=100),
                           x.psd(nfft=100).psdconf()[1], x.psd(navs=5).linedetect(thresh=2)]):
        path = tmp_path / f"s{i}.lt"
        s.save(path)
        back = lt.load(path)
        assert back.equals(s)
        assert lt.rebuild(back).equals(s)
