"""The compiled frequency-response kernels (dense LU and Hessenberg) against an independent dense solve."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pyltpda as lt
from pyltpda.errors import ParameterError
from pyltpda.ssm import _freqresp


def _dense(A, B, C, D, s):
    """C (sI − A)⁻¹ B + D by numpy's dense solve at each point (the reference)."""
    n = A.shape[0]
    return np.array([C @ np.linalg.solve(sk * np.eye(n) - A, B) + D for sk in s])


@settings(max_examples=40, deadline=None)
@given(n=st.integers(1, 24), p=st.integers(1, 3), m=st.integers(1, 3), seed=st.integers(0, 2**31),
       dt=st.sampled_from([0.0, 0.1]), nf=st.integers(1, 70), method=st.sampled_from(["lu", "hessenberg"]))
def test_kernel_equals_dense_solve(n, p, m, seed, dt, nf, method):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(n)   # stable, well away from the axis
    if dt:
        A = A / (np.max(np.abs(np.linalg.eigvals(A))) * 1.2)        # a stable discrete matrix
    B, C, D = rng.standard_normal((n, m)), rng.standard_normal((p, n)), rng.standard_normal((p, m))
    f = np.sort(rng.uniform(0, 4.9, nf))
    got = _freqresp.freqresp(A, B, C, D, f, dt, method=method)
    ref = _dense(A, B, C, D, _freqresp.points(f, dt))
    # the pivoted Hessenberg elimination is backward stable: errors at rounding level times the
    # condition of sI − A (at most ~1e3 here)
    assert np.allclose(got, ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())


def test_bode_uses_the_kernel_and_keeps_its_contract():
    m = lt.ssm_model("HARMONIC_OSC_1D")
    h = m.bode("COMMAND.Force", "HARMONIC_OSC_1D.position", f=[0.0, 1 / (2 * np.pi)])
    r = h["COMMAND.Force->HARMONIC_OSC_1D.position"]
    assert np.allclose(np.abs(r.y), [1.0, 1.0], rtol=1e-14)
    undamped = lt.ssm_model("HARMONIC_OSC_1D", VBETA=0.0)
    with pytest.raises(ParameterError, match=r"infinite at f=\[0.15915494309189535\] Hz"):
        undamped.bode("COMMAND.Force", "HARMONIC_OSC_1D.position", f=[0.1, 1 / (2 * np.pi)])


def test_empty_dimensions_and_stability():
    D = np.ones((2, 3))
    out = _freqresp.freqresp(np.zeros((0, 0)), np.zeros((0, 3)), np.zeros((2, 0)), D, [0.1, 0.2])
    assert out.shape == (2, 2, 3) and np.all(out == 1)
    assert _freqresp.is_stable(np.array([[-1.0]]), 0.0)
    assert not _freqresp.is_stable(np.array([[0.5]]), 0.0)
    assert _freqresp.is_stable(np.array([[0.5]]), 0.1)
    assert not _freqresp.is_stable(np.array([[1.0]]), 0.1)
