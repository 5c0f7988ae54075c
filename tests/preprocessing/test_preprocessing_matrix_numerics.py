"""Matrix: the numerical preprocessing operations × parameter grids against references written here.

detrend (orders 0..10) against least squares in numpy.polynomial; diff (every method, even and
uneven x) against analytic derivatives and the stencils' exactness degrees; interp (every method,
with and without extrapolation) against scipy.interpolate; integrate against scipy; smoother and
bin_data against plain-loop reference implementations; resample/downsample/upsample/dsmean against
numpy; delay against analytic shifts.
"""

from __future__ import annotations

import astropy.units as u
import numpy as np
import pytest
from numpy.polynomial import legendre as L
from scipy import integrate as sint
from scipy import interpolate as si

import pyltpda as lt
from pyltpda.errors import ParameterError, ParameterTypeError

RNG = np.random.default_rng(20240601)


def series(kind: str, y, x=None, *, fs: float = 2.0, yunits: str = "V", dy=None):
    y = np.asarray(y)
    n = y.size
    if kind == "even":
        return lt.TimeSeries(y, fs=fs, toffset=3.0, t0="2015-05-05T05:05:05", yunits=yunits, dy=dy, name="s")
    if kind == "uneven":
        return lt.TimeSeries(y, x=x, t0="2015-05-05T05:05:05", yunits=yunits, dy=dy, name="s")
    if kind == "xy":
        return lt.XYData(y, x=x if x is not None else np.arange(n) / fs, xunits="K", yunits=yunits, dy=dy,
                         name="s")
    if kind == "fs":
        return lt.FrequencySeries(y, f=x if x is not None else np.arange(n) / fs, yunits=yunits, dy=dy, name="s")
    raise AssertionError(kind)


def uneven_x(n: int, seed: int = 1) -> np.ndarray:
    return np.cumsum(np.random.default_rng(seed).uniform(0.2, 1.8, n))


# -- detrend --------------------------------------------------------------------------------------

def lsq_residual(x: np.ndarray, y: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares residual and Legendre coefficients on x mapped to [-1, 1] (numpy.polynomial)."""
    lo, hi = x.min(), x.max()
    t = (x - (lo + hi) / 2) / ((hi - lo) / 2)
    if np.iscomplexobj(y):
        cr, ci = L.legfit(t, y.real, order), L.legfit(t, y.imag, order)
        coef = cr + 1j * ci
    else:
        coef = L.legfit(t, y, order)
    return y - L.legval(t, coef), coef


@pytest.mark.parametrize("complex_", [False, True], ids=["real", "complex"])
@pytest.mark.parametrize("n", [12, 101, 2000])
@pytest.mark.parametrize("kind", ["even", "uneven", "xy"])
@pytest.mark.parametrize("order", range(11))
def test_detrend_is_the_least_squares_residual(order, kind, n, complex_):
    x = np.arange(n) / 2.0 + 3.0 if kind == "even" else uneven_x(n)
    t = (x - x.mean()) / np.ptp(x)
    y = sum(c * t**k for k, c in enumerate(RNG.normal(size=12))) + 0.1 * RNG.normal(size=n)
    if complex_:
        y = y + 1j * np.cos(3 * t)
    dy = np.full(n, 0.05)
    s = series(kind, y, x, dy=dy)
    out = s.detrend(order=order)
    ref, coef = lsq_residual(s.x, s.y, order)
    scale = np.abs(y).max()
    np.testing.assert_allclose(out.y, ref, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(out.procinfo["coefficients"], coef, rtol=1e-7, atol=1e-9 * scale)
    assert out.procinfo["order"] == order
    # the residual is orthogonal to every polynomial of degree <= order
    v = np.vander((s.x - s.x.mean()) / np.ptp(s.x), order + 1)
    assert np.abs(v.T @ out.y).max() < 1e-8 * scale * n
    assert type(out) is type(s) and out.yunits == s.yunits
    np.testing.assert_array_equal(out.x, s.x)
    np.testing.assert_array_equal(out.dy, dy)


@pytest.mark.parametrize("order", range(11))
def test_detrend_removes_an_exact_polynomial_of_its_order(order):
    x = np.linspace(-50.0, 50.0, 301)
    y = sum((k + 1) * (x / 50.0) ** k for k in range(order + 1)) * 1e-9
    out = series("uneven", y, x).detrend(order=order)
    assert np.abs(out.y).max() < 1e-12 * 1e-9 * (order + 1) ** 2


def test_detrend_order_minus_one_is_the_identity():
    s = series("even", RNG.normal(size=20))
    out = s.detrend(order=-1)
    np.testing.assert_array_equal(out.y, s.y)


def test_detrend_works_in_chunks_beyond_one_chunk():
    from pyltpda import _detrend

    n = _detrend._CHUNK + 12345
    t = np.linspace(-1, 1, n)
    y = 2 + 3 * t - 4 * t**2 + 0.5 * t**3 + np.sin(40 * t)
    out = series("even", y).detrend(order=3)
    ref, _ = lsq_residual(np.arange(n, dtype=float), y, 3)
    np.testing.assert_allclose(out.y, ref, atol=1e-9)


@pytest.mark.parametrize("order", [-2, 11, 1.5, "1", True, None])
def test_detrend_refuses_bad_orders(order):
    with pytest.raises(ParameterError, match="order"):
        series("even", np.ones(30)).detrend(order=order)


@pytest.mark.parametrize("order", [1, 4, 10])
def test_detrend_needs_more_samples_than_its_order(order):
    with pytest.raises(ParameterError, match="needs more than"):
        series("even", np.ones(order)).detrend(order=order)
    series("even", np.arange(order + 1.0)).detrend(order=order)


def test_detrend_refuses_non_finite_samples_and_names_them():
    y = np.ones(10)
    y[4] = np.nan
    with pytest.raises(ParameterError, match="index 4"):
        series("even", y).detrend()


@pytest.mark.parametrize("kind", ["fs"])
def test_detrend_refuses_spectra(kind):
    with pytest.raises(ParameterTypeError):
        lt.detrend(series(kind, np.ones(5)))


# -- diff -----------------------------------------------------------------------------------------

# (order, method): degree of polynomial the stencil differentiates exactly
EXACT = {(1, "2point"): 2, (1, "3point"): 2, (1, "5point"): 4, (2, "3point"): 3, (2, "5point"): 5,
         (2, "fps"): 3}
CUT = {"2point": 0, "3point": 1, "5point": 2, "fps": 2}


def poly_and_derivative(degree: int, order: int, x: np.ndarray):
    c = np.polynomial.Polynomial(np.arange(1.0, degree + 2.0) * (-1.0) ** np.arange(degree + 1))
    return c(x), c.deriv(order)(x)


@pytest.mark.parametrize("fs", [1.0, 10.0, 0.25])
@pytest.mark.parametrize("kind", ["even", "xy"])
@pytest.mark.parametrize(("order", "method"), sorted(EXACT))
def test_diff_is_exact_on_polynomials_up_to_its_degree(order, method, kind, fs):
    n = 40
    x = np.arange(n) / fs + (3.0 if kind == "even" else 0.0)
    xs = x / (n / fs)  # keep the values O(1)
    y, _ = poly_and_derivative(EXACT[order, method], order, xs)
    s = series(kind, y, x, fs=fs)
    out = s.diff(order=order, method=method)
    if method == "2point":
        xn = 0.5 * (x[1:] + x[:-1])
    else:
        xn = x[CUT[method]:n - CUT[method]]
    _, dref = poly_and_derivative(EXACT[order, method], order, xn / (n / fs))
    dref = dref / (n / fs) ** order
    np.testing.assert_allclose(out.x, xn, rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(out.y, dref, rtol=1e-7, atol=1e-7 * np.abs(dref).max())
    xunit = u.s if kind == "even" else u.K
    assert out.yunits == u.V / xunit**order
    if kind == "even":
        assert out.fs == fs and out.t0 == s.t0


@pytest.mark.parametrize(("order", "method"), sorted(EXACT))
def test_diff_one_degree_more_is_not_exact(order, method):
    """The exactness degrees above are sharp (for 2point the mid-point rule gains one)."""
    n, x = 30, np.arange(30.0) / 30
    degree = EXACT[order, method] + 1
    out = series("xy", poly_and_derivative(degree, order, x)[0], x).diff(order=order, method=method)
    xn = 0.5 * (x[1:] + x[:-1]) if method == "2point" else x[CUT[method]:n - CUT[method]]
    err = np.abs(out.y - poly_and_derivative(degree, order, xn)[1]).max()
    assert err > 1e-8


@pytest.mark.parametrize(("order", "method", "p"), [(1, "2point", 2), (1, "3point", 2), (1, "5point", 4),
                                                   (2, "3point", 2), (2, "5point", 4), (2, "fps", 2)])
def test_diff_converges_at_the_stencils_order_on_a_sine(order, method, p):
    errs = []
    for fs in (20.0, 40.0, 80.0):
        t = np.arange(int(10 * fs)) / fs
        out = lt.TimeSeries(np.sin(t), fs=fs).diff(order=order, method=method, **({"m": 0.1} if method == "fps" else {}))
        exact = np.cos(out.x) if order == 1 else -np.sin(out.x)
        errs.append(np.abs(out.y - exact).max())
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(rates > p - 0.3), rates


@pytest.mark.parametrize("m", [-1 / 12, 0.0, 0.1, 0.25, 2 / 7])
def test_fps_matches_its_frequency_response(m):
    from pyltpda.preprocessing._kernels import fps_response

    fs, n = 10.0, 400
    for f in (0.3, 1.1, 2.7):
        y = np.cos(2 * np.pi * f * np.arange(n) / fs)
        out = lt.TimeSeries(y, fs=fs).diff(order=2, method="fps", m=m)
        expected = fps_response(np.array([f]), fs, m)[0] * np.cos(2 * np.pi * f * out.x)
        np.testing.assert_allclose(out.y, expected, atol=1e-9 * fs**2)


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("kind", ["uneven", "xy"])
def test_diff_on_uneven_x_is_exact_on_quadratics(order, kind):
    x = uneven_x(25, seed=3)
    y = 2.0 - 3.0 * x + 0.5 * x**2
    s = series(kind, y, x)
    out = s.diff(order=order, method="3point")
    dref = -3.0 + x[1:-1] if order == 1 else np.full(23, 1.0)
    np.testing.assert_allclose(out.x, x[1:-1])
    np.testing.assert_allclose(out.y, dref, rtol=1e-9, atol=1e-9)
    if order == 1:
        two = s.diff(method="2point")
        np.testing.assert_allclose(two.x, 0.5 * (x[1:] + x[:-1]))
        np.testing.assert_allclose(two.y, np.diff(y) / np.diff(x), rtol=1e-13)
        np.testing.assert_allclose(two.y, -3.0 + two.x, rtol=1e-9, atol=1e-9)  # mid-points: exact


@pytest.mark.parametrize("method", ["5point", "fps"])
def test_diff_refuses_five_point_stencils_on_uneven_x(method):
    with pytest.raises(ParameterError, match="evenly spaced"):
        series("uneven", np.arange(10.0), uneven_x(10)).diff(order=2, method=method)


# (order 1 and 0 with "fps" are LTPDA's first-order and smoothing FPS stencils: valid)
@pytest.mark.parametrize(("order", "method"), [(0, "5point"), (2, "2point"), (3, "3point"), (0, "3point"),
                                               (1, "7point"), (1, "")])
def test_diff_refuses_bad_order_method_pairs(order, method):
    with pytest.raises(ParameterError):
        series("even", np.arange(10.0)).diff(order=order, method=method)


@pytest.mark.parametrize(("method", "need"), [("2point", 2), ("3point", 3), ("5point", 5)])
def test_diff_needs_enough_samples(method, need):
    with pytest.raises(ParameterError, match=f"at least {need}"):
        series("even", np.arange(need - 1.0)).diff(method=method)
    assert len(series("even", np.arange(float(need))).diff(method=method)) == 1


# -- interp ---------------------------------------------------------------------------------------

METHODS = ["linear", "spline", "pchip", "nearest", "previous", "next"]


def scipy_reference(x, y, xnew, method, extrapolate):
    if method == "linear":
        return si.interp1d(x, y, kind="linear", fill_value="extrapolate" if extrapolate else np.nan,
                           bounds_error=False)(xnew)
    if method == "spline":
        return si.CubicSpline(x, y, extrapolate=extrapolate)(xnew)
    if method == "pchip":
        re = si.PchipInterpolator(x, np.real(y), extrapolate=extrapolate)(xnew)
        return re + 1j * si.PchipInterpolator(x, np.imag(y), extrapolate=extrapolate)(xnew) \
            if np.iscomplexobj(y) else re
    return si.interp1d(x, y, kind=method, fill_value="extrapolate" if extrapolate else np.nan,
                       bounds_error=False)(xnew)


@pytest.mark.parametrize("complex_", [False, True], ids=["real", "complex"])
@pytest.mark.parametrize("kind", ["even", "uneven", "xy", "fs"])
@pytest.mark.parametrize("method", METHODS)
def test_interp_onto_new_x_against_scipy(method, kind, complex_):
    n = 30
    x = np.arange(n) / 2.0 + 3.0 if kind == "even" else (uneven_x(n) if kind != "fs" else np.sort(uneven_x(n)))
    y = np.sin(x) + 0.3 * x
    if complex_:
        y = y + 1j * np.cos(2 * x)
    s = series(kind, y, None if kind == "even" else x)
    xnew = np.sort(RNG.uniform(s.x[0], s.x[-1], 57))
    xnew = np.unique(np.concatenate([xnew, s.x[[0, 5, -1]]]))
    out = s.interp(x=xnew, method=method)
    np.testing.assert_allclose(out.y, scipy_reference(s.x, s.y, xnew, method, False), rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(out.x, xnew, rtol=1e-15)
    assert out.dy is None and out.yunits == s.yunits and type(out) is type(s)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("kind", ["uneven", "xy"])
def test_interp_extrapolates_only_when_asked(method, kind):
    x = uneven_x(20)
    s = series(kind, x**2, x)
    xnew = np.array([x[0] - 1.0, x[3], x[-1] + 2.0])
    with pytest.raises(ParameterError, match="extrapolate=True"):
        s.interp(x=xnew, method=method)
    out = s.interp(x=xnew, method=method, extrapolate=True)
    np.testing.assert_allclose(out.y, scipy_reference(x, x**2, xnew, method, True), rtol=1e-12)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize(("fs_in", "fs_out"), [(2.0, 8.0), (8.0, 2.0), (3.0, 7.0), (1.0, 1.0), (10.0, 0.3)])
def test_interp_to_a_new_rate(method, fs_in, fs_out):
    n = int(20 * fs_in)
    s = series("even", np.cos(0.4 * np.arange(n) / fs_in), fs=fs_in)
    out = s.interp(fs=fs_out, method=method)
    xnew = s.x[0] + np.arange(int(np.floor((s.x[-1] - s.x[0]) * fs_out + 1e-9)) + 1) / fs_out
    assert out.fs == fs_out and out.toffset == s.x[0] and len(out) == xnew.size
    np.testing.assert_allclose(out.y, scipy_reference(s.x, s.y, np.minimum(xnew, s.x[-1]), method, False),
                               rtol=1e-12, atol=1e-12)


def test_interp_onto_another_series_uses_absolute_time():
    a = lt.TimeSeries(np.arange(100.0), fs=1.0, t0="2020-01-01T00:00:00")
    b = lt.TimeSeries(np.zeros(10), fs=2.0, t0="2020-01-01T00:00:30")
    out = a.interp(x=b)
    np.testing.assert_allclose(out.x, 30.0 + b.x)
    np.testing.assert_allclose(out.y, 30.0 + b.x)


@pytest.mark.parametrize(("kw", "err"), [({}, ParameterError), ({"x": [1.0], "fs": 2.0}, ParameterError),
                                         ({"x": []}, ParameterError), ({"x": [2.0, 1.0]}, ParameterError),
                                         ({"x": [1.0, np.nan]}, ParameterError), ({"fs": 0.0}, ParameterError),
                                         ({"fs": -1.0}, ParameterError), ({"x": [1.0], "method": "cubic"},
                                                                          ParameterError)])
def test_interp_refuses_bad_parameters(kw, err):
    with pytest.raises(err):
        series("even", np.arange(10.0)).interp(**kw)


def test_interp_fs_is_for_time_series_only():
    with pytest.raises(ParameterTypeError):
        series("xy", np.arange(10.0)).interp(fs=2.0)


# -- integrate ------------------------------------------------------------------------------------

@pytest.mark.parametrize("kind", ["even", "uneven", "xy", "fs"])
@pytest.mark.parametrize("complex_", [False, True])
def test_integrate_against_scipy(kind, complex_):
    x = uneven_x(33)
    y = np.sin(x) + (1j * x if complex_ else 0)
    s = series(kind, y, None if kind == "even" else x)
    total = s.integrate()
    np.testing.assert_allclose(total.y, sint.trapezoid(s.y, s.x), rtol=1e-14)
    xunit = {"even": u.s, "uneven": u.s, "xy": u.K, "fs": u.Hz}[kind]
    assert total.yunits == u.V * xunit
    run = s.integrate(method="cumulative", initial=2.5)
    np.testing.assert_allclose(run.y, sint.cumulative_trapezoid(s.y, s.x, initial=0) + 2.5, rtol=1e-14)
    assert run.yunits == u.V * xunit and type(run) is type(s)
    np.testing.assert_array_equal(run.x, s.x)
    with pytest.raises(ParameterError, match="method"):
        s.integrate(method="simpson")


# -- smoother -------------------------------------------------------------------------------------

def running_reference(y: np.ndarray, width: int, method: str) -> np.ndarray:
    """Centred window of ``width`` (scipy.ndimage's origin for even widths), edges repeat."""
    half = width // 2
    pad = np.concatenate([np.full(half, y[0]), y, np.full(width - half - 1, y[-1])])
    func = {"mean": np.mean, "median": np.median, "min": np.min, "max": np.max}[method]
    return np.array([func(pad[i:i + width]) for i in range(y.size)])


@pytest.mark.parametrize("kind", ["even", "uneven", "xy", "fs"])
@pytest.mark.parametrize("width", [1, 2, 3, 4, 7, 20, 31])
@pytest.mark.parametrize("method", ["mean", "median", "min", "max"])
def test_smoother_against_a_loop(method, width, kind):
    y = RNG.normal(size=31)
    s = series(kind, y, None if kind == "even" else uneven_x(31), dy=np.full(31, 0.1))
    out = s.smoother(width=width, method=method)
    np.testing.assert_allclose(out.y, running_reference(y, width, method), rtol=1e-12, atol=1e-14)
    assert out.dy is None and type(out) is type(s)
    np.testing.assert_array_equal(out.x, s.x)


def test_smoother_of_complex_data_smooths_both_parts():
    y = RNG.normal(size=20) + 1j * RNG.normal(size=20)
    out = series("even", y).smoother(width=5, method="median")
    np.testing.assert_allclose(out.y, running_reference(y.real, 5, "median") + 1j * running_reference(y.imag, 5, "median"))


@pytest.mark.parametrize("width", [0, -1, 2.5, 32])
def test_smoother_refuses_bad_widths(width):
    with pytest.raises(ParameterError, match="width"):
        series("even", np.ones(31)).smoother(width=width)


# -- bin_data -------------------------------------------------------------------------------------

def bin_reference(x, y, edges, method, spread):
    rows = []
    for i in range(edges.size - 1):
        last = i == edges.size - 2
        m = (x >= edges[i]) & ((x <= edges[i + 1]) if last else (x < edges[i + 1]))
        if not m.any():
            continue
        ys = y[m]
        v = ys.mean() if method == "mean" else np.median(ys)
        sd = ys.std(ddof=1) if ys.size > 1 else 0.0
        if spread == "sem":
            sd /= np.sqrt(ys.size)
        rows.append((x[m].mean(), v, sd, ys.size))
    return [np.array(c) for c in zip(*rows, strict=True)]


@pytest.mark.parametrize("spread", ["std", "sem"])
@pytest.mark.parametrize("method", ["mean", "median"])
@pytest.mark.parametrize(("scale", "resolution", "xmin", "xmax"), [
    ("log", 1.0, None, None), ("log", 3.0, None, None), ("log", 10.0, 2.0, 50.0), ("log", 0.5, None, None),
    ("lin", 5.0, None, None), ("lin", 0.7, None, None), ("lin", 10.0, 10.0, 60.0), ("lin", 1000.0, None, None),
])
@pytest.mark.parametrize("kind", ["fs", "xy", "uneven"])
def test_bin_data_against_a_loop(kind, scale, resolution, xmin, xmax, method, spread):
    x = np.sort(RNG.uniform(0.5, 99.0, 300)) if kind != "fs" else np.linspace(0.0, 99.0, 300)
    y = np.exp(-x / 30) + 0.01 * RNG.normal(size=300)
    s = series(kind, y, x, yunits="m^2 Hz^-1")
    out = s.bin_data(resolution=resolution, scale=scale, xmin=xmin, xmax=xmax, method=method, spread=spread)
    e = out.procinfo["edges"]
    xm, v, sd, counts = bin_reference(s.x, s.y, e, method, spread)
    np.testing.assert_allclose(out.x, xm, rtol=1e-13)
    np.testing.assert_allclose(out.y, v, rtol=1e-12)
    np.testing.assert_allclose(out.dy, sd, rtol=1e-9, atol=1e-15)
    np.testing.assert_array_equal(out.procinfo["counts"], counts)
    assert out.yunits == s.yunits and type(out) is type(s)
    lo = (s.x[s.x > 0][0] if scale == "log" else s.x[0]) if xmin is None else xmin
    hi = s.x[-1] if xmax is None else xmax
    assert e[0] == pytest.approx(lo) and e[-1] >= hi - 1e-9
    if scale == "log":
        np.testing.assert_allclose(np.diff(np.log10(e[:-1])), 1 / resolution, rtol=1e-9)
    else:
        np.testing.assert_allclose(np.diff(e[:-1]), resolution, rtol=1e-9)


def test_bin_data_with_explicit_edges():
    x = np.arange(10.0)
    s = series("xy", x * 2, x)
    out = s.bin_data(edges=[0.0, 2.5, 5.0, 9.0])
    np.testing.assert_allclose(out.x, [1.0, 3.5, 7.0])
    np.testing.assert_allclose(out.y, [2.0, 7.0, 14.0])
    np.testing.assert_array_equal(out.procinfo["counts"], [3, 2, 5])


@pytest.mark.parametrize("kw", [{}, {"resolution": 0}, {"resolution": -1}, {"resolution": 1, "scale": "sqrt"},
                                {"edges": [1.0]}, {"edges": [2.0, 1.0]}, {"resolution": 1, "method": "max"},
                                {"resolution": 1, "spread": "var"}, {"edges": [200.0, 300.0]},
                                {"resolution": 1, "xmin": 50.0, "xmax": 10.0}])
def test_bin_data_refuses_bad_parameters(kw):
    with pytest.raises(ParameterError):
        series("fs", np.ones(100), np.arange(100.0)).bin_data(**kw)


# -- resampling -----------------------------------------------------------------------------------

@pytest.mark.parametrize(("fs_in", "fs_out"), [(10.0, 4.0), (10.0, 1.0), (4.0, 10.0), (1.0, 3.0), (12.0, 9.0),
                                               (100.0, 7.0), (3.0, 3.0)])
def test_resample_keeps_passband_tones_and_the_time_grid(fs_in, fs_out):
    nsecs = 200.0
    f = 0.05 * min(fs_in, fs_out)
    ts = lt.TimeSeries.from_expression(f"sin(2*pi*{f}*t + 0.3)", fs=fs_in, nsecs=nsecs, t0=1e9, yunits="m")
    out = ts.resample(fs_out)
    assert out.fs == pytest.approx(fs_out, rel=1e-15) and out.t0 == ts.t0 and out.toffset == ts.toffset
    assert len(out) == int(np.ceil(len(ts) * fs_out / fs_in))
    inner = slice(len(out) // 4, -len(out) // 4 or None)  # away from the filter's edge transients
    np.testing.assert_allclose(out.y[inner], np.sin(2 * np.pi * f * out.x[inner] + 0.3), atol=1e-4)
    assert out.yunits == u.m
    up, down = out.procinfo["up"], out.procinfo["down"]
    assert up / down == pytest.approx(fs_out / fs_in, rel=1e-12)


@pytest.mark.parametrize("fs_out", [np.pi, 0.0, -1.0, np.nan, "x"])
def test_resample_refuses_irrational_or_bad_rates(fs_out):
    with pytest.raises(ParameterError):
        lt.TimeSeries.zeros(fs=10, nsecs=10).resample(fs_out)


@pytest.mark.parametrize("offset", [0, 1, 2, 4])
@pytest.mark.parametrize("factor", [1, 2, 3, 5])
def test_downsample_picks_samples(factor, offset):
    ts = series("even", np.arange(40.0), dy=np.arange(40.0) / 100)
    out = ts.downsample(factor, offset=offset)
    np.testing.assert_array_equal(out.y, ts.y[offset::factor])
    np.testing.assert_array_equal(out.dy, ts.dy[offset::factor])
    np.testing.assert_allclose(out.x, ts.x[offset::factor], rtol=1e-15)
    assert out.fs == ts.fs / factor


@pytest.mark.parametrize("factor", [2, 3, 5, 8])
def test_downsample_with_antialias_keeps_low_tones(factor):
    ts = lt.TimeSeries.from_expression("cos(2*pi*0.01*t)", fs=1.0, nsecs=2000)
    out = ts.downsample(factor, antialias=True)
    inner = slice(len(out) // 10, -len(out) // 10)
    np.testing.assert_allclose(out.y[inner], np.cos(2 * np.pi * 0.01 * out.x[inner]), atol=1e-4)


@pytest.mark.parametrize("factor", [1, 2, 3, 7, 40])
def test_dsmean_against_reshape(factor):
    y = RNG.normal(size=41)
    ts = series("even", y)
    out = ts.dsmean(factor)
    nb = 41 // factor
    blocks = y[:nb * factor].reshape(nb, factor)
    np.testing.assert_allclose(out.y, blocks.mean(axis=1), rtol=1e-14)
    if factor > 1:
        np.testing.assert_allclose(out.dy, blocks.std(axis=1, ddof=1) / np.sqrt(factor), rtol=1e-12)
    np.testing.assert_allclose(out.x, ts.x[:nb * factor].reshape(nb, factor).mean(axis=1), rtol=1e-14)


@pytest.mark.parametrize("phase", [0, 1, 2])
@pytest.mark.parametrize("factor", [3, 4])
def test_upsample_zeros_and_hold(factor, phase):
    ts = series("even", np.arange(1.0, 6.0))
    z = ts.upsample(factor, phase=phase)
    ref = np.zeros(5 * factor)
    ref[phase::factor] = ts.y
    np.testing.assert_array_equal(z.y, ref)
    np.testing.assert_allclose(z.x[phase::factor], ts.x, rtol=1e-14)  # the samples keep their times
    h = ts.upsample(factor, method="hold")
    np.testing.assert_array_equal(h.y, np.repeat(ts.y, factor))
    assert z.fs == h.fs == ts.fs * factor


def test_upsample_filter_interpolates_band_limited_data():
    ts = lt.TimeSeries.from_expression("sin(2*pi*0.02*t)", fs=1.0, nsecs=1000)
    out = ts.upsample(4, method="filter")
    inner = slice(400, -400)
    np.testing.assert_allclose(out.y[inner], np.sin(2 * np.pi * 0.02 * out.x[inner]), atol=1e-4)


# -- delay ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("shift", [0.0, 1.0, 0.37, -2.6, 12.25, 64.0])
def test_fft_delay_of_a_periodic_band_limited_signal(shift):
    n, fs = 64, 2.0
    t = np.arange(n) / fs
    period = n / fs

    def y(tt):
        return np.cos(2 * np.pi * 3 * tt / period) + 0.5 * np.sin(2 * np.pi * 7 * tt / period)

    out = lt.TimeSeries(y(t), fs=fs).delay(shift)
    np.testing.assert_allclose(out.y, y(t - shift), atol=1e-12)


@pytest.mark.parametrize("order", [1, 2, 3, 4, 7])
@pytest.mark.parametrize("shift_samples", [0.3, 1.0, 2.75, -1.4])
def test_lagrange_delay_is_exact_on_polynomials_of_its_order(order, shift_samples):
    n, fs = 60, 4.0
    t = np.arange(n) / fs
    coef = np.arange(1.0, order + 2.0)

    def y(tt):
        return np.polynomial.polynomial.polyval(tt / 15.0, coef)

    out = lt.TimeSeries(y(t), fs=fs).delay(shift_samples / fs, method="lagrange", order=order)
    inner = slice(order + 4, n - order - 4)  # away from the zeros assumed outside the data
    np.testing.assert_allclose(out.y[inner], y(t - shift_samples / fs)[inner], rtol=1e-10)


@pytest.mark.parametrize("k", [0, 1, 3, -2, 10, -10, 11])
def test_zero_delay_shifts_whole_samples(k):
    y = np.arange(1.0, 11.0)
    out = lt.TimeSeries(y, fs=2.0).delay(k / 2.0, method="zero")
    ref = np.zeros(10)
    if 0 <= k < 10:
        ref[k:] = y[:10 - k]
    elif -10 < k < 0:
        ref[:k] = y[-k:]
    np.testing.assert_array_equal(out.y, ref)


def test_zero_delay_refuses_fractions():
    with pytest.raises(ParameterError, match="whole samples"):
        lt.TimeSeries(np.ones(4), fs=2.0).delay(0.3, method="zero")
