"""fftfilt of complex series, each against a reference computed independently of pyltpda:
numpy's direct convolution (FIR), scipy's second-order-section recursion (IIR), and the analytic
steady state of a complex exponential, whose two signs of frequency see H(f) and H(−f) (model)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

import pyltpda as lt

FS = 10.0


def _complex_noise(n, seed):
    rng = np.random.default_rng(seed)
    return rng.standard_normal(n) + 1j * rng.standard_normal(n)


def test_fir_of_complex_series_equals_direct_convolution():
    fir = lt.MFIR.lowpass(ntaps=31, fc=1.0, fs=FS)
    x = _complex_noise(1000, 1)
    y = lt.TimeSeries(x, fs=FS).fftfilt(fir)
    assert y.is_complex
    ref = np.convolve(x, fir.h)[:x.size]
    np.testing.assert_allclose(y.y, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_iir_of_complex_series_equals_scipy_recursion():
    iir = lt.MIIR.lowpass(order=4, fc=1.0, fs=FS)
    x = np.zeros(1200, dtype=complex)
    x[:400] = _complex_noise(400, 2)        # a zero tail: the impulse response decays within the series
    y = lt.TimeSeries(x, fs=FS).fftfilt(iir).y
    ref = signal.sosfilt(signal.butter(4, 1.0, fs=FS, output="sos"), x)
    np.testing.assert_allclose(y, ref, rtol=0, atol=1e-9 * np.abs(ref).max())
    # the imaginary part is filtered, not dropped or conjugated
    assert np.max(np.abs(y.imag - signal.sosfilt(signal.butter(4, 1.0, fs=FS, output="sos"), x.imag))) < \
        1e-9 * np.abs(ref).max()


@pytest.mark.parametrize("sign", [1, -1], ids=["positive-f", "negative-f"])
def test_model_of_complex_exponential_is_scaled_by_the_response_at_its_frequency(sign):
    m = lt.PZModel(gain=2.0, poles=[(1.0, 2.0)], zeros=[3.0], delay=0.1)
    f0, n = 0.6, 2000
    t = np.arange(n) / FS
    x = np.exp(2j * np.pi * sign * f0 * t)
    y = lt.TimeSeries(x, fs=FS).fftfilt(m).y
    # H(−f) = conj(H(f)) for a real model; written out from the poles and zeros (Hz, LTPDA's
    # convention: a pole (f, Q) is a pair of roots of s² + (w/Q) s + w², w = 2πf, normalised at DC)
    s = 2j * np.pi * sign * f0
    w_p, w_z = 2 * np.pi * 1.0, 2 * np.pi * 3.0
    H = 2.0 * (1 + s / w_z) / (1 + s / (w_p * 2.0) + (s / w_p) ** 2) * np.exp(-s * 0.1)
    np.testing.assert_allclose(m.resp([f0]).y[0], H if sign > 0 else np.conj(H), rtol=1e-12)
    mid = slice(600, 1400)
    np.testing.assert_allclose(y[mid], H * x[mid], rtol=0, atol=2e-3)
