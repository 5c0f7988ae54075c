"""Simulation: kernel vs plain loop, continuation, noise statistics, PSD prediction, bad input."""

import numpy as np
import pytest
from scipy import signal, stats

import pyltpda as lt
from _stats import (
    K_SIGMA,
    chi2_ratio_band,
    independent_lpsd_bins,
    welch_bin_correlation,
    welch_rel_var,
)
from pyltpda.errors import ParameterError, UnitsError, XAxisError
from pyltpda.ssm import _simkernel
from pyltpda.testing import assert_rebuilds, assert_script_replays

POS = "HARMONIC_OSC_1D.position"


def random_stable(n, m, p, seed, density=1.0):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n)) * (rng.random((n, n)) < density)
    np.fill_diagonal(A, rng.standard_normal(n))
    A *= 0.97 / max(np.max(np.abs(np.linalg.eigvals(A))), 1e-3)
    return A, rng.standard_normal((n, m)), rng.standard_normal((p, n)), rng.standard_normal((p, m))


def _states(A, B, U, x0):
    x = np.array(x0)
    out = []
    for k in range(U.shape[0]):
        out.append(x)
        x = A @ x + B @ U[k]
    return out


@pytest.mark.parametrize(("n", "density", "method"), [(20, 1.0, "dense"), (40, 0.08, "csr"), (5, 1.0, "csr"),
                                                    (20, 1.0, "modal"), (30, 0.3, "modal"), (3, 1.0, "auto")])
def test_kernel_equals_plain_numpy_loop(n, density, method):
    A, B, C, D = random_stable(n, 3, 2, seed=n, density=density)
    rng = np.random.default_rng(1)
    U = rng.standard_normal((5000, 3))
    x0 = rng.standard_normal(n)
    Y, X, xf = _simkernel.simulate_arrays(A, B, C, D, U, x0, np.array([0, n - 1]), method=method,
                                          chunk=777)
    Yr, xr = _simkernel.simulate_loop(A, B, C, D, U, x0)
    scale = np.max(np.abs(Yr))
    np.testing.assert_allclose(Y, Yr, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(xf, xr, rtol=0, atol=1e-12 * np.max(np.abs(xr)))
    # the stored states are x[k] (before the update at step k)
    np.testing.assert_allclose(X[0], [x0[0], x0[n - 1]], rtol=1e-12)
    np.testing.assert_allclose(X[1:, 0], np.array([xr_k[0] for xr_k in _states(A, B, U, x0)[1:]]),
                               rtol=0, atol=1e-12 * np.max(np.abs(xr)) * 10)


def model_d(dt=0.1):
    return lt.ssm_model("HARMONIC_OSC_1D").discretize(dt)


def test_split_simulation_equals_one_long_run():
    m = model_d()
    force = lt.TimeSeries.randn(fs=10, nsecs=400, sigma=0.3, seed=5, yunits="N", t0="2016-01-01")
    readout = lt.TimeSeries.randn(fs=10, nsecs=400, sigma=1e-3, seed=6, yunits="m", t0="2016-01-01")
    full = m.simulate({"COMMAND.Force": force, "NOISE.readout": readout}, states=["HARMONIC_OSC_1D"])
    half = 2000
    parts = []
    x0 = None
    for sl in (slice(0, half), slice(half, None)):
        f = lt.TimeSeries(force.y[sl], fs=10, yunits="N")
        r = lt.TimeSeries(readout.y[sl], fs=10, yunits="m")
        out = m.simulate({"COMMAND.Force": f, "NOISE.readout": r}, x0=x0)
        x0 = out[POS].procinfo["final_state"]
        parts.append(out[POS].y)
    joined = np.concatenate(parts)
    np.testing.assert_allclose(joined, full[POS].y, rtol=0, atol=1e-12 * np.max(np.abs(full[POS].y)))
    np.testing.assert_allclose(x0, full[POS].procinfo["final_state"], rtol=1e-12, atol=1e-15)
    assert full[POS].t0 == force.t0
    assert full["HARMONIC_OSC_1D.xdot"].yunits == lt.parse_unit("m s^-1")
    assert tuple(full[POS].procinfo["state_names"]) == ("HARMONIC_OSC_1D.x", "HARMONIC_OSC_1D.xdot")


def test_noise_is_seeded_recorded_and_rebuilds():
    m = model_d()
    a = m.simulate(noise={"COMMAND.Force": 2.0}, nsamples=1000, seed=11)
    b = m.simulate(noise={"COMMAND.Force": 2.0}, nsamples=1000, seed=11)
    c = m.simulate(noise={"COMMAND.Force": 2.0}, nsamples=1000)
    assert np.array_equal(a[POS].y, b[POS].y)
    assert not np.array_equal(a[POS].y, c[POS].y)
    assert_rebuilds(c[POS])
    assert_script_replays(a[POS])


@pytest.mark.statistical(seed=3)
def test_noise_covariance_statistics(stat_seed):
    # static model: outputs = inputs, so the outputs are the generated noise
    m = lt.SSM(D=np.eye(3), timestep=0.5, inputs=[lt.Block("N", [("a", "V"), ("b", "V"), ("c", "V")])],
               outputs=[lt.Block("O", [("a", "V"), ("b", "V"), ("c", "V")])])
    cov = np.array([[2.0, 0.6, 0.0], [0.6, 1.0, -0.3], [0.0, -0.3, 0.5]])
    n = 200_000
    out = m.simulate(noise=["N.a", "N.b", "N.c"], noise_cov=cov, nsamples=n, seed=stat_seed)
    Y = np.column_stack([out[k].y for k in ("O.a", "O.b", "O.c")])
    est = np.cov(Y.T)
    # standard error of a sample covariance: sqrt((C_ii C_jj + C_ij²)/n); 6 distinct entries, each
    # within K_SIGMA·√... after a Bonferroni share (5σ → 5.4σ for six)
    se = np.sqrt((np.outer(np.diag(cov), np.diag(cov)) + cov**2) / n)
    k6 = stats.norm.isf(stats.norm.sf(K_SIGMA) / 6)
    assert np.all(np.abs(est - cov) < k6 * se)
    # one-sided PSD S per port → variance S fs / 2 = 0.25 (fs = 2 Hz), standard error var·√(2/n)
    out2 = m.simulate(noise_psd={"N.a": 0.25}, nsamples=n, seed=stat_seed + 1)
    var = np.var(out2["O.a"].y)
    expect = 0.25 * 2.0 / 2
    assert abs(var - expect) < K_SIGMA * expect * np.sqrt(2 / n)
    np.testing.assert_array_equal(out2["O.b"].y, 0.0)


@pytest.mark.statistical(seed=2024)
def test_simulated_noise_psd_matches_prediction(stat_seed):
    m = model_d(0.1).select(inputs="COMMAND")
    sigma2 = 0.5
    n = 2**18
    out = m.simulate(noise={"COMMAND.Force": sigma2}, nsamples=n, seed=stat_seed)
    nperseg = 2048
    f, pxx = signal.welch(out[POS].y, fs=10.0, window="hann", nperseg=nperseg, detrend=False)
    sel = (f > 5 * 10.0 / nperseg) & (f < 4.5)
    pred = m.psd(noise={"COMMAND.Force": sigma2}, f=f[sel])[POS]
    assert pred.yunits == lt.parse_unit("m^2 Hz^-1")
    ratio = pxx[sel] / pred.y
    # Welch with 50 % overlapped Hann segments: the exact relative variance 2/ν of a bin and the
    # correlation of adjacent bins (the spectrum is smooth on the bin scale)
    w = signal.get_window("hann", nperseg)
    K = (n - nperseg) // (nperseg // 2) + 1
    rel_var = welch_rel_var(w, nperseg // 2, K)
    lo, hi = chi2_ratio_band(2 / rel_var, sel.sum())
    assert np.all((ratio > lo) & (ratio < hi))
    rho = welch_bin_correlation(w, nperseg // 2, K)
    assert abs(np.mean(ratio) - 1) < K_SIGMA * np.sqrt(rel_var * (1 + 2 * rho[1:].sum()) / sel.sum())


def test_psd_continuous_and_cross_spectra():
    m = lt.ssm_model("HARMONIC_OSC_1D")
    f = np.array([0.01, 0.1, 1.0])
    s = 2j * np.pi * f
    H = 1 / (s**2 + s + 1)
    out = m.psd(noise_psd={"COMMAND.Force": 3.0, "NOISE.readout": 0.5}, f=f)
    np.testing.assert_allclose(out[POS].y, 3.0 * np.abs(H) ** 2 + 0.5, rtol=1e-12)
    with pytest.raises(ParameterError, match="continuous model needs noise_psd"):
        m.psd(noise={"COMMAND.Force": 1.0}, f=f)
    two = lt.SSM(D=[[1.0, 0.0], [2.0, 1.0]], inputs=[lt.Block("N", ["a", "b"])],
                 outputs=[lt.Block("O", ["p", "q"])])
    cs = two.psd(noise=["N.a", "N.b"], noise_psd=[[1.0, 0.0], [0.0, 4.0]], f=[1.0], cross=True)
    np.testing.assert_allclose(cs["O.p"].y, [1.0])
    np.testing.assert_allclose(cs["O.q"].y, [4.0 + 4.0])
    np.testing.assert_allclose(cs["O.p,O.q"].y, [2.0 + 0j])


def test_inputs_are_converted_to_port_units_and_outputs_selected():
    m = model_d().select(inputs="COMMAND")
    f_mn = lt.TimeSeries(np.ones(500) * 1000.0, fs=10, yunits="mN")
    f_n = lt.TimeSeries(np.ones(500), fs=10, yunits="N")
    a = m.simulate({"COMMAND.Force": f_mn})[POS]
    b = m.simulate({"COMMAND.Force": f_n})[POS]
    np.testing.assert_allclose(a.y, b.y, rtol=1e-14)
    with pytest.raises(UnitsError, match=r"\[m\] but port COMMAND.Force needs \[N\]"):
        m.simulate({"COMMAND.Force": lt.TimeSeries(np.ones(10), fs=10, yunits="m")})
    only_state = m.simulate(constants={"COMMAND": 1.0}, nsecs=10, outputs=[],
                            states=["HARMONIC_OSC_1D.x"], x0={"HARMONIC_OSC_1D.x": 0.5})
    assert list(only_state) == ["HARMONIC_OSC_1D.x"]
    assert only_state["HARMONIC_OSC_1D.x"].y[0] == 0.5
    assert len(only_state["HARMONIC_OSC_1D.x"]) == 100


def test_simulate_bad_input():
    with pytest.raises(ParameterError, match="discretise it first"):
        lt.ssm_model("HARMONIC_OSC_1D").simulate(nsamples=10)
    m = model_d()
    with pytest.raises(XAxisError, match="fs=5.0 Hz but the model's timestep 0.1 s needs fs=10.0 Hz"):
        m.simulate({"COMMAND.Force": lt.TimeSeries(np.ones(10), fs=5.0, yunits="N")})
    with pytest.raises(ParameterError, match="closest: COMMAND.Force"):
        m.simulate({"COMMAND.Forse": lt.TimeSeries(np.ones(10), fs=10.0, yunits="N")})
    with pytest.raises(XAxisError, match="different lengths"):
        m.simulate({"COMMAND.Force": lt.TimeSeries(np.ones(10), fs=10.0, yunits="N"),
                    "NOISE.readout": lt.TimeSeries(np.ones(11), fs=10.0, yunits="m")})
    with pytest.raises(XAxisError, match="must be simultaneous"):
        m.simulate({"COMMAND.Force": lt.TimeSeries(np.ones(10), fs=10.0, yunits="N"),
                    "NOISE.readout": lt.TimeSeries(np.ones(10), fs=10.0, yunits="m", t0=5.0)})
    with pytest.raises(ParameterError, match="also given as"):
        m.simulate(constants={"COMMAND.Force": 1.0}, noise={"COMMAND.Force": 1.0}, nsamples=10)
    with pytest.raises(ParameterError, match="give input series, nsamples or nsecs"):
        m.simulate()
    with pytest.raises(ParameterError, match="x0 has 3 values"):
        m.simulate(nsamples=10, x0=[0, 0, 0])
    with pytest.raises(ParameterError, match="positive semi-definite"):
        m.simulate(noise=["COMMAND.Force", "NOISE.readout"], noise_cov=[[1, 2], [2, 1]], nsamples=10)


def test_defective_state_matrix_falls_back_and_is_exact():
    # a free mass (double integrator) has a Jordan block: no modal basis; the exact loop is used
    free = lt.SSM(A=[[0.0, 1.0], [0.0, 0.0]], B=[[0.0], [1.0]], C=[[1.0, 0.0]],
                  inputs=[lt.Block("F", [("a", "m s^-2")])], states=[lt.Block("TM", [("x", "m"), ("v", "m s^-1")])],
                  outputs=[lt.Block("X", [("x", "m")])]).discretize(0.5, method="zoh")
    assert _simkernel.real_modal_form(free.A) is None
    out = free.simulate(constants={"F.a": 2.0}, nsamples=101)["X.x"]
    t = np.arange(101) * 0.5
    np.testing.assert_allclose(out.y, 0.5 * 2.0 * t**2, rtol=1e-13, atol=1e-12)
    A, B, C, D = random_stable(8, 2, 2, seed=3)
    big = np.zeros((10, 10))
    big[:8, :8] = A
    big[8:, 8:] = [[1.0, 1.0], [0.0, 1.0]]          # defective block appended
    Bb, Cb = np.vstack([B, np.ones((2, 2))]), np.hstack([C, np.ones((2, 2))])
    U = np.random.default_rng(0).standard_normal((300, 2))
    Y, _, xf = _simkernel.simulate_arrays(big, Bb, Cb, D, U, np.zeros(10), np.zeros(0, dtype=np.int64))
    Yr, xr = _simkernel.simulate_loop(big, Bb, Cb, D, U, np.zeros(10))
    np.testing.assert_allclose(Y, Yr, rtol=1e-12, atol=1e-12 * np.max(np.abs(Yr)))
    np.testing.assert_allclose(xf, xr, rtol=1e-12, atol=1e-12 * np.max(np.abs(xr)))


@pytest.mark.statistical(seed=1)
def test_lpsd_of_simulated_noise_matches_prediction_within_its_error(stat_seed):
    m = model_d(0.1).select(inputs="COMMAND")
    y = m.simulate(noise={"COMMAND.Force": 0.5}, nsamples=2**17, seed=stat_seed)[POS]
    s = y.lpsd()
    # bins with enough averages for a meaningful error bar, below the internal method's Nyquist zero
    sel = (np.asarray(s.navs) >= 20) & (s.f < 4.0)
    pred = m.psd(noise={"COMMAND.Force": 0.5}, f=s.f[sel])[POS]
    assert sel.sum() > 300
    # every bin within the χ²_ν band of its own dof (family-wise 5σ); dy itself is compared
    # exactly with the segment spread in tests/spectral/test_spec_lpsd.py
    nu = s.getdof().y[sel]
    lo, hi = chi2_ratio_band(nu, sel.sum())
    ratio = s.y[sel] / pred.y
    assert np.all((ratio > lo) & (ratio < hi))
    assert np.all(s.dy[sel] > 0)
    # the dof-weighted mean of independent bins: relative variance 2/Σν_j
    keep = independent_lpsd_bins(s, np.flatnonzero(sel))
    idx = np.searchsorted(np.flatnonzero(sel), keep)
    level = np.sum(nu[idx] * ratio[idx]) / nu[idx].sum()
    assert level == pytest.approx(1.0, abs=K_SIGMA * np.sqrt(2 / nu[idx].sum()))


def test_psd_with_coloured_noise_spectrum():
    m = lt.ssm_model("HARMONIC_OSC_1D")
    f = np.logspace(-2, 0, 30)
    force_psd = lt.FrequencySeries(1e-4 * (1 + (0.1 / f) ** 2), f=f, yunits="N^2 Hz^-1")
    out = m.psd(noise_psd={"COMMAND.Force": force_psd, "NOISE.readout": 1e-8})[POS]
    s = 2j * np.pi * f
    H = 1 / (s**2 + s + 1)
    np.testing.assert_allclose(out.f, f)
    np.testing.assert_allclose(out.y, force_psd.y * np.abs(H) ** 2 + 1e-8, rtol=1e-12)
    with pytest.raises(XAxisError, match="another frequency grid"):
        m.psd(noise_psd={"COMMAND.Force": force_psd}, f=f[:10])
    with pytest.raises(UnitsError, match="needs"):
        m.psd(noise_psd={"NOISE.readout": force_psd})
