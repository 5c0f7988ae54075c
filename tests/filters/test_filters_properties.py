"""Properties of filtering and responses (hypothesis)."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from scipy import signal

import pyltpda as lt

FS = 10.0
orders = st.integers(1, 8)
corners = st.floats(0.05, 4.5)


@given(orders, corners, st.integers(1, 399), st.sampled_from(["zero", "steady"]))
def test_split_anywhere_equals_whole(order, fc, cut, initial):
    flt = lt.MIIR.lowpass(order=order, fc=fc, fs=FS)
    y = np.random.default_rng(order * 1000 + cut).standard_normal(400) + 3.0
    whole = lt.TimeSeries(y, fs=FS).filter(flt, initial=initial)
    a = lt.TimeSeries(y[:cut], fs=FS).filter(flt, initial=initial)
    b = lt.TimeSeries(y[cut:], fs=FS).filter(flt, state=a.procinfo["state"])
    scale = max(1.0, float(np.max(np.abs(whole.y))))
    assert np.max(np.abs(np.concatenate([a.y, b.y]) - whole.y)) <= 1e-12 * scale


@given(st.lists(st.floats(-2, 2), min_size=1, max_size=30), st.integers(1, 199))
def test_fir_split_and_reference_convolution(taps, cut):
    h = np.asarray(taps)
    flt = lt.MFIR(h, fs=FS)
    y = np.random.default_rng(cut).standard_normal(200)
    whole = lt.TimeSeries(y, fs=FS).filter(flt)
    assert np.allclose(whole.y, np.convolve(y, h)[:200], rtol=1e-12, atol=1e-12)
    a = lt.TimeSeries(y[:cut], fs=FS).filter(flt)
    b = lt.TimeSeries(y[cut:], fs=FS).filter(flt, state=a.procinfo["state"])
    assert np.allclose(np.concatenate([a.y, b.y]), whole.y, rtol=1e-12, atol=1e-12)


@given(orders, corners, st.floats(0.0, 5.0))
def test_miir_resp_matches_sosfreqz(order, fc, f):
    flt = lt.MIIR.highpass(order=order, fc=fc, fs=FS, gain=3.0)
    _, h = signal.sosfreqz(np.array(flt.sos), worN=[f], fs=FS)
    assert np.allclose(flt.resp([f]).y, h, rtol=1e-10, atol=1e-11)  # gain 3: rounding near the DC zeros


@given(st.floats(0.01, 10), st.floats(0.6, 30), st.floats(0.01, 10), st.floats(0.01, 100))
def test_series_parallel_response_algebra(f1, q, f2, f):
    a = lt.PZModel(gain=1.5, poles=[(f1, q)], zeros=[f2])
    b = lt.PZModel(gain=0.5, poles=[f2, f1])
    ha, hb = a.resp([f]).y[0], b.resp([f]).y[0]
    assert np.isclose((a * b).resp([f]).y[0], ha * hb, rtol=1e-12)
    assert np.isclose((a + b).resp([f]).y[0], ha + hb, rtol=1e-7, atol=1e-12 * (abs(ha) + abs(hb)))
    assert np.isclose(a.inverse().resp([f]).y[0], 1 / ha, rtol=1e-12)


@given(st.floats(0.01, 4.0), st.floats(0.6, 20), st.floats(0.01, 4.9))
def test_bilinear_exact_at_prewarp(f0, q, fw):
    m = lt.PZModel(poles=[(f0, q)], zeros=[f0 * 2])
    d = lt.MIIR.from_model(m, fs=FS, prewarp=fw)
    assert np.isclose(d.resp([fw]).y[0], m.resp([fw]).y[0], rtol=1e-9)
