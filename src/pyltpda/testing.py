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

__all__ = ["assert_allclose", "assert_equal", "assert_replays", "timeseries_strategy"]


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


def assert_replays(obj: Any, tmp_path: Any, *, script: bool | str = True, repository: bool = True,
                   changes: Any = None) -> None:
    """Assert that ``obj`` replays in every way pyltpda offers, bit for bit.

    1. ``pyltpda.rebuild(obj)`` equals ``obj``;
    2. a native file round trip equals ``obj``, and the loaded object rebuilds equal;
    3. with ``script=True``, ``obj.history.to_script()`` run in a fresh Python process (a new
       interpreter, cold caches) saves an object equal to ``obj``; with ``script="in-process"``
       the script runs in this interpreter (fast: for loops over many cases) and its ``result``
       equals ``obj``;
    4. with ``repository=True``, a fresh SQLite repository in ``tmp_path`` returns an equal
       object, which rebuilds equal.

    ``changes`` (a ``rebuild(changes=...)`` mapping), when given, must change the result: the
    rebuild with changes differs from ``obj`` — proof that the changed parameter is used.

    Parameters
    ----------
    obj : pyltpda object
        The result to check (it must carry a history).
    tmp_path : path-like
        A scratch directory (pytest's ``tmp_path``).
    script : bool or "in-process"
        Also run the script round trip: ``True`` in a new interpreter (about a second: it imports
        pyltpda), ``"in-process"`` in this one (milliseconds), ``False`` not at all.
    repository : bool
        Also run the repository round trip.
    changes : mapping, optional
        Parameter changes for one more rebuild that must differ from ``obj``.

    Examples
    --------
    >>> import pyltpda as lt, tempfile
    >>> from pyltpda.testing import assert_replays
    >>> x = lt.TimeSeries.randn(fs=10, nsecs=10, seed=1, yunits="m").detrend(order=1)
    >>> assert_replays(x, tempfile.mkdtemp(), script=False)
    """
    import subprocess
    import sys
    from pathlib import Path

    import pyltpda as lt

    if script not in (True, False, "in-process"):
        raise ValueError(f"{script=} must be True, False or 'in-process'")
    tmp = Path(tmp_path)
    assert_equal(lt.rebuild(obj), obj)
    path = tmp / "replay.lt"
    obj.save(path)
    loaded = lt.load(path)
    assert_equal(loaded, obj)
    assert_equal(lt.rebuild(loaded), obj)
    if script == "in-process":
        namespace: dict[str, Any] = {"__name__": "pyltpda_replay"}
        exec(compile(obj.history.to_script(), "<rebuild script>", "exec"), namespace)  # generated here
        assert_equal(namespace["result"], obj)
    elif script is True:
        script_path, out = tmp / "replay_script.py", tmp / "replay_script.lt"
        script_path.write_text(obj.history.to_script())
        run = subprocess.run([sys.executable, str(script_path), str(out)], capture_output=True,
                             text=True, check=False, timeout=600)
        if run.returncode:
            raise AssertionError(f"the rebuild script failed ({run.returncode}):\n{run.stderr[-4000:]}")
        assert_equal(lt.load(out), obj)
    if repository:
        from pyltpda.repository import init_repository

        url = f"sqlite:///{tmp / 'replay.db'}"
        if not (tmp / "replay.db").exists():
            init_repository(url)
        with lt.Repository(url) as repo:
            record = repo.submit(obj, experiment_title="assert_replays",
                                 experiment_description="round trip of one object",
                                 analysis_description="pyltpda.testing.assert_replays")
            retrieved = repo.retrieve(record.uuids[0])
        assert_equal(retrieved, obj)
        assert_equal(lt.rebuild(retrieved), obj)
    if changes is not None and lt.rebuild(obj, changes=changes).equals(obj):
        raise AssertionError(f"rebuild(changes={changes!r}) gave the same object: the change is ignored")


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
