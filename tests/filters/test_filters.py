"""Digital filters: designs against scipy and analytic values, discretisation, application."""

import numpy as np
import pytest
from scipy import signal

import pyltpda as lt
from _stats import K_SIGMA, welch_bin_correlation, welch_rel_var
from pyltpda.errors import ParameterError, UnitsError, XAxisError
from pyltpda.testing import assert_rebuilds, assert_script_replays


def direct_form_iir(b, a, x):
    """Reference: the difference equation a[0] y[n] = Σ b x[n-k] − Σ_{k>0} a[k] y[n-k]."""
    y = np.zeros(len(x))
    for n in range(len(x)):
        acc = sum(b[k] * x[n - k] for k in range(len(b)) if n - k >= 0)
        acc -= sum(a[k] * y[n - k] for k in range(1, len(a)) if n - k >= 0)
        y[n] = acc / a[0]
    return y


def test_butterworth_lowpass_reference_case():
    f = lt.MIIR.lowpass(order=4, fc=1.0, fs=10.0)
    r = f.resp([1.0])
    assert abs(20 * np.log10(abs(r.y[0])) + 3.0103) < 1e-4
    assert abs(abs(r.y[0]) - 1 / np.sqrt(2)) < 1e-12
    sos = signal.butter(4, 1.0, fs=10.0, output="sos")
    freqs = np.linspace(0, 5, 101)
    _, h = signal.sosfreqz(sos, worN=freqs, fs=10.0)
    assert np.allclose(f.resp(freqs).y, h, rtol=1e-12, atol=1e-15)
    b, a = signal.butter(4, 1.0, fs=10.0)
    assert np.allclose(f.b, b, rtol=1e-10) and np.allclose(f.a, a, rtol=1e-10)
    assert f.order == 4 and f.fs == 10.0


@pytest.mark.parametrize("kind, btype, fc", [("lowpass", "lowpass", 1.0), ("highpass", "highpass", 1.0),
                                             ("bandpass", "bandpass", (1.0, 2.0)),
                                             ("bandreject", "bandstop", (1.0, 2.0))])
@pytest.mark.parametrize("ftype", ["butter", "cheby1", "cheby2", "ellip"])
def test_designs_equal_scipy(kind, btype, fc, ftype):
    flt = getattr(lt.MIIR, kind)(order=3, fc=fc, fs=20.0, type=ftype, ripple=1.0, attenuation=40.0,
                                 gain=2.0)
    kw = {"rp": 1.0} if ftype in ("cheby1", "ellip") else {}
    if ftype in ("cheby2", "ellip"):
        kw["rs"] = 40.0
    sos = signal.iirfilter(3, fc, btype=btype, ftype=ftype, fs=20.0, output="sos", **kw)
    freqs = np.linspace(0, 10, 57)
    _, h = signal.sosfreqz(sos, worN=freqs, fs=20.0)
    assert np.allclose(flt.resp(freqs).y, 2 * h, rtol=1e-10, atol=1e-13)


@pytest.mark.parametrize("call, match", [
    (lambda: lt.MIIR.lowpass(order=2, fc=5.0, fs=10.0), r"fc=5.0: corner frequency 5 Hz must be below"),
    (lambda: lt.MIIR.lowpass(order=2, fc=7.0, fs=10.0), "Nyquist"),
    (lambda: lt.MIIR.highpass(order=0, fc=1.0, fs=10.0), r"order=0 must be an integer >= 1"),
    (lambda: lt.MIIR.bandpass(order=2, fc=(2.0, 1.0), fs=10.0), "f1 < f2"),
    (lambda: lt.MIIR.bandpass(order=2, fc=1.0, fs=10.0), "two corner"),
    (lambda: lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0, type="chebby"), "type="),
    (lambda: lt.MIIR.lowpass(order=2, fc=1.0, fs=-1.0), "fs=-1.0"),
    (lambda: lt.MFIR.lowpass(ntaps=0, fc=1.0, fs=10.0), "ntaps=0"),
    (lambda: lt.MFIR.highpass(ntaps=20, fc=1.0, fs=10.0), "odd number of taps"),
    (lambda: lt.MFIR.lowpass(ntaps=21, fc=5.0, fs=10.0), "Nyquist"),
    (lambda: lt.MFIR.lowpass(ntaps=21, fc=1.0, fs=10.0, window="nosuch"), "window="),
    (lambda: lt.MIIR(sos=[[1, 0, 0, 0, 0, 0]], fs=1.0), "a0"),
    (lambda: lt.MIIR(b=[np.nan], fs=1.0), "finite"),
    (lambda: lt.MIIR.from_model(lt.PZModel(zeros=[1.0]), fs=10.0), "improper"),
    (lambda: lt.MIIR.from_model(lt.PZModel(poles=[1.0]), fs=10.0, prewarp=6.0), "prewarp=6.0"),
    (lambda: lt.MIIR.from_model(lt.PZModel(poles=[1.0], delay=0.123), fs=10.0), "whole number"),
])
def test_bad_designs(call, match):
    with pytest.raises(ParameterError, match=match):
        call()


def test_from_model_bilinear_with_prewarp():
    m = lt.PZModel(gain=1.0, poles=[(3.0, 0.8)])
    fs, fw = 10.0, 0.5
    d = lt.MIIR.from_model(m, fs=fs, prewarp=fw)
    f = np.linspace(0.0, 0.1 * fs / 2, 200)
    rel = np.abs(d.resp(f).y / m.resp(f).y - 1)
    assert np.max(rel) < 1e-3
    assert abs(d.resp([fw]).y[0] / m.resp([fw]).y[0] - 1) < 1e-12
    # the bilinear transform is exact up to the frequency warping f_a = (c/π) tan(π f/fs)
    for model in (m, lt.PZModel(gain=3.0, poles=[0.01, (0.3, 20.0)], zeros=[0.1]),
                  lt.PZModel(poles=[(1.0, 5.0), 0.5], zeros=[(2.0, 3.0)]).to_rational()):
        for pw in (None, 0.2, 2.0):
            dig = lt.MIIR.from_model(model, fs=fs, prewarp=pw)
            c = fs if pw is None else np.pi * pw / np.tan(np.pi * pw / fs)
            ff = np.linspace(0.001, 4.5, 300)
            fa = c / np.pi * np.tan(np.pi * ff / fs)
            assert np.allclose(dig.resp(ff).y, model.resp(fa).y, rtol=1e-9)
    # a delay of whole samples becomes z^-n
    md = lt.PZModel(poles=[1.0], delay=0.3)
    dd = lt.MIIR.from_model(md, fs=10.0)
    nod = lt.MIIR.from_model(lt.PZModel(poles=[1.0]), fs=10.0)
    ff = np.array([0.1, 1.0])
    assert np.allclose(dd.resp(ff).y, nod.resp(ff).y * np.exp(-2j * np.pi * ff * 0.3), rtol=1e-12)


def test_miir_from_b_a_and_direct_form_reference():
    b, a = [0.2, 0.3, -0.1, 0.05], [1.0, -0.5, 0.2, -0.1]
    flt = lt.MIIR(b=b, a=a, fs=1.0)
    x = np.random.default_rng(0).standard_normal(300)
    ts = lt.TimeSeries(x, fs=1.0)
    assert np.allclose(ts.filter(flt).y, direct_form_iir(b, a, x), rtol=1e-11, atol=1e-13)
    assert np.allclose(flt.b, b) and np.allclose(flt.a, a)


def _filters():
    fs = 10.0
    iir = lt.MIIR.lowpass(order=5, fc=1.0, fs=fs)
    fir = lt.MFIR.bandpass(ntaps=41, fc=(0.5, 2.0), fs=fs)
    return {
        "miir": iir, "mfir": fir,
        "series": lt.FilterBank([iir, fir], mode="series"),
        "parallel": lt.FilterBank([iir, lt.MIIR.highpass(order=2, fc=3.0, fs=fs)], mode="parallel"),
        "model": lt.PZModel(gain=2.0, poles=[(1.0, 3.0), 0.3], zeros=[0.5]),
    }


@pytest.mark.parametrize("which", ["miir", "mfir", "series", "parallel", "model"])
def test_chunked_filtering_equals_whole(which):
    flt = _filters()[which]
    x = lt.TimeSeries.randn(fs=10.0, nsecs=200.0, seed=4, yunits="m")
    whole = x.filter(flt)
    y = x.y
    first = lt.TimeSeries(y[:777], fs=10.0, yunits="m").filter(flt)
    second = lt.TimeSeries(y[777:], fs=10.0, yunits="m").filter(flt, state=first.procinfo["state"])
    joined = np.concatenate([first.y, second.y])
    assert np.max(np.abs(joined - whole.y)) <= 1e-12 * np.max(np.abs(whole.y))
    assert np.allclose(second.procinfo["state"], whole.procinfo["state"], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("which", ["miir", "series", "parallel", "model"])
def test_steady_initial_state_has_no_transient(which):
    flt = _filters()[which]
    x = lt.TimeSeries(np.full(300, 2.5), fs=10.0)
    dc = flt.resp([0.0]).y[0].real
    y = x.filter(flt, initial="steady")
    assert np.allclose(y.y, 2.5 * dc, rtol=1e-10, atol=1e-12)
    y0 = x.filter(flt)
    assert abs(y0.y[0] - 2.5 * dc) > 1e-3


def test_filtfilt_zero_phase_and_fftfilt():
    f0 = 0.4
    x = lt.TimeSeries.sine(fs=10.0, nsecs=200.0, f=f0)
    for flt in (lt.MIIR.lowpass(order=4, fc=1.0, fs=10.0), lt.MFIR.lowpass(ntaps=30, fc=1.0, fs=10.0),
                lt.FilterBank([lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0),
                               lt.MIIR.lowpass(order=2, fc=2.0, fs=10.0)], mode="parallel")):
        y = x.filtfilt(flt)
        mid = slice(300, -300)
        t = x.t[mid]
        # project onto sin/cos: the phase of the output sine relative to the input
        c = np.sum(y.y[mid] * np.cos(2 * np.pi * f0 * t))
        s = np.sum(y.y[mid] * np.sin(2 * np.pi * f0 * t))
        assert abs(np.arctan2(c, s)) < 1e-6, repr(flt)
        assert abs(np.hypot(c, s) / np.sum(np.sin(2 * np.pi * f0 * t) ** 2)
                   - abs(flt.resp([f0]).y[0]) ** 2) < 1e-4
    fir = lt.MFIR.lowpass(ntaps=41, fc=1.0, fs=10.0)
    noise = lt.TimeSeries.randn(fs=10.0, nsecs=100.0, seed=9)
    assert np.allclose(noise.fftfilt(fir).y, noise.filter(fir).y, rtol=0, atol=1e-12)
    # a model by FFT: the steady-state sine is scaled by H(f0)
    m = lt.PZModel(gain=1.0, poles=[(1.0, 2.0)], delay=0.25)
    y = x.fftfilt(m)
    h = m.resp([f0]).y[0]
    expect = np.abs(h) * np.sin(2 * np.pi * f0 * x.t + np.angle(h))
    assert np.max(np.abs(y.y[500:1500] - expect[500:1500])) < 1e-3
    iir = lt.MIIR.lowpass(order=4, fc=1.0, fs=10.0)
    assert np.allclose(noise.fftfilt(iir).y, noise.filter(iir).y, atol=1e-10)


def test_units_and_fs_checks():
    x = lt.TimeSeries.randn(fs=10.0, nsecs=10.0, seed=1, yunits="V")
    flt = lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0, iunits="V", ounits="m")
    assert x.filter(flt).yunits == lt.parse_unit("m")
    assert x.filtfilt(flt).yunits == lt.parse_unit("m^2 V^-1")
    with pytest.raises(ParameterError, match=r"designed for fs=20.0 Hz but the data .* has fs=10.0 Hz"):
        x.filter(lt.MIIR.lowpass(order=2, fc=1.0, fs=20.0))
    with pytest.raises(ParameterError, match="state has 3 values but the filter needs 2"):
        x.filter(flt, state=np.zeros(3))
    with pytest.raises(ParameterError, match="initial="):
        x.filter(flt, initial="warm")
    uneven = lt.TimeSeries([1.0, 2.0, 3.0], x=[0.0, 1.0, 3.0])
    with pytest.raises(XAxisError, match="unevenly"):
        uneven.filter(flt)
    with pytest.raises(ParameterError, match="fs"):
        lt.FilterBank([flt, lt.MIIR.lowpass(order=2, fc=1.0, fs=20.0)])
    with pytest.raises(UnitsError, match="series"):
        lt.FilterBank([flt, flt], mode="series")
    with pytest.raises(ParameterError, match="mode="):
        lt.FilterBank([flt], mode="cascade")


def test_mfir_designs():
    f = lt.MFIR.lowpass(ntaps=51, fc=1.0, fs=10.0, window=("kaiser", 8.0))
    assert np.allclose(f.h, signal.firwin(51, 1.0, window=("kaiser", 8.0), fs=10.0), rtol=1e-14)
    assert abs(abs(f.resp([1.0]).y[0]) - 0.5) < 1e-2
    hp = lt.MFIR.highpass(ntaps=51, fc=1.0, fs=10.0)
    assert abs(hp.resp([0.0]).y[0]) < 1e-2 and abs(abs(hp.resp([4.0]).y[0]) - 1) < 1e-2
    br = lt.MFIR.bandreject(ntaps=101, fc=(1.0, 2.0), fs=10.0)
    assert abs(br.resp([1.5]).y[0]) < 1e-2 and abs(abs(br.resp([0.2]).y[0]) - 1) < 1e-2
    # frequency sampling of a linear-phase magnitude
    want = lt.FrequencySeries([1.0, 1.0, 0.2, 0.2], f=[0.0, 1.0, 1.5, 5.0])
    fl = lt.MFIR.from_response(want, ntaps=201, fs=10.0)
    assert np.allclose(fl.h, fl.h[::-1])
    assert abs(abs(fl.resp([0.5]).y[0]) - 1) < 1e-2 and abs(abs(fl.resp([3.0]).y[0]) - 0.2) < 1e-2
    # impulse response of a model: h[n] = a e^{-a n/fs}/fs for a real pole (trapezoid at 0)
    m = lt.PZModel(gain=1.0, poles=[0.5])
    fm = lt.MFIR.from_model(m, fs=20.0, ntaps=500)
    a = 2 * np.pi * 0.5
    ref = a * np.exp(-a * np.arange(500) / 20.0) / 20.0
    ref[0] /= 2
    assert np.allclose(fm.h, ref, rtol=1e-12)
    ff = np.linspace(0.01, 2.0, 50)
    zinv = np.exp(-2j * np.pi * ff / 20.0)
    exact = a / 20.0 * (1 / (1 - np.exp(-a / 20.0) * zinv) - 0.5)     # untruncated impulse invariance
    assert np.max(np.abs(fm.resp(ff).y - exact)) < 1e-10
    assert np.max(np.abs(fm.resp(ff[:12]).y / m.resp(ff[:12]).y - 1)) < 1e-2
    # a complex desired response: the model's own
    fc = lt.MFIR.from_response(m.resp(np.linspace(0, 10.0, 2001)), ntaps=400, fs=20.0, window=None)
    assert np.max(np.abs(fc.resp(ff).y - m.resp(ff).y)) < 2e-2


def test_filterbank_response_and_state_layout(tmp_path):
    fs = 10.0
    a = lt.MIIR.lowpass(order=3, fc=1.0, fs=fs, iunits="V", ounits="V")
    b = lt.MFIR([0.5, 0.25, 0.25], fs=fs, iunits="V", ounits="V")
    for mode in ("series", "parallel"):
        bank = lt.FilterBank([a, b], mode=mode, name=mode)
        ff = np.array([0.1, 1.0, 3.0])
        expect = a.resp(ff).y * b.resp(ff).y if mode == "series" else a.resp(ff).y + b.resp(ff).y
        assert np.allclose(bank.resp(ff).y, expect, rtol=1e-14)
        assert bank.state_size == a.state_size + b.state_size
        bank.save(tmp_path / "bank.lt")
        back = lt.load(tmp_path / "bank.lt")
        assert back.equals(bank) and back.mode == mode
        assert_rebuilds(bank)


def test_filter_history_rebuilds(tmp_path):
    data = lt.TimeSeries.randn(fs=10.0, nsecs=50.0, seed=2, yunits="m")
    m = lt.PZModel(gain=1.0, poles=[(0.5, 2.0)], iunits="m", ounits="m", name="pend")
    flt = lt.MIIR.from_model(m, fs=10.0, prewarp=0.5)
    out = data.filter(flt, initial="steady").filtfilt(lt.MFIR.lowpass(ntaps=11, fc=2.0, fs=10.0))
    out2 = data.fftfilt(m)
    out3 = data.filter(lt.FilterBank([flt, lt.MIIR.highpass(order=1, fc=0.01, fs=10.0, iunits="m",
                                                                ounits="m")], mode="series"))
    for obj in (out, out2, out3, flt):
        assert_rebuilds(obj)
        assert_script_replays(obj)
    out.save(tmp_path / "f.lt")
    assert lt.load(tmp_path / "f.lt").equals(out)
    assert "pend" in out.history.to_script() or "PZModel" in out.history.to_script()


def test_complex_input_and_empty():
    flt = lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0)
    x = lt.TimeSeries(np.exp(2j * np.pi * 0.3 * np.arange(100) / 10.0), fs=10.0)
    y = x.filter(flt)
    assert np.allclose(y.y.real, lt.TimeSeries(x.y.real, fs=10.0).filter(flt).y, atol=1e-14)


def test_nested_bank_fit_bank_files_and_plot(tmp_path):
    fs = 10.0
    inner = lt.FilterBank([lt.MIIR.lowpass(order=2, fc=1.0, fs=fs), lt.MFIR([0.5, 0.5], fs=fs)],
                          mode="series")
    outer = lt.FilterBank([inner, lt.MIIR.highpass(order=1, fc=2.0, fs=fs)], mode="parallel")
    ff = np.array([0.2, 1.5])
    assert np.allclose(outer.resp(ff).y, inner.resp(ff).y + outer[1].resp(ff).y, rtol=1e-14)
    outer.save(tmp_path / "nested.lt")
    assert lt.load(tmp_path / "nested.lt").equals(outer)
    x = lt.TimeSeries.randn(fs=fs, nsecs=30.0, seed=5)
    a = x.filter(outer)
    assert a.procinfo["state"].size == outer.state_size == 2 + 1 + 2
    fit = lt.zdomain_fit(lt.MIIR.lowpass(order=3, fc=1.0, fs=fs).resp(np.linspace(0.01, 4.0, 200)),
                         fs=fs, min_order=3, max_order=3)
    fit.save(tmp_path / "fit.lt")
    back = lt.load(tmp_path / "fit.lt")
    assert back.equals(fit) and back.procinfo["order"] == 3
    fig = lt.MIIR.lowpass(order=2, fc=1.0, fs=fs).plot()
    assert len(fig.axes) == 2


def test_long_fir_uses_fft_and_keeps_lfilter_state():
    rng = np.random.default_rng(3)
    h = rng.standard_normal(300)
    flt = lt.MFIR(h, fs=10.0)
    y = rng.standard_normal(3000)
    whole = lt.TimeSeries(y, fs=10.0).filter(flt)
    ref, zref = signal.lfilter(h, [1.0], y, zi=np.zeros(299))
    assert np.allclose(whole.y, ref, rtol=0, atol=1e-11)
    assert np.allclose(whole.procinfo["state"], zref, rtol=0, atol=1e-11)
    for cut in (100, 1500, 2900):   # short and long pieces, the state carried across
        a = lt.TimeSeries(y[:cut], fs=10.0).filter(flt)
        b = lt.TimeSeries(y[cut:], fs=10.0).filter(flt, state=a.procinfo["state"])
        assert np.allclose(np.concatenate([a.y, b.y]), ref, rtol=0, atol=1e-11)
    with pytest.raises(ParameterError, match="fftfilt"):
        lt.TimeSeries(y, fs=10.0).filter(lt.PZModel(poles=[1.0], delay=0.0123))


def test_integrator_has_no_steady_state_and_filtfilt_of_model():
    x = lt.TimeSeries(np.ones(20), fs=10.0)
    with pytest.raises(ParameterError, match="no .*steady state"):
        x.filter(lt.PZModel(poles=[0.0, 1.0]), initial="steady")
    # the integrator itself: bilinear (trapezoidal) integration of a constant
    y = x.filter(lt.PZModel(poles=[0.0]))
    assert np.allclose(y.y, (np.arange(20) + 0.5) / 10.0, rtol=1e-12)
    m = lt.PZModel(poles=[(1.0, 1.0)])
    s = lt.TimeSeries.sine(fs=10.0, nsecs=100.0, f=0.3)
    assert np.allclose(s.filtfilt(m).y, s.filtfilt(lt.MIIR.from_model(m, fs=10.0)).y, rtol=0, atol=1e-14)


def test_rebuild_with_changed_design():
    x = lt.TimeSeries.randn(fs=10.0, nsecs=20.0, seed=7, yunits="m")
    y = x.filter(lt.MIIR.lowpass(order=4, fc=1.0, fs=10.0))
    z = lt.rebuild(y, changes={"miir_lowpass": {"fc": 2.0}})
    assert np.array_equal(z.y, x.filter(lt.MIIR.lowpass(order=4, fc=2.0, fs=10.0)).y)


@pytest.mark.parametrize("poles", [[(3.0, 0.8)], [1.0, (0.3, 5.0)], [(1.0, 1.0)], [0.01, 0.02]])
def test_from_model_fit_method_is_accurate(poles):
    m = lt.PZModel(gain=2.0, poles=poles, zeros=[0.5], delay=0.0123)
    d = lt.MIIR.from_model(m, fs=10.0, method="fit")
    f = np.linspace(0.0, 0.5, 300)                      # up to 0.1 fs/2
    rel = np.abs(d.resp(f).y / m.resp(f).y - 1)
    assert np.max(rel) < 1e-3
    assert d.procinfo["method"] == "fit" and d.procinfo["max_relative_error"] < 2e-3
    # poles mapped exactly: z = exp(p / fs)
    zp = np.sort_complex(d.zpk()[1][np.abs(d.zpk()[1]) > 1e-9])
    assert np.allclose(zp, np.sort_complex(np.exp(m.poles_s / 10.0)), rtol=1e-9)
    x = lt.TimeSeries.randn(fs=10.0, nsecs=30.0, seed=1)
    y = x.filter(lt.MIIR.from_model(m, fs=10.0, method="fit"))
    assert_rebuilds(y)
    with pytest.raises(ParameterError, match="method="):
        lt.MIIR.from_model(m, fs=10.0, method="tustin")
    with pytest.raises(ParameterError, match="fmax="):
        lt.MIIR.from_model(m, fs=10.0, method="fit", fmax=6.0)


def test_filter_with_model_uses_chosen_discretisation():
    m = lt.PZModel(poles=[(1.0, 2.0)])
    x = lt.TimeSeries.randn(fs=10.0, nsecs=20.0, seed=2)
    for method in ("bilinear", "fit"):
        d = lt.MIIR.from_model(m, fs=10.0, method=method)
        assert np.array_equal(x.filter(m, method=method).y, x.filter(d).y)
        assert np.array_equal(x.filtfilt(m, method=method).y, x.filtfilt(d).y)


def test_every_constructor_and_design_writes_a_working_script():
    fs = 10.0
    objs = [
        lt.PZModel.from_zpk([-1.0], [complex(-1, 3), complex(-1, -3)], 2.0, iunits="V", ounits="m"),
        lt.Rational([1.0, 2.0], [1.0, 3.0, 5.0], delay=0.1),
        lt.ParFrac([1.0, complex(1, 2), complex(1, -2)], [-1.0, complex(-2, 5), complex(-2, -5)], [0.5]),
        lt.MIIR(b=[0.1, 0.2, 0.3, 0.2, 0.1], a=[1.0, -0.5, 0.1, 0.01, 0.001], fs=fs),
        lt.MIIR(sos=[[1.0, 0.5, 0.0, 1.0, -0.2, 0.0]], fs=fs),
        lt.MFIR([0.2, 0.6, 0.2], fs=fs),
        lt.MIIR.bandpass(order=2, fc=(1.0, 2.0), fs=fs, type="ellip"),
        lt.MIIR.bandreject(order=2, fc=(1.0, 2.0), fs=fs),
        lt.MFIR.highpass(ntaps=21, fc=1.0, fs=fs),
        lt.MFIR.bandreject(ntaps=21, fc=(1.0, 2.0), fs=fs),
        lt.MFIR.from_response(lt.FrequencySeries([1.0, 0.5, 0.0], f=[0.0, 2.0, 5.0]), ntaps=21, fs=fs),
        lt.MFIR.from_model(lt.PZModel(poles=[1.0]), fs=fs, ntaps=50, window="hann"),
        lt.FilterBank([lt.MFIR([1.0], fs=fs), lt.MIIR(b=[1.0], fs=fs)], mode="parallel", name="b"),
    ]
    for obj in objs:
        assert_script_replays(obj)
        assert_rebuilds(obj)


@pytest.mark.statistical(seed=11)
def test_filtered_white_noise_has_the_model_spectrum(stat_seed):
    """Welch PSD of white noise filtered by a model (discretised by fit) follows |H|²."""
    fs, sigma, nperseg = 10.0, 2.0, 1024
    m = lt.PZModel(gain=3.0, poles=[(0.5, 4.0), 2.0], zeros=[1.0], iunits="m", ounits="V")
    x = lt.TimeSeries.randn(fs=fs, nsecs=80000.0, sigma=sigma, seed=stat_seed, yunits="m")
    y = x.filter(m, method="fit", initial="zero")
    f, pxx = signal.welch(y.y, fs=fs, nperseg=nperseg, window="hann")
    band = (f > 0.05) & (f < 1.0)
    expect = 2 * sigma**2 / fs * np.abs(m.resp(f[band]).y) ** 2
    ratio = pxx[band] / expect
    # Hann at 50 % overlap, K segments: each bin has relative variance 2/ν (≈ 2.6 %²), adjacent
    # bins correlate by ρ_k (the spectrum is smooth on the bin scale); the leakage bias at the
    # Q = 4 resonance (width 0.5/4 Hz ≈ 13 bins) is of order (bin/width)² ≈ 0.6 %, within 5σ
    w = signal.get_window("hann", nperseg)
    K = (len(y) - nperseg) // (nperseg // 2) + 1
    rel_var = welch_rel_var(w, nperseg // 2, K)
    rho = welch_bin_correlation(w, nperseg // 2, K)
    sigma_mean = np.sqrt(rel_var * (1 + 2 * rho[1:].sum()) / ratio.size)
    assert abs(np.mean(ratio) - 1) < K_SIGMA * sigma_mean  # ≈ 1.9 %
    assert np.max(np.abs(ratio - 1)) < K_SIGMA * np.sqrt(rel_var)  # every bin, ≈ 13 %
    assert y.yunits == lt.parse_unit("V")


def test_filter_operators_make_banks():
    a = lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0)
    b = lt.MFIR([0.5, 0.5], fs=10.0)
    s, p = a * b, a + b
    assert isinstance(s, lt.FilterBank) and s.mode == "series" and p.mode == "parallel"
    ff = np.array([0.1, 2.0])
    assert np.allclose(s.resp(ff).y, a.resp(ff).y * b.resp(ff).y, rtol=1e-14)
    assert np.allclose(p.resp(ff).y, a.resp(ff).y + b.resp(ff).y, rtol=1e-14)
    assert_rebuilds(s)
    with pytest.raises(TypeError):
        a * "x"
