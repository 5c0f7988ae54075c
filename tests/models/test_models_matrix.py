"""Matrix tests of transfer-function models: LTPDA pole/zero formulas over (f0, Q), conversions,
combinations, bad input and history round trips."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

import pyltpda as lt
from pyltpda.errors import ParameterError, UnitsError
from pyltpda.testing import assert_rebuilds, assert_script_replays

F0S = [1e-3, 0.05, 1.0, 37.0]
QS = [0.1, 0.3, 0.5, 0.7071, 2.0, 50.0]
FGRID = np.logspace(-4, 3, 41)


def pole_factor(f, spec):
    """LTPDA's pole factor, as written in REFERENCES.md."""
    if isinstance(spec, tuple):
        f0, q = spec
        return 1.0 - f**2 / f0**2 + 1j * f / (f0 * q)
    return 1.0 + 1j * f / spec


def reference(f, gain, poles=(), zeros=(), delay=0.0):
    h = np.full(np.shape(f), complex(gain))
    for p in poles:
        h = h / pole_factor(f, p)
    for z in zeros:
        h = h * pole_factor(f, z)
    return h * np.exp(-2j * np.pi * f * delay)


@pytest.mark.parametrize("f0", F0S)
@pytest.mark.parametrize("q", QS)
@pytest.mark.parametrize("kind", ["pole", "zero"])
def test_complex_pair_formula_grid(f0, q, kind):
    m = lt.PZModel(gain=1.0, **{kind + "s": [(f0, q)]})
    h = m.resp(FGRID).y
    ref = reference(FGRID, 1.0, **{kind + "s": [(f0, q)]})
    assert np.max(np.abs(h / ref - 1)) < 1e-12
    roots = m.poles_s if kind == "pole" else m.zeros_s
    w0 = 2 * np.pi * f0
    assert roots.size == 2
    # product and sum of the roots: ω0² and −ω0/Q, for every Q
    assert abs(np.prod(roots).real - w0**2) < 1e-12 * w0**2
    assert abs(np.sum(roots).real + w0 / q) < 1e-12 * w0 / q
    if q < 0.5:
        # splits into two real roots −ω0/(2Q) ± ω0 sqrt(1/(4Q²) − 1)
        assert np.all(roots.imag == 0)
        d = w0 * np.sqrt(1 / (4 * q * q) - 1)
        assert np.allclose(np.sort(roots.real), [-w0 / (2 * q) - d, -w0 / (2 * q) + d], rtol=1e-12)
    else:
        im = w0 * np.sqrt(1 - 1 / (4 * q * q))
        assert np.allclose(np.sort(roots.imag), [-im, im], rtol=1e-12, atol=1e-12 * w0)
        assert np.allclose(roots.real, -w0 / (2 * q), rtol=1e-12)


@pytest.mark.parametrize("f0", F0S)
@pytest.mark.parametrize("q", [0.7071, 2.0, 50.0])
def test_pair_at_f0_is_q_and_minus_90_degrees(f0, q):
    h = lt.PZModel(gain=2.5, poles=[(f0, q)]).resp([f0]).y[0]
    assert abs(abs(h) - 2.5 * q) < 1e-11 * q
    assert abs(np.angle(h, deg=True) + 90.0) < 1e-9


@pytest.mark.parametrize("f0", [*F0S, -1.0])
@pytest.mark.parametrize("kind", ["pole", "zero"])
def test_real_root_formula_and_3db_point(f0, kind):
    m = lt.PZModel(gain=1.0, **{kind + "s": [f0]})
    ref = reference(FGRID, 1.0, **{kind + "s": [f0]})
    assert np.max(np.abs(m.resp(FGRID).y / ref - 1)) < 1e-13
    h = m.resp([abs(f0)]).y[0]
    expect = 0.5 if kind == "pole" else 2.0
    assert abs(abs(h) ** 2 - expect) < 1e-12
    # 45° lag for a LHP pole / RHP zero (f0 > 0 pole, f0 < 0 zero), lead otherwise
    sign = -1 if (kind == "pole") == (f0 > 0) else 1
    assert abs(np.angle(h, deg=True) - sign * 45.0) < 1e-10
    roots = m.poles_s if kind == "pole" else m.zeros_s
    assert roots[0] == pytest.approx(-2 * np.pi * f0, rel=1e-15)


@pytest.mark.parametrize("gain", [-3.0, 1e-6, 1.0, 42.0])
@pytest.mark.parametrize("delay", [0.0, 1e-3, 0.25, 2.0])
def test_gain_is_dc_gain_and_delay_is_pure_phase(gain, delay):
    poles, zeros = [0.3, (2.0, 4.0)], [(0.7, 0.4), 5.0]
    m = lt.PZModel(gain=gain, poles=poles, zeros=zeros, delay=delay)
    f = np.concatenate([[0.0], FGRID])
    h = m.resp(f).y
    assert h[0] == pytest.approx(gain, rel=1e-15)
    assert np.max(np.abs(h / reference(f, gain, poles, zeros, delay) - 1)) < 1e-11
    nod = lt.PZModel(gain=gain, poles=poles, zeros=zeros).resp(f).y
    assert np.allclose(np.abs(h), np.abs(nod), rtol=1e-14)
    assert np.allclose(h / nod, np.exp(-2j * np.pi * f * delay), rtol=1e-12)


@pytest.mark.parametrize("f0", [0.01, 1.0, 30.0])
@pytest.mark.parametrize("q", [0.6, 3.0, 100.0])
def test_spec_round_trips_through_roots(f0, q):
    m = lt.PZModel(poles=[(f0, q), f0 / 3], zeros=[(2 * f0, q)])
    (pf, pq), = [p for p in m.poles if isinstance(p, tuple)]
    assert pf == pytest.approx(f0, rel=1e-12) and pq == pytest.approx(q, rel=1e-10)
    assert [p for p in m.poles if not isinstance(p, tuple)] == [pytest.approx(f0 / 3, rel=1e-14)]
    (zf, zq), = m.zeros
    assert zf == pytest.approx(2 * f0, rel=1e-12) and zq == pytest.approx(q, rel=1e-10)
    again = lt.PZModel(poles=m.poles, zeros=m.zeros)
    assert np.allclose(again.resp(FGRID).y, m.resp(FGRID).y, rtol=1e-9)


@pytest.mark.parametrize("f0, q", [(1.0, 0.6), (0.2, 5.0), (3.0, 40.0)])
def test_complex_s_root_equals_fq_spec(f0, q):
    w0 = 2 * np.pi * f0
    s = complex(-w0 / (2 * q), w0 * np.sqrt(1 - 1 / (4 * q * q)))
    for root in (s, s.conjugate()):
        a = lt.PZModel(poles=[root], zeros=[root / 3])
        b = lt.PZModel(poles=[(f0, q)], zeros=[(f0 / 3, q)])
        assert np.max(np.abs(a.resp(FGRID).y / b.resp(FGRID).y - 1)) < 1e-11


def test_q_infinite_is_undamped_pair():
    m = lt.PZModel(zeros=[(2.0, np.inf)])
    assert np.allclose(m.zeros_s, [2j * np.pi * 2.0, -2j * np.pi * 2.0])
    assert abs(m.resp([2.0]).y[0]) < 1e-12
    assert m.zeros[0][1] == np.inf


# -- zpk / scipy -----------------------------------------------------------------------------

@pytest.mark.parametrize("order", [1, 2, 3, 4, 5, 6, 7, 8])
@pytest.mark.parametrize("design", ["butter", "cheby1", "bessel"])
def test_from_zpk_of_analog_designs_matches_freqs_zpk(order, design):
    wc = 2 * np.pi * 1.5
    if design == "butter":
        z, p, k = signal.butter(order, wc, analog=True, output="zpk")
    elif design == "cheby1":
        z, p, k = signal.cheby1(order, 1.0, wc, analog=True, output="zpk")
    else:
        z, p, k = signal.bessel(order, wc, analog=True, output="zpk")
    m = lt.PZModel.from_zpk(z, p, k)
    w = 2 * np.pi * FGRID
    _, h = signal.freqs_zpk(z, p, k, worN=w)
    assert np.allclose(m.resp(FGRID).y, h, rtol=1e-10, atol=1e-14 * np.max(np.abs(h)))
    _z2, p2, k2 = m.zpk()
    assert np.allclose(np.sort_complex(p2), np.sort_complex(p), rtol=1e-12)
    assert k2 == pytest.approx(k, rel=1e-10)
    b, a = signal.zpk2tf(z, p, k)
    r = m.to_rational()
    assert np.allclose(r.den, a, rtol=1e-10) and np.allclose(r.num, np.trim_zeros(b, "f"), rtol=1e-10)


# -- conversions over random stable models ---------------------------------------------------

def random_model(seed):
    rng = np.random.default_rng(seed)
    npairs, nreal = int(rng.integers(0, 3)), int(rng.integers(1, 3))
    poles = [(10 ** rng.uniform(-1.5, 1), rng.uniform(0.6, 20)) for _ in range(npairs)]
    poles += [10 ** rng.uniform(-1.5, 1) for _ in range(nreal)]
    nz = int(rng.integers(0, 2 * npairs + nreal))
    zeros = [10 ** rng.uniform(-1.5, 1) * rng.choice([-1, 1]) for _ in range(nz)]
    return lt.PZModel(gain=10 ** rng.uniform(-1, 1) * rng.choice([-1, 1]), poles=poles, zeros=zeros,
                      delay=float(rng.uniform(0, 0.1)), iunits="V", ounits="m")


CONVERSIONS = {
    "rat": lambda m: m.to_rational(),
    "pf": lambda m: m.to_parfrac(),
    "rat-pz": lambda m: m.to_rational().to_pzmodel(),
    "pf-pz": lambda m: m.to_parfrac().to_pzmodel(),
    "rat-pf": lambda m: m.to_rational().to_parfrac(),
    "pf-rat": lambda m: m.to_parfrac().to_rational(),
    "pf-rat-pz": lambda m: m.to_parfrac().to_rational().to_pzmodel(),
    "rat-pf-pz": lambda m: m.to_rational().to_parfrac().to_pzmodel(),
}


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("path", list(CONVERSIONS))
def test_conversion_paths_preserve_response(seed, path):
    m = random_model(seed)
    f = np.logspace(-3, 2, 60)
    h = m.resp(f).y
    c = CONVERSIONS[path](m)
    hc = c.resp(f).y
    # partial fractions sum terms that cancel where the response rolls off: compare to its scale
    tol = 1e-10 * np.maximum(np.abs(h), 1e-6 * np.max(np.abs(h)))
    assert np.all(np.abs(hc - h) <= tol), path
    assert c.delay == m.delay and c.iunits == m.iunits and c.ounits == m.ounits
    assert c.order == m.order


@pytest.mark.parametrize("seed", range(6))
def test_pz_to_rational_to_pz_recovers_roots_and_gain(seed):
    m = random_model(seed)
    back = m.to_rational().to_pzmodel()
    assert np.allclose(np.sort_complex(back.poles_s), np.sort_complex(m.poles_s), rtol=1e-8)
    assert np.allclose(np.sort_complex(back.zeros_s), np.sort_complex(m.zeros_s), rtol=1e-8)
    assert back.gain == pytest.approx(m.gain, rel=1e-9)


@pytest.mark.parametrize("num, den", [([1.0], [1.0, 1.0]), ([2.0, 1.0], [1.0, 3.0, 2.0]),
                                      ([1.0, 0.0, 4.0], [1.0, 1.0, 4.0]), ([3.0], [1.0, 6.0, 11.0, 6.0])])
def test_rational_parfrac_equal_scipy_residue(num, den):
    r = lt.Rational(num, den)
    pf = r.to_parfrac()
    res, poles, k = signal.residue(num, den)
    order = np.argsort(poles.real + 1e-3 * poles.imag)
    order2 = np.argsort(pf.poles.real + 1e-3 * pf.poles.imag)
    assert np.allclose(pf.poles[order2], poles[order], rtol=1e-10)
    assert np.allclose(pf.residues[order2], res[order], rtol=1e-10)
    assert np.allclose(pf.direct if pf.direct.size else [0.0], k if len(k) else [0.0], atol=1e-12)
    f = np.logspace(-2, 1, 30)
    _, h = signal.freqs(num, den, worN=2 * np.pi * f)
    assert np.allclose(r.resp(f).y, h, rtol=1e-13)
    assert np.allclose(pf.resp(f).y, h, rtol=1e-10)


# -- series / parallel / inverse / simplify ---------------------------------------------------

TYPES = {"pz": lambda m: m, "rat": lambda m: m.to_rational(), "pf": lambda m: m.to_parfrac()}


@pytest.mark.parametrize("ta", list(TYPES))
@pytest.mark.parametrize("tb", list(TYPES))
def test_series_every_type_pair(ta, tb):
    a = lt.PZModel(gain=2.0, poles=[(1.0, 3.0)], zeros=[0.2], iunits="V", ounits="N", delay=0.01)
    b = lt.PZModel(gain=-0.5, poles=[0.5, 4.0], iunits="N", ounits="m", delay=0.03)
    c = TYPES[ta](a) * TYPES[tb](b)
    assert type(c) is type(TYPES[ta](a))
    f = np.logspace(-2, 1.5, 40)
    assert np.allclose(c.resp(f).y, a.resp(f).y * b.resp(f).y, rtol=1e-9)
    assert c.iunits == lt.parse_unit("V") and c.ounits == lt.parse_unit("m")
    assert c.delay == pytest.approx(0.04, rel=1e-15)
    assert c.order == 4


@pytest.mark.parametrize("ta", list(TYPES))
@pytest.mark.parametrize("tb", list(TYPES))
def test_parallel_every_type_pair(ta, tb):
    a = lt.PZModel(gain=2.0, poles=[(1.0, 3.0)], zeros=[0.2], iunits="V", ounits="m", delay=0.02)
    b = lt.PZModel(gain=-0.5, poles=[0.5, 4.0], zeros=[1.0], iunits="V", ounits="m", delay=0.02)
    c = TYPES[ta](a) + TYPES[tb](b)
    assert type(c) is type(TYPES[ta](a))
    f = np.logspace(-2, 1.5, 40)
    ha, hb = a.resp(f).y, b.resp(f).y
    assert np.all(np.abs(c.resp(f).y - (ha + hb)) <= 1e-9 * (np.abs(ha) + np.abs(hb)))
    assert c.delay == 0.02 and c.order == 4


@pytest.mark.parametrize("t", list(TYPES))
@pytest.mark.parametrize("g", [-2.0, 0.5, 3])
def test_gain_multiplication_every_type(t, g):
    a = TYPES[t](lt.PZModel(gain=1.5, poles=[(1.0, 2.0), 0.3], zeros=[0.1], iunits="V", ounits="m"))
    f = np.logspace(-2, 1, 20)
    for c in (a * g, g * a):
        assert np.allclose(c.resp(f).y, g * a.resp(f).y, rtol=1e-13)
        assert c.iunits == a.iunits and c.ounits == a.ounits
    assert np.allclose((a / g).resp(f).y, a.resp(f).y / g, rtol=1e-13)


@pytest.mark.parametrize("t", list(TYPES))
def test_inverse_every_type(t):
    m = lt.PZModel(gain=2.0, poles=[(1.0, 3.0), 0.3], zeros=[0.1, (2.0, 0.8)], iunits="V",
                   ounits="m", delay=0.05)
    a = TYPES[t](m)
    inv = a.inverse()
    f = np.logspace(-2, 1, 30)
    assert np.allclose(inv.resp(f).y * a.resp(f).y, 1.0, rtol=1e-9)
    assert inv.iunits == a.ounits and inv.ounits == a.iunits and inv.delay == -0.05
    assert np.allclose(inv.inverse().resp(f).y, a.resp(f).y, rtol=1e-8)
    # a / b is a * inverse(b): identity model
    assert np.allclose((a / a).resp(f).y, 1.0, rtol=1e-8)


def test_unit_chaining_of_a_three_stage_chain():
    a = lt.PZModel(poles=[1.0], iunits="V", ounits="A")
    b = lt.Rational([2.0], [1.0, 1.0], iunits="A", ounits="N")
    c = lt.ParFrac([1.0], [-3.0], iunits="N", ounits="m")
    chain = a * b * c
    assert chain.iunits == lt.parse_unit("V") and chain.ounits == lt.parse_unit("m")
    assert chain.resp([1.0]).yunits == lt.parse_unit("m / V")
    with pytest.raises(UnitsError, match=r"ounits of the first model \[m\] != iunits of the second \[V\]"):
        (a * b * c).series(a)
    with pytest.raises(UnitsError, match="equal units"):
        a + b


@pytest.mark.parametrize("t", list(TYPES))
@pytest.mark.parametrize("eps", [0.0, 1e-12, 1e-10])
def test_simplify_cancels_every_type(t, eps):
    m = lt.PZModel(gain=3.0, poles=[0.5, (2.0, 5.0), 8.0], zeros=[(2.0, 5.0 * (1 + eps)), 0.05])
    s = TYPES[t](m).simplify(tol=1e-6)
    assert s.order == 2
    f = np.logspace(-2, 1.5, 30)
    assert np.allclose(s.resp(f).y, m.resp(f).y, rtol=1e-6)
    z, p, _ = s.zpk()
    assert len(z) == 1 and len(p) == 2


def test_simplify_keeps_distinct_roots():
    m = lt.PZModel(poles=[1.0, 2.0], zeros=[1.1])
    s = m.simplify(tol=1e-3)
    assert s.order == 2 and len(s.zeros) == 1
    with pytest.raises(ParameterError, match="tol=-1"):
        m.simplify(tol=-1.0)


# -- hypothesis ------------------------------------------------------------------------------

@settings(max_examples=40, deadline=None)
@given(st.floats(0.01, 10.0), st.floats(0.05, 100.0), st.floats(-10, 10).filter(lambda g: abs(g) > 1e-3),
       st.floats(0.0, 1.0), st.floats(1e-3, 100.0))
def test_single_pair_matches_formula(f0, q, gain, delay, f):
    m = lt.PZModel(gain=gain, poles=[(f0, q)], zeros=[f0 * 1.7], delay=delay)
    h = m.resp([f]).y[0]
    ref = reference(np.array([f]), gain, [(f0, q)], [f0 * 1.7], delay)[0]
    assert abs(h / ref - 1) < 1e-10


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(st.floats(0.05, 5), st.floats(0.6, 20)), min_size=1, max_size=2),
       st.lists(st.floats(0.05, 5), min_size=1, max_size=2))
def test_parfrac_round_trip_property(pairs, reals):
    m = lt.PZModel(gain=1.0, poles=pairs + reals, zeros=reals[:1])
    f = np.logspace(-2, 1, 25)
    h = m.resp(f).y
    back = m.to_parfrac().to_pzmodel()
    assert np.max(np.abs(back.resp(f).y - h)) < 1e-8 * np.max(np.abs(h))


# -- bad input ------------------------------------------------------------------------------

@pytest.mark.parametrize("spec, match", [
    ([(1.0, 0.0)], r"Q=0\.0 must be > 0"),
    ([(1.0, -0.5)], r"Q=-0\.5 must be > 0"),
    ([(np.inf, 2.0)], r"f=inf must be finite"),
    ([(np.nan, 2.0)], r"f=nan must be finite"),
    ([(1.0, np.nan)], r"Q=nan"),
    ([np.inf], r"\[0\]=inf: frequency must be finite"),
    ([-np.inf], r"frequency must be finite"),
    ([complex(1, np.nan)], r"a root must be finite"),
    ([(1.0, 2.0, 3.0)], r"give f, \(f, Q\) or a complex"),
    ([True], r"give f \(Hz\)"),
    ([None], r"give f \(Hz\)"),
    ([(complex(1, 1), 2.0)], r"an \(f, Q\) pair must be real"),
])
@pytest.mark.parametrize("kind", ["poles", "zeros"])
def test_bad_root_specs(spec, match, kind):
    with pytest.raises(ParameterError, match=match) as exc:
        lt.PZModel(**{kind: spec})
    assert kind in str(exc.value)


@pytest.mark.parametrize("kwargs, match", [
    ({"gain": np.nan}, r"gain=nan must be finite"),
    ({"gain": "big"}, r"gain='big' must be a real number"),
    ({"delay": np.inf}, r"delay=inf must be finite"),
    ({"delay": "1s"}, r"delay='1s' must be a real number"),
])
def test_bad_scalars(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        lt.PZModel(poles=[1.0], **kwargs)


@pytest.mark.parametrize("call, match", [
    (lambda: lt.Rational([1.0], [0.0]), "den="),
    (lambda: lt.Rational([1.0], [1.0, np.inf]), "den=.*non-finite"),
    (lambda: lt.Rational([[1.0, 2.0]], [1.0]), "num=.*1-D"),
    (lambda: lt.Rational([1j], [1.0]), "num=.*real"),
    (lambda: lt.Rational([1.0], [1.0], delay=np.nan), "delay=nan"),
    (lambda: lt.ParFrac([1.0], [np.nan]), "poles=.*non-finite"),
    (lambda: lt.ParFrac([np.inf], [-1.0]), "residues=.*non-finite"),
    (lambda: lt.ParFrac([1j], [-1.0]), r"residues\[0\].*must be real"),
    (lambda: lt.ParFrac([1 + 1j, 1 + 1j], [complex(-1, 1), complex(-1, -1)]), "no conjugate partner"),
    (lambda: lt.ParFrac([1.0], [-1.0], [np.nan]), "direct=.*non-finite"),
    (lambda: lt.PZModel.from_zpk([], [complex(-1, 1)], 1.0), "not closed under complex conjugation"),
    (lambda: lt.PZModel.from_zpk([], [-1.0], np.inf), "k=inf"),
    (lambda: lt.PZModel(gain=0.0, poles=[1.0]).inverse(), "gain=0"),
    (lambda: lt.Rational([0.0], [1.0, 1.0]).inverse(), "num=0"),
    (lambda: lt.PZModel(poles=[1.0]) * np.inf, "b=inf must be a finite gain"),
    (lambda: lt.PZModel(poles=[1.0]).series("x"), "b must be a PZModel, Rational or ParFrac, got str"),
    (lambda: lt.models.to_rational(3.0), "model must be a PZModel, Rational or ParFrac, got float"),
    (lambda: lt.PZModel(poles=[1.0]).resp(f=[-1.0]), "non-negative"),
    (lambda: lt.PZModel(poles=[1.0]).resp(f=[]), r"f=\[\] gives no frequencies"),
    (lambda: lt.PZModel(poles=[1.0]).resp(f1=0.0), "f1=0.0 must be a positive"),
    (lambda: lt.PZModel(poles=[1.0]).resp(f1=2.0, f2=1.0), r"f2=1.0 must be > f1=2.0"),
    (lambda: lt.PZModel(poles=[1.0]).resp(nf=1), "nf=1 must be an integer >= 2"),
])
def test_bad_model_input(call, match):
    with pytest.raises(ParameterError, match=match):
        call()


# -- history ---------------------------------------------------------------------------------

def _models():
    m = lt.PZModel(gain=-2.0, poles=[(1.0, 0.3), (3.0, 8.0), 0.0], zeros=[-0.5], delay=0.2,
                   iunits="V", ounits="m", name="m", description="d")
    return {
        "pz": m,
        "zpk": lt.PZModel.from_zpk([-1.0], [complex(-1, 2), complex(-1, -2)], 3.0),
        "rat": lt.Rational([1.0, 2.0], [1.0, 0.5, 9.0], delay=0.1, iunits="N", ounits="m"),
        "pf": lt.ParFrac([1.0, 2.0, complex(1, 1), complex(1, -1)], [-1.0, -1.0, complex(-2, 3),
                                                                      complex(-2, -3)], [0.3]),
        "to_rat": m.to_rational(), "to_pf": m.to_parfrac(), "to_pz": m.to_rational().to_pzmodel(),
        "series": m * lt.PZModel(poles=[2.0], iunits="m", ounits="s"),
        "parallel": m + m, "inverse": m.inverse(), "simplify": m.simplify(),
        "gain": 3.0 * m, "resp": m.resp(f1=0.1, f2=10.0, nf=20),
    }


@pytest.mark.parametrize("which", list(_models()))
def test_rebuild_script_and_save_load(which, tmp_path):
    obj = _models()[which]
    assert_rebuilds(obj)
    assert_script_replays(obj)
    path = tmp_path / f"{which}.lt"
    obj.save(path)
    back = lt.load(path)
    assert back.equals(back) and back.equals(obj)
    assert not obj.differences(back)


@pytest.mark.parametrize("t", list(TYPES))
@pytest.mark.parametrize("g", [np.int64(4), np.float64(0.5), np.float32(2.0), 3])
def test_numpy_scalar_gains_every_type(t, g):
    a = TYPES[t](lt.PZModel(gain=1.5, poles=[(1.0, 2.0)], zeros=[0.1], iunits="V", ounits="m"))
    f = np.logspace(-2, 1, 10)
    assert np.allclose((a / g).resp(f).y, a.resp(f).y / float(g), rtol=1e-13)
    assert np.allclose((a * g).resp(f).y, a.resp(f).y * float(g), rtol=1e-13)
    assert (a / g).iunits == a.iunits and (a / g).ounits == a.ounits


@settings(max_examples=40, deadline=None)
@given(st.floats(1e-3, 100.0), st.floats(0.01, 0.499))
def test_low_q_pair_is_two_real_roots_property(f0, q):
    m = lt.PZModel(poles=[(f0, q)])
    w0 = 2 * np.pi * f0
    assert np.all(m.poles_s.imag == 0) and np.all(m.poles_s.real < 0)
    a, b = sorted(m.poles_s.real)
    assert a * b == pytest.approx(w0**2, rel=1e-10)
    assert a + b == pytest.approx(-w0 / q, rel=1e-10)
    # the accessor gives back the pair as typed (poles_s holds the two real roots)
    assert m.poles == [(f0, q)]
    # a model made from these roots describes them as two real poles (f = |root| / 2π)
    z, p, k = m.zpk()
    assert sorted(lt.PZModel.from_zpk(z, p, k).poles) == pytest.approx(
        sorted([-a / (2 * np.pi), -b / (2 * np.pi)]), rel=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_zpk_gain_matches_scipy_freqs_zpk(seed):
    m = random_model(seed)
    z, p, k = m.zpk()
    f = np.logspace(-2, 1.5, 30)
    _, h = signal.freqs_zpk(z, p, k, worN=2 * np.pi * f)
    assert np.allclose(m.resp(f).y, h * np.exp(-2j * np.pi * f * m.delay), rtol=1e-10)
    # k = gain Π(−p)/Π(−z) over the non-origin roots
    assert k == pytest.approx(m.gain * np.prod(-p).real / np.prod(-z).real, rel=1e-12)


@pytest.mark.parametrize("spec, band", [
    ({"poles": [1.0]}, (0.1, 10.0)),
    ({"poles": [(2.0, 3.0)], "zeros": [0.05]}, (0.005, 20.0)),
    ({"poles": [0.0]}, (1e-3, 1e3)),
    ({}, (1e-3, 1e3)),
])
@pytest.mark.parametrize("t", list(TYPES))
def test_default_response_band(spec, band, t):
    m = TYPES[t](lt.PZModel(**spec))
    r = m.resp(nf=7)
    assert r.f[0] == pytest.approx(band[0], rel=1e-9) and r.f[-1] == pytest.approx(band[1], rel=1e-9)
    assert np.allclose(np.diff(np.log(r.f)), np.log(band[1] / band[0]) / 6, rtol=1e-9)
