"""Testing helpers for pyltpda objects (like ``xarray.testing``).

The one way to say "round trip" in a test:

* :func:`assert_equal` — identical data (bit for bit), units and metadata; the message lists the
  differences (``a.equals(b)`` only says False);
* :func:`assert_allclose` — equal within tolerances;
* :func:`assert_rebuilds` — ``pyltpda.rebuild(obj)`` equals ``obj`` (and, with ``changes=``, a
  rebuild with changed parameters differs from it);
* :func:`assert_script_replays` — ``obj.history.to_script()`` run in this interpreter, or in a
  fresh Python process, gives ``obj``;
* :func:`assert_replays` — all of them: rebuild, native file, script, repository.

Examples
--------
>>> import pyltpda as lt
>>> from pyltpda.testing import assert_equal, assert_allclose, assert_rebuilds
>>> a = lt.TimeSeries([1.0, 2.0], fs=1.0, yunits="m")
>>> assert_equal(lt.rebuild(a), a)
>>> assert_allclose(a * (1 + 1e-12), a, rtol=1e-10)
>>> _ = assert_rebuilds(a * 2.0, changes={"mul": {"b": 3.0}})
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["assert_allclose", "assert_equal", "assert_rebuilds", "assert_replays", "assert_script_replays",
           "timeseries_strategy"]


def assert_equal(actual: Any, expected: Any, *, what: str = "objects") -> None:
    """Assert identical data (bit for bit), units and metadata; the message lists the differences.

    ``what`` names the comparison in the message (``"the rebuild"``, ``"the loaded file"``...).
    Lists and tuples of objects (an operation with several outputs) are compared item by item.
    """
    if isinstance(expected, list | tuple):
        if not isinstance(actual, list | tuple) or len(actual) != len(expected):
            raise AssertionError(f"{what} differ: {type(actual).__name__} of "
                                 f"{len(actual) if isinstance(actual, list | tuple) else '?'} items, "
                                 f"expected {len(expected)}")
        for i, (a, e) in enumerate(zip(actual, expected, strict=True)):
            assert_equal(a, e, what=f"{what} [{i}]")
        return
    diffs = actual.differences(expected)
    if diffs:
        raise AssertionError(f"{what} differ:\n  " + "\n  ".join(diffs))


def assert_rebuilds(obj: Any, *, changes: Any = None) -> Any:
    """Assert that ``pyltpda.rebuild(obj)`` equals ``obj`` bit for bit; return the rebuild.

    ``changes`` (a ``rebuild(changes=...)`` mapping), when given, must change the result: the
    rebuild with changes differs from ``obj`` — proof that the changed parameter is used.

    Examples
    --------
    >>> import pyltpda as lt
    >>> from pyltpda.testing import assert_rebuilds
    >>> x = lt.TimeSeries([1.0, 2.0], fs=1.0) * 2.0
    >>> assert_rebuilds(x).equals(x)
    True
    """
    import pyltpda as lt

    rebuilt = lt.rebuild(obj)
    assert_equal(rebuilt, obj, what="the rebuild and the object")
    if changes is not None and lt.rebuild(obj, changes=changes).equals(obj):
        raise AssertionError(f"rebuild(changes={changes!r}) gave the same object: the change is ignored")
    return rebuilt


def assert_script_replays(obj: Any, tmp_path: Any = None) -> Any:
    """Assert that ``obj.history.to_script()`` recreates ``obj``; return the script's result.

    Without ``tmp_path`` the script runs in this interpreter (milliseconds); with it, in a fresh
    Python process (a new interpreter, cold caches: about a second), saving its result to a file
    in ``tmp_path`` that is loaded and compared.

    Examples
    --------
    >>> import pyltpda as lt
    >>> from pyltpda.testing import assert_script_replays
    >>> x = lt.TimeSeries([1.0, 2.0], fs=1.0, name="x") + 1.0
    >>> assert_script_replays(x).name
    'x'
    """
    script = obj.history.to_script()
    if tmp_path is None:
        namespace: dict[str, Any] = {"__name__": "pyltpda_replay"}
        exec(compile(script, "<rebuild script>", "exec"), namespace)  # generated here, from a history
        result = namespace["result"]
    else:
        import subprocess
        import sys
        from pathlib import Path

        import pyltpda as lt

        tmp = Path(tmp_path)
        script_path, out = tmp / "replay_script.py", tmp / "replay_script.lt"
        script_path.write_text(script)
        run = subprocess.run([sys.executable, str(script_path), str(out)], capture_output=True,
                             text=True, check=False, timeout=600)
        if run.returncode:
            raise AssertionError(f"the rebuild script failed ({run.returncode}):\n{run.stderr[-4000:]}")
        result = lt.load(out)
    assert_equal(result, obj, what="the script's result and the object")
    return result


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
        A scratch directory (pytest's ``tmp_path``; created when missing).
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
    from pathlib import Path

    import pyltpda as lt

    if script not in (True, False, "in-process"):
        raise ValueError(f"{script=} must be True, False or 'in-process'")
    tmp = Path(tmp_path)
    tmp.mkdir(parents=True, exist_ok=True)
    assert_rebuilds(obj, changes=changes)
    path = tmp / "replay.lt"
    obj.save(path)
    loaded = lt.load(path)
    assert_equal(loaded, obj, what="the loaded file and the object")
    assert_equal(lt.rebuild(loaded), obj, what="the rebuild of the loaded file and the object")
    if script == "in-process":
        assert_script_replays(obj)
    elif script is True:
        assert_script_replays(obj, tmp)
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
        assert_equal(retrieved, obj, what="the object retrieved from the repository and the object")
        assert_equal(lt.rebuild(retrieved), obj, what="the rebuild of the retrieved object and the object")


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
