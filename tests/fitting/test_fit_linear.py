"""Linear fits: linfit, polyfit, lscov against numpy (weighted, with covariance), pulls over
realisations, York's straight line with errors in x, covariance modes, history and bad input."""

import numpy as np
import pytest
from scipy import optimize

import pyltpda as lt
from _stats import K_SIGMA
from pyltpda.errors import ParameterError, ParameterTypeError, XAxisError
from pyltpda.fitting import _linear
from pyltpda.testing import assert_rebuilds

RTOL = 1e-10


def _rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


# -- agreement with numpy ---------------------------------------------------------------------

@pytest.mark.parametrize("order", [0, 1, 2, 3, 5])
@pytest.mark.parametrize("weighted", [True, False])
def test_polyfit_equals_numpy_polyfit(order, weighted):
    rng = np.random.default_rng(order)
    n = 40
    x = np.linspace(-1.0, 3.0, n)
    y = np.polyval(rng.normal(size=order + 1), x) + rng.normal(0, 0.3, n)
    dy = rng.uniform(0.1, 0.5, n) if weighted else None
    d = lt.XYData(y, x=x, xunits="s", yunits="m", dy=dy)
    p = d.polyfit(order)
    if weighted:
        c, cov = np.polyfit(x, y, order, w=1 / dy, cov="unscaled")
    else:
        c, cov = np.polyfit(x, y, order, cov=True) if order + 2 < n else (None, None)
    assert _rel(p.values, c[::-1]) < RTOL
    assert _rel(p.cov, cov[::-1, ::-1]) < RTOL
    assert p.names == tuple(f"a{k}" for k in range(order + 1))
    assert p.units[order] == lt.parse_unit("m") / lt.parse_unit("s") ** order
    assert p.dof == n - order - 1


def test_linfit_and_lscov_equal_lstsq():
    rng = np.random.default_rng(7)
    n = 60
    T = lt.TimeSeries(rng.normal(size=n), fs=2.0, yunits="K", name="T")
    B = lt.TimeSeries(rng.normal(size=n), fs=2.0, yunits="T", name="B")
    dy = rng.uniform(0.5, 1.5, n)
    d = lt.TimeSeries(1.0 + 3.0 * T.y - 2.0 * B.y + rng.normal(0, 1, n) * dy, fs=2.0, yunits="m", dy=dy)
    w = 1 / dy
    # linfit: columns 1, x
    X = np.column_stack([np.ones(n), T.y])
    c, *_ = np.linalg.lstsq(X * w[:, None], d.y * w, rcond=None)
    cov = np.linalg.inv((X * w[:, None]).T @ (X * w[:, None]))
    p = lt.linfit(T, d)
    assert _rel(p.values, c) < RTOL and _rel(p.cov, cov) < RTOL
    assert p.units == (lt.parse_unit("m"), lt.parse_unit("m / K"))
    # lscov with a constant
    X = np.column_stack([T.y, B.y, np.ones(n)])
    c, *_ = np.linalg.lstsq(X * w[:, None], d.y * w, rcond=None)
    cov = np.linalg.inv((X * w[:, None]).T @ (X * w[:, None]))
    q = lt.lscov(d, [T, B], constant=True)
    assert q.names == ("T", "B", "offset")
    assert _rel(q.values, c) < RTOL and _rel(q.cov, cov) < RTOL
    chi2 = float(np.sum(((d.y - X @ c) * w) ** 2))
    assert q.chi2 == pytest.approx(chi2 / (n - 3), rel=1e-10)


def test_cov_modes():
    rng = np.random.default_rng(3)
    x = np.linspace(0, 1, 30)
    y = 2 * x + rng.normal(0, 0.1, 30)
    d_w = lt.XYData(y, x=x, dy=np.full(30, 0.2))
    d_u = lt.XYData(y, x=x)
    c_s = np.polyfit(x, y, 1, cov=True)[1][::-1, ::-1]
    c_u = np.polyfit(x, y, 1, w=np.full(30, 5.0), cov="unscaled")[1][::-1, ::-1]
    assert _rel(d_w.polyfit(1).cov, c_u) < RTOL                      # auto with dy: unscaled
    assert _rel(d_u.polyfit(1).cov, c_s) < RTOL                      # auto without: scaled
    assert _rel(d_w.polyfit(1, cov="scaled").cov, np.polyfit(x, y, 1, w=np.full(30, 5.0), cov=True)[1][::-1, ::-1]) < RTOL
    assert d_w.polyfit(1).info["cov"] == "unscaled"


# -- pulls over realisations --------------------------------------------------------------------

# Pulls (estimate − truth)/σ over K realisations: for N(0,1) pulls the sample mean has standard
# error 1/√K and the sample std √((2 + κ)/(4K)) (κ the excess kurtosis: 0, or 6/(ν − 4) for t_ν
# pulls of a scaled covariance).  K = 2700 makes the K_SIGMA = 5 bands (0.096 and 0.068) no wider
# than the fitting issue's tolerances (|mean| ≤ 0.1, |std − 1| ≤ 0.08).

K_REAL = 2700


def _check_pulls(pulls, dof=None):
    """Mean and std of each row of ``pulls`` against N(0, 1) (or Student's t with ``dof``)."""
    k = pulls.shape[-1]
    std, kurt = (1.0, 0.0) if dof is None else (np.sqrt(dof / (dof - 2)), 6.0 / (dof - 4))
    m_tol = K_SIGMA * std / np.sqrt(k)
    s_tol = K_SIGMA * std * np.sqrt((2 + kurt) / (4 * k))
    assert m_tol <= 0.1 and s_tol <= 0.08
    m, s = np.abs(pulls.mean(axis=-1)), np.abs(pulls.std(axis=-1) - std)
    assert np.all(m < m_tol) and np.all(s < s_tol), (m, m_tol, s, s_tol)


@pytest.mark.statistical(seed=11)
def test_polyfit_pulls_weighted_and_scaled(stat_seed):
    rng = np.random.default_rng(stat_seed)
    n, K = 50, K_REAL
    x = np.linspace(0, 10, n)
    truth = np.array([1.0, -0.5, 0.05])
    dy = rng.uniform(0.2, 1.0, n)
    Y = (_linear.polyvander(x, 2) @ truth)[:, None] + rng.normal(size=(n, K)) * dy[:, None]
    fit = _linear.wls(_linear.polyvander(x, 2), Y, 1 / dy)           # all realisations at once
    sig = np.sqrt(np.diag(fit.cov))
    _check_pulls((fit.coef - truth[:, None]) / sig[:, None])
    # the recorded operation computes the same numbers as the kernel
    p = lt.XYData(Y[:, 0], x=x, dy=dy).polyfit(2)
    assert _rel(p.values, fit.coef[:, 0]) < 1e-12
    # unweighted (homoscedastic noise), covariance scaled by chi2/dof: pulls are t-distributed
    # with 47 dof (std 1.022)
    Y = (_linear.polyvander(x, 2) @ truth)[:, None] + rng.normal(0, 0.4, size=(n, K))
    fit = _linear.wls(_linear.polyvander(x, 2), Y)
    sig = np.sqrt(np.diag(fit.cov)[:, None] * fit.chi2[None, :] / fit.dof)
    _check_pulls((fit.coef - truth[:, None]) / sig, dof=fit.dof)


@pytest.mark.statistical(seed=12)
def test_lscov_pulls(stat_seed):
    rng = np.random.default_rng(stat_seed)
    n, K = 80, K_REAL
    X = np.column_stack([np.sin(np.arange(n) / 5), np.cos(np.arange(n) / 3), np.ones(n)])
    truth = np.array([2.0, -1.0, 0.3])
    dy = np.full(n, 0.5)
    Y = (X @ truth)[:, None] + rng.normal(0, 0.5, (n, K))
    fit = _linear.wls(X, Y, 1 / dy)
    _check_pulls((fit.coef - truth[:, None]) / np.sqrt(np.diag(fit.cov))[:, None])


@pytest.mark.statistical(seed=13)
def test_linfit_with_errors_in_x_is_york_and_has_unit_pulls(stat_seed):
    rng = np.random.default_rng(stat_seed)
    n = 30
    xt = np.linspace(0, 10, n)
    sx, sy = np.full(n, 0.3), np.full(n, 0.5)
    a0, b0 = 1.0, 2.0
    pulls = []
    for _ in range(K_REAL):
        x = xt + rng.normal(0, 0.3, n)
        y = a0 + b0 * xt + rng.normal(0, 0.5, n)
        coef, cov, _chi2 = _linear.york(x, y, sx, sy)
        pulls.append((coef - [a0, b0]) / np.sqrt(np.diag(cov)))
    # York's estimate is first-order Gaussian with the covariance it reports
    _check_pulls(np.array(pulls).T)
    # York's line minimises Σ (y − a − b x)² / (σy² + b² σx²): an independent minimisation
    x = xt + rng.normal(0, 0.3, n)
    y = a0 + b0 * xt + rng.normal(0, 0.5, n)
    X = lt.XYData(x, x=np.arange(n), yunits="V", dy=sx)
    Y = lt.XYData(y, x=np.arange(n), yunits="m", dy=sy)
    p = lt.linfit(X, Y)
    res = optimize.minimize(lambda c: np.sum((y - c[0] - c[1] * x) ** 2 / (sy ** 2 + c[1] ** 2 * sx ** 2)),
                            [0.0, 1.0], method="Nelder-Mead", options={"xatol": 1e-12, "fatol": 1e-14})
    assert _rel(p.values, res.x) < 1e-7
    assert p.info["method"] == "york"
    assert lt.linfit(X, Y, dx=0.3).values == pytest.approx(p.values, rel=1e-12)


# -- objects, history, plots ----------------------------------------------------------------------

def test_results_rebuild_and_to_model(tmp_path):
    ts = lt.TimeSeries([1.0, 2.9, 5.2, 7.1, 8.8], fs=0.5, yunits="m", name="d")
    p = ts.polyfit(1)
    assert_rebuilds(p)
    path = tmp_path / "p.lt"
    p.save(path)
    assert lt.load(path).equals(p)
    m = p.to_model()
    assert isinstance(m, lt.TimeSeries) and m.fs == 0.5
    assert np.allclose(m.y, p.values[0] + p.values[1] * ts.x)
    assert_rebuilds(m)
    fig = p.plot()
    assert len(fig.axes) == 2
    script = p.history.to_script()
    assert "polyfit(order=1" in script


# -- bad input -------------------------------------------------------------------------------------

def test_bad_input_messages():
    ts = lt.TimeSeries(np.arange(10.0), fs=1.0, yunits="m")
    other = lt.TimeSeries(np.arange(11.0), fs=1.0, yunits="K")
    with pytest.raises(ParameterError, match="order=-1"):
        ts.polyfit(-1)
    with pytest.raises(ParameterError, match="order=12 needs at least 13 points"):
        ts.polyfit(12)
    with pytest.raises(XAxisError, match="11 samples"):
        lt.linfit(other, ts)
    late = lt.TimeSeries(np.arange(10.0), fs=1.0, yunits="K", t0="1970-01-01T00:00:05")
    with pytest.raises(XAxisError, match="not sampled at the same times"):
        lt.lscov(ts, [late])
    with pytest.raises(ParameterError, match="cov='bogus'"):
        ts.polyfit(1, cov="bogus")
    with pytest.raises(ParameterTypeError, match="regressors must be"):
        lt.lscov(ts, ts)
    bad = lt.TimeSeries(np.arange(10.0), fs=1.0, dy=np.r_[np.ones(9), 0.0])
    with pytest.raises(ParameterError, match=r"y.dy\[9\]=0.0"):
        bad.polyfit(1)
    with pytest.raises(ParameterError, match="singular"):
        lt.lscov(ts, [ts, 2 * ts])
    with pytest.raises(ParameterError, match="dx"):
        lt.linfit(ts, ts, dx=-1.0)
