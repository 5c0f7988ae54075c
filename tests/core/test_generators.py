import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import ParameterError
from pyltpda.testing import assert_rebuilds


def test_from_expression_matches_numpy():
    ts = lt.TimeSeries.from_expression("1e-9*sin(2*pi*0.01*t)", fs=10, nsecs=1000, yunits="m")
    t = np.arange(10000) / 10.0
    np.testing.assert_allclose(ts.y, 1e-9 * np.sin(2 * np.pi * 0.01 * t), rtol=0, atol=1e-24)
    assert_rebuilds(ts)


def test_expression_power_caret_and_functions():
    ts = lt.TimeSeries.from_expression("t^2 + exp(-t) * (t > 1)", fs=1, nsecs=3)
    t = np.arange(3.0)
    np.testing.assert_allclose(ts.y, t**2 + np.exp(-t) * (t > 1), rtol=1e-15)


@pytest.mark.parametrize(
    "expr",
    [
        "__import__('os').system('echo hacked')",
        "t.__class__",
        "open('/etc/passwd')",
        "[x for x in (1,2)]",
        "lambda: 1",
        "t[0]",
        "np.sin(t)",
        "sin(t, out=t)",
        "'abc'",
        "eval('1')",
        "(" * 500 + "t" + ")" * 500,
        "9**9**9**9",
    ],
)
def test_expression_refuses_unsafe_constructs(expr):
    with pytest.raises(ParameterError):
        lt.TimeSeries.from_expression(expr, fs=1, nsecs=2)


def test_zeros_ones_sine():
    assert np.all(lt.TimeSeries.zeros(fs=2, nsecs=3).y == 0)
    assert len(lt.TimeSeries.ones(fs=2, nsecs=3)) == 6
    s = lt.TimeSeries.sine(fs=100, nsecs=1, f=5.0, amplitude=2.0, phase=0.3)
    t = np.arange(100) / 100
    np.testing.assert_allclose(s.y, 2 * np.sin(2 * np.pi * 5 * t + 0.3), atol=1e-14)


@pytest.mark.statistical(seed=42)
def test_randn_seeded_statistics_and_recorded_seed(stat_seed):
    a = lt.TimeSeries.randn(fs=100, nsecs=1000, sigma=3.0, seed=stat_seed)
    assert abs(np.std(a.y) - 3.0) < 3.0 * 5 / np.sqrt(2 * 1e5)  # 5 sigma of the std estimate (σ/√(2n))
    assert abs(np.mean(a.y)) < 5 * 3.0 / np.sqrt(1e5)
    b = lt.TimeSeries.randn(fs=100, nsecs=10)
    seed = b.history.steps()[-1].params["seed"]
    assert isinstance(seed, int)
    c = lt.TimeSeries.randn(fs=100, nsecs=10, seed=seed)
    np.testing.assert_array_equal(b.y, c.y)
    assert_rebuilds(b)


def test_chirp_and_square():
    c = lt.TimeSeries.chirp(fs=1000, nsecs=1, f0=1, f1=10)
    assert c.y[0] == 1.0
    sq = lt.TimeSeries.square(fs=8, nsecs=1, f=1, duty=0.25)
    np.testing.assert_array_equal(sq.y, [1, 1, -1, -1, -1, -1, -1, -1])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"fs": 0, "nsecs": 1}, "fs=0"), ({"fs": 10, "nsecs": -1}, "nsecs=-1"),
     ({"fs": 3, "nsecs": 0.5}, "whole number")],
)
def test_bad_generator_parameters(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        lt.TimeSeries.zeros(**kwargs)


def test_from_text_csv_and_rebuild_without_file(tmp_path):
    p = tmp_path / "d.csv"
    p.write_text("# t, a, b\n0,1.5,10\n1,2.5,20\n2,3.5,30\n")
    a, b = lt.TimeSeries.from_text(p, columns=(0, 1, 2), delimiter=",", yunits="V")
    np.testing.assert_array_equal(a.y, [1.5, 2.5, 3.5])
    np.testing.assert_array_equal(b.y, [10, 20, 30])
    assert a.fs == 1.0
    p.unlink()
    assert_rebuilds(b)


def test_from_text_even_with_fs(tmp_path):
    p = tmp_path / "d.txt"
    p.write_text("1\n2\n3\n4\n")
    ts = lt.TimeSeries.from_text(p, columns=(0,), fs=4.0)
    assert ts.fs == 4.0 and len(ts) == 4


def test_from_text_bad_column(tmp_path):
    p = tmp_path / "d.txt"
    p.write_text("1 2\n3 4\n")
    with pytest.raises(ParameterError, match="columns"):
        lt.TimeSeries.from_text(p, columns=(0, 7))
