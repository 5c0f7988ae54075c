"""ifo2acc, the Δg ASD, injections and requirements: reference cases 4-6."""

import numpy as np
import pytest
from scipy import optimize

import pyltpda as lt
from pyltpda.errors import ParameterError
from pyltpda.lpf._params import NOISE_CONFIGURATIONS, PARAMETERS, TRUE_VALUES
from pyltpda.preprocessing._kernels import fps_response, stencil_derivative

FS = 10.0
OUTS = ["DELAY_IFO.x1", "DELAY_IFO.x12", "DFACS.sc_x", "DFACS.tm2_x"]
NOISE = dict.fromkeys(("DIST_IFO_READOUT_NOISE", "DIST_TM_NOISE", "DIST_FEEPS_NOISE", "DIST_CAPACT_NOISE"), 1.0)


def _o2a(out, **params):
    return lt.lpf.ifo2acc(out["DELAY_IFO.x1"], out["DELAY_IFO.x12"], f_sc=out["DFACS.sc_x"],
                          f_x2=out["DFACS.tm2_x"], **params)


# -- case 6: the FPS estimator's response ---------------------------------------------------------

def test_fps_response_zero_and_maximum():
    m = 2 / 7
    # the response of the stencil ifo2acc uses, measured on complex exponentials
    def gain(f):
        k = np.arange(16)
        y = np.exp(2j * np.pi * f / FS * k)
        return (stencil_derivative(y, 1 / FS, 2, "fps", m)[5] / y[7]).real

    f0 = optimize.brentq(gain, 3.0, 4.5, xtol=1e-12)
    fmax = optimize.minimize_scalar(lambda f: -abs(gain(f)), bounds=(1.5, 3.0), method="bounded",
                                    options={"xatol": 1e-10}).x
    assert abs(f0 - 3.85) < 0.005 and abs(fmax - 2.30) < 0.005
    # analytic: cos(wT) = -3/4 and 1/8
    assert np.isclose(f0, np.arccos(-0.75) * FS / (2 * np.pi), rtol=1e-9)
    assert np.isclose(fmax, np.arccos(0.125) * FS / (2 * np.pi), rtol=1e-6)
    # and -(2 pi f)^2 to (1 + 12 m)/12 (wT)^2 at low frequency
    f = 0.1
    x = 2 * np.pi * f / FS
    assert np.isclose(gain(f) / -(2 * np.pi * f) ** 2 - 1, -(1 + 12 * m) / 12 * x**2, rtol=1e-3)


# -- case 4: ifo2acc returns the injected force ---------------------------------------------------

def test_ifo2acc_returns_injected_differential_force():
    m = lt.ssm_model("LTP", **TRUE_VALUES)
    n, amp = 12000, 1e-12
    t = np.arange(n) / FS
    force = lt.TimeSeries(amp * np.sin(2 * np.pi * 0.1 * t), fs=FS, yunits="N")
    out = m.simulate({"SIGNAL_TM.tm2_x": force}, outputs=OUTS)
    a1, a12 = _o2a(out, **TRUE_VALUES)
    assert a12.yunits == lt.parse_unit("m s^-2")
    k = round((a12.toffset - force.toffset) * FS)       # a12 is on the time of the TM motion
    ref = force.y[k:k + len(a12)] / PARAMETERS["EOM_TM2_M"].value
    steady = slice(4000, None)                           # after the loop's start-up transient
    err = np.abs(a12.y - ref)[steady].max() / (amp / 1.96)
    # FPS error (1 + 12 m)/12 (wT)^2 = 1.46e-3 at 0.1 Hz plus the 10 Hz plant's (wT)^2/12 = 0.33e-3
    assert err < 2e-3
    # the force on TM2 is not a force on TM1 or the SC: a1 stays at the numerical floor
    assert np.abs(a1.y[steady]).max() < 1e-6 * amp / 1.96


def test_ifo2acc_cross_talk_residual_vanishes_when_s21_is_right():
    m = lt.ssm_model("LTP", **TRUE_VALUES)
    inj = lt.lpf.injection("x1", gaps=200.0)
    out = m.simulate({"GUIDANCE.ifo_x1": inj}, outputs=OUTS)
    params = dict(TRUE_VALUES)

    def residual(s21):
        params["IFO_X12X1"] = s21
        return _o2a(out, **params)[1].y

    right = residual(4e-4)
    w1, w2 = residual(4e-4 - 1e-5), residual(4e-4 - 2e-5)
    # proportional to the S21 error ...
    np.testing.assert_allclose(w2 - right, 2 * (w1 - right), rtol=1e-6,
                               atol=1e-5 * np.abs(w1 - right).max())  # rounding of o12 - S21 o1
    # ... and, when right, far below the 2016 noise: the residual's ASD < 1 % of 5.2 fm s^-2/rtHz
    noise_floor = 5.2e-15
    a_right = lt.lpf.dg_asd(lt.TimeSeries(right, fs=FS, yunits="m s^-2"), fmax=0.06)
    a_wrong = lt.lpf.dg_asd(lt.TimeSeries(w1, fs=FS, yunits="m s^-2"), fmax=0.06)
    assert a_right.y.max() < 0.01 * noise_floor
    assert a_wrong.y.max() > 10 * noise_floor          # a 1e-5 error of S21 would be seen


def test_ifo2acc_from_controller_models_matches_commanded_forces():
    m = lt.ssm_model("LTP")
    n = 6000
    t = np.arange(n) / FS
    force = lt.TimeSeries(1e-12 * np.sin(2 * np.pi * 0.02 * t), fs=FS, yunits="N")
    out = m.simulate({"SIGNAL_TM.tm2_x": force}, outputs=OUTS)
    a1, a12 = _o2a(out)
    b1, b12 = lt.lpf.ifo2acc(out["DELAY_IFO.x1"], out["DELAY_IFO.x12"])   # stand-in controllers
    # the same DFACS, started at rest like the simulation, and no guidance: identical forces
    np.testing.assert_allclose(b12.y, a12.y, rtol=0, atol=1e-9 * np.abs(a12.y).max())
    np.testing.assert_allclose(b1.y, a1.y, rtol=0, atol=1e-6 * np.abs(a1.y).max() + 1e-24)
    _s1, s12 = lt.lpf.ifo2acc(out["DELAY_IFO.x1"], out["DELAY_IFO.x12"], controllers={"hdf": 0, "hsus": 0})
    assert np.abs(s12.y - a12.y).max() > 0.03 * np.abs(a12.y).max()   # g_c matters


def test_ifo2acc_history_and_errors():
    ts = lt.TimeSeries(np.zeros(200), fs=FS, yunits="m")
    f = lt.TimeSeries(np.zeros(200), fs=FS, yunits="N")
    a1, a12 = lt.lpf.ifo2acc(ts, ts, f_sc=f, f_x2=f, IFO_X12X1=4e-4)
    assert lt.rebuild(a12).equals(a12) and lt.rebuild(a1).equals(a1)
    with pytest.raises(ParameterError, match="NOPE"):
        lt.lpf.ifo2acc(ts, ts, NOPE=1)
    with pytest.raises(ParameterError, match="DELAY_X1"):
        lt.lpf.ifo2acc(ts, ts, DELAY_X1=-0.1)
    with pytest.raises(ParameterError, match="units"):
        lt.lpf.ifo2acc(ts, ts, f_sc=ts, f_x2=f)


# -- case 5: the 2016 noise configuration ----------------------------------------------------------

def _expected_dg_asd(f, config):
    """Δg ASD of the noise configuration: TM + actuation force noise and the sensing term."""
    c = NOISE_CONFIGURATIONS[config]
    s = 2j * np.pi * f
    wz, wp = 2 * np.pi * c["DIST_TM_FZ"], 2 * np.pi * c["DIST_TM_FP"]
    tm = (c["DIST_TM1_X"] ** 2 + c["DIST_TM2_X"] ** 2) * np.abs((s + wz) / (s + wp)) ** 2
    act = (c["DIST_CAPACT_TM2_X"] / 1.96) ** 2
    sens = np.abs(fps_response(f, FS, 2 / 7) + 2e-6) ** 2 * c["DIST_IFO_READOUT_X12"] ** 2
    return np.sqrt(tm + act + sens)


def _noise_run(nsecs, seed):
    m = lt.ssm_model("LPF")
    out = m.simulate(noise=NOISE, nsecs=nsecs, outputs=OUTS, seed=seed)
    return lt.lpf.dg_asd(_o2a(out)[1])


def _check_2016(asd, band_tol):
    f, y, nav = asd.f, asd.y, np.asarray(asd.navs, dtype=float)
    band = (f >= 0.7e-3) & (f <= 20e-3)
    mean = y[band].mean()
    expected = _expected_dg_asd(f[band], "2016").mean()
    assert abs(expected - 5.2e-15) < 0.15e-15         # the configuration itself reproduces 5.2
    # scatter of the band mean: each bin's ASD has relative sigma 1/(2 sqrt(navs)) (BH92, 50 %
    # overlap: nearly independent segments); 4 sigma of the mean of the bins
    sigma = np.sqrt(np.sum((_expected_dg_asd(f[band], "2016") / (2 * np.sqrt(nav[band]))) ** 2))
    sigma /= band.sum()
    assert abs(mean - expected) < max(band_tol, 4 * sigma), (mean, expected, sigma)
    assert abs(mean - 5.2e-15) < 0.3e-15 + 4 * sigma
    # readout-dominated rise above 60 mHz: within 10 % of (2 pi f)^2 34.8 fm/rtHz where the force
    # noise is < 3 % of it and the FPS deviation < 3 % (0.12-0.35 Hz)
    hi = (f > 0.12) & (f < 0.35)
    assert hi.sum() >= 2
    np.testing.assert_allclose(y[hi], (2 * np.pi * f[hi]) ** 2 * 34.8e-15, rtol=0.10)
    # the low-frequency tail stays below 12 fm s^-2/rtHz down to 0.1 mHz (model)
    assert _expected_dg_asd(np.array([1e-4, 3e-4]), "2016").max() < 12e-15
    return mean


def test_lpf_2016_noise_run_shortened():
    # 1e5 s at 10 Hz: the band 0.7-20 mHz holds 6 bins with 24-329 averages
    mean = _check_2016(_noise_run(1e5, seed=2016), 0.0)
    assert 4.5e-15 < mean < 5.9e-15


@pytest.mark.slow
def test_lpf_2016_noise_run_full_length():
    mean = _check_2016(_noise_run(1e6, seed=20160607), 0.0)
    assert abs(mean - 5.2e-15) < 0.3e-15             # the case's tolerance


def test_2018_configuration_level():
    f = np.logspace(np.log10(2e-3), np.log10(2e-2), 20)
    y = _expected_dg_asd(f, "2018")
    assert np.all(np.abs(y[f < 1e-2] / 1.74e-15 - 1) < 0.06)
    m = lt.ssm_model("LPF", version="2018")
    assert m.parameters["DIST_TM_FZ"].value == NOISE_CONFIGURATIONS["2018"]["DIST_TM_FZ"]


# -- dg_asd, injections, requirements ------------------------------------------------------------

def test_dg_asd_bins_and_band_follow_lpf_log_psd():
    n = 20000
    w = lt.TimeSeries.randn(fs=FS, nsecs=n / FS, sigma=1.0, seed=3, yunits="m s^-2")
    asd = lt.lpf.dg_asd(w)
    T = 1 / FS
    assert np.isclose(asd.f[0], 4 / (n * T)) and np.isclose(asd.f[1], 8 / (n * T))
    assert np.isclose(asd.f[2], 8 / (np.floor(0.6 * n) * T))
    assert asd.navs[0] == 1 and asd.navs[1] == 1 and asd.navs[2] == 2
    lo, hi = asd.procinfo["asd_lower"], asd.procinfo["asd_upper"]
    assert np.all(lo < asd.y) and np.all(asd.y < hi)
    # white noise of one-sided PSD 2 sigma^2 / fs = 0.2: the many-average bins agree within 4 sigma
    many = np.asarray(asd.navs) > 100
    rel = asd.y[many] ** 2 / 0.2 - 1
    assert np.all(np.abs(rel) < 4 / np.sqrt(np.asarray(asd.navs)[many]))
    assert asd.yunits == lt.parse_unit("m s^-2 Hz^-1/2")


def test_injection_reconstruction():
    s = lt.lpf.injection("x1", fs=10, gaps=700.0)
    assert s.nsecs == 7 * 1200 + 8 * 700 and s.yunits == lt.parse_unit("m")
    # burst k: 2^(k-1) cycles in 1200 s, amplitude from the table, zero at both ends
    for k, amp in enumerate(lt.lpf.INJECTION_AMPLITUDES["x1"]):
        start = round((700 + k * 1900) * 10)
        seg = s.y[start:start + 12000]
        assert np.isclose(np.abs(seg).max(), amp, rtol=1e-3)
        spec = np.abs(np.fft.rfft(seg))
        assert np.argmax(spec) == 2**k
    assert lt.lpf.injection("x12").y.max() == pytest.approx(0.80e-6, rel=1e-3)
    assert str(lt.lpf.injection("x1", t0="2016-03-01T00:00:00").t0.isot).startswith("2016-03-01")
    with pytest.raises(ParameterError, match="channel"):
        lt.lpf.injection("x2")


def test_requirements():
    f = np.array([1e-3, 3e-3, 3e-2])
    r = lt.lpf.requirement("LPF", f)
    np.testing.assert_allclose(r.y, 3e-14 * (1 + (f / 3e-3) ** 2), rtol=1e-15)
    lisa = lt.lpf.requirement("LISA", f)
    single = lt.lpf.requirement("LISA", f, differential=False)
    np.testing.assert_allclose(lisa.y, np.sqrt(2) * single.y, rtol=1e-15)
    assert np.isclose(single.y[1], 3e-15 * np.sqrt(1 + (0.4 / 3) ** 2) * np.sqrt(1 + (3 / 8) ** 4))
    assert r.yunits == lt.parse_unit("m s^-2 Hz^-1/2")
    assert lt.rebuild(lisa).equals(lisa)
    with pytest.raises(ParameterError, match="which"):
        lt.lpf.requirement("GRACE", f)


def test_ifo2acc_takes_the_fitted_parameters_from_a_pest():
    """``pest=``: the fit's values replace the defaults (explicit keywords still win), and the
    fit is an input of the result's history, so a rebuild with another fit follows it."""
    rng = np.random.default_rng(4)
    n = 3000
    out = {k: lt.TimeSeries(rng.standard_normal(n) * (1e-9 if k.startswith("DELAY") else 1e-12), fs=FS,
                            yunits="m" if k.startswith("DELAY") else "N", name=k) for k in OUTS}
    fit = lt.Pest(names=["EOM_TM2_STIFF_XX", "CAPACT_TM2_XX"], values=[2.3e-6, 1.04])
    by_pest = _o2a(out, pest=fit)[1]
    by_kw = _o2a(out, EOM_TM2_STIFF_XX=2.3e-6, CAPACT_TM2_XX=1.04)[1]
    assert by_pest.y.tobytes() == by_kw.y.tobytes()
    assert not np.array_equal(by_pest.y, _o2a(out)[1].y)
    mixed = _o2a(out, pest=fit, CAPACT_TM2_XX=1.0)[1]
    assert mixed.y.tobytes() == _o2a(out, EOM_TM2_STIFF_XX=2.3e-6)[1].y.tobytes()
    assert fit.history.node.id in {nd.id for nd in by_pest.history.nodes()}
    other = lt.Pest(names=["EOM_TM2_STIFF_XX", "CAPACT_TM2_XX"], values=[1.9e-6, 0.97])
    again = lt.rebuild(by_pest, inputs={fit: other})
    assert again.y.tobytes() == _o2a(out, pest=other)[1].y.tobytes()
    with pytest.raises(ParameterError, match="unknown parameter 'NOT_A_PARAMETER'"):
        _o2a(out, pest=lt.Pest(names=["NOT_A_PARAMETER"], values=[1.0]))
    with pytest.raises(lt.errors.ParameterTypeError, match="pest is a dict"):
        _o2a(out, pest={"CAPACT_TM2_XX": 1.0})
