"""pyltpda.testing: each helper passes on a faithful object and fails, naming the difference, on
an unfaithful one (a helper that cannot fail would check nothing)."""

from __future__ import annotations

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.testing import (
    assert_allclose,
    assert_equal,
    assert_rebuilds,
    assert_replays,
    assert_script_replays,
)


@pytest.fixture
def good():
    return (lt.TimeSeries(np.arange(6.0), fs=2.0, yunits="m", name="a") * 2.0).set_name("good")


@pytest.fixture
def forged(good):
    """The data of ``good`` times 3, with ``good``'s history: nothing replays it."""
    return lt.TimeSeries(good.y * 1.5, fs=2.0, yunits="m", name="good")._with_history(good.history.node)


def test_assert_equal_lists_the_differences(good):
    assert_equal(lt.rebuild(good), good)
    other = good + 1e-12
    with pytest.raises(AssertionError, match="objects differ:\n  .*y"):
        assert_equal(other, good)
    with pytest.raises(AssertionError, match="the file differ"):
        assert_equal(other, good, what="the file")
    assert_equal([good, good], [lt.rebuild(good), lt.rebuild(good)])
    with pytest.raises(AssertionError, match=r"objects \[1\] differ"):
        assert_equal([good, other], [good, good])
    with pytest.raises(AssertionError, match="list of 1 items, expected 2"):
        assert_equal([good], [good, good])


def test_assert_allclose(good):
    assert_allclose(good * (1 + 1e-12), good, rtol=1e-10)
    with pytest.raises(AssertionError, match="y differs"):
        assert_allclose(good * (1 + 1e-6), good, rtol=1e-10)
    with pytest.raises(AssertionError, match="units differ"):
        assert_allclose(lt.TimeSeries(good.y, fs=2.0, yunits="s"), good)
    with pytest.raises(AssertionError, match="types differ: FrequencySeries != TimeSeries"):
        assert_allclose(lt.FrequencySeries(good.y, f=np.arange(6.0), yunits="m"), good)


def test_assert_rebuilds(good, forged):
    assert assert_rebuilds(good, changes={"mul": {"b": 3.0}}).equals(good)
    with pytest.raises(AssertionError, match="the rebuild and the object differ"):
        assert_rebuilds(forged)
    with pytest.raises(AssertionError, match="gave the same object: the change is ignored"):
        assert_rebuilds(good, changes={"mul": {"b": 2.0}})      # the recorded value: no change


def test_assert_script_replays(good, forged, tmp_path):
    assert assert_script_replays(good).equals(good)
    assert assert_script_replays(good, tmp_path).equals(good)          # in a fresh process
    with pytest.raises(AssertionError, match="the script's result and the object differ"):
        assert_script_replays(forged)


def test_assert_replays(good, forged, tmp_path):
    assert_replays(good, tmp_path / "a", script="in-process", changes={"mul": {"b": 3.0}})
    (tmp_path / "b").mkdir()
    with pytest.raises(AssertionError, match="the rebuild and the object differ"):
        assert_replays(forged, tmp_path / "b", script=False, repository=False)
    with pytest.raises(ValueError, match="script='fresh' must be True, False or 'in-process'"):
        assert_replays(good, tmp_path, script="fresh")
