"""Matrix tests of vector fitting: recovery of low-order s- and z-domain models across weights, orders
and direct terms; the reported fit figures recomputed independently; bad input; history."""

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pyltpda as lt
from pyltpda.errors import ParameterError
from pyltpda.testing import assert_rebuilds, assert_script_replays

S_MODELS = {
    "real1": lt.PZModel(gain=2.0, poles=[0.5]),
    "pair": lt.PZModel(gain=1.0, poles=[(1.0, 5.0)]),
    "pair_zero": lt.PZModel(gain=-3.0, poles=[(0.3, 0.9)], zeros=[1.0]),
    "pair_real": lt.PZModel(gain=0.5, poles=[(2.0, 10.0), 0.1], zeros=[0.4]),
    "two_pairs": lt.PZModel(gain=1.0, poles=[(0.2, 3.0), (3.0, 20.0)], zeros=[(1.0, 2.0), 5.0]),
    "split_q": lt.PZModel(gain=4.0, poles=[(1.0, 0.3)], zeros=[2.0]),
}
def match(a, b):
    """Index into b of the nearest element for each of a (one-to-one)."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    left = list(range(b.size))
    idx = []
    for x in a:
        j = min(left, key=lambda k: abs(b[k] - x))
        left.remove(j)
        idx.append(j)
    return np.asarray(idx, dtype=int)


def same_roots(a, b, rtol):
    j = match(a, b)
    return bool(np.all(np.abs(np.asarray(a) - np.asarray(b)[j]) <= rtol * np.abs(np.asarray(b)[j]) + 1e-12))


WEIGHTS = ["ones", "1/abs", "1/sqrt(abs)", "auto", "array"]


def _weights(name, meas):
    if name == "array":
        return 1.0 / (1.0 + np.abs(meas.y))
    return name


@pytest.mark.parametrize("weights", WEIGHTS)
@pytest.mark.parametrize("which", list(S_MODELS))
def test_sdomain_recovers_low_order_models(which, weights):
    m = S_MODELS[which]
    meas = m.resp(np.logspace(-2.5, 1.5, 150))
    fit = lt.sdomain_fit(meas, min_order=m.order, max_order=m.order, weights=_weights(weights, meas))
    assert isinstance(fit, lt.ParFrac) and fit.order == m.order
    assert np.max(np.abs(fit.resp(meas).y / meas.y - 1)) < 1e-8
    assert same_roots(fit.poles, m.poles_s, 1e-7)
    assert np.all(fit.poles.real < 0)
    info = fit.procinfo
    assert info["order"] == m.order and info["relerr"] < 1e-9
    # the residues are the model's own: compare with the exact partial fractions
    pf = m.to_parfrac()
    j = match(fit.poles, pf.poles)
    assert np.allclose(fit.residues, pf.residues[j], rtol=1e-6, atol=1e-9 * np.max(np.abs(pf.residues)))


@pytest.mark.parametrize("weights", ["ones", "1/abs", "array"])
@pytest.mark.parametrize("which", list(S_MODELS))
def test_reported_fit_figures_recomputed(which, weights):
    m = S_MODELS[which]
    meas = m.resp(np.logspace(-2, 1, 80))
    # one order short of the model, so the errors are not rounding noise
    order = max(m.order - 1, 1)
    w = _weights(weights, meas)
    fit = lt.sdomain_fit(meas, min_order=order, max_order=order, weights=w, fittol=0.0)
    r = meas.y - fit.resp(meas).y
    ww = {"ones": np.ones(80), "1/abs": 1 / np.abs(meas.y)}.get(weights, w)
    info = fit.procinfo
    assert info["mse"] == pytest.approx(np.mean(np.abs(r) ** 2), rel=1e-6, abs=1e-28)
    relerr = np.sqrt(np.sum(np.abs(ww * r) ** 2) / np.sum(np.abs(ww * meas.y) ** 2))
    assert info["relerr"] == pytest.approx(relerr, rel=1e-6, abs=1e-14)
    assert info["dof"] == 2 * 80 - (2 * order + 1)
    assert list(info["orders_tried"]) == [order] and len(info["mse_per_order"]) == 1
    assert 1 <= info["iterations"] <= 50


@pytest.mark.parametrize("d", [0.0, 0.25, -2.0])
def test_direct_term_recovered(d):
    p = complex(-1.0, 6.0)
    m = lt.ParFrac([3.0, complex(1, 2), complex(1, -2)], [-0.5, p, p.conjugate()], [d] if d else [])
    meas = m.resp(np.logspace(-2, 1.5, 120))
    fit = lt.sdomain_fit(meas, min_order=3, max_order=3)
    assert np.max(np.abs(fit.resp(meas).y - meas.y)) < 1e-9 * np.max(np.abs(meas.y))
    got = fit.direct[0] if fit.direct.size else 0.0
    assert got == pytest.approx(d, abs=1e-9)
    if d:
        # without the direct term a proper model with a constant part cannot be fitted exactly
        nod = lt.sdomain_fit(meas, min_order=3, max_order=3, direct=False)
        assert nod.direct.size == 0
        assert nod.procinfo["relerr"] > 1e-4
        assert nod.procinfo["dof"] == 2 * 120 - 6


@pytest.mark.parametrize("which", ["pair", "pair_real", "two_pairs"])
def test_order_search_stops_at_the_true_order(which):
    m = S_MODELS[which]
    meas = m.resp(np.logspace(-2.5, 1.5, 150))
    fit = lt.sdomain_fit(meas, min_order=1, max_order=m.order + 3, fittol=1e-9)
    assert fit.procinfo["order"] == m.order
    assert list(fit.procinfo["orders_tried"]) == list(range(1, m.order + 1))
    mses = fit.procinfo["mse_per_order"]
    assert mses[-1] < 1e-16 * np.max(np.abs(meas.y)) ** 2 + 1e-20 and mses[-1] < min(mses[:-1])


@pytest.mark.parametrize("which", ["pair_zero", "two_pairs"])
def test_fit_units(which):
    m = S_MODELS[which]
    meas = lt.FrequencySeries(m.resp(np.logspace(-2, 1, 60)).y, f=np.logspace(-2, 1, 60), yunits="m / V")
    fit = lt.sdomain_fit(meas, min_order=m.order, max_order=m.order, iunits="V", ounits="m")
    assert fit.iunits == lt.parse_unit("V") and fit.ounits == lt.parse_unit("m")
    default = lt.sdomain_fit(meas, min_order=m.order, max_order=m.order)
    assert default.ounits == lt.parse_unit("m / V") and default.units == lt.parse_unit("m / V")
    bank = lt.zdomain_fit(lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0).resp(np.linspace(0, 5, 60)), fs=10.0,
                          min_order=2, max_order=2, iunits="V", ounits="m")
    assert bank.iunits == lt.parse_unit("V") and bank.ounits == lt.parse_unit("m")


# -- z domain ---------------------------------------------------------------------------------

Z_TARGETS = [("lowpass", "butter", 1.0), ("lowpass", "cheby1", 1.0), ("highpass", "butter", 2.0),
             ("highpass", "ellip", 2.0)]


@pytest.mark.parametrize("order", [1, 2, 3, 4])
@pytest.mark.parametrize("kind, ftype, fc", Z_TARGETS)
def test_zdomain_recovers_iir_designs(kind, ftype, fc, order):
    fs = 10.0
    target = getattr(lt.MIIR, kind)(order=order, fc=fc, fs=fs, type=ftype, ripple=1.0, attenuation=40.0)
    meas = target.resp(np.linspace(0.0, 5.0, 120))
    bank = lt.zdomain_fit(meas, fs=fs, min_order=order, max_order=order, weights="ones")
    assert isinstance(bank, lt.FilterBank) and bank.mode == "parallel"
    assert np.max(np.abs(bank.resp(meas).y - meas.y)) < 1e-8
    tp = target.zpk()[1]
    tp = tp[np.abs(tp) > 1e-12]                       # padding sections of odd orders put poles at 0
    assert same_roots(bank.procinfo["poles"], tp, 1e-6)
    # one section per real pole / pair, plus the direct term
    npairs = int(np.sum(tp.imag > 1e-12))
    nreal = order - 2 * npairs
    assert len(bank) in (npairs + nreal, npairs + nreal + 1)
    x = lt.TimeSeries(np.random.default_rng(order).standard_normal(200), fs=fs)
    assert np.allclose(x.filter(bank).y, x.filter(target).y, atol=1e-7)


@pytest.mark.parametrize("weights", WEIGHTS)
def test_zdomain_weights(weights):
    fs = 20.0
    target = lt.MIIR.bandpass(order=1, fc=(1.0, 3.0), fs=fs)
    meas = target.resp(np.linspace(0.05, 9.5, 150))
    bank = lt.zdomain_fit(meas, fs=fs, min_order=2, max_order=2, weights=_weights(weights, meas))
    assert np.max(np.abs(bank.resp(meas).y / meas.y - 1)) < 1e-8
    assert np.all(np.abs(bank.procinfo["poles"]) < 1)
    assert bank.procinfo["relerr"] < 1e-9


def test_zdomain_sections_layout():
    fs = 10.0
    target = lt.MIIR.lowpass(order=3, fc=1.0, fs=fs)
    meas = target.resp(np.linspace(0.0, 5.0, 100))
    bank = lt.zdomain_fit(meas, fs=fs, min_order=3, max_order=3)
    poles, res = bank.procinfo["poles"], bank.procinfo["residues"]
    # sections: r/(z − p) for a real pole, r/(z − p) + conj for a pair, and the constant
    z = np.exp(2j * np.pi * meas.f / fs)
    rebuilt = sum(r / (z - p) for r, p in zip(res, poles, strict=True))
    const = [s for s in bank.filters if s.name == "direct"]
    if const:
        rebuilt = rebuilt + const[0].sos[0, 0]
    assert np.allclose(rebuilt, bank.resp(meas).y, atol=1e-12)


# -- hypothesis -------------------------------------------------------------------------------

@settings(max_examples=15, deadline=None)
@given(st.floats(0.05, 5.0), st.floats(0.6, 30.0), st.floats(0.05, 5.0), st.floats(-5, 5).filter(lambda g: abs(g) > 0.05))
def test_sdomain_recovers_pair_plus_real_pole(f0, q, f1, gain):
    m = lt.PZModel(gain=gain, poles=[(f0, q), f1])
    meas = m.resp(np.logspace(-3, 2, 100))
    fit = lt.sdomain_fit(meas, min_order=3, max_order=3, weights="1/abs")
    assert np.max(np.abs(fit.resp(meas).y / meas.y - 1)) < 1e-7


# -- bad input --------------------------------------------------------------------------------

MEAS = lt.PZModel(poles=[1.0]).resp(f1=0.1, f2=4.0, nf=30)


@pytest.mark.parametrize("kw, match", [
    ({"min_order": 0}, r"min_order=0 must be an integer >= 1"),
    ({"min_order": 1.5}, r"min_order=1.5 must be an integer"),
    ({"max_order": True}, r"max_order=True must be an integer"),
    ({"n_iter": 0}, r"n_iter=0 must be an integer in \[1, 1000\]"),
    ({"min_order": 4, "max_order": 3}, r"max_order=3 must be >= min_order=4"),
    ({"max_order": 201}, r"max_order=201 is too high"),
    ({"max_order": 15}, r"30 frequencies are too few for max_order=15 \(need at least 32\)"),
    ({"fittol": -1.0}, r"fittol=-1.0 must be >= 0"),
    ({"msevartol": np.nan}, r"msevartol=nan must be finite"),
    ({"fittol": "tight"}, r"fittol='tight'"),
    ({"weights": "1/x"}, r"weights='1/x' must be one of"),
    ({"weights": np.ones(29)}, r"weights must be 30 finite non-negative numbers"),
    ({"weights": -np.ones(30)}, r"weights must be 30 finite"),
    ({"weights": np.full(30, np.inf)}, r"weights must be 30 finite"),
    ({"weights": np.zeros(30)}, r"weights are all zero"),
    ({"chi2tol": 0.0}, r"chi2tol=0.0 must be a positive number"),
    ({"chi2tol": True}, r"chi2tol=True"),
])
@pytest.mark.parametrize("fn", ["sdomain_fit", "zdomain_fit"])
def test_bad_fit_parameters(fn, kw, match):
    extra = {"fs": 10.0} if fn == "zdomain_fit" else {}
    with pytest.raises(ParameterError, match=match) as exc:
        getattr(lt, fn)(MEAS, **extra, **{"max_order": 3, **kw})
    assert fn in str(exc.value) or "chi2tol" in str(exc.value)


@pytest.mark.parametrize("fn", ["sdomain_fit", "zdomain_fit"])
def test_bad_fit_data(fn):
    extra = {"fs": 10.0} if fn == "zdomain_fit" else {}
    bad = lt.FrequencySeries(np.r_[np.nan, np.ones(29)], f=MEAS.f)
    with pytest.raises(ParameterError, match=rf"{fn}: the response contains non-finite values"):
        getattr(lt, fn)(bad, max_order=3, **extra)
    zero = lt.FrequencySeries(np.r_[0.0, np.ones(29)], f=MEAS.f)
    for w in ("1/abs", "1/sqrt(abs)"):
        with pytest.raises(ParameterError, match=re.escape(f"weights={w!r} needs a response without zeros")):
            getattr(lt, fn)(zero, max_order=3, weights=w, **extra)
    with pytest.raises(ParameterError, match=rf"{fn}: fseries must be a FrequencySeries, got PZModel"):
        getattr(lt, fn)(lt.PZModel(poles=[1.0]), **extra)


@pytest.mark.parametrize("fs, match", [(0.0, "fs=0.0"), (-10.0, "fs=-10.0"), (np.nan, "fs=nan"),
                                       (6.0, r"frequencies up to 4 Hz exceed fs/2=3 Hz")])
def test_bad_zdomain_fs(fs, match):
    with pytest.raises(ParameterError, match=match):
        lt.zdomain_fit(MEAS, fs=fs, max_order=3)


# -- history ---------------------------------------------------------------------------------

def _fits():
    m = S_MODELS["pair_real"]
    meas = m.resp(np.logspace(-2, 1, 60))
    rng = np.random.default_rng(2)
    dy = 0.01 * np.abs(meas.y)
    noisy = lt.FrequencySeries(meas.y + dy * (rng.standard_normal(60) + 1j * rng.standard_normal(60)) / 2**0.5,
                               f=meas.f, dy=dy)
    target = lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0)
    zmeas = target.resp(np.linspace(0, 5, 60))
    return {
        "s": lt.sdomain_fit(meas, min_order=3, max_order=3, name="s"),
        "s_search": lt.sdomain_fit(meas, min_order=1, max_order=5, weights="1/abs"),
        "s_noisy": lt.sdomain_fit(noisy, min_order=2, max_order=4),
        "s_nodirect": lt.sdomain_fit(meas, min_order=3, max_order=3, direct=False, stable=False),
        "z": lt.zdomain_fit(zmeas, fs=10.0, min_order=2, max_order=2),
        "z_weights": lt.zdomain_fit(zmeas, fs=10.0, min_order=2, max_order=2, weights=np.ones(60)),
        "z_filtered": lt.TimeSeries.randn(fs=10.0, nsecs=5.0, seed=1).filter(
            lt.zdomain_fit(zmeas, fs=10.0, min_order=2, max_order=2)),
    }


@pytest.mark.parametrize("which", list(_fits()))
def test_fit_rebuild_script_save_load(which, tmp_path):
    obj = _fits()[which]
    assert_rebuilds(obj)
    assert_script_replays(obj)
    obj.save(tmp_path / "fit.lt")
    back = lt.load(tmp_path / "fit.lt")
    assert back.equals(obj) and not back.differences(obj)
