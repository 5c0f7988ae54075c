"""simulate: every refused input is a pyltpda error naming the argument; a singular noise covariance
falls back from Cholesky to the eigen-decomposition and still has the requested statistics."""

from __future__ import annotations

import astropy.units as u
import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import ParameterError, ParameterTypeError, UnitsError
from pyltpda.ssm.analysis import _factor
from pyltpda.testing import assert_replays


@pytest.fixture(scope="module")
def m():
    return lt.ssm_model("HARMONIC_OSC_1D").discretize(0.1)


def ts(values=None, n=10, **kw):
    kw.setdefault("fs", 10.0)
    return lt.TimeSeries(np.ones(n) if values is None else values, **kw)


REFUSED = [
    ("inputs not a dict", lambda m: m.simulate([ts(yunits="N")]), ParameterTypeError,
     r"inputs must be a dict \{'BLOCK.port': TimeSeries\}"),
    ("input not a series", lambda m: m.simulate({"COMMAND.Force": np.ones(10)}), ParameterTypeError,
     r"inputs\['COMMAND.Force'\] is a ndarray, not a TimeSeries"),
    ("input given twice", lambda m: m.simulate({"COMMAND.Force": ts(yunits="N"),
                                                "command.force": ts(yunits="N")}),
     ParameterError, "input 'command.force' is given twice \\(also as 'COMMAND.Force'\\)"),
    ("complex input", lambda m: m.simulate({"COMMAND.Force": ts(np.ones(10) * 1j, yunits="N")}),
     ParameterError, r"inputs\['COMMAND.Force'\] is complex; inputs must be real"),
    ("non-finite input", lambda m: m.simulate({"COMMAND.Force": ts(np.r_[1.0, np.nan, 1.0], yunits="N")}),
     ParameterError, r"inputs\['COMMAND.Force'\] contains non-finite values"),
    ("input units", lambda m: m.simulate({"COMMAND.Force": ts(yunits="m")}), UnitsError,
     r"inputs\['COMMAND.Force'\] has units \[m\] but port COMMAND.Force needs \[N\]"),
    ("nsamples and nsecs", lambda m: m.simulate(nsamples=10, nsecs=1.0), ParameterError,
     "give nsamples or nsecs, not both"),
    ("nsecs not whole", lambda m: m.simulate(nsecs=1.05), ParameterError,
     r"nsecs=1.05 × fs=10.0 Hz must be a whole positive number of samples"),
    ("nsecs negative", lambda m: m.simulate(nsecs=-1.0), ParameterError, "nsecs"),
    ("nsamples zero", lambda m: m.simulate(nsamples=0), ParameterError, "nsamples"),
    ("nsamples beyond the inputs", lambda m: m.simulate({"COMMAND.Force": ts(yunits="N")}, nsamples=11),
     ParameterError, r"nsamples=11 is longer than the input series \(10 samples\)"),
    ("constants not a dict", lambda m: m.simulate(constants=[1.0], nsamples=10), ParameterTypeError,
     "constants must be a dict"),
    ("constant and input", lambda m: m.simulate({"COMMAND.Force": ts(yunits="N")},
                                                constants={"COMMAND.Force": 1.0}),
     ParameterError, "input 'COMMAND.Force' is given twice \\(also as 'COMMAND.Force'\\)"),
    ("constant units", lambda m: m.simulate(constants={"COMMAND.Force": 1.0 * u.m}, nsamples=10),
     UnitsError, r"constants\['COMMAND.Force'\]"),
    ("x0 not finite", lambda m: m.simulate(nsamples=10, x0=[0.0, np.inf]), ParameterError, "x0 must be finite"),
    ("x0 unknown state", lambda m: m.simulate(nsamples=10, x0={"HARMONIC_OSC_1D.y": 1.0}), ParameterError,
     "closest"),
    ("noise_cov and noise_psd", lambda m: m.simulate(noise=["COMMAND.Force"], noise_cov=[1.0],
                                                     noise_psd=[1.0], nsamples=10),
     ParameterError, "give noise_cov or noise_psd, not both"),
    ("noise_psd dict and noise", lambda m: m.simulate(noise={"COMMAND.Force": 1.0},
                                                      noise_psd={"COMMAND.Force": 1.0}, nsamples=10),
     ParameterError, "noise_psd given as a dict: leave noise=None"),
    ("matrix without its ports", lambda m: m.simulate(noise_cov=[[1.0]], nsamples=10), ParameterError,
     r"noise_cov is a matrix: give noise=\[...\] naming its rows' ports"),
    ("matrix shape", lambda m: m.simulate(noise=["COMMAND.Force"], noise_cov=np.eye(2), nsamples=10),
     ParameterError, r"noise_cov has shape \(2, 2\) but noise names 1 ports"),
    ("matrix not finite", lambda m: m.simulate(noise=["COMMAND.Force", "NOISE.readout"],
                                               noise_psd=[[1.0, np.nan], [np.nan, 1.0]], nsamples=10),
     ParameterError, "noise_psd contains non-finite values"),
    ("matrix not symmetric", lambda m: m.simulate(noise=["COMMAND.Force", "NOISE.readout"],
                                                  noise_cov=[[1.0, 0.1], [0.2, 1.0]], nsamples=10),
     ParameterError, "noise_cov must be symmetric"),
    ("negative variance", lambda m: m.simulate(noise={"COMMAND.Force": -1.0}, nsamples=10), ParameterError,
     r"noise\['COMMAND.Force'\]=-1.0 must be non-negative"),
    ("noise port twice", lambda m: m.simulate(noise={"COMMAND.Force": 1.0, "COMMAND": 2.0}, nsamples=10),
     ParameterError, "noise input 'COMMAND' is given twice"),
    ("noise on an input", lambda m: m.simulate({"COMMAND.Force": ts(yunits="N")},
                                               noise={"COMMAND.Force": 1.0}),
     ParameterError, "noise input 'COMMAND.Force' is also given as 'COMMAND.Force'"),
    ("unknown output", lambda m: m.simulate(nsamples=10, outputs=["HARMONIC_OSC_1D.pos"]), ParameterError,
     "closest"),
]


@pytest.mark.parametrize(("what", "call", "error", "says"), REFUSED, ids=[r[0] for r in REFUSED])
def test_refused_inputs_name_the_argument(m, what, call, error, says):
    with pytest.raises(error, match=says):
        call(m)


def test_coloured_noise_on_a_port_given_twice(m):
    f = np.logspace(-3, np.log10(5.0), 50)
    psd = lt.FrequencySeries(np.full(f.size, 1e-4), f=f, yunits="N^2 Hz^-1")
    with pytest.raises(ParameterError, match="noise input 'COMMAND.Force' is given twice"):
        m.simulate(constants={"COMMAND.Force": 1.0}, noise_psd={"COMMAND.Force": psd}, nsamples=10)


# -- singular covariances -------------------------------------------------------------------------------

def _static(n):
    """Outputs equal to the inputs: the outputs are the generated noise."""
    ports = [(f"p{k}", "V") for k in range(n)]
    return lt.SSM(D=np.eye(n), timestep=0.5, inputs=[lt.Block("N", ports)], outputs=[lt.Block("O", ports)])


@pytest.mark.parametrize("cov", [
    np.array([[1.0, 1.0], [1.0, 1.0]]),                           # rank 1: both ports the same noise
    (lambda B: B @ B.T)(np.array([[1.0, 0.3], [0.5, -1.2], [1.5, -0.9]])),   # rank 2 of 3
], ids=["rank1-of-2", "rank2-of-3"])
def test_singular_covariance_falls_back_to_the_eigen_decomposition(cov, tmp_path):
    n = cov.shape[0]
    with pytest.raises(np.linalg.LinAlgError):
        np.linalg.cholesky(cov)                   # why the fallback is needed
    L = _factor(cov)
    np.testing.assert_allclose(L @ L.T, cov, rtol=0, atol=1e-14 * np.abs(cov).max())
    model = _static(n)
    N = 100_000
    names = [f"N.p{k}" for k in range(n)]
    out = model.simulate(noise=names, noise_cov=cov, nsamples=N, seed=7)
    Y = np.column_stack([out[f"O.p{k}"].y for k in range(n)])
    # the sample covariance within 5 standard errors sqrt((C_ii C_jj + C_ij²)/N) of the requested one
    se = np.sqrt((np.outer(np.diag(cov), np.diag(cov)) + cov**2) / N)
    assert np.all(np.abs(np.cov(Y.T) - cov) <= 5 * se + 1e-15)
    # the null direction of cov carries no noise beyond rounding: its variance nullᵀ L Lᵀ nullᵀ is
    # the rounding left in the zero eigenvalue, ≤ 1e-14 of the largest (the other directions: 1)
    w, V = np.linalg.eigh(cov)
    null = V[:, 0]
    assert abs(w[0]) < 1e-12 * w[-1]
    assert np.std(Y @ null) < 1e-7 * np.sqrt(w[-1])
    assert_replays(out["O.p0"], tmp_path, script="in-process", repository=False,
                   changes={"ssm_simulate": {"seed": 8}})


def test_zero_covariance_gives_zero_noise():
    out = _static(2).simulate(noise=["N.p0", "N.p1"], noise_cov=np.zeros((2, 2)), nsamples=100, seed=1)
    assert np.array_equal(out["O.p0"].y, np.zeros(100)) and np.array_equal(out["O.p1"].y, np.zeros(100))
