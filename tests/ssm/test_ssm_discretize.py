"""Discretisation: exact zoh step response, LTPDA's internal method, foh/tustin vs scipy, Bode agreement."""

import numpy as np
import pytest
from scipy import linalg
from scipy.signal import cont2discrete

import pyltpda as lt
from pyltpda.errors import ParameterError
from pyltpda.testing import assert_rebuilds

KEY = "COMMAND.Force->HARMONIC_OSC_1D.position"


def osc():
    return lt.ssm_model("HARMONIC_OSC_1D").select(inputs="COMMAND")


def analytic_step(t):
    """Unit-force step response of x'' + x' + x = F, x(0) = x'(0) = 0."""
    w = np.sqrt(3) / 2
    return 1 - np.exp(-t / 2) * (np.cos(w * t) + np.sin(w * t) / (2 * w))


@pytest.mark.parametrize("dt", [0.01, 0.1, 0.7])
def test_zoh_step_response_is_exact_at_sample_times(dt):
    d = osc().discretize(dt, method="zoh")
    out = d.simulate(constants={"COMMAND.Force": 1.0}, nsamples=3000)
    y = out["HARMONIC_OSC_1D.position"]
    t = np.arange(3000) * dt
    np.testing.assert_allclose(y.y, analytic_step(t), rtol=0, atol=1e-10)
    np.testing.assert_allclose(y.x, t, rtol=1e-15, atol=1e-12)


def test_internal_method_is_ltpda_formula():
    m = lt.ssm_model("HARMONIC_OSC_1D", M=2.0, K=0.5, VBETA=0.3)
    dt = 0.25
    A, B, C, D = m.A, m.B, m.C, m.D
    Ad = linalg.expm(A * dt)
    # B_d = ∫0^dt e^{Aτ} dτ B  by composite Gauss–Legendre quadrature (independent of the augmented trick)
    x, w = np.polynomial.legendre.leggauss(40)
    tau = (x + 1) * dt / 2
    integral = sum(wi * linalg.expm(A * ti) for wi, ti in zip(w, tau, strict=True)) * dt / 2
    Bd = integral @ B
    d = m.discretize(dt)
    np.testing.assert_allclose(d.A, Ad, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(d.B, Bd, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(d.C, C @ (np.eye(2) + Ad) / 2, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(d.D, D + C @ Bd / 2, rtol=1e-12, atol=1e-15)
    plain = m.discretize(dt, antialias=False)
    np.testing.assert_array_equal(plain.C, C)
    np.testing.assert_array_equal(plain.D, D)
    zoh = m.discretize(dt, method="zoh")
    np.testing.assert_allclose(zoh.B, Bd, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize(("method", "scipy_method"), [("foh", "foh"), ("tustin", "bilinear"),
                                                        ("zoh", "zoh")])
def test_against_scipy_cont2discrete(method, scipy_method):
    m = lt.ssm_model("SMD", SMD_S2=0.3, SMD_D1=0.2)
    dt = 0.3
    ref = cont2discrete((m.A, m.B, m.C, m.D), dt, method=scipy_method)
    d = m.discretize(dt, method=method)
    for got, want in zip((d.A, d.B, d.C, d.D), ref[:4], strict=True):
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("method", ["internal", "foh", "tustin"])
def test_discrete_bode_agrees_with_continuous_below_5_percent_of_fs(method):
    fs = 100.0
    f = np.logspace(-3, np.log10(0.05 * fs), 200)
    hc = osc().bode(f=f)[KEY].y
    hd = osc().discretize(1 / fs, method=method).bode(f=f)[KEY].y
    # |H_d - H| relative to the peak response; zoh carries the hold's half-sample delay and does not
    assert np.max(np.abs(hd - hc)) / np.max(np.abs(hc)) < 1e-4


def test_zoh_bode_shows_half_sample_delay():
    fs = 100.0
    f = np.array([1.0, 2.0, 5.0])
    hc = osc().bode(f=f)[KEY].y
    hd = osc().discretize(1 / fs, method="zoh").bode(f=f)[KEY].y
    np.testing.assert_allclose(np.angle(hd / hc), -np.pi * f / fs, atol=2e-3)


def test_discretize_bad_input():
    d = osc().discretize(0.1)
    with pytest.raises(ParameterError, match="already discrete"):
        d.discretize(0.1)
    with pytest.raises(ParameterError, match="method='euler'"):
        osc().discretize(0.1, method="euler")
    with pytest.raises(ParameterError, match="dt=-1"):
        osc().discretize(-1)
    with pytest.raises(ParameterError, match="Nyquist"):
        d.bode(f=[6.0])
    assert_rebuilds(d)
