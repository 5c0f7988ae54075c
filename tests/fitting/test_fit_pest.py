"""The Pest object: construction, access, sampling, plots, files, repositories and hostile states."""

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import InvalidObjectError, ParameterError, ParameterTypeError
from pyltpda.fitting.pest import Pest
from pyltpda.testing import assert_rebuilds


def test_construction_and_access():
    p = lt.Pest([1.0, -2.0], names=["a", "b"], cov=[[0.04, 0.01], [0.01, 0.09]], units=["m", "s"],
                chi2=1.1, dof=8, name="p")
    assert p["a"] == (1.0, 0.2)
    assert np.allclose(p.corr, [[1.0, 0.01 / 0.06], [0.01 / 0.06, 1.0]])
    assert p.units == (lt.parse_unit("m"), lt.parse_unit("s"))
    assert p.chi2 == 1.1 and p.dof == 8 and len(p) == 2
    assert p.as_dict() == {"a": 1.0, "b": -2.0}
    assert "chi2/dof = 1.1" in p.table()
    assert_rebuilds(p)
    with pytest.raises(ParameterError, match="no parameter 'A'.*closest: a"):
        p["A"]
    with pytest.raises(ParameterError, match="unique"):
        lt.Pest([1.0, 2.0], names=["a", "a"])
    with pytest.raises(ParameterError, match="symmetric"):
        lt.Pest([1.0, 2.0], names=["a", "b"], cov=[[1.0, 0.5], [0.0, 1.0]])
    with pytest.raises(ParameterTypeError, match="list of strings"):
        lt.Pest([1.0], names="a")
    with pytest.raises(AttributeError, match="immutable"):
        p.values = 1


def test_gaussian_sample_and_plot():
    cov = np.array([[4.0, 1.0], [1.0, 1.0]])
    p = lt.Pest([1.0, 2.0], names=["a", "b"], cov=cov)
    draws = p.sample(40000, seed=3)
    # sample covariance of 40000 Gaussian draws: relative standard error of a variance
    # sqrt(2/40000) = 0.7 %, so 4σ ≈ 3 % (absolute 0.12 on the variance 4, 0.03 on 1)
    assert np.allclose(np.cov(draws.T), cov, atol=[[0.12, 0.06], [0.06, 0.03]])
    assert np.array_equal(draws, p.sample(40000, seed=3))
    fig = p.plot(truths=[1.0, 2.0])
    assert len(fig.axes) == 4
    with pytest.raises(ParameterError, match="kind='trace'"):
        p.plot(kind="trace")
    with pytest.raises(ParameterError, match="no model"):
        p.to_model()
    with pytest.raises(ParameterError, match="n=0"):
        p.sample(0)


def test_curve_fit_pest_in_files_and_repositories(tmp_path):
    x = np.linspace(0, 1, 25)
    d = lt.XYData(1 + 2 * x + 0.01 * np.sin(40 * x), x=x, xunits="V", yunits="m", dy=np.full(25, 0.01))
    p = d.polyfit(1)
    path = tmp_path / "fit.lt"
    p.save(path)
    q = lt.load(path)
    assert q.equals(p)
    assert q.to_model().equals(p.to_model()) and q.to_model().xunits == lt.parse_unit("V")
    repo = lt.Repository.init(f"sqlite:///{tmp_path / 'r.db'}")
    try:
        ids = repo.submit([p, d], experiment_title="pest test", experiment_description="a line fit",
                          analysis_description="storing fit results").ids
        back = repo.retrieve(ids[0])
        assert back.equals(p) and back.method == "polyfit"
        assert lt.rebuild(back).equals(p)
        assert any(r.type == "Pest" for r in repo.query(type=Pest))
    finally:
        repo.close()


def test_hostile_states_are_refused():
    p = lt.XYData([1.0, 2.0, 3.5], x=[0.0, 1.0, 2.0]).polyfit(1)
    meta, arrays = p._state()
    bad = dict(meta, data={"type": "os.system", "meta": {}})
    with pytest.raises(InvalidObjectError, match="unknown type 'os.system'"):
        Pest._from_state(bad, arrays)
    bad = dict(meta, data={"type": "Pest", "meta": meta})
    with pytest.raises(InvalidObjectError, match="unknown type 'Pest'"):   # no recursion
        Pest._from_state(bad, arrays)
    with pytest.raises(InvalidObjectError, match="names"):
        Pest._from_state(dict(meta, names="a"), arrays)
    no_values = {k: v for k, v in arrays.items() if k != "values"}
    with pytest.raises(InvalidObjectError):
        Pest._from_state(meta, no_values)
    stray = dict(arrays)
    with pytest.raises(InvalidObjectError, match="without their object"):
        Pest._from_state({k: v for k, v in meta.items() if k != "data"}, stray)
    with pytest.raises(InvalidObjectError, match="3 dimensions"):
        Pest._build(names=["a"], values=[1.0], chains=np.zeros((3, 1)))


def test_every_estimator_replays(tmp_path):
    """Rebuild, files and repositories for every kind of result; scripts in a fresh process for
    two of them (a fresh interpreter costs ~1 s each)."""
    from pyltpda.testing import assert_replays as _replays

    def assert_replays(obj, path, **kw):
        path.mkdir()
        _replays(obj, path, **kw)

    rng = np.random.default_rng(9)
    t = np.arange(0, 10, 0.1)
    d = lt.TimeSeries(2 * np.exp(-t / 3) + rng.normal(0, 0.01, t.size), fs=10, yunits="V",
                      dy=np.full(t.size, 0.01), name="d")
    T = lt.TimeSeries(rng.normal(size=t.size), fs=10, yunits="K", name="T")
    assert_replays(lt.xfit(d, "A*exp(-t/tau)", p0={"A": 1.0, "tau": 1.0}), tmp_path / "a")
    assert_replays(lt.lscov(d, [T], constant=True), tmp_path / "b", script=False)
    assert_replays(lt.linfit(T, d), tmp_path / "c", script=False)
    S = lt.TimeSeries.randn(fs=1.0, nsecs=1024, seed=4).psd(nfft=128, olap=0)
    assert_replays(lt.fit_psd(S, "A**2", p0=[1.0]), tmp_path / "d", script=False)
    m = lt.ssm_model("HARMONIC_OSC_1D", K=0.1, VBETA=0.1).discretize(0.1)
    inj = lt.TimeSeries.sine(fs=10, nsecs=100, f=0.2, yunits="N")
    out = m.simulate({"COMMAND.Force": inj}, noise={"NOISE.readout": 1e-4}, seed=1)
    exp = {"inputs": {"COMMAND.Force": inj}, "outputs": dict(out)}
    noise = {"HARMONIC_OSC_1D.position": 2e-5}
    fit = lt.sysid(m, exp, noise, ["K"], [0.1], f=(0.05, 1.0))
    assert_replays(fit, tmp_path / "e")
    assert_replays(fit.to_model(), tmp_path / "f", script=False, repository=False)
    assert_replays(lt.crb(m, exp, noise, ["K"], [0.1], f=(0.05, 1.0)), tmp_path / "g", script=False)
    chain = lt.mcmc(m, exp, noise, ["K"], [0.1], f=(0.05, 1.0), nsamples=200, chains=2, seed=1,
                    workers=1)
    assert_replays(chain, tmp_path / "h", script=False, changes={"mcmc": {"seed": 2}})
