"""Window matrix: every window's values and figures of merit from first principles.

The figures are recomputed here from an independent construction of the window
(coefficients read straight from the reference CSV, a zero-padded FFT, direct
DTFT sums) and compared with the published table (Heinzel, Rüdiger & Schilling 2002)
and with pyltpda's own ``Window`` properties.
"""

import csv
import math

import numpy as np
import pytest
import scipy.signal as ss
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import i0

import pyltpda as lt
from _shared import shared_file
from pyltpda.errors import ParameterError

# the published table (Heinzel, Rüdiger & Schilling 2002) in ../shared, not the package's copy
CSV = shared_file("reference/windows.csv")
ROWS = {r["name"]: r for r in csv.DictReader(CSV.read_text().splitlines())}
NAMES = list(ROWS)
N = 1000


def ref_values(name, n):
    """Independent window construction on the periodic grid z = 2πj/n."""
    j = np.arange(n, dtype=float)
    c = [float(v) for v in ROWS[name]["cos_coefficients"].split()]
    t = 2 * j / n - 1
    if name == "Rectangular":
        return np.ones(n)
    if name == "Welch":
        return 1 - t**2
    if name == "Bartlett":
        return 1 - np.abs(t)
    # centre the window: the published FTHP coefficients peak at j = 0 (all positive)
    if all(v > 0 for v in c):
        c = [v * (-1) ** k for k, v in enumerate(c)]
    return sum(v * np.cos(k * 2 * np.pi * j / n) for k, v in enumerate(c))


def padded_spectrum(w, over=64):
    spec = np.abs(np.fft.rfft(w, w.size * over))
    return np.arange(spec.size) / over, spec / spec[0]


def ref_psll(w):
    _bins, spec = padded_spectrum(w, over=64)
    i = 64  # from one bin out (flat tops ripple inside half a bin), walk down the main lobe
    while spec[i + 1] < spec[i]:
        i += 1
    return -20 * math.log10(spec[i:].max())


def ref_w3db(w):
    bins, spec = padded_spectrum(w, over=256)
    target = 10 ** (-3 / 20)  # exactly -3 dB, as the published table
    i = int(np.flatnonzero(spec < target)[0])
    # linear interpolation between the two grid points straddling -3 dB
    b = bins[i - 1] + (spec[i - 1] - target) / (spec[i - 1] - spec[i]) * (bins[i] - bins[i - 1])
    return 2 * b


def dtft(w, b):
    j = np.arange(w.size)
    return abs(np.sum(w * np.exp(-2j * np.pi * b * (j - w.size / 2) / w.size)))


@pytest.mark.parametrize("name", NAMES)
def test_values_match_independent_construction(name):
    np.testing.assert_allclose(lt.Window(name, N).values, ref_values(name, N), rtol=0, atol=1e-13)


@pytest.mark.parametrize("name", NAMES)
def test_nenbw_from_sums_against_table(name):
    w = ref_values(name, N)
    nenbw = N * np.sum(w**2) / np.sum(w) ** 2
    assert nenbw == pytest.approx(float(ROWS[name]["nenbw_bins"]), abs=1.5e-4)
    win = lt.Window(name, N)
    assert win.nenbw == pytest.approx(nenbw, rel=1e-12)
    assert win.s1 == pytest.approx(np.sum(w), rel=1e-12)
    assert win.s2 == pytest.approx(np.sum(w**2), rel=1e-12)
    assert win.enbw(7.0) == pytest.approx(nenbw * 7.0 / N, rel=1e-12)


@pytest.mark.parametrize("name", NAMES)
def test_psll_from_padded_fft_against_table(name):
    w = ref_values(name, N)
    psll = ref_psll(w)
    assert psll == pytest.approx(float(ROWS[name]["psll_db"]), abs=0.15)
    assert lt.Window(name, N).psll == pytest.approx(psll, abs=0.05)


@pytest.mark.parametrize("name", NAMES)
def test_3db_width_against_table(name):
    w3 = ref_w3db(ref_values(name, N))
    # the table gives 4-5 significant digits
    assert w3 == pytest.approx(float(ROWS[name]["w3db_bins"]), abs=6e-4)
    assert lt.Window(name, N).w3db == pytest.approx(float(ROWS[name]["w3db_bins"]), abs=3e-4)
    assert lt.Window(name, N).w3db == pytest.approx(w3, abs=5e-4)


@pytest.mark.parametrize("name", NAMES)
def test_flatness_from_dtft_against_table(name):
    w = ref_values(name, N)
    flat = 20 * math.log10(dtft(w, 0.5) / dtft(w, 0.0))
    assert flat == pytest.approx(float(ROWS[name]["flatness_db"]), abs=0.02)
    # Heinzel's flatness is the largest signed deviation over 0..0.5 bin: at least the
    # half-bin loss in magnitude, and equal to it for windows without passband overshoot
    heinzel = lt.Window(name, N).flatness
    assert abs(heinzel) >= abs(flat) - 1e-9
    b = np.linspace(0, 0.5, 201)
    if max(dtft(w, v) for v in b) <= dtft(w, 0.0) * (1 + 1e-12):
        assert heinzel == pytest.approx(flat, abs=1e-6)


@pytest.mark.parametrize("name", NAMES)
def test_table_flatness_semantics(name):
    # the table's flatness is the gain at half a bin, except for flat tops whose passband ripple
    # rises above the peak: there it is the highest ripple (Heinzel's e_max), positive
    w = ref_values(name, N)
    b = np.linspace(0, 0.5, 201)
    gain = np.array([20 * math.log10(dtft(w, v) / dtft(w, 0.0)) for v in b])
    table = float(ROWS[name]["flatness_db"])
    expect = gain.max() if table > 0 else gain[-1]
    assert table == pytest.approx(expect, abs=2e-4)


@pytest.mark.parametrize("name", NAMES)
def test_rov_and_listing_match_table(name):
    row = ROWS[name]
    listed = lt.windows()[name]
    assert listed["rov"] == float(row["rov_percent"]) == lt.Window(name, 16).rov
    for key, col in (("psll", "psll_db"), ("nenbw", "nenbw_bins"), ("w3db", "w3db_bins"),
                     ("flatness", "flatness_db")):
        assert listed[key] == float(row[col])


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("n", [1, 2, 3, 17, 64])
def test_short_and_odd_lengths(name, n):
    w = lt.Window(name, n)
    assert len(w) == n and w.values.shape == (n,)
    np.testing.assert_allclose(w.values, ref_values(name, n), atol=1e-13)
    # periodic windows: symmetric about n/2, w[j] == w[n - j]
    np.testing.assert_allclose(w.values[1:], w.values[1:][::-1], atol=1e-13)


@pytest.mark.parametrize("name", NAMES)
def test_resized_and_equality(name):
    w = lt.Window(name, 64)
    r = w.resized(100)
    assert r == lt.Window(name, 100) and r != w and hash(r) == hash(lt.Window(name, 100))
    assert r.name == name and w.spec == name
    assert repr(w) == f"Window({name!r}, 64)"


# scipy's windows with the same definitions (periodic, fftbins=True)
SCIPY = [("Hanning", "hann"), ("Hamming", "hamming"), ("Rectangular", "boxcar"),
         ("Bartlett", "bartlett"), ("BH92", "blackmanharris"), ("Nuttall4c", "nuttall")]


@pytest.mark.parametrize("name,sp", SCIPY)
@pytest.mark.parametrize("n", [8, 101, 1024])
def test_against_scipy_get_window(name, sp, n):
    np.testing.assert_allclose(lt.Window(name, n).values, ss.get_window(sp, n, fftbins=True), atol=1e-12)


@pytest.mark.parametrize("psll", [20.0, 50.0, 90.0, 130.0, 170.0, 240.0, 300.0])
@pytest.mark.parametrize("n", [16, 501])
def test_kaiser_against_scipy(psll, n):
    w = lt.Window("Kaiser", n, psll=psll)
    x = psll / 100
    alpha = -0.0821377 + 4.71469 * x - 0.493285 * x**2 + 0.0889732 * x**3
    assert w.alpha == pytest.approx(alpha, rel=1e-14)
    expect = ss.get_window(("kaiser", np.pi * alpha), n, fftbins=True)
    np.testing.assert_allclose(w.values, expect, rtol=1e-10, atol=1e-300)
    rov = 100 - 1 / (0.0061076 + 0.00912223 * alpha - 0.000925946 * alpha**2 + 4.42204e-05 * alpha**3)
    assert w.rov == pytest.approx(rov, rel=1e-13)
    assert w.spec == {"name": "Kaiser", "psll": psll}


@pytest.mark.parametrize("psll", [40.0, 80.0, 120.0, 180.0])
def test_kaiser_figures_from_first_principles(psll):
    w = lt.Window("Kaiser", 2000, psll=psll)
    v = i0(np.pi * w.alpha * np.sqrt(np.maximum(0, 1 - (2 * np.arange(2000) / 2000 - 1) ** 2))) / i0(np.pi * w.alpha)
    assert w.nenbw == pytest.approx(2000 * np.sum(v**2) / np.sum(v) ** 2, rel=1e-12)
    assert ref_psll(v) == pytest.approx(psll, abs=1.0)
    assert w.psll == pytest.approx(ref_psll(v), abs=0.05)
    assert w.w3db == pytest.approx(ref_w3db(v), abs=2e-3)


@settings(max_examples=25)
@given(st.sampled_from(NAMES), st.integers(4, 400), st.floats(0.1, 1e3))
def test_enbw_scales_with_fs_and_n(name, n, fs):
    w = lt.Window(name, n)
    assert w.enbw(fs) == pytest.approx(w.nenbw * fs / n, rel=1e-14)
    # NENBW >= 1 (Cauchy–Schwarz), equality only for the rectangular window
    assert w.nenbw >= 1 - 1e-12
    if name != "Rectangular":
        assert w.nenbw > 1 + 1e-3


@pytest.mark.parametrize("alias,name", [("hann", "Hanning"), ("HANNING", "Hanning"), ("rect", "Rectangular"),
                                        ("boxcar", "Rectangular"), ("none", "Rectangular"),
                                        ("triangle", "Bartlett"), ("triangular", "Bartlett"),
                                        ("blackmanharris92", "BH92"), (" hft95 ", "HFT95"),
                                        ("kaiser", "Kaiser")])
def test_aliases(alias, name):
    kw = {"psll": 100} if name == "Kaiser" else {}
    assert lt.Window(alias, 8, **kw).name == name


@pytest.mark.parametrize("n", [0, -1, 2.0, "8", True, None])
def test_bad_length_names_value(n):
    with pytest.raises(ParameterError, match=f"n={n!r}"):
        lt.Window("Hanning", n)


@pytest.mark.parametrize("psll", [13.9, 300.1, float("nan"), float("inf"), "100", True])
def test_bad_kaiser_psll_names_value(psll):
    with pytest.raises(ParameterError, match="psll="):
        lt.Window("Kaiser", 8, psll=psll)


@pytest.mark.parametrize("name", [3, None, 2.5, "BH93", ""])
def test_bad_window_name(name):
    with pytest.raises(ParameterError, match="win="):
        lt.Window(name, 8)


def test_kaiser_unknown_parameter():
    with pytest.raises(ParameterError, match="beta"):
        lt.Window("Kaiser", 8, psll=100, beta=3)


def test_the_package_offers_exactly_the_published_windows():
    # the package's own table (src/pyltpda/spectral/windows.csv) must not drift from the published one
    assert set(lt.windows()) - {"Kaiser"} == set(ROWS)
    from importlib import resources

    text = resources.files("pyltpda.spectral").joinpath("windows.csv").read_text()
    packaged = {r["name"]: r for r in csv.DictReader(text.splitlines())}
    assert packaged == ROWS
    for name, row in ROWS.items():  # and the figures the package reports are the published ones
        w = lt.Window(name, N)
        assert w.rov == pytest.approx(float(row["rov_percent"]), abs=1e-12), name
