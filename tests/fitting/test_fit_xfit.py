"""Nonlinear fits: xfit (expressions, registered functions, state-space responses) and fit_psd
(maximum likelihood of averaged periodograms), with Monte-Carlo checks of the uncertainties."""

import numpy as np
import pytest
from scipy import special

import pyltpda as lt
from _stats import K_SIGMA
from pyltpda.errors import ParameterError, ParameterTypeError
from pyltpda.fitting import _nonlinear as nl
from pyltpda.fitting._models import ExpressionModel
from pyltpda.fitting.xfit import fit_curve, fit_spectrum
from pyltpda.testing import assert_rebuilds

DAMPED = "A*exp(-t/tau)*sin(2*pi*f0*t + phi)"
TRUTH = {"A": 1.5, "tau": 6.0, "f0": 0.7, "phi": 0.3}


def _damped(t):
    return TRUTH["A"] * np.exp(-t / TRUTH["tau"]) * np.sin(2 * np.pi * TRUTH["f0"] * t + TRUTH["phi"])


@pytest.mark.statistical(seed=2024)
def test_xfit_damped_sine_monte_carlo(stat_seed):
    # Reference case 2: K noise realisations.  The fitting issue's tolerances: σ from the Jacobian
    # within 10 % of the Monte-Carlo spread, pull mean within ±0.12 and std within 1 ± 0.1.  The
    # statistics' own standard errors: the spread's relative 1/√(2(K−1)), the pull mean's 1/√K and
    # the pull std's 1/√(2K); K = 1800 puts their 5σ bands (0.083, 0.118, 0.083) inside the issue's.
    K = 1800
    fs, sigma = 10.0, 0.1
    t = np.arange(0, 20, 1 / fs)
    rng = np.random.default_rng(stat_seed)
    cm = ExpressionModel(DAMPED, "t", list(TRUTH))
    x0 = np.array([1.4, 6.5, 0.69, 0.25])
    lo, hi = nl.bounds_arrays(None, cm.names)   # unbounded: Levenberg–Marquardt
    est, sig = [], []
    w = np.full(t.size, 1 / sigma)
    for _ in range(K):
        y = _damped(t) + rng.normal(0, sigma, t.size)
        theta, J, _r, _res = fit_curve(cm, t, y, w, False, x0, lo, hi)
        est.append(theta)
        sig.append(np.sqrt(np.diag(nl.covariance(J.T @ J, cm.names))))
    est, sig = np.array(est), np.array(sig)
    truth = np.array(list(TRUTH.values()))
    spread = est.std(axis=0, ddof=1)
    tol_spread, tol_mean, tol_std = (K_SIGMA / np.sqrt(2 * (K - 1)), K_SIGMA / np.sqrt(K),
                                     K_SIGMA / np.sqrt(2 * K))
    assert tol_spread <= 0.10 and tol_mean <= 0.12 and tol_std <= 0.10
    assert np.all(np.abs(sig.mean(axis=0) / spread - 1) < tol_spread), sig.mean(axis=0) / spread
    pulls = (est - truth) / sig
    assert np.all(np.abs(pulls.mean(axis=0)) < tol_mean), pulls.mean(axis=0)
    assert np.all(np.abs(pulls.std(axis=0) - 1) < tol_std), pulls.std(axis=0)
    # the recorded operation is the same kernel
    y = _damped(t) + rng.normal(0, sigma, t.size)
    d = lt.TimeSeries(y, fs=fs, yunits="V", dy=np.full(t.size, sigma))
    p = lt.xfit(d, DAMPED, p0=dict(zip(TRUTH, x0, strict=True)), bounds={"tau": (0, None)},
                units={"A": "V", "tau": "s", "f0": "Hz", "phi": "rad"})
    theta, *_ = fit_curve(cm, np.asarray(d.x), y, w, False, x0, *nl.bounds_arrays({"tau": (0, None)},
                                                                                   cm.names))
    assert np.allclose(p.values, theta, rtol=1e-12, atol=0)
    assert p.names == tuple(TRUTH) and p.units[2] == lt.parse_unit("Hz")
    assert p.info["converged"] and p.info["cov"] == "unscaled"
    assert_rebuilds(p)
    fit = p.to_model()
    assert isinstance(fit, lt.TimeSeries) and fit.yunits == lt.parse_unit("V")
    assert len(p.plot().axes) == 2


def test_xfit_list_p0_follows_expression_order_and_scaled_cov():
    x = np.linspace(0, 5, 60)
    rng = np.random.default_rng(1)
    d = lt.XYData(3.0 * x ** 2 - 1.0 + rng.normal(0, 0.5, x.size), x=x)
    p = lt.xfit(d, "c*x**2 + b", p0=[1.0, 0.0])
    assert p.names == ("c", "b")
    lin = d.polyfit(2)   # both unweighted and scaled: a parabola without the linear term is close
    assert p.info["cov"] == "scaled" and lin.info["cov"] == "scaled"
    # against numpy's weighted lstsq of the two-column design, scaled by chi2/dof
    X = np.column_stack([x ** 2, np.ones_like(x)])
    c, res, *_ = np.linalg.lstsq(X, d.y, rcond=None)
    cov = np.linalg.inv(X.T @ X) * res[0] / (x.size - 2)
    assert np.allclose(p.values, c, rtol=1e-7)
    assert np.allclose(p.cov, cov, rtol=1e-5)


def test_registered_fit_function_history_stores_the_name():
    @lt.fitting.fit_function("tests.expdecay", ["A", "tau"], units={"A": "V", "tau": "s"})
    def expdecay(t, A, tau):
        return A * np.exp(-t / tau)

    t = np.arange(0, 10, 0.1)
    d = lt.TimeSeries(2.0 * np.exp(-t / 3.0), fs=10.0, yunits="V")
    p = lt.xfit(d, "tests.expdecay", p0={"A": 1.0, "tau": 1.0})
    assert np.allclose(p.values, [2.0, 3.0], rtol=1e-8)
    assert p.units == (lt.parse_unit("V"), lt.parse_unit("s"))
    assert p.model["kind"] == "function" and p.model["name"] == "tests.expdecay"
    script = p.history.to_script()
    assert "'tests.expdecay'" in script and "def expdecay" not in script
    assert_rebuilds(p)
    with pytest.raises(ParameterError, match="closest: tests.expdecay"):
        lt.xfit(d, "tests.expdecy", p0={"A": 1.0, "tau": 1.0})
    with pytest.raises(ParameterError, match="dotted"):
        lt.fitting.register_fit_function("nodot", expdecay, ["A", "tau"])
    with pytest.raises(ParameterError, match="already registered"):
        lt.fitting.register_fit_function("tests.expdecay", lambda t, A, tau: t, ["A", "tau"])


def test_xfit_transfer_function_of_a_state_space_model():
    m = lt.ssm_model("HARMONIC_OSC_1D", K=0.4, VBETA=0.1)
    f = np.logspace(-2, 0, 80)
    h = m.bode("COMMAND.Force", "HARMONIC_OSC_1D.position", f=f)["COMMAND.Force->HARMONIC_OSC_1D.position"]
    rng = np.random.default_rng(5)
    noisy = lt.FrequencySeries(h.y * (1 + 0.01 * (rng.normal(size=f.size) + 1j * rng.normal(size=f.size))),
                               f=f, yunits=h.yunits, dy=0.01 * np.abs(h.y))
    p = lt.xfit(noisy, m, p0={"K": 0.5, "VBETA": 0.2}, input="COMMAND.Force",
                output="HARMONIC_OSC_1D.position")
    assert np.all(np.abs(p.values - [0.4, 0.1]) < 4 * p.std)
    assert p.units == (lt.parse_unit("kg s^-2"), lt.parse_unit("kg s^-1"))
    fitted = p.to_model()
    assert isinstance(fitted, lt.SSM) and fitted.parameters["K"].value == pytest.approx(p.values[0])
    assert_rebuilds(p)
    # a complex-valued expression in s gives the same estimates
    q = lt.xfit(noisy, "1/(s**2 + VBETA*s + K)", p0={"K": 0.5, "VBETA": 0.2})
    assert np.allclose(q.values, p.values, rtol=1e-6)


def test_xfit_bad_input():
    d = lt.TimeSeries(np.arange(20.0), fs=1.0)
    with pytest.raises(ParameterError, match="'tua' does not appear.*closest: tau"):
        lt.xfit(d, "A*exp(-t/tau)", p0={"A": 1.0, "tua": 1.0})
    with pytest.raises(ParameterError, match="also uses tau"):
        lt.xfit(d, "A*exp(-t/tau)", p0={"A": 1.0})
    with pytest.raises(ParameterError, match=r"p0\['tau'\]=5.0 is outside the bounds \(0.0, 2.0\)"):
        lt.xfit(d, "A*exp(-t/tau)", p0={"A": 1.0, "tau": 5.0}, bounds={"tau": (0, 2)})
    with pytest.raises(ParameterError, match=r"bounds\['tu'\].*closest: tau"):
        lt.xfit(d, "A*exp(-t/tau)", p0={"A": 1.0, "tau": 1.0}, bounds={"tu": (0, 2)})
    with pytest.raises(ParameterError, match="not allowed"):
        lt.xfit(d, "__import__('os').getcwd()", p0=[1.0])
    with pytest.raises(ParameterError, match="degenerate"):
        lt.xfit(d, "a*b*t", p0={"a": 1.0, "b": 1.0})
    with pytest.raises(ParameterError, match="not finite at the start"):
        lt.xfit(d, "log(a)*t", p0={"a": -1.0})
    with pytest.raises(ParameterTypeError, match="FrequencySeries"):
        lt.xfit(d, lt.ssm_model("SMD"), p0={"SMD_W": 1.0}, input="CMD.F", output="SMD.OBS")


# -- fit_psd ----------------------------------------------------------------------------------------

def _synthetic_welch(rng, K, navs, nfft, fs, S_of_f):
    """Periodograms of navs independent segments with exactly the PSD S (rectangular window, no
    overlap): X_k complex Gaussian with E|X_k|² = nfft·fs·S/2, so each averaged bin is S·χ²_ν/ν with
    ν = 2·navs.  Returns (time series (K, navs·nfft), averaged one-sided PSD (K, nfft/2+1))."""
    f = np.arange(nfft // 2 + 1) * fs / nfft
    S = np.zeros_like(f)
    S[1:] = S_of_f(f[1:])
    scale = np.sqrt(nfft * fs * S / 2 / 2)
    X = (rng.normal(size=(K, navs, f.size)) + 1j * rng.normal(size=(K, navs, f.size))) * scale
    X[..., 0] = 0.0
    X[..., -1] = X[..., -1].real * np.sqrt(2)
    x = np.fft.irfft(X, n=nfft, axis=-1)
    P = np.mean(np.abs(np.fft.rfft(x, axis=-1)) ** 2, axis=1) * 2 / (fs * nfft)
    P[:, -1] /= 2
    return x.reshape(K, -1), P, f


@pytest.mark.statistical(seed=77)
def test_fit_psd_is_unbiased_and_least_squares_on_log_is_not(stat_seed):
    # Reference case 3: A² + (B/f)² with navs = 4, 300 realisations: the mean ML estimates equal
    # the truth within 5 standard errors of the mean (from the estimates' spread: 0.7 % for A,
    # 3.3 % for B, whose single estimates scatter by 11 %; the fitting issue's 1 % was 1.5σ for B)
    A, B = 2.0, 0.05
    fs, nfft, navs, K = 1.0, 256, 4, 300
    rng = np.random.default_rng(stat_seed)
    x, P, f = _synthetic_welch(rng, K, navs, nfft, fs, lambda f: A ** 2 + (B / f) ** 2)
    # the synthetic spectra are what pyltpda's Welch estimator gives for these series
    ts = lt.TimeSeries(x[0], fs=fs, yunits="m")
    S0 = ts.psd(nfft=nfft, win="Rectangular", olap=0, order=-1)
    assert S0.navs == navs
    assert np.allclose(S0.y[1:-1], P[0, 1:-1], rtol=1e-10)
    cm = ExpressionModel("A**2 + (B/f)**2", "f", ["A", "B"])
    band = slice(1, nfft // 2)                      # DC and Nyquist (half the dof) left out
    nu = np.full(band.stop - band.start, 2.0 * navs)
    x0 = np.array([1.5, 0.1])
    lo, hi = np.array([0.0, 0.0]), np.array([np.inf, np.inf])
    ml, lsq_log = [], []
    for k in range(K):
        theta, _F, _S, _ = fit_spectrum(cm, f[band], P[k, band], nu, x0, lo, hi)
        ml.append(theta)
        res = nl.least_squares(lambda th, k=k: np.log(cm(f[band], th)) - np.log(P[k, band]), x0, lo, hi)
        lsq_log.append(res.x)
    ml, lsq_log = np.array(ml), np.array(lsq_log)
    se = ml.std(axis=0, ddof=1) / np.sqrt(K)
    assert np.all(np.abs(ml.mean(axis=0) - [A, B]) < K_SIGMA * se), (ml.mean(axis=0), se)
    # least squares on log P̂ is biased: E[log(χ²_8/8)] = ψ(4) − log 4 = −0.130, so S is low by
    # 1 − e^−0.130 = 12 % and A, B (square roots) by ~6 % ("several %")
    expected = np.exp((special.digamma(navs) - np.log(navs)) / 2) - 1
    assert expected == pytest.approx(-0.063, abs=0.002)
    # low by more than 5 standard errors of its mean (B's: 3.3 %), so the bias is not chance
    se_log = lsq_log.std(axis=0, ddof=1) / np.sqrt(K)
    assert np.all(lsq_log.mean(axis=0) - [A, B] < -K_SIGMA * se_log), (lsq_log.mean(axis=0), se_log)
    # the recorded operation gives the kernel's numbers; rebuild and to_model work
    p = lt.fit_psd(S0, "A**2 + (B/f)**2", p0={"A": 1.5, "B": 0.1}, bounds={"A": (0, None), "B": (0, None)},
                   f=(f[1], f[nfft // 2 - 1]))
    theta, F, _S, _ = fit_spectrum(cm, f[band], P[0, band], nu, x0, lo, hi)
    assert np.allclose(p.values, theta, rtol=1e-8)
    assert np.allclose(p.cov, np.linalg.inv(F), rtol=1e-6)
    assert_rebuilds(p)
    assert np.allclose(p.to_model().y, cm(f[band], p.values))


@pytest.mark.statistical(seed=78)
def test_fit_psd_uncertainty_matches_monte_carlo_spread(stat_seed):
    # σ from the Fisher matrix F = Σ (ν/2) ∂S∂S/S² against the spread of 300 ML estimates
    # (relative standard error of the spread 1/√(2·299) = 4.1 %: a 4σ band, 16 %; with two
    # parameters a run fails by chance with probability 1.3e-4).  B = 0.05 dominates the lowest
    # bins enough that its estimate (σ ≈ 10 %) stays far from its bound 0: at B = 0.02 about one
    # realisation in a few hundred fitted B = 0, where the Fisher matrix is singular.
    A, B = 1.0, 0.05
    rng = np.random.default_rng(stat_seed)
    _, P, f = _synthetic_welch(rng, 300, 4, 128, 1.0, lambda f: A ** 2 + (B / f) ** 2)
    cm = ExpressionModel("A**2 + (B/f)**2", "f", ["A", "B"])
    band = slice(1, 64)
    nu = np.full(63, 8.0)
    lo, hi = np.array([0.0, 0.0]), np.array([np.inf, np.inf])
    est, sig = [], []
    for k in range(300):
        theta, F, _S, _ = fit_spectrum(cm, f[band], P[k, band], nu, np.array([A, B]), lo, hi)
        est.append(theta)
        sig.append(np.sqrt(np.diag(np.linalg.inv(F))))
    ratio = np.mean(sig, axis=0) / np.std(est, axis=0, ddof=1)
    assert np.all(np.abs(ratio - 1) < 4 / np.sqrt(2 * 299)), ratio


def test_fit_psd_bad_input():
    n = lt.TimeSeries.randn(fs=1.0, nsecs=512, seed=2)
    S = n.psd(nfft=128)
    with pytest.raises(ParameterError, match="closest: A"):
        lt.fit_psd(S, "A**2", p0={"a": 1.0})
    with pytest.raises(ParameterError, match="positive"):
        lt.fit_psd(S, "A", p0={"A": -1.0})
    with pytest.raises(ParameterError, match="no navs"):
        lt.fit_psd(lt.FrequencySeries(np.ones(5), f=np.arange(1.0, 6.0)), "A", p0=[1.0])
    with pytest.raises(ParameterTypeError, match="FrequencySeries"):
        lt.fit_psd(n, "A", p0=[1.0])
    assert lt.fit_psd(lt.FrequencySeries(np.ones(5), f=np.arange(1.0, 6.0)), "A", p0=[2.0], dof=10).values[0] \
        == pytest.approx(1.0)
