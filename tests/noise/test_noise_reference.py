"""The reference cases of noise generation and whitening, with tolerances derived from the statistics.

Every test draws its random data from ``stat_seed`` (``pytest --stat-seeds N``, tests/README.md);
tolerances are ``K_SIGMA`` (5) standard deviations of the statistic (tests/_stats.py):

* an LPSD bin with ν degrees of freedom (``lt.getdof``) scatters by σ = S·√(2/ν), its log by
  √(2/ν); the ratio of two independent estimates is F(ν, ν) distributed;
* a dof-weighted mean over independent bins (spectral windows that do not overlap) has relative
  variance 2/Σν; a mean over all bins of a band is bounded by Cauchy–Schwarz over the bins
  whose spectral windows overlap (``lpsd_linear_sigma``);
* every bin of a band inside its χ² (or F) band at a family-wise 5σ probability (Bonferroni);
* a variance estimated from n independent Gaussian samples scatters by √(2/n);
* the magnitude-squared coherence from n = ν/2 averages has E[γ̂²] ≈ γ² + (1 − γ²)²/n
  and var ≈ 2γ²(1 − γ²)²/n + (1 − γ²)²/n²; the cross-phase has σ ≈ √((1 − γ²)/(2nγ²)).
"""

import functools
import itertools

import numpy as np
import pytest

import pyltpda as lt
from _stats import K_SIGMA, chi2_ratio_band, f_ratio_band, independent_lpsd_bins, lpsd_linear_sigma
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

def weighted_level(s, ratio, band):
    """The dof-weighted mean of ``ratio`` over the independent bins of ``band`` and its relative
    σ for one estimate, √(2/Σν) (a ratio of two independent estimates: √2 times that)."""
    keep = independent_lpsd_bins(s, np.flatnonzero(band))
    nu = lt.getdof(s).y[keep]
    return np.sum(nu * ratio[keep]) / nu.sum(), np.sqrt(2 / nu.sum())


@functools.lru_cache(maxsize=3)
def _cached(kind, seed):
    if kind == "case1":
        return lt.TimeSeries.from_pzmodel(CASE1, fs=FS, nsecs=2**20 / FS, seed=seed)
    if kind == "case2":
        return lt.noisegen1d(CASE2, fs=FS, nsecs=2e5, seed=seed)
    p11, c12, p22 = case3_models()
    return lt.noisegen2d(p11, c12, p22, fs=FS, nsecs=2e5, seed=seed)


CASE1 = lt.PZModel(gain=1e-12, poles=[1e-3, (0.1, 2.0)], zeros=[1e-2], ounits="m")


def case1_sampled_psd(f):
    """The PSD of the sampled process: |H|² plus its images folded at the sampling rate
    (aliasing).  The folded part is smooth below Nyquist: evaluated on a grid and interpolated."""
    f = np.asarray(f, dtype=float)
    grid = np.linspace(0.0, FS / 2, 4001)
    fold = np.zeros_like(grid)
    for k in range(1, 200):
        fold += np.abs(CASE1.resp(k * FS + grid).y) ** 2 + np.abs(CASE1.resp(k * FS - grid[::-1]).y[::-1]) ** 2
    return np.abs(CASE1.resp(f).y) ** 2 + np.interp(f, grid, fold)


@pytest.mark.statistical(seed=11)
def test_case1_franklin_level(stat_seed):
    # Franklin's method samples the continuous process exactly: its PSD is |H|² folded at fs
    # (+4 % at 3 Hz here).  The LPSD of this steep spectrum (f^-4 above 0.1 Hz) reads high by
    # about 1 % (the window's average over a curved spectrum), for any series with it: so the
    # series is compared with an independent exact synthesis of the folded PSD, estimated the
    # same way; their ratio has relative variance 4/ν per bin.
    case1_series = _cached("case1", stat_seed)
    s = lpsd(case1_series, jdes=300)
    ref = lpsd(lt.TimeSeries(fd_synthesis(lambda f: case1_sampled_psd(f)[:, None, None], len(case1_series),
                                          stat_seed + 10_000)[0], fs=FS), jdes=300)
    band = (s.f >= 1e-3) & (s.f <= 4.0)
    level, sigma = weighted_level(s, s.y / ref.y, band)
    assert K_SIGMA * np.sqrt(2) * sigma < 0.03  # at least as tight as the 3 %
    assert level == pytest.approx(1.0, abs=K_SIGMA * np.sqrt(2) * sigma)
    lo, hi = f_ratio_band(lt.getdof(s).y[band], band.sum())
    assert np.all((s.y / ref.y)[band] > lo) and np.all((s.y / ref.y)[band] < hi)
    assert case1_series.yunits == lt.parse_unit("m")


@pytest.mark.statistical(seed=0)
def test_case1_stationary_start_and_end(stat_seed):
    z, p, k = CASE1.zpk()
    d = _franklin.design(z, p, k, FS)
    # ∫|H|² df independently: the continuous-time integral on a fine log grid
    f = np.logspace(-8, 5, 400001)
    var_model = np.trapezoid(np.abs(CASE1.resp(f).y) ** 2, f)
    assert abs(d["variance"] / var_model - 1) < 1e-3
    n = 4000
    first, last = np.empty(n), np.empty(n)
    for i in range(n):
        y, _ = d["system"].generate(stat_seed * n + i, 64)
        first[i], last[i] = y[0, 0], y[-1, 0]
    # the variance of n = 4000 independent Gaussian samples scatters by sqrt(2/n) = 2.2 %
    for v in (first.var(), last.var()):
        assert abs(v / var_model - 1) < K_SIGMA * np.sqrt(2 / n)


# -- case 2: noisegen1d of an LPF-like displacement noise -----------------------------------------------------

FC = 1e-4


def case2_psd(f):
    f2 = f**2 + FC**2
    return (6e-12) ** 2 + (3e-15) ** 2 * (1 + (3e-3) ** 2 / f2) / ((2 * np.pi) ** 4 * f2**2)


CASE2_F = np.concatenate([[0.0], np.logspace(-6, np.log10(5.0), 3000)])
CASE2 = lt.FrequencySeries(case2_psd(CASE2_F), f=CASE2_F, yunits="m^2 Hz^-1", name="lpf-like")


@pytest.mark.statistical(seed=21)
def test_case2_level_and_every_bin(stat_seed):
    # The PSD falls as f^-6 between 1 and 3 mHz: a coarse LPSD bin averages it over its window and
    # reads high there, for any series with this spectrum.  So the series is compared with an
    # independent exact synthesis estimated the same way: the ratio of two independent estimates
    # is F(ν, ν) distributed (relative variance 4/ν).
    case2_series = _cached("case2", stat_seed)
    s = lpsd(case2_series)
    ref = lpsd(lt.TimeSeries(fd_synthesis(lambda f: case2_psd(f)[:, None, None], len(case2_series),
                                          stat_seed + 10_000)[0], fs=FS))
    band = (s.f >= 1e-3) & (s.f <= 4.0)
    ratio = s.y / ref.y
    level, sigma = weighted_level(s, ratio, band)
    assert level == pytest.approx(1.0, abs=K_SIGMA * np.sqrt(2) * sigma)
    lo, hi = f_ratio_band(lt.getdof(s).y[band], band.sum())
    assert np.all((ratio[band] > lo) & (ratio[band] < hi))
    # and directly against the model where the spectrum is shallow (above 10 mHz)
    hi_band = (s.f >= 1e-2) & (s.f <= 4.0)
    level, sigma = weighted_level(s, s.y / case2_psd(s.f), hi_band)
    assert level == pytest.approx(1.0, abs=K_SIGMA * sigma)
    assert case2_series.procinfo["max_error"] < 1e-3
    assert case2_series.yunits == lt.parse_unit("m")


@pytest.mark.statistical(seed=21)
def test_case2_no_transient(stat_seed):
    case2_series = _cached("case2", stat_seed)
    n = len(case2_series) // 10
    y = case2_series.y
    a = lpsd(lt.TimeSeries(y[:n], fs=FS))
    b = lpsd(lt.TimeSeries(y[-n:], fs=FS))
    band = (a.f >= 1e-3) & (a.f <= 4.0)
    r = a.y / b.y
    # each bin: the ratio of two independent estimates is F(ν, ν)
    nu = lt.getdof(a).y
    lo, hi = f_ratio_band(nu[band], band.sum())
    assert np.all((r[band] > lo) & (r[band] < hi))
    # per decade: the mean log-ratio is 0 within 5σ, σ² of a bin's log-ratio 4/ν, bins bounded
    # by Cauchy–Schwarz where their spectral windows overlap
    for lo_f in (1e-3, 1e-2, 1e-1, 1.0):
        d = np.flatnonzero(band & (a.f >= lo_f) & (a.f < lo_f * 10))
        sm = lpsd_linear_sigma(a, d, 1 / d.size, np.sqrt(4 / nu[d]))
        assert abs(np.mean(np.log(r[d]))) < K_SIGMA * sm, (lo_f, np.mean(np.log(r[d])), sm)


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


def coarse(f, lo=1e-3, hi=4.0, per_decade=4):
    edges = np.logspace(np.log10(lo), np.log10(hi), int(per_decade * np.log10(hi / lo)) + 1)
    return [(f >= a) & (f < b) for a, b in itertools.pairwise(edges)]


def case3_matrix(f):
    s11, s22, msc, phase = case3_model(f)
    c12 = np.sqrt(msc * s11 * s22) * np.exp(1j * phase)
    M = np.empty((f.size, 2, 2), dtype=complex)
    M[:, 0, 0], M[:, 1, 1], M[:, 0, 1], M[:, 1, 0] = s11, s22, np.conj(c12), c12
    return M


@pytest.mark.statistical(seed=31)
def test_case3_autos_coherence_phase(stat_seed):
    x1, x2 = _cached("case3", stat_seed)
    r1, r2 = (lt.TimeSeries(r, fs=FS) for r in fd_synthesis(case3_matrix, len(x1), stat_seed + 10_000))
    est = {}
    for key, (a, b) in (("gen", (x1, x2)), ("ref", (r1, r2))):
        est[key] = (lpsd(a), lpsd(b), a.lcpsd(b, jdes=100), a.lcohere(b, jdes=100))
    s1, _s2, c, coh = est["gen"]
    _m11, _m22, msc, _phase = case3_model(s1.f)
    band = (s1.f >= 1e-3) & (s1.f <= 4.0)
    for i in (0, 1):
        level, sigma = weighted_level(s1, est["gen"][i].y / est["ref"][i].y, band)
        assert level == pytest.approx(1.0, abs=K_SIGMA * np.sqrt(2) * sigma)
    # coherence and phase: generated and reference estimates differ by √2 σ of one
    n = lt.getdof(s1).y / 2
    var = 2 * msc * (1 - msc) ** 2 / n + (1 - msc) ** 2 / n**2
    var_phi = (1 - msc) / (2 * n * msc)
    dphi = np.angle(c.y * np.conj(est["ref"][2].y))
    for sel in coarse(s1.f):
        idx = np.flatnonzero(sel)
        m = idx.size
        assert m >= 2
        sm = lpsd_linear_sigma(s1, idx, 1 / m, np.sqrt(2 * var[idx]))
        d = np.mean(coh.y[idx] - est["ref"][3].y[idx])
        assert abs(d) < K_SIGMA * sm, (s1.f[idx][0], d, sm)
        sp = lpsd_linear_sigma(s1, idx, 1 / m, np.sqrt(2 * var_phi[idx]))
        assert abs(np.mean(dphi[idx])) < K_SIGMA * sp, (s1.f[idx][0], np.mean(dphi[idx]), sp)
    # the model's coherence itself where the spectra are shallow (above 10 mHz the bias is (1-γ²)²/n)
    hi = np.flatnonzero((s1.f >= 1e-2) & (s1.f <= 0.3))
    sm = lpsd_linear_sigma(s1, hi, 1 / hi.size, np.sqrt(var[hi]))
    assert abs(np.mean(coh.y[hi] - (msc[hi] + (1 - msc[hi]) ** 2 / n[hi]))) < K_SIGMA * sm


# -- case 4: whitening of case 2 ------------------------------------------------------------------------

def decade_means(w):
    s = lpsd(w)
    level = s.y * FS / 2  # unit-variance white noise has PSD 2/fs
    means = {}
    for lo in (1e-3, 1e-2, 1e-1, 1.0):
        sel = (s.f >= lo) & (s.f < min(10 * lo, 4.0))
        means[lo] = level[sel].mean()
    return s, level, means


@pytest.mark.statistical(seed=21)
def test_case4_whiten_with_true_model(stat_seed):
    w = _cached("case2", stat_seed).whiten1d(CASE2)
    assert w.yunits == lt.parse_unit("")
    s = lpsd(w)
    level = s.y * FS / 2  # unit-variance white noise has PSD 2/fs
    sig = sigma_rel(s)
    # each decade's mean level against the mean above 0.1 Hz (the overall scale cancels); the
    # σ of each mean is bounded by Cauchy–Schwarz over overlapping bins, of the difference by
    # the sum of the two
    ref = np.flatnonzero(s.f > 0.1)
    ref_level = level[ref].mean()
    ref_sigma = lpsd_linear_sigma(s, ref, 1 / ref.size, sig[ref])
    for lo in (1e-3, 1e-2, 1e-1, 1.0):
        sel = np.flatnonzero((s.f >= lo) & (s.f < min(10 * lo, 4.0)))
        sm = lpsd_linear_sigma(s, sel, 1 / sel.size, sig[sel])
        assert abs(level[sel].mean() - ref_level) < K_SIGMA * (sm + ref_sigma), (lo, level[sel].mean())
    band = np.flatnonzero((s.f >= 1e-3) & (s.f <= 4.0))
    lo_b, hi_b = chi2_ratio_band(lt.getdof(s).y[band], band.size)
    assert np.all((level[band] > lo_b) & (level[band] < hi_b))
    # the slope of log10(level) against log10(f): a linear combination of the bins' logs (σ of
    # each √(2/ν)/ln 10), bounded as above
    x = np.log10(s.f[band])
    coeffs = (x - x.mean()) / np.sum((x - x.mean()) ** 2)
    slope = np.polyfit(x, np.log10(level[band]), 1)[0]
    assert abs(slope) < K_SIGMA * lpsd_linear_sigma(s, band, coeffs, sig[band] / np.log(10)), slope


@pytest.mark.statistical(seed=21)
def test_case4_whiten_with_estimated_model(stat_seed):
    w = _cached("case2", stat_seed).whiten1d()
    assert "model_order" in w.procinfo
    s, level, means = decade_means(w)
    ref = level[s.f > 0.1].mean()
    # not a sampling tolerance: the model is fitted to the data, and its error (a few per cent
    # per decade at the fitted order) dominates the decade means' scatter (≤ 1.5 % at 5σ);
    # checked over many seeds by --stat-seeds
    for lo, v in means.items():
        assert abs(v / ref - 1) < 0.15, (lo, v, ref)


# -- case 5: whiten2d of case 3 ------------------------------------------------------------------------

@pytest.mark.statistical(seed=31)
def test_case5_whiten2d(stat_seed):
    p11, c12, p22 = case3_models()
    w1, w2 = lt.whiten2d(*_cached("case3", stat_seed), p11, c12, p22)
    for w in (w1, w2):
        s = lpsd(w)
        band = np.flatnonzero((s.f >= 1e-3) & (s.f <= 4.0))
        sm = lpsd_linear_sigma(s, band, 1 / band.size, sigma_rel(s)[band])
        assert abs(np.mean(s.y[band] * FS / 2) - 1) < K_SIGMA * sm
    coh = w1.lcohere(w2, jdes=100)
    band = np.flatnonzero((coh.f >= 1e-3) & (coh.f <= 4.0))
    # zero coherence: γ̂² from n = ν/2 equivalent averages has mean ≈ 1/n and σ ≈ 1/n
    n = lt.getdof(s).y[band] / 2
    sm = lpsd_linear_sigma(s, band, 1 / band.size, 1 / n)
    assert abs(np.mean(coh.y[band]) - np.mean(1 / n)) < K_SIGMA * sm


# -- case 6: SSM simulation with a coloured force noise ------------------------------------------------------

@pytest.mark.statistical(seed=61)
def test_case6_simulate_coloured_force(stat_seed):
    m = lt.ssm_model("HARMONIC_OSC_1D").discretize(0.1, method="zoh")
    force = lt.PZModel(gain=1e-3, poles=[0.01, 1.0], zeros=[0.1], ounits="N")
    port, pos = "COMMAND.Force", "HARMONIC_OSC_1D.position"
    out = m.simulate(noise_psd={port: force}, nsecs=1e5, outputs=[pos], seed=stat_seed)
    y = out[pos]
    s = lpsd(y)
    pred = m.psd(noise_psd={port: force}, outputs=[pos], f=s.f)[pos]
    # where the position PSD is shallow, directly against the bode-predicted PSD
    low = (s.f >= 1e-3) & (s.f <= 0.1)
    level, sigma = weighted_level(s, s.y / pred.y, low)
    assert level == pytest.approx(1.0, abs=K_SIGMA * sigma)
    # over the whole band against the same simulation driven by an exact synthesis of the force
    # noise (the coarse LPSD bins read a steep f^-4 spectrum high, the same for both)
    fref = fd_synthesis(lambda f: (np.abs(force.resp(np.maximum(f, 1e-12)).y) ** 2)[:, None, None],
                        len(y), stat_seed + 10_000)[0]
    ref = m.simulate({port: lt.TimeSeries(fref, fs=FS, yunits="N")}, outputs=[pos])[pos]
    r = lpsd(ref)
    band = (s.f >= 1e-3) & (s.f <= 4.0)
    level, sigma = weighted_level(s, s.y / r.y, band)
    assert level == pytest.approx(1.0, abs=K_SIGMA * np.sqrt(2) * sigma)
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
