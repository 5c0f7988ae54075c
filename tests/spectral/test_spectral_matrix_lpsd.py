"""LPSD-family matrix against an independent, vectorised plain-numpy reference.

The reference (tests/_lpsd_reference.py) plans the bins as Tröbs & Heinzel (2006)
write them — or takes LTPDA's plan from the result's procinfo, whose layout other
tests check — builds the windows itself, detrends each segment with
``np.linalg.lstsq`` and evaluates a single-frequency DFT per bin.
"""

import math

import astropy.units as u
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import pyltpda as lt
from _lpsd_reference import WINDOWS, check_against, ref_bin, ref_plan, ref_window, rov, spec, wid
from pyltpda.spectral._lpsd import lpsd_sums, plan_paper

FS = 4.0


@pytest.fixture(scope="module")
def data():
    rng = np.random.default_rng(1618)
    n = 1200
    t = np.arange(n) / FS
    x = np.cumsum(rng.standard_normal(n)) * 0.05 + rng.standard_normal(n) + 3.0 + 0.01 * t
    y = 0.7 * np.roll(x, 2) + rng.standard_normal(n) - 2.0
    return lt.TimeSeries(x, fs=FS, yunits="m", name="x"), lt.TimeSeries(y, fs=FS, yunits="N", name="y")


@pytest.mark.parametrize("w", WINDOWS, ids=wid)
@pytest.mark.parametrize("order", [-1, 0, 1, 2, 3])
@pytest.mark.parametrize("olap", [None, 0.0])
def test_paper_plan_against_reference(data, w, order, olap):
    x, y = data
    kw = {"kdes": 12, "jdes": 18, "kmin": 2, "win": spec(w), "olap": olap, "order": order}
    s = x.lpsd(**kw)
    c = x.lcpsd(y, **kw)
    ov = rov(w) if olap is None else olap
    assert s.procinfo["olap"] == pytest.approx(ov, rel=1e-13)
    bins = ref_plan(len(x), FS, kdes=12, jdes=18, kmin=2, lmin=0, olap=ov)
    np.testing.assert_allclose(s.f, [b[0] for b in bins], rtol=1e-13)
    np.testing.assert_array_equal(s.procinfo["L"], [b[1] for b in bins])
    np.testing.assert_array_equal(s.navs, [b[2].size for b in bins])
    check_against(s, c, bins, x, y, w, order)


@pytest.mark.parametrize("w", WINDOWS, ids=wid)
@pytest.mark.parametrize("order", [-1, 2])
def test_ltpda_plan_against_reference(data, w, order):
    x, y = data
    kw = {"kdes": 15, "jdes": 40, "win": spec(w), "order": order, "plan": "ltpda"}
    s = x.lpsd(**kw)
    c = x.lcpsd(y, **kw)
    bins = []
    for f, L, K, D in zip(s.f, s.procinfo["L"], s.navs, s.procinfo["D"], strict=True):
        starts, st_ = [], 0.0
        for _ in range(int(K)):  # LTPDA's core: start += shift, rounded half up
            starts.append(math.floor(st_ + 0.5))
            st_ += D
        assert starts[-1] + L <= len(x)
        bins.append((f, int(L), np.array(starts)))
    check_against(s, c, bins, x, y, w, order)


@pytest.mark.parametrize("w", ["BH92", "Hanning", ("Kaiser", 150.0)], ids=wid)
@pytest.mark.parametrize("scale", ["PSD", "ASD", "PS", "AS"])
@pytest.mark.parametrize("plan", ["paper", "ltpda"])
def test_scales_against_reference(data, w, scale, plan):
    x, y = data
    kw = {"kdes": 10, "jdes": 20, "win": spec(w), "plan": plan}
    s = x.lpsd(scale=scale, **kw)
    power = "PSD" if scale in ("PSD", "ASD") else "PS"
    L = s.procinfo["L"]
    ref = []
    for f, Lj, K, D in zip(s.f, L, s.navs, s.procinfo["D"], strict=True):
        starts = np.floor(np.arange(int(K)) * D + 0.5).astype(int) if plan == "paper" else None
        if starts is None:
            starts, acc = [], 0.0
            for _ in range(int(K)):
                starts.append(math.floor(acc + 0.5))
                acc += D
            starts = np.array(starts)
        ref.append(ref_bin(x.y, y.y, FS, f, int(Lj), starts, w, 0, power)[0])
    ref = np.array(ref)
    expect = np.sqrt(ref) if scale in ("ASD", "AS") else ref
    np.testing.assert_allclose(s.y, expect, rtol=1e-8)
    # enbw per bin: fs Σw² / (Σw)²
    enbw = [FS * np.sum(ref_window(w, int(Lj)) ** 2) / np.sum(ref_window(w, int(Lj))) ** 2 for Lj in L]
    np.testing.assert_allclose(s.enbw, enbw, rtol=1e-10)
    unit = {"PSD": u.m**2 / u.Hz, "ASD": u.m / u.Hz**0.5, "PS": u.m**2, "AS": u.m}[scale]
    assert s.yunits == unit
    if scale in ("PS", "AS"):
        assert x.lcpsd(y, scale="PS", **kw).yunits == u.m * u.N


@pytest.mark.parametrize("w", WINDOWS, ids=wid)
@pytest.mark.parametrize("order", [-1, 0, 1])
def test_ltfe_and_lcohere_against_reference(data, w, order):
    x, y = data
    kw = {"kdes": 12, "jdes": 15, "win": spec(w), "order": order, "olap": 40.0}
    bins = ref_plan(len(x), FS, kdes=12, jdes=15, kmin=2, lmin=0, olap=40.0)
    ref = [ref_bin(x.y, y.y, FS, f, L, starts, w, order) for f, L, starts in bins]
    pxx, pxy, _, pyy = (np.array(v) for v in zip(*ref, strict=True))
    t = x.ltfe(y, **kw)
    np.testing.assert_allclose(t.y, pxy / pxx, rtol=1e-7)
    g2 = np.abs(pxy) ** 2 / (pxx * pyy)
    c = x.lcohere(y, **kw)
    np.testing.assert_allclose(c.y, g2, rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(c.dy, np.sqrt(2 * g2) * (1 - g2) / np.sqrt(c.navs), rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(x.lcohere(y, type="C", **kw).y, pxy / np.sqrt(pxx * pyy), rtol=1e-7)
    np.testing.assert_allclose(t.dy, np.abs(t.y) * np.sqrt((1 - c.y) / (2 * t.navs * c.y)), rtol=1e-9)
    assert t.yunits == u.N / u.m and c.yunits == u.dimensionless_unscaled


@pytest.mark.parametrize("fmin,fmax,lmin", [(0.01, 1.0, 0), (0.05, 2.0, 0), (None, 0.5, 0), (0.02, None, 0),
                                            (None, None, 50), (None, None, 400), (0.1, 1.5, 100)])
@pytest.mark.parametrize("kmin", [1, 3])
def test_band_lmin_kmin_against_reference(data, fmin, fmax, lmin, kmin):
    x, y = data
    kw = {"kdes": 8, "jdes": 12, "kmin": kmin, "lmin": lmin, "fmin": fmin, "fmax": fmax, "olap": 50.0}
    s = x.lpsd(**kw)
    c = x.lcpsd(y, **kw)
    bins = ref_plan(len(x), FS, kdes=8, jdes=12, kmin=kmin, lmin=lmin, olap=50.0, fmin=fmin, fmax=fmax)
    np.testing.assert_array_equal(s.procinfo["L"], [b[1] for b in bins])
    assert np.all(s.procinfo["L"] >= min(lmin, len(x)))
    if fmin is not None:
        assert s.f[0] == pytest.approx(fmin, rel=1e-14)
    assert s.f[-1] == pytest.approx(FS / 2 if fmax is None else fmax, rel=1e-13)
    check_against(s, c, bins, x, y, "BH92", 0)


@pytest.mark.parametrize("w", ["BH92", "HFT95", "Welch", "Bartlett", ("Kaiser", 120.0)], ids=wid)
@pytest.mark.parametrize("order", [-1, 0, 1, 3])
def test_block_path_equals_full_table_path(w, order):
    # segments longer than full_max are swept block by block (1024 samples): same numbers
    x = np.random.default_rng(3).standard_normal(6000) + 1.0
    y = np.random.default_rng(4).standard_normal(6000)
    win = lt.Window("Kaiser", 8, psll=w[1]) if isinstance(w, tuple) else lt.Window(w, 8)
    plan = plan_paper(6000, FS, kdes=5, jdes=12, kmin=2, lmin=16, olap=50.0)  # L > order
    assert plan.L.max() > 2048  # several blocks
    args = {"kind": win.kind, "coeffs": win.coefficients, "alpha": win.alpha, "order": order}
    full = lpsd_sums(x, y, plan, **args)
    blocks = lpsd_sums(x, y, plan, full_max=0, **args)
    np.testing.assert_allclose(blocks[:, [0, 2, 7, 8]], full[:, [0, 2, 7, 8]], rtol=1e-11)
    np.testing.assert_allclose(blocks[:, 4:6], full[:, 4:6], rtol=1e-9, atol=1e-11 * np.abs(full[:, 4:6]).max())


@pytest.fixture(scope="module")
def white():
    return lt.TimeSeries.randn(fs=FS, nsecs=5000, seed=5772, yunits="V")


@pytest.mark.parametrize("w", WINDOWS, ids=wid)
def test_white_noise_level_every_window(white, w):
    # 2 var/fs (the sample variance: the level of this realisation); the bins with K >= 100 averaged.
    # Neighbouring log bins overlap in frequency, so their errors are correlated: 3 % allowed.
    s = white.lpsd(kdes=50, jdes=60, win=spec(w))
    good = s.navs >= 100
    assert good.sum() >= 20
    assert s.y[good].mean() == pytest.approx(2 * white.y.var() / FS, rel=0.03)
    a = white.lpsd(kdes=50, jdes=60, win=spec(w), scale="ASD")
    np.testing.assert_allclose(a.y, np.sqrt(s.y), rtol=1e-14)


@settings(max_examples=15)
@given(st.floats(1e-20, 1e20), st.sampled_from([-1, 0, 1]))
def test_quadratic_scaling(a, order):
    x = lt.TimeSeries.randn(fs=FS, nsecs=200, seed=7)
    b = (x * a).lpsd(jdes=15, kdes=10, order=order).y
    np.testing.assert_allclose(b, x.lpsd(jdes=15, kdes=10, order=order).y * a * a, rtol=1e-9)


@settings(max_examples=15)
@given(st.floats(-1e3, 1e3), st.sampled_from(["BH92", "Hanning", "Welch"]))
def test_offset_removed_by_mean_detrend(c, name):
    x = lt.TimeSeries.randn(fs=FS, nsecs=200, seed=8)
    base = x.lpsd(jdes=15, kdes=10, win=name).y
    shifted = lt.TimeSeries(x.y + c, fs=FS).lpsd(jdes=15, kdes=10, win=name).y
    np.testing.assert_allclose(shifted, base, rtol=1e-7, atol=1e-12 * base.max())


@pytest.mark.parametrize("call", [
    lambda x, y: x.lpsd(jdes=15, win="Hanning", order=2, scale="AS", olap=20.0),
    lambda x, y: x.lpsd(jdes=15, fmin=0.01, fmax=1.0, lmin=20, kmin=3),
    lambda x, y: x.lcpsd(y, jdes=15, scale="PS", plan="ltpda"),
    lambda x, y: x.ltfe(y, jdes=15, win={"name": "Kaiser", "psll": 90}),
    lambda x, y: x.lcohere(y, jdes=15, order=-1),
])
def test_round_trips(tmp_path, call):
    x = lt.TimeSeries.randn(fs=FS, nsecs=200, seed=1, yunits="m")
    y = lt.TimeSeries.randn(fs=FS, nsecs=200, seed=2, yunits="N")
    r = call(x, y)
    assert lt.rebuild(r).equals(r)
    ns = {"__name__": "rebuilt"}
    exec(r.history.to_script(), ns)
    assert ns["result"].equals(r)
    r.save(tmp_path / "r.lt")
    back = lt.load(tmp_path / "r.lt")
    assert back.equals(r) and not back.differences(r)


@settings(max_examples=40)
@given(st.integers(50, 5000), st.floats(0, 95), st.integers(5, 300), st.integers(1, 200), st.integers(0, 40))
def test_ltpda_plan_segments_stay_inside_the_data(n, olap, jdes, kdes, lmin):
    from pyltpda.spectral._lpsd import plan_ltpda, segment_starts

    p = plan_ltpda(n, FS, kdes=kdes, jdes=jdes, lmin=lmin, olap=olap)
    assert np.all(p.f < FS / 2) and np.all(np.diff(p.f) > 0)
    assert np.all((p.L >= 1) & (n >= p.L) & (p.K >= 1))
    for j in range(0, len(p), max(1, len(p) // 10)):
        starts = segment_starts(int(p.K[j]), float(p.shift[j]))
        assert starts[0] == 0 and starts[-1] + p.L[j] <= n
        assert np.all(np.diff(starts) >= 1)


@settings(max_examples=40)
@given(st.integers(50, 5000), st.floats(0, 95), st.integers(2, 300), st.integers(1, 200), st.integers(1, 5))
def test_paper_plan_properties(n, olap, jdes, kdes, kmin):
    r_min = FS / n * (1 + (1 - olap / 100) * (kmin - 1))
    assume(r_min < FS / 2)  # an empty band is refused by the wrappers (tested with the bad input)
    p = plan_paper(n, FS, kdes=kdes, jdes=jdes, kmin=kmin, lmin=0, olap=olap)
    assert p.f[0] == pytest.approx(r_min) and p.f[-1] == pytest.approx(FS / 2)
    assert np.all((p.L >= 1) & (n >= p.L) & (p.K >= 1))
    D = p.shift.astype(int)
    assert np.all(n >= (p.K - 1) * D + p.L)  # the last segment ends inside the data
    assert np.all(n < p.K * D + p.L)  # and one more would not fit
    np.testing.assert_allclose(p.r, FS / p.L, rtol=1e-15)


@pytest.mark.parametrize("order", [0, 1, 2])
@pytest.mark.parametrize("offset", [1e6, 1e10, -3e11])
def test_large_offsets_do_not_cancel(order, offset):
    # regression: the kernel's segment means came from prefix sums of x - mean(x) without the
    # mean added back, so d = x - mu kept the whole offset and Σ c d − b Σ c cancelled
    # (relative error ~1e-4 at an offset of 1e10 times the noise, 1e-2 at 1e12)
    n = lt.TimeSeries.randn(fs=FS, nsecs=400, seed=11)
    m = lt.TimeSeries.randn(fs=FS, nsecs=400, seed=12)
    shifted = lt.TimeSeries(n.y + offset, fs=FS)
    kw = {"jdes": 20, "kdes": 10, "order": order, "lmin": 4}
    base = n.lpsd(**kw).y
    np.testing.assert_allclose(shifted.lpsd(**kw).y, base, rtol=1e-5 * abs(offset) / 1e10 + 1e-9)
    cross = n.lcpsd(m, **kw).y
    np.testing.assert_allclose(shifted.lcpsd(lt.TimeSeries(m.y - offset, fs=FS), **kw).y, cross,
                               rtol=0, atol=(1e-5 * abs(offset) / 1e10 + 1e-9) * np.abs(cross).max())
