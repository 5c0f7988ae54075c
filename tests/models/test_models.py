"""Transfer-function models: LTPDA conventions, conversions, combinations, history."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import signal

import pyltpda as lt
from pyltpda.errors import ParameterError, UnitsError
from pyltpda.testing import assert_rebuilds, assert_script_replays


def ltpda_reference(f, gain, poles, zeros, delay=0.0):
    """LTPDA's documented pz factors, written out independently."""
    f = np.asarray(f, dtype=float)
    h = np.full(f.shape, complex(gain))
    for p in poles:
        if isinstance(p, tuple):
            f0, q = p
            h /= 1 - f**2 / f0**2 + 1j * f / (f0 * q)
        else:
            h /= 1 + 1j * f / p
    for z in zeros:
        if isinstance(z, tuple):
            f0, q = z
            h *= 1 - f**2 / f0**2 + 1j * f / (f0 * q)
        else:
            h *= 1 + 1j * f / z
    return h * np.exp(-2j * np.pi * f * delay)


def test_real_pole_at_1hz():
    r = lt.PZModel(gain=1.0, poles=[1.0]).resp([1.0])
    assert abs(abs(r.y[0]) - 1 / np.sqrt(2)) < 1e-12
    assert abs(np.degrees(np.angle(r.y[0])) + 45.0) < 1e-12


def test_complex_pair_magnitude_is_q():
    r = lt.PZModel(gain=1.0, poles=[(1.0, 10.0)]).resp([1.0])
    assert abs(abs(r.y[0]) - 10.0) < 1e-12
    assert abs(np.degrees(np.angle(r.y[0])) + 90.0) < 1e-10


def test_delay_adds_minus_36_degrees_at_1hz():
    f = [0.3, 1.0, 2.0]
    a = lt.PZModel(gain=2.0, poles=[(1.5, 3.0)], zeros=[0.2]).resp(f)
    b = lt.PZModel(gain=2.0, poles=[(1.5, 3.0)], zeros=[0.2], delay=0.1).resp(f)
    dphi = np.degrees(np.angle(b.y / a.y))
    assert abs(dphi[1] + 36.0) < 1e-10
    assert np.allclose(np.abs(b.y), np.abs(a.y), rtol=1e-14)


def test_response_matches_ltpda_formula_and_scipy():
    poles = [1.0, (3.0, 5.0), (0.2, 0.7), 12.0]
    zeros = [0.5, (2.0, 20.0)]
    m = lt.PZModel(gain=3.5, poles=poles, zeros=zeros, delay=0.01, iunits="V", ounits="m")
    f = np.logspace(-3, 2, 200)
    r = m.resp(f)
    assert np.allclose(r.y, ltpda_reference(f, 3.5, poles, zeros, 0.01), rtol=1e-12, atol=0)
    z, p, k = m.zpk()
    _, h = signal.freqs_zpk(z, p, k, worN=2 * np.pi * f)
    assert np.allclose(r.y, h * np.exp(-2j * np.pi * f * 0.01), rtol=1e-10)
    assert r.yunits == lt.parse_unit("m V^-1")
    assert np.array_equal(r.f, f)


def test_q_below_half_splits_into_two_real_roots():
    m = lt.PZModel(poles=[(1.0, 0.3)])
    assert np.all(m.poles_s.imag == 0)
    assert np.isclose(np.prod(m.poles_s).real, (2 * np.pi) ** 2, rtol=1e-12)
    f = np.array([0.1, 1.0, 3.0])
    assert np.allclose(m.resp(f).y, ltpda_reference(f, 1.0, [(1.0, 0.3)], []), rtol=1e-12)


def test_complex_s_roots_and_accessors():
    w0, q = 2 * np.pi * 2.0, 4.0
    s = complex(-w0 / (2 * q), w0 * np.sqrt(1 - 1 / (4 * q * q)))
    a = lt.PZModel(poles=[s])
    b = lt.PZModel(poles=[(2.0, 4.0)])
    assert np.allclose(a.poles_s, b.poles_s, rtol=1e-14)
    (f0, qq), = a.poles
    assert abs(f0 - 2.0) < 1e-12 and abs(qq - 4.0) < 1e-12
    # right-half-plane real zero is a negative frequency (LTPDA's sign)
    m = lt.PZModel(zeros=[-1.0])
    assert m.zeros_s[0].real > 0 and m.zeros == [-1.0]


def test_roots_at_origin_are_integrators():
    m = lt.PZModel(gain=1.0, poles=[0.0])
    r = m.resp([0.5, 1.0])
    assert np.allclose(r.y, 1 / (2j * np.pi * np.array([0.5, 1.0])), rtol=1e-14)


def test_range_grids():
    m = lt.PZModel(poles=[1.0])
    r = m.resp(f1=0.01, f2=100, nf=5)
    assert np.allclose(r.f, [0.01, 0.1, 1, 10, 100], rtol=1e-12)
    r = m.resp(f1=1, f2=3, nf=3, scale="lin")
    assert np.array_equal(r.f, [1.0, 2.0, 3.0])
    r = m.resp()
    assert len(r) == 1000 and r.f[0] == pytest.approx(0.1) and r.f[-1] == pytest.approx(10.0)
    grid = lt.FrequencySeries(np.ones(3), f=[0.1, 0.2, 0.3])
    assert np.array_equal(m.resp(grid).f, grid.f)


def _random_model(rng, npoles=8, nzeros=5):
    poles, zeros = [], []
    while len(poles) < npoles:
        if rng.random() < 0.5 and len(poles) <= npoles - 2:
            poles.append((10 ** rng.uniform(-2, 1), rng.uniform(0.6, 30)))
        elif len(poles) < npoles:
            poles.append(10 ** rng.uniform(-2, 1))
    zeros = [10 ** rng.uniform(-2, 1) for _ in range(nzeros)]
    return poles, zeros


def _order(spec):
    return sum(2 if isinstance(x, tuple) else 1 for x in spec)


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_conversion_round_trips(seed):
    rng = np.random.default_rng(seed)
    poles, zeros = _random_model(rng, 6, 4)
    m = lt.PZModel(gain=rng.uniform(0.1, 10), poles=poles, zeros=zeros, delay=0.02)
    f = np.logspace(-3, 2, 300)
    h = m.resp(f).y
    trips = {"pz-rat-pz": m.to_rational().to_pzmodel(), "pz-pf-pz": m.to_parfrac().to_pzmodel(),
             "pz-rat-pf-pz": m.to_rational().to_parfrac().to_pzmodel(),
             "pz-pf-rat-pz": m.to_parfrac().to_rational().to_pzmodel(), "pz-rat": m.to_rational()}
    for what, conv in trips.items():
        assert np.max(np.abs(conv.resp(f).y / h - 1)) < 1e-10, what
        assert conv.delay == 0.02
    # a sum of partial fractions cancels where the response rolls off: compare to its scale
    pf = m.to_parfrac()
    assert np.max(np.abs(pf.resp(f).y - h)) < 1e-12 * np.max(np.abs(h))


@given(st.lists(st.tuples(st.floats(0.01, 10), st.floats(0.55, 50)), min_size=1, max_size=3),
       st.lists(st.floats(0.01, 10), max_size=3), st.floats(0.1, 10))
def test_rational_round_trip_property(pairs, reals, gain):
    m = lt.PZModel(gain=gain, poles=pairs + reals, zeros=reals[:1])
    f = np.logspace(-3, 2, 50)
    back = m.to_rational().to_pzmodel()
    assert np.max(np.abs(back.resp(f).y / m.resp(f).y - 1)) < 1e-8


def test_rational_and_parfrac_direct():
    r = lt.Rational([1.0, 0.0, 3.0], [1.0, 2.0])   # improper: (s² + 3)/(s + 2)
    pf = r.to_parfrac()
    assert np.allclose(pf.direct, [1.0, -2.0])
    assert np.allclose(pf.residues, [7.0])
    f = np.array([0.1, 1.0, 10.0])
    s = 2j * np.pi * f
    assert np.allclose(pf.resp(f).y, (s**2 + 3) / (s + 2), rtol=1e-13)
    assert np.allclose(r.resp(f).y, (s**2 + 3) / (s + 2), rtol=1e-13)


def test_parfrac_repeated_pole():
    pf = lt.ParFrac([1.0, 2.0], [-1.0, -1.0], [0.5])
    f = np.array([0.05, 0.5])
    s = 2j * np.pi * f
    assert np.allclose(pf.resp(f).y, 1 / (s + 1) + 2 / (s + 1) ** 2 + 0.5, rtol=1e-13)
    assert np.allclose(pf.to_rational().resp(f).y, pf.resp(f).y, rtol=1e-12)
    assert np.allclose(pf.to_pzmodel().resp(f).y, pf.resp(f).y, rtol=1e-10)


def test_series_parallel_inverse():
    a = lt.PZModel(gain=2.0, poles=[1.0], iunits="V", ounits="N", delay=0.01)
    b = lt.PZModel(gain=0.5, poles=[(3.0, 2.0)], zeros=[0.2], iunits="N", ounits="m", delay=0.02)
    f = np.logspace(-2, 1, 50)
    c = a * b
    assert np.allclose(c.resp(f).y, a.resp(f).y * b.resp(f).y, rtol=1e-12)
    assert c.iunits == lt.parse_unit("V") and c.ounits == lt.parse_unit("m") and c.delay == 0.03
    for left in (a.to_rational(), a.to_parfrac()):
        assert np.allclose((left * b).resp(f).y, c.resp(f).y, rtol=1e-9)
    a2 = lt.PZModel(gain=1.0, poles=[5.0], iunits="V", ounits="N", delay=0.01)
    for x, y in [(a, a2), (a.to_rational(), a2.to_rational()), (a.to_parfrac(), a2.to_parfrac())]:
        p = x + y
        assert np.allclose(p.resp(f).y, a.resp(f).y + a2.resp(f).y, rtol=1e-10), type(x).__name__
    inv = b.inverse()
    assert np.allclose(inv.resp(f).y * b.resp(f).y, 1.0, rtol=1e-12)
    assert inv.iunits == b.ounits and inv.delay == -0.02
    assert np.allclose((3 * a).resp(f).y, 3 * a.resp(f).y, rtol=1e-14)
    assert np.allclose(b.to_rational().inverse().resp(f).y, inv.resp(f).y, rtol=1e-10)


def test_units_must_chain_and_match():
    a = lt.PZModel(poles=[1.0], iunits="V", ounits="N")
    b = lt.PZModel(poles=[2.0], iunits="m", ounits="s")
    with pytest.raises(UnitsError, match=r"ounits of the first model \[N\] != iunits of the second \[m\]"):
        a * b
    with pytest.raises(UnitsError, match="equal units"):
        a + b
    with pytest.raises(ParameterError, match="delays differ"):
        a + lt.PZModel(poles=[2.0], iunits="V", ounits="N", delay=0.1)


def test_simplify_cancels():
    m = lt.PZModel(gain=2.0, poles=[1.0, (3.0, 4.0), 7.0], zeros=[(3.0, 4.0 * (1 + 1e-11)), 0.5])
    s = m.simplify()
    assert s.poles == [1.0, 7.0] and s.zeros == [0.5] and s.gain == 2.0
    f = np.logspace(-2, 1, 20)
    assert np.allclose(s.resp(f).y, m.resp(f).y, rtol=1e-9)
    r = m.to_rational().simplify(tol=1e-6)
    assert r.order == 2
    assert np.allclose(r.resp(f).y, m.resp(f).y, rtol=1e-6)


@pytest.mark.parametrize("kwargs, match", [
    ({"poles": [np.inf]}, "finite"),
    ({"poles": [np.nan]}, "finite"),
    ({"zeros": [(1.0, np.nan)]}, "Q="),
    ({"poles": [(1.0, 0.0)]}, r"Q=0.0 must be > 0"),
    ({"poles": [(1.0, -2.0)]}, r"Q=-2.0 must be > 0"),
    ({"poles": ["a"]}, "poles"),
    ({"gain": np.inf}, "gain"),
    ({"delay": np.nan}, "delay"),
    ({"poles": [complex(np.inf, 1)]}, "finite"),
])
def test_bad_input(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        lt.PZModel(**kwargs)


def test_bad_other_models():
    with pytest.raises(ParameterError, match="den"):
        lt.Rational([1.0], [0.0, 0.0])
    with pytest.raises(ParameterError, match="non-finite"):
        lt.Rational([np.nan], [1.0])
    with pytest.raises(ParameterError, match="conjugate"):
        lt.ParFrac([1.0], [complex(-1, 1)])
    with pytest.raises(ParameterError, match="len"):
        lt.ParFrac([1.0, 2.0], [-1.0])
    with pytest.raises(ParameterError, match="strictly increasing"):
        lt.PZModel(poles=[1.0]).resp([1.0, 0.5])
    with pytest.raises(ParameterError, match="scale"):
        lt.PZModel(poles=[1.0]).resp(scale="octave")


def test_history_rebuild_script_and_files(tmp_path):
    m = lt.PZModel(gain=2.0, poles=[1.0, (3.0, 5.0)], zeros=[0.1], delay=0.1, iunits="V", ounits="m",
                   name="act")
    n = (m * lt.PZModel(poles=[20.0], iunits="m", ounits="m")).to_parfrac().simplify()
    r = n.resp(f1=0.01, f2=10, nf=50)
    for obj in (m, n, r, m.to_rational().inverse()):
        assert_rebuilds(obj)
        assert_script_replays(obj)
        obj.save(tmp_path / "o.lt")
        assert lt.load(tmp_path / "o.lt").equals(obj)
    assert "PZModel" in repr(m) and "ParFrac" in repr(n)
    with pytest.raises(AttributeError):
        m.gain = 3.0


def test_from_zpk_matches_scipy():
    z, p, k = signal.butter(4, 2 * np.pi * 3.0, analog=True, output="zpk")
    m = lt.PZModel.from_zpk(z, p, k)
    w = 2 * np.pi * np.array([0.5, 3.0, 10.0])
    _, h = signal.freqs_zpk(z, p, k, worN=w)
    assert np.allclose(m.resp(w / (2 * np.pi)).y, h, rtol=1e-12)
    assert abs(m.gain - 1.0) < 1e-12
    _, _, k2 = m.zpk()
    assert abs(k2 - k) < 1e-9 * k


def test_repeated_poles_to_parfrac_and_impulse_response():
    m = lt.PZModel(gain=1.0, poles=[1.0, 1.0, (2.0, 3.0), (2.0, 3.0)], zeros=[0.5])
    f = np.logspace(-2, 1, 60)
    pf = m.to_parfrac()
    assert np.max(np.abs(pf.resp(f).y - m.resp(f).y)) < 1e-9 * np.max(np.abs(m.resp(f).y))
    assert np.max(np.abs(pf.to_pzmodel().resp(f).y / m.resp(f).y - 1)) < 1e-6
    # impulse response of 1/(s+1) + 2/(s+1)^2 is e^-t + 2 t e^-t
    fir = lt.MFIR.from_model(lt.ParFrac([1.0, 2.0], [-1.0, -1.0]), fs=20.0, ntaps=200)
    t = np.arange(200) / 20.0
    ref = (np.exp(-t) + 2 * t * np.exp(-t)) / 20.0
    ref[0] /= 2
    assert np.allclose(fir.h, ref, rtol=1e-12, atol=1e-15)


def test_high_order_response_does_not_overflow():
    m = lt.PZModel(gain=1.0, poles=[1e-3] * 60, zeros=[2e-3] * 60)
    h = m.resp([1e3]).y[0]
    assert np.isfinite(h) and abs(abs(h) - 0.5**60) < 1e-9 * 0.5**60
