"""Matrix: cutting, picking and assembling series × parameter grids against reference code written here.

split (times, absolute times, samples, chunks, duration, frequencies/x, timespans) against index
arithmetic; select/find/removeval/sort against numpy; join as the inverse of split (with gaps,
overlaps, shuffled order and other t0s); pad/zeropad against numpy.pad; timeshift, timeaverage,
gapfilling, interpmissing, fixfs, consolidate, offset/scale, heterodyne, spikecleaning.
"""

from __future__ import annotations

import itertools

import astropy.units as u
import numpy as np
import pytest
from astropy.time import Time

import pyltpda as lt
from pyltpda.errors import ParameterError, ParameterTypeError, UnitsError, XAxisError
from pyltpda.testing import assert_rebuilds

T0 = "2018-07-01T00:00:00"
RNG = np.random.default_rng(99)


def even(n=40, fs=2.0, toffset=0.0, dy=True, t0=T0, name="e"):
    y = np.arange(n, dtype=float) + 0.5
    return lt.TimeSeries(y, fs=fs, toffset=toffset, t0=t0, yunits="m", name=name,
                         dy=np.linspace(0.1, 0.5, n) if dy else None)


def uneven(n=40, dy=True):
    x = np.cumsum(np.random.default_rng(4).uniform(0.1, 0.9, n))
    return lt.TimeSeries(np.sin(x), x=x, t0=T0, yunits="V", name="u", dy=np.full(n, 0.2) if dy else None)


def spectrum(n=40):
    return lt.FrequencySeries(np.linspace(1.0, 2.0, n), f=np.linspace(0.0, 3.9, n), yunits="m^2 Hz^-1",
                              enbw=np.linspace(0.1, 0.2, n), navs=np.arange(1.0, n + 1.0), fs=8.0, name="p")


def xy(n=40):
    return lt.XYData(np.cos(np.arange(n)), x=np.linspace(-2.0, 5.0, n), xunits="K", yunits="A", name="c")


def same_samples(part, whole, idx):
    np.testing.assert_array_equal(part.y, whole.y[idx])
    np.testing.assert_allclose(part.x, whole.x[idx], rtol=1e-14, atol=1e-12)
    if whole.dy is not None:
        np.testing.assert_array_equal(part.dy, whole.dy[idx])
    assert part.yunits == whole.yunits and type(part) is type(whole)
    if isinstance(whole, lt.TimeSeries):
        assert part.t0 == whole.t0


# -- split -----------------------------------------------------------------------------------------

def interval_indices(x: np.ndarray, lo: float, hi: float, closed: bool = False) -> np.ndarray:
    eps = 1e-7 * (x[1] - x[0]) if x.size > 1 else 1e-9
    m = (x >= lo - eps) & ((x <= hi + eps) if closed else (x < hi - eps))
    return np.flatnonzero(m)


INTERVALS = [(0.0, 5.0), (2.0, 4.0), (2.25, 4.75), (0.5, 0.75), (-3.0, 2.0), (18.0, 100.0), (7.0, 7.5),
             (1.0, 19.5), (3.3, 3.9)]


@pytest.mark.parametrize(("fs", "toffset"), [(2.0, 0.0), (2.0, 1.25), (0.5, 0.0), (10.0, 3.0), (3.0, -2.0)])
@pytest.mark.parametrize(("lo", "hi"), INTERVALS)
def test_split_times_of_even_series(lo, hi, fs, toffset):
    ts = even(fs=fs, toffset=toffset)
    idx = interval_indices(ts.x, lo, hi)
    if idx.size == 0:
        with pytest.raises(ParameterError, match="outside the data"):
            ts.split(times=[lo, hi])
        return
    (part,) = ts.split(times=[lo, hi])
    same_samples(part, ts, idx)
    assert part.fs == ts.fs  # a contiguous cut stays even
    inside = lo >= ts.x[0] - 1e-9 and hi <= ts.x[-1] + 1 / fs + 1e-9
    if not inside:
        with pytest.raises(ParameterError, match="not inside"):
            ts.split(times=[lo, hi], strict=True)


@pytest.mark.parametrize(("lo", "hi"), INTERVALS)
def test_split_times_of_uneven_series(lo, hi):
    ts = uneven()
    idx = interval_indices(ts.x, lo, hi)
    if idx.size == 0:
        with pytest.raises(ParameterError):
            ts.split(times=[(lo, hi)])
        return
    (part,) = ts.split(times=[(lo, hi)])
    same_samples(part, ts, idx)


@pytest.mark.parametrize("form", ["flat", "pairs", "array", "tuples"])
def test_split_interval_forms_agree(form):
    ts = even()
    spec = {"flat": [1, 3, 5, 9], "pairs": [[1, 3], [5, 9]], "array": np.array([[1, 3], [5, 9]]),
            "tuples": ((1, 3), (5, 9))}[form]
    a, b = ts.split(times=spec)
    same_samples(a, ts, interval_indices(ts.x, 1, 3))
    same_samples(b, ts, interval_indices(ts.x, 5, 9))


@pytest.mark.parametrize("as_", ["iso", "time", "gps"])
def test_split_with_absolute_times(as_):
    ts = even(fs=4.0, toffset=10.0)
    start = Time(T0, scale="utc")
    lo, hi = start + 12.5 * u.s, start + 14 * u.s
    spec = {"iso": [lo.isot, hi.isot], "time": [lo, hi], "gps": None}[as_]
    if spec is None:  # numbers are seconds from t0, whatever t0 is
        spec = [12.5, 14.0]
    (part,) = ts.split(times=spec)
    same_samples(part, ts, interval_indices(ts.x, 12.5, 14.0))


def test_split_with_timespans():
    ts = even(fs=4.0)
    spans = [lt.Timespan(Time(T0) + 1 * u.s, duration=2.0), lt.Timespan(Time(T0) + 5 * u.s, Time(T0) + 6 * u.s)]
    a, b = ts.split(timespans=spans)
    same_samples(a, ts, interval_indices(ts.x, 1, 3))
    same_samples(b, ts, interval_indices(ts.x, 5, 6))
    (c,) = ts.split(timespans=spans[0])
    assert c.equals(a)


@pytest.mark.parametrize("remainder", ["last", "keep", "drop"])
@pytest.mark.parametrize("chunks", [1, 2, 3, 7, 13, 40])
@pytest.mark.parametrize("make", [even, uneven, spectrum, xy])
def test_split_chunks(make, chunks, remainder):
    s = make()
    n, size = len(s), len(s) // chunks
    parts = s.split(chunks=chunks, remainder=remainder)
    bounds = [(i * size, (i + 1) * size) for i in range(chunks)]
    if chunks * size < n:
        if remainder == "last":
            bounds[-1] = (bounds[-1][0], n)
        elif remainder == "keep":
            bounds.append((chunks * size, n))
    assert len(parts) == len(bounds)
    for p, (a, b) in zip(parts, bounds, strict=True):
        np.testing.assert_array_equal(p.y, s.y[a:b])
        np.testing.assert_array_equal(p.x, s.x[a:b])
    if isinstance(s, lt.FrequencySeries):
        np.testing.assert_array_equal(parts[0].enbw, s.enbw[:bounds[0][1]])
        np.testing.assert_array_equal(parts[0].navs, s.navs[:bounds[0][1]])


@pytest.mark.parametrize("remainder", ["last", "keep", "drop"])
@pytest.mark.parametrize("duration", [0.5, 1.5, 3.0, 7.0, 20.0])
def test_split_duration(duration, remainder):
    ts = even(fs=2.0)
    size = round(duration * 2.0)
    parts = ts.split(duration=duration, remainder=remainder)
    k = 40 // size
    lengths = [size] * k
    if k * size < 40:
        if remainder == "last":
            lengths[-1] += 40 - k * size
        elif remainder == "keep":
            lengths.append(40 - k * size)
    assert [len(p) for p in parts] == lengths
    np.testing.assert_array_equal(np.concatenate([p.y for p in parts]), ts.y[:sum(lengths)])
    assert all(p.fs == ts.fs for p in parts)


@pytest.mark.parametrize(("a", "b"), [(0, 1), (0, 40), (5, 17), (39, 40)])
@pytest.mark.parametrize("make", [even, uneven, spectrum, xy])
def test_split_samples(make, a, b):
    s = make()
    (p,) = s.split(samples=[a, b])
    same_samples(p, s, np.arange(a, b))


@pytest.mark.parametrize(("a", "b"), [(-1, 3), (3, 3), (5, 2), (0, 41), (1.5, 3)])
def test_split_samples_refuses_bad_intervals(a, b):
    with pytest.raises(ParameterError):
        even().split(samples=[a, b])


@pytest.mark.parametrize(("lo", "hi"), [(0.0, 1.0), (0.5, 0.5), (1.0, 3.9), (2.05, 2.95), (-1.0, 0.1), (3.0, 9.0)])
@pytest.mark.parametrize("make", [spectrum, xy])
def test_split_closed_x_intervals(make, lo, hi):
    s = make()
    idx = interval_indices(s.x, lo, hi, closed=True)
    key = "frequencies" if make is spectrum else "x"
    if idx.size == 0:
        with pytest.raises(ParameterError):
            s.split(**{key: [lo, hi]})
        return
    (p,) = s.split(**{key: [lo, hi]})
    same_samples(p, s, idx)


@pytest.mark.parametrize("kw", [{}, {"chunks": 2, "samples": [0, 1]}, {"chunks": 0}, {"chunks": 41},
                                {"chunks": 2.5}, {"duration": 0.3}, {"duration": 0.0}, {"duration": 100.0},
                                {"chunks": 2, "remainder": "spread"}, {"times": [1.0]}, {"times": [3, 1]},
                                {"times": []}, {"frequencies": [0.0, 1.0]}])
def test_split_refuses_bad_requests(kw):
    with pytest.raises((ParameterError, ParameterTypeError)):
        even().split(**kw)


def test_split_times_refused_for_spectra():
    with pytest.raises(ParameterTypeError):
        spectrum().split(times=[0.0, 1.0])


# -- join: the inverse of split --------------------------------------------------------------------

SPLITS = [{"chunks": 4}, {"chunks": 3, "remainder": "keep"}, {"samples": [[0, 7], [7, 8], [8, 40]]},
          {"samples": [[0, 20], [20, 40]]}]


@pytest.mark.parametrize("order", ["as_cut", "reversed", "shuffled"])
@pytest.mark.parametrize("how", SPLITS)
@pytest.mark.parametrize("make", [even, uneven, spectrum, xy])
def test_join_undoes_split(make, how, order):
    s = make()
    parts = s.split(**how)
    if order == "reversed":
        parts = parts[::-1]
    elif order == "shuffled":
        parts = [parts[i] for i in np.random.default_rng(0).permutation(len(parts))]
    j = lt.join(parts)
    np.testing.assert_array_equal(j.y, s.y)
    np.testing.assert_allclose(j.x, s.x, rtol=1e-14, atol=1e-12)
    if s.dy is not None:
        np.testing.assert_array_equal(j.dy, s.dy)
    assert type(j) is type(s) and j.yunits == s.yunits
    if isinstance(s, lt.TimeSeries) and s.fs is not None:
        assert j.fs == s.fs
    if isinstance(s, lt.FrequencySeries):  # per-bin metadata follows the bins
        np.testing.assert_array_equal(j.enbw, s.enbw)
        np.testing.assert_array_equal(j.navs, s.navs)
        assert j.fs == s.fs


@pytest.mark.parametrize("fill", ["nan", "zeros", "linear"])
@pytest.mark.parametrize(("cut", "gap"), [((10, 13), 3), ((1, 2), 1), ((5, 25), 20)])
def test_join_fills_gaps(fill, cut, gap):
    ts = even(fs=2.0)
    a, b = ts.split(samples=[[0, cut[0]], [cut[1], 40]])
    with pytest.raises(XAxisError, match=f"gap of {gap} samples"):
        lt.join([a, b])
    j = lt.join([b, a], fill=fill)
    assert len(j) == 40 and j.fs == ts.fs
    np.testing.assert_allclose(j.x, ts.x, rtol=1e-14)
    keep = np.r_[0:cut[0], cut[1]:40]
    np.testing.assert_array_equal(j.y[keep], ts.y[keep])
    hole = j.y[cut[0]:cut[1]]
    if fill == "nan":
        assert np.isnan(hole).all() and np.isnan(j.dy[cut[0]:cut[1]]).all()
    elif fill == "zeros":
        assert (hole == 0).all()
    else:  # the straight line between the samples on each side: here the data itself
        np.testing.assert_allclose(hole, ts.y[cut[0]:cut[1]], rtol=1e-13)


@pytest.mark.parametrize("overlap", [1, 5, 15])
def test_join_drops_or_refuses_overlaps(overlap):
    ts = even()
    a, b = ts.split(samples=[[0, 20], [20 - overlap, 40]])
    j = lt.join([a, b])
    np.testing.assert_array_equal(j.y, ts.y)
    with pytest.raises(XAxisError, match=f"overlaps the previous series by {overlap}"):
        lt.join([a, b], overlap="error")
    inner = ts.split(samples=[5, 10])[0]
    np.testing.assert_array_equal(lt.join([ts, inner]).y, ts.y)  # a piece inside another adds nothing


def test_join_pieces_with_other_t0_on_the_same_grid():
    ts = even(fs=2.0)
    a, b = ts.split(samples=[[0, 20], [20, 40]])
    b2 = b.timeshift(None)  # the same samples, described from another t0
    assert b2.t0 != a.t0
    j = lt.join([a, b2])
    np.testing.assert_array_equal(j.y, ts.y)
    np.testing.assert_allclose(j.x, ts.x, rtol=1e-14)
    assert j.t0 == a.t0


@pytest.mark.parametrize(("shift", "ok"), [(0.004, True), (0.1, False), (0.25, False)])
def test_join_refuses_pieces_off_the_grid(shift, ok):
    ts = even(fs=2.0)
    a, b = ts.split(samples=[[0, 20], [20, 40]])
    b = b.timeshift(shift / 2.0)  # shift in samples / fs
    if ok:
        assert len(lt.join([a, b])) == 40
    else:
        with pytest.raises(XAxisError, match="off the sample grid"):
            lt.join([a, b])


@pytest.mark.parametrize(("other", "err"), [
    (lambda: even(fs=4.0), XAxisError), (lambda: even(dy=False), ParameterError),
    (lambda: even().set_yunits("s"), UnitsError), (lambda: spectrum(), ParameterTypeError),
    (lambda: uneven().set_yunits("m"), XAxisError)])
def test_join_refuses_mismatched_series(other, err):
    a = even(n=10)
    with pytest.raises(err):
        lt.join([a, other().timeshift(100.0) if isinstance(other(), lt.TimeSeries) else other()])


@pytest.mark.parametrize(("enbw", "navs", "expect_enbw", "expect_navs"), [
    ((0.1, 0.1), (4, 4), 0.1, 4),
    ((0.1, 0.2), (4, 8), [0.1, 0.1, 0.2, 0.2], [4, 4, 8, 8]),
    ((0.1, None), (4, 4), None, 4),
    ((np.array([0.1, 0.3]), 0.2), (None, 2), [0.1, 0.3, 0.2, 0.2], None),
])
def test_join_of_spectra_keeps_what_the_parts_agree_on(enbw, navs, expect_enbw, expect_navs):
    a = lt.FrequencySeries([1.0, 2.0], f=[0.0, 1.0], enbw=enbw[0], navs=navs[0])
    b = lt.FrequencySeries([3.0, 4.0], f=[2.0, 3.0], enbw=enbw[1], navs=navs[1])
    for j in (lt.join([a, b]), lt.join([b, a])):
        for got, want in ((j.enbw, expect_enbw), (j.navs, expect_navs)):
            if want is None:
                assert got is None
            else:
                np.testing.assert_array_equal(got, want)


def test_join_of_spectra_refuses_shared_frequencies():
    s = spectrum()
    with pytest.raises(XAxisError, match="overlap"):
        lt.join([s, s])


# -- select / find / removeval / sort ------------------------------------------------------------------

@pytest.mark.parametrize("idx", [[0], [0, 2, 4, 6], [1, 2, 3], [3, 7, 8, 30], list(range(0, 40, 5)), [39]])
@pytest.mark.parametrize("make", [even, uneven, spectrum, xy])
def test_select_against_numpy(make, idx):
    s = make()
    out = s.select(idx)
    same_samples(out, s, np.array(idx))
    if make is even and len(idx) > 1:
        regular = len(set(np.diff(idx))) == 1
        assert (out.fs is not None) == regular


@pytest.mark.parametrize("idx", [[], [1, 1], [3, 2], [-1], [40], [0.5], [True, False], [[0, 1]]])
def test_select_refuses_bad_indices(idx):
    with pytest.raises(ParameterError):
        even().select(idx)


CONDITIONS = [("y > 10", lambda y, x, dy, n: y > 10), ("(y > 10) & (t < 15)", lambda y, x, dy, n: (y > 10) & (x < 15)),
              ("abs(y - 20) < 5", lambda y, x, dy, n: np.abs(y - 20) < 5), ("n % 3 == 0", lambda y, x, dy, n: n % 3 == 0),
              ("dy > 0.3", lambda y, x, dy, n: dy > 0.3), ("x >= 4", lambda y, x, dy, n: x >= 4),
              ("(y < 5) | (y > 35)", lambda y, x, dy, n: (y < 5) | (y > 35))]


@pytest.mark.parametrize(("cond", "ref"), CONDITIONS)
def test_find_against_numpy(cond, ref):
    ts = even()
    out = ts.find(cond)
    mask = ref(ts.y, ts.x, ts.dy, np.arange(40))
    same_samples(out, ts, np.flatnonzero(mask))


@pytest.mark.parametrize(("make", "var"), [(spectrum, "f"), (xy, "x"), (uneven, "t")])
def test_find_names_the_x_axis_by_kind(make, var):
    s = make()
    mid = float(np.median(s.x))
    out = s.find(f"{var} > {mid!r}")
    same_samples(out, s, np.flatnonzero(s.x > mid))


def test_find_refuses_non_conditions_and_empty_results():
    with pytest.raises(ParameterError, match="comparison"):
        even().find("y * 2")
    with pytest.raises(ParameterError, match="left"):
        even().find("y > 1e9")


@pytest.mark.parametrize("values", [(), [7.5], [7.5, 9.5, -1.0]])
@pytest.mark.parametrize(("nan", "inf"), list(itertools.product([True, False], repeat=2)))
def test_removeval_against_numpy(values, nan, inf):
    y = np.arange(20.0) + 0.5
    y[[2, 11]] = np.nan
    y[[5]] = np.inf
    y[[16]] = -np.inf
    ts = lt.TimeSeries(y, fs=1.0, dy=np.ones(20))
    bad = np.zeros(20, bool)
    if nan:
        bad |= np.isnan(y)
    if inf:
        bad |= np.isinf(y)
    for v in values:
        bad |= y == v
    out = ts.removeval(values=values, nan=nan, inf=inf)
    same_samples(out, ts, np.flatnonzero(~bad))
    c = lt.CData(y.reshape(4, 5)).removeval(values=values, nan=nan, inf=inf)
    np.testing.assert_array_equal(c.y.reshape(-1), y[~bad])


@pytest.mark.parametrize("descending", [False, True])
@pytest.mark.parametrize("by", ["x", "y"])
def test_sort_xydata_and_cdata(by, descending):
    d = lt.XYData([3.0, 1.0, 2.0, 1.0], x=[0.0, 3.0, 1.0, 2.0], dy=[0.3, 0.1, 0.2, 0.4])
    out = d.sort(by=by, descending=descending)
    order = np.argsort(d.x if by == "x" else d.y, kind="stable")
    if descending:
        order = order[::-1]
    np.testing.assert_array_equal(out.y, d.y[order])
    np.testing.assert_array_equal(out.x, d.x[order])
    np.testing.assert_array_equal(out.dy, d.dy[order])
    c = lt.CData(np.array([[3.0, -1.0], [2.0, 0.0]])).sort(descending=descending)
    ref = np.sort(c.y.reshape(-1)) if not descending else np.sort([3.0, -1.0, 2.0, 0.0])[::-1]
    np.testing.assert_array_equal(c.y, ref)


# -- pad / zeropad ---------------------------------------------------------------------------------

@pytest.mark.parametrize("mode", ["constant", "edge", "reflect", "symmetric", "mean", "linear_ramp", "wrap"])
@pytest.mark.parametrize(("before", "after"), [(0, 0), (3, 0), (0, 5), (2, 7), (39, 39)])
def test_pad_against_numpy(mode, before, after):
    ts = even(fs=2.0, toffset=1.0)
    out = ts.pad(before=before, after=after, mode=mode, value=-7.0)
    kw = {"constant_values": -7.0} if mode == "constant" else {}
    np.testing.assert_array_equal(out.y, np.pad(ts.y, (before, after), mode=mode, **kw))
    assert len(out.dy) == len(out)
    np.testing.assert_allclose(out.x[before:before + 40], ts.x, rtol=1e-14)
    assert out.fs == ts.fs and out.toffset == pytest.approx(ts.toffset - before / ts.fs)


@pytest.mark.parametrize("position", ["post", "pre", "both"])
@pytest.mark.parametrize(("factor", "n"), [(1.0, None), (2.0, None), (1.5, None), (3.3, None), (None, 0), (None, 7)])
def test_zeropad(position, factor, n):
    ts = even(n=10, dy=False)
    out = ts.zeropad(factor=factor, n=n, position=position)
    total = round(10 * factor) - 10 if n is None else n
    b = {"post": 0, "pre": total, "both": total // 2}[position]
    ref = np.pad(ts.y, (b, total - b))
    np.testing.assert_array_equal(out.y, ref)
    np.testing.assert_allclose(out.x[b:b + 10], ts.x, rtol=1e-14)


@pytest.mark.parametrize("kw", [{"before": -1}, {"after": 1.5}, {"mode": "median2"}])
def test_pad_refuses_bad_parameters(kw):
    with pytest.raises(ParameterError):
        even().pad(**kw)


# -- timeshift ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("make", [even, uneven])
@pytest.mark.parametrize("offset", [None, 0.0, 10.0, -3.25, 5 * u.min])
def test_timeshift(make, offset):
    ts = make()
    out = ts.timeshift(offset)
    np.testing.assert_array_equal(out.y, ts.y)
    if offset is None:
        assert out.x[0] == 0.0
        # nothing moves in absolute time
        dt = (out.t0 - ts.t0).to_value(u.s) + out.x - ts.x
        np.testing.assert_allclose(dt, 0.0, atol=1e-6)
    else:
        d = offset.to_value(u.s) if isinstance(offset, u.Quantity) else offset
        np.testing.assert_allclose(out.x, ts.x + d, rtol=1e-14, atol=1e-12)
        assert out.t0 == ts.t0


# -- timeaverage ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("method", ["mean", "median"])
@pytest.mark.parametrize(("start", "duration", "reps", "period", "skip"),
                         [(0, 5, 4, None, 0.0), (1, 2, 3, 6, 0.5), (0.25, 1.0, 10, 2.0, 0.0), (0, 20, 1, None, 3.0)])
def test_timeaverage_against_a_loop(start, duration, reps, period, skip, method):
    ts = even(fs=2.0, dy=False)
    out = ts.timeaverage(start=start, duration=duration, repetitions=reps, period=period, skip=skip,
                         method=method)
    p = duration if period is None else period
    vals, errs, centres = [], [], []
    for i in range(reps):
        lo, hi = start + i * p + skip, start + i * p + duration
        seg = ts.y[(ts.x >= lo) & (ts.x < hi)]
        vals.append(seg.mean() if method == "mean" else np.median(seg))
        sem = seg.std(ddof=1) / np.sqrt(seg.size) if seg.size > 1 else 0.0
        errs.append(sem if method == "mean" else 1.2533 * sem)
        centres.append(0.5 * (lo + hi))
    np.testing.assert_allclose(out.y, vals, rtol=1e-14)
    np.testing.assert_allclose(out.dy, errs, rtol=1e-12)
    np.testing.assert_allclose(out.x, centres, rtol=1e-14)


def test_timeaverage_refuses_empty_windows():
    with pytest.raises(ParameterError, match="holds no samples"):
        even().timeaverage(times=[100.0, 200.0])


# -- gapfilling / interpmissing -------------------------------------------------------------------------

@pytest.mark.parametrize("method", ["linear", "spline"])
@pytest.mark.parametrize("gap", [(5, 6), (5, 9), (20, 31)])
def test_gapfilling_recovers_smooth_data(method, gap):
    x = np.arange(60) / 4.0
    truth = 1.0 + 0.2 * x if method == "linear" else np.sin(0.3 * x)
    y = truth.copy()
    y[gap[0]:gap[1]] = np.nan
    out = lt.TimeSeries(y, fs=4.0).gapfilling(method=method, npoints=8)
    tol = 1e-12 if method == "linear" else 2e-3 * (gap[1] - gap[0])
    np.testing.assert_allclose(out.y, truth, atol=tol)
    np.testing.assert_array_equal(out.procinfo["filled"], np.arange(*gap))
    by_time = lt.TimeSeries(truth + 100.0 * (np.arange(60) >= gap[0]) * (np.arange(60) < gap[1]),
                            fs=4.0).gapfilling(gaps=[gap[0] / 4.0, gap[1] / 4.0], method=method, npoints=8)
    np.testing.assert_allclose(by_time.y, out.y, atol=1e-12)


@pytest.mark.parametrize("where", [0, 59])
def test_gapfilling_refuses_gaps_at_the_ends(where):
    y = np.ones(60)
    y[where] = np.nan
    with pytest.raises(ParameterError, match="touches the end"):
        lt.TimeSeries(y, fs=1.0).gapfilling()


@pytest.mark.parametrize("method", ["linear", "spline", "pchip", "nearest", "previous", "next"])
def test_interpmissing_fills_nans_by_method(method):
    from scipy import interpolate as si

    x = np.arange(30.0)
    y = np.sin(0.4 * x)
    y[[3, 4, 17]] = np.nan
    out = lt.TimeSeries(y, fs=1.0).interpmissing(method=method)
    good = np.isfinite(y)
    kind = {"linear": "linear", "nearest": "nearest", "previous": "previous", "next": "next"}
    if method in kind:
        ref = si.interp1d(x[good], y[good], kind=kind[method])(x)
    elif method == "spline":
        ref = si.CubicSpline(x[good], y[good])(x)
    else:
        ref = si.PchipInterpolator(x[good], y[good])(x)
    np.testing.assert_allclose(out.y, ref, rtol=1e-12)
    assert out.fs == 1.0


@pytest.mark.parametrize("dropped", [[5], [5, 6, 7], [3, 10, 11, 20]])
def test_interpmissing_restores_dropped_samples_of_uneven_series(dropped):
    ts = lt.TimeSeries.from_expression("2*t + 1", fs=1.0, nsecs=30)
    keep = np.setdiff1d(np.arange(30), dropped)
    holey = ts.select(keep)
    assert holey.fs is None
    out = holey.interpmissing()
    assert out.fs == 1.0 and len(out) == 30
    np.testing.assert_allclose(out.y, ts.y, rtol=1e-12)


# -- fixfs / consolidate -------------------------------------------------------------------------

@pytest.mark.parametrize("method", ["linear", "spline", "pchip"])
@pytest.mark.parametrize("fs", [None, 1.0, 2.0, 0.5])
def test_fixfs_against_interpolation(fs, method):
    x = np.arange(40.0) + np.random.default_rng(2).uniform(-0.2, 0.2, 40)
    x[0] = 0.0
    ts = lt.TimeSeries(np.sin(0.2 * x), x=x)
    out = ts.fixfs(fs, method=method)
    target = 1.0 / np.median(np.diff(x)) if fs is None else fs
    assert out.fs == pytest.approx(target)
    assert out.x[0] == 0.0 and out.x[-1] <= x[-1] + 1e-9 and out.x[-1] > x[-1] - 1 / target
    np.testing.assert_allclose(out.y, np.sin(0.2 * out.x), atol={"linear": 0.02, "pchip": 5e-3}.get(method, 2e-3))


@pytest.mark.parametrize(("rates", "starts"), [((1.0, 1.0), (0.0, 0.0)), ((2.0, 1.0), (0.0, 3.0)),
                                               ((0.5, 0.4), (10.0, 12.0)), ((4.0, 3.0, 2.0), (0.0, 1.0, 2.5))])
def test_consolidate_brings_series_onto_one_grid(rates, starts):
    items = [lt.TimeSeries.from_expression("cos(2*pi*0.01*t)", fs=r, nsecs=400, t0=s + 1e9)
             for r, s in zip(rates, starts, strict=True)]
    out = lt.consolidate(items)
    fs = max(rates)
    assert all(o.fs == fs for o in out)
    assert len({len(o) for o in out}) == 1 and len({o.t0.isot for o in out}) == 1
    assert len({o.toffset for o in out}) == 1
    x_abs = (out[0].t0 - items[0].t0).to_value(u.s) + out[0].x
    for o, s in zip(out, starts, strict=True):
        inner = slice(len(o) // 5, -len(o) // 5)
        local = x_abs[inner] + starts[0] - s  # each series' own time
        np.testing.assert_allclose(o.y[inner], np.cos(2 * np.pi * 0.01 * local), atol=2e-3)


def test_consolidate_refuses_disjoint_series():
    a = lt.TimeSeries.zeros(fs=1, nsecs=10, t0=0.0)
    b = lt.TimeSeries.zeros(fs=1, nsecs=10, t0=100.0)
    with pytest.raises(XAxisError, match="no common time span"):
        lt.consolidate([a, b])


# -- offset / scale ---------------------------------------------------------------------------------

@pytest.mark.parametrize(("value", "add"), [(2.0, 2.0), (5 * u.mm, 0.005), (lt.CData(3.0, yunits="cm"), 0.03),
                                            (np.float64(-1.0), -1.0), (np.array([0.5]), 0.5)])
@pytest.mark.parametrize("make", [even, uneven, lambda: lt.CData(np.ones((2, 2)), yunits="m", dy=0.1)])
def test_offset_in_the_datas_units(make, value, add):
    s = make()
    if s.yunits != u.m:
        s = s.set_yunits("m")
    out = s.offset(value)
    np.testing.assert_allclose(out.y, s.y + add, rtol=1e-15)
    np.testing.assert_array_equal(out.dy, s.dy)


@pytest.mark.parametrize("value", [1 * u.s, lt.CData(1.0, yunits="kg"), [1.0, 2.0], "1"])
def test_offset_refuses_bad_values(value):
    with pytest.raises((UnitsError, ParameterError)):
        even().offset(value)


@pytest.mark.parametrize(("factor", "k", "unit"), [(2.0, 2.0, u.m), (-0.5, -0.5, u.m), (3 * u.s, 3.0, u.m * u.s),
                                                   (lt.CData(2.0, yunits="V"), 2.0, u.m * u.V),
                                                   (1 + 1j, 1 + 1j, u.m)])
def test_scale_multiplies_values_units_and_uncertainties(factor, k, unit):
    s = even()
    out = s.scale(factor)
    np.testing.assert_allclose(out.y, s.y * k, rtol=1e-15)
    np.testing.assert_allclose(out.dy, s.dy * abs(k), rtol=1e-15)
    assert out.yunits == unit
    assert s.scale(factor, yunits="N").yunits == u.N


# -- heterodyne / spikecleaning -----------------------------------------------------------------------------

@pytest.mark.parametrize("downsample", [1, 4])
@pytest.mark.parametrize(("amp", "phase", "f0"), [(3.0, 0.5, 1.0), (1e-9, -2.0, 0.3), (0.5, np.pi / 2, 2.5)])
def test_heterodyne_recovers_amplitude_and_phase(amp, phase, f0, downsample):
    ts = lt.TimeSeries.from_expression(f"{amp!r}*cos(2*pi*{f0!r}*t + {phase!r})", fs=20, nsecs=400, yunits="m")
    z = ts.heterodyne(f0, bandwidth=0.05, downsample=downsample)
    inner = slice(len(z) // 4, -len(z) // 4)
    np.testing.assert_allclose(z.y[inner], amp * np.exp(1j * phase), atol=1e-4 * amp)
    assert z.fs == 20 / downsample and z.yunits == u.m and z.is_complex
    i, q = ts.heterodyne(f0, bandwidth=0.05, output="iq", downsample=downsample)
    np.testing.assert_allclose(i.y + 1j * q.y, z.y, rtol=1e-14, atol=1e-18)


@pytest.mark.parametrize("method", ["linear", "mean", "previous", "random"])
@pytest.mark.parametrize("where", [[500], [200, 700], [300, 301]])
def test_spikecleaning_finds_the_spikes(method, where):
    ts = lt.TimeSeries.from_expression("sin(2*pi*0.05*t)", fs=10, nsecs=100)
    y = np.array(ts.y)
    y[where] += 50.0
    bad = lt.TimeSeries(y, fs=10)
    out = bad.spikecleaning(method=method, seed=1)
    assert set(where) <= set(out.procinfo["spikes"].tolist())
    assert np.abs(out.y[where]).max() < 5.0
    others = np.setdiff1d(np.arange(1000), out.procinfo["spikes"])
    np.testing.assert_array_equal(out.y[others], y[others])
    assert_rebuilds(out)
