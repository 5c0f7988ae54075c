"""The reference cases of noise generation and whitening, with tolerances derived from the statistics.

Statistical facts used (fixed seeds throughout):

* an LPSD bin with ν degrees of freedom (``lt.getdof``) scatters by σ = S·√(2/ν);
  a mean over m bins of S_est/S scatters by ≤ √(mean(2/ν)/m) (bins treated as
  independent; adjacent LPSD bins overlap, so the σ used below is doubled);
* a variance estimated from n independent Gaussian samples scatters by √(2/n);
* the magnitude-squared coherence from n = ν/2 averages has E[γ̂²] ≈ γ² + (1 − γ²)²/n
  and var ≈ 2γ²(1 − γ²)²/n + (1 − γ²)²/n²; the cross-phase has σ ≈ √((1 − γ²)/(2nγ²)).
"""

import itertools

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.noise import _franklin
from pyltpda.testing import assert_replays

FS = 10.0


def lpsd(ts, **kw):
    kw.setdefault("jdes", 100)
    return ts.lpsd(**kw)


def sigma_rel(spec):
    """Relative standard deviation √(2/ν) of each LPSD bin."""
    return np.sqrt(2.0 / lt.getdof(spec).y)


def fd_synthesis(matrix, n, seed):
    """An independent reference: circulant-embedding synthesis of n samples (FFT length 4n).

    ``matrix(f)`` gives (nf, N, N) with M_ij = <X_i conj(X_j)> (the conjugate of pyltpda's cpsd);
    bin k gets X = L z, L Lᴴ = M(f_k)·fs·n4/2, z unit complex normal, so that the one-sided
    PSD of x = irfft(X) is M.  Estimated with the same estimator, it carries the same bias.
    """
    n4 = 4 * n
    f = np.arange(n4 // 2 + 1) * FS / n4
    M = matrix(f) * (FS * n4 / 2)
    M[0] = M[0].real
    M[-1] = M[-1].real
    nch = M.shape[1]
    w, V = np.linalg.eigh(M)
    L = V * np.sqrt(np.clip(w, 0, None))[:, None, :]
    rng = np.random.default_rng(seed)
    z = (rng.standard_normal((f.size, nch)) + 1j * rng.standard_normal((f.size, nch))) / np.sqrt(2)
    z[0] = z[0].real * np.sqrt(2)
    z[-1] = z[-1].real * np.sqrt(2)
    X = np.einsum("kij,kj->ki", L, z)
    return [np.fft.irfft(X[:, i], n=n4)[:n] for i in range(nch)]


# -- case 1: Franklin ---------------------------------------------------------------------------------------

CASE1 = lt.PZModel(gain=1e-12, poles=[1e-3, (0.1, 2.0)], zeros=[1e-2], ounits="m")


@pytest.fixture(scope="module")
def case1_series():
    return lt.TimeSeries.from_pzmodel(CASE1, fs=FS, nsecs=2**20 / FS, seed=11)


def test_case1_franklin_level(case1_series):
    s = lpsd(case1_series, jdes=300)
    band = (s.f >= 1e-3) & (s.f <= 4.0)
    ratio = s.y[band] / np.abs(CASE1.resp(s.f[band]).y) ** 2
    # the tolerance: 3 %; the mean's own scatter, 2·sqrt(mean(2/nu)/m), is below 3 %/3.5
    scatter = 2 * np.sqrt(np.mean(sigma_rel(s)[band] ** 2) / band.sum())
    assert 2.5 * scatter < 0.03
    assert abs(ratio.mean() - 1) < 0.03, ratio.mean()
    assert case1_series.yunits == lt.parse_unit("m")


def test_case1_stationary_start_and_end():
    z, p, k = CASE1.zpk()
    d = _franklin.design(z, p, k, FS)
    # ∫|H|² df independently: the continuous-time integral on a fine log grid
    f = np.logspace(-8, 5, 400001)
    var_model = np.trapezoid(np.abs(CASE1.resp(f).y) ** 2, f)
    assert abs(d["variance"] / var_model - 1) < 1e-3
    first, last = np.empty(4000), np.empty(4000)
    for seed in range(4000):
        y, _ = d["system"].generate(seed, 64)
        first[seed], last[seed] = y[0, 0], y[-1, 0]
    # variance of n = 4000 samples scatters by sqrt(2/n) = 2.2 %; the 8 % is 3.6 sigma
    for v in (first.var(), last.var()):
        assert abs(v / var_model - 1) < 0.08


# -- case 2: noisegen1d of an LPF-like displacement noise -----------------------------------------------------

FC = 1e-4


def case2_psd(f):
    f2 = f**2 + FC**2
    return (6e-12) ** 2 + (3e-15) ** 2 * (1 + (3e-3) ** 2 / f2) / ((2 * np.pi) ** 4 * f2**2)


CASE2_F = np.concatenate([[0.0], np.logspace(-6, np.log10(5.0), 3000)])
CASE2 = lt.FrequencySeries(case2_psd(CASE2_F), f=CASE2_F, yunits="m^2 Hz^-1", name="lpf-like")


@pytest.fixture(scope="module")
def case2_series():
    return lt.noisegen1d(CASE2, fs=FS, nsecs=2e5, seed=21)


def test_case2_level_and_every_bin(case2_series):
    # The PSD falls as f^-6 between 1 and 3 mHz: a coarse LPSD bin averages it over its window and
    # reads high there, for any series with this spectrum.  So the series is compared with an
    # independent exact synthesis estimated the same way: the ratio of two independent estimates
    # has relative sigma sqrt(2)·sqrt(2/nu).
    s = lpsd(case2_series)
    ref = lpsd(lt.TimeSeries(fd_synthesis(lambda f: case2_psd(f)[:, None, None], len(case2_series), 22)[0],
                             fs=FS))
    band = (s.f >= 1e-3) & (s.f <= 4.0)
    ratio = s.y[band] / ref.y[band]
    assert abs(ratio.mean() - 1) < 0.03, ratio.mean()
    z = (ratio - 1) / (np.sqrt(2) * sigma_rel(s)[band])
    assert np.max(np.abs(z)) < 5, np.max(np.abs(z))
    # and directly against the model where the spectrum is shallow (above 10 mHz)
    hi = (s.f >= 1e-2) & (s.f <= 4.0)
    assert abs(np.mean(s.y[hi] / case2_psd(s.f[hi])) - 1) < 0.03
    assert case2_series.procinfo["max_error"] < 1e-3
    assert case2_series.yunits == lt.parse_unit("m")


def test_case2_no_transient(case2_series):
    n = len(case2_series) // 10
    y = case2_series.y
    a = lpsd(lt.TimeSeries(y[:n], fs=FS))
    b = lpsd(lt.TimeSeries(y[-n:], fs=FS))
    band = (a.f >= 1e-3) & (a.f <= 4.0)
    r = a.y[band] / b.y[band]
    # each bin: the ratio of two independent estimates has relative sigma sqrt(2)·sqrt(2/nu)
    sig = np.sqrt(2.0) * sigma_rel(a)[band]
    assert np.max(np.abs(r - 1) / sig) < 5
    # per decade: the mean log-ratio is within 4 sigma of 0 (sigma of a mean over m bins, doubled)
    for lo in (1e-3, 1e-2, 1e-1, 1.0):
        d = (a.f[band] >= lo) & (a.f[band] < lo * 10)
        sm = 2 * np.sqrt(np.mean(sig[d] ** 2) / d.sum())
        assert abs(np.mean(np.log(r[d]))) < 4 * sm, (lo, np.mean(np.log(r[d])), sm)


def test_case2_filter_design_is_quick_enough_to_be_exact():
    h = lt.noisegen1d_filter(CASE2, fs=FS)
    f = np.logspace(-5, np.log10(4.9), 500)
    got = np.abs(h.resp(f).y) ** 2 * 2 / FS
    assert np.max(np.abs(got / case2_psd(f) - 1)) < 1e-3
    assert h.procinfo["order"] <= 10


# -- case 3: two correlated channels -----------------------------------------------------------------------

CASE3_F = np.concatenate([[0.0], np.logspace(-5, np.log10(5.0), 2000)])


def case3_model(f):
    s11 = 1e-2 * (1 + 0.03**2 / (f**2 + 1e-3**2))
    s22 = 2e-2 / (1 + (f / 0.3) ** 2) + 1e-3
    msc = 0.1 + 0.8 / (1 + (f / 0.1) ** 2)
    phase = -0.4 * np.pi * f + 0.8 * np.sin(2 * np.pi * f / FS)
    return s11, s22, msc, phase


def case3_models():
    s11, s22, msc, phase = case3_model(CASE3_F)
    c12 = np.sqrt(msc * s11 * s22) * np.exp(1j * phase)
    return (lt.FrequencySeries(s11, f=CASE3_F, yunits="V^2 Hz^-1"),
            lt.FrequencySeries(c12, f=CASE3_F, yunits="V^2 Hz^-1"),
            lt.FrequencySeries(s22, f=CASE3_F, yunits="V^2 Hz^-1"))


@pytest.fixture(scope="module")
def case3_series():
    p11, c12, p22 = case3_models()
    return lt.noisegen2d(p11, c12, p22, fs=FS, nsecs=2e5, seed=31)


def coarse(f, lo=1e-3, hi=4.0, per_decade=4):
    edges = np.logspace(np.log10(lo), np.log10(hi), int(per_decade * np.log10(hi / lo)) + 1)
    return [(f >= a) & (f < b) for a, b in itertools.pairwise(edges)]


def case3_matrix(f):
    s11, s22, msc, phase = case3_model(f)
    c12 = np.sqrt(msc * s11 * s22) * np.exp(1j * phase)
    M = np.empty((f.size, 2, 2), dtype=complex)
    M[:, 0, 0], M[:, 1, 1], M[:, 0, 1], M[:, 1, 0] = s11, s22, np.conj(c12), c12
    return M


def test_case3_autos_coherence_phase(case3_series):
    x1, x2 = case3_series
    r1, r2 = (lt.TimeSeries(r, fs=FS) for r in fd_synthesis(case3_matrix, len(x1), 32))
    est = {}
    for key, (a, b) in (("gen", (x1, x2)), ("ref", (r1, r2))):
        est[key] = (lpsd(a), lpsd(b), a.lcpsd(b, jdes=100), a.lcohere(b, jdes=100))
    s1, _s2, c, coh = est["gen"]
    _m11, _m22, msc, _phase = case3_model(s1.f)
    band = (s1.f >= 1e-3) & (s1.f <= 4.0)
    for i in (0, 1):
        ratio = est["gen"][i].y[band] / est["ref"][i].y[band]
        assert abs(np.mean(ratio) - 1) < 0.03
    # coherence and phase: generated and reference estimates differ by sqrt(2) sigma of one
    n = lt.getdof(s1).y / 2
    var = 2 * msc * (1 - msc) ** 2 / n + (1 - msc) ** 2 / n**2
    var_phi = (1 - msc) / (2 * n * msc)
    dphi = np.angle(c.y * np.conj(est["ref"][2].y))
    for sel in coarse(s1.f):
        m = sel.sum()
        assert m >= 2
        # 3 sigma of the mean over m bins (sigma doubled for adjacent-bin overlap, sqrt(2) for two estimates)
        sm = 2 * np.sqrt(2 * np.mean(var[sel]) / m)
        d = np.mean(coh.y[sel] - est["ref"][3].y[sel])
        assert abs(d) < 3 * sm, (s1.f[sel][0], d, sm)
        sp = 2 * np.sqrt(2 * np.mean(var_phi[sel]) / m)
        assert abs(np.mean(dphi[sel])) < 3 * sp, (s1.f[sel][0], np.mean(dphi[sel]), sp)
    # the model's coherence itself where the spectra are shallow (above 10 mHz the bias is (1-γ²)²/n)
    hi = (s1.f >= 1e-2) & (s1.f <= 0.3)
    assert abs(np.mean(coh.y[hi] - (msc[hi] + (1 - msc[hi]) ** 2 / n[hi]))) < 0.02


# -- case 4: whitening of case 2 ------------------------------------------------------------------------

def decade_means(w):
    s = lpsd(w)
    level = s.y * FS / 2  # unit-variance white noise has PSD 2/fs
    means = {}
    for lo in (1e-3, 1e-2, 1e-1, 1.0):
        sel = (s.f >= lo) & (s.f < min(10 * lo, 4.0))
        means[lo] = level[sel].mean()
    return s, level, means


def test_case4_whiten_with_true_model(case2_series):
    w = case2_series.whiten1d(CASE2)
    assert w.yunits == lt.parse_unit("")
    s, level, means = decade_means(w)
    ref = level[s.f > 0.1].mean()
    for lo, v in means.items():
        assert abs(v / ref - 1) < 0.08, (lo, v, ref)
    band = (s.f >= 1e-3) & (s.f <= 4.0)
    assert np.max(np.abs(level[band] - 1) / sigma_rel(s)[band]) < 5
    slope = np.polyfit(np.log10(s.f[band]), np.log10(level[band]), 1)[0]
    assert abs(slope) < 0.02, slope


def test_case4_whiten_with_estimated_model(case2_series):
    w = case2_series.whiten1d()
    assert "model_order" in w.procinfo
    s, level, means = decade_means(w)
    ref = level[s.f > 0.1].mean()
    for lo, v in means.items():
        assert abs(v / ref - 1) < 0.15, (lo, v, ref)


# -- case 5: whiten2d of case 3 ------------------------------------------------------------------------

def test_case5_whiten2d(case3_series):
    p11, c12, p22 = case3_models()
    w1, w2 = lt.whiten2d(*case3_series, p11, c12, p22)
    for w in (w1, w2):
        s = lpsd(w)
        band = (s.f >= 1e-3) & (s.f <= 4.0)
        assert abs(np.mean(s.y[band] * FS / 2) - 1) < 0.05
    coh = w1.lcohere(w2, jdes=100)
    band = (coh.f >= 1e-3) & (coh.f <= 4.0)
    navs = np.asarray(coh.navs)[band]
    # zero coherence: E[γ̂²] = 1/n; the mean over the band must stay below the bound 3/navs
    assert np.mean(coh.y[band]) < np.mean(3.0 / navs)


# -- case 6: SSM simulation with a coloured force noise ------------------------------------------------------

def test_case6_simulate_coloured_force():
    m = lt.ssm_model("HARMONIC_OSC_1D").discretize(0.1, method="zoh")
    force = lt.PZModel(gain=1e-3, poles=[0.01, 1.0], zeros=[0.1], ounits="N")
    port, pos = "COMMAND.Force", "HARMONIC_OSC_1D.position"
    out = m.simulate(noise_psd={port: force}, nsecs=1e5, outputs=[pos], seed=61)
    y = out[pos]
    s = lpsd(y)
    pred = m.psd(noise_psd={port: force}, outputs=[pos], f=s.f)[pos]
    # where the position PSD is shallow, directly against the bode-predicted PSD
    low = (s.f >= 1e-3) & (s.f <= 0.1)
    assert abs(np.mean(s.y[low] / pred.y[low]) - 1) < 0.03
    # over the whole band against the same simulation driven by an exact synthesis of the force
    # noise (the coarse LPSD bins read a steep f^-4 spectrum high, the same for both)
    fref = fd_synthesis(lambda f: (np.abs(force.resp(np.maximum(f, 1e-12)).y) ** 2)[:, None, None],
                        len(y), 62)[0]
    ref = m.simulate({port: lt.TimeSeries(fref, fs=FS, yunits="N")}, outputs=[pos])[pos]
    r = lpsd(ref)
    band = (s.f >= 1e-3) & (s.f <= 4.0)
    assert abs(np.mean(s.y[band] / r.y[band]) - 1) < 0.03
    assert lt.rebuild(y).equals(y)


# -- case 7: reproducibility and independence --------------------------------------------------------------

@pytest.mark.parametrize(("make", "step"), [
    (lambda seed: lt.TimeSeries.from_pzmodel(CASE1, fs=FS, nsecs=1000, seed=seed), "from_pzmodel"),
    (lambda seed: lt.noisegen1d(CASE2, fs=FS, nsecs=1000, seed=seed), "noisegen1d"),
    (lambda seed: lt.noisegen2d(*case3_models(), fs=FS, nsecs=1000, seed=seed)[1], "noisegen2d"),
    (lambda seed: lt.TimeSeries.randn(fs=FS, nsecs=1000, seed=seed + 100).noisegen1d(CASE2, seed=seed),
     "noisegen1d_white"),
], ids=["franklin", "noisegen1d", "noisegen2d", "white.noisegen1d"])
def test_case7_seeds(make, step, tmp_path):
    a, b, c = make(1), make(1), make(2)
    assert np.array_equal(a.y, b.y)
    # rebuild, file, repository and (for the constructor and the method spellings) a script run in a
    # fresh process give the same bits; the recorded seed is the one that matters
    assert_replays(a, tmp_path, script=step in ("from_pzmodel", "noisegen1d_white"),
                   changes={step: {"seed": 2}})
    assert not np.array_equal(a.y, c.y)
    # independent series: the sample correlation of N independent samples scatters by 1/sqrt(N);
    # the series are coloured (correlated over ~10 samples at most after differencing), so the
    # first differences' correlation is bounded loosely at 4/sqrt(N/10)
    r = np.corrcoef(np.diff(a.y), np.diff(c.y))[0, 1]
    assert abs(r) < 4 / np.sqrt(len(a) / 10)
