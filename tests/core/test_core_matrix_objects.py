"""Matrix: reductions × data types × axis × dy; generators × parameter grids against numpy/scipy;
every whitelisted expression function against numpy; units spelled every way LTPDA and astropy do."""

from __future__ import annotations

import astropy.units as u
import numpy as np
import pytest
from scipy import signal

import pyltpda as lt
from pyltpda.errors import ParameterError, UnitsError
from pyltpda.objects.expression import CONSTANTS, FUNCTIONS, evaluate, validate
from pyltpda.testing import assert_rebuilds, assert_script_replays

# -- reductions -----------------------------------------------------------------------------------

REDUCTIONS = {"mean": np.mean, "median": np.median, "std": np.std, "var": np.var,
              "rms": lambda y, axis=None: np.sqrt(np.mean(np.abs(y) ** 2, axis=axis)),
              "min": np.min, "max": np.max, "sum": np.sum}


def data(kind: str, complex_: bool, with_dy: bool, units: str = "m"):
    rng = np.random.default_rng(7)
    shape = (3, 4) if kind == "cdata2d" else (12,)
    y = rng.normal(size=shape)
    if complex_:
        y = y + 1j * rng.normal(size=shape)
    dy = rng.uniform(0.01, 0.1, size=shape) if with_dy else None
    if kind == "ts":
        return lt.TimeSeries(y, fs=3.0, yunits=units, dy=dy, name="d")
    if kind == "ts_uneven":
        return lt.TimeSeries(y, x=np.cumsum(rng.uniform(0.5, 1.5, 12)), yunits=units, dy=dy, name="d")
    if kind == "fs":
        return lt.FrequencySeries(y, f=np.arange(12.0), yunits=units, dy=dy, name="d")
    if kind == "xy":
        return lt.XYData(y, x=np.arange(12.0), yunits=units, dy=dy, name="d")
    return lt.CData(y, yunits=units, dy=dy, name="d")


@pytest.mark.parametrize("complex_", [False, True], ids=["real", "complex"])
@pytest.mark.parametrize("with_dy", [False, True], ids=["nody", "dy"])
@pytest.mark.parametrize(("kind", "axis"), [("ts", None), ("ts", 0), ("ts_uneven", None), ("fs", None),
                                            ("xy", 0), ("cdata", None), ("cdata2d", None), ("cdata2d", 0),
                                            ("cdata2d", 1), ("cdata2d", -1)])
@pytest.mark.parametrize("rname", sorted(REDUCTIONS))
def test_reductions_against_numpy(rname, kind, axis, with_dy, complex_):
    obj = data(kind, complex_, with_dy)
    out = getattr(obj, rname)(axis=axis)
    assert isinstance(out, lt.CData)
    ref = REDUCTIONS[rname](obj.y, axis=axis)
    np.testing.assert_allclose(out.y, ref, rtol=1e-13, atol=1e-15)
    assert out.y.shape == np.shape(ref)
    assert out.yunits == (u.m**2 if rname == "var" else u.m)
    assert out.name == f"{rname}(d)"
    if with_dy and rname in ("mean", "sum"):
        n = obj.y.size if axis is None else obj.y.shape[axis]
        quad = np.sqrt(np.sum(obj.dy**2, axis=axis))
        np.testing.assert_allclose(out.dy, quad / n if rname == "mean" else quad, rtol=1e-13)
    elif not with_dy:
        assert out.dy is None
    assert out.history.node.op == rname
    assert_rebuilds(out)


@pytest.mark.parametrize("rname", sorted(REDUCTIONS))
def test_reductions_of_empty_data_are_refused(rname):
    with pytest.raises(ParameterError, match="empty"):
        getattr(lt.CData(np.empty(0)), rname)()


# -- generators -----------------------------------------------------------------------------------

GRID = [(1.0, 8.0), (10.0, 3.0), (0.5, 20.0), (3.0, 1.0 / 3.0), (0.3, 10.0), (1000.0, 0.25), (7.0, 2.0)]


def t_of(fs: float, nsecs: float) -> np.ndarray:
    return np.arange(round(fs * nsecs)) / fs


@pytest.mark.parametrize(("fs", "nsecs"), GRID)
@pytest.mark.parametrize("t0", [None, "2019-06-01T12:00:00", 1e9])
def test_zeros_and_ones(fs, nsecs, t0):
    for gen, val in ((lt.TimeSeries.zeros, 0.0), (lt.TimeSeries.ones, 1.0)):
        ts = gen(fs=fs, nsecs=nsecs, t0=t0, yunits="V", name="g")
        assert len(ts) == round(fs * nsecs) and ts.fs == fs and ts.yunits == u.V and ts.name == "g"
        np.testing.assert_array_equal(ts.y, np.full(len(ts), val))
        np.testing.assert_allclose(ts.x, t_of(fs, nsecs), rtol=1e-15)
        assert ts.t0 == lt.TimeSeries([0.0], fs=1, t0=t0).t0
        assert np.isclose(ts.nsecs, nsecs, rtol=1e-12)


@pytest.mark.parametrize(("fs", "nsecs"), GRID)
@pytest.mark.parametrize(("f", "amplitude", "phase"), [(0.1, 1.0, 0.0), (0.0, 2.0, 0.5), (1.0, -3e-9, np.pi / 3)])
def test_sine_against_numpy(fs, nsecs, f, amplitude, phase):
    ts = lt.TimeSeries.sine(fs=fs, nsecs=nsecs, f=f, amplitude=amplitude, phase=phase, yunits="m")
    t = t_of(fs, nsecs)
    np.testing.assert_allclose(ts.y, amplitude * np.sin(2 * np.pi * f * t + phase), rtol=1e-12,
                               atol=1e-15 * abs(amplitude))
    assert ts.yunits == u.m


@pytest.mark.parametrize(("fs", "nsecs"), GRID)
@pytest.mark.parametrize(("sigma", "mean", "seed"), [(1.0, 0.0, 1), (2.5, 0.0, 2), (1e-9, 3.0, 2**40), (0.0, 1.0, 5)])
def test_randn_is_numpys_generator(fs, nsecs, sigma, mean, seed):
    ts = lt.TimeSeries.randn(fs=fs, nsecs=nsecs, sigma=sigma, mean=mean, seed=seed)
    ref = np.random.default_rng(seed).standard_normal(round(fs * nsecs)) * sigma + mean
    np.testing.assert_array_equal(ts.y, ref)


def test_randn_without_seed_records_one_and_rebuilds():
    a = lt.TimeSeries.randn(fs=10, nsecs=10)
    b = lt.TimeSeries.randn(fs=10, nsecs=10)
    assert not np.array_equal(a.y, b.y)
    seed = a.history.steps()[0].params["seed"]
    assert isinstance(seed, int)
    np.testing.assert_array_equal(a.y, np.random.default_rng(seed).standard_normal(100))
    assert_rebuilds(a)


@pytest.mark.parametrize(("fs", "nsecs"), [(100.0, 2.0), (10.0, 10.0), (1000.0, 0.5)])
@pytest.mark.parametrize("method", ["linear", "quadratic", "logarithmic", "hyperbolic"])
@pytest.mark.parametrize(("f0", "f1", "t1"), [(1.0, 5.0, None), (4.0, 0.5, None), (0.5, 3.0, 1.0)])
def test_chirp_against_scipy(fs, nsecs, method, f0, f1, t1):
    ts = lt.TimeSeries.chirp(fs=fs, nsecs=nsecs, f0=f0, f1=f1, t1=t1, method=method, amplitude=2.0)
    t = t_of(fs, nsecs)
    ref = 2.0 * signal.chirp(t, f0=f0, t1=nsecs if t1 is None else t1, f1=f1, method=method)
    np.testing.assert_allclose(ts.y, ref, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize(("fs", "nsecs"), [(100.0, 2.0), (16.0, 4.0), (7.0, 3.0)])
@pytest.mark.parametrize("duty", [0.0, 0.25, 0.5, 0.9, 1.0])
@pytest.mark.parametrize("f", [0.5, 1.0, 3.0])
def test_square_against_scipy(fs, nsecs, duty, f):
    ts = lt.TimeSeries.square(fs=fs, nsecs=nsecs, f=f, duty=duty, amplitude=1.5)
    ref = 1.5 * signal.square(2 * np.pi * f * t_of(fs, nsecs), duty=duty)
    np.testing.assert_array_equal(ts.y, ref)


GENERATORS = {
    "zeros": lambda **kw: lt.TimeSeries.zeros(**kw),
    "ones": lambda **kw: lt.TimeSeries.ones(**kw),
    "sine": lambda **kw: lt.TimeSeries.sine(f=0.1, **kw),
    "randn": lambda **kw: lt.TimeSeries.randn(seed=3, **kw),
    "chirp": lambda **kw: lt.TimeSeries.chirp(f0=0.1, f1=0.2, **kw),
    "square": lambda **kw: lt.TimeSeries.square(f=0.1, **kw),
    "from_expression": lambda **kw: lt.TimeSeries.from_expression("sin(t)", **kw),
}


@pytest.mark.parametrize(("fs", "nsecs"), [(0.0, 10.0), (-1.0, 10.0), (np.nan, 10.0), (np.inf, 10.0),
                                           (1.0, 0.0), (1.0, -5.0), (1.0, np.nan), (3.0, 0.5), (1.0, 2.5),
                                           ("a", 1.0), (None, 1.0), (1e9, 1e9)])
@pytest.mark.parametrize("gen", sorted(GENERATORS))
def test_generators_refuse_bad_grids(gen, fs, nsecs):
    with pytest.raises(ParameterError):
        GENERATORS[gen](fs=fs, nsecs=nsecs)


@pytest.mark.parametrize(("call", "match"), [
    (lambda: lt.TimeSeries.sine(fs=1, nsecs=2, f=-1.0), "f=-1.0"),
    (lambda: lt.TimeSeries.sine(fs=1, nsecs=2, f=np.nan), "f=nan"),
    (lambda: lt.TimeSeries.randn(fs=1, nsecs=2, sigma=-1.0), "sigma=-1.0"),
    (lambda: lt.TimeSeries.randn(fs=1, nsecs=2, sigma=np.nan), "sigma=nan"),
    (lambda: lt.TimeSeries.square(fs=1, nsecs=2, f=1, duty=1.5), "duty=1.5"),
    (lambda: lt.TimeSeries.square(fs=1, nsecs=2, f=1, duty=-0.1), "duty=-0.1"),
    (lambda: lt.TimeSeries.chirp(fs=1, nsecs=2, f0=1, f1=2, method="cubic"), "method='cubic'"),
])
def test_generators_quote_bad_parameters(call, match):
    with pytest.raises(ParameterError, match=match):
        call()


@pytest.mark.parametrize("gen", sorted(GENERATORS))
def test_generators_record_history_rebuild_and_script(gen):
    ts = GENERATORS[gen](fs=4.0, nsecs=5.0, t0="2020-02-02T02:02:02", yunits="m")
    assert ts.history.steps()[0].op == gen
    assert_rebuilds(ts)
    assert_script_replays(ts)
    changed = lt.rebuild(ts, changes={gen: {"nsecs": 2.5}})
    assert len(changed) == 10 and changed.fs == 4.0


# -- safe expressions ------------------------------------------------------------------------------

T = np.linspace(0.05, 0.95, 19)
ONE_ARG = sorted(n for n in FUNCTIONS if n not in ("arctan2", "atan2", "hypot", "maximum", "minimum",
                                                   "where", "mod", "power", "fmod", "heaviside"))
REFERENCE = {"asin": np.arcsin, "acos": np.arccos, "atan": np.arctan, "atan2": np.arctan2,
             "square": lambda t: np.sign(np.sin(t)), "step": lambda t: np.heaviside(t, 1.0)}


@pytest.mark.parametrize("fname", ONE_ARG)
def test_one_argument_functions_against_numpy(fname):
    ref = REFERENCE.get(fname) or getattr(np, fname)
    for arg, value in (("t", T), ("t - 0.5", T - 0.5), ("3*t", 3 * T)):
        with np.errstate(all="ignore"):
            expected = ref(value)
        np.testing.assert_allclose(evaluate(f"{fname}({arg})", {"t": T}), expected, rtol=1e-15,
                                   equal_nan=True)


@pytest.mark.parametrize(("expr", "ref"), [
    ("arctan2(t, 1 - t)", lambda t: np.arctan2(t, 1 - t)),
    ("atan2(t - 0.5, 0.3)", lambda t: np.arctan2(t - 0.5, 0.3)),
    ("hypot(t, 2*t)", lambda t: np.hypot(t, 2 * t)),
    ("maximum(t, 0.5)", lambda t: np.maximum(t, 0.5)),
    ("minimum(t, 0.5)", lambda t: np.minimum(t, 0.5)),
    ("where(t > 0.5, t, -t)", lambda t: np.where(t > 0.5, t, -t)),
    ("mod(10*t, 3)", lambda t: np.mod(10 * t, 3)),
    ("fmod(-10*t, 3)", lambda t: np.fmod(-10 * t, 3)),
    ("power(t, 3)", lambda t: t**3),
    ("heaviside(t - 0.5, 0.5)", lambda t: np.heaviside(t - 0.5, 0.5)),
    ("t^2 + 2*t - 1", lambda t: t**2 + 2 * t - 1),
    ("-t^2", lambda t: -(t**2)),
    ("2^-t", lambda t: 2.0**-t),
    ("t // 0.1 + t % 0.1", lambda t: t // 0.1 + t % 0.1),
    ("(t > 0.2) & (t < 0.6) | (t > 0.9)", lambda t: ((t > 0.2) & (t < 0.6)) | (t > 0.9)),
    ("0.2 < t <= 0.6", lambda t: (t > 0.2) & (t <= 0.6)),
    ("(t == 0.5) + (t != 0.5)", lambda t: (t == 0.5).astype(int) + (t != 0.5)),
    ("exp(j*2*pi*t)", lambda t: np.exp(2j * np.pi * t)),
    ("exp(i*pi*t)", lambda t: np.exp(1j * np.pi * t)),
    ("e^t", lambda t: np.e**t),
    ("-inf*t", lambda t: -np.inf * t),
    ("1.5e-9*sin(2*pi*0.01*t + pi/4)", lambda t: 1.5e-9 * np.sin(2 * np.pi * 0.01 * t + np.pi / 4)),
    ("+t", lambda t: t),
])
def test_expressions_against_numpy(expr, ref):
    np.testing.assert_allclose(evaluate(expr, {"t": T}), ref(T), rtol=1e-14)
    validate(expr)


@pytest.mark.parametrize("expr", [
    "(9**9999)**9999", "((9**9999)**9999)**9999", "10**400", "1/0", "2**-1", "-(7//2)",
    "1" + "0" * 400, "-1" + "0" * 400, "9007199254740993 * t",
])
def test_scalar_arithmetic_is_bounded_and_fast(expr):
    """Python's unbounded integers must not be reachable: numbers are computed as float64."""
    with np.errstate(all="ignore"):
        v = evaluate(expr, {"t": T})
    assert np.asarray(v).dtype.kind in "fc"


@pytest.mark.parametrize("expr", [
    "t.real", "t[0]", "t[::-1]", "np.sin(t)", "sin", "sin(t)(1)", "(lambda: 1)()", "[t]", "{t}", "{1: t}",
    "(t, t)", "t if t else 1", "'s'", "b'1'", "True", "None", "...", "x", "T", "__builtins__",
    "__import__('os')", "getattr(t, 'real')", "t.__class__.__bases__", "f'{t}'", "sin(x=t)", "sin(*t)",
    "sin(**{})", "~t", "not t", "t and t", "t or t", "t << 1", "t >> 1", "t @ t", "t is t", "t in t",
    "[i for i in t]", "(y := t)", "await t", "yield t", "t;t", "import os", "1 +", "", "   ",
    "sin(t)" * 3000, "(" * 300 + "t" + ")" * 300, "-" * 150 + "t", "sin(" * 120 + "t" + ")" * 120,
    "sin()", "sin(t, t, t)", "maximum(t)", "where(t)", "round(t, 0.5)",
])
def test_expressions_refuse_anything_else(expr):
    with pytest.raises(ParameterError):
        lt.TimeSeries.from_expression(expr, fs=1, nsecs=4)


def test_constants_are_the_documented_ones():
    assert {"pi": np.pi, "e": np.e, "inf": np.inf, "j": 1j, "i": 1j} == CONSTANTS


def test_a_variable_shadows_a_constant_in_find():
    ts = lt.TimeSeries(np.arange(5.0), fs=1)
    assert ts.find("n > 2").y.tolist() == [3.0, 4.0]


def test_expression_history_keeps_the_text_not_the_samples():
    ts = lt.TimeSeries.from_expression("t^2", fs=1000, nsecs=1000)
    steps = ts.history.steps()
    assert steps[0].params["expression"] == "t^2"
    assert len(ts.history.to_script()) < 4000  # no embedded million-sample array


# -- units -----------------------------------------------------------------------------------------

SPELLINGS = [
    ("", u.dimensionless_unscaled), ("-", u.dimensionless_unscaled), ("1", u.dimensionless_unscaled),
    ("empty", u.dimensionless_unscaled), ("m", u.m), ("m^2", u.m**2), ("m^-1", 1 / u.m),
    ("m s^-2", u.m / u.s**2), ("m s^-2 Hz^-1/2", u.m / u.s**2 / u.Hz**0.5), ("Hz^(-1/2)", u.Hz**-0.5),
    ("m^(2)", u.m**2), ("m^1/3", u.m ** (1 / 3)), ("m^0.5", u.m**0.5), ("m*s", u.m * u.s),
    ("m / s", u.m / u.s), ("m2 / Hz", u.m**2 / u.Hz), ("kg m^2 s^-2", u.J), ("N m^-1", u.N / u.m),
    ("V A^-1", u.Ohm), ("Ohm", u.Ohm), ("ct", u.count), ("counts", u.count), ("cycles", u.cycle),
    ("sec", u.s), ("deg", u.deg), ("rad s^-1", u.rad / u.s), ("km", u.km), ("mm", u.mm), ("um", u.um),
    ("nm Hz^-1/2", u.nm / u.Hz**0.5), ("pm", u.pm), ("MHz", u.MHz), ("uV", u.uV), ("mV^2 Hz^-1", u.mV**2 / u.Hz),
    ("K", u.K), ("T", u.T), ("C", u.C), ("F", u.F), ("W", u.W), ("J", u.J), ("A", u.A), ("sr", u.sr),
    ("%", u.percent), ("m km^-1", u.m / u.km), ("m s^-1 m^-1", u.s**-1),
]


@pytest.mark.parametrize(("text", "unit"), SPELLINGS)
def test_unit_spellings(text, unit):
    parsed = lt.parse_unit(text)
    assert parsed == unit
    # LTPDA spelling survives a round trip, and files and scripts keep the unit
    again = lt.parse_unit(lt.format_unit(parsed))
    assert again == parsed
    obj = lt.CData(1.0, yunits=text)
    assert obj.yunits == unit
    back = lt.rebuild(obj)
    assert back.yunits == unit


@pytest.mark.parametrize("unit", [u.m, u.m**2, u.m / u.s**2 / u.Hz**0.5, u.km * u.m, u.mm / u.km,
                                  u.Unit("1000 m"), u.Unit("1e-05 V"), u.m ** (2 / 3), u.m**-1.5,
                                  u.dimensionless_unscaled, u.rad, u.deg**2, u.count / u.s, u.Jy,
                                  u.N * u.m / u.rad, (u.kg * u.m**2) ** 0.5])
def test_format_then_parse_is_the_identity(unit):
    text = lt.format_unit(unit)
    assert isinstance(text, str)
    assert lt.parse_unit(text) == unit
    assert (text == "") == (unit == u.dimensionless_unscaled)


@pytest.mark.parametrize("power", [0.123456, 1e-5, -2.5e-7, 1 / 1024, 0.1234567891234, 1 / 3, 2 / 7, -1.5, 3.75])
def test_any_power_survives_format_and_files(power):
    unit = u.m**power * u.s
    assert lt.parse_unit(lt.format_unit(unit)) == unit
    obj = lt.CData(2.0, yunits="m") ** power * lt.CData(1.0, yunits="s")
    assert obj.yunits == unit
    from pyltpda.io.native import read_bytes, write_bytes

    assert read_bytes(write_bytes(obj))[0].yunits == unit
    assert lt.rebuild(obj).yunits == unit


@pytest.mark.parametrize(("unit", "text"), [(u.m / u.s**2, "m s^-2"), (u.m**2 / u.Hz, "m^2 Hz^-1"),
                                            (u.m / u.Hz**0.5, "m Hz^-1/2"), (u.kg * u.m, "m kg"),
                                            (u.V / u.m, "V m^-1"), (u.s * u.m, "m s")])
def test_format_uses_ltpda_spelling(unit, text):
    assert lt.format_unit(unit) == text


@pytest.mark.parametrize("bad", ["furlongs", "m^", "m^x", "m s^-2 q", "^2", 3, 2.5, ["m"], {"u": "m"}])
def test_unknown_units_raise_units_error(bad):
    with pytest.raises(UnitsError):
        lt.parse_unit(bad)
    with pytest.raises((UnitsError, ParameterError)):
        lt.CData(1.0, yunits=bad)


def test_units_error_is_also_astropys():
    with pytest.raises(u.UnitsError):
        lt.parse_unit("furlongs")


def test_parse_unit_accepts_unit_objects_and_unit_quantities():
    assert lt.parse_unit(u.m) is u.m
    assert lt.parse_unit(1 * u.s) == u.s
    assert lt.parse_unit(None) == u.dimensionless_unscaled
    with pytest.raises(UnitsError):
        lt.parse_unit(2 * u.s)
