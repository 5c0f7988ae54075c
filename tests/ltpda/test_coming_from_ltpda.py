"""One test per row of docs/ltpda.md ("Coming from LTPDA").

Each test writes LTPDA's rule from its definition (LTPDA 3.0.13 / 3.2 source, see
docs/references.md), computes pyltpda's, and shows the option that reproduces LTPDA where
one exists.
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest
import scipy.interpolate as si
import scipy.signal as ss

import pyltpda as lt
from pyltpda.errors import ParameterError
from pyltpda.spectral.welch import plan_welch

FS = 10.0


def mround(x):
    """MATLAB's round: half away from zero."""
    return math.floor(abs(x) + 0.5) * (1 if x >= 0 else -1)


def ltpda_nfft(n, navs, olap):
    """LTPDA process_spectral_options: round, then decrement while fix(...) < navs."""
    if navs <= 1:
        return n
    xi = olap / 100
    L = mround(n / (navs * (1 - xi) + xi))
    while (n - mround(L * xi)) // (L - mround(L * xi)) < navs:
        L -= 1
    return L


@pytest.fixture(scope="module")
def pair():
    a = lt.TimeSeries.randn(fs=FS, nsecs=400, seed=11, yunits="m")
    b = a.filter(lt.MIIR.lowpass(order=2, fc=1.0, fs=FS)) + lt.TimeSeries.randn(fs=FS, nsecs=400, seed=12,
                                                                               yunits="m") * 0.3
    return a, b


# -- spectra ------------------------------------------------------------------------------------

def test_nfft_from_navs_is_ltpdas_rule():
    assert plan_welch(2000, nfft=None, navs=3, win="BH92", olap=None)[1] == 1192 == ltpda_nfft(2000, 3, 66.1)
    differ = 0
    for n in range(500, 3400, 100):
        for navs in range(2, 12):
            for win, ov in (("BH92", 66.1), ("Hanning", 50.0)):
                ours = plan_welch(n, nfft=None, navs=navs, win=win, olap=None)[1]
                assert ours == ltpda_nfft(n, navs, ov), (n, navs, win)
                differ += ours != math.floor(n / (navs * (1 - ov / 100) + ov / 100))
    assert differ > 0  # the old floor rule really differed somewhere


def test_overlap_samples_round_half_up():
    for nfft in (101, 255, 1001):
        s = plan_welch(5000, nfft=nfft, navs=None, win="Hanning", olap=50.0)
        assert s[2] == mround(50.0 * nfft / 100)  # 50.5 -> 51, where Python's round gives 50


def test_drop_window_bins_option_reproduces_ltpda(pair):
    a, _ = pair
    full = a.psd(navs=8)
    dropped = a.psd(navs=8, drop_window_bins=True)
    skip = 4  # LTPDA's specwin skip for BH92
    np.testing.assert_array_equal(dropped.y, full.y[skip:])
    np.testing.assert_array_equal(dropped.f, full.f[skip:])
    assert dropped.f[0] == skip * FS / full.procinfo["nfft"] and dropped.procinfo["dropped_bins"] == 4
    assert full.f[0] == 0.0 and lt.Window("BH92", 8).skip == 4
    h = a.psd(navs=8, win="Hanning", drop_window_bins=True)
    assert h.f[0] == 0.0 and lt.Window("Hanning", 8).skip == 0
    for op in (a.cpsd, a.tfe, a.cohere):
        assert len(op(a, navs=8, drop_window_bins=True)) == len(full) - 4


def welch_products(x, y, nfft, win="BH92"):
    """Segment DFTs as LTPDA's wosa: mean removed, window, fft; returns X, Y (segments × bins)."""
    w = lt.Window(win, nfft).values
    nov = mround(lt.Window(win, 8).rov * nfft / 100)
    step = nfft - nov
    starts = range(0, len(x) - nfft + 1, step)
    X = np.array([np.fft.rfft((x[s:s + nfft] - x[s:s + nfft].mean()) * w) for s in starts])
    Y = np.array([np.fft.rfft((y[s:s + nfft] - y[s:s + nfft].mean()) * w) for s in starts])
    return X, Y, w


def test_cross_spectrum_convention_and_tfe(pair):
    a, b = pair
    X, Y, w = welch_products(a.y, b.y, 256)
    scale = np.full(X.shape[1], 2.0 / (FS * np.sum(w * w)))
    scale[0] /= 2
    scale[-1] /= 2
    ltpda_cpsd = np.mean(X * np.conj(Y), axis=0) * scale      # wosa_periodogram: X .* conj(Y)
    ours = a.cpsd(b, nfft=256)
    np.testing.assert_allclose(ours.y, np.conj(ltpda_cpsd), rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(a.cpsd(b, nfft=256, convention="ltpda").y, ltpda_cpsd, rtol=1e-10, atol=1e-14)
    # tfe: LTPDA's tfePeriodogram uses Sxy = Y .* conj(X): the same as ours
    ltpda_tfe = np.mean(np.conj(X) * Y, axis=0) / np.mean(np.abs(X) ** 2, axis=0)
    np.testing.assert_allclose(a.tfe(b, nfft=256).y, ltpda_tfe, rtol=1e-9)


def test_lcohere_convention(pair):
    a, b = pair
    c = a.lcohere(b, jdes=20, type="C")
    cl = a.lcohere(b, jdes=20, type="C", convention="ltpda")
    np.testing.assert_allclose(cl.y, np.conj(c.y), rtol=1e-12)
    # LTPDA's mltfe: DFT coefficients w·exp(+2πi m n/L): XY = <X·conj(Y)> in the usual sign
    j = 10
    L, m, D, K = (c.procinfo[k][j] for k in ("L", "m", "D", "K"))
    L, K = int(L), int(K)
    w = lt.Window("BH92", L).values
    e = np.exp(-2j * np.pi * m * np.arange(L) / L)
    starts = [round(k * D) for k in range(K)]
    Xs = np.array([np.sum(w * (a.y[s:s + L] - a.y[s:s + L].mean()) * e) for s in starts])
    Ys = np.array([np.sum(w * (b.y[s:s + L] - b.y[s:s + L].mean()) * e) for s in starts])
    ltpda = np.mean(Xs * np.conj(Ys)) / np.sqrt(np.mean(abs(Xs) ** 2) * np.mean(abs(Ys) ** 2))
    assert cl.y[j] == pytest.approx(ltpda, rel=1e-8)


def test_cohere_default_type_and_complex_option(pair):
    a, b = pair
    X, Y, _ = welch_products(a.y, b.y, 256)
    sxy = np.mean(np.conj(X) * Y, axis=0)
    ltpda_c = sxy / np.sqrt(np.mean(abs(X) ** 2, 0) * np.mean(abs(Y) ** 2, 0))  # LTPDA default "C"
    np.testing.assert_allclose(a.cohere(b, nfft=256, type="C").y, ltpda_c, rtol=1e-9)
    np.testing.assert_allclose(a.cohere(b, nfft=256).y, np.abs(ltpda_c) ** 2, rtol=1e-9)


def test_tfe_uncertainty_formula(pair):
    a, b = pair
    t = a.tfe(b, nfft=256)
    n = t.navs
    pxx, pyy = a.psd(nfft=256).y, b.psd(nfft=256).y
    g2 = a.cohere(b, nfft=256).y
    ltpda = np.sqrt(n / (n - 1) ** 2 * pyy / pxx * (1 - g2))   # wosa 'tfe'
    k = slice(1, -1)
    np.testing.assert_allclose(t.dy[k] * math.sqrt(2) * n / (n - 1), ltpda[k], rtol=1e-8)


def test_asd_and_ps_uncertainties_have_the_estimates_units(pair):
    a, _ = pair
    for factor in (1.0, 10.0):
        x = a * factor
        p = x.psd(nfft=256)
        var = p.dy ** 2                                        # variance of the mean PSD
        n = p.navs
        ltpda_asd = np.sqrt(var / n / (2 * np.sqrt(p.y)))      # wosa + welchscale 'asd'
        ours = x.asd(nfft=256)
        np.testing.assert_allclose(ours.dy[1:-1], p.dy[1:-1] / (2 * np.sqrt(p.y[1:-1])), rtol=1e-10)
        if factor == 1.0:
            base_ltpda, base_ours = ltpda_asd[5], ours.dy[5]
    # scaling the data by 10 scales an uncertainty in the ASD's units by 10; LTPDA's by 10^1.5
    assert ltpda_asd[5] / base_ltpda == pytest.approx(10 ** 1.5, rel=1e-9)
    assert ours.dy[5] / base_ours == pytest.approx(10.0, rel=1e-9)
    ps = a.psd(nfft=256, scale="PS")
    p = a.psd(nfft=256)
    enbw = p.enbw
    np.testing.assert_allclose(ps.dy, p.dy * enbw, rtol=1e-10)  # LTPDA: sqrt(var·enbw)


def test_single_segment_has_the_estimate_as_uncertainty(pair):
    a, _ = pair
    s = a.psd()                     # LTPDA's default: one segment, and no dy at all
    assert s.navs == 1
    np.testing.assert_array_equal(s.dy, s.y)


def test_psdconf_dof_rounding(pair):
    a, _ = pair
    s = a.psd(nfft=400)
    nfft, navs, olap = 400, s.navs, s.procinfo["olap"] / 100
    w = lt.Window("BH92", nfft).values
    w = w / np.sqrt(np.sum(w * w))
    Ntot = math.ceil(navs * (nfft - olap * nfft) + olap * nfft)    # LTPDA psdconf
    shift = math.floor((Ntot - nfft) / (navs - 1))
    sm = sum((1 - m / navs) * abs(np.dot(w[: nfft - m * shift], w[m * shift:])) ** 2
             for m in range(1, navs) if m * shift < nfft)
    ltpda_dof = round(2 * navs / (1 + 2 * sm))
    dof = s.getdof().y
    assert round(dof[5]) == ltpda_dof and dof[5] != ltpda_dof
    assert dof[0] == pytest.approx(dof[5] / 2)  # DC: half; LTPDA uses one value everywhere
    # the option: LTPDA's bounds y·ν/χ²_ν(1 − α/2), y·ν/χ²_ν(α/2) with the one rounded ν
    import scipy.stats

    lo, hi = s.psdconf(conf=95, dof="ltpda")
    c = ltpda_dof / scipy.stats.chi2.ppf([0.975, 0.025], ltpda_dof)
    np.testing.assert_allclose(lo.y, s.y * c[0], rtol=1e-12)
    np.testing.assert_allclose(hi.y, s.y * c[1], rtol=1e-12)
    lo_exact, _ = s.psdconf(conf=95)
    assert abs(lo_exact.y[5] / lo.y[5] - 1) > 1e-6


def test_lpsd_plan_and_ltpda_core_first_segment(pair):
    a, _ = pair
    paper, ltp = a.lpsd(jdes=40), a.lpsd(jdes=40, plan="ltpda")
    assert ltp.f[0] == pytest.approx(FS / len(a)) and paper.f[0] != ltp.f[0]
    j = 5
    L, m = int(ltp.procinfo["L"][j]), ltp.procinfo["m"][j]
    ov = ltp.procinfo["olap"] / 100
    navg = mround((len(a) - L) / ((1 - ov) * L) + 1)           # ltpda_dft.c
    shift = max(1.0, (len(a) - L) / (navg - 1)) if navg > 1 else 1.0
    w = lt.Window("BH92", L).values
    e = np.exp(-2j * np.pi * m * np.arange(L) / L)
    p = []
    start = 0.0
    for _ in range(navg):
        i = mround(start)
        start += shift
        seg = a.y[i:i + L] - a.y[i:i + L].mean()
        p.append(abs(np.sum(w * seg * e)) ** 2)
    norm = 2 / (FS * np.sum(w * w))
    assert navg > 1 and ltp.y[j] == pytest.approx(norm * np.mean(p), rel=1e-9)  # the m-file core
    compiled = norm * np.mean(p[1:])   # Welford with /ii: segment 0 replaced by segment 1
    assert abs(compiled / ltp.y[j] - 1) > 1e-6


def test_window_flatness_matches_the_reference_table():
    from _shared import shared_file

    rows = list(csv.DictReader(shared_file("reference/windows.csv").read_text().splitlines()))
    for r in rows:
        w = lt.Window(r["name"], 1000)
        assert w.flatness == pytest.approx(float(r["flatness_db"]), abs=6e-5), r["name"]


# -- filters ------------------------------------------------------------------------------------

def test_iir_sections_of_complex_roots():
    f0, q, fs = 2.0, 5.0, 100.0
    w0 = 2 * np.pi * f0
    k = (q * w0**2 + 4 * q * fs**2 + 2 * w0 * fs) / (q * w0**2)   # LTPDA cp2iir
    num = np.array([1, -2, -1]) / k * -2
    den = [1, (2 * w0**2 - 8 * fs**2) / (k * w0**2), (q * w0**2 + 4 * q * fs**2 - 2 * w0 * fs) / (k * q * w0**2)]
    np.testing.assert_allclose(np.sort(np.roots(num).real), [1 - math.sqrt(2), 1 + math.sqrt(2)])
    # cz2iir's denominator is [1, -2, -1]: a pole at z = 1 + √2, outside the unit circle
    assert max(abs(np.roots([1, -2, -1]))) > 1
    ours = lt.MIIR.from_model(lt.PZModel(poles=[(f0, q)]), fs=fs)
    b, _a = ss.sos2tf(ours.sos)
    np.testing.assert_allclose(np.roots(b), [-1, -1], atol=1e-6)  # bilinear: double zero at z = −1
    assert abs(np.polyval(num, 1) / np.polyval(den, 1) - 1) < 1e-12  # both have DC gain 1


def test_band_filters_chebyshev_option():
    f = lt.MIIR.bandpass(order=3, fc=(1.0, 2.0), fs=20.0, type="cheby1", ripple=0.5)
    sos = ss.cheby1(3, 0.5, [1.0, 2.0], btype="bandpass", fs=20.0, output="sos")  # LTPDA's design
    fr = np.linspace(0.1, 9.9, 50)
    np.testing.assert_allclose(np.abs(f.resp(fr).y), np.abs(ss.sosfreqz(sos, fr, fs=20.0)[1]), rtol=1e-9,
                               atol=1e-12)
    assert lt.MIIR.bandpass(order=3, fc=(1.0, 2.0), fs=20.0).resp([1.5]).y[0] != f.resp([1.5]).y[0]


# -- preprocessing ------------------------------------------------------------------------------

def test_split_end_conventions():
    ts = lt.TimeSeries.from_expression("t", fs=2, nsecs=30)
    nsecs = 30.0
    x = ts.x
    for times, lo, hi in (([10, 0], 10, x[-1] + 0.5), ([10, -5], 10, nsecs - 5), ([10, None], 10, np.inf)):
        idx = (x >= lo) & (x < hi)                             # LTPDA split_x_axis
        np.testing.assert_array_equal(ts.split(times=times)[0].y, ts.y[idx])
    with pytest.raises(ParameterError, match="end before its start"):
        ts.split(times=[10, 5])


def test_timeaverage_mapping_and_placement():
    ts = lt.TimeSeries.from_expression("t**2", fs=4, nsecs=100)
    start, settling, duration, decay, reps = 2.0, 3.0, 10.0, 5.0, 4
    x, y = ts.x, ts.y
    wins = [(start + settling * k + (duration + decay) * (k - 1),
             start + settling * k + duration * k + decay * (k - 1)) for k in range(1, reps + 1)]
    lx = [x[(x >= a) & (x < b)].mean() for a, b in wins]      # LTPDA: xfunction = mean
    ly = [y[(x >= a) & (x < b)].mean() for a, b in wins]
    ours = ts.timeaverage(start=start, duration=settling + duration, skip=settling,
                          period=settling + duration + decay, repetitions=reps, placement="mean")
    np.testing.assert_allclose(ours.y, ly, rtol=1e-12)
    np.testing.assert_allclose(ours.x, lx, rtol=1e-12)
    centre = ts.timeaverage(start=start, duration=settling + duration, skip=settling,
                            period=settling + duration + decay, repetitions=reps)
    np.testing.assert_allclose(centre.x, [(a + b) / 2 for a, b in wins])


def test_second_derivatives_3point():
    ts = lt.TimeSeries.from_expression("sin(2*pi*0.7*t)", fs=10, nsecs=10)
    y, T = ts.y, 0.1
    first = (y[2:] - y[:-2]) / (2 * T)                         # LTPDA diff3p_core (interior)
    ltpda = (first[2:] - first[:-2]) / (2 * T)                 # applied twice
    ours = ts.diff(order=2, method="3point").y
    np.testing.assert_allclose(ours, (y[2:] - 2 * y[1:-1] + y[:-2]) / T**2, rtol=1e-12)
    np.testing.assert_allclose(ts.diff(order=1).diff(order=1).y, ltpda, rtol=1e-12)
    assert np.max(np.abs(ours[1:-1] - ltpda)) > 1e-3


@pytest.mark.parametrize("order, m, coeffs", [
    (0, -3 / 35, lambda m: [m, -4 * m, 1 + 6 * m, -4 * m, m]),
    (1, -1 / 5, lambda m: [m, -(0.5 + 2 * m), 0, 0.5 + 2 * m, -m]),
    (2, 2 / 7, lambda m: [m, 1 - 4 * m, 6 * m - 2, 1 - 4 * m, m]),
])
def test_fps_orders_and_default_coefficients(order, m, coeffs):
    y = np.random.default_rng(5).normal(size=40)
    ts = lt.TimeSeries(y, fs=10.0)
    T = 0.1
    for coeff, kw in ((m, {}), (2 / 7, {"m": 2 / 7})):        # our default; LTPDA's default 2/7
        c = coeffs(coeff)
        ltpda = sum(c[i] * y[i:len(y) - 4 + i] for i in range(5)) / T**order   # fpsder
        np.testing.assert_allclose(ts.diff(order=order, method="fps", **kw).y, ltpda, rtol=1e-12, atol=1e-12)


def test_uneven_three_point_first_derivative():
    x = np.cumsum(np.random.default_rng(2).uniform(0.5, 1.5, 30))
    xy = lt.XYData(x**2, x=x)
    ltpda = (x[2:] ** 2 - x[:-2] ** 2) / (x[2:] - x[:-2])      # diff3p_core on uneven x
    ours = xy.diff(order=1, method="3point").y
    np.testing.assert_allclose(ours, 2 * x[1:-1], rtol=1e-10)  # exact for a parabola
    assert np.max(np.abs(ltpda - 2 * x[1:-1])) > 1e-3
    assert len(ours) == len(x) - 2                             # LTPDA keeps the length (edges)


def test_heterodyne_quadrature_sign():
    amp, phi, f0 = 2.0, 0.7, 1.0
    ts = lt.TimeSeries.from_expression(f"{amp}*cos(2*pi*{f0}*t + {phi})", fs=20, nsecs=200)
    i, q = ts.heterodyne(f0, bandwidth=0.1, output="iq")
    mid = len(i) // 2
    # LTPDA quad='sin': y·2·sin(2πf0 t), low-passed: −A sin φ; quad='cos': A cos φ
    mixed = ts.y * 2 * np.sin(2 * np.pi * f0 * ts.x)
    sos = ss.butter(4, 0.05, fs=20, output="sos")
    ltpda_sin = ss.sosfiltfilt(sos, mixed)[mid]
    assert ltpda_sin == pytest.approx(-amp * math.sin(phi), abs=2e-3)
    assert q.y[mid] == pytest.approx(-ltpda_sin, abs=2e-3) and i.y[mid] == pytest.approx(amp * math.cos(phi),
                                                                                          abs=2e-3)


def test_spikecleaning_cutoff():
    y = np.random.default_rng(4).normal(size=2000)
    y[700] += 40.0
    ts = lt.TimeSeries(y, fs=50.0)
    default = ts.spikecleaning(seed=1)
    np.testing.assert_array_equal(default.y, ts.spikecleaning(fc=0.025 * 50.0, seed=1).y)
    ltpda_like = ts.spikecleaning(fc=0.025, seed=1)           # LTPDA: fc = 0.025 Hz at any rate
    assert 700 in default.procinfo["spikes"] and 700 in ltpda_like.procinfo["spikes"]


def test_interp_default_and_ltpda_option():
    x = np.array([0.0, 1.0, 2.5, 3.0, 4.5])
    ts = lt.TimeSeries(np.sin(x), x=x)
    new = np.array([0.5, 2.0, 5.0])
    # LTPDA: interp1(x, y, v, 'spline', 'extrap') — a not-a-knot cubic spline, extrapolated
    ltpda = si.make_interp_spline(x, np.sin(x), k=3)(new)
    np.testing.assert_allclose(ts.interp(x=new, method="spline", extrapolate=True).y, ltpda, rtol=1e-10)
    np.testing.assert_allclose(ts.interp(x=new[:2]).y, np.interp(new[:2], x, np.sin(x)))
    with pytest.raises(ParameterError):
        ts.interp(x=new)                                       # 5.0 lies beyond the data


# -- state space and fitting --------------------------------------------------------------------

def test_ssm_noise_on_continuous_model():
    m = lt.SSM(A=[[0.0, 1.0], [-4.0, -0.4]], B=[[0.0], [1.0]], C=[[1.0, 0.0]],
               inputs=[lt.Block("F", [("f", "N")])], states=[lt.Block("TM", [("x", "m"), ("v", "m s^-1")])],
               outputs=[lt.Block("POS", [("x", "m")])])
    with pytest.raises(ParameterError, match="continuous"):
        m.simulate(noise={"F.f": 1.0}, nsamples=10, seed=1)
    d = m.discretize(1.0)                                      # LTPDA's implicit 1 s timestep
    out = d.simulate(noise={"F.f": 1.0}, nsamples=10, seed=1)
    assert len(next(iter(out.values()))) == 10


def test_vector_fitting_tolerance_is_relative_rms():
    true = lt.PZModel(gain=3.0, poles=[(1.0, 4.0), 10.0], zeros=[3.0])
    meas = true.resp(np.logspace(-1, 2, 200))
    fit = lt.sdomain_fit(meas, min_order=2, max_order=6, fittol=1e-6)
    r = fit.resp(meas.f).y
    rel_rms = np.sqrt(np.mean(np.abs(r - meas.y) ** 2 / np.abs(meas.y) ** 2))
    log_res = np.mean(np.abs(np.log10(np.abs(r)) - np.log10(np.abs(meas.y))))  # LTPDA-style measure
    assert rel_rms < 1e-6 and log_res < 1e-6
