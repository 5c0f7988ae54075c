"""Testing helpers for pyltpda objects (like ``xarray.testing``).

Examples
--------
>>> import pyltpda as lt
>>> from pyltpda.testing import assert_equal, assert_allclose
>>> a = lt.TimeSeries([1.0, 2.0], fs=1.0, yunits="m")
>>> assert_equal(lt.rebuild(a), a)
>>> assert_allclose(a * (1 + 1e-12), a, rtol=1e-10)
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["assert_allclose", "assert_equal", "timeseries_strategy"]


def assert_equal(actual: Any, expected: Any) -> None:
    """Assert identical data (bit for bit), units and metadata; the message lists the differences."""
    diffs = actual.differences(expected)
    if diffs:
        raise AssertionError("objects differ:\n  " + "\n  ".join(diffs))


def assert_allclose(actual: Any, expected: Any, *, rtol: float = 1e-7, atol: float = 0.0) -> None:
    """Assert equal type, units and axis, and y (and dy) equal within tolerances."""
    if type(actual) is not type(expected):
        raise AssertionError(f"types differ: {type(actual).__name__} != {type(expected).__name__}")
    if actual.yunits != expected.yunits:
        raise AssertionError(f"units differ: {actual.yunits} != {expected.yunits}")
    if hasattr(expected, "x") and not hasattr(expected, "value"):
        np.testing.assert_allclose(actual.x, expected.x, rtol=rtol, atol=atol, err_msg="x differs")
    np.testing.assert_allclose(actual.y, expected.y, rtol=rtol, atol=atol, err_msg="y differs")
    if (actual.dy is None) != (expected.dy is None):
        raise AssertionError("only one object has uncertainties")
    if actual.dy is not None:
        np.testing.assert_allclose(actual.dy, expected.dy, rtol=rtol, atol=atol, err_msg="dy differs")


def timeseries_strategy(*, max_len: int = 64, units: tuple[str, ...] = ("", "m", "V", "m s^-2")) -> Any:
    """A hypothesis strategy of evenly sampled TimeSeries with finite values."""
    from hypothesis import strategies as st
    from hypothesis.extra.numpy import arrays

    import pyltpda as lt

    finite = st.floats(-1e9, 1e9, allow_nan=False, allow_infinity=False)
    return st.builds(
        lambda y, fs, un, name: lt.TimeSeries(y, fs=fs, yunits=un, name=name),
        arrays(np.float64, st.integers(1, max_len), elements=finite),
        st.floats(1e-3, 1e4), st.sampled_from(units), st.text(max_size=12),
    )
