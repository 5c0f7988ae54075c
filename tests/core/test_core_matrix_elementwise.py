"""Matrix: every elementwise function × every data type × with/without dy × real/complex.

Values are checked against numpy, output units against the function's unit rule, and
uncertainties against first-order propagation computed here by finite differences of the
whole map from the stored numbers to the result (unit conversion included):

* real data: ``dy_out = |g'(y)| · dy``;
* complex data (``dy`` bounds ``|δz|``): ``dy_out`` = the largest singular value of the
  2×2 real Jacobian of ``g`` at ``z`` times ``dy`` — ``|g'(z)|`` for holomorphic ``g``,
  1 for ``abs``/``real``/``imag``/``conj``, ``1/|z|`` for ``angle``.
"""

from __future__ import annotations

import astropy.units as u
import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import ParameterError, UnitsError
from pyltpda.objects.arithmetic import ELEMENTWISE
from pyltpda.testing import assert_rebuilds

# name: (numpy function, input rule, "all reals" domain?)
FUNCS = {
    "abs": (np.abs, "keep", True),
    "sqrt": (np.sqrt, "keep", False),
    "exp": (np.exp, "dimensionless", True),
    "log": (np.log, "dimensionless", False),
    "log10": (np.log10, "dimensionless", False),
    "sin": (np.sin, "angle", True),
    "cos": (np.cos, "angle", True),
    "tan": (np.tan, "angle", True),
    "asin": (np.arcsin, "dimensionless", True),
    "acos": (np.arccos, "dimensionless", True),
    "atan": (np.arctan, "dimensionless", True),
    "sinh": (np.sinh, "dimensionless", True),
    "cosh": (np.cosh, "dimensionless", True),
    "tanh": (np.tanh, "dimensionless", True),
    "real": (np.real, "keep", True),
    "imag": (np.imag, "keep", True),
    "conj": (np.conj, "keep", True),
    "angle": (np.angle, "keep", True),
}
NUMPY_UFUNCS = {"abs": np.absolute, "sqrt": np.sqrt, "exp": np.exp, "log": np.log, "log10": np.log10,
                "sin": np.sin, "cos": np.cos, "tan": np.tan, "asin": np.arcsin, "acos": np.arccos,
                "atan": np.arctan, "sinh": np.sinh, "cosh": np.cosh, "tanh": np.tanh,
                "conj": np.conjugate}
KINDS = ("ts", "ts_uneven", "fs", "xy", "cdata", "cdata2d", "cdata0d")


def test_the_table_covers_every_elementwise_operation():
    assert set(FUNCS) == set(ELEMENTWISE)


def values(fname: str, complex_: bool, n: int = 6) -> np.ndarray:
    """Inputs inside every function's domain, away from branch cuts and zeros."""
    _, _, all_reals = FUNCS[fname]
    base = np.array([0.15, 0.3, 0.45, 0.55, 0.7, 0.8])[:n]
    if all_reals:
        base = base * np.array([1, -1, 1, -1, 1, -1])[:n]
    if complex_:
        return base + 1j * np.array([0.2, -0.1, 0.25, 0.05, -0.3, 0.15])[:n]
    return base


def make(kind: str, y: np.ndarray, *, yunits: str = "", dy=None):
    n = y.size
    if kind == "ts":
        return lt.TimeSeries(y, fs=4.0, t0="2020-01-01T00:00:00", yunits=yunits, dy=dy, name="a")
    if kind == "ts_uneven":
        return lt.TimeSeries(y, x=np.cumsum(np.arange(1.0, n + 1)), yunits=yunits, dy=dy, name="a")
    if kind == "fs":
        return lt.FrequencySeries(y, f=np.linspace(0.1, 1.0, n), yunits=yunits, dy=dy, fs=2.0, name="a")
    if kind == "xy":
        return lt.XYData(y, x=np.linspace(-1.0, 1.0, n), xunits="V", yunits=yunits, dy=dy, name="a")
    if kind == "cdata":
        return lt.CData(y, yunits=yunits, dy=dy, name="a")
    if kind == "cdata2d":
        return lt.CData(y.reshape(2, -1), yunits=yunits, dy=None if dy is None else np.reshape(dy, (2, -1)),
                        name="a")
    if kind == "cdata0d":
        return lt.CData(y[0], yunits=yunits, dy=None if dy is None else np.reshape(dy, -1)[0], name="a")
    raise AssertionError(kind)


def jacobian_gain(g, z: np.ndarray, real: bool) -> np.ndarray:
    """|g'| for real inputs; largest singular value of the real 2×2 Jacobian for complex ones."""
    h = 1e-6 * np.maximum(1.0, np.abs(z))
    if real:
        return np.abs((g(z + h) - g(z - h)) / (2 * h))
    dx = (g(z + h) - g(z - h)) / (2 * h)  # derivative along the real axis (complex-valued)
    dyi = (g(z + 1j * h) - g(z - 1j * h)) / (2 * h)  # along the imaginary axis
    gains = []
    for a, b in zip(np.atleast_1d(dx).ravel(), np.atleast_1d(dyi).ravel(), strict=True):
        jac = np.array([[np.real(a), np.real(b)], [np.imag(a), np.imag(b)]])
        gains.append(np.linalg.svd(jac, compute_uv=False)[0])
    return np.reshape(gains, np.shape(z))


def expected_unit(fname: str, unit: u.UnitBase) -> u.UnitBase:
    if fname in ("abs", "real", "imag", "conj"):
        return unit
    if fname == "sqrt":
        return unit**0.5
    if fname in ("angle", "asin", "acos", "atan"):
        return u.rad
    return u.dimensionless_unscaled


@pytest.mark.parametrize("complex_", [False, True], ids=["real", "complex"])
@pytest.mark.parametrize("with_dy", [False, True], ids=["nody", "dy"])
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("fname", sorted(FUNCS))
def test_elementwise_values_units_and_uncertainty(fname, kind, with_dy, complex_):
    func = FUNCS[fname][0]
    y = values(fname, complex_)
    dy = np.linspace(0.001, 0.006, y.size) if with_dy else None
    obj = make(kind, y, yunits="", dy=dy)
    out = getattr(obj, fname)()

    assert type(out) is type(obj)
    assert out.y.shape == obj.y.shape
    assert not out.y.flags.writeable
    np.testing.assert_allclose(out.y, func(obj.y), rtol=1e-14, atol=0)
    assert out.yunits == expected_unit(fname, u.dimensionless_unscaled)
    if isinstance(obj, lt.TimeSeries | lt.FrequencySeries | lt.XYData):
        np.testing.assert_array_equal(out.x, obj.x)
    if kind == "ts":
        assert out.fs == obj.fs and out.t0 == obj.t0
    if not with_dy:
        assert out.dy is None
        return
    gain = jacobian_gain(func, obj.y, real=not complex_)
    assert out.dy is not None and out.dy.shape == obj.y.shape
    assert out.dy.dtype == np.float64 and np.all(out.dy >= 0)
    np.testing.assert_allclose(out.dy, gain * obj.dy, rtol=1e-6, atol=1e-12)


# -- units: the conversions a function applies to its input also scale the uncertainty ---------

UNIT_CASES = [
    # (fname, input units, scale of the input to what the function sees)
    *[(f, "rad", 1.0) for f in ("sin", "cos", "tan")],
    *[(f, "deg", np.pi / 180) for f in ("sin", "cos", "tan")],
    *[(f, "arcmin", np.pi / 180 / 60) for f in ("sin", "cos")],
    *[(f, "m km^-1", 1e-3) for f in ("exp", "log", "log10", "asin", "acos", "atan", "sinh", "cosh", "tanh")],
    *[(f, "mm m^-1", 1e-3) for f in ("exp", "sinh", "tanh")],
    *[(f, "rad", 1.0) for f in ("exp", "sinh")],  # a radian is dimensionless for these
]


@pytest.mark.parametrize("complex_", [False, True], ids=["real", "complex"])
@pytest.mark.parametrize(("fname", "units", "k"), UNIT_CASES)
def test_converted_inputs_scale_values_and_uncertainties(fname, units, k, complex_):
    func = FUNCS[fname][0]
    y = values(fname, complex_) / k  # the function sees values() after conversion
    dy = np.full(y.size, 0.002 / k)
    obj = make("ts", y, yunits=units, dy=dy)
    out = getattr(obj, fname)()
    np.testing.assert_allclose(out.y, func(obj.y * k), rtol=1e-12)
    assert out.yunits == expected_unit(fname, obj.yunits)

    def g(v):
        return func(v * k)

    gain = jacobian_gain(g, obj.y, real=not complex_)
    np.testing.assert_allclose(out.dy, gain * obj.dy, rtol=1e-6)


@pytest.mark.parametrize("units", ["m", "m^2", "V s", "Hz^-1/2", "km"])
@pytest.mark.parametrize("fname", ["abs", "sqrt", "real", "imag", "conj", "angle"])
def test_unit_keeping_functions_accept_any_units(fname, units):
    obj = make("fs", values(fname, True), yunits=units, dy=np.full(6, 0.01))
    out = getattr(obj, fname)()
    assert out.yunits == expected_unit(fname, lt.parse_unit(units))
    np.testing.assert_allclose(out.dy, jacobian_gain(FUNCS[fname][0], obj.y, real=False) * obj.dy,
                               rtol=1e-6)


@pytest.mark.parametrize("units", ["m", "s", "V", "m s^-1", "Hz"])
@pytest.mark.parametrize("fname", sorted(f for f, spec in FUNCS.items() if spec[1] != "keep"))
def test_functions_needing_dimensionless_or_angle_input_refuse_units(fname, units):
    obj = make("cdata", values(fname, False), yunits=units)
    with pytest.raises(UnitsError, match=fname):
        getattr(obj, fname)()


@pytest.mark.parametrize("fname", sorted(NUMPY_UFUNCS))
@pytest.mark.parametrize("kind", ["ts", "fs", "cdata2d"])
def test_numpy_ufuncs_dispatch_to_the_recorded_operation(fname, kind):
    obj = make(kind, values(fname, True), dy=np.full(6, 0.01))
    via_numpy = NUMPY_UFUNCS[fname](obj)
    direct = getattr(obj, fname)()
    assert type(via_numpy) is type(obj)
    assert via_numpy.equals(direct), via_numpy.differences(direct)
    assert via_numpy.history.steps()[-1].op == fname


@pytest.mark.parametrize("fname", sorted(FUNCS))
def test_elementwise_records_history_and_rebuilds(fname):
    src = lt.TimeSeries.from_expression("0.4 + 0.1*sin(t)", fs=2, nsecs=4)
    out = getattr(src, fname)()
    steps = out.history.steps()
    assert [s.op for s in steps] == ["from_expression", fname]
    assert_rebuilds(out)
    script = out.history.to_script()
    ns: dict = {}
    exec(compile(script, "<script>", "exec"), ns)  # the script the user would run
    assert ns["result"].equals(out)


@pytest.mark.parametrize("fname", sorted(FUNCS))
def test_elementwise_refuses_non_objects(fname):
    with pytest.raises(ParameterError, match=fname):
        ELEMENTWISE[fname](np.array([0.5]))


def test_phase_is_angle():
    z = make("fs", values("angle", True))
    assert z.phase().equals(z.angle())


def test_domain_errors_give_nan_not_exceptions():
    out = lt.CData([-1.0, 0.0, 4.0], dy=[0.1, 0.1, 0.1]).sqrt()
    assert np.isnan(out.y[0]) and out.y[1] == 0.0 and out.y[2] == 2.0
    assert np.isinf(out.dy[1])  # the derivative of sqrt diverges at 0
    assert lt.CData([0.0]).log().y[0] == -np.inf


@pytest.mark.parametrize("discont", [None, 4.0])
@pytest.mark.parametrize(("units", "k"), [("rad", 1.0), ("", 1.0), ("deg", np.pi / 180),
                                          ("arcmin", np.pi / 180 / 60)])
def test_unwrap_keeps_the_angle_units(units, k, discont):
    """A turn is 2π/k in the data's units; ``discont`` is in radians."""
    phase = np.angle(np.exp(1j * np.linspace(0, 12, 40))) / k
    obj = lt.TimeSeries(phase, fs=1.0, yunits=units, dy=np.full(40, 0.01))
    out = obj.unwrap(discont=discont)
    in_rad = np.unwrap(phase * k, discont=discont)
    np.testing.assert_allclose(out.y * k, in_rad, rtol=1e-12)
    assert np.abs(np.diff(out.y)).max() * k < np.pi
    assert out.yunits == (u.rad if units == "" else lt.parse_unit(units))
    np.testing.assert_array_equal(out.dy, obj.dy)


@pytest.mark.parametrize(("src", "dst", "k"), [("km", "m", 1e3), ("m", "km", 1e-3), ("V", "mV", 1e3),
                                               ("m s^-2", "km s^-2", 1e-3), ("deg", "rad", np.pi / 180),
                                               ("m", "m", 1.0)])
@pytest.mark.parametrize("kind", ["ts", "fs", "xy", "cdata2d"])
def test_to_units_scales_values_and_uncertainties(kind, src, dst, k):
    obj = make(kind, values("abs", True), yunits=src, dy=np.full(6, 0.5))
    out = obj.to_units(dst)
    assert out.yunits == lt.parse_unit(dst)
    np.testing.assert_allclose(out.y, obj.y * k, rtol=1e-15)
    np.testing.assert_allclose(out.dy, obj.dy * k, rtol=1e-15)


@pytest.mark.parametrize(("src", "dst"), [("m", "s"), ("", "m"), ("V", "A"), ("Hz", "m")])
def test_to_units_refuses_inconvertible_units(src, dst):
    with pytest.raises(UnitsError, match="convert"):
        lt.CData(1.0, yunits=src).to_units(dst)


@pytest.mark.parametrize("kind", KINDS)
def test_set_yunits_relabels_without_changing_values(kind):
    obj = make(kind, values("abs", False), yunits="V", dy=np.full(6, 0.1))
    out = obj.set_yunits("m")
    assert out.yunits == u.m
    np.testing.assert_array_equal(out.y, obj.y)
    np.testing.assert_array_equal(out.dy, obj.dy)
