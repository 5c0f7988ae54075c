"""Vector fitting in s and z: exact recovery, noisy fits, order search, bad input."""

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import ParameterError
from pyltpda.testing import assert_rebuilds, assert_script_replays


def random_stable_model(seed, npairs=3, nreal=2, nzeros=7):
    """Random stable poles (pairs with Q in 1..20 and real poles) and zeros, 0.01–10 Hz.

    The relative degree is kept at 1 so that a partial-fraction sum can represent the
    response to ~1e-14 over the whole band (see docs/models_filters.md).
    """
    rng = np.random.default_rng(seed)
    poles = [(10 ** rng.uniform(-2, 1), rng.uniform(1.0, 20.0)) for _ in range(npairs)]
    poles += [10 ** rng.uniform(-2, 1) for _ in range(nreal)]
    zeros = [10 ** rng.uniform(-2, 1) for _ in range(nzeros)]
    return lt.PZModel(gain=10 ** rng.uniform(-1, 1), poles=poles, zeros=zeros)


@pytest.mark.parametrize("seed", [11, 12, 13])
def test_sdomain_recovers_8_pole_model(seed):
    m = random_stable_model(seed)
    assert m.order == 8
    meas = m.resp(f1=1e-3, f2=1e2, nf=1000)
    fit = lt.sdomain_fit(meas, min_order=8, max_order=8, weights="1/abs")
    rel = np.abs(fit.resp(meas).y / meas.y - 1)
    assert np.max(rel) < 1e-8
    assert np.all(fit.poles.real < 0)
    # the poles themselves are recovered
    assert np.allclose(np.sort_complex(fit.poles), np.sort_complex(m.poles_s), rtol=1e-6)
    # the order search finds 8 when asked for a tight fit
    auto = lt.sdomain_fit(meas, min_order=4, max_order=10, weights="1/abs", fittol=1e-9)
    assert auto.procinfo["order"] == 8
    assert list(auto.procinfo["orders_tried"]) == [4, 5, 6, 7, 8]


def test_sdomain_noisy_chi2():
    m = random_stable_model(21)
    meas = m.resp(f1=1e-3, f2=1e2, nf=1000)
    rng = np.random.default_rng(5)
    dy = 0.01 * np.abs(meas.y)
    noise = dy * (rng.standard_normal(1000) + 1j * rng.standard_normal(1000)) / np.sqrt(2)
    noisy = lt.FrequencySeries(meas.y + noise, f=meas.f, dy=dy, name="noisy")
    fit = lt.sdomain_fit(noisy, min_order=8, max_order=8)
    info = fit.procinfo
    assert info["dof"] == 2000 - 17
    assert 0.8 < info["chi2_dof"] < 1.2
    # independent χ² from the returned model
    chi2 = np.sum(2 * np.abs(fit.resp(noisy).y - noisy.y) ** 2 / dy**2)
    assert abs(chi2 - info["chi2"]) < 1e-6 * chi2
    # the fit is close to the true model (errors ~ 1% / sqrt(averaging))
    assert np.median(np.abs(fit.resp(meas).y / meas.y - 1)) < 5e-3


def test_zdomain_recovers_digital_filter_and_is_a_filterbank():
    target = lt.MIIR.from_model(random_stable_model(31, npairs=2, nreal=2, nzeros=6), fs=50.0)
    meas = target.resp(np.linspace(0.0, 20.0, 1000))
    bank = lt.zdomain_fit(meas, fs=50.0, min_order=6, max_order=6, weights="1/abs")
    assert isinstance(bank, lt.FilterBank) and bank.mode == "parallel" and bank.fs == 50.0
    assert np.max(np.abs(bank.resp(meas).y / meas.y - 1)) < 1e-8
    assert np.all(np.abs(bank.procinfo["poles"]) < 1)
    # applying the bank equals applying the target filter
    x = lt.TimeSeries.randn(fs=50.0, nsecs=20.0, seed=3)
    assert np.allclose(x.filter(bank).y, x.filter(target).y, atol=1e-7 * np.max(np.abs(x.filter(target).y)))
    assert_rebuilds(bank)


def test_zdomain_noisy_chi2_and_weights():
    target = lt.MIIR.lowpass(order=4, fc=2.0, fs=20.0)
    f = np.linspace(0.01, 9.5, 800)
    clean = target.resp(f)
    rng = np.random.default_rng(8)
    dy = 0.01 * np.abs(clean.y) + 1e-6
    noisy = lt.FrequencySeries(clean.y + dy * (rng.standard_normal(800) + 1j * rng.standard_normal(800))
                               / np.sqrt(2), f=f, dy=dy)
    bank = lt.zdomain_fit(noisy, fs=20.0, min_order=4, max_order=4)
    assert 0.8 < bank.procinfo["chi2_dof"] < 1.2
    for w in ("ones", "1/abs", "1/sqrt(abs)", np.ones(800)):
        b2 = lt.zdomain_fit(clean, fs=20.0, min_order=4, max_order=4, weights=w)
        assert b2.procinfo["relerr"] < 1e-8


def test_sdomain_rebuild_and_script():
    m = lt.PZModel(gain=1.0, poles=[(1.0, 3.0), 0.2])
    meas = m.resp(f1=0.01, f2=10, nf=100)
    fit = lt.sdomain_fit(meas, min_order=2, max_order=5)
    assert_rebuilds(fit)
    assert_script_replays(fit)
    assert fit.procinfo["order"] == 3


def test_bad_fit_input():
    meas = lt.PZModel(poles=[1.0]).resp(f1=0.1, f2=10, nf=30)
    with pytest.raises(ParameterError, match="max_order=2 must be >= min_order=3"):
        lt.sdomain_fit(meas, min_order=3, max_order=2)
    with pytest.raises(ParameterError, match="min_order=0"):
        lt.sdomain_fit(meas, min_order=0)
    with pytest.raises(ParameterError, match="too few"):
        lt.sdomain_fit(meas, max_order=20)
    with pytest.raises(ParameterError, match="weights="):
        lt.sdomain_fit(meas, weights="1/x")
    with pytest.raises(ParameterError, match="exceed fs/2"):
        lt.zdomain_fit(meas, fs=10.0, max_order=3)
    with pytest.raises(ParameterError, match="FrequencySeries"):
        lt.sdomain_fit(lt.TimeSeries([1.0, 2.0], fs=1.0))


def random_parfrac(seed):
    """A random stable 8-pole partial-fraction model: 1-4 resonances, the rest real poles."""
    rng = np.random.default_rng(seed)
    npairs = int(rng.integers(1, 5))
    poles, res = [], []
    for _ in range(npairs):
        w, q = 2 * np.pi * 10 ** rng.uniform(-2, 1), rng.uniform(0.6, 30)
        p = complex(-w / (2 * q), w * np.sqrt(1 - 1 / (4 * q * q)))
        r = complex(rng.standard_normal(), rng.standard_normal()) * w
        poles += [p, p.conjugate()]
        res += [r, r.conjugate()]
    for _ in range(8 - 2 * npairs):
        w = 2 * np.pi * 10 ** rng.uniform(-2, 1)
        poles.append(-w)
        res.append(rng.standard_normal() * w)
    return lt.ParFrac(res, poles, [0.1 * rng.standard_normal()])


@pytest.mark.parametrize("seed", [10, 17, 36])
def test_random_parfrac_recovered_and_order_search_does_not_stall(seed):
    m = random_parfrac(seed)
    meas = m.resp(np.logspace(-3, 2, 1000))
    fixed = lt.sdomain_fit(meas, min_order=8, max_order=8)
    assert np.max(np.abs(fixed.resp(meas).y / meas.y - 1)) < 1e-8
    auto = lt.sdomain_fit(meas, max_order=12, fittol=1e-10)
    assert auto.procinfo["order"] == 8
    assert np.max(np.abs(auto.resp(meas).y / meas.y - 1)) < 1e-8


def test_order_search_stops_when_chi2_is_consistent_with_the_noise():
    m = random_stable_model(21)
    meas = m.resp(f1=1e-3, f2=1e2, nf=1000)
    rng = np.random.default_rng(5)
    dy = 0.01 * np.abs(meas.y)
    noisy = lt.FrequencySeries(meas.y + dy * (rng.standard_normal(1000) + 1j * rng.standard_normal(1000))
                               / np.sqrt(2), f=meas.f, dy=dy)
    fit = lt.sdomain_fit(noisy)                      # default search 2..12
    info = fit.procinfo
    assert info["order"] == 8 and list(info["orders_tried"]) == [2, 3, 4, 5, 6, 7, 8]
    assert info["chi2_dof"] <= 1 + 3 * np.sqrt(2 / info["dof"])
    strict = lt.sdomain_fit(noisy, chi2tol=0.5, max_order=9)   # unreachable: searches to max_order
    assert list(strict.procinfo["orders_tried"]) == [2, 3, 4, 5, 6, 7, 8, 9]
    with pytest.raises(ParameterError, match="chi2tol"):
        lt.sdomain_fit(noisy, chi2tol=-1.0)


def test_unstable_poles_kept_only_when_asked():
    # an unstable real pole at +1 rad/s and a stable resonance
    m = lt.ParFrac([1.0, complex(0.5, 1), complex(0.5, -1)], [1.0, complex(-0.5, 4), complex(-0.5, -4)])
    meas = m.resp(np.logspace(-2, 1.5, 300))
    free = lt.sdomain_fit(meas, min_order=3, max_order=3, stable=False)
    assert np.max(np.abs(free.resp(meas).y / meas.y - 1)) < 1e-8
    assert np.sum(free.poles.real > 0) == 1
    forced = lt.sdomain_fit(meas, min_order=3, max_order=3)
    assert np.all(forced.poles.real <= 0)
