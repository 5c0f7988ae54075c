"""Matrix tests of digital filters: every IIR family × type × order against scipy and the published
corner figures, FIR designs, chunked/steady-state/zero-phase/FFT filtering, bad input, history."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

import pyltpda as lt
from pyltpda.errors import ParameterError, UnitsError
from pyltpda.testing import assert_rebuilds, assert_script_replays

FS = 20.0
KINDS = {"lowpass": ("lowpass", 2.0), "highpass": ("highpass", 2.0),
         "bandpass": ("bandpass", (1.5, 4.0)), "bandreject": ("bandstop", (1.5, 4.0))}
TYPES = ["butter", "cheby1", "cheby2", "ellip"]
RIPPLE, ATTEN = 0.8, 45.0


def design(kind, ftype, order, fc=None, fs=FS, gain=1.0):
    return getattr(lt.MIIR, kind)(order=order, fc=KINDS[kind][1] if fc is None else fc, fs=fs,
                                  type=ftype, ripple=RIPPLE, attenuation=ATTEN, gain=gain)


def scipy_sos(kind, ftype, order, fc=None, fs=FS):
    kw = {}
    if ftype in ("cheby1", "ellip"):
        kw["rp"] = RIPPLE
    if ftype in ("cheby2", "ellip"):
        kw["rs"] = ATTEN
    return signal.iirfilter(order, KINDS[kind][1] if fc is None else fc, btype=KINDS[kind][0], ftype=ftype,
                            fs=fs, output="sos", **kw)


@pytest.mark.parametrize("order", range(1, 9))
@pytest.mark.parametrize("ftype", TYPES)
@pytest.mark.parametrize("kind", list(KINDS))
def test_design_equals_scipy_sos(kind, ftype, order):
    flt = design(kind, ftype, order, gain=1.7)
    sos = scipy_sos(kind, ftype, order)
    freqs = np.linspace(0.0, FS / 2, 64)
    _, h = signal.sosfreqz(sos, worN=freqs, fs=FS)
    assert np.allclose(flt.resp(freqs).y, 1.7 * h, rtol=1e-9, atol=1e-12)
    npoles = order * (2 if kind in ("bandpass", "bandreject") else 1)
    assert flt.order == npoles
    _, p, _ = flt.zpk()
    assert np.all(np.abs(p) < 1)
    assert flt.fs == FS and flt.sos.shape[1] == 6 and np.all(flt.sos[:, 3] == 1.0)


def corner_db(kind, ftype):
    """Published corner figures of scipy's (= MATLAB's) designs, in dB at the corner(s)."""
    return {"butter": -10 * np.log10(2.0), "cheby1": -RIPPLE, "ellip": -RIPPLE, "cheby2": -ATTEN}[ftype]


@pytest.mark.parametrize("order", range(1, 9))
@pytest.mark.parametrize("ftype", TYPES)
@pytest.mark.parametrize("kind", list(KINDS))
def test_corner_gain_figures(kind, ftype, order):
    flt = design(kind, ftype, order)
    corners = np.atleast_1d(KINDS[kind][1])
    db = 20 * np.log10(np.abs(flt.resp(corners).y))
    assert np.allclose(db, corner_db(kind, ftype), atol=1e-8)


@pytest.mark.parametrize("order", [2, 3, 5, 8])
@pytest.mark.parametrize("ftype", ["cheby1", "ellip"])
def test_passband_ripple_bounds(ftype, order):
    flt = design("lowpass", ftype, order)
    f = np.linspace(0.0, 2.0, 2000)
    db = 20 * np.log10(np.abs(flt.resp(f).y))
    assert np.max(db) <= 1e-9 and np.min(db) >= -RIPPLE - 1e-9
    # the ripple is used: both extremes are reached in the pass band
    assert np.max(db) > -1e-4 and np.min(db) < -RIPPLE + 1e-4   # extremes between grid points
    # DC: 0 dB for odd orders, −ripple for even (Chebyshev I / elliptic)
    dc = 20 * np.log10(abs(flt.resp([0.0]).y[0]))
    assert dc == pytest.approx(0.0 if order % 2 else -RIPPLE, abs=1e-9)


@pytest.mark.parametrize("order", [2, 3, 6])
@pytest.mark.parametrize("ftype", ["cheby2", "ellip"])
def test_stopband_attenuation_bound(ftype, order):
    flt = design("lowpass", ftype, order)
    if ftype == "cheby2":
        f = np.linspace(2.0, FS / 2, 500)     # cheby2 corner = start of the stop band
    else:
        # elliptic: stop band starts where the response first reaches −ATTEN dB
        fine = np.linspace(2.0, FS / 2, 4000)
        mag = 20 * np.log10(np.abs(flt.resp(fine).y) + 1e-300)
        f = fine[np.argmax(mag <= -ATTEN + 1e-9):]
    db = 20 * np.log10(np.abs(flt.resp(f).y) + 1e-300)
    assert np.max(db) <= -ATTEN + 1e-7


@pytest.mark.parametrize("order", range(1, 9))
def test_butterworth_is_maximally_flat_and_monotonic(order):
    flt = design("lowpass", "butter", order)
    f = np.linspace(0.0, FS / 2 * 0.999, 300)
    mag = np.abs(flt.resp(f).y)
    assert np.all(np.diff(mag) <= 1e-12)
    # |H|² = 1 / (1 + (tan(πf/fs) / tan(πfc/fs))^(2N)): the digital Butterworth
    ratio = np.tan(np.pi * f / FS) / np.tan(np.pi * 2.0 / FS)
    assert np.allclose(mag**2, 1 / (1 + ratio ** (2 * order)), rtol=1e-9, atol=1e-14)


@pytest.mark.parametrize("fc", [0.01, 0.5, 3.0, 9.9])
@pytest.mark.parametrize("kind", ["lowpass", "highpass"])
def test_corner_anywhere_below_nyquist(kind, fc):
    flt = design(kind, "butter", 3, fc=fc)
    assert abs(abs(flt.resp([fc]).y[0]) ** 2 - 0.5) < 1e-8
    _, h = signal.sosfreqz(scipy_sos(kind, "butter", 3, fc=fc), worN=[fc / 2, fc], fs=FS)
    assert np.allclose(flt.resp([fc / 2, fc]).y, h, rtol=1e-8)


@pytest.mark.parametrize("order", [1, 4])
def test_bessel_equals_scipy(order):
    flt = lt.MIIR.lowpass(order=order, fc=2.0, fs=FS, type="bessel")
    _, h = signal.sosfreqz(signal.bessel(order, 2.0, fs=FS, output="sos"), worN=np.linspace(0, 10, 30), fs=FS)
    assert np.allclose(flt.resp(np.linspace(0, 10, 30)).y, h, rtol=1e-10, atol=1e-13)


@pytest.mark.parametrize("alias", [("butterworth", "butter"), ("chebyshev1", "cheby1"),
                                   ("chebyshev2", "cheby2"), ("elliptic", "ellip"), ("BUTTER", "butter")])
def test_type_aliases(alias):
    a = design("lowpass", alias[0], 3)
    b = design("lowpass", alias[1], 3)
    assert np.array_equal(a.sos, b.sos)


# -- filtering ---------------------------------------------------------------------------------

def _x(n=300, seed=0):
    return np.random.default_rng(seed).standard_normal(n) + 1.5


@pytest.mark.parametrize("ftype", TYPES)
@pytest.mark.parametrize("kind", list(KINDS))
@pytest.mark.parametrize("cut", [1, 137])
def test_chunked_equals_whole_every_family(kind, ftype, cut):
    flt = design(kind, ftype, 4)
    y = _x()
    whole = lt.TimeSeries(y, fs=FS).filter(flt)
    ref = signal.sosfilt(scipy_sos(kind, ftype, 4), y)
    assert np.allclose(whole.y, ref, rtol=1e-9, atol=1e-11)
    a = lt.TimeSeries(y[:cut], fs=FS).filter(flt)
    b = lt.TimeSeries(y[cut:], fs=FS).filter(flt, state=a.procinfo["state"])
    assert np.max(np.abs(np.concatenate([a.y, b.y]) - whole.y)) <= 1e-12 * np.max(np.abs(whole.y))
    assert np.allclose(b.procinfo["state"], whole.procinfo["state"], rtol=1e-12, atol=1e-14)
    assert whole.procinfo["state"].size == flt.state_size


@pytest.mark.parametrize("ftype", TYPES)
@pytest.mark.parametrize("kind", list(KINDS))
def test_steady_state_gives_no_transient(kind, ftype):
    flt = design(kind, ftype, 3)
    x = lt.TimeSeries(np.full(200, -3.25), fs=FS)
    dc = flt.resp([0.0]).y[0].real
    y = x.filter(flt, initial="steady")
    assert np.allclose(y.y, -3.25 * dc, rtol=1e-9, atol=1e-10)


@pytest.mark.parametrize("ntaps", [1, 2, 9, 127, 128, 201])
def test_fir_steady_state_and_chunks(ntaps):
    h = np.random.default_rng(ntaps).standard_normal(ntaps)
    flt = lt.MFIR(h, fs=FS)
    x = lt.TimeSeries(np.full(400, 2.0), fs=FS)
    assert np.allclose(x.filter(flt, initial="steady").y, 2.0 * h.sum(), rtol=1e-10, atol=1e-11)
    y = _x(400, ntaps)
    ref = np.convolve(y, h)[:400]
    whole = lt.TimeSeries(y, fs=FS).filter(flt)
    assert np.allclose(whole.y, ref, rtol=1e-11, atol=1e-11)
    for cut in (50, 399):
        a = lt.TimeSeries(y[:cut], fs=FS).filter(flt)
        b = lt.TimeSeries(y[cut:], fs=FS).filter(flt, state=a.procinfo["state"])
        assert np.allclose(np.concatenate([a.y, b.y]), ref, rtol=1e-11, atol=1e-11)
    assert np.allclose(lt.TimeSeries(y, fs=FS).fftfilt(flt).y, ref, rtol=1e-11, atol=1e-11)


@pytest.mark.parametrize("flt_name", ["iir_lp", "iir_bp", "fir_lp", "bank_series", "bank_parallel"])
def test_filtfilt_is_zero_phase_with_squared_magnitude(flt_name):
    fs = FS
    filters = {
        "iir_lp": lt.MIIR.lowpass(order=4, fc=3.0, fs=fs, type="ellip"),
        "iir_bp": lt.MIIR.bandpass(order=2, fc=(1.0, 5.0), fs=fs, type="cheby1"),
        "fir_lp": lt.MFIR.lowpass(ntaps=31, fc=3.0, fs=fs),
        "bank_series": lt.FilterBank([lt.MIIR.lowpass(order=2, fc=4.0, fs=fs),
                                      lt.MFIR([0.25, 0.5, 0.25], fs=fs)], mode="series"),
        "bank_parallel": lt.FilterBank([lt.MIIR.lowpass(order=2, fc=1.0, fs=fs),
                                        lt.MIIR.highpass(order=2, fc=6.0, fs=fs)], mode="parallel"),
    }
    flt = filters[flt_name]
    n = 1024
    x = np.zeros(n)
    x[n // 2] = 1.0
    y = lt.TimeSeries(x, fs=fs).filtfilt(flt).y
    # symmetric impulse response about the impulse: zero phase
    assert np.max(np.abs(y[1:] - y[1:][::-1])) < 1e-9
    # its spectrum (phase removed by the shift) is |H|²
    freqs = np.fft.rfftfreq(n, 1 / fs)
    spec = np.fft.rfft(y) * np.exp(2j * np.pi * freqs * (n // 2) / fs)
    assert np.allclose(spec, np.abs(flt.resp(freqs).y) ** 2, atol=1e-8)


@pytest.mark.parametrize("kind", list(KINDS))
def test_fftfilt_of_iir_equals_filter(kind):
    flt = design(kind, "butter", 3)
    x = np.zeros(600)
    x[:200] = _x(200, 3)
    ts = lt.TimeSeries(x, fs=FS)
    # the impulse response has decayed within the zero tail: FFT convolution = recursion
    assert np.allclose(ts.fftfilt(flt).y, ts.filter(flt).y, atol=1e-9)


@pytest.mark.parametrize("delay", [0.0, 0.05, 0.1234])
def test_fftfilt_of_model_applies_response_and_delay(delay):
    m = lt.PZModel(gain=2.0, poles=[(1.0, 2.0)], zeros=[3.0], delay=delay)
    fs, n, f0 = 20.0, 2000, 0.75
    t = np.arange(n) / fs
    y = lt.TimeSeries(np.sin(2 * np.pi * f0 * t), fs=fs).fftfilt(m).y
    h = m.resp([f0]).y[0]
    expect = abs(h) * np.sin(2 * np.pi * f0 * t + np.angle(h))
    assert np.max(np.abs(y[600:1400] - expect[600:1400])) < 2e-3


# -- from_model -------------------------------------------------------------------------------

MODELS = {
    "pair": lt.PZModel(gain=1.0, poles=[(0.8, 3.0)]),
    "mixed": lt.PZModel(gain=-2.0, poles=[0.1, (1.5, 0.9)], zeros=[0.5]),
    "splitq": lt.PZModel(gain=3.0, poles=[(0.5, 0.2)], zeros=[(2.0, 5.0)]),
    "rational": lt.Rational([1.0, 4.0], [1.0, 3.0, 25.0]),
    "parfrac": lt.ParFrac([2.0, complex(1, 1), complex(1, -1)], [-1.0, complex(-1, 6), complex(-1, -6)]),
}


@pytest.mark.parametrize("prewarp", [None, 0.1, 1.0, 4.0])
@pytest.mark.parametrize("which", list(MODELS))
def test_bilinear_warping_formula(which, prewarp):
    model = MODELS[which]
    fs = 10.0
    d = lt.MIIR.from_model(model, fs=fs, prewarp=prewarp)
    c = fs if prewarp is None else np.pi * prewarp / np.tan(np.pi * prewarp / fs)
    ff = np.linspace(0.0, 4.9, 80)
    fa = c / np.pi * np.tan(np.pi * ff / fs)
    assert np.allclose(d.resp(ff).y, model.resp(fa).y, rtol=1e-9, atol=1e-13)
    # independent bilinear transform by scipy
    z, p, k = model.zpk()
    fs_eff = c                                  # scipy: s = 2 fs_eff (z − 1)/(z + 1)
    zd, pd, kd = signal.bilinear_zpk(z, p, k, fs_eff)
    _, h = signal.freqz_zpk(zd, pd, kd, worN=ff, fs=fs)
    assert np.allclose(d.resp(ff).y, h, rtol=1e-9, atol=1e-13)
    if prewarp is not None:
        assert abs(d.resp([prewarp]).y[0] / model.resp([prewarp]).y[0] - 1) < 1e-11
        assert d.procinfo["prewarp"] == prewarp
    assert d.iunits == model.iunits and d.ounits == model.ounits


@pytest.mark.parametrize("nsamp", [1, 2, 3, 7])
def test_whole_sample_delay_becomes_z_minus_n(nsamp):
    fs = 10.0
    m = lt.PZModel(poles=[(1.0, 2.0)], delay=nsamp / fs)
    d = lt.MIIR.from_model(m, fs=fs)
    nod = lt.MIIR.from_model(lt.PZModel(poles=[(1.0, 2.0)]), fs=fs)
    x = lt.TimeSeries(_x(100, nsamp), fs=fs)
    y, y0 = x.filter(d).y, x.filter(nod).y
    assert np.allclose(y[nsamp:], y0[:-nsamp], rtol=1e-12, atol=1e-13)
    assert np.all(y[:nsamp] == 0)
    assert np.allclose(lt.MIIR.from_model(m, fs=fs, ignore_delay=True).sos, nod.sos)


@pytest.mark.parametrize("which", ["pair", "mixed", "rational", "parfrac"])
def test_fit_method_maps_poles_exactly(which):
    model = MODELS[which]
    fs = 20.0
    d = lt.MIIR.from_model(model, fs=fs, method="fit")
    f = np.linspace(0.0, 2.0, 100)
    assert np.max(np.abs(d.resp(f).y / model.resp(f).y - 1)) < 2e-3
    zp = d.zpk()[1]
    zp = np.sort_complex(zp[np.abs(zp) > 1e-9])
    assert np.allclose(zp, np.sort_complex(np.exp(model.zpk()[1] / fs)), rtol=1e-9)


# -- MFIR designs -----------------------------------------------------------------------------

FIR_KINDS = {"lowpass": (True, 2.0), "highpass": (False, 2.0), "bandpass": (False, (1.5, 4.0)),
             "bandreject": (True, (1.5, 4.0))}


@pytest.mark.parametrize("window", ["hamming", "hann", "blackman", ("kaiser", 6.0), "boxcar"])
@pytest.mark.parametrize("ntaps", [11, 31, 63])
@pytest.mark.parametrize("kind", list(FIR_KINDS))
def test_fir_designs_equal_firwin(kind, ntaps, window):
    pz, fc = FIR_KINDS[kind]
    flt = getattr(lt.MFIR, kind)(ntaps=ntaps, fc=fc, fs=FS, window=window, gain=0.5)
    ref = signal.firwin(ntaps, fc, window=window, pass_zero=pz, fs=FS)
    assert np.allclose(flt.h, 0.5 * ref, rtol=1e-13, atol=1e-16)
    assert np.allclose(flt.h, flt.h[::-1], atol=1e-15)       # linear phase
    f = np.linspace(0, FS / 2, 33)
    _, h = signal.freqz(0.5 * ref, worN=f, fs=FS)
    assert np.allclose(flt.resp(f).y, h, rtol=1e-10, atol=1e-13)
    assert flt.ntaps == ntaps and flt.state_size == ntaps - 1


@pytest.mark.parametrize("kind", list(FIR_KINDS))
def test_fir_passband_gain_and_6db_corner(kind):
    _, fc = FIR_KINDS[kind]
    flt = getattr(lt.MFIR, kind)(ntaps=201, fc=fc, fs=FS, window="blackman")
    for c in np.atleast_1d(fc):
        assert abs(abs(flt.resp([c]).y[0]) - 0.5) < 1e-2      # window method: −6 dB at the corner
    passf = {"lowpass": 0.5, "highpass": 8.0, "bandpass": 2.75, "bandreject": 0.5}[kind]
    stopf = {"lowpass": 8.0, "highpass": 0.5, "bandpass": 8.0, "bandreject": 2.75}[kind]
    assert abs(abs(flt.resp([passf]).y[0]) - 1) < 1e-3
    assert abs(flt.resp([stopf]).y[0]) < 1e-3


# -- filter banks -----------------------------------------------------------------------------

@pytest.mark.parametrize("mode", ["series", "parallel"])
@pytest.mark.parametrize("nested", [False, True])
def test_filterbank_chunks_steady_and_response(mode, nested):
    a = lt.MIIR.lowpass(order=3, fc=2.0, fs=FS, type="cheby1")
    b = lt.MFIR.lowpass(ntaps=15, fc=5.0, fs=FS)
    c = lt.MIIR.bandreject(order=1, fc=(3.0, 4.0), fs=FS)
    members = [lt.FilterBank([a, b], mode="series"), c] if nested else [a, b, c]
    bank = lt.FilterBank(members, mode=mode)
    f = np.linspace(0, FS / 2, 21)
    hs = [m.resp(f).y for m in members]
    expect = np.prod(hs, axis=0) if mode == "series" else np.sum(hs, axis=0)
    assert np.allclose(bank.resp(f).y, expect, rtol=1e-13, atol=1e-15)
    y = _x(300, 7)
    whole = lt.TimeSeries(y, fs=FS).filter(bank)
    if mode == "series":
        ref = y
        for m in members:
            ref = lt.TimeSeries(ref, fs=FS).filter(m).y
    else:
        ref = sum(lt.TimeSeries(y, fs=FS).filter(m).y for m in members)
    assert np.allclose(whole.y, ref, rtol=1e-12, atol=1e-12)
    p = lt.TimeSeries(y[:100], fs=FS).filter(bank)
    q = lt.TimeSeries(y[100:], fs=FS).filter(bank, state=p.procinfo["state"])
    assert np.allclose(np.concatenate([p.y, q.y]), whole.y, rtol=1e-12, atol=1e-12)
    const = lt.TimeSeries(np.full(200, 1.25), fs=FS).filter(bank, initial="steady")
    assert np.allclose(const.y, 1.25 * bank.resp([0.0]).y[0].real, rtol=1e-10, atol=1e-12)


def test_filterbank_units_chain():
    a = lt.MIIR.lowpass(order=1, fc=1.0, fs=FS, iunits="V", ounits="A")
    b = lt.MFIR([1.0, 1.0], fs=FS, iunits="A", ounits="N")
    c = lt.MIIR.highpass(order=1, fc=1.0, fs=FS, iunits="N", ounits="m")
    s = lt.FilterBank([a, b, c], mode="series")
    assert s.iunits == lt.parse_unit("V") and s.ounits == lt.parse_unit("m")
    y = lt.TimeSeries(_x(20), fs=FS, yunits="V").filter(s)
    assert y.yunits == lt.parse_unit("m")
    assert lt.TimeSeries(_x(20), fs=FS, yunits="V").filtfilt(s).yunits == lt.parse_unit("m2 / V")
    with pytest.raises(UnitsError, match=r"filters\[0\] ounits \[A\] != filters\[1\] iunits \[N\]"):
        lt.FilterBank([a, c], mode="series")
    with pytest.raises(UnitsError, match=r"parallel: filters\[1\] units"):
        lt.FilterBank([a, b], mode="parallel")


# -- bad input --------------------------------------------------------------------------------

BAD_COMMON = [
    ({"fs": 0.0}, r"fs=0.0 must be a positive finite sampling frequency"),
    ({"fs": -5.0}, r"fs=-5.0 must be a positive"),
    ({"fs": np.nan}, r"fs=nan must be a positive"),
    ({"fs": "fast"}, r"fs='fast' must be a number"),
]


@pytest.mark.parametrize("kind", list(KINDS))
@pytest.mark.parametrize("bad, match", [
    *BAD_COMMON,
    ({"order": 0}, r"order=0 must be an integer >= 1"),
    ({"order": -2}, r"order=-2 must be an integer >= 1"),
    ({"order": 2.5}, r"order=2.5 must be an integer"),
    ({"order": True}, r"order=True must be an integer"),
    ({"order": 201}, r"order=201 is too high"),
    ({"type": "chebby"}, r"type='chebby' must be one of"),
    ({"gain": np.inf}, r"gain=inf must be finite"),
])
def test_bad_iir_design(kind, bad, match):
    kw = {"order": 2, "fc": KINDS[kind][1], "fs": FS}
    kw.update(bad)
    with pytest.raises(ParameterError, match=match):
        getattr(lt.MIIR, kind)(**kw)


@pytest.mark.parametrize("ctor", ["MIIR", "MFIR"])
@pytest.mark.parametrize("kind, fc, match", [
    ("lowpass", 10.0, r"fc=10.0: corner frequency 10 Hz must be below the Nyquist frequency fs/2=10 Hz"),
    ("highpass", 12.0, r"corner frequency 12 Hz must be below the Nyquist"),
    ("lowpass", 0.0, r"fc=0.0: corner frequencies must be > 0 Hz"),
    ("highpass", -1.0, r"fc=-1.0: corner frequencies must be > 0"),
    ("lowpass", np.nan, r"fc=nan: corner frequencies must be > 0"),
    ("lowpass", (1.0, 2.0), r"give one corner frequency"),
    ("bandpass", 1.0, r"fc=1.0: give two corner frequencies"),
    ("bandpass", (3.0, 1.0), r"need f1 < f2"),
    ("bandreject", (2.0, 2.0), r"need f1 < f2"),
    ("bandpass", (1.0, 10.0), r"corner frequency 10 Hz must be below the Nyquist"),
    ("bandreject", (0.0, 3.0), r"corner frequencies must be > 0"),
])
def test_bad_corners_every_constructor(ctor, kind, fc, match):
    size = {"order": 2} if ctor == "MIIR" else {"ntaps": 21}
    with pytest.raises(ParameterError, match=match):
        getattr(getattr(lt, ctor), kind)(fc=fc, fs=FS, **size)


@pytest.mark.parametrize("ftype, kw, match", [
    ("cheby1", {"ripple": 0.0}, r"ripple=0.0 \(dB\) must be > 0"),
    ("ellip", {"ripple": -1.0}, r"ripple=-1.0"),
    ("cheby2", {"attenuation": 0.0}, r"attenuation=0.0 \(dB\) must be > 0"),
    ("ellip", {"attenuation": np.nan}, r"attenuation=nan"),
])
def test_bad_ripple_attenuation(ftype, kw, match):
    with pytest.raises(ParameterError, match=match):
        lt.MIIR.lowpass(order=2, fc=1.0, fs=FS, type=ftype, **kw)


@pytest.mark.parametrize("kind", list(FIR_KINDS))
@pytest.mark.parametrize("bad, match", [
    *BAD_COMMON,
    ({"ntaps": 0}, r"ntaps=0 must be an integer >= 1"),
    ({"ntaps": 3.0}, r"ntaps=3.0 must be an integer"),
    ({"ntaps": 2**23}, r"is too large"),
    ({"window": "nosuch"}, r"window='nosuch' is not a known window"),
])
def test_bad_fir_design(kind, bad, match):
    kw = {"ntaps": 21, "fc": FIR_KINDS[kind][1], "fs": FS}
    kw.update(bad)
    with pytest.raises(ParameterError, match=match):
        getattr(lt.MFIR, kind)(**kw)


@pytest.mark.parametrize("call, match", [
    (lambda: lt.MIIR(fs=FS), "give sos, or b"),
    (lambda: lt.MIIR(sos=[[1, 0, 0, 1, 0, 0]], b=[1.0], fs=FS), "not both"),
    (lambda: lt.MIIR(sos=[[1, 0, 0, 1, 0]], fs=FS), r"shape \(n, 6\)"),
    (lambda: lt.MIIR(sos=[[1, 0, np.inf, 1, 0, 0]], fs=FS), "non-finite"),
    (lambda: lt.MIIR(b=[1.0], a=[0.0, 1.0], fs=FS), r"a\[0\]=0.0 must be non-zero"),
    (lambda: lt.MIIR(b=[1.0], fs=0.0), "fs=0.0"),
    (lambda: lt.MFIR([], fs=FS), "non-empty"),
    (lambda: lt.MFIR([1.0, np.nan], fs=FS), "non-finite tap"),
    (lambda: lt.MFIR([1.0], fs=-1.0), "fs=-1.0"),
    (lambda: lt.MFIR.bandreject(ntaps=20, fc=(1.0, 2.0), fs=FS), r"ntaps=20: a bandreject FIR needs an odd"),
    (lambda: lt.FilterBank([], mode="series"), "at least one filter"),
    (lambda: lt.FilterBank([lt.PZModel(poles=[1.0])]), r"filters\[0\] is a PZModel"),
    (lambda: lt.MIIR.from_model(lt.MFIR([1.0], fs=FS), fs=FS), "model must be a PZModel"),
    (lambda: lt.MIIR.from_model(lt.PZModel(poles=[1.0]), fs=np.inf), "fs=inf"),
    (lambda: lt.MIIR.from_model(lt.PZModel(poles=[1.0]), fs=FS, prewarp=0.0), "prewarp=0.0 must be between"),
    (lambda: lt.MIIR.from_model(lt.PZModel(poles=[1.0]), fs=FS, prewarp=10.0), "prewarp=10.0"),
    (lambda: lt.MIIR.from_model(lt.PZModel(poles=[1.0], delay=-0.1), fs=FS),
     r"delay=-0.1 s is negative \(non-causal\)"),
    (lambda: lt.MIIR.from_model(lt.PZModel(poles=[1.0], delay=0.01), fs=FS),
     r"delay=0.01 s is not a whole number of samples at fs=20 Hz"),
    (lambda: lt.TimeSeries(np.ones(5), fs=FS).filter(lt.PZModel(poles=[1.0], delay=-0.05)), "negative"),
    (lambda: lt.MIIR.from_model(lt.PZModel(poles=[1.0], delay=-0.1), fs=FS, method="fit"), "negative"),
    (lambda: lt.MIIR.from_model(lt.PZModel(poles=[1.0]), fs=FS, method="fit", fmax=0.0), "fmax=0.0"),
    (lambda: lt.MFIR.from_model(lt.PZModel(poles=[1.0]), fs=FS, ntaps=0), "ntaps=0"),
    (lambda: lt.MFIR.from_model(lt.PZModel(zeros=[1.0]), fs=FS, ntaps=10), "improper"),
    (lambda: lt.MFIR.from_model(lt.PZModel(poles=[1.0], delay=-0.2), fs=FS, ntaps=10),
     r"delay=-0.2 s is negative \(non-causal\)"),
    (lambda: lt.MFIR.from_response(lt.PZModel(poles=[1.0]), ntaps=11, fs=FS), "FrequencySeries"),
    (lambda: lt.MFIR.from_response(lt.FrequencySeries([1.0, 1.0], f=[0.0, 1.0]), ntaps=10, fs=FS),
     "even-length"),
])
def test_bad_filter_constructors(call, match):
    with pytest.raises(ParameterError, match=match):
        call()


@pytest.mark.parametrize("op", ["filter", "filtfilt", "fftfilt"])
def test_bad_filter_application(op):
    x = lt.TimeSeries(_x(50), fs=FS)
    with pytest.raises(ParameterError, match=rf"{op}: the filter .* is designed for fs=10.0 Hz but the data"):
        getattr(x, op)(lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0))
    with pytest.raises(ParameterError, match=rf"{op}: f must be an MIIR, MFIR, FilterBank or model, got str"):
        getattr(x, op)("lowpass")


def test_bad_state_and_padlen():
    x = lt.TimeSeries(_x(50), fs=FS)
    flt = lt.MIIR.lowpass(order=4, fc=1.0, fs=FS)
    with pytest.raises(ParameterError, match="state has 3 values but the filter needs 4"):
        x.filter(flt, state=[0.0, 0.0, 0.0])
    with pytest.raises(ParameterError, match="must be a numeric array"):
        x.filter(flt, state=["a"] * 4)
    with pytest.raises(ParameterError, match="padlen=-1 must be an integer >= 0"):
        x.filtfilt(flt, padlen=-1)


# -- history ---------------------------------------------------------------------------------

def _objects():
    m = lt.PZModel(gain=2.0, poles=[(1.0, 2.0), 0.3], zeros=[0.5], iunits="V", ounits="m", name="m")
    x = lt.TimeSeries.randn(fs=FS, nsecs=5.0, seed=3, yunits="V")
    iir = lt.MIIR.bandpass(order=2, fc=(1.0, 3.0), fs=FS, type="cheby2", iunits="V", ounits="V")
    objs = {f"{k}-{t}": design(k, t, 3) for k in KINDS for t in TYPES}
    objs.update({
        f"fir-{k}": getattr(lt.MFIR, k)(ntaps=21, fc=FIR_KINDS[k][1], fs=FS) for k in FIR_KINDS})
    objs.update({
        "sos": lt.MIIR(sos=[[1.0, 0.2, 0.0, 1.0, -0.3, 0.1]], fs=FS),
        "ba": lt.MIIR(b=[0.2, 0.3, 0.1, 0.05], a=[1.0, -0.4, 0.1, 0.02], fs=FS),
        "taps": lt.MFIR([0.1, 0.8, 0.1], fs=FS, iunits="V", ounits="m"),
        "from_model": lt.MIIR.from_model(m, fs=FS, prewarp=1.0),
        "from_model_fit": lt.MIIR.from_model(m, fs=FS, method="fit"),
        "fir_from_model": lt.MFIR.from_model(m, fs=FS, ntaps=64),
        "fir_from_response": lt.MFIR.from_response(m.resp(np.linspace(0, 10, 50)), ntaps=31, fs=FS),
        "bank": lt.FilterBank([iir, lt.MFIR([0.5, 0.5], fs=FS, iunits="V", ounits="V")], mode="series"),
        "filtered": x.filter(iir, initial="steady"),
        "filtered_model": x.filter(m, method="fit"),
        "filtfilt": x.filtfilt(iir),
        "fftfilt": x.fftfilt(m),
        "resp": iir.resp(nf=10),
    })
    return objs


@pytest.mark.parametrize("which", list(_objects()))
def test_filter_objects_rebuild_script_save_load(which, tmp_path):
    obj = _objects()[which]
    assert_rebuilds(obj)
    assert_script_replays(obj)
    obj.save(tmp_path / "o.lt")
    back = lt.load(tmp_path / "o.lt")
    assert back.equals(obj) and not back.differences(obj)


@pytest.mark.parametrize("op", ["filter", "filtfilt", "fftfilt"])
@pytest.mark.parametrize("which", ["miir", "mfir", "bank", "model"])
def test_empty_series_gives_empty_result(op, which):
    flt = {"miir": lt.MIIR.lowpass(order=2, fc=1.0, fs=FS, iunits="V", ounits="m"),
           "mfir": lt.MFIR([0.5, 0.5], fs=FS, iunits="V", ounits="m"),
           "bank": lt.FilterBank([lt.MIIR.lowpass(order=2, fc=1.0, fs=FS),
                                  lt.MFIR([0.5, 0.5], fs=FS)], mode="series"),
           "model": lt.PZModel(poles=[1.0], iunits="V", ounits="m")}[which]
    y = getattr(lt.TimeSeries(np.zeros(0), fs=FS, yunits="V"), op)(flt)
    assert y.y.shape == (0,) and y.y.dtype.kind == "f"
    power = 2 if op == "filtfilt" else 1
    assert y.yunits == lt.parse_unit("V") * (flt.ounits / flt.iunits) ** power


@pytest.mark.parametrize("model", [lt.PZModel(poles=[0.0, 1.0]), lt.PZModel(poles=[0.0]),
                                   lt.PZModel(gain=2.0, poles=[0.0, (0.5, 3.0)], zeros=[0.2], delay=0.0123)],
                         ids=["integrator+pole", "integrator", "integrator+pair+delay"])
def test_fit_method_with_a_pole_at_the_origin(model):
    # the fit grid used to include DC, where an integrator's response is infinite (LinAlgError)
    d = lt.MIIR.from_model(model, fs=10.0, method="fit")
    f = np.logspace(-3, np.log10(0.5), 40)
    assert np.max(np.abs(d.resp(f).y / model.resp(f).y - 1)) < 1e-3
    assert np.isfinite(d.procinfo["max_relative_error"]) and d.procinfo["max_relative_error"] < 2e-3
    assert np.any(np.isclose(d.zpk()[1], 1.0, atol=1e-12))     # s = 0 maps to z = 1 exactly


# -- impulse invariance and frequency sampling -------------------------------------------------

@pytest.mark.parametrize("f0", [0.3, 1.0, 2.5])
@pytest.mark.parametrize("q", [0.7, 3.0, 20.0])
@pytest.mark.parametrize("delay", [0.0, 0.2, 0.137])
def test_mfir_from_model_pair_impulse_response(f0, q, delay):
    fs, n = 20.0, 256
    m = lt.PZModel(gain=1.0, poles=[(f0, q)], delay=delay)
    h = lt.MFIR.from_model(m, fs=fs, ntaps=n).h
    w0 = 2 * np.pi * f0
    sig, wd = w0 / (2 * q), w0 * np.sqrt(1 - 1 / (4 * q * q))
    t = np.arange(n) / fs - delay
    ref = np.where(t > 0, w0**2 / wd * np.exp(-sig * t) * np.sin(wd * np.clip(t, 0, None)), 0.0) / fs
    assert np.allclose(h, ref, rtol=1e-10, atol=1e-14)


@pytest.mark.parametrize("fp, fz", [(1.0, 3.0), (2.0, 0.5)])
def test_mfir_from_model_direct_term_is_an_impulse(fp, fz):
    fs = 20.0
    m = lt.PZModel(gain=1.0, poles=[fp], zeros=[fz])
    h = lt.MFIR.from_model(m, fs=fs, ntaps=50).h
    wp, wz = 2 * np.pi * fp, 2 * np.pi * fz
    d, r = wp / wz, wp / wz * (wz - wp)        # H = d + r / (s + wp)
    t = np.arange(50) / fs
    ref = r * np.exp(-wp * t) / fs
    ref[0] = 0.5 * ref[0] + d
    assert np.allclose(h, ref, rtol=1e-11, atol=1e-14)


@pytest.mark.parametrize("ntaps", [15, 51])
@pytest.mark.parametrize("window", ["hamming", "hann", ("kaiser", 5.0)])
def test_mfir_from_real_response_equals_firwin2(ntaps, window):
    f = np.array([0.0, 1.0, 2.0, 3.5, 10.0])
    g = np.array([1.0, 1.0, 0.5, 0.0, 0.0])
    flt = lt.MFIR.from_response(lt.FrequencySeries(g, f=f), ntaps=ntaps, fs=FS, window=window)
    ref = signal.firwin2(ntaps, f, g, fs=FS, window=window)
    assert np.allclose(flt.h, ref, rtol=1e-12, atol=1e-15)


def test_miir_sections_are_normalised_to_a0():
    raw = [[2.0, 1.0, 0.5, 2.0, -1.0, 0.25], [3.0, 0.0, 0.0, 1.5, 0.3, 0.0]]
    flt = lt.MIIR(sos=raw, fs=FS)
    assert np.allclose(flt.sos[:, 3], 1.0)
    f = np.linspace(0, FS / 2, 17)
    h = np.ones(f.size, dtype=complex)
    x = _x(100)
    ref = x
    for row in raw:                         # lfilter divides by a0 itself
        h *= signal.freqz(row[:3], row[3:], worN=f, fs=FS)[1]
        ref = signal.lfilter(row[:3], row[3:], ref)
    assert np.allclose(flt.resp(f).y, h, rtol=1e-13)
    assert np.allclose(lt.TimeSeries(x, fs=FS).filter(flt).y, ref, rtol=1e-12)


@pytest.mark.parametrize("b, a", [([1.0, 2.0, 3.0, 4.0, 5.0], [1.0]), ([1.0], [1.0, -0.5, 0.1, 0.01, 0.001]),
                                  ([0.2, 0.1], [2.0, -0.4]), ([1.0, -1.0, 0.5, 0.3], [1.0, 0.2, 0.1, -0.05])])
def test_miir_from_b_a_equals_lfilter(b, a):
    flt = lt.MIIR(b=b, a=a, fs=FS)
    x = _x(120, 4)
    assert np.allclose(lt.TimeSeries(x, fs=FS).filter(flt).y, signal.lfilter(b, a, x), rtol=1e-10, atol=1e-12)
    f = np.linspace(0, FS / 2, 11)
    _, h = signal.freqz(b, a, worN=f, fs=FS)
    assert np.allclose(flt.resp(f).y, h, rtol=1e-10, atol=1e-12)
    assert np.allclose(flt.b, np.asarray(b) / a[0], rtol=1e-9, atol=1e-14)
    assert np.allclose(flt.a, np.asarray(a) / a[0], rtol=1e-9, atol=1e-14)


@settings(max_examples=25, deadline=None)
@given(st.sampled_from(list(KINDS)), st.sampled_from(TYPES), st.integers(1, 6), st.integers(1, 199),
       st.sampled_from(["zero", "steady"]))
def test_split_anywhere_every_family(kind, ftype, order, cut, initial):
    flt = design(kind, ftype, order)
    y = np.random.default_rng(cut).standard_normal(200) - 0.7
    whole = lt.TimeSeries(y, fs=FS).filter(flt, initial=initial)
    a = lt.TimeSeries(y[:cut], fs=FS).filter(flt, initial=initial)
    b = lt.TimeSeries(y[cut:], fs=FS).filter(flt, state=a.procinfo["state"])
    assert np.max(np.abs(np.concatenate([a.y, b.y]) - whole.y)) <= 1e-11 * max(1.0, np.max(np.abs(whole.y)))
