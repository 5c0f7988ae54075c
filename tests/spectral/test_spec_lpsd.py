"""LPSD family against the independent plain-numpy reference (tests/_lpsd_reference.py), and reference cases 2, 3, 4, 5, 7."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pyltpda as lt
from _lpsd_reference import check_against, ref_bin, ref_plan, ref_window, spec, wid
from _stats import K_SIGMA, independent_lpsd_bins
from pyltpda.errors import ParameterError, XAxisError

FS = 10.0
BH92 = (0.35875, -0.48829, 0.14128, -0.01168)


@pytest.fixture(scope="module")
def small():
    rng = np.random.default_rng(42)
    x = np.cumsum(rng.standard_normal(3000)) * 0.1 + rng.standard_normal(3000) + 7.0
    y = 0.5 * x + rng.standard_normal(3000)
    return lt.TimeSeries(x, fs=FS, yunits="m", name="x"), lt.TimeSeries(y, fs=FS, yunits="V", name="y")


@pytest.mark.parametrize("w", ["BH92", "Welch", ("Kaiser", 130.0)], ids=wid)
@pytest.mark.parametrize("order", [-1, 0, 1, 2])
def test_matches_plain_reference(small, w, order):
    # the suite's one LPSD reference (tests/_lpsd_reference.py)
    x, y = small
    kw = {"kdes": 20, "jdes": 30, "kmin": 2, "win": spec(w), "olap": 50.0, "order": order}
    s = x.lpsd(**kw)
    c = x.lcpsd(y, **kw)
    bins = ref_plan(len(x), FS, kdes=20, jdes=30, kmin=2, lmin=0, olap=50.0)
    L = np.array([b[1] for b in bins])
    np.testing.assert_array_equal(s.navs, [len(b[2]) for b in bins])
    np.testing.assert_allclose(s.procinfo["r"], FS / L, rtol=1e-14)
    np.testing.assert_allclose(s.procinfo["m"], [b[0] for b in bins] / (FS / L), rtol=1e-13)
    check_against(s, c, bins, x, y, w, order)


@pytest.fixture(scope="module")
def white():
    return lt.TimeSeries.randn(fs=FS, nsecs=20000, seed=424242, yunits="m")


@pytest.mark.statistical(seed=424242)
def test_white_noise_level(stat_seed):
    # reference case 2: BH92, jdes 500, kdes 100, bins with K >= 20 average 2/fs
    white = lt.TimeSeries.randn(fs=FS, nsecs=20000, seed=stat_seed, yunits="m")
    s = white.lpsd(jdes=500, kdes=100)
    good = np.flatnonzero(s.navs >= 20)
    assert good.size > 100
    # the dof-weighted mean of independent bins (non-overlapping spectral windows): each bin has
    # relative variance 2/ν_j, so the weighted mean has 2/Σν_j (σ ≈ 0.55 % here)
    keep = independent_lpsd_bins(s, good)
    nu = s.getdof().y[keep]
    level = np.sum(nu * s.y[keep]) / nu.sum()
    assert level == pytest.approx(2 / FS, rel=K_SIGMA * np.sqrt(2 / nu.sum()))
    assert isinstance(s.navs, np.ndarray) and isinstance(s.enbw, np.ndarray)
    np.testing.assert_allclose(s.enbw, lt.Window("BH92", 8).nenbw * FS / s.procinfo["L"], rtol=2e-3)
    # dy: the standard deviation of the mean over the K segments, exactly as the reference
    # computes it from the segment periodograms, in a few well-averaged bins
    plan = ref_plan(len(white), FS, kdes=100, jdes=500, kmin=2, lmin=0, olap=lt.Window("BH92", 8).rov)
    for j in np.flatnonzero(s.navs >= 200)[::40]:
        f, L, starts = plan[j]
        p, _, sd, _ = ref_bin(white.y, white.y, FS, f, L, starts, "BH92", 0)
        assert s.y[j] == pytest.approx(p, rel=1e-9)
        assert s.dy[j] == pytest.approx(sd, rel=1e-6)


def test_sine_peak_at_nearest_bin():
    # reference case 3: PS with HFT95 at the bin nearest 1.234 Hz is 1/2 within 0.01 dB
    t = np.arange(20000) / FS
    x = lt.TimeSeries(np.sin(2 * np.pi * 1.234 * t), fs=FS, yunits="m")
    s = x.lpsd(scale="PS", win="HFT95")
    j = int(np.argmin(np.abs(s.f - 1.234)))
    assert abs(10 * np.log10(s.y[j] / 0.5)) < 0.01
    assert str(s.yunits) == "m2"


def test_scaling_by_1e_minus_21(white):
    # reference case 4
    a = white.lpsd(jdes=200)
    b = (white * 1e-21).lpsd(jdes=200)
    np.testing.assert_allclose(b.y, a.y * 1e-42, rtol=1e-12)


def test_transfer_coherence_cross(white):
    # reference case 5, log-frequency versions
    out = white * lt.CData(-4.0, yunits="V m^-1")
    t = white.ltfe(out, jdes=200)
    np.testing.assert_allclose(t.y, -4.0, rtol=1e-6)
    assert str(t.yunits) == "V / m"
    np.testing.assert_allclose(white.lcohere(white, jdes=200).y, 1.0, rtol=1e-12)
    c = white.lcpsd(white, jdes=200)
    np.testing.assert_allclose(c.y.real, white.lpsd(jdes=200).y, rtol=1e-12)


@pytest.mark.statistical(seed=77)
def test_random_walk_follows_one_over_f_squared(stat_seed):
    # reference case 7: integrated white noise; its exact PSD (1/f² at low f) is
    # S(f) = (2 σ²/fs) / (4 sin²(π f/fs)) for y[n] = y[n-1] + x[n]
    x = lt.TimeSeries.randn(fs=FS, nsecs=40000, seed=stat_seed)
    walk = lt.TimeSeries(np.cumsum(x.y), fs=FS)
    s = walk.lpsd(jdes=500)
    # the dof-weighted mean of the ratio over independent bins (non-overlapping spectral windows)
    # above 1 mHz: relative variance 2/Σν_j (σ ≈ 0.4 %)
    keep = independent_lpsd_bins(s, np.flatnonzero(s.f > 1e-3))
    nu = s.getdof().y[keep]
    analytic = (2 / FS) / (4 * np.sin(np.pi * s.f[keep] / FS) ** 2)
    ratio = np.sum(nu * s.y[keep] / analytic) / nu.sum()
    assert ratio == pytest.approx(1.0, abs=K_SIGMA * np.sqrt(2 / nu.sum()))


def test_ltpda_plan_layout(white):
    n, olap, kdes, jdes = len(white), 66.1, 100, 1000
    s = white.lpsd(plan="ltpda")
    f, L, kp = s.f, s.procinfo["L"], s.procinfo["K_plan"]
    # LTPDA's steps f_{i+1} = f_i + fs/L_i from f_0 = fs/N, below fs/2
    assert f[0] == pytest.approx(FS / n)
    np.testing.assert_allclose(np.diff(f), FS / L[:-1], rtol=1e-12)
    assert f[-1] < FS / 2 <= f[-1] + FS / L[-1]
    # the planner's averages with the overlap divided by 100 twice (xov = 1 - 0.661/100)
    xov = 1 - olap / 100 / 100
    expect = np.floor((n - L) / (xov * L) + 1 + 0.5)
    np.testing.assert_array_equal(kp, expect)
    # resolution rule of ltf_plan (r >= fs/N, sqrt-blend below the averaging limit)
    logfact = (n / 2) ** (1 / jdes) - 1
    freslim = FS / n * (1 + xov * (kdes - 1))
    for i in (5, 50, len(f) // 2, len(f) - 1):
        fres = f[i] * logfact
        if fres <= freslim:
            fres = math.sqrt(fres * freslim)
        fres = max(fres, FS / n)
        assert L[i] == min(n, math.floor(FS / fres + 0.5)) or kp[i] == 1
    # the core averages with the true overlap, segments spread over the data
    K = s.navs
    np.testing.assert_array_equal(K, np.maximum(1, np.floor((n - L) / ((1 - olap / 100) * L) + 1 + 0.5)))
    assert np.all(kp <= K)


def test_ltpda_plan_white_level(white):
    s = white.lpsd(plan="ltpda")
    good = s.navs >= 20
    assert s.y[good].mean() == pytest.approx(2 / FS, rel=0.03)


def test_band_and_asd(white):
    s = white.lpsd(jdes=50, fmin=0.01, fmax=1.0, scale="ASD")
    assert s.f[0] == pytest.approx(0.01) and s.f[-1] == pytest.approx(1.0)
    assert str(s.yunits) == "m / Hz(1/2)"
    assert np.median(s.y) == pytest.approx(math.sqrt(0.2), rel=0.05)


def test_results_do_not_depend_on_threads(white):
    import numba

    a = white.lpsd(jdes=100)
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        b = white.lpsd(jdes=100)
    finally:
        numba.set_num_threads(old)
    np.testing.assert_array_equal(a.y, b.y)
    from pyltpda.spectral._lpsd import lpsd_sums, plan_paper

    w = lt.Window("BH92", 8)
    plan = plan_paper(len(white), FS, kdes=100, jdes=100, kmin=2, lmin=0, olap=w.rov)
    args = {"kind": w.kind, "coeffs": w.coefficients, "alpha": 0.0, "order": 0}
    np.testing.assert_array_equal(lpsd_sums(white.y, None, plan, dynamic=False, **args),
                                  lpsd_sums(white.y, None, plan, dynamic=True, **args))


@pytest.mark.parametrize("call", [
    lambda x, y: x.lpsd(jdes=40, order=1, win=lt.Window("Kaiser", 3, psll=100)),
    lambda x, y: x.lpsd(jdes=40, plan="ltpda", scale="AS"),
    lambda x, y: x.lcpsd(y, jdes=40),
    lambda x, y: x.ltfe(y, jdes=40),
    lambda x, y: x.lcohere(y, jdes=40, type="C"),
])
def test_rebuild_and_script(call):
    x = lt.TimeSeries.randn(fs=FS, nsecs=300, seed=1, yunits="m")
    y = lt.TimeSeries.randn(fs=FS, nsecs=300, seed=2, yunits="N")
    r = call(x, y)
    assert lt.rebuild(r).equals(r)
    ns = {"__name__": "rebuilt"}
    exec(r.history.to_script(), ns)
    assert ns["result"].equals(r)


@pytest.mark.parametrize("kw,match", [
    ({"kdes": 0}, "kdes=0"), ({"jdes": 0}, "jdes=0"), ({"kmin": 0}, "kmin=0"),
    ({"olap": 100.0}, "olap=100"), ({"olap": -5}, "olap=-5"), ({"order": -2}, "order=-2"),
    ({"plan": "x"}, "plan='x'"), ({"fmin": 2.0, "fmax": 1.0}, "fmin=2.0"),
    ({"fmax": 7.0}, "fmax=7.0"), ({"plan": "ltpda", "fmin": 1.0}, "fmin"),
    ({"lmin": 10**7}, "lmin=10000000"), ({"scale": "x"}, "scale='x'"),
    ({"order": 5, "jdes": 2, "kdes": 1}, "order=5"),
])
def test_bad_parameters(kw, match):
    x = lt.TimeSeries.randn(fs=FS, nsecs=100, seed=1)
    with pytest.raises(ParameterError, match=match):
        x.lpsd(**kw)


def test_bad_data_and_pairs():
    y = np.ones(500)
    y[3] = np.inf
    with pytest.raises(ParameterError, match="non-finite"):
        lt.TimeSeries(y, fs=FS).lpsd()
    a = lt.TimeSeries.randn(fs=FS, nsecs=100, seed=1)
    with pytest.raises(XAxisError, match="fs=10.0"):
        a.lcpsd(lt.TimeSeries.randn(fs=5, nsecs=200, seed=1))
    with pytest.raises(XAxisError, match="len"):
        a.ltfe(lt.TimeSeries(np.ones(999), fs=FS))


@pytest.mark.parametrize("win,psll", [("BH92", None), ("Bartlett", None), ("Kaiser", 110.0)])
@pytest.mark.parametrize("order", [-1, 0, 1, 3])
def test_block_path_equals_whole_table_path(small, win, psll, order):
    # long segments are computed block by block, short ones from a whole table: same numbers
    from pyltpda.spectral._lpsd import lpsd_sums, plan_paper

    x, y = small
    w = lt.Window(win, 8, **({} if psll is None else {"psll": psll}))
    plan = plan_paper(len(x), FS, kdes=30, jdes=40, kmin=2, lmin=0, olap=w.rov)
    for other in (None, y.y):
        a = lpsd_sums(x.y, other, plan, kind=w.kind, coeffs=w.coefficients, alpha=w.alpha, order=order)
        b = lpsd_sums(x.y, other, plan, kind=w.kind, coeffs=w.coefficients, alpha=w.alpha, order=order,
                      full_max=0)
        scale = np.abs(a).max(axis=0)
        np.testing.assert_allclose(b, a, rtol=1e-11, atol=1e-13 * scale.max())


def test_progress_bar_goes_to_stderr_only(capsys):
    x = lt.TimeSeries.randn(fs=FS, nsecs=500, seed=1)
    a = x.lpsd(jdes=30, progress=True)
    b = x.lpsd(jdes=30, progress=False)
    np.testing.assert_array_equal(a.y, b.y)
    assert capsys.readouterr().out == ""


@settings(max_examples=25, deadline=None)
@given(st.floats(1e-25, 1e25), st.integers(-1, 2), st.sampled_from(["BH92", "Hanning", "Welch"]))
def test_lpsd_scales_quadratically(a, order, win):
    x = lt.TimeSeries.randn(fs=1.0, nsecs=400, seed=3)
    np.testing.assert_allclose((x * a).lpsd(jdes=25, order=order, win=win).y,
                               x.lpsd(jdes=25, order=order, win=win).y * a * a, rtol=1e-11)


@settings(max_examples=20, deadline=None)
@given(st.floats(-1e6, 1e6), st.floats(-1e3, 1e3))
def test_mean_and_line_removal_make_offsets_and_trends_invisible(offset, slope):
    # order 0 removes any offset, order 1 any straight line, to rounding
    x = lt.TimeSeries.randn(fs=1.0, nsecs=400, seed=4)
    t = np.arange(400.0)
    shifted = lt.TimeSeries(x.y + offset, fs=1.0)
    ramped = lt.TimeSeries(x.y + offset + slope * t, fs=1.0)
    base0 = x.lpsd(jdes=25, order=0).y
    base1 = x.lpsd(jdes=25, order=1).y
    np.testing.assert_allclose(shifted.lpsd(jdes=25, order=0).y, base0, rtol=1e-6)
    np.testing.assert_allclose(ramped.lpsd(jdes=25, order=1).y, base1, rtol=1e-5, atol=1e-9 * base1.max())


def test_result_arrays_are_read_only():
    s = lt.TimeSeries.randn(fs=FS, nsecs=200, seed=1).lpsd(jdes=20)
    for arr in (s.y, s.dy, s.f, s.navs, s.enbw, s.procinfo["L"], s.procinfo["m"]):
        with pytest.raises(ValueError):
            arr[0] = 1


def test_ltpda_plan_values_match_plain_reference(small):
    # LTPDA's core: navg = round((N-L)/((1-ξ)L) + 1) segments, start += (N-L)/(navg-1), rounded half up
    x, _ = small
    olap = 66.1
    s = x.lpsd(plan="ltpda", jdes=60)
    n = len(x)
    for j in range(0, len(s), 5):
        L, m = int(s.procinfo["L"][j]), s.procinfo["m"][j]
        navg = max(1, math.floor((n - L) / ((1 - olap / 100) * L) + 1 + 0.5))
        shift = max(1.0, (n - L) / (navg - 1)) if navg > 1 else 1.0
        w = ref_window("BH92", L)
        e = np.exp(-2j * np.pi * m * np.arange(L) / L)
        start, p = 0.0, []
        for _ in range(navg):
            i = math.floor(start + 0.5)
            start += shift
            if i + L > n:
                break
            seg = x.y[i:i + L] - np.mean(x.y[i:i + L])
            p.append(abs(np.sum(w * seg * e)) ** 2)
        assert s.navs[j] == len(p)
        assert s.y[j] == pytest.approx(2 * np.mean(p) / (FS * np.sum(w * w)), rel=1e-9)
