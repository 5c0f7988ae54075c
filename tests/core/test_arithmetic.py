import astropy.units as u
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import pyltpda as lt
from pyltpda.errors import UnitsError, XAxisError


def ts(y, units="", dy=None, fs=1.0, **kw):
    return lt.TimeSeries(np.asarray(y, dtype=float), fs=fs, yunits=units, dy=dy, **kw)


def test_add_sub_mul_div_pow_values_and_units():
    a, b = ts([1.0, 2.0], "m"), ts([3.0, 4.0], "m")
    np.testing.assert_array_equal((a + b).y, [4.0, 6.0])
    np.testing.assert_array_equal((b - a).y, [2.0, 2.0])
    assert (a * b).yunits == u.m**2
    assert (a / ts([2.0, 2.0], "s")).yunits == u.m / u.s
    assert (a**2).yunits == u.m**2
    assert (a**0.5).yunits == u.m**0.5
    np.testing.assert_array_equal((-a).y, [-1.0, -2.0])
    np.testing.assert_array_equal((2.0 - a).y, [1.0, 0.0])
    np.testing.assert_array_equal((6.0 / b).y, [2.0, 1.5])
    assert (6.0 / b).yunits == u.m**-1


def test_add_incompatible_units_names_both():
    with pytest.raises(UnitsError, match=r"\[m\].*\[s\]|\[s\].*\[m\]"):
        ts([1.0], "m") + ts([1.0], "s")


def test_add_convertible_units_converts():
    r = ts([1.0], "m") + ts([1.0], "km")
    assert r.yunits == u.m
    np.testing.assert_allclose(r.y, [1001.0], rtol=1e-15)


def test_quantity_operand():
    r = ts([1.0, 2.0], "m") * (3.0 * u.s)
    assert r.yunits == u.m * u.s
    with pytest.raises(UnitsError):
        ts([1.0], "m") + 1.0 * u.s


def test_plain_number_adopts_units():
    r = ts([1.0], "m") + 1.0
    assert r.yunits == u.m and r.y[0] == 2.0


@pytest.mark.parametrize(
    ("other", "match"),
    [
        (lambda: ts([1.0, 2.0], "m", fs=2.0), "fs=1.0"),
        (lambda: ts([1.0, 2.0, 3.0], "m"), "lengths differ"),
        (lambda: ts([1.0, 2.0], "m", t0="2020-01-01T00:00:00"), "start times differ"),
        (lambda: lt.FrequencySeries([1.0, 2.0], f=[1.0, 2.0]), "cannot combine"),
    ],
)
def test_x_axis_mismatch(other, match):
    with pytest.raises(XAxisError, match=match):
        ts([1.0, 2.0], "m") + other()


def test_array_operand_shape_checked():
    with pytest.raises(XAxisError, match="shape"):
        ts([1.0, 2.0]) * np.ones(3)
    np.testing.assert_array_equal((ts([1.0, 2.0]) * np.array([2.0, 3.0])).y, [2.0, 6.0])


def test_frequencyseries_axis_check():
    a = lt.FrequencySeries([1.0, 2.0], f=[1.0, 2.0])
    b = lt.FrequencySeries([1.0, 2.0], f=[1.0, 3.0])
    with pytest.raises(XAxisError, match="f\\[1\\]=2.0"):
        a + b


def test_uncertainty_propagation_first_order():
    a = ts([2.0], "m", dy=[0.1])
    b = ts([4.0], "m", dy=[0.2])
    np.testing.assert_allclose((a + b).dy, [np.hypot(0.1, 0.2)], rtol=1e-14)
    np.testing.assert_allclose((a - b).dy, [np.hypot(0.1, 0.2)], rtol=1e-14)
    np.testing.assert_allclose((a * b).dy, [np.hypot(0.1 * 4, 0.2 * 2)], rtol=1e-14)
    np.testing.assert_allclose((a / b).dy, [np.hypot(0.1 / 4, 2 * 0.2 / 16)], rtol=1e-14)
    np.testing.assert_allclose((a**3).dy, [3 * 2.0**2 * 0.1], rtol=1e-14)
    np.testing.assert_allclose((a * 3.0).dy, [0.3], rtol=1e-14)
    np.testing.assert_allclose(a.sqrt().dy, [0.1 / (2 * np.sqrt(2.0))], rtol=1e-14)
    c = lt.CData(0.5, dy=0.01)
    np.testing.assert_allclose(c.exp().dy, np.exp(0.5) * 0.01, rtol=1e-14)
    np.testing.assert_allclose(c.log().dy, 0.01 / 0.5, rtol=1e-14)
    np.testing.assert_allclose(c.sin().dy, np.cos(0.5) * 0.01, rtol=1e-14)


def test_monte_carlo_agrees_with_propagation():
    rng = np.random.default_rng(7)
    a0, b0, sa, sb = 3.0, 5.0, 0.01, 0.02
    prod = (rng.normal(a0, sa, 200_000) * rng.normal(b0, sb, 200_000)).std()
    r = lt.CData(a0, dy=sa) * lt.CData(b0, dy=sb)
    assert abs(float(r.dy) / prod - 1) < 0.01


def test_elementwise_maths_values_and_units():
    x = lt.CData(np.array([0.25, 0.5]), yunits="")
    for name, ref in [("sqrt", np.sqrt), ("exp", np.exp), ("log", np.log), ("log10", np.log10),
                      ("sin", np.sin), ("cos", np.cos), ("tan", np.tan), ("asin", np.arcsin),
                      ("acos", np.arccos), ("atan", np.arctan), ("sinh", np.sinh), ("cosh", np.cosh),
                      ("tanh", np.tanh), ("abs", np.abs)]:
        np.testing.assert_allclose(getattr(x, name)().y, ref(x.y), rtol=1e-15, err_msg=name)
    assert x.asin().yunits == u.rad
    with pytest.raises(UnitsError, match="dimensionless"):
        lt.CData(1.0, yunits="m").exp()
    deg = lt.CData(90.0, yunits="deg").sin()
    np.testing.assert_allclose(deg.y, 1.0, rtol=1e-15)


def test_complex_parts_and_phase():
    z = lt.TimeSeries(np.array([1 + 1j, -1 + 0j]), fs=1.0, yunits="V")
    np.testing.assert_array_equal(z.real().y, [1.0, -1.0])
    np.testing.assert_array_equal(z.imag().y, [1.0, 0.0])
    np.testing.assert_array_equal(z.conj().y, [1 - 1j, -1 - 0j])
    np.testing.assert_allclose(z.angle().y, [np.pi / 4, np.pi], rtol=1e-15)
    assert z.phase().yunits == u.rad
    assert z.real().yunits == u.V
    np.testing.assert_allclose(abs(z).y, [np.sqrt(2), 1.0], rtol=1e-15)


def test_unwrap():
    phase = np.unwrap(np.linspace(0, 20, 50)) % (2 * np.pi)
    out = lt.TimeSeries(phase, fs=1.0, yunits="rad").unwrap()
    np.testing.assert_allclose(out.y, np.linspace(0, 20, 50), atol=1e-12)


def test_reductions_return_cdata_with_units():
    a = ts([1.0, 2.0, 3.0, 4.0], "m", dy=[0.1] * 4)
    m = a.mean()
    assert isinstance(m, lt.CData) and m.yunits == u.m
    assert m.value == 2.5
    np.testing.assert_allclose(m.dy, 0.1 / 2, rtol=1e-14)
    assert a.median().value == 2.5
    np.testing.assert_allclose(a.std().value, np.std([1, 2, 3, 4]), rtol=1e-15)
    assert a.var().yunits == u.m**2
    np.testing.assert_allclose(a.rms().value, np.sqrt(7.5), rtol=1e-15)
    assert a.min().value == 1.0 and a.max().value == 4.0
    assert a.sum().value == 10.0
    np.testing.assert_allclose(a.sum().dy, 0.2, rtol=1e-14)


def test_numpy_ufuncs_dispatch_to_operations():
    a = ts([1.0, 4.0], "m")
    r = np.sqrt(a)
    assert isinstance(r, lt.TimeSeries) and r.yunits == u.m**0.5
    assert r.history.node.op == "sqrt"
    r2 = np.multiply(a, 2.0)
    assert r2.history.node.op == "mul"


def test_to_units_and_set_yunits():
    a = lt.CData(2.0, yunits="km", dy=0.1)
    b = a.to_units("m")
    assert b.value == 2000.0 and float(b.dy) == 100.0
    with pytest.raises(UnitsError):
        a.to_units("s")
    assert a.set_yunits("V").value == 2.0


def test_operators_recorded_in_history():
    a = ts([1.0, 2.0], "m")
    r = (a + a) * 2.0 - 1.0
    assert [s.op for s in r.history.steps()] == ["TimeSeries", "add", "mul", "sub"]


finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)


@given(arrays(np.float64, 8, elements=finite), arrays(np.float64, 8, elements=finite))
def test_property_add_sub_identity(x, y):
    a, b = ts(x, "m"), ts(y, "m")
    np.testing.assert_allclose(((a + b) - b).y, x, rtol=1e-9, atol=1e-6)


@given(st.sampled_from(["m", "s", "kg", "V", "m s^-2", "Hz^-1/2"]),
       st.sampled_from(["m", "s", "N", "rad", "Hz"]))
def test_property_units_of_a_times_b_over_b(ua, ub):
    a, b = ts([1.0, 2.0], ua), ts([3.0, 5.0], ub)
    assert (a * b / b).yunits == a.yunits
