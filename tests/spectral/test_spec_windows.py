"""Windows: figures of merit computed from the values against Heinzel et al. (2002)."""

import math

import numpy as np
import pytest
from scipy.special import i0

import pyltpda as lt
from pyltpda.errors import ParameterError
from pyltpda.spectral.windows import _table, resolve_window, window_spec

TABLE = _table()
NAMES = list(TABLE)


@pytest.mark.parametrize("name", NAMES)
def test_figures_match_published_table(name):
    # reference case 1: NENBW within 1e-4, PSLL within 0.1 dB (computed from the values)
    row = TABLE[name]
    w = lt.Window(name, 2000)
    assert w.nenbw == pytest.approx(row["nenbw"], abs=1e-4)
    assert w.psll == pytest.approx(row["psll"], abs=0.1)
    assert w.w3db == pytest.approx(row["w3db"], abs=0.01)
    assert w.flatness == pytest.approx(row["flatness"], abs=0.02)
    assert w.rov == row["rov"]


@pytest.mark.parametrize("name", [n for n in NAMES if TABLE[n]["coefficients"]])
def test_cosine_sum_nenbw_from_coefficients(name):
    # NENBW of a periodic cosine sum, exactly from its coefficients:
    # Σw = N c0, Σw² = N (c0² + Σ_{k≥1} c_k²/2)
    c = np.array(TABLE[name]["coefficients"])
    nenbw = (c[0] ** 2 + 0.5 * np.sum(c[1:] ** 2)) / c[0] ** 2
    assert nenbw == pytest.approx(TABLE[name]["nenbw"], abs=1e-4)
    assert lt.Window(name, 1000).nenbw == pytest.approx(nenbw, rel=1e-12)


def test_periodic_definition_and_known_values():
    n = 16
    j = np.arange(n)
    hann = lt.Window("Hanning", n).values
    np.testing.assert_allclose(hann, 0.5 - 0.5 * np.cos(2 * np.pi * j / n), atol=1e-15)
    assert hann[0] == 0.0 and hann[n // 2] == pytest.approx(1.0)
    np.testing.assert_allclose(lt.Window("Welch", n).values, 1 - (2 * j / n - 1) ** 2, atol=1e-15)
    np.testing.assert_allclose(lt.Window("Bartlett", n).values, 1 - np.abs(2 * j / n - 1), atol=1e-15)
    np.testing.assert_array_equal(lt.Window("Rectangular", n).values, np.ones(n))
    # FTHP is published with coefficients that peak at n = 0: stored peaked in the middle
    fthp = lt.Window("FTHP", n).values
    assert np.argmax(fthp) == n // 2


def test_enbw_in_hz():
    w = lt.Window("BH92", 4096)
    assert w.enbw(10.0) == pytest.approx(w.nenbw * 10.0 / 4096, rel=1e-15)


@pytest.mark.parametrize("psll", [60.0, 100.0, 150.0, 200.0])
def test_kaiser_reaches_requested_psll(psll):
    w = lt.Window("Kaiser", 1000, psll=psll)
    assert w.psll == pytest.approx(psll, abs=1.0)  # Heinzel's fit: max error ~0.05 in alpha
    j = np.arange(1000)
    expect = i0(np.pi * w.alpha * np.sqrt(1 - (2 * j / 1000 - 1) ** 2)) / i0(np.pi * w.alpha)
    np.testing.assert_allclose(w.values, expect, rtol=1e-13)
    assert 50 < w.rov < 85


def test_windows_listing():
    w = lt.windows()
    assert set(NAMES) <= set(w) and "Kaiser" in w
    assert w["HFT95"]["psll"] == 95.0


def test_names_case_and_aliases():
    assert lt.Window("bh92", 8).name == "BH92"
    assert lt.Window("hann", 8).name == "Hanning"


def test_spec_and_resolve():
    k = lt.Window("Kaiser", 10, psll=150)
    assert k.spec == {"name": "Kaiser", "psll": 150.0}
    assert resolve_window(k.spec, 20) == lt.Window("Kaiser", 20, psll=150)
    assert window_spec("hanning") == "Hanning"
    assert window_spec(lt.Window("BH92", 4)) == "BH92"


def test_window_is_immutable():
    w = lt.Window("BH92", 8)
    with pytest.raises(AttributeError):
        w.foo = 1
    with pytest.raises(ValueError):
        w.values[0] = 1.0


@pytest.mark.parametrize("args,kw", [(("nope", 8), {}), (("BH92", 0), {}), (("BH92", 8.5), {}),
                                     (("Kaiser", 8), {}), (("Kaiser", 8), {"psll": -3}),
                                     (("BH92", 8), {"psll": 100})])
def test_bad_windows(args, kw):
    with pytest.raises(ParameterError):
        lt.Window(*args, **kw)


def test_bad_spec():
    with pytest.raises(ParameterError, match="Kaiser"):
        window_spec("Kaiser")
    with pytest.raises(ParameterError, match="name"):
        window_spec({"psll": 3})
    with pytest.raises(ParameterError):
        window_spec(3.0)


def test_flatness_of_flat_top_is_tiny():
    assert abs(lt.Window("HFT95", 1000).flatness) < 0.01
    assert math.isclose(lt.Window("Rectangular", 1000).flatness, -3.92, abs_tol=0.01)
