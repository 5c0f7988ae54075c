"""consolidate with differing rates: each conversion path (rational resampling down or up,
interpolation of an uneven series, a common start between grid points) against the analytic
signal, the shared grid, and the refusals."""

from __future__ import annotations

import astropy.units as u
import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import ParameterError, ParameterTypeError, XAxisError
from pyltpda.testing import assert_replays

F0 = 0.01


def cosine(fs, nsecs, t0, name):
    return lt.TimeSeries.from_expression(f"cos(2*pi*{F0}*t)", fs=fs, nsecs=nsecs, t0=t0, yunits="V",
                                         name=name)


def _check_on_one_grid(out, items, fs, atol):
    assert all(o.fs == fs for o in out)
    assert len({len(o) for o in out}) == 1 and len({o.t0.isot for o in out}) == 1
    assert len({o.toffset for o in out}) == 1
    for o, i in zip(out, items, strict=True):
        # each result is its own input's signal at the same absolute times
        local = (o.t0 - i.t0).to_value(u.s) + o.x - (i.toffset if i.fs is not None else 0.0)
        inner = slice(len(o) // 5, -len(o) // 5)
        np.testing.assert_allclose(o.y[inner], np.cos(2 * np.pi * F0 * local[inner]), atol=atol)
        assert o.yunits == i.yunits and o.name == i.name


@pytest.mark.parametrize(("rates", "fs"), [((2.0, 0.5), None), ((2.0, 0.5), 1.0), ((3.0, 2.0, 1.5), 0.5)],
                         ids=["up-to-highest", "to-a-middle-rate", "all-down"])
def test_rational_rate_changes(rates, fs):
    items = [cosine(r, 1000.0, 1e9 + k, f"s{k}") for k, r in enumerate(rates)]
    out = lt.consolidate(items, fs=fs)
    _check_on_one_grid(out, items, fs or max(rates), atol=2e-3)
    # the common span: from the latest start to the earliest end
    start = (out[0].t0 - items[0].t0).to_value(u.s) + out[0].toffset
    assert start == pytest.approx(len(rates) - 1, abs=1e-9)


def test_uneven_series_is_interpolated_onto_the_grid():
    rng = np.random.default_rng(3)
    x = np.cumsum(rng.uniform(0.8, 1.2, 900))
    x -= x[0]
    uneven = lt.TimeSeries(np.cos(2 * np.pi * F0 * x), x=x, t0=1e9, yunits="V", name="uneven")
    even = cosine(2.0, 850.0, 1e9, "even")
    assert uneven.fs is None
    a, b = lt.consolidate([even, uneven], method="spline")
    assert a.fs == b.fs == 2.0 and len(a) == len(b)
    local = (b.t0 - uneven.t0).to_value(u.s) + b.x
    np.testing.assert_allclose(b.y[10:-10], np.cos(2 * np.pi * F0 * local[10:-10]), atol=1e-5)


def test_start_between_grid_points_is_interpolated():
    a = cosine(1.0, 600.0, 1e9, "a")
    b = cosine(1.0, 600.0, 1e9 + 0.25, "b")       # same rate, a quarter sample later
    c, d = lt.consolidate([a, b], method="spline")
    assert c.fs == d.fs == 1.0 and len(c) == len(d) and c.toffset == d.toffset == pytest.approx(0.25)
    local = (d.t0 - b.t0).to_value(u.s) + d.x
    np.testing.assert_allclose(d.y[5:-5], np.cos(2 * np.pi * F0 * local[5:-5]), atol=1e-6)
    locala = (c.t0 - a.t0).to_value(u.s) + c.x
    np.testing.assert_allclose(c.y[5:-5], np.cos(2 * np.pi * F0 * locala[5:-5]), atol=1e-6)


def test_consolidated_series_replay(tmp_path):
    items = [cosine(2.0, 200.0, 1e9, "a"), cosine(0.5, 200.0, 1e9 + 2.0, "b")]
    out = lt.consolidate(items)
    assert_replays(out[1], tmp_path, script="in-process", changes={"consolidate": {"fs": 1.0}})


def test_consolidate_refusals():
    a = cosine(1.0, 100.0, 0.0, "a")
    with pytest.raises(ParameterTypeError, match="objects=.* must be a list of TimeSeries"):
        lt.consolidate(a)
    with pytest.raises(ParameterError, match=r"objects=\[\] is empty"):
        lt.consolidate([])
    with pytest.raises(ParameterTypeError, match=r"objects\[1\] is a FrequencySeries, not a TimeSeries"):
        lt.consolidate([a, lt.FrequencySeries([1.0], f=[1.0])])
    with pytest.raises(ParameterError, match="fs"):
        lt.consolidate([a, a], fs=0.0)
    with pytest.raises(ParameterError, match="method"):
        lt.consolidate([a, a], method="cubic-ish")
    with pytest.raises(XAxisError, match="no common time span"):
        lt.consolidate([a, cosine(2.0, 100.0, 500.0, "late")])
