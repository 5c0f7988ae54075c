"""Matrix: every preprocessing operation × every object kind.

Where an operation applies, its result is a new immutable object of the right kind whose history
ends in the operation, replays bit for bit (rebuild, file, script) and, rebuilt with a
changed parameter, gives a different result (the change is used); the inputs are untouched.  Where
it does not apply, it raises one of pyltpda's errors (never an AttributeError, IndexError or numpy
error) whose message names the operation and why the object is refused.
"""

from __future__ import annotations

import inspect
from typing import Any

import astropy.units as u
import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import PyltpdaError
from pyltpda.io.native import read_bytes, write_bytes
from pyltpda.testing import assert_equal, assert_replays

T0 = "2017-09-14T09:50:45"


def _kinds() -> dict[str, Any]:
    n = 64
    t = np.arange(n) / 4.0
    y = np.sin(0.7 * t) + 0.1 * t
    x_uneven = np.cumsum(np.random.default_rng(3).uniform(0.1, 0.4, n))
    return {
        "even": lt.TimeSeries(y, fs=4.0, t0=T0, yunits="m", dy=np.full(n, 0.01), name="even"),
        "even_nan": lt.TimeSeries(np.where(np.arange(n) == 20, np.nan, y), fs=4.0, t0=T0, yunits="m", name="nan"),
        "uneven": lt.TimeSeries(np.cos(x_uneven), x=x_uneven, t0=T0, yunits="V", name="uneven"),
        "complex": lt.TimeSeries(np.exp(1j * t), fs=4.0, t0=T0, yunits="m", name="complex"),
        "fs": lt.FrequencySeries(1.0 + t + 0.5 * np.sin(2.1 * t), f=t, yunits="m^2 Hz^-1", fs=8.0, enbw=0.25, navs=3, name="psd"),
        "xy": lt.XYData(y, x=t - 3.0, xunits="K", yunits="A", name="xy"),
        "cdata": lt.CData(np.arange(6.0).reshape(2, 3), yunits="kg", name="c"),
        "cscalar": lt.CData(2.0, yunits="kg", dy=0.1, name="k"),
    }


KINDS = _kinds()


def _x(obj: Any) -> np.ndarray:
    """The x axis, or a stand-in for objects that have none (the call must then refuse them)."""
    return np.asarray(getattr(obj, "x", [0.0, 1.0]), dtype=float)

def _call(func: Any, *args: Any, index: int | None = None, **kwargs: Any) -> Any:
    """``call(obj, **changes)``: ``func(obj, *args, **kwargs)`` with ``changes`` applied to the
    bound parameters (arguments that are callables are computed from ``obj``)."""
    def call(obj: Any, **changes: Any) -> Any:
        bound = inspect.signature(func).bind(obj, *(a(obj) if callable(a) else a for a in args),
                                             **{k: v(obj) if callable(v) else v for k, v in kwargs.items()})
        bound.arguments.update(changes)
        out = func(*bound.args, **bound.kwargs)
        return out if index is None else out[index]
    return call


# operation: (call, parameter change for rebuild or None); a change must alter the result of every
# kind the operation applies to, except the kinds listed in UNCHANGEABLE, and the rebuild with the
# change must equal a direct call with the changed parameters.
OPS: dict[str, tuple[Any, Any]] = {
    "detrend": (_call(lt.detrend, order=2), {"order": 1}),
    "diff": (_call(lt.diff, method="3point"), {"method": "2point"}),
    "integrate": (_call(lt.integrate, method="cumulative"), {"initial": 1.0}),
    "smoother": (_call(lt.smoother, width=5), {"width": 3}),
    "spikecleaning": (_call(lt.spikecleaning, seed=1), {"kspike": 1.0}),
    "gapfilling": (_call(lt.gapfilling), {"gaps": [[2.0, 3.0]], "method": "spline"}),
    "timeaverage": (_call(lt.timeaverage, start=lambda o: _x(o)[0], duration=2.0, repetitions=3),
                    {"repetitions": 2}),
    "bin_data": (_call(lt.bin_data, resolution=2.0, scale="lin"), {"resolution": 4.0}),
    "offset": (_call(lt.offset, 1.5), {"value": 2.5}),
    "scale": (_call(lt.scale, 2.0), {"factor": -1.0}),
    "interp": (_call(lt.interp, x=lambda o: np.linspace(_x(o)[0], _x(o)[-1], 17)), {"method": "spline"}),
    "interpmissing": (_call(lt.interpmissing), {"method": "pchip"}),
    "resample": (_call(lt.resample, 2.0), {"fs": 8.0}),
    "downsample": (_call(lt.downsample, 2), {"factor": 4}),
    "pre_dsmean": (_call(lt.dsmean, 4), {"factor": 2}),
    "upsample": (_call(lt.upsample, 2), {"method": "hold"}),
    "fixfs": (_call(lt.fixfs, 2.0), {"fs": 1.0}),
    "heterodyne": (_call(lt.heterodyne, 0.5, bandwidth=0.1), {"bandwidth": 0.2}),
    "delay": (_call(lt.delay, 0.3), {"method": "lagrange"}),
    "split": (_call(lt.split, chunks=3, index=1), {"chunks": 2}),
    "select": (_call(lt.select, [0, 3, 4, 9]), {"indices": [1, 2]}),
    "pad": (_call(lt.pad, before=2, after=3), {"mode": "edge"}),
    "zeropad": (_call(lt.zeropad), {"factor": 3.0}),
    "removeval": (_call(lt.removeval, values=lambda o: [float(np.reshape(o.y, -1)[-1].real)]),
                  lambda o: {"values": [float(np.reshape(o.y, -1)[0].real)]}),
    "find": (_call(lt.find, "abs(y) >= 0.5"), {"condition": "n < 5"}),
    "sort": (_call(lt.sort), None),
    "timeshift": (_call(lt.timeshift, 5.0), {"offset": -1.0}),
    "join": (lambda o: lt.join(lt.split(o, chunks=2)[::-1]), None),
    "consolidate": (lambda o: lt.consolidate([o, lt.resample(o, 2.0)])[1], None),
}

APPLIES = {
    "detrend": {"even", "uneven", "complex", "xy"},
    "diff": {"even", "uneven", "complex", "xy"},
    "integrate": {"even", "uneven", "complex", "fs", "xy"},
    "smoother": {"even", "uneven", "complex", "fs", "xy"},
    "spikecleaning": {"even"},
    "gapfilling": {"even_nan", "even", "uneven", "complex"},
    "timeaverage": {"even", "uneven", "complex"},
    "bin_data": {"uneven", "fs", "xy", "even", "complex"},
    "offset": {"even", "uneven", "complex", "fs", "xy", "cdata", "cscalar", "even_nan"},
    "scale": {"even", "uneven", "complex", "fs", "xy", "cdata", "cscalar", "even_nan"},
    "interp": {"even", "uneven", "complex", "fs", "xy"},
    "interpmissing": {"even_nan", "even", "uneven", "complex", "fs", "xy"},
    "resample": {"even", "complex"},
    "downsample": {"even", "complex", "even_nan"},
    "pre_dsmean": {"even", "complex"},
    "upsample": {"even", "complex", "even_nan"},
    "fixfs": {"even", "uneven", "complex"},
    "heterodyne": {"even", "complex"},
    "delay": {"even", "complex"},
    "split": {"even", "uneven", "complex", "fs", "xy", "even_nan"},
    "select": {"even", "uneven", "complex", "fs", "xy", "even_nan"},
    "pad": {"even", "complex", "even_nan"},
    "zeropad": {"even", "complex", "even_nan"},
    "removeval": {"even", "uneven", "complex", "fs", "xy", "cdata", "even_nan"},
    "find": {"even", "uneven", "complex", "fs", "xy", "cdata", "cscalar", "even_nan"},
    "sort": {"even", "uneven", "complex", "fs", "xy", "cdata", "cscalar", "even_nan"},
    "timeshift": {"even", "uneven", "complex", "even_nan"},
    "join": {"even", "uneven", "complex", "fs", "xy", "even_nan"},
    "consolidate": {"even", "complex"},
}
CASES = [(op, kind) for op in OPS for kind in KINDS]

# (op, kind): why no parameter change can alter the result there.
UNCHANGEABLE = {
    **{("interpmissing", k): "nothing is missing: the result is the input" for k in
       ("even", "uneven", "complex", "fs", "xy")},
    ("find", "cscalar"): "a scalar is either kept whole or refused ('no sample is left')",
}


def _refusal_reason(op: str, obj: Any, param: str) -> str:
    """A regular expression for why ``op`` refuses ``obj`` (the message must say it, naming the
    refused parameter ``param`` and the object)."""
    if obj.name == "nan":
        return rf"{param}='nan' contains nan at index 20"
    if op == "spikecleaning" and obj.name == "complex":
        return rf"{param}='complex'.*real data"
    if op == "removeval":
        return rf"no sample of {param}={obj.name!r} is left"
    if obj.name == "uneven":
        return rf"{param}='uneven' is unevenly sampled"
    return rf"{param}= needs a .*, got {type(obj).__name__}"


def test_every_preprocessing_operation_is_in_the_matrix():
    assert set(lt.operations("preprocessing")["preprocessing"]) <= set(OPS) | {"common_interval", "Timespan",
                                                                               "pre_timespan_of"}


def _frozen(obj: Any) -> None:
    for arr in (obj.y, obj.dy, getattr(obj, "x", None)):
        if arr is not None:
            assert not arr.flags.writeable
            with pytest.raises(ValueError):
                arr[...] = 0


@pytest.mark.parametrize(("op", "kind"), CASES)
def test_operation_on_kind(op, kind, tmp_path):
    obj = KINDS[kind]
    before = read_bytes(write_bytes(obj))[0]
    call, change = OPS[op]
    if kind not in APPLIES[op]:
        # join and consolidate call split/resample first: the refusal comes from there
        called = {"join": "split", "consolidate": "resample", "pre_dsmean": "dsmean"}.get(op, op)
        param = next(iter(inspect.signature(getattr(lt, called)).parameters))
        with pytest.raises(PyltpdaError, match=rf"^{called}: .*{_refusal_reason(op, obj, param)}"):
            call(obj)
        return
    out = call(obj)
    assert out is not obj
    assert isinstance(out, lt.TimeSeries | lt.FrequencySeries | lt.XYData | lt.CData)
    _frozen(out)
    assert out.history.node.op == op or (op == "split" and out.history.node.output == 1)
    # inputs untouched
    assert obj.equals(before), obj.differences(before)
    if (op, kind) in UNCHANGEABLE:
        np.testing.assert_array_equal(out.y, obj.y)
        change = None
    elif callable(change):
        change = change(obj)
    # rebuild, file and in-process script round trips; a changed parameter matters
    assert_replays(out, tmp_path, script="in-process", repository=False,
                   changes=None if change is None else {op: change})
    if change is not None:
        # ... and is used as given: the rebuild with it is the direct call with it, bit for bit
        assert_equal(lt.rebuild(out, changes={op: change}), call(obj, **change))


@pytest.mark.parametrize("op", sorted(set(OPS) - {"join", "consolidate"}))
@pytest.mark.parametrize("bad", [np.arange(5.0), [1.0, 2.0], 3.0, None, "ts"])
def test_operations_refuse_non_objects(op, bad):
    func = getattr(lt, op if op != "pre_dsmean" else "dsmean")
    with pytest.raises(PyltpdaError):
        func(bad)


@pytest.mark.parametrize("op", ["join", "consolidate"])
@pytest.mark.parametrize("bad", [[], [np.arange(3.0)], [KINDS["even"], KINDS["cdata"]], [KINDS["cdata"]]])
def test_list_operations_refuse_bad_lists(op, bad):
    with pytest.raises(PyltpdaError):
        getattr(lt, op)(bad)


@pytest.mark.parametrize(("op", "kind"), [(op, k) for op in OPS for k in sorted(APPLIES[op])
                                          if k not in ("even_nan",)])
def test_units_follow_the_documented_rules(op, kind):
    obj = KINDS[kind]
    out = OPS[op][0](obj)
    xunit = obj.xunits if hasattr(obj, "xunits") else None
    if op == "diff":
        assert out.yunits == obj.yunits / xunit
    elif op == "integrate":
        assert out.yunits == obj.yunits * xunit
    else:
        assert out.yunits == obj.yunits
    if isinstance(obj, lt.TimeSeries) and isinstance(out, lt.TimeSeries):
        assert out.t0 == obj.t0
    if isinstance(obj, lt.XYData) and isinstance(out, lt.XYData):
        assert out.xunits == obj.xunits


SHORT = {"empty": lt.TimeSeries([], fs=1.0, name="empty"), "one": lt.TimeSeries([1.0], fs=1.0, name="one"),
         "two": lt.TimeSeries([1.0, 2.0], fs=1.0, name="two")}
SHORT_CALLS = {
    "detrend": lambda o: lt.detrend(o), "diff": lambda o: lt.diff(o), "integrate": lambda o: lt.integrate(o),
    "smoother": lambda o: lt.smoother(o, width=1), "spikecleaning": lambda o: lt.spikecleaning(o),
    "gapfilling": lambda o: lt.gapfilling(o), "timeaverage": lambda o: lt.timeaverage(o, times=[0, 1]),
    "bin_data": lambda o: lt.bin_data(o, resolution=1.0), "interp_fs": lambda o: lt.interp(o, fs=2.0),
    "interp_x": lambda o: lt.interp(o, x=[0.5]), "interpmissing": lambda o: lt.interpmissing(o),
    "resample": lambda o: lt.resample(o, 2.0), "downsample": lambda o: lt.downsample(o, 2),
    "dsmean": lambda o: lt.dsmean(o, 2), "upsample": lambda o: lt.upsample(o, 2), "fixfs": lambda o: lt.fixfs(o),
    "heterodyne": lambda o: lt.heterodyne(o, 0.25), "delay": lambda o: lt.delay(o, 1.0),
    "split": lambda o: lt.split(o, chunks=1), "pad": lambda o: lt.pad(o, before=1), "zeropad": lambda o: lt.zeropad(o),
    "removeval": lambda o: lt.removeval(o), "find": lambda o: lt.find(o, "y > 0"), "sort": lambda o: lt.sort(o),
    "timeshift": lambda o: lt.timeshift(o, 1.0), "join": lambda o: lt.join([o]),
}


@pytest.mark.parametrize("op", sorted(SHORT_CALLS))
@pytest.mark.parametrize("kind", sorted(SHORT))
def test_empty_and_short_series_work_or_raise_pyltpda_errors(op, kind):
    try:
        out = SHORT_CALLS[op](SHORT[kind])
    except PyltpdaError:
        return
    for o in out if isinstance(out, list) else [out]:
        assert lt.rebuild(o).equals(o)


@pytest.mark.parametrize("times", [np.array([1.0, 3.0]) * u.s, np.array([[1.0, 3.0], [4.0, 6.0]]) * u.s,
                                   [1 * u.s, 3000 * u.ms]])
def test_times_may_be_quantities(times):
    ts = KINDS["even"]
    parts = ts.split(times=times)
    assert parts[0].x[0] == pytest.approx(1.0) and parts[0].x[-1] < 3.0
    assert ts.timeaverage(times=times).x[0] == pytest.approx(2.0)
