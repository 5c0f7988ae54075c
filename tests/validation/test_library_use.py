"""Where pyltpda uses a library routine instead of its own: the results stay right."""

import importlib.metadata

import numpy as np
import pytest
from scipy import signal

import pyltpda as lt
from pyltpda.filters._design import sos_response
from pyltpda.ssm._linalg import expm


def test_the_version_is_declared_once():
    assert importlib.metadata.version("pyltpda") == lt.__version__


@pytest.mark.parametrize("order", [1, 2, 7])
def test_sos_response_equals_the_product_of_sections(order):
    sos = signal.butter(order, [0.5, 2.0], btype="bandpass", fs=10.0, output="sos")
    f = np.linspace(0.0, 5.0, 257)
    zinv = np.exp(-2j * np.pi * f / 10.0)  # the response written out: Π (b0 + b1 z⁻¹ + b2 z⁻²)/(a0 + ...)
    ref = np.ones_like(zinv)
    for b0, b1, b2, a0, a1, a2 in sos:
        ref *= (b0 + b1 * zinv + b2 * zinv**2) / (a0 + a1 * zinv + a2 * zinv**2)
    np.testing.assert_allclose(sos_response(sos, f, 10.0), ref, rtol=1e-12, atol=1e-14)
    assert sos_response(sos, np.zeros((0,)), 10.0).shape == (0,)


def test_expm_matches_closed_forms():
    w, t = 2.0, 0.3  # rotation generator: exp(t [[0, w], [-w, 0]]) = [[cos, sin], [-sin, cos]]
    a = np.array([[0.0, w], [-w, 0.0]]) * t
    np.testing.assert_allclose(expm(a), [[np.cos(w * t), np.sin(w * t)], [-np.sin(w * t), np.cos(w * t)]],
                               rtol=1e-14, atol=1e-15)
    n = np.triu(np.ones((4, 4)), 1)  # nilpotent: exp(N) = I + N + N²/2 + N³/6
    np.testing.assert_allclose(expm(n), np.eye(4) + n + n @ n / 2 + n @ n @ n / 6, rtol=1e-14)
    big = np.diag([-50.0, 3.0])  # scaling and squaring range
    np.testing.assert_allclose(expm(big), np.diag(np.exp([-50.0, 3.0])), rtol=1e-13)
    with pytest.raises(lt.errors.ParameterError, match="non-finite"):
        expm(np.array([[np.nan]]))
    assert expm(np.zeros((0, 0))).shape == (0, 0)
