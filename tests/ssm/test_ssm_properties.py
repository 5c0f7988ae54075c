"""Properties (hypothesis): linearity and time invariance of simulate, bode of series = product."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import pyltpda as lt

POS = "HARMONIC_OSC_1D.position"


def _model(k, beta):
    return lt.ssm_model("HARMONIC_OSC_1D", K=k, VBETA=beta).discretize(0.1)


@settings(max_examples=25)
@given(st.floats(0.1, 5.0), st.floats(0.05, 3.0), st.floats(-3, 3), st.floats(-3, 3),
       st.integers(0, 2**31))
def test_simulate_is_linear(k, beta, a, b, seed):
    m = _model(k, beta)
    rng = np.random.default_rng(seed)
    u1 = lt.TimeSeries(rng.standard_normal(300), fs=10, yunits="N")
    u2 = lt.TimeSeries(rng.standard_normal(300), fs=10, yunits="N")
    mix = lt.TimeSeries(a * u1.y + b * u2.y, fs=10, yunits="N")
    y1 = m.simulate({"COMMAND.Force": u1})[POS].y
    y2 = m.simulate({"COMMAND.Force": u2})[POS].y
    ym = m.simulate({"COMMAND.Force": mix})[POS].y
    scale = max(np.max(np.abs(ym)), np.max(np.abs(a * y1)), np.max(np.abs(b * y2)), 1e-300)
    np.testing.assert_allclose(ym, a * y1 + b * y2, rtol=0, atol=1e-12 * scale)


@settings(max_examples=25)
@given(st.floats(0.1, 5.0), st.floats(0.05, 3.0), st.integers(1, 50))
def test_simulate_is_time_invariant(k, beta, shift):
    m = _model(k, beta)
    u = np.random.default_rng(shift).standard_normal(200)
    y = m.simulate({"COMMAND.Force": lt.TimeSeries(u, fs=10)})[POS].y
    delayed = np.concatenate([np.zeros(shift), u])
    yd = m.simulate({"COMMAND.Force": lt.TimeSeries(delayed, fs=10)})[POS].y
    np.testing.assert_allclose(yd[shift:], y, rtol=0, atol=1e-12 * max(np.max(np.abs(y)), 1e-300))


@settings(max_examples=25)
@given(st.floats(0.1, 5.0), st.floats(0.05, 3.0), st.floats(0.1, 10.0))
def test_series_response_is_product(k, beta, g):
    a = lt.ssm_model("HARMONIC_OSC_1D", K=k, VBETA=beta).select(inputs="COMMAND")
    gain = lt.SSM(A=[[-g]], B=[[g]], C=[[1.0]], inputs=[lt.Block("I", [("x", "m")])],
                  states=[lt.Block("LP", ["z"])], outputs=[lt.Block("O", [("y", "m")])])
    f = np.logspace(-2, 1, 9)
    s = 2j * np.pi * f
    h = a.series(gain).bode(f=f)["COMMAND.Force->O.y"].y
    np.testing.assert_allclose(h, g / (s + g) / (s**2 + beta * s + k), rtol=1e-10)
