"""The compiled frequency-response kernels (dense LU, Hessenberg, real Schur) against an independent
dense solve."""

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
       dt=st.sampled_from([0.0, 0.1]), nf=st.integers(1, 70))
def test_kernel_equals_dense_solve(n, p, m, seed, dt, nf):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(n)   # stable, well away from the axis
    if dt:
        A = A / (np.max(np.abs(np.linalg.eigvals(A))) * 1.2)        # a stable discrete matrix
    B, C, D = rng.standard_normal((n, m)), rng.standard_normal((p, n)), rng.standard_normal((p, m))
    f = np.sort(rng.uniform(0, 4.9, nf))
    ref = _dense(A, B, C, D, _freqresp.points(f, dt))
    for method in _freqresp.METHODS:
        got = _freqresp.freqresp(A, B, C, D, f, dt, method)
        # LU, the pivoted Hessenberg elimination and the Schur back substitution are backward
        # stable: errors at rounding level times the condition of sI − A (at most ~1e3 here)
        assert np.allclose(got, ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max()), method


@settings(max_examples=25, deadline=None)
@given(n=st.integers(1, 16), r=st.integers(1, 3), seed=st.integers(0, 2**31), dt=st.sampled_from([0.0, 0.1]))
def test_schur_kernel_on_input_spectra_and_its_eigenvalues(n, r, seed, dt):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(n)
    if dt:
        A = A / (np.max(np.abs(np.linalg.eigvals(A))) * 1.2)
    B, C, D = rng.standard_normal((n, 2)), rng.standard_normal((3, n)), rng.standard_normal((3, 2))
    s = _freqresp.points(np.linspace(0.01, 4.9, 37), dt)
    U = rng.standard_normal((2, r, s.size)) + 1j * rng.standard_normal((2, r, s.size))
    ref = np.einsum("kpm,mrk->kpr", _dense(A, B, C, D, s), U)
    T, Bq, Cq = _freqresp.schur_form(A, B, C)
    got = _freqresp.response_to(T, Bq, Cq, D, s, np.ascontiguousarray(U.real),
                                np.ascontiguousarray(U.imag), "schur")
    assert np.allclose(got, ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())
    lam = _freqresp.schur_eigenvalues(T)
    ref_lam = np.linalg.eigvals(A)
    # every eigenvalue found in the other set (both ways: same multiset for distinct eigenvalues)
    dist = np.abs(lam[:, None] - ref_lam[None, :])
    tol = 1e-8 * np.abs(ref_lam).max()
    assert dist.min(axis=1).max() <= tol and dist.min(axis=0).max() <= tol
    assert _freqresp.stable_eigenvalues(lam, dt)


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
